/*---------------------------------------------------------------------------*\
  foamfit: fiber orientation for OpenFOAM v1912
-------------------------------------------------------------------------------
License
    MIT (see the foamfit repository). Built against OpenFOAM (GPL v3).

\*---------------------------------------------------------------------------*/

#include "anisotropicViscosity.H"
#include "matrixImplicitFactor.H"
#include "fvMatrices.H"
#include "fvcDiv.H"
#include "fvcGrad.H"
#include "IOdictionary.H"
#include "addToRunTimeSelectionTable.H"

// * * * * * * * * * * * * * * Static Data Members * * * * * * * * * * * * * //

namespace Foam
{
namespace fv
{
    defineTypeNameAndDebug(anisotropicViscosity, 0);

    addToRunTimeSelectionTable
    (
        option,
        anisotropicViscosity,
        dictionary
    );
}
}

// * * * * * * * * * * * * Private Member Functions  * * * * * * * * * * * * //

void Foam::fv::anisotropicViscosity::readCoeffs()
{
    fieldNames_ = coeffs_.lookupOrDefault<wordList>("fields", wordList(1, "U"));
    applied_.setSize(fieldNames_.size(), false);

    AName_ = coeffs_.lookupOrDefault<word>("A", "A");
    tauName_ = coeffs_.lookupOrDefault<word>("tauName", "tauFiber");
    phaseName_ = coeffs_.lookupOrDefault<word>("phase", "none");

    volumeFraction_ = coeffs_.get<scalar>("volumeFraction");
    aspectRatio_ = coeffs_.get<scalar>("aspectRatio");
    form_ = fiberStress::viscosityFormNames.lookupOrDefault
    (
        "viscosityForm",
        coeffs_,
        viscosityForm::printed
    );

    if (!(volumeFraction_ >= 0 && volumeFraction_ < fiberStress::phiMax))
    {
        FatalIOErrorInFunction(coeffs_)
            << "volumeFraction must be in [0, pi/sqrt(12) = "
            << fiberStress::phiMax
            << "), got " << volumeFraction_ << exit(FatalIOError);
    }
    if (!(aspectRatio_ >= 1 && aspectRatio_ < GREAT))
    {
        FatalIOErrorInFunction(coeffs_)
            << "aspectRatio must be finite and >= 1, got " << aspectRatio_
            << exit(FatalIOError);
    }

    nuFieldName_ = coeffs_.lookupOrDefault<word>("nuField", word::null);
    const bool hasField = !nuFieldName_.empty();
    const bool hasNu = coeffs_.found("nu");
    const bool hasMu = coeffs_.found("mu");
    if (int(hasField) + int(hasNu) + int(hasMu) != 1)
    {
        FatalIOErrorInFunction(coeffs_)
            << "Give the matrix viscosity either as 'nu' (kinematic, m2/s),"
            << " as 'mu' (dynamic, Pa s) with 'rho' (kg/m3), or as the name"
            << " of a registered kinematic viscosity field 'nuField'"
            << exit(FatalIOError);
    }
    if (hasField)
    {
        // Cellwise matrix viscosity; implicit part implicitFactor times it,
        // the factor of the viscosity model (matrixImplicitFactor) or this
        implicitFactorGiven_ =
            coeffs_.readIfPresent("implicitFactor", implicitFactor_);
        if (!implicitFactorGiven_)
        {
            implicitFactor_ = 1;
        }
        if (!(implicitFactor_ >= 0 && implicitFactor_ < GREAT))
        {
            FatalIOErrorInFunction(coeffs_)
                << "implicitFactor must be finite and >= 0, got "
                << implicitFactor_ << exit(FatalIOError);
        }
        if (coeffs_.found("nuImplicit"))
        {
            FatalIOErrorInFunction(coeffs_)
                << "With 'nuField' the implicit viscosity is implicitFactor"
                << " times the field: 'nuImplicit' does not apply"
                << exit(FatalIOError);
        }
        nuImplicitSet_ = true;
        nuM_ = 0;
        nuImplicit_ = 0;
        eta11_ = eta12_ = eta23_ = 0;

        Info<< indent << "anisotropicViscosity " << name_ << ": field "
            << AName_ << ", phi " << volumeFraction_ << ", r "
            << aspectRatio_ << ", " << fiberStress::viscosityFormNames[form_]
            << " form, matrix viscosity from the field "
            << nuFieldName_ << ", implicit viscosity ";
        if (implicitFactorGiven_)
        {
            Info<< implicitFactor_;
        }
        else
        {
            Info<< matrixImplicitFactor::objectName(nuFieldName_);
        }
        Info<< "*" << nuFieldName_ << " (kinematic)" << endl;
        return;
    }
    if (coeffs_.found("implicitFactor"))
    {
        FatalIOErrorInFunction(coeffs_)
            << "'implicitFactor' needs 'nuField' (with a constant nu give"
            << " 'nuImplicit')" << exit(FatalIOError);
    }
    if (hasNu)
    {
        nuM_ = coeffs_.get<scalar>("nu");
    }
    else
    {
        const scalar rho = coeffs_.get<scalar>("rho");
        if (!(rho > 0))
        {
            FatalIOErrorInFunction(coeffs_)
                << "rho must be > 0, got " << rho << exit(FatalIOError);
        }
        nuM_ = coeffs_.get<scalar>("mu")/rho;
    }
    if (!(nuM_ > 0 && nuM_ < GREAT))
    {
        FatalIOErrorInFunction(coeffs_)
            << "The matrix viscosity must be > 0, got nu = " << nuM_
            << exit(FatalIOError);
    }

    nuImplicitSet_ = coeffs_.readIfPresent("nuImplicit", nuImplicit_);
    if (nuImplicitSet_ && !(nuImplicit_ >= 0))
    {
        FatalIOErrorInFunction(coeffs_)
            << "nuImplicit must be >= 0, got " << nuImplicit_
            << exit(FatalIOError);
    }

    pipesViscosities(nuM_, eta11_, eta12_, eta23_);

    Info<< indent << "anisotropicViscosity " << name_ << ": field " << AName_
        << ", phi " << volumeFraction_ << ", r " << aspectRatio_
        << ", " << fiberStress::viscosityFormNames[form_] << " form"
        << ", nu " << nuM_ << ": eta11 " << eta11_ << ", eta12 " << eta12_
        << ", eta23 " << eta23_ << " (kinematic)" << endl;
}


