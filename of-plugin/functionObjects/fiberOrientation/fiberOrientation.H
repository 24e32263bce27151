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

    Discretisation, once per time step after the flow solution:
    \verbatim
        fvm::ddt(A) + fvm::div(phi, A) - fvm::Sp(fvc::div(phi), A) == R(A_old)
    \endverbatim
    (for a mass flux phi: fvm::ddt(rho, A), and the Sp term holds
    fvc::ddt(rho) + fvc::div(phi); the right hand side is rho R). The model
    rate R is an explicit source evaluated cell by cell at the old A and the
    current velocity gradient, L = T(fvc::grad(U)) (with
    maxStrainPerSubstep: the mean rate of the cell's local ODE over the step,
    see below). The Sp term turns the
    conservative div(phi, A) into the advective u.grad(A), so a uniform A stays
    uniform whatever the continuity error; with the Euler ddt scheme and a
    uniform A the update is then explicit Euler, A_new = A_old + dt R (to the
    linear solver tolerance), as foamfit's "--scheme euler". Do not use a
    "bounded" div scheme for A (it would subtract the Sp term a second time).

    Optional sub-stepping of the model source (maxStrainPerSubstep s > 0;
    off when absent or 0, and then the update is exactly the one above):
    operator splitting. Each cell's local ODE dA/dt = rate(A, L), with the
    cell's velocity gradient L frozen over the step, is integrated from the
    old A over dt with n = max(1, ceil(dt |L|/s)) classical RK4 sub-steps of
    dt/n (|L| the Frobenius norm; a ratio dt |L|/s less than a relative 1e-9
    above a whole number is not rounded up, so that round-off in grad(U)
    cannot give the cells of a uniform flow different n; the RK4 stages in
    the order of foamfit's Scheme::Rk4; more than 1e6 sub-steps, or a
    non-finite |L|, is a fatal error naming the cell), and
    \verbatim
        R = (A_end - A_old)/dt
    \endverbatim
    replaces R(A_old) as the explicit source of the same transport equation.
    A uniform A then gets A_end (the local ODE to RK4 accuracy) instead of one
    Euler step.
    Why: the flow time step is set by the Courant number, not by the
    orientation. In the injection-moulding plate case dt |L| reaches 0.5 to
    1.4 near the walls; one explicit Euler step there leaves the positive
    semi-definite set (eigenvalues down to -0.05; 249 of 8120 cells projected
    every step) and is inaccurate. s = 0.05 gives 10 to 28 RK4 sub-steps in
    those cells. In simple shear (Table 4 ARD-RSC from diag(1,0,0), 10 s) the
    largest error against the converged ODE solution drops from 5.3e-2
    (Euler) to 2.4e-7 at G dt = 0.5 (n = 10), and from 2.2e-1 to 1.9e-7 at
    G dt = 1 (n = 20), with no projected cell (tests/plugin_substep.rs).
    Cost: 4 n rate evaluations per cell and step instead of 1, in every cell
    (n >= 1). The flow and the transport are unchanged, so the splitting
    error of transport and source (first order in dt) remains where A is not
    uniform.

    Optional orientation sub-cycles (maxCourant c > 0; off when absent or 0):
    with the flow of the time step frozen (phi and grad(U)), the transport
    and the source are advanced in n = max(1, ceil(Co/c)) equal cycles of
    dt/n, Co the largest Courant number of the step (0.5 sum|phi|/V dt, as
    interFoam's). Each cycle is the update above over dt/n (explicit Euler
    ddt, source with its sub-steps over dt/n, projection), so A sees at most
    c per cycle however large the flow's step. Why: in creeping flow the
    momentum is implicit and its Courant limit can be raised many times, but
    the orientation is not: the source of the local ODE over a long step is
    the mean rate over a strain dt|L| much larger than what the material
    meets in the cell (10-16 in the plate's sprue foot at flow Co 10), and
    the implicit transport smears what changes within the step. Cost: n
    transport solves per time step; the sub-stepped source costs the same
    in total (its sub-steps scale with dt/n). Volumetric phi only.

    Equation relaxation (fvSolution relaxationFactors/equations) is applied
    only for a factor below 1: OpenFOAM's fvMatrix::relax(1) is not the
    identity (it lags A at inflow boundary faces), so a catch-all ".*" 1, as
    in the interFoam tutorials, is ignored for A.

    Boundary values come from A's boundary conditions (0/A). Cells with zero
    shear rate get a zero diffusion term (no NaN).

    Optional projection (as foamfit's integrators with --project): cells whose
    smallest eigenvalue is negative, or with |tr A - 1| > 1e-12, are replaced
    by their eigen-decomposition with negative eigenvalues clipped to zero,
    renormalised to unit trace (the isotropic state if no positive eigenvalue
    is left).

    Log, each step: the smallest eigenvalue of A and max |tr A - 1| over all
    cells (before projection), the number of projected cells (with
    projection) and, with maxStrainPerSubstep, the largest n used and the
    number of cells with n > 1 ("max substeps", "substepped cells"), and with
    maxCourant the number of cycles ("cycles"); with several cycles the
    eigenvalue and trace figures are the extremes over the cycles, the
    projected cells their sum.

    Writing: in v1912 function objects run after the solver has written the
    time step, so a field with AUTO_WRITE would be written one step stale.
    A is therefore registered with NO_WRITE and written by write() whenever
    time().writeTime(), after it has been updated. A is registered on the
    mesh under its name, so other code (the anisotropicViscosity fvOption)
    can look it up; an A registered before this function object starts is
    reused.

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

            // Optional: integrate the orientation source with RK4
            // sub-steps of at most this strain dt|L| each (absent or 0: one
            // explicit Euler step per time step, the paper's scheme). Why:
            // with a Courant-limited dt, dt|L| reached 0.5 to 1.4 near the
            // walls of the injection-moulding plate; one Euler step there
            // gave eigenvalues down to -0.05 (249 of 8120 cells projected
            // every step). 0.05: 10 to 28 sub-steps in those cells.
            maxStrainPerSubstep 0.05;

            // Optional: at most this Courant number per orientation cycle
            // (absent or 0: one cycle per time step)
            maxCourant      2;
        }
    }
    \endverbatim

    and for A in fvSchemes / fvSolution:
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
