/*---------------------------------------------------------------------------*\
  foamfit: fiber orientation for OpenFOAM v1912
-------------------------------------------------------------------------------
License
    MIT (see the foamfit repository). Built against OpenFOAM (GPL v3).

\*---------------------------------------------------------------------------*/

#include "thermosetEnergy.H"
#include "matrixImplicitFactor.H"
#include "surfaceFields.H"
#include "fvMatrices.H"
#include "fvmDdt.H"
#include "fvmDiv.H"
#include "fvmLaplacian.H"
#include "fvmSup.H"
#include "fvcDiv.H"
#include "fvcGrad.H"
#include "surfaceInterpolate.H"
#include "addToRunTimeSelectionTable.H"

#include <cmath>

// * * * * * * * * * * * * * * Static Data Members * * * * * * * * * * * * * //

namespace Foam
{
namespace functionObjects
{
    defineTypeNameAndDebug(thermosetEnergy, 0);

    addToRunTimeSelectionTable
    (
        functionObject,
        thermosetEnergy,
        dictionary
    );
}
}

// CODATA 2018 (exact), as foamfit's thermoset::GAS_CONSTANT
const Foam::scalar Foam::functionObjects::thermosetEnergy::RGas = 8.314462618;


// * * * * * * * * * * * * * Private Member Functions  * * * * * * * * * * * //

Foam::volScalarField& Foam::functionObjects::thermosetEnergy::field
(
    const word& fieldName,
    const dimensionSet& dims
)
{
    if (!foundObject<volScalarField>(fieldName))
    {
        volScalarField* fldPtr = new volScalarField
        (
            IOobject
            (
                fieldName,
                time_.timeName(),
                mesh_,
                IOobject::MUST_READ,
                IOobject::NO_WRITE,
                true
            ),
            mesh_
        );
        fldPtr->store();
    }

    volScalarField& fld = lookupObjectRef<volScalarField>(fieldName);

    if (fld.dimensions() != dims)
    {
        FatalErrorInFunction
            << type() << ' ' << name() << ": field " << fieldName
            << " must have dimensions " << dims << ", got "
            << fld.dimensions() << exit(FatalError);
    }

    // Written by write() (after the update), never by the solver's
    // runTime.write() (which in v1912 runs before the function objects)
    fld.writeOpt() = IOobject::NO_WRITE;

    return fld;
}


void Foam::functionObjects::thermosetEnergy::readPhase
(
    const dictionary& dict,
    const word& phaseName,
    scalar& rho,
    scalar& cp,
    scalar& lambda
) const
{
    const dictionary& d = dict.subDict(phaseName);
    rho = d.get<scalar>("rho");
    cp = d.get<scalar>("cp");
    lambda = d.get<scalar>("lambda");

    if (!(rho > 0 && cp > 0 && lambda >= 0) || !std::isfinite(rho + cp + lambda))
    {
        FatalIOErrorInFunction(d)
            << type() << ' ' << name() << ": " << phaseName
            << " needs rho > 0, cp > 0 and lambda >= 0, got rho " << rho
            << ", cp " << cp << ", lambda " << lambda << exit(FatalIOError);
    }
}


Foam::scalar Foam::functionObjects::thermosetEnergy::cureRate
(
    const scalar T,
    const scalar cure
) const
{
    // A transported cure may undershoot 0 by roundoff; fully cured: no rate
    const scalar c = Foam::max(cure, scalar(0));
    if (c >= 1)
    {
        return 0;
    }

    // Same operation order as foamfit's KamalSourour::rate
    const scalar k1 = A1_*Foam::exp(-E1_/(RGas*T));
    const scalar k2 = A2_*Foam::exp(-E2_/(RGas*T));

    return (k1 + k2*Foam::pow(c, m_))*Foam::pow(1.0 - c, n_);
}


