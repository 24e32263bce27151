/*---------------------------------------------------------------------------*\
  foamfit: fiber orientation for OpenFOAM v1912
-------------------------------------------------------------------------------
License
    MIT (see the foamfit repository). Built against OpenFOAM (GPL v3).

Class
    Foam::functionObjects::thermosetEnergy

Group
    grpSolversFunctionObjects

Description
    Temperature T and degree of cure of a curing thermoset melt, solved once
    per time step after the flow (non-isothermal filling, paper Sect. 3.3.2).

    Cure, Kamal-Sourour kinetics, only in the melt:
    \verbatim
        dc/dt + u.grad(c) = alpha R(T, c),
        R = (k1 + k2 c^m)(1 - c)^n,   ki = Ai exp(-Ei/(R_gas T))
    \endverbatim
    with alpha the phase fraction field clipped to [0, 1] (1 without
    'phase'), R_gas = 8.314462618 J/(mol K); c is clipped to [0, 1] after the
    solve.

    Energy, paper eq. 8
    \verbatim
        d(rho cp T)/dt + div(rho cp U T) = lambda laplacian(T) + tau_ij D_ij
                                          + alpha rhoMelt heatOfReaction R
    \endverbatim
    with mixture properties, linear in the clipped phase fraction,
    rhoCp = alpha (rho cp)_melt + (1 - alpha)(rho cp)_air and
    lambda = alpha lambda_melt + (1 - alpha) lambda_air.

    Discretised as scalarTransport (implicit transport, in advective form,
    and diffusion; the sources R and Q explicit, at the old T and c), cure
    first. Q holds the exotherm and the viscous heating
    tau:D, D = symm(grad U), with the kinematic matrix viscosity nuM (the
    registered field 'nuMatrix' of the castroMacosko viscosityModel, or a
    constant 'nu'):
    \verbatim
        Q_visc = 2 alpha rhoMelt nuM D:D                (no fiber stress field)
        Q_visc = 2 alpha rhoMelt k nuM D:D + rhoMix tauFiber:D
    \endverbatim
    where tauFiber is the registered explicit stress of the
    anisotropicViscosity fvOption, rhoMix = alpha rhoMelt + (1 - alpha)
    rhoAir, and k the factor castroMacosko publishes for nuMatrix
    (Foam::matrixImplicitFactor), else implicitFactor here (with a constant
    nu: the option's nuImplicit/nu); the second form is the full tau:D of
    eq. 9. Viscous heating of the air is neglected.

    T and cure are read from the start time (0/T, 0/cure) and registered for
    the castroMacosko model, and written by write() at the write times. A
    non-finite or non-positive T, or a non-finite cure, rate or heat source,
    stops the run naming the cell. Details: docs/plugin.md.

Usage
    Example of function object specification (controlDict):
    \verbatim
    functions
    {
        thermosetEnergy1
        {
            type            thermosetEnergy;
            libs            ("libfoamfitFiber.so");

            T               T;
            cure            cure;
            phase           alpha.melt;     // omit for single-phase solvers
            phi             phi;
            U               U;
            nuMatrix        nuMatrix;       // or a constant:  nu 0.787;
            tauFiber        tauFiber;
            // implicitFactor 1;         // only without castroMacosko
            viscousHeating  yes;

            melt { rho 1270; cp 1500; lambda 0.5; }
            air  { rho 1.2;  cp 1006; lambda 0.026; }

            kamalSourour
            {
                A1              1e5;        // [1/s]
                E1              8e4;        // [J/mol]
                A2              1e6;        // [1/s]
                E2              7.5e4;      // [J/mol]
                m               1;
                n               1.5;
                heatOfReaction  1e5;        // [J/kg]
            }
        }
    }
    \endverbatim

    and in fvSchemes / fvSolution:
    \verbatim
        divSchemes      { div(phi,T) Gauss upwind; div(phi,cure) Gauss upwind; }
        laplacianSchemes { default Gauss linear corrected; }
        solvers
        {
            "(T|cure)"
            {
                solver          PBiCGStab;
                preconditioner  DILU;
                tolerance       1e-12;
                relTol          0;
            }
        }
    \endverbatim

    Where the entries comprise:
    \table
        Property       | Description                            | Required | Default
        type           | Type name: thermosetEnergy             | yes |
        T              | Name of the temperature field [K]      | no  | T
        cure           | Name of the degree of cure field       | no  | cure
        phase          | Melt phase fraction field (VOF)        | no  | none (all melt)
        phi            | Name of the volumetric flux field      | no  | phi
        U              | Name of the velocity field             | no  | U
        nuMatrix       | Kinematic matrix viscosity field       | nuMatrix or nu |
        nu             | Constant kinematic matrix viscosity [m2/s] | nuMatrix or nu |
        tauFiber       | Registered fiber stress field, if any  | no  | tauFiber
        implicitFactor | The solver's implicit viscosity / nuM (with tauFiber) | no | the viscosity model's, else 1
        viscousHeating | Include tau:D                          | no  | yes
        melt           | rho [kg/m3], cp [J/(kg K)], lambda [W/(m K)] | yes |
        air            | rho, cp, lambda of the other phase     | with phase |
        kamalSourour   | A1, E1, A2, E2, m, n, heatOfReaction   | yes |
    \endtable

    The field names of T and cure select their div schemes (div(phi,T),
    div(phi,cure)), laplacian(lambda,T) and their fvSolution solvers.

See also
    Foam::viscosityModels::castroMacosko
    Foam::fv::anisotropicViscosity
    Foam::functionObjects::scalarTransport
    Foam::functionObjects::fiberOrientation

SourceFiles
    thermosetEnergy.C

\*---------------------------------------------------------------------------*/