void Foam::fv::anisotropicViscosity::resolveNuImplicit()
{
    if (nuImplicitSet_)
    {
        return;
    }

    const IOdictionary* transportPtr =
        mesh_.findObject<IOdictionary>("transportProperties");

    if (!transportPtr || !transportPtr->found("nu"))
    {
        FatalErrorInFunction
            << "anisotropicViscosity " << name_ << ": cannot find the"
            << " solver's implicit viscosity (no 'nu' in a registered"
            << " transportProperties). Give 'nuImplicit' (kinematic, m2/s)"
            << " in " << modelType_ << "Coeffs" << exit(FatalError);
    }

    nuImplicit_ =
        dimensionedScalar("nu", dimViscosity, *transportPtr).value();
    nuImplicitSet_ = true;

    Info<< "anisotropicViscosity " << name_
        << ": implicit (solver) viscosity nu = " << nuImplicit_
        << " from transportProperties" << endl;
}


const Foam::volSymmTensorField&
Foam::fv::anisotropicViscosity::orientationField() const
{
    if (!mesh_.foundObject<volSymmTensorField>(AName_))
    {
        Info<< "anisotropicViscosity " << name_ << ": reading " << AName_
            << " (not registered by a fiberOrientation function object;"
            << " without one it stays constant)" << endl;

        // From the start time: the first use is inside the first time step,
        // when time() has already advanced to startTime + deltaT
        volSymmTensorField* APtr = new volSymmTensorField
        (
            IOobject
            (
                AName_,
                mesh_.time().timeName(mesh_.time().startTime().value()),
                mesh_,
                IOobject::MUST_READ,
                IOobject::NO_WRITE,
                true
            ),
            mesh_
        );
        APtr->store();
    }

    return mesh_.lookupObject<volSymmTensorField>(AName_);
}