void Foam::functionObjects::thermosetEnergy::checkFinite
(
    const scalarField& f,
    const word& what,
    const volScalarField& T,
    const volScalarField& cure
) const
{
    forAll(f, celli)
    {
        if (!std::isfinite(f[celli]))
        {
            FatalErrorInFunction
                << type() << ' ' << name() << ": " << what << " = "
                << f[celli] << " in cell " << celli << " at "
                << mesh_.C()[celli] << " (time " << time_.timeName()
                << "; " << T.name() << " = " << T[celli] << ", "
                << cure.name() << " = " << cure[celli] << ")"
                << exit(FatalError);
        }
    }
}


const Foam::surfaceScalarField&
Foam::functionObjects::thermosetEnergy::volumetricFlux() const
{
    const surfaceScalarField& phi = lookupObject<surfaceScalarField>(phiName_);
    if (phi.dimensions() != dimVolume/dimTime)
    {
        FatalErrorInFunction
            << type() << ' ' << name() << ": " << phiName_
            << " must be a volumetric flux (" << dimVolume/dimTime
            << "), got " << phi.dimensions() << exit(FatalError);
    }
    return phi;
}


Foam::tmp<Foam::volScalarField>
Foam::functionObjects::thermosetEnergy::meltFraction() const
{
    tmp<volScalarField> talpha
    (
        new volScalarField
        (
            IOobject
            (
                type() + ":alpha",
                time_.timeName(),
                mesh_,
                IOobject::NO_READ,
                IOobject::NO_WRITE,
                false
            ),
            mesh_,
            dimensionedScalar("one", dimless, 1)
        )
    );
    if (phaseName_ == "none")
    {
        return talpha;
    }

    volScalarField& alpha = talpha.ref();
    const volScalarField& alphaIn = lookupObject<volScalarField>(phaseName_);
    scalarField& a = alpha.primitiveFieldRef();
    forAll(a, celli)
    {
        a[celli] = min(max(alphaIn[celli], scalar(0)), scalar(1));
    }
    volScalarField::Boundary& abf = alpha.boundaryFieldRef();
    forAll(abf, patchi)
    {
        const fvPatchScalarField& ap = alphaIn.boundaryField()[patchi];
        forAll(abf[patchi], facei)
        {
            abf[patchi][facei] = min(max(ap[facei], scalar(0)), scalar(1));
        }
    }
    return talpha;
}


Foam::tmp<Foam::volScalarField::Internal>
Foam::functionObjects::thermosetEnergy::sourceField
(
    const word& what,
    const dimensionSet& dims
) const
{
    return tmp<volScalarField::Internal>
    (
        new volScalarField::Internal
        (
            IOobject
            (
                type() + ":" + what,
                time_.timeName(),
                mesh_,
                IOobject::NO_READ,
                IOobject::NO_WRITE,
                false
            ),
            mesh_,
            dimensionedScalar(dims, Zero)
        )
    );
}


void Foam::functionObjects::thermosetEnergy::checkState
(
    const volScalarField& T,
    const volScalarField& c
) const
{
    // exp(-E/(R T)) needs T > 0; with OpenFOAM's floating-point trapping a bad
    // T (a Celsius value, a diverged solve) would otherwise end the run in
    // exp() without naming the cell
    const scalarField& Ti = T.primitiveField();
    const scalarField& ci = c.primitiveField();
    forAll(Ti, celli)
    {
        if (!(Ti[celli] > 0 && Ti[celli] < GREAT) || !std::isfinite(ci[celli]))
        {
            FatalErrorInFunction
                << type() << ' ' << name() << ": " << T.name() << " = "
                << Ti[celli] << " (must be finite and > 0 K), " << c.name()
                << " = " << ci[celli] << " in cell " << celli << " at "
                << mesh_.C()[celli] << " (time " << time_.timeName() << ")"
                << exit(FatalError);
        }
    }
}


