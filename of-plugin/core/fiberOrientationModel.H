/*---------------------------------------------------------------------------*\
  foamfit: fiber orientation for OpenFOAM v1912
-------------------------------------------------------------------------------
License
    MIT (see the foamfit repository). Built against OpenFOAM (GPL v3).

Class
    Foam::fiberOrientationModel

Description
    The material rate DA/Dt of the second-order fiber orientation tensor A for
    a velocity gradient L, for the models Folgar-Tucker (FT), reduced strain
    closure (RSC), ARD-RSC, MRD, iARD-RPR and pARD-RPR, all closed with IBOF5.
    Same formulas and conventions as foamfit's Rust \c model module
    (src/numerics/model.rs, which cites the papers and equations):

    - \c L_ij = du_i/dx_j (NOTE: OpenFOAM's fvc::grad(U) is L^T),
      D = (L + L^T)/2, spin W = (L - L^T)/2, shear rate gd = sqrt(2 D:D);
    - Jeffery part: W.A - A.W + xi (D.A + A.D - 2 Q) with Q = A4:D (FT) or
      the RSC term A4:D + (1 - kappa)(L4:D - M4:(A4:D)); A4 is the IBOF5
      closure taken homogeneous of degree one, tr(A) A4(A/tr A)
      (IBOF5::A4homogeneous, foamfit's model::closure_a4);
      xi = (r^2 - 1)/(r^2 + 1) for the (effective) aspect ratio r;
    - FT diffusion 2 CI gd (I - 3A); RSC: 2 kappa CI gd (I - 3A);
    - ARD-RSC (Phelps & Tucker 2009, paper eqs. 15-16):
      gd [2(C - (1-kappa) M4:C) - 2 kappa tr(C) A - 5(C.A + A.C)
          + 10 (A4 + (1-kappa)(L4 - M4:A4)):C]
      with C = b1 I + b2 A + b3 A.A + (b4/gd) D + (b5/gd^2) D.D;
    - MRD (Moldflow, Bakharev et al. 2018), iARD (Tseng, Chang & Hsu 2016)
      and pARD (Tseng, Chang & Hsu 2017): the ARD term without RSC,
      gd [2C - 2 tr(C) A - 5(C.A + A.C) + 10 A4:C], with
      MRD:  C = CI (D1 e1e1 + D2 e2e2 + D3 e3e3),
      iARD: C = CI (I - CM D.D/||D.D||), ||X|| = sqrt(X:X/2),
      pARD: C = CI (e1e1 + Omega e2e2 + (1 - Omega) e3e3),
      e_n the eigenvectors of A for its eigenvalues in descending order;
    - RPR (retarding principal rate, Tseng, Chang & Hsu 2013) of iARD-RPR
      and pARD-RPR: with the eigenvalue rates ld_n = e_n.R.e_n of the
      uncorrected rate R, R - sum_n alpha [ld_n - beta (ld_n^2
      + 2 ld_j ld_k)] e_n e_n (j, k the other two axes; beta in s);
    - L4:B = sum_n l_n (e_n.B.e_n) e_n e_n, M4:B = sum_n (e_n.B.e_n) e_n e_n
      from the eigen-decomposition of A (fiberEigen, Jacobi);
    - below the shear rate 1e-100 the diffusion terms are skipped (no 0/0).

    The paper's eq. 12 writes -(W A - A W) with Tucker's opposite-sign
    vorticity; the rotation term here is the same physical term.

Usage
    Read from a dictionary (e.g. the fiberOrientation function object's):
    \verbatim
        model           ARD-RSC;    // FT | RSC | ARD-RSC | MRD | iARD-RPR
                                    // | pARD-RPR | Jeffery
        aspectRatio     16.63;      // effective aspect ratio, or:
        // xi           0.9928;     // shape factor directly
        CI              0.0038;     // FT, RSC, MRD, iARD-RPR, pARD-RPR
        kappa           0.0333;     // RSC, ARD-RSC
        b               (1.924e-4 5.839e-3 0.04 1.168e-5 0); // ARD-RSC
        // D            (1 0.4796 0.012); // MRD
        // CM           0.9977;     // iARD-RPR
        // Omega        0.9;        // pARD-RPR
        // alpha        0.5;        // iARD-RPR, pARD-RPR (default 0)
        // beta         0;          // iARD-RPR, pARD-RPR (default 0)
    \endverbatim

    \table
        Property    | Description                          | Required | Default
        model       | FT, RSC, ARD-RSC, MRD, iARD-RPR, pARD-RPR or Jeffery | yes |
        aspectRatio | effective aspect ratio r >= 1        | either   |
        xi          | shape factor in [-1, 1]              | either   |
        CI          | interaction coefficient >= 0 | FT, RSC, MRD, iARD-RPR, pARD-RPR |
        kappa       | strain reduction factor in (0, 1]    | RSC, ARD-RSC |
        b           | ARD coefficients b1..b5              | ARD-RSC  |
        D           | MRD anisotropy factors D1 D2 D3 >= 0 | MRD      |
        CM          | iARD coefficient in [0, 1]           | iARD-RPR |
        Omega       | pARD coefficient in [0, 1]           | pARD-RPR |
        alpha       | RPR coefficient in [0, 1)   | no (iARD-RPR, pARD-RPR) | 0
        beta        | RPR coefficient >= 0 in s   | no (iARD-RPR, pARD-RPR) | 0
    \endtable

    Model names are case-insensitive; the accepted spellings are the name
    table in fiberOrientationModel.C (foamfitFiberRates -models lists it).

SourceFiles
    fiberOrientationModel.C

\*---------------------------------------------------------------------------*/

