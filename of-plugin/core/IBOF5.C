/*---------------------------------------------------------------------------*\
  foamfit: fiber orientation for OpenFOAM v1912
-------------------------------------------------------------------------------
License
    MIT (see the foamfit repository). Built against OpenFOAM (GPL v3).

\*---------------------------------------------------------------------------*/

#include "IBOF5.H"
#include "fiberTensorOps.H"

// * * * * * * * * * * * * * * * Local Data  * * * * * * * * * * * * * * * * //

namespace
{

// IBOF5 coefficients of beta3, beta4, beta6 (Chung & Kwon 2002, Table 1) on
// the monomials
//     1, II, II^2, III, III^2, II III, II^2 III, II III^2, II^3, III^3,
//     II^3 III, II^2 III^2, II III^3, II^4, III^4, II^4 III, II^3 III^2,
//     II^2 III^3, II III^4, II^5, III^5
// (the table of foamfit's src/numerics/closure.rs).

const double beta3Coeffs[21] =
{
    0.24940908165786e2,
    -0.435101153160329e3,
    0.372389335663877e4,
    0.703443657916476e4,
    0.823995187366106e6,
    -0.133931929894245e6,
    0.880683515327916e6,
    -0.991630690741981e7,
    -0.159392396237307e5,
    0.800970026849796e7,
    -0.237010458689252e7,
    0.379010599355267e8,
    -0.337010820273821e8,
    0.322219416256417e5,
    -0.257258805870567e9,
    0.214419090344474e7,
    -0.449275591851490e8,
    -0.213133920223355e8,
    0.157076702372204e10,
    -0.232153488525298e5,
    -0.395769398304473e10
};

const double beta4Coeffs[21] =
{
    -0.497217790110754e0,
    0.234980797511405e2,
    -0.391044251397838e3,
    0.153965820593506e3,
    0.152772950743819e6,
    -0.213755248785646e4,
    -0.400138947092812e4,
    -0.185949305922308e7,
    0.296004865275814e4,
    0.247717810054366e7,
    0.101013983339062e6,
    0.732341494213578e7,
    -0.147919027644202e8,
    -0.104092072189767e5,
    -0.635149929624336e8,
    -0.247435106210237e6,
    -0.902980378929272e7,
    0.724969796807399e7,
    0.487093452892595e9,
    0.138088690964946e5,
    -0.160162178614234e10
};

const double beta6Coeffs[21] =
{
    0.234146291570999e2,
    -0.412048043372534e3,
    0.319553200392089e4,
    0.573259594331015e4,
    -0.485212803064813e5,
    -0.605006113515592e5,
    -0.477173740017567e5,
    0.599066486689836e7,
    -0.110656935176569e5,
    -0.460543580680696e8,
    0.203042960322874e7,
    -0.556606156734835e8,
    0.567424911007837e9,
    0.128967058686204e5,
    -0.152752854956514e10,
    -0.499321746092534e7,
    0.132124828143333e9,
    -0.162359994620983e10,
    0.792526849882218e10,
    0.466767581292985e4,
    -0.128050778279459e11
};

const double kroneckerDelta[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};

// Fully symmetric part of the dyad of two symmetric tensors, component ijkl
inline double symDyad
(
    const double x[3][3],
    const double y[3][3],
    const int i,
    const int j,
    const int k,
    const int l
)
{
    return
    (
        x[i][j]*y[k][l]
      + x[i][k]*y[j][l]
      + x[i][l]*y[j][k]
      + x[k][l]*y[i][j]
      + x[j][l]*y[i][k]
      + x[j][k]*y[i][l]
    )/6.0;
}

inline double poly(const double c[21], const double mono[21])
{
    double s = 0.0;
    for (int n = 0; n < 21; ++n)
    {
        s += c[n]*mono[n];
    }
    return s;
}

} // End anonymous namespace


// * * * * * * * * * * * * * fiberTensor4 Member Functions * * * * * * * * * //

Foam::fiberTensor4::fiberTensor4()
{
    for (auto& row : T_)
    {
        for (double& v : row)
        {
            v = 0.0;
        }
    }
}


Foam::symmTensor Foam::fiberTensor4::ddot(const symmTensor& B) const
{
    double w[6];
    for (int t = 0; t < 6; ++t)
    {
        w[t] = fiberOps::pairWeight[t]*B[t];
    }
    symmTensor R;
    for (int s = 0; s < 6; ++s)
    {
        const double* row = T_[s];
        R[s] =
            row[0]*w[0] + row[1]*w[1] + row[2]*w[2]
          + row[3]*w[3] + row[4]*w[4] + row[5]*w[5];
    }
    return R;
}


