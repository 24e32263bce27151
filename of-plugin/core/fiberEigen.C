/*---------------------------------------------------------------------------*\
  foamfit: fiber orientation for OpenFOAM v1912
-------------------------------------------------------------------------------
License
    MIT (see the foamfit repository). Built against OpenFOAM (GPL v3).

\*---------------------------------------------------------------------------*/

#include "fiberEigen.H"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

// * * * * * * * * * * * * * * * Local Functions * * * * * * * * * * * * * * //

namespace
{

// Key of the IEEE 754 total order (Rust's f64::total_cmp)
inline std::int64_t totalOrderKey(const double x)
{
    std::int64_t bits;
    std::memcpy(&bits, &x, sizeof(bits));
    const std::uint64_t sign = static_cast<std::uint64_t>(bits >> 63);
    return bits ^ static_cast<std::int64_t>(sign >> 1);
}

// Rust's f64::signum for non-NaN input
inline double signum(const double x)
{
    return std::copysign(1.0, x);
}

} // End anonymous namespace


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::fiberEigen::fiberEigen(const symmTensor& A)
:
    values(),
    vectors(),
    sweeps(0)
{
    // Component pairs in storage order xx xy xz yy yz zz
    static const int pairs[6][2] =
        {{0, 0}, {0, 1}, {0, 2}, {1, 1}, {1, 2}, {2, 2}};
    static const int rotations[3][2] = {{0, 1}, {0, 2}, {1, 2}};

    double m[3][3];
    for (int s = 0; s < 6; ++s)
    {
        m[pairs[s][0]][pairs[s][1]] = A[s];
        m[pairs[s][1]][pairs[s][0]] = A[s];
    }
    double v[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};

    const double scale = std::sqrt
    (
        m[0][0]*m[0][0] + m[1][1]*m[1][1] + m[2][2]*m[2][2]
      + 2.0*(m[0][1]*m[0][1] + m[0][2]*m[0][2] + m[1][2]*m[1][2])
    );
    const double eps = std::numeric_limits<double>::epsilon();
    const double tiny =
        eps*eps*std::max(scale, std::numeric_limits<double>::min());

    while (sweeps < maxSweeps)
    {
        const double off =
            m[0][1]*m[0][1] + m[0][2]*m[0][2] + m[1][2]*m[1][2];
        if (std::sqrt(off) <= tiny || !std::isfinite(off))
        {
            break;
        }
        ++sweeps;

        for (const auto& pq : rotations)
        {
            const int p = pq[0];
            const int q = pq[1];
            const double apq = m[p][q];
            if (apq == 0.0)
            {
                continue;
            }
            const double theta = (m[q][q] - m[p][p])/(2.0*apq);
            double t =
                signum(theta)/(std::fabs(theta) + std::sqrt(theta*theta + 1.0));
            if (theta == 0.0)
            {
                t = 1.0;
            }
            const double c = 1.0/std::sqrt(t*t + 1.0);
            const double s = t*c;

            // m <- J^T m J
            for (int k = 0; k < 3; ++k)
            {
                const double mkp = m[k][p];
                const double mkq = m[k][q];
                m[k][p] = c*mkp - s*mkq;
                m[k][q] = s*mkp + c*mkq;
            }
            for (int k = 0; k < 3; ++k)
            {
                const double mpk = m[p][k];
                const double mqk = m[q][k];
                m[p][k] = c*mpk - s*mqk;
                m[q][k] = s*mpk + c*mqk;
            }
            m[p][q] = 0.0;
            m[q][p] = 0.0;
            for (auto& row : v)
            {
                const double vkp = row[p];
                const double vkq = row[q];
                row[p] = c*vkp - s*vkq;
                row[q] = s*vkp + c*vkq;
            }
        }
    }

    // Stable sort, descending in the IEEE total order
    int order[3] = {0, 1, 2};
    std::stable_sort
    (
        order,
        order + 3,
        [&m](const int x, const int y)
        {
            return totalOrderKey(m[y][y]) < totalOrderKey(m[x][x]);
        }
    );

    for (int n = 0; n < 3; ++n)
    {
        const int k = order[n];
        values[n] = m[k][k];
        vectors[n] = vector(v[0][k], v[1][k], v[2][k]);
    }
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

Foam::symmTensor Foam::fiberEigen::clippedReconstruction(const scalar s) const
{
    symmTensor R(Zero);
    for (int n = 0; n < 3; ++n)
    {
        const scalar l = std::max(values[n], scalar(0))/s;
        const vector& e = vectors[n];
        R.xx() += l*e.x()*e.x();
        R.xy() += l*e.x()*e.y();
        R.xz() += l*e.x()*e.z();
        R.yy() += l*e.y()*e.y();
        R.yz() += l*e.y()*e.z();
        R.zz() += l*e.z()*e.z();
    }
    return R;
}


// ************************************************************************* //