Foam::scalar Foam::fv::anisotropicViscosity::fieldImplicitFactor()
{
    const scalar k = matrixImplicitFactor::lookup
    (
        mesh_,
        nuFieldName_,
        implicitFactorGiven_,
        implicitFactor_,
        "anisotropicViscosity " + name_
    );
    if (!factorLogged_)
    {
        factorLogged_ = true;
        if (matrixImplicitFactor::published(mesh_, nuFieldName_))
        {
            Info<< "anisotropicViscosity " << name_ << ": implicit"
                << " viscosity " << k << "*" << nuFieldName_ << " ("
                << matrixImplicitFactor::objectName(nuFieldName_)
                << " of the viscosity model)" << endl;
        }
    }
    return k;
}


void Foam::fv::anisotropicViscosity::weightByPhase
(
    volSymmTensorField& tau
) const
{
    const volScalarField& alpha =
        mesh_.lookupObject<volScalarField>(phaseName_);

    symmTensorField& taui = tau.primitiveFieldRef();
    forAll(taui, celli)
    {
        taui[celli] *= min(max(alpha[celli], scalar(0)), scalar(1));
    }
    volSymmTensorField::Boundary& taubf = tau.boundaryFieldRef();
    forAll(taubf, patchi)
    {
        const fvPatchScalarField& alphap = alpha.boundaryField()[patchi];
        fvPatchSymmTensorField& taup = taubf[patchi];
        forAll(taup, facei)
        {
            taup[facei] *= min(max(alphap[facei], scalar(0)), scalar(1));
        }
    }
}


Foam::tmp<Foam::volSymmTensorField>
Foam::fv::anisotropicViscosity::tauFiber(const volVectorField& U)
{
    resolveNuImplicit();

    const volSymmTensorField& A = orientationField();

    tmp<volTensorField> tgradU = fvc::grad(U);
    const volTensorField& gradU = tgradU();

    tmp<volSymmTensorField> ttau
    (
        new volSymmTensorField
        (
            IOobject
            (
                tauName_,
                mesh_.time().timeName(),
                mesh_,
                IOobject::NO_READ,
                IOobject::NO_WRITE,
                false
            ),
            mesh_,
            dimensionedSymmTensor(sqr(dimVelocity), Zero)
        )
    );
    volSymmTensorField& tau = ttau.ref();

    volSymmTensorField::Boundary& taubf = tau.boundaryFieldRef();

    if (nuFieldName_.empty())
    {
        // Constant matrix viscosity: the coefficients of readCoeffs()
        symmTensorField& taui = tau.primitiveFieldRef();
        const symmTensorField& Ai = A.primitiveField();
        const tensorField& gradUi = gradU.primitiveField();
        forAll(taui, celli)
        {
            taui[celli] = fiberStress::extraStress
            (
                Ai[celli], gradUi[celli],
                eta11_, eta12_, eta23_, nuImplicit_
            );
        }

        forAll(taubf, patchi)
        {
            fvPatchSymmTensorField& taup = taubf[patchi];
            const fvPatchSymmTensorField& Ap = A.boundaryField()[patchi];
            const fvPatchTensorField& gradUp = gradU.boundaryField()[patchi];
            forAll(taup, facei)
            {
                taup[facei] = fiberStress::extraStress
                (
                    Ap[facei], gradUp[facei],
                    eta11_, eta12_, eta23_, nuImplicit_
                );
            }
        }
    }
    else
    {
        // Cellwise matrix viscosity (e.g. castroMacosko's nuMatrix): eq. 11
        // per cell, and the solver's implicit part implicitFactor*nuM
        const volScalarField* nuPtr =
            mesh_.findObject<volScalarField>(nuFieldName_);
        if (!nuPtr)
        {
            FatalErrorInFunction
                << "anisotropicViscosity " << name_ << ": the matrix"
                << " viscosity field " << nuFieldName_ << " (nuField) is not"
                << " registered (e.g. by the castroMacosko viscosityModel)"
                << exit(FatalError);
        }
        const volScalarField& nuM = *nuPtr;
        const scalar k = fieldImplicitFactor();

        scalar e11, e12, e23;

        symmTensorField& taui = tau.primitiveFieldRef();
        const symmTensorField& Ai = A.primitiveField();
        const tensorField& gradUi = gradU.primitiveField();
        forAll(taui, celli)
        {
            pipesViscosities(nuM[celli], e11, e12, e23);
            taui[celli] = fiberStress::extraStress
            (
                Ai[celli], gradUi[celli],
                e11, e12, e23, k*nuM[celli]
            );
        }

        forAll(taubf, patchi)
        {
            fvPatchSymmTensorField& taup = taubf[patchi];
            const fvPatchSymmTensorField& Ap = A.boundaryField()[patchi];
            const fvPatchTensorField& gradUp = gradU.boundaryField()[patchi];
            const fvPatchScalarField& nuMp = nuM.boundaryField()[patchi];
            forAll(taup, facei)
            {
                pipesViscosities(nuMp[facei], e11, e12, e23);
                taup[facei] = fiberStress::extraStress
                (
                    Ap[facei], gradUp[facei],
                    e11, e12, e23, k*nuMp[facei]
                );
            }
        }
    }

    if (phaseName_ != "none")
    {
        weightByPhase(tau);
    }

    // Coupled patches take the neighbour values
    tau.correctBoundaryConditions();

    storeStress(tau);

    return ttau;
}


