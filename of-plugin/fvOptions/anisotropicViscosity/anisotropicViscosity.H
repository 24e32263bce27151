/*---------------------------------------------------------------------------*\
  foamfit: fiber orientation for OpenFOAM v1912
-------------------------------------------------------------------------------
License
    MIT (see the foamfit repository). Built against OpenFOAM (GPL v3).

Class
    Foam::fv::anisotropicViscosity

Group
    grpFvOptionsSources

Description
    Anisotropic viscous stress of a short-fiber suspension (Pipes et al. 1991,
    orientation-averaged; paper eqs. 9-11) added to the momentum equation:

    \verbatim
        tau_ij = eta_ijkl D_kl                                          (9)

        eta_ijkl = (eta11 - 4 eta12 + eta23) A_ijkl
                 + (eta23 - eta11/3)(A_ij d_kl + A_kl d_ij)
                 + (eta12 - eta23)(A_ik d_jl + A_il d_jk + A_jl d_ik + A_jk d_il)
                 + (eta11/9 - eta23) d_ij d_kl
                 + eta23 (d_ik d_jl + d_il d_jk)                        (10)

        eta11 = etaM phi/2 sqrt(phi/phiMax)/(1 - sqrt(phi/phiMax)) r^2
        eta12 = etaM/2 (2 - sqrt(phi/phiMax))/(1 - sqrt(phi/phiMax))
        eta23 = etaM/(1 - phi/phiMax)^2,    phiMax = pi/sqrt(12)        (11)
    \endverbatim

    i.e. tau = c1 A4:D + c2 (tr(D) A + (A:D) I) + 2 c3 (A.D + D.A)
             + c4 tr(D) I + 2 eta23 D (Foam::fiberStress), with A4 from the
    IBOF5 closure of the orientation tensor A (a registered
    volSymmTensorField, normally the one transported by the fiberOrientation
    function object) and eq. 11 in one of three viscosityForms: printed (as
    the paper), consistent (eta11 + 3 etaM: the Newtonian limit at phi -> 0)
    or dinhArmstrong (Moldflow's form).

    The solver's own laminar viscosity (transportProperties nu, or
    nuImplicit) stays implicit; this option adds explicitly
    fvc::div(tauFiber), tauFiber = tau(A, D) - 2 nuImplicit dev(D) (or
    fvc::div(rho tauFiber) in solvers with a density), optionally weighted
    by a phase fraction. With nuField the matrix viscosity is a registered
    field (castroMacosko's nuMatrix) and the implicit viscosity k times it,
    k the factor the viscosity model publishes (Foam::matrixImplicitFactor).
    tauFiber is registered for the viscous heating of thermosetEnergy. All
    viscosities are kinematic. The implicit viscosity must cover the largest
    directional viscosity for stability. Details: docs/plugin.md.

Usage
    Example (constant/fvOptions or system/fvOptions):
    \verbatim
    fiberViscosity
    {
        type            anisotropicViscosity;
        active          yes;

        anisotropicViscosityCoeffs
        {
            fields          (U);
            A               A;
            volumeFraction  0.1;
            aspectRatio     22.16;
            viscosityForm   printed;   // or consistent, dinhArmstrong
            nu              0.8333;    // matrix viscosity etaM/rho [m2/s]
            // mu  1000; rho 1200;     // alternatively, dynamic + density
            // nuImplicit 0.8333;      // default: transportProperties nu
            // or, cellwise (castroMacosko), instead of nu/mu and nuImplicit:
            // nuField        nuMatrix;
            // implicitFactor 12;      // only without castroMacosko
            // phase alpha.melt;
            // tauName tauFiber;
        }
    }
    \endverbatim

    and in fvSchemes: \c divSchemes { div(tauFiber) Gauss linear; }

    \table
        Property       | Description                            | Required | Default
        fields         | Momentum field the source applies to   | no  | (U)
        A              | Name of the orientation field          | no  | A
        volumeFraction | Fiber volume fraction phi (< phiMax)   | yes |
        aspectRatio    | Geometric fiber aspect ratio r (eq. 11)| yes |
        viscosityForm  | printed, consistent or dinhArmstrong   | no  | printed
        nu             | Kinematic matrix viscosity [m2/s]      | one of nu, mu+rho, nuField |
        mu             | Dynamic matrix viscosity [Pa s]        | one of nu, mu+rho, nuField |
        rho            | Constant density for mu [kg/m3]        | with mu |
        nuField        | Registered kinematic matrix viscosity field | one of nu, mu+rho, nuField |
        nuImplicit     | Kinematic viscosity the solver applies implicitly | no (not with nuField) | transportProperties nu
        implicitFactor | With nuField: implicit viscosity = implicitFactor*nuField | no (only with nuField) | the viscosity model's, else 1
        phase          | Phase fraction field weighting tauFiber | no | none
        tauName        | Name of the explicit (registered) stress field | no | tauFiber
    \endtable

See also
    Foam::functionObjects::fiberOrientation
    Foam::viscosityModels::castroMacosko
    Foam::functionObjects::thermosetEnergy
    Foam::IBOF5

SourceFiles
    anisotropicViscosity.C

\*---------------------------------------------------------------------------*/