#ifndef fiberOrientationModel_H
#define fiberOrientationModel_H

#include "dictionary.H"
#include "symmTensor.H"
#include "tensor.H"
#include "FixedList.H"
#include "IBOF5.H"
#include "fiberEigen.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{

/*---------------------------------------------------------------------------*\
                    Class fiberOrientationModel Declaration
\*---------------------------------------------------------------------------*/

class fiberOrientationModel
{
public:

    // Public data types

        //- The models
        enum class modelType
        {
            Jeffery,
            FT,
            RSC,
            ARD_RSC,
            MRD,
            iARD_RPR,
            pARD_RPR
        };


    // Static data

        //- Below this shear rate the diffusion terms are zero
        static const scalar noFlowShearRate;


private:

    // Private data types

        //- A row of the model name table: the model, the name foamfit
        //  writes, every accepted spelling in lower case (nullptr: none)
        struct nameEntry
        {
            modelType model;
            const char* name;
            const char* spellings[3];
        };


    // Private static data

        //- The model name table (the only place the names are spelt)
        static const nameEntry modelNames[];

        //- Its number of rows
        static const int nModelNames;


    // Private data

        //- The model
        modelType model_;

        //- Shape factor xi = (r^2 - 1)/(r^2 + 1)
        scalar xi_;

        //- Interaction coefficient (FT, RSC)
        scalar CI_;

        //- Strain reduction factor (RSC, ARD-RSC)
        scalar kappa_;

        //- ARD coefficients b1..b5 (ARD-RSC)
        FixedList<scalar, 5> b_;

        //- MRD anisotropy factors D1..D3
        FixedList<scalar, 3> D_;

        //- iARD coefficient C_M
        scalar CM_;

        //- pARD coefficient Omega
        scalar Omega_;

        //- RPR coefficients alpha and beta (iARD-RPR, pARD-RPR)
        scalar alpha_;
        scalar beta_;


    // Private Member Functions

        //- Check the parameters the model uses (FatalError on failure)
        void validate() const;

        //- The ARD-RSC diffusion term (requires gd > 0)
        symmTensor ardDiffusion
        (
            const symmTensor& A,
            const fiberTensor4& A4,
            const fiberEigen& eig,
            const symmTensor& D,
            const scalar gd
        ) const;

        //- The diffusion tensor C of MRD, iARD or pARD (requires gd > 0)
        symmTensor diffusionTensor
        (
            const fiberEigen& eig,
            const symmTensor& D
        ) const;


public:

    // Constructors