// * * * * * * * * * * * * * * IBOF5 Member Functions  * * * * * * * * * * * //

Foam::scalar Foam::IBOF5::secondInvariant(const symmTensor& A)
{
    const double t = fiberOps::trace(A);
    return 0.5*(t*t - fiberOps::ddot(A, A));
}


Foam::scalar Foam::IBOF5::thirdInvariant(const symmTensor& A)
{
    const double a11 = A[0], a12 = A[1], a13 = A[2];
    const double a22 = A[3], a23 = A[4], a33 = A[5];
    return
        a11*(a22*a33 - a23*a23) - a12*(a12*a33 - a23*a13)
      + a13*(a12*a23 - a22*a13);
}


Foam::FixedList<Foam::scalar, 6> Foam::IBOF5::betas
(
    const scalar II,
    const scalar III
)
{
    const double ii = II;
    const double iii = III;
    const double i2 = ii*ii;
    const double i3 = iii*iii;
    const double mono[21] =
    {
        1.0,
        ii,
        i2,
        iii,
        i3,
        ii*iii,
        i2*iii,
        ii*i3,
        i2*ii,
        i3*iii,
        i2*ii*iii,
        i2*i3,
        ii*i3*iii,
        i2*i2,
        i3*i3,
        i2*i2*iii,
        i2*ii*i3,
        i2*i3*iii,
        ii*i3*i3,
        i2*i2*ii,
        i3*i3*iii
    };
    const double b3 = poly(beta3Coeffs, mono);
    const double b4 = poly(beta4Coeffs, mono);
    const double b6 = poly(beta6Coeffs, mono);

    // beta1, beta2, beta5 from the normalisation and contraction conditions
    // (Chung & Kwon 2002, eq. 39)
    const double b1 = 3.0/5.0
       *(
            -1.0/7.0 + 1.0/5.0*b3*(1.0/7.0 + 4.0/7.0*ii + 8.0/3.0*iii)
          - b4*(1.0/5.0 - 8.0/15.0*ii - 14.0/15.0*iii)
          - b6*(1.0/35.0 - 24.0/105.0*iii - 4.0/35.0*ii
              + 16.0/15.0*ii*iii
              + 8.0/35.0*i2)
        );
    const double b2 = 6.0/7.0
       *(
            1.0 - 1.0/5.0*b3*(1.0 + 4.0*ii) + 7.0/5.0*b4*(1.0/6.0 - ii)
          - b6*(-1.0/5.0 + 2.0/3.0*iii + 4.0/5.0*ii - 8.0/5.0*i2)
        );
    const double b5 =
        -4.0/5.0*b3 - 7.0/5.0*b4 - 6.0/5.0*b6*(1.0 - 4.0/3.0*ii);

    FixedList<scalar, 6> b;
    b[0] = b1;
    b[1] = b2;
    b[2] = b3;
    b[3] = b4;
    b[4] = b5;
    b[5] = b6;
    return b;
}


Foam::fiberTensor4 Foam::IBOF5::A4(const symmTensor& A)
{
    const FixedList<scalar, 6> b =
        betas(secondInvariant(A), thirdInvariant(A));

    double m[3][3], m2[3][3];
    fiberOps::full(A, m);
    fiberOps::full(fiberOps::dotSym(A, A), m2);
    const auto& d = kroneckerDelta;

    fiberTensor4 T;
    for (int s = 0; s < 6; ++s)
    {
        for (int t = s; t < 6; ++t)
        {
            const int i = fiberOps::pairs[s][0];
            const int j = fiberOps::pairs[s][1];
            const int k = fiberOps::pairs[t][0];
            const int l = fiberOps::pairs[t][1];
            const double v =
                b[0]*symDyad(d, d, i, j, k, l)
              + b[1]*symDyad(d, m, i, j, k, l)
              + b[2]*symDyad(m, m, i, j, k, l)
              + b[3]*symDyad(d, m2, i, j, k, l)
              + b[4]*symDyad(m, m2, i, j, k, l)
              + b[5]*symDyad(m2, m2, i, j, k, l);
            T(s, t) = v;
            T(t, s) = v;
        }
    }
    return T;
}


Foam::fiberTensor4 Foam::IBOF5::A4homogeneous(const symmTensor& A)
{
    const double t = fiberOps::trace(A);
    if (t > 0.0 && t != 1.0)
    {
        fiberTensor4 T = A4(fiberOps::scale(A, 1.0/t));
        for (int s = 0; s < 6; ++s)
        {
            for (int u = 0; u < 6; ++u)
            {
                T(s, u) *= t;
            }
        }
        return T;
    }

    return A4(A);
}


// ************************************************************************* //
