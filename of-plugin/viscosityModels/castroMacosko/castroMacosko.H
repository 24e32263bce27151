/*---------------------------------------------------------------------------*\
  foamfit: fiber orientation for OpenFOAM v1912
-------------------------------------------------------------------------------
License
    MIT (see the foamfit repository). Built against OpenFOAM (GPL v3).

Class
    Foam::viscosityModels::castroMacosko

Group
    grpIcoViscosityModels

Description
    Castro-Macosko viscosity of a curing thermoset matrix (paper Sect. 3.3.2):

    \verbatim
        eta = eta0/(1 + (eta0 gammaDot/tauStar)^(1 - n))
              *(alphaGel/(alphaGel - cure))^(C1 + C2 cure)

        eta0 = B exp(Tb/T)

        gammaDot = sqrt(2) mag(symm(grad(U)))    (viscosityModel::strainRate())
    \endverbatim

    with the temperature T and the degree of cure looked up by name in the
    mesh registry at every correct() (normally the fields solved by the
    thermosetEnergy function object); while a field is not registered, TDefault
    (for T) or 0 (for cure) is used, e.g. for the viscosity the solver builds
    before its first time step (function objects start after the transport
    model), so TDefault should be the initial temperature. The solver corrects
    the viscosity inside a time step, and thermosetEnergy updates T and cure
    at its end: the viscosity of step n uses T and cure of step n - 1 (an
    explicit coupling, as the fiber stress; tests/plugin_thermal.rs checks
    exactly this with interFoam).

    Gelation, numerically: the cure factor diverges at cure = alphaGel. The
    viscosity is capped, eta = min(eta, etaMax), and eta = etaMax for
    cure >= alphaGel and where eta0 overflows, so gelled melt flows like a very
    viscous fluid instead of freezing. etaMax should be decades above the
    processing viscosity but not so high that the momentum matrix becomes
    ill-conditioned.

    The model registers the kinematic matrix viscosity
    \verbatim
        nuMatrix = eta/rho
    \endverbatim
    (a volScalarField, name configurable, AUTO_WRITE) and returns to the solver
    the implicit viscosity
    \verbatim
        nu = implicitFactor*nuMatrix
    \endverbatim
    Without fibers implicitFactor is 1. With the anisotropicViscosity fvOption
    (nuField nuMatrix) the fiber stress is explicit and, for stability, the
    implicit viscosity must cover the largest directional viscosity of the
    suspension (eq. 10): foamfit sets implicitFactor to that ratio (times a
    margin). This is the one place of the factor: it is registered as
    implicitFactor(nuMatrix) (Foam::matrixImplicitFactor), from where the
    option subtracts the same k*nuMatrix again (so the momentum equation
    sees eq. 9 with eta = Castro-Macosko) and thermosetEnergy adds it back to
    the viscous heating.

    The expressions are evaluated in the order of foamfit's
    src/thermoset.rs (CastroMacosko::eta), which tests/plugin_thermal.rs
    compares cell by cell.

Usage
    In constant/transportProperties (pimpleFoam, simpleFoam) or in the phase
    sub-dictionary of interFoam's transportProperties:
    \verbatim
    transportModel  castroMacosko;

    castroMacoskoCoeffs
    {
        B               1e-6;       // [Pa s]
        Tb              8000;       // [K]
        n               0.3;
        tauStar         5e4;        // [Pa]
        alphaGel        0.3;
        C1              1.5;
        C2              1;
        etaMax          1e7;        // [Pa s] cap (gelation)
        rho             1270;       // [kg/m3] dynamic -> kinematic
        implicitFactor  1;
        T               T;
        cure            cure;
        TDefault        393.15;     // [K]
        // nuMatrix     nuMatrix;   // name of the registered field
    }
    \endverbatim

    \table
        Property       | Description                             | Required | Default
        B              | Pre-factor of eta0 [Pa s], > 0           | yes |
        Tb             | Temperature constant of eta0 [K]         | yes |
        n              | Power-law index, in [0, 1)               | yes |
        tauStar        | Transition shear stress [Pa], > 0        | yes |
        alphaGel       | Degree of cure at gelation, in (0, 1]    | yes |
        C1             | Exponent constant                        | yes |
        C2             | Exponent constant                        | yes |
        etaMax         | Viscosity cap [Pa s], > 0                | yes |
        rho            | Density [kg/m3] (eta -> nu)              | no  | the dict's rho (interFoam phase)
        implicitFactor | nu = implicitFactor*nuMatrix, > 0        | no  | 1
        T              | Name of the temperature field            | no  | T
        cure           | Name of the degree of cure field         | no  | cure
        TDefault       | T while no T field is registered [K]     | yes |
        nuMatrix       | Name of the matrix viscosity field       | no  | nuMatrix
    \endtable

See also
    Foam::functionObjects::thermosetEnergy
    Foam::fv::anisotropicViscosity
    Foam::viscosityModels::CrossPowerLaw

SourceFiles
    castroMacosko.C

\*---------------------------------------------------------------------------*/

