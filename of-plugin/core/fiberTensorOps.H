/*---------------------------------------------------------------------------*\
  foamfit: fiber orientation for OpenFOAM v1912
-------------------------------------------------------------------------------
License
    MIT (see the foamfit repository). Built against OpenFOAM (GPL v3).

Description
    Inline helpers on symmTensor/tensor used by the fiber numerics, written
    component by component in the floating-point order of foamfit's Rust
    \c tensor::SymTensor (storage order xx xy xz yy yz zz), so that the C++
    and Rust results agree to rounding (in practice bit for bit: neither side
    reassociates or contracts to FMA on x86-64 without -march flags).

    The OpenFOAM operators (&, &&, tr) compute the same quantities but may sum
    in another order; they are not used inside the numerics core.

\*---------------------------------------------------------------------------*/

#ifndef fiberTensorOps_H
#define fiberTensorOps_H

#include "symmTensor.H"
#include "tensor.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{
namespace fiberOps
{

//- Index pairs of the six components in storage order
static const int pairs[6][2] =
    {{0, 0}, {0, 1}, {0, 2}, {1, 1}, {1, 2}, {2, 2}};

//- Multiplicity of a pair in a double contraction
static const double pairWeight[6] = {1.0, 2.0, 2.0, 1.0, 2.0, 1.0};

//- Storage index of the pair (i, j)
inline int pairIndex(const int i, const int j)
{
    static const int map[3][3] = {{0, 1, 2}, {1, 3, 4}, {2, 4, 5}};
    return map[i][j];
}

//- Component (i, j) of a symmTensor
inline double get(const symmTensor& A, const int i, const int j)
{
    return A[pairIndex(i, j)];
}

//- Full 3x3 array of a symmTensor
inline void full(const symmTensor& A, double m[3][3])
{
    for (int s = 0; s < 6; ++s)
    {
        m[pairs[s][0]][pairs[s][1]] = A[s];
        m[pairs[s][1]][pairs[s][0]] = A[s];
    }
}

inline double trace(const symmTensor& A)
{
    return A[0] + A[3] + A[5];
}

//- Double contraction A:B
inline double ddot(const symmTensor& A, const symmTensor& B)
{
    double s = 0.0;
    for (int k = 0; k < 6; ++k)
    {
        s += pairWeight[k]*A[k]*B[k];
    }
    return s;
}

inline symmTensor add(const symmTensor& A, const symmTensor& B)
{
    symmTensor R;
    for (int k = 0; k < 6; ++k)
    {
        R[k] = A[k] + B[k];
    }
    return R;
}

inline symmTensor sub(const symmTensor& A, const symmTensor& B)
{
    symmTensor R;
    for (int k = 0; k < 6; ++k)
    {
        R[k] = A[k] + B[k]*(-1.0);
    }
    return R;
}

inline symmTensor scale(const symmTensor& A, const double s)
{
    symmTensor R;
    for (int k = 0; k < 6; ++k)
    {
        R[k] = A[k]*s;
    }
    return R;
}

//- Symmetric part of a general tensor
inline symmTensor symmPart(const tensor& M)
{
    symmTensor R;
    for (int s = 0; s < 6; ++s)
    {
        const int i = pairs[s][0];
        const int j = pairs[s][1];
        R[s] = 0.5*(M[3*i + j] + M[3*j + i]);
    }
    return R;
}

//- Matrix product A.B of two symmetric tensors, symmetrised
inline symmTensor dotSym(const symmTensor& A, const symmTensor& B)
{
    double a[3][3], b[3][3];
    full(A, a);
    full(B, b);
    double p[3][3];
    for (int i = 0; i < 3; ++i)
    {
        for (int j = 0; j < 3; ++j)
        {
            p[i][j] = a[i][0]*b[0][j] + a[i][1]*b[1][j] + a[i][2]*b[2][j];
        }
    }
    symmTensor R;
    for (int s = 0; s < 6; ++s)
    {
        const int i = pairs[s][0];
        const int j = pairs[s][1];
        R[s] = 0.5*(p[i][j] + p[j][i]);
    }
    return R;
}

//- M.A + (M.A)^T for a general M (row-major) and a symmetric A
inline symmTensor productPlusTranspose(const double M[3][3], const symmTensor& A)
{
    double ma[3][3];
    for (int i = 0; i < 3; ++i)
    {
        for (int j = 0; j < 3; ++j)
        {
            ma[i][j] =
                M[i][0]*get(A, 0, j) + M[i][1]*get(A, 1, j)
              + M[i][2]*get(A, 2, j);
        }
    }
    symmTensor R;
    for (int s = 0; s < 6; ++s)
    {
        const int i = pairs[s][0];
        const int j = pairs[s][1];
        R[s] = ma[i][j] + ma[j][i];
    }
    return R;
}

} // End namespace fiberOps
} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
