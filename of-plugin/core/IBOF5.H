/*---------------------------------------------------------------------------*\
  foamfit: fiber orientation for OpenFOAM v1912
-------------------------------------------------------------------------------
License
    MIT (see the foamfit repository). Built against OpenFOAM (GPL v3).

Class
    Foam::IBOF5

Description
    The IBOF5 closure approximation (invariant-based optimal fitting, Chung &
    Kwon, J. Rheol. 46 (2002) 169) of the fourth-order orientation tensor
    \f$ A_{ijkl} \approx f(A_{ij}) \f$, with the coefficient table used by
    Tucker's tools (fully symmetric, contracts exactly to \c A):

    \verbatim
        A4 = b1 S(I I) + b2 S(I A) + b3 S(A A) + b4 S(I A.A)
           + b5 S(A A.A) + b6 S(A.A A.A)
    \endverbatim

    where \c S(XY) is the fully symmetric part of the dyad \c XY, and
    \c b3, \c b4, \c b6 are polynomials of degree 5 in the invariants
    \c II = (tr(A)^2 - A:A)/2 and \c III = det(A) (\c b1, \c b2, \c b5 follow
    from normalisation and contraction).

    The models use A4homogeneous(), tr(A) A4(A/tr A), which equals A4(A) at
    tr(A) = 1 and keeps the contraction A4:I = A exact for any trace.

    The evaluation order is that of foamfit's Rust \c closure::Ibof5 (the 6x6
    pair matrix \c fiberTensor4, then the contraction with pair weights), so
    the two agree to the last bits.

    fiberTensor4 stores a fourth-order tensor with the minor and major
    symmetries as a symmetric 6x6 matrix over the index pairs
    (xx xy xz yy yz zz), the storage order of \c symmTensor.

SourceFiles
    IBOF5.C

\*---------------------------------------------------------------------------*/

#ifndef IBOF5_H
#define IBOF5_H

#include "symmTensor.H"
#include "FixedList.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{

/*---------------------------------------------------------------------------*\
                        Class fiberTensor4 Declaration
\*---------------------------------------------------------------------------*/

class fiberTensor4
{
    // Private data

        //- Components T[s][t] = T_ijkl with (ij) = pair s, (kl) = pair t
        double T_[6][6];


public:

    // Constructors

        //- Construct zero-initialised
        fiberTensor4();


    // Member Functions

        //- Access component of pair s, pair t
        double& operator()(const int s, const int t)
        {
            return T_[s][t];
        }

        double operator()(const int s, const int t) const
        {
            return T_[s][t];
        }

        //- Double contraction on the last pair, (T:B)_ij = T_ijkl B_kl
        symmTensor ddot(const symmTensor& B) const;
};


/*---------------------------------------------------------------------------*\
                           Class IBOF5 Declaration
\*---------------------------------------------------------------------------*/

class IBOF5
{
public:

    // Static Member Functions

        //- Second invariant II = (tr(A)^2 - A:A)/2
        static scalar secondInvariant(const symmTensor& A);

        //- Third invariant III = det(A)
        static scalar thirdInvariant(const symmTensor& A);

        //- The coefficients beta1..beta6 at the invariants II, III
        static FixedList<scalar, 6> betas(const scalar II, const scalar III);

        //- The closed fourth-order tensor A4(A)
        static fiberTensor4 A4(const symmTensor& A);

        //- The contraction A4(A):B
        static symmTensor contract(const symmTensor& A, const symmTensor& B)
        {
            return A4(A).ddot(B);
        }

        //- The closure as a homogeneous function of degree one,
        //  tr(A) A4(A/tr(A)) (= A4(A) at tr(A) = 1 and for tr(A) <= 0).
        //  Keeps A4:I = A for any trace, so roundoff drift of tr(A) is not
        //  amplified (foamfit's model::closure_a4); used by the models.
        static fiberTensor4 A4homogeneous(const symmTensor& A);
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
