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
             + c4 tr(D) I + 2 eta23 D, with A4 from the IBOF5 closure of the
    orientation tensor A (a registered volSymmTensorField, normally the one
    transported by the fiberOrientation function object).

    Implicit and explicit parts:
    - the solver's own laminar viscosity (transportProperties nu, or
      nuImplicit here) stays implicit in the momentum matrix, as
      -div(2 nuImplicit dev(D));
    - this option adds, explicitly, fvc::div(tauFiber) with
      tauFiber = tau(A, D) - 2 nuImplicit dev(D), evaluated with the current
      velocity gradient (the previous iterate) and the current A, so that
      the sum is eq. 9. All fiber anisotropy is therefore explicit. For
      stability the implicit viscosity must be at least the largest
      directional viscosity of eq. 10 for the A at hand (aligned fibers: well
      above eta23): with nu = eta23 the explicit remainder made the cuboid case
      blow up at 6 s with A = diag(1,0,0); foamfit's cuboid case uses 1.1 times
      the largest directional viscosity (docs/cuboid.md).

    Non-isothermal, curing matrix: with 'nuField' the matrix viscosity is a
    registered kinematic viscosity field, cell by cell (normally nuMatrix of
    the castroMacosko viscosityModel), eqs. 10-11 are evaluated per cell with
    it, and the implicit viscosity subtracted is k times the field, k the
    factor the viscosity model publishes (castroMacosko's implicitFactor, see
    Foam::matrixImplicitFactor), else this implicitFactor (default 1); both
    given, they must agree. Without 'nuField' the constant nu (or mu)
    and nuImplicit are used as before, with the same arithmetic.

    The explicit stress tauFiber (kinematic, phase-weighted, as added to the
    momentum equation) is also registered under its name at every
    evaluation (NO_WRITE), for the viscous heating of the thermosetEnergy
    function object.

    Units: all viscosities here are kinematic (dynamic / density): the matrix
    viscosity is given as nu, or as mu together with a constant rho. In
    addSup(eqn) (incompressible solvers, pimpleFoam, simpleFoam) the source is
    fvc::div(tauFiber); in addSup(rho, eqn) (interFoam, compressibleInterFoam,
    rhoPimpleFoam, ...) it is fvc::div(rho tauFiber) with the solver's density
    field, consistent with those solvers' rho*nu. Optionally the fiber stress
    acts only in one phase: tauFiber is multiplied by the (clipped to [0,1])
    phase fraction field named by 'phase'.

    The Newtonian limit (viscosityForm): eq. 10 gives, for aligned fibers in
    extension eps along them, tau11 - tau22 = eta11 eps, so its eta11 is the
    suspension's whole extensional (Trouton) viscosity, 3 etaM without
    fibers; eq. 11's eta11 is the fibers' increase alone. Three forms:
    - printed (default): eqs. 10-11 as printed, to reproduce the paper. At
      phi -> 0 they do not reduce to 2 etaM D: an isotropic A gives
      1.6 etaM D, extension along aligned fibers no stress;
    - consistent: eta11 + 3 etaM in eq. 10; at phi -> 0 every coefficient
      but eta23's (and the tr(D) one) vanishes and tau = 2 etaM D;
    - dinhArmstrong: Dinh & Armstrong (1984), Moldflow's form,
      tau = 2 etaM D + etaM N A4:D with N = 4 phi r^2/(3 ln(pi/phi)) (aligned
      fiber spacing; Batchelor's extensional increase), i.e. eq. 10 with
      eta12 = eta23 = etaM and eta11 = (3 + N) etaM.

    If the orientation field is not registered when first needed, it is read
    from the start time's directory (MUST_READ, NO_WRITE) and registered;
    without the fiberOrientation function object it then stays constant.

    The divergence uses the scheme div(<tauName>) (default div(tauFiber)),
    which must be given in fvSchemes.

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