#ifndef castroMacosko_H
#define castroMacosko_H

#include "viscosityModel.H"
#include "dimensionedScalar.H"
#include "volFields.H"
#include "uniformDimensionedFields.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{
namespace viscosityModels
{

/*---------------------------------------------------------------------------*\
                        Class castroMacosko Declaration
\*---------------------------------------------------------------------------*/

class castroMacosko
:
    public viscosityModel
{
    // Private data

        dictionary castroMacoskoCoeffs_;

        //- Castro-Macosko constants (SI)
        scalar B_;
        scalar Tb_;
        scalar n_;
        scalar tauStar_;
        scalar alphaGel_;
        scalar C1_;
        scalar C2_;
        scalar etaMax_;

        //- Density converting eta to the kinematic viscosity
        scalar rho_;

        //- nu = implicitFactor*nuMatrix
        scalar implicitFactor_;

        //- Temperature used while no T field is registered
        scalar TDefault_;

        //- Names of the temperature and degree of cure fields
        word TName_;
        word cureName_;

        //- Kinematic matrix viscosity eta/rho (registered)
        volScalarField nuMatrix_;

        //- Implicit (solver) viscosity implicitFactor*nuMatrix
        volScalarField nu_;

        //- implicitFactor, registered as implicitFactor(nuMatrix) for the
        //  anisotropicViscosity fvOption and thermosetEnergy
        //  (matrixImplicitFactor)
        uniformDimensionedScalarField publishedFactor_;


    // Private Member Functions

        //- Read and check the coefficients
        void readCoeffs(const dictionary& viscosityProperties);

        //- Update nuMatrix_ and nu_ from the registered T, cure and U
        void calcNu();


public:

    //- Runtime type information
    TypeName("castroMacosko");


    // Constructors

        //- Construct from components
        castroMacosko
        (
            const word& name,
            const dictionary& viscosityProperties,
            const volVectorField& U,
            const surfaceScalarField& phi
        );


    //- Destructor
    virtual ~castroMacosko() = default;


    // Member Functions

        //- Dynamic viscosity [Pa s] at T [K], shear rate [1/s] and cure
        //  (capped; foamfit's CastroMacosko::eta)
        scalar eta(const scalar T, const scalar gammaDot, const scalar cure)
        const;

        //- The kinematic matrix viscosity eta/rho
        const volScalarField& nuMatrix() const
        {
            return nuMatrix_;
        }

        //- Return the laminar (implicit) viscosity
        virtual tmp<volScalarField> nu() const
        {
            return nu_;
        }

        //- Return the laminar viscosity for patch
        virtual tmp<scalarField> nu(const label patchi) const
        {
            return nu_.boundaryField()[patchi];
        }

        //- Correct the laminar viscosity
        virtual void correct()
        {
            calcNu();
        }

        //- Read transportProperties dictionary
        virtual bool read(const dictionary& viscosityProperties);
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace viscosityModels
} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