#ifndef fv_anisotropicViscosity_H
#define fv_anisotropicViscosity_H

#include "fvOption.H"
#include "volFields.H"
#include "fiberStress.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{
namespace fv
{

/*---------------------------------------------------------------------------*\
                    Class anisotropicViscosity Declaration
\*---------------------------------------------------------------------------*/

class anisotropicViscosity
:
    public option
{
    // Private data types

        //- How eq. 11 feeds eq. 10 (see Description)
        typedef fiberStress::viscosityForm viscosityForm;


    // Private data

        //- Name of the orientation field
        word AName_;

        //- Name of the explicit stress field (for the div scheme)
        word tauName_;

        //- Name of the phase fraction field, or "none"
        word phaseName_;

        //- Fiber volume fraction
        scalar volumeFraction_;

        //- Geometric fiber aspect ratio
        scalar aspectRatio_;

        //- How eq. 11 feeds eq. 10
        viscosityForm form_;

        //- Kinematic matrix viscosity
        scalar nuM_;

        //- Kinematic viscosity applied implicitly by the solver
        scalar nuImplicit_;

        //- Whether nuImplicit_ is known (given, or read on first use)
        bool nuImplicitSet_;

        //- Name of the matrix viscosity field, or empty for the constant
        word nuFieldName_;

        //- With nuFieldName_: the implicitFactor entry, if given
        //  (implicitFactorGiven_); the factor used is the viscosity model's
        //  (matrixImplicitFactor)
        scalar implicitFactor_;
        bool implicitFactorGiven_;

        //- Kinematic eta11, eta12, eta23 (eq. 11) of the constant nuM_
        scalar eta11_, eta12_, eta23_;

        //- Whether each addSup variant has been called (first call logged)
        bool calledPlain_, calledRho_;

        //- Whether the published implicit factor has been logged
        bool factorLogged_;


    // Private Member Functions

        //- Read the coefficients and compute eta11, eta12, eta23
        void readCoeffs();

        //- The directional viscosities of eq. 10 (eq. 11 in form_) for the
        //  kinematic matrix viscosity nuM (fiberStress)
        void pipesViscosities
        (
            const scalar nuM,
            scalar& eta11,
            scalar& eta12,
            scalar& eta23
        ) const
        {
            fiberStress::directionalViscosities
            (
                form_, nuM, volumeFraction_, aspectRatio_, eta11, eta12, eta23
            );
        }

        //- Resolve nuImplicit from transportProperties if not given
        void resolveNuImplicit();

        //- The registered orientation field (read and registered if absent)
        const volSymmTensorField& orientationField() const;

        //- With nuField: the implicit factor (matrixImplicitFactor; the
        //  first published one logged)
        scalar fieldImplicitFactor();

        //- Multiply tau by the phase fraction clipped to [0, 1]
        void weightByPhase(volSymmTensorField& tau) const;

        //- Register (first call) or update the copy of tauFiber
        void storeStress(const volSymmTensorField& tau) const;

        //- The explicit stress field tauFiber for the velocity U
        tmp<volSymmTensorField> tauFiber(const volVectorField& U);

        //- No copy construct
        anisotropicViscosity(const anisotropicViscosity&) = delete;

        //- No copy assignment
        void operator=(const anisotropicViscosity&) = delete;


public:

    //- Runtime type information
    TypeName("anisotropicViscosity");


    // Constructors

        //- Construct from components
        anisotropicViscosity
        (
            const word& name,
            const word& modelType,
            const dictionary& dict,
            const fvMesh& mesh
        );


    //- Destructor
    virtual ~anisotropicViscosity() = default;


    // Member Functions

        // Access

            scalar eta11() const
            {
                return eta11_;
            }

            scalar eta12() const
            {
                return eta12_;
            }

            scalar eta23() const
            {
                return eta23_;
            }


        // Evaluation

            // The other addSup overloads keep the base class (no-op) versions
            using option::addSup;

            //- Add the explicit fiber stress divergence (incompressible)
            virtual void addSup(fvMatrix<vector>& eqn, const label fieldi);

            //- Add the explicit fiber stress divergence (with density)
            virtual void addSup
            (
                const volScalarField& rho,
                fvMatrix<vector>& eqn,
                const label fieldi
            );


        // IO

            //- Read source dictionary
            virtual bool read(const dictionary& dict);
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace fv
} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