#ifndef functionObjects_thermosetEnergy_H
#define functionObjects_thermosetEnergy_H

#include "fvMeshFunctionObject.H"
#include "volFields.H"
#include "surfaceFields.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{
namespace functionObjects
{

/*---------------------------------------------------------------------------*\
                       Class thermosetEnergy Declaration
\*---------------------------------------------------------------------------*/

class thermosetEnergy
:
    public fvMeshFunctionObject
{
    // Private data

        //- Names of the solved fields
        word TName_;
        word cureName_;

        //- Name of the phase fraction field, or "none"
        word phaseName_;

        //- Names of the flux and velocity fields
        word phiName_;
        word UName_;

        //- Name of the matrix viscosity field, or empty for nuConst_
        word nuMatrixName_;

        //- Constant kinematic matrix viscosity (without nuMatrixName_)
        scalar nuConst_;

        //- Name of the registered fiber stress field
        word tauFiberName_;

        //- The solver's implicit viscosity over nuM (with tauFiber): the
        //  implicitFactor entry, if given (implicitFactorGiven_); with
        //  nuMatrix the viscosity model's factor (matrixImplicitFactor)
        scalar implicitFactor_;
        bool implicitFactorGiven_;

        //- Include the viscous heating
        bool viscousHeating_;

        //- Melt properties
        scalar rhoMelt_, cpMelt_, lambdaMelt_;

        //- Air properties (with phase)
        scalar rhoAir_, cpAir_, lambdaAir_;

        //- Kamal-Sourour constants
        scalar A1_, E1_, A2_, E2_, m_, n_, heatOfReaction_;

        //- Time index of the last update (one update per time step)
        label lastTimeIndex_;


    // Private Member Functions

        //- The registered field (read from the time directory if absent)
        volScalarField& field(const word& fieldName, const dimensionSet& dims);

        //- Read rho, cp, lambda of one phase
        void readPhase
        (
            const dictionary& dict,
            const word& phaseName,
            scalar& rho,
            scalar& cp,
            scalar& lambda
        ) const;

        //- Kamal-Sourour rate (foamfit's KamalSourour::rate)
        scalar cureRate(const scalar T, const scalar cure) const;

        //- The flux field, FatalError unless volumetric
        const surfaceScalarField& volumetricFlux() const;

        //- The phase fraction clipped to [0, 1] (1 without phase)
        tmp<volScalarField> meltFraction() const;

        //- A zero source field "<type>:what" with dimensions dims
        tmp<volScalarField::Internal> sourceField
        (
            const word& what,
            const dimensionSet& dims
        ) const;

        //- FatalError naming the cell unless T is finite and > 0 and the
        //  cure finite (before the sources are evaluated)
        void checkState
        (
            const volScalarField& T,
            const volScalarField& cure
        ) const;

        //- Add tau:D to the heat source Q (see Description)
        void addViscousHeating(const scalarField& alpha, scalarField& Q) const;

        //- Solve the cure equation with its source, check and clip the cure
        void solveCure
        (
            volScalarField& cure,
            const surfaceScalarField& phi,
            const volScalarField::Internal& cureSource,
            const volScalarField& T
        ) const;

        //- Solve the energy equation with the heat source, check T
        void solveEnergy
        (
            volScalarField& T,
            const surfaceScalarField& phi,
            const volScalarField& rhoCp,
            const volScalarField& lambda,
            const volScalarField::Internal& heat,
            const volScalarField& cure
        ) const;

        //- FatalError naming the cell (and its T and cure) if a value of
        //  the cell field f, called what, is not finite
        void checkFinite
        (
            const scalarField& f,
            const word& what,
            const volScalarField& T,
            const volScalarField& cure
        ) const;

        //- No copy construct
        thermosetEnergy(const thermosetEnergy&) = delete;

        //- No copy assignment
        void operator=(const thermosetEnergy&) = delete;


public:

    //- Runtime type information
    TypeName("thermosetEnergy");


    // Static data

        //- Universal gas constant [J/(mol K)]
        static const scalar RGas;


    // Constructors

        //- Construct from Time and dictionary
        thermosetEnergy
        (
            const word& name,
            const Time& runTime,
            const dictionary& dict
        );


    //- Destructor
    virtual ~thermosetEnergy() = default;


    // Member Functions

        //- Read the settings
        virtual bool read(const dictionary& dict);

        //- Solve cure and T for the current time step
        virtual bool execute();

        //- Write T and cure at write times
        virtual bool write();
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace functionObjects
} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
