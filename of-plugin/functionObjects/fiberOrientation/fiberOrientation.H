/*---------------------------------------------------------------------------*\
  foamfit: fiber orientation for OpenFOAM v1912
-------------------------------------------------------------------------------
License
    MIT (see the foamfit repository). Built against OpenFOAM (GPL v3).

Class
    Foam::functionObjects::fiberOrientation

Group
    grpSolversFunctionObjects

Description
    Transports the second-order fiber orientation tensor A (a
    volSymmTensorField) with the flow and evolves it with a fiber orientation
    model (Foam::fiberOrientationModel: FT, RSC, ARD-RSC, MRD, iARD-RPR,
    pARD-RPR or Jeffery, with the IBOF5 closure):

    \verbatim
        dA/dt + u.grad(A) = DA/Dt|model (A, L),    L_ij = du_i/dx_j
    \endverbatim

    once per time step after the flow solution, as scalarTransport does:
    \verbatim
        fvm::ddt(A) + fvm::div(phi, A) - fvm::Sp(fvc::div(phi), A) == R
    \endverbatim
    (for a mass flux: fvm::ddt(rho, A), fvc::ddt(rho) in the Sp term, rho R)
    with R the model rate, evaluated cell by cell at the old A and
    L = T(fvc::grad(U)). With the Euler ddt scheme a uniform A gets one
    explicit Euler step, as foamfit's "--scheme euler". Optionally the source
    is integrated with RK4 sub-steps (maxStrainPerSubstep), the step is
    split into orientation cycles with the flow frozen (maxCourant), and A is
    projected onto physical states (projection). A is registered under its
    name (for the anisotropicViscosity fvOption) and written by write() at
    the write times.

    The discretisation, the log line, and the measurements behind the
    options: docs/plugin.md.

Usage
    Example of function object specification (controlDict):
    \verbatim
    functions
    {
        fiberOrientation1
        {
            type            fiberOrientation;
            libs            ("libfoamfitFiber.so");

            field           A;
            U               U;
            phi             phi;

            model           ARD-RSC;
            aspectRatio     16.63;
            kappa           0.0333;
            b               (1.924e-4 5.839e-3 0.04 1.168e-5 0);

            projection      on;

            // Optional: RK4 sub-steps of the source of at most this strain
            // dt|L| each (absent or 0: one explicit Euler step per step)
            maxStrainPerSubstep 0.05;

            // Optional: at most this Courant number per orientation cycle
            // (absent or 0: one cycle per time step)
            maxCourant      2;
        }
    }
    \endverbatim

    and for A in fvSchemes / fvSolution (not a "bounded" div scheme: it
    would subtract the Sp term a second time):
    \verbatim
        divSchemes { div(phi,A) Gauss upwind; }
        solvers
        {
            A
            {
                solver          PBiCGStab;
                preconditioner  DILU;
                tolerance       1e-14;
                relTol          0;
            }
        }
    \endverbatim

    Where the entries comprise:
    \table
        Property     | Description                        | Required | Default
        type         | Type name: fiberOrientation        | yes      |
        field        | Name of the orientation field      | no       | A
        U            | Name of the velocity field         | no       | U
        phi          | Name of the flux field             | no       | phi
        rho          | Density field (mass flux phi only) | no       | rho
        projection   | Clip negative eigenvalues, renormalise | no   | off
        maxStrainPerSubstep | Largest strain dt*mag(L) per RK4 sub-step of the source (0: off) | no | 0
        maxCourant   | Largest Courant number per orientation cycle (0: off) | no | 0
        schemesField | Field name used for schemes/solver | no       | field
    \endtable

    and the model's entries (model, aspectRatio or xi, CI, kappa, b, D, CM,
    Omega, alpha, beta), whose table is Foam::fiberOrientationModel's.

    The usual function object controls (executeControl, writeControl, ...)
    apply; with the default writeControl (every time step) A is written at
    every time the solver writes.

See also
    Foam::fiberOrientationModel
    Foam::fv::anisotropicViscosity
    Foam::functionObjects::scalarTransport

SourceFiles
    fiberOrientation.C

\*---------------------------------------------------------------------------*/

#ifndef functionObjects_fiberOrientation_H
#define functionObjects_fiberOrientation_H

