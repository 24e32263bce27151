/*---------------------------------------------------------------------------*\
  foamfit: fiber orientation for OpenFOAM v1912
-------------------------------------------------------------------------------
License
    MIT (see the foamfit repository). Built against OpenFOAM (GPL v3).

\*---------------------------------------------------------------------------*/

#include "castroMacosko.H"
#include "matrixImplicitFactor.H"
#include "addToRunTimeSelectionTable.H"
#include "surfaceFields.H"
#include "fvMesh.H"

#include <cmath>

// * * * * * * * * * * * * * * Static Data Members * * * * * * * * * * * * * //

namespace Foam
{
namespace viscosityModels
{
    defineTypeNameAndDebug(castroMacosko, 0);

    addToRunTimeSelectionTable
    (
        viscosityModel,
        castroMacosko,
        dictionary
    );
}
}


// * * * * * * * * * * * * Private Member Functions  * * * * * * * * * * * * //

void Foam::viscosityModels::castroMacosko::readCoeffs
(
    const dictionary& viscosityProperties
)
{
    castroMacoskoCoeffs_ =
        viscosityProperties.optionalSubDict(typeName + "Coeffs");
    const dictionary& d = castroMacoskoCoeffs_;

    B_ = d.get<scalar>("B");
    Tb_ = d.get<scalar>("Tb");
    n_ = d.get<scalar>("n");
    tauStar_ = d.get<scalar>("tauStar");
    alphaGel_ = d.get<scalar>("alphaGel");
    C1_ = d.get<scalar>("C1");
    C2_ = d.get<scalar>("C2");
    etaMax_ = d.get<scalar>("etaMax");
    TDefault_ = d.get<scalar>("TDefault");
    implicitFactor_ = d.lookupOrDefault<scalar>("implicitFactor", 1);
    TName_ = d.lookupOrDefault<word>("T", "T");
    cureName_ = d.lookupOrDefault<word>("cure", "cure");

    // The density: here, or (interFoam) the phase dictionary's own rho
    if (d.found("rho"))
    {
        rho_ = dimensionedScalar("rho", dimDensity, d).value();
    }
    else if (viscosityProperties.found("rho"))
    {
        rho_ = dimensionedScalar("rho", dimDensity, viscosityProperties).value();
    }
    else
    {
        FatalIOErrorInFunction(d)
            << "castroMacosko " << name_ << ": no 'rho' (kg/m3) in "
            << typeName << "Coeffs nor in the enclosing dictionary"
            << exit(FatalIOError);
    }

    // As foamfit's CastroMacosko::validate (src/numerics/thermoset.rs)
    const auto require = [&](const char* key, scalar v, bool ok, const char* rule)
    {
        if (!ok || !std::isfinite(v))
        {
            FatalIOErrorInFunction(d)
                << "castroMacosko " << name_ << ": " << key << " = " << v
                << " is invalid: " << rule << exit(FatalIOError);
        }
    };
    require("B", B_, B_ > 0, "must be > 0");
    require("Tb", Tb_, true, "must be finite");
    require("n", n_, n_ >= 0 && n_ < 1, "must be in [0, 1)");
    require("tauStar", tauStar_, tauStar_ > 0, "must be > 0");
    require
    (
        "alphaGel", alphaGel_, alphaGel_ > 0 && alphaGel_ <= 1,
        "must be in (0, 1]"
    );
    require("C1", C1_, true, "must be finite");
    require("C2", C2_, true, "must be finite");
    require("etaMax", etaMax_, etaMax_ > 0, "must be > 0");
    require("rho", rho_, rho_ > 0, "must be > 0");
    require
    (
        "implicitFactor", implicitFactor_, implicitFactor_ > 0, "must be > 0"
    );
    require("TDefault", TDefault_, TDefault_ > 0, "must be > 0 (K)");

    publishedFactor_.value() = implicitFactor_;

    Info<< "castroMacosko " << name_ << ": B " << B_ << ", Tb " << Tb_
        << ", n " << n_ << ", tauStar " << tauStar_ << ", alphaGel "
        << alphaGel_ << ", C1 " << C1_ << ", C2 " << C2_ << ", etaMax "
        << etaMax_ << ", rho " << rho_ << ", implicitFactor "
        << implicitFactor_ << "; fields " << TName_ << " (" << TDefault_
        << " until registered), " << cureName_ << " (0 until registered) -> "
        << nuMatrix_.name() << endl;
}


