/*---------------------------------------------------------------------------*\
  foamfit: fiber orientation for OpenFOAM v1912
-------------------------------------------------------------------------------
License
    MIT (see the foamfit repository). Built against OpenFOAM (GPL v3).

Class
    Foam::fiberStress

Description
    The viscous stress of a short-fiber suspension (Pipes et al. 1991,
    orientation-averaged; paper eqs. 9-11), for one point:

    \verbatim
        tau = c1 A4:D + c2 (tr(D) A + (A:D) I) + 2 c3 (A.D + D.A)
            + c4 tr(D) I + 2 eta23 D

        c1 = eta11 - 4 eta12 + eta23,   c2 = eta23 - eta11/3,
        c3 = eta12 - eta23,             c4 = eta11/9 - eta23
    \endverbatim

    with A4 from the IBOF5 closure of A (IBOF5::contract) and the
    directional viscosities eta11, eta12, eta23 of eq. 11 in one of three
    forms (printed, consistent, dinhArmstrong; see
    Foam::fv::anisotropicViscosity). The anisotropicViscosity fvOption adds
    extraStress(), tau minus the part 2 nuImplicit dev(D) the solver treats
    implicitly; foamfitFiberRates -stress evaluates the same functions, and
    tests/plugin_rates.rs compares them with foamfit's
    plugin::fiber_stress.

SourceFiles
    fiberStress.C

\*---------------------------------------------------------------------------*/

#ifndef fiberStress_H
#define fiberStress_H

#include "symmTensor.H"
#include "tensor.H"
#include "Enum.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{

/*---------------------------------------------------------------------------*\
                        Class fiberStress Declaration
\*---------------------------------------------------------------------------*/

class fiberStress
{
public:

    //- How eq. 11 feeds eq. 10
    enum class viscosityForm
    {
        printed,
        consistent,
        dinhArmstrong
    };

    //- Names of the viscosity forms (the viscosityForm entry)
    static const Enum<viscosityForm> viscosityFormNames;

    //- Maximum fiber volume fraction (hexagonal packing), pi/sqrt(12)
    static const scalar phiMax;


    // Static Member Functions

        //- The directional viscosities of eq. 10 (eq. 11 in form) for the
        //  kinematic matrix viscosity nuM, volume fraction phi and
        //  geometric aspect ratio r (foamfit's
        //  material::directional_viscosities)
        static void directionalViscosities
        (
            const viscosityForm form,
            const scalar nuM,
            const scalar phi,
            const scalar r,
            scalar& eta11,
            scalar& eta12,
            scalar& eta23
        );

        //- tau(A, D) - 2 nuImplicit dev(D) with D = symm(gradU) (kinematic)
        static symmTensor extraStress
        (
            const symmTensor& A,
            const tensor& gradU,
            const scalar eta11,
            const scalar eta12,
            const scalar eta23,
            const scalar nuImplicit
        );
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
