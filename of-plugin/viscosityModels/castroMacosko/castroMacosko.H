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

    with the temperature T and the degree of cure looked up by name at every
    correct() (the fields thermosetEnergy solves; TDefault and 0 until they
    are registered): the viscosity of a step uses T and cure of the step
    before. Gelation is capped: eta = min(eta, etaMax), and etaMax from the
    gel point on. The model registers the kinematic matrix viscosity
    \verbatim
        nuMatrix = eta/rho
    \endverbatim
    (AUTO_WRITE, name configurable) and returns to the solver the implicit
    viscosity
    \verbatim
        nu = implicitFactor*nuMatrix
    \endverbatim
    Without fibers implicitFactor is 1; with the anisotropicViscosity fvOption
    (nuField nuMatrix) foamfit sets it to the largest directional viscosity
    ratio of the suspension times a margin. This is the one place of the
    factor: it is registered as implicitFactor(nuMatrix)
    (Foam::matrixImplicitFactor), from where the fvOption and
    thermosetEnergy read it. The expressions are evaluated in the order of
    foamfit's CastroMacosko::eta. Details: docs/plugin.md.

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
