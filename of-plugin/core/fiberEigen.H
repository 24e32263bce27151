/*---------------------------------------------------------------------------*\
  foamfit: fiber orientation for OpenFOAM v1912
-------------------------------------------------------------------------------
License
    MIT (see the foamfit repository). Built against OpenFOAM (GPL v3).

Class
    Foam::fiberEigen

Description
    Eigen-decomposition of a symmetric 3x3 tensor by cyclic Jacobi rotations
    (Golub & Van Loan, Alg. 8.5.3) with a hard bound on the number of sweeps.

    This is the algorithm of foamfit's Rust \c tensor::symmetric_eigen, step for
    step and in the same floating-point order, so both give the same
    eigenvectors. That matters for the RSC terms \c L4:B and \c M4:B, which
    depend on the eigenvectors chosen inside a degenerate eigenspace.

    Properties:
    - diagonal inputs, including the degenerate \c diag(1,0,0) and \c I/3, are
      returned exactly after zero rotations (OpenFOAM's closed-form
      \c eigenVectors() is not used for that reason);
    - terminates after at most \c maxSweeps (32) sweeps for any input,
      including non-finite ones;
    - eigenvalues are sorted in descending order (stable, IEEE total order),
      \c vectors[n] belongs to \c values[n].

SourceFiles
    fiberEigen.C

\*---------------------------------------------------------------------------*/

#ifndef fiberEigen_H
#define fiberEigen_H

#include "symmTensor.H"
#include "vector.H"
#include "FixedList.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{

/*---------------------------------------------------------------------------*\
                         Class fiberEigen Declaration
\*---------------------------------------------------------------------------*/

class fiberEigen
{
public:

    // Public data

        //- Eigenvalues, descending
        FixedList<scalar, 3> values;

        //- Unit eigenvectors; vectors[n] belongs to values[n]
        FixedList<vector, 3> vectors;

        //- Number of Jacobi sweeps used
        label sweeps;


    // Static data

        //- Hard bound on the number of sweeps (never reached in practice:
        //  double precision is reached in 4 to 6 sweeps)
        static const label maxSweeps = 32;


    // Constructors

        //- Decompose a symmetric tensor
        explicit fiberEigen(const symmTensor& A);


    // Member Functions

        //- Smallest eigenvalue
        scalar minValue() const
        {
            return values[2];
        }

        //- Reconstruct sum_n (max(l_n, 0)/s) e_n e_n
        symmTensor clippedReconstruction(const scalar s = 1) const;
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
