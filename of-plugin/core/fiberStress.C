/*---------------------------------------------------------------------------*\
  foamfit: fiber orientation for OpenFOAM v1912
-------------------------------------------------------------------------------
License
    MIT (see the foamfit repository). Built against OpenFOAM (GPL v3).

\*---------------------------------------------------------------------------*/

#include "fiberStress.H"
#include "IBOF5.H"
#include "mathematicalConstants.H"

// * * * * * * * * * * * * * * Static Data Members * * * * * * * * * * * * * //

const Foam::Enum<Foam::fiberStress::viscosityForm>
Foam::fiberStress::viscosityFormNames
({
    { viscosityForm::printed, "printed" },
    { viscosityForm::consistent, "consistent" },
    { viscosityForm::dinhArmstrong, "dinhArmstrong" },
});

const Foam::scalar Foam::fiberStress::phiMax =
    Foam::constant::mathematical::pi/Foam::sqrt(12.0);


// * * * * * * * * * * * * * Static Member Functions * * * * * * * * * * * * //

void Foam::fiberStress::directionalViscosities
(
    const viscosityForm form,
    const scalar nuM,
    const scalar phi,
    const scalar r,
    scalar& eta11,
    scalar& eta12,
    scalar& eta23
)
{
    // Kinematic: all three scale with the matrix viscosity. The same
    // arithmetic as foamfit's material::directional_viscosities.
    if (form == viscosityForm::dinhArmstrong)
    {
        // N = 4 phi r^2/(3 ln(pi/phi)); 0 without fibers
        const scalar N =
            phi > 0
          ? 4*phi*r*r/(3*Foam::log(constant::mathematical::pi/phi))
          : 0;
        eta11 = nuM*(3 + N);
        eta12 = nuM;
        eta23 = nuM;
        return;
    }

    // Eq. 11
    const scalar f = phi/phiMax;
    const scalar sf = Foam::sqrt(f);
    eta11 = nuM*phi/2*(sf/(1 - sf))*sqr(r);
    eta12 = nuM/2*(2 - sf)/(1 - sf);
    eta23 = nuM/sqr(1 - f);
    if (form == viscosityForm::consistent)
    {
        // The matrix's Trouton viscosity: eq. 10's eta11 is the whole
        // extensional viscosity, eq. 11's the fibers' increase
        eta11 += 3*nuM;
    }
}


Foam::symmTensor Foam::fiberStress::extraStress
(
    const symmTensor& A,
    const tensor& gradU,
    const scalar eta11,
    const scalar eta12,
    const scalar eta23,
    const scalar nuImplicit
)
{
    // D is the same for L and L^T = grad(U)
    const symmTensor D = symm(gradU);
    const scalar trD = tr(D);
    const symmTensor A4D = IBOF5::contract(A, D);

    const scalar c1 = eta11 - 4*eta12 + eta23;
    const scalar c2 = eta23 - eta11/3;
    const scalar c3 = eta12 - eta23;
    const scalar c4 = eta11/9 - eta23;

    const symmTensor tau =
        c1*A4D
      + c2*(trD*A + (A && D)*symmTensor::I)
      + 2*c3*twoSymm(A & D)
      + c4*trD*symmTensor::I
      + 2*eta23*D;

    return tau - 2*nuImplicit*dev(D);
}


// ************************************************************************* //