void Foam::functionObjects::thermosetEnergy::addViscousHeating
(
    const scalarField& alphai,
    scalarField& Q
) const
{
    const volVectorField& U = lookupObject<volVectorField>(UName_);
    tmp<volTensorField> tgradU = fvc::grad(U);
    const tensorField& gradU = tgradU().primitiveField();

    const volScalarField* nuPtr = nullptr;
    if (!nuMatrixName_.empty())
    {
        nuPtr = findObject<volScalarField>(nuMatrixName_);
        if (!nuPtr)
        {
            FatalErrorInFunction
                << type() << ' ' << name() << ": the matrix viscosity"
                << " field " << nuMatrixName_ << " is not registered"
                << " (castroMacosko viscosityModel?); give a constant"
                << " 'nu' instead" << exit(FatalError);
        }
    }
    const volSymmTensorField* tauPtr =
        findObject<volSymmTensorField>(tauFiberName_);

    // tau:D of the matrix, 2 rho nuM D:D; with the fiber stress the
    // implicit part is k nuM and tauFiber the remainder of eq. 9, k the
    // viscosity model's factor of nuMatrix (or the entry)
    const scalar k =
        !tauPtr ? scalar(1)
      : nuPtr
      ? matrixImplicitFactor::lookup
        (
            mesh_,
            nuMatrixName_,
            implicitFactorGiven_,
            implicitFactor_,
            type() + ' ' + name()
        )
      : implicitFactor_;
    forAll(Q, celli)
    {
        const symmTensor D = symm(gradU[celli]);
        const scalar nuM = nuPtr ? (*nuPtr)[celli] : nuConst_;
        Q[celli] +=
            2*alphai[celli]*rhoMelt_*k*nuM*(D && D);
        if (tauPtr)
        {
            const scalar rhoMix =
                alphai[celli]*rhoMelt_ + (1 - alphai[celli])*rhoAir_;
            Q[celli] += rhoMix*((*tauPtr)[celli] && D);
        }
    }
}


void Foam::functionObjects::thermosetEnergy::solveCure
(
    volScalarField& c,
    const surfaceScalarField& phi,
    const volScalarField::Internal& cureSource,
    const volScalarField& T
) const
{
    // Transport (advective form) and the Kamal-Sourour source
    fvScalarMatrix cureEqn
    (
        fvm::ddt(c)
      + fvm::div(phi, c, "div(" + phiName_ + ',' + cureName_ + ')')
      - fvm::Sp(fvc::div(phi), c)
     ==
        cureSource
    );
    cureEqn.solve(mesh_.solverDict(cureName_));

    // Before the clipping, which would hide a NaN
    checkFinite(c.primitiveField(), c.name(), T, c);
    scalarField& cc = c.primitiveFieldRef();
    forAll(cc, celli)
    {
        cc[celli] = min(max(cc[celli], scalar(0)), scalar(1));
    }
    c.correctBoundaryConditions();
}