void Foam::fv::anisotropicViscosity::storeStress
(
    const volSymmTensorField& tau
) const
{
    // A registered copy of the explicit stress (kinematic, phase-weighted),
    // for the viscous heating of the thermosetEnergy function object; the
    // momentum source itself uses the unregistered tmp, so results do not
    // change
    volSymmTensorField* storedPtr =
        mesh_.getObjectPtr<volSymmTensorField>(tauName_);

    if (!storedPtr)
    {
        storedPtr = new volSymmTensorField
        (
            IOobject
            (
                tauName_,
                mesh_.time().timeName(),
                mesh_,
                IOobject::NO_READ,
                IOobject::NO_WRITE,
                true
            ),
            tau
        );
        storedPtr->store();
    }
    else
    {
        *storedPtr = tau;
    }
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::fv::anisotropicViscosity::anisotropicViscosity
(
    const word& name,
    const word& modelType,
    const dictionary& dict,
    const fvMesh& mesh
)
:
    option(name, modelType, dict, mesh),
    AName_("A"),
    tauName_("tauFiber"),
    phaseName_("none"),
    volumeFraction_(0),
    aspectRatio_(1),
    form_(viscosityForm::printed),
    nuM_(0),
    nuImplicit_(0),
    nuImplicitSet_(false),
    nuFieldName_(),
    implicitFactor_(1),
    implicitFactorGiven_(false),
    eta11_(0),
    eta12_(0),
    eta23_(0),
    calledPlain_(false),
    calledRho_(false),
    factorLogged_(false)
{
    readCoeffs();
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

void Foam::fv::anisotropicViscosity::addSup
(
    fvMatrix<vector>& eqn,
    const label fieldi
)
{
    if (!calledPlain_)
    {
        calledPlain_ = true;
        Info<< "anisotropicViscosity " << name_ << ": adding div("
            << tauName_ << ") to the " << eqn.psi().name()
            << " equation (kinematic, addSup(eqn))" << endl;
    }

    eqn += fvc::div(tauFiber(eqn.psi()));
}


void Foam::fv::anisotropicViscosity::addSup
(
    const volScalarField& rho,
    fvMatrix<vector>& eqn,
    const label fieldi
)
{
    if (!calledRho_)
    {
        calledRho_ = true;
        Info<< "anisotropicViscosity " << name_ << ": adding div("
            << rho.name() << "*" << tauName_ << ") to the " << eqn.psi().name()
            << " equation (addSup(rho, eqn))" << endl;
    }

    tmp<volSymmTensorField> ttau = tauFiber(eqn.psi());
    ttau.ref() *= rho;
    eqn += fvc::div(ttau);
}


bool Foam::fv::anisotropicViscosity::read(const dictionary& dict)
{
    if (option::read(dict))
    {
        readCoeffs();
        return true;
    }

    return false;
}


// ************************************************************************* //