        //- Construct from components (parameters a model does not use are
        //  ignored)
        fiberOrientationModel
        (
            const modelType model,
            const scalar xi,
            const scalar CI,
            const scalar kappa,
            const FixedList<scalar, 5>& b,
            const FixedList<scalar, 3>& D = FixedList<scalar, 3>(scalar(1)),
            const scalar CM = 0,
            const scalar Omega = 0.5,
            const scalar alpha = 0,
            const scalar beta = 0
        );

        //- Construct from dictionary (entries as in the Usage table)
        explicit fiberOrientationModel(const dictionary& dict);


    // Static Member Functions

        //- Model from its name (case-insensitive; any spelling of the
        //  name table, FatalError listing the names otherwise)
        static modelType modelTypeFromName(const word& name);

        //- The canonical name of a model (what foamfit writes)
        static word modelTypeName(const modelType model);

        //- Every model, in the order of the name table
        static List<modelType> modelTypes();

        //- The spellings modelTypeFromName accepts for a model, in lower
        //  case (matched case-insensitively)
        static wordList modelTypeSpellings(const modelType model);

        //- Shape factor of a spheroid of aspect ratio r
        static scalar shapeFactor(const scalar aspectRatio);

        //- Which parameters a model uses
        static bool usesCI(const modelType model);
        static bool usesKappa(const modelType model);
        static bool usesB(const modelType model);
        static bool usesD(const modelType model);
        static bool usesCM(const modelType model);
        static bool usesOmega(const modelType model);
        static bool usesRPR(const modelType model);

        //- The ARD term without gd:
        //  2[C - (1-kappa) M4:C] - 2 kappa tr(C) A - 5(C.A + A.C)
        //  + 10 [A4 + (1-kappa)(L4 - M4:A4)]:C, with A4C = A4:C
        static symmTensor ardTerm
        (
            const fiberEigen& eig,
            const symmTensor& A,
            const symmTensor& C,
            const symmTensor& A4C,
            const scalar kappa
        );

        //- s sum_n w_n e_n e_n in the principal axes of A
        static symmTensor principalTensor
        (
            const fiberEigen& eig,
            const FixedList<scalar, 3>& w,
            const scalar s
        );

        //- The RPR correction of a rate R (Tseng et al. 2013)
        static symmTensor rprCorrect
        (
            const fiberEigen& eig,
            const symmTensor& R,
            const scalar alpha,
            const scalar beta
        );

        //- RSC closure term X + (1 - kappa)(L4:B - M4:X) with X = A4:B
        static symmTensor rscTerm
        (
            const fiberEigen& eig,
            const symmTensor& A4B,
            const symmTensor& B,
            const scalar kappa
        );

        //- sum_n w_n (e_n.B.e_n) e_n e_n (M4:B for w = 1, L4:B for w = l)
        static symmTensor spectralContraction
        (
            const fiberEigen& eig,
            const FixedList<scalar, 3>& weights,
            const symmTensor& B
        );


    // Member Functions

        // Access

            modelType model() const
            {
                return model_;
            }

            scalar xi() const
            {
                return xi_;
            }

            scalar CI() const
            {
                return CI_;
            }

            scalar kappa() const
            {
                return kappa_;
            }

            const FixedList<scalar, 5>& b() const
            {
                return b_;
            }

            const FixedList<scalar, 3>& D() const
            {
                return D_;
            }

            scalar CM() const
            {
                return CM_;
            }

            scalar Omega() const
            {
                return Omega_;
            }

            scalar alpha() const
            {
                return alpha_;
            }

            scalar beta() const
            {
                return beta_;
            }


        // Evaluation

            //- The material rate DA/Dt for the velocity gradient
            //  L_ij = du_i/dx_j (pass T(fvc::grad(U)) in OpenFOAM)
            symmTensor rate(const symmTensor& A, const tensor& L) const;

            //- The same, also returning A4:D in A4D (the homogeneous IBOF5
            //  closure the rate uses)
            symmTensor rate
            (
                const symmTensor& A,
                const tensor& L,
                symmTensor& A4D
            ) const;


        // Output

            //- Print a one-line summary of the parameters
            void writeSummary(Ostream& os) const;
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