#include "fvMeshFunctionObject.H"
#include "volFields.H"
#include "surfaceFields.H"
#include "fvMatrices.H"
#include "fiberOrientationModel.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{
namespace functionObjects
{

/*---------------------------------------------------------------------------*\
                      Class fiberOrientation Declaration
\*---------------------------------------------------------------------------*/

class fiberOrientation
:
    public fvMeshFunctionObject
{
    // Private data types

        //- What execute() logs of a time step (over all its cycles)
        struct stepLog
        {
            label maxSubsteps = 0;
            label nSubstepped = 0;
            label nProjected = 0;
            scalar minEig = GREAT;
            scalar maxTrErr = 0;
        };


    // Private data

        //- Name of the orientation field
        word fieldName_;

        //- Name of the velocity field
        word UName_;

        //- Name of the flux field
        word phiName_;

        //- Name of the density field (mass flux only)
        word rhoName_;

        //- Name of the field whose schemes and solver settings are used
        word schemesField_;

        //- The orientation model
        autoPtr<fiberOrientationModel> model_;

        //- Project onto physical states after each step
        bool projection_;

        //- Largest strain dt|L| per RK4 sub-step of the source (0: off,
        //  one explicit Euler step)
        scalar maxStrainPerSubstep_;

        //- Largest Courant number per orientation cycle (0: off, one
        //  cycle per time step)
        scalar maxCourant_;

        //- Time index of the last update (guards against double execution)
        label lastTimeIndex_;


    // Private Member Functions

        //- Return the registered orientation field, reading it on first use
        volSymmTensorField& orientationField();

        //- Clip negative eigenvalues and renormalise; returns cells changed.
        //  Also gives statistics() of A before the projection.
        label project
        (
            volSymmTensorField& A,
            scalar& minEig,
            scalar& maxTrErr
        ) const;

        //- A after dt of the local ODE dA/dt = rate(A, L), L frozen, with
        //  nSub classical RK4 steps of dt/nSub
        symmTensor integrateLocal
        (
            const symmTensor& A0,
            const tensor& L,
            const scalar dt,
            const label nSub
        ) const;

        //- Number of orientation cycles this time step: 1, or with
        //  maxCourant ceil(Co/maxCourant) for the flow's Courant number Co
        label orientationCycles
        (
            const surfaceScalarField& phi,
            const scalar deltaT
        ) const;

        //- The Euler ddt matrix of one cycle of dt from the current A
        tmp<fvSymmTensorMatrix> cycleDdt
        (
            const volSymmTensorField& A,
            const scalar dt
        ) const;

        //- The explicit source over dt at the current A (the model rate,
        //  or with maxStrainPerSubstep the mean rate of the local ODE);
        //  updates the sub-step statistics
        void sourceRate
        (
            const volSymmTensorField& A,
            const volTensorField& gradU,
            const scalar dt,
            volSymmTensorField::Internal& R,
            label& maxSubsteps,
            label& nSubstepped
        ) const;

        //- The equation relaxation factor of A, 0 for none (see Description)
        scalar relaxationFactor() const;

        //- Solve the transport equation of A over one cycle of dt with the
        //  explicit source R (subCycled: the cycle's explicit Euler ddt)
        void solveTransport
        (
            volSymmTensorField& A,
            const surfaceScalarField& phi,
            const volSymmTensorField::Internal& R,
            const scalar dt,
            const bool subCycled,
            const scalar relaxCoeff
        ) const;

        //- The execute log line of a time step
        void writeLog
        (
            const volSymmTensorField& A,
            const label nCycles,
            const stepLog& stats
        ) const;

        //- Smallest eigenvalue and max |tr A - 1| over all cells
        void statistics
        (
            const volSymmTensorField& A,
            scalar& minEig,
            scalar& maxTrErr
        ) const;

        //- No copy construct
        fiberOrientation(const fiberOrientation&) = delete;

        //- No copy assignment
        void operator=(const fiberOrientation&) = delete;


public:

    //- Runtime type information
    TypeName("fiberOrientation");


    // Constructors

        //- Construct from Time and dictionary
        fiberOrientation
        (
            const word& name,
            const Time& runTime,
            const dictionary& dict
        );


    //- Destructor
    virtual ~fiberOrientation() = default;


    // Member Functions

        //- Read the settings
        virtual bool read(const dictionary& dict);

        //- Advance A by one time step
        virtual bool execute();

        //- Write A if this is a write time
        virtual bool write();
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace functionObjects
} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