void Foam::viscosityModels::castroMacosko::calcNu()
{
    const fvMesh& mesh = U_.mesh();

    const volScalarField* TPtr = mesh.findObject<volScalarField>(TName_);
    const volScalarField* curePtr = mesh.findObject<volScalarField>(cureName_);

    tmp<volScalarField> tgammaDot = strainRate();
    const volScalarField& gammaDot = tgammaDot();

    {
        scalarField& nuM = nuMatrix_.primitiveFieldRef();
        scalarField& nu = nu_.primitiveFieldRef();
        forAll(nuM, celli)
        {
            const scalar T = TPtr ? (*TPtr)[celli] : TDefault_;
            const scalar c = curePtr ? (*curePtr)[celli] : 0;
            if (!(T > 0 && T < GREAT))
            {
                // Tb/T would end the run with a bare SIGFPE (T = 0) or give
                // a meaningless viscosity
                FatalErrorInFunction
                    << "castroMacosko " << name_ << ": " << TName_ << " = " << T
                    << " in cell " << celli << " at " << mesh.C()[celli]
                    << " (must be finite and > 0 K)" << exit(FatalError);
            }
            nuM[celli] = eta(T, gammaDot[celli], c)/rho_;
            nu[celli] = implicitFactor_*nuM[celli];
        }
    }

    volScalarField::Boundary& nuMbf = nuMatrix_.boundaryFieldRef();
    volScalarField::Boundary& nubf = nu_.boundaryFieldRef();
    forAll(nuMbf, patchi)
    {
        const fvPatchScalarField& gdp = gammaDot.boundaryField()[patchi];
        fvPatchScalarField& nuMp = nuMbf[patchi];
        fvPatchScalarField& nup = nubf[patchi];
        forAll(nuMp, facei)
        {
            const scalar T =
                TPtr ? TPtr->boundaryField()[patchi][facei] : TDefault_;
            const scalar c =
                curePtr ? curePtr->boundaryField()[patchi][facei] : 0;
            nuMp[facei] = eta(T, gdp[facei], c)/rho_;
            nup[facei] = implicitFactor_*nuMp[facei];
        }
    }
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::viscosityModels::castroMacosko::castroMacosko
(
    const word& name,
    const dictionary& viscosityProperties,
    const volVectorField& U,
    const surfaceScalarField& phi
)
:
    viscosityModel(name, viscosityProperties, U, phi),
    castroMacoskoCoeffs_(),
    B_(0),
    Tb_(0),
    n_(0),
    tauStar_(0),
    alphaGel_(0),
    C1_(0),
    C2_(0),
    etaMax_(0),
    rho_(0),
    implicitFactor_(1),
    TDefault_(0),
    TName_("T"),
    cureName_("cure"),
    nuMatrix_
    (
        IOobject
        (
            viscosityProperties.optionalSubDict(typeName + "Coeffs")
                .lookupOrDefault<word>("nuMatrix", "nuMatrix"),
            U_.time().timeName(),
            U_.db(),
            IOobject::NO_READ,
            IOobject::AUTO_WRITE
        ),
        U_.mesh(),
        dimensionedScalar(dimViscosity, Zero)
    ),
    nu_
    (
        IOobject
        (
            name,
            U_.time().timeName(),
            U_.db(),
            IOobject::NO_READ,
            IOobject::AUTO_WRITE
        ),
        U_.mesh(),
        dimensionedScalar(dimViscosity, Zero)
    ),
    publishedFactor_
    (
        IOobject
        (
            matrixImplicitFactor::objectName(nuMatrix_.name()),
            U_.time().constant(),
            U_.db(),
            IOobject::NO_READ,
            IOobject::NO_WRITE
        ),
        dimensionedScalar("implicitFactor", dimless, 1)
    )
{
    readCoeffs(viscosityProperties);
    calcNu();
}


// * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * * //

Foam::scalar Foam::viscosityModels::castroMacosko::eta
(
    const scalar T,
    const scalar gammaDot,
    const scalar cure
) const
{
    // Gelation: the cure factor has no real value from alphaGel on; the cap
    // is the numerical treatment (see the header)
    if (cure >= alphaGel_)
    {
        return etaMax_;
    }

    const scalar eta0 = B_*Foam::exp(Tb_/T);
    if (!std::isfinite(eta0))
    {
        return etaMax_;
    }

    // Same operation order as foamfit's CastroMacosko::eta
    const scalar shear =
        eta0/(1.0 + Foam::pow(eta0*gammaDot/tauStar_, 1.0 - n_));
    const scalar cureFactor =
        Foam::pow(alphaGel_/(alphaGel_ - cure), C1_ + C2_*cure);

    return Foam::min(shear*cureFactor, etaMax_);
}


bool Foam::viscosityModels::castroMacosko::read
(
    const dictionary& viscosityProperties
)
{
    viscosityModel::read(viscosityProperties);

    readCoeffs(viscosityProperties);

    return true;
}


// ************************************************************************* //