void Foam::functionObjects::thermosetEnergy::solveEnergy
(
    volScalarField& T,
    const surfaceScalarField& phi,
    const volScalarField& rhoCp,
    const volScalarField& lambda,
    const volScalarField::Internal& heat,
    const volScalarField& c
) const
{
    // Eq. 8 in advective form with the mixture properties
    const surfaceScalarField rhoCpPhi
    (
        "rhoCpPhi",
        fvc::interpolate(rhoCp)*phi
    );

    fvScalarMatrix TEqn
    (
        rhoCp()*fvm::ddt(T)
      + fvm::div(rhoCpPhi, T, "div(" + phiName_ + ',' + TName_ + ')')
      - fvm::Sp(fvc::div(rhoCpPhi), T)
      - fvm::laplacian(lambda, T, "laplacian(lambda," + TName_ + ')')
     ==
        heat
    );
    TEqn.solve(mesh_.solverDict(TName_));
    checkFinite(T.primitiveField(), T.name(), T, c);
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::functionObjects::thermosetEnergy::thermosetEnergy
(
    const word& name,
    const Time& runTime,
    const dictionary& dict
)
:
    fvMeshFunctionObject(name, runTime, dict),
    TName_(dict.lookupOrDefault<word>("T", "T")),
    cureName_(dict.lookupOrDefault<word>("cure", "cure")),
    phaseName_("none"),
    phiName_("phi"),
    UName_("U"),
    nuMatrixName_(),
    nuConst_(0),
    tauFiberName_("tauFiber"),
    implicitFactor_(1),
    implicitFactorGiven_(false),
    viscousHeating_(true),
    rhoMelt_(0),
    cpMelt_(0),
    lambdaMelt_(0),
    rhoAir_(0),
    cpAir_(0),
    lambdaAir_(0),
    A1_(0),
    E1_(0),
    A2_(0),
    E2_(0),
    m_(0),
    n_(0),
    heatOfReaction_(0),
    lastTimeIndex_(-1)
{
    read(dict);

    // Create and register the fields now, so that the castroMacosko
    // viscosity model finds them from the first time step on
    field(TName_, dimTemperature);
    field(cureName_, dimless);
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

bool Foam::functionObjects::thermosetEnergy::read(const dictionary& dict)
{
    fvMeshFunctionObject::read(dict);

    phaseName_ = dict.lookupOrDefault<word>("phase", "none");
    dict.readIfPresent("phi", phiName_);
    dict.readIfPresent("U", UName_);
    dict.readIfPresent("tauFiber", tauFiberName_);
    implicitFactorGiven_ = dict.readIfPresent("implicitFactor", implicitFactor_);
    if (!implicitFactorGiven_)
    {
        implicitFactor_ = 1;
    }
    viscousHeating_ = dict.lookupOrDefault<Switch>("viscousHeating", true);

    if (dict.found("nu"))
    {
        if (dict.found("nuMatrix"))
        {
            FatalIOErrorInFunction(dict)
                << "Give either 'nuMatrix' (field name) or 'nu' (constant)"
                << exit(FatalIOError);
        }
        nuMatrixName_.clear();
        nuConst_ = dict.get<scalar>("nu");
        if (!(nuConst_ >= 0 && nuConst_ < GREAT))
        {
            FatalIOErrorInFunction(dict)
                << "nu must be finite and >= 0, got " << nuConst_
                << exit(FatalIOError);
        }
    }
    else
    {
        nuMatrixName_ = dict.lookupOrDefault<word>("nuMatrix", "nuMatrix");
    }
    if (!(implicitFactor_ >= 0 && implicitFactor_ < GREAT))
    {
        FatalIOErrorInFunction(dict)
            << "implicitFactor must be finite and >= 0, got "
            << implicitFactor_ << exit(FatalIOError);
    }

    readPhase(dict, "melt", rhoMelt_, cpMelt_, lambdaMelt_);
    if (phaseName_ != "none")
    {
        readPhase(dict, "air", rhoAir_, cpAir_, lambdaAir_);
    }

    // As foamfit's KamalSourour::validate
    const dictionary& ks = dict.subDict("kamalSourour");
    A1_ = ks.get<scalar>("A1");
    E1_ = ks.get<scalar>("E1");
    A2_ = ks.get<scalar>("A2");
    E2_ = ks.get<scalar>("E2");
    m_ = ks.get<scalar>("m");
    n_ = ks.get<scalar>("n");
    heatOfReaction_ = ks.get<scalar>("heatOfReaction");
    for
    (
        const scalar v
      : {A1_, E1_, A2_, E2_, m_, n_, heatOfReaction_}
    )
    {
        if (!(v >= 0) || !std::isfinite(v))
        {
            FatalIOErrorInFunction(ks)
                << "kamalSourour: A1, E1, A2, E2, m, n and heatOfReaction"
                << " must be finite and >= 0, got " << v
                << exit(FatalIOError);
        }
    }

    Info<< type() << ' ' << name() << ": fields " << TName_ << ", "
        << cureName_ << ", phase " << phaseName_ << ", melt (rho "
        << rhoMelt_ << ", cp " << cpMelt_ << ", lambda " << lambdaMelt_
        << ")";
    if (phaseName_ != "none")
    {
        Info<< ", air (rho " << rhoAir_ << ", cp " << cpAir_ << ", lambda "
            << lambdaAir_ << ")";
    }
    Info<< ", Kamal-Sourour (A1 " << A1_ << ", E1 " << E1_ << ", A2 " << A2_
        << ", E2 " << E2_ << ", m " << m_ << ", n " << n_
        << ", heatOfReaction " << heatOfReaction_ << "), viscous heating "
        << Switch(viscousHeating_);
    if (viscousHeating_)
    {
        if (nuMatrixName_.empty())
        {
            Info<< " (nu " << nuConst_;
        }
        else
        {
            Info<< " (nu from " << nuMatrixName_;
        }
        Info<< ", " << tauFiberName_ << " if registered, implicitFactor ";
        if (implicitFactorGiven_ || nuMatrixName_.empty())
        {
            Info<< implicitFactor_ << ")";
        }
        else
        {
            Info<< matrixImplicitFactor::objectName(nuMatrixName_) << ")";
        }
    }
    Info<< endl;

    return true;
}


bool Foam::functionObjects::thermosetEnergy::execute()
{
    volScalarField& T = field(TName_, dimTemperature);
    volScalarField& c = field(cureName_, dimless);

    if (time_.timeIndex() == lastTimeIndex_)
    {
        return true;
    }
    lastTimeIndex_ = time_.timeIndex();

    const surfaceScalarField& phi = volumetricFlux();

    // Melt fraction, clipped to [0, 1] (1 without phase), and the mixture
    // properties (linear in the phase fraction)
    tmp<volScalarField> talpha = meltFraction();
    const volScalarField& alpha = talpha();
    const dimensionSet dimRhoCp(dimEnergy/dimVolume/dimTemperature);
    const dimensionSet dimLambda(dimPower/dimLength/dimTemperature);
    const volScalarField rhoCp
    (
        "rhoCp",
        alpha*dimensionedScalar("rhoCpMelt", dimRhoCp, rhoMelt_*cpMelt_)
      + (1 - alpha)*dimensionedScalar("rhoCpAir", dimRhoCp, rhoAir_*cpAir_)
    );
    const volScalarField lambda
    (
        "lambda",
        alpha*dimensionedScalar("lambdaMelt", dimLambda, lambdaMelt_)
      + (1 - alpha)*dimensionedScalar("lambdaAir", dimLambda, lambdaAir_)
    );

    // Cure rate at the old T and cure (explicit source)
    checkState(T, c);
    const scalarField& Ti = T.primitiveField();
    const scalarField& ci = c.primitiveField();
    const scalarField& alphai = alpha.primitiveField();
    scalarField rate(mesh_.nCells());
    forAll(rate, celli)
    {
        rate[celli] = cureRate(Ti[celli], ci[celli]);
    }

    tmp<volScalarField::Internal> tcureSource =
        sourceField("cureSource", dimless/dimTime);
    // Checked before the solves (without floating-point trapping, e.g.
    // FOAM_SIGFPE=false, a non-finite source would otherwise reach the solver)
    checkFinite(rate, "cure rate", T, c);
    tcureSource.ref().field() = alphai*rate;

    // Heat sources [W/m3]: cure exotherm and viscous heating
    tmp<volScalarField::Internal> theat =
        sourceField("heat", dimPower/dimVolume);
    scalarField& Q = theat.ref().field();
    Q = alphai*rhoMelt_*heatOfReaction_*rate;
    if (viscousHeating_)
    {
        addViscousHeating(alphai, Q);
    }
    checkFinite(Q, "heat source", T, c);

    solveCure(c, phi, tcureSource(), T);
    solveEnergy(T, phi, rhoCp, lambda, theat(), c);

    Log << type() << ' ' << name() << " execute: " << T.name()
        << ": min = " << gMin(T.primitiveField())
        << ", max = " << gMax(T.primitiveField())
        << "; " << c.name() << ": min = " << gMin(c.primitiveField())
        << ", max = " << gMax(c.primitiveField()) << endl;

    return true;
}


bool Foam::functionObjects::thermosetEnergy::write()
{
    if (time_.writeTime())
    {
        volScalarField& T = field(TName_, dimTemperature);
        volScalarField& c = field(cureName_, dimless);

        Log << type() << ' ' << name() << " write: " << T.name() << ", "
            << c.name() << " at time " << time_.timeName() << endl;

        T.write();
        c.write();
    }

    return true;
}


// ************************************************************************* //
