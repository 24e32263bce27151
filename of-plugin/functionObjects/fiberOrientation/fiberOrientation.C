/*---------------------------------------------------------------------------*\
  foamfit: fiber orientation for OpenFOAM v1912
-------------------------------------------------------------------------------
License
    MIT (see the foamfit repository). Built against OpenFOAM (GPL v3).

\*---------------------------------------------------------------------------*/

#include "fiberOrientation.H"
#include "fiberEigen.H"
#include "surfaceFields.H"
#include "fvmDdt.H"
#include "fvmDiv.H"
#include "fvmSup.H"
#include "fvcDdt.H"
#include "fvcDiv.H"
#include "fvcGrad.H"
#include "fvcSurfaceIntegrate.H"
#include "addToRunTimeSelectionTable.H"

#include <cmath>

// * * * * * * * * * * * * * * Static Data Members * * * * * * * * * * * * * //

namespace Foam
{
namespace functionObjects
{
    defineTypeNameAndDebug(fiberOrientation, 0);

    addToRunTimeSelectionTable
    (
        functionObject,
        fiberOrientation,
        dictionary
    );
}
}


// * * * * * * * * * * * * * Private Member Functions  * * * * * * * * * * * //

Foam::volSymmTensorField&
Foam::functionObjects::fiberOrientation::orientationField()
{
    if (!foundObject<volSymmTensorField>(fieldName_))
    {
        volSymmTensorField* fldPtr = new volSymmTensorField
        (
            IOobject
            (
                fieldName_,
                time_.timeName(),
                mesh_,
                IOobject::MUST_READ,
                IOobject::NO_WRITE,
                true
            ),
            mesh_
        );
        fldPtr->store();

        if (fldPtr->dimensions() != dimless)
        {
            FatalErrorInFunction
                << "Orientation field " << fieldName_ << " must be"
                << " dimensionless, got " << fldPtr->dimensions()
                << exit(FatalError);
        }
    }

    volSymmTensorField& A = lookupObjectRef<volSymmTensorField>(fieldName_);

    // Written by write() (after the update), never by the solver's
    // runTime.write() (which in v1912 runs before the function objects)
    A.writeOpt() = IOobject::NO_WRITE;

    return A;
}


Foam::label Foam::functionObjects::fiberOrientation::project
(
    volSymmTensorField& A,
    scalar& minEig,
    scalar& maxTrErr
) const
{
    label nProjected = 0;
    symmTensorField& Ai = A.primitiveFieldRef();
    minEig = GREAT;
    maxTrErr = 0;

    // As foamfit's integrators (--project): states with a negative
    // eigenvalue or |tr A - 1| > 1e-12 are replaced by
    // sum_n max(l_n, 0)/s e_n e_n, s = sum_n max(l_n, 0).
    // The statistics (as statistics()) come from the same decomposition.
    forAll(Ai, celli)
    {
        const symmTensor& a = Ai[celli];
        const fiberEigen eig(a);
        const scalar drift = mag(a.xx() + a.yy() + a.zz() - 1);
        minEig = min(minEig, eig.minValue());
        maxTrErr = max(maxTrErr, mag(tr(a) - 1));
        if (eig.minValue() < 0 || drift > 1e-12)
        {
            scalar s = 0;
            for (int n = 0; n < 3; ++n)
            {
                s += max(eig.values[n], scalar(0));
            }
            if (s > 0)
            {
                Ai[celli] = eig.clippedReconstruction(s);
            }
            else
            {
                // No positive eigenvalue left (foamfit's integrators stop
                // here): fall back to the isotropic state
                Ai[celli] = symmTensor(1, 0, 0, 1, 0, 1)/3.0;
            }
            ++nProjected;
        }
    }

    A.correctBoundaryConditions();

    reduce(minEig, minOp<scalar>());
    reduce(maxTrErr, maxOp<scalar>());
    return returnReduce(nProjected, sumOp<label>());
}


Foam::symmTensor Foam::functionObjects::fiberOrientation::integrateLocal
(
    const symmTensor& A0,
    const tensor& L,
    const scalar dt,
    const label nSub
) const
{
    // Classical RK4 with the stage sums in the order of foamfit's fixed-step
    // integrator (src/numerics/integrate.rs: axpy, Scheme::Rk4)
    const scalar h = dt/nSub;
    const scalar c[4] = {1.0/6.0, 1.0/3.0, 1.0/3.0, 1.0/6.0};

    symmTensor y(A0);
    for (label step = 0; step < nSub; ++step)
    {
        symmTensor k[4];
        k[0] = model_->rate(y, L);
        for (int stage = 1; stage < 4; ++stage)
        {
            const scalar hc = (stage < 3 ? 0.5*h : h)*1.0;
            symmTensor ys(y);
            for (direction i = 0; i < symmTensor::nComponents; ++i)
            {
                ys[i] += hc*k[stage - 1][i];
            }
            k[stage] = model_->rate(ys, L);
        }
        for (int stage = 0; stage < 4; ++stage)
        {
            const scalar hc = h*c[stage];
            for (direction i = 0; i < symmTensor::nComponents; ++i)
            {
                y[i] += hc*k[stage][i];
            }
        }
    }
    return y;
}


void Foam::functionObjects::fiberOrientation::statistics
(
    const volSymmTensorField& A,
    scalar& minEig,
    scalar& maxTrErr
) const
{
    minEig = GREAT;
    maxTrErr = 0;
    for (const symmTensor& a : A.primitiveField())
    {
        minEig = min(minEig, fiberEigen(a).minValue());
        maxTrErr = max(maxTrErr, mag(tr(a) - 1));
    }
    reduce(minEig, minOp<scalar>());
    reduce(maxTrErr, maxOp<scalar>());
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::functionObjects::fiberOrientation::fiberOrientation
(
    const word& name,
    const Time& runTime,
    const dictionary& dict
)
:
    fvMeshFunctionObject(name, runTime, dict),
    fieldName_(dict.lookupOrDefault<word>("field", "A")),
    UName_("U"),
    phiName_("phi"),
    rhoName_("rho"),
    schemesField_(fieldName_),
    model_(),
    projection_(false),
    maxStrainPerSubstep_(0),
    maxCourant_(0),
    lastTimeIndex_(-1)
{
    read(dict);

    // Create and register the field now, so that fvOptions and boundary
    // conditions can look it up before the first execute()
    orientationField();
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

bool Foam::functionObjects::fiberOrientation::read(const dictionary& dict)
{
    fvMeshFunctionObject::read(dict);

    dict.readIfPresent("U", UName_);
    dict.readIfPresent("phi", phiName_);
    dict.readIfPresent("rho", rhoName_);
    schemesField_ = dict.lookupOrDefault<word>("schemesField", fieldName_);
    projection_ = dict.lookupOrDefault<Switch>("projection", false);
    maxStrainPerSubstep_ =
        dict.lookupOrDefault<scalar>("maxStrainPerSubstep", 0);
    if (!(maxStrainPerSubstep_ >= 0 && maxStrainPerSubstep_ < GREAT))
    {
        FatalIOErrorInFunction(dict)
            << "maxStrainPerSubstep must be finite and >= 0 (0: off), got "
            << maxStrainPerSubstep_ << exit(FatalIOError);
    }

    maxCourant_ = dict.lookupOrDefault<scalar>("maxCourant", 0);
    if (!(maxCourant_ >= 0 && maxCourant_ < GREAT))
    {
        FatalIOErrorInFunction(dict)
            << "maxCourant must be finite and >= 0 (0: off), got "
            << maxCourant_ << exit(FatalIOError);
    }

    model_.reset(new fiberOrientationModel(dict));

    Info<< type() << ' ' << name() << ": field " << fieldName_ << ", ";
    model_->writeSummary(Info);
    Info<< ", projection " << Switch(projection_);
    if (maxStrainPerSubstep_ > 0)
    {
        Info<< ", RK4 sub-steps of the source with maxStrainPerSubstep "
            << maxStrainPerSubstep_;
    }
    if (maxCourant_ > 0)
    {
        Info<< ", orientation cycles of at most Courant number "
            << maxCourant_;
    }
    Info<< endl;

    return true;
}


bool Foam::functionObjects::fiberOrientation::execute()
{
    volSymmTensorField& A = orientationField();

    if (time_.timeIndex() == lastTimeIndex_)
    {
        return true;
    }
    lastTimeIndex_ = time_.timeIndex();

    const volVectorField& U = lookupObject<volVectorField>(UName_);
    const surfaceScalarField& phi = lookupObject<surfaceScalarField>(phiName_);

    // fvc::grad(U) is du_j/dx_i; the model takes L_ij = du_i/dx_j.
    tmp<volTensorField> tgradU = fvc::grad(U);
    const volTensorField& gradU = tgradU();

    // Orientation sub-cycles (maxCourant): n equal cycles of transport and
    // source with the flow of this step frozen, so that A sees at most
    // maxCourant per cycle however large the flow's time step is
    const scalar deltaT = time_.deltaTValue();
    const label nCycles = orientationCycles(phi, deltaT);
    const scalar dt = deltaT/nCycles;
    const scalar relaxCoeff = relaxationFactor();

    stepLog stats;
    for (label cycle = 0; cycle < nCycles; ++cycle)
    {
        // Model rate at the cycle's old A and the current velocity gradient,
        // or with maxStrainPerSubstep the mean rate (A_end - A_old)/dt of the
        // cell's local ODE over the cycle (L frozen, RK4 sub-steps)
        volSymmTensorField::Internal R
        (
            IOobject
            (
                fieldName_ + "Rate",
                time_.timeName(),
                mesh_,
                IOobject::NO_READ,
                IOobject::NO_WRITE,
                false
            ),
            mesh_,
            dimensionedSymmTensor(dimless/dimTime, Zero)
        );
        sourceRate(A, gradU, dt, R, stats.maxSubsteps, stats.nSubstepped);

        solveTransport(A, phi, R, dt, nCycles > 1, relaxCoeff);

        // Statistics of the new A, before any projection (one
        // eigen-decomposition per cell for both); over all cycles
        scalar cycleMinEig, cycleMaxTrErr;
        if (projection_)
        {
            stats.nProjected += project(A, cycleMinEig, cycleMaxTrErr);
        }
        else
        {
            statistics(A, cycleMinEig, cycleMaxTrErr);
        }
        stats.minEig = min(stats.minEig, cycleMinEig);
        stats.maxTrErr = max(stats.maxTrErr, cycleMaxTrErr);
    }

    writeLog(A, nCycles, stats);

    return true;
}


Foam::scalar Foam::functionObjects::fiberOrientation::relaxationFactor() const
{
    // Under-relaxation only for an explicit factor below 1: fvMatrix::relax(1)
    // is not the identity (it adds a lag at inflow boundaries), and a
    // catch-all ".*" 1 in fvSolution must not break the explicit Euler
    // semantics
    scalar relaxCoeff = 0;
    if (mesh_.relaxEquation(schemesField_))
    {
        relaxCoeff = mesh_.equationRelaxationFactor(schemesField_);
        if (relaxCoeff >= 1)
        {
            relaxCoeff = 0;
        }
    }
    return relaxCoeff;
}


void Foam::functionObjects::fiberOrientation::solveTransport
(
    volSymmTensorField& A,
    const surfaceScalarField& phi,
    const volSymmTensorField::Internal& R,
    const scalar dt,
    const bool subCycled,
    const scalar relaxCoeff
) const
{
    const word divScheme("div(" + phiName_ + ',' + schemesField_ + ')');

    if (phi.dimensions() == dimVolume/dimTime)
    {
        // One cycle: the ddt scheme of fvSchemes (Euler: the update
        // documented above). Several: explicit Euler cycles of dt/n from
        // the cycle's start, as EulerDdtScheme::fvmDdt with dt/n
        fvSymmTensorMatrix AEqn
        (
            (subCycled ? cycleDdt(A, dt) : fvm::ddt(A))
          + fvm::div(phi, A, divScheme)
          - fvm::Sp(fvc::div(phi), A)
         ==
            R
        );
        if (relaxCoeff > 0)
        {
            AEqn.relax(relaxCoeff);
        }
        AEqn.solve(mesh_.solverDict(schemesField_));
    }
    else if (phi.dimensions() == dimMass/dimTime)
    {
        // (orientationCycles refuses maxCourant for a mass flux)
        const volScalarField& rho = lookupObject<volScalarField>(rhoName_);

        fvSymmTensorMatrix AEqn
        (
            fvm::ddt(rho, A)
          + fvm::div(phi, A, divScheme)
          - fvm::Sp(fvc::ddt(rho) + fvc::div(phi), A)
         ==
            rho()*R
        );
        if (relaxCoeff > 0)
        {
            AEqn.relax(relaxCoeff);
        }
        AEqn.solve(mesh_.solverDict(schemesField_));
    }
    else
    {
        FatalErrorInFunction
            << "Incompatible dimensions for phi: " << phi.dimensions()
            << nl << "Dimensions should be " << dimMass/dimTime << " or "
            << dimVolume/dimTime << exit(FatalError);
    }
}


void Foam::functionObjects::fiberOrientation::writeLog
(
    const volSymmTensorField& A,
    const label nCycles,
    const stepLog& stats
) const
{
    Log << type() << ' ' << name() << " execute: " << A.name()
        << ": min eigenvalue = " << stats.minEig
        << ", max |tr(" << A.name() << ") - 1| = " << stats.maxTrErr;

    if (projection_)
    {
        Log << ", projected cells = " << stats.nProjected;
    }

    if (maxStrainPerSubstep_ > 0)
    {
        Log << ", max substeps = " << stats.maxSubsteps
            << ", substepped cells = " << stats.nSubstepped;
    }

    if (maxCourant_ > 0)
    {
        Log << ", cycles = " << nCycles;
    }

    Log << endl;
}


Foam::label Foam::functionObjects::fiberOrientation::orientationCycles
(
    const surfaceScalarField& phi,
    const scalar deltaT
) const
{
    if (maxCourant_ <= 0)
    {
        return 1;
    }
    if (phi.dimensions() != dimVolume/dimTime)
    {
        FatalErrorInFunction
            << "maxCourant needs a volumetric flux; " << phiName_
            << " has dimensions " << phi.dimensions() << exit(FatalError);
    }

    // The Courant number as interFoam's CourantNo.H defines it
    const scalarField sumPhi
    (
        fvc::surfaceSum(mag(phi))().primitiveField()
    );
    const scalar CoMax =
        0.5*gMax(sumPhi/mesh_.V().field())*deltaT;

    // Guard against a diverged flow (also catches NaN)
    const scalar maxN = 1e4;
    const scalar ratio = CoMax/maxCourant_;
    if (!(ratio <= maxN))
    {
        FatalErrorInFunction
            << "Courant number " << CoMax << " / maxCourant " << maxCourant_
            << " would need more than " << maxN << " orientation cycles"
            << exit(FatalError);
    }
    // As for the sub-steps: no extra cycle for round-off above a whole number
    return max(label(1), label(std::ceil((1 - 1e-9)*ratio)));
}


Foam::tmp<Foam::fvSymmTensorMatrix>
Foam::functionObjects::fiberOrientation::cycleDdt
(
    const volSymmTensorField& A,
    const scalar dt
) const
{
    tmp<fvSymmTensorMatrix> tm
    (
        new fvSymmTensorMatrix(A, A.dimensions()*dimVol/dimTime)
    );
    fvSymmTensorMatrix& m = tm.ref();

    const scalar rDt = 1.0/dt;
    m.diag() = rDt*mesh_.V().field();
    m.source() = rDt*A.primitiveField()*mesh_.V().field();

    return tm;
}


void Foam::functionObjects::fiberOrientation::sourceRate
(
    const volSymmTensorField& A,
    const volTensorField& gradU,
    const scalar dt,
    volSymmTensorField::Internal& R,
    label& maxSubsteps,
    label& nSubstepped
) const
{
    const symmTensorField& Ai = A.primitiveField();
    const tensorField& gradUi = gradU.primitiveField();
    symmTensorField& Ri = R.field();

    if (maxStrainPerSubstep_ <= 0)
    {
        forAll(Ri, celli)
        {
            Ri[celli] = model_->rate(Ai[celli], gradUi[celli].T());
        }
        return;
    }

    // Guard against a mis-set s or a diverged flow (also catches NaN)
    const scalar maxN = 1e6;

    label cycleMaxSubsteps = 0;
    label cycleSubstepped = 0;
    forAll(Ri, celli)
    {
        const tensor L(gradUi[celli].T());
        const scalar ratio = dt*mag(L)/maxStrainPerSubstep_;
        if (!(ratio <= maxN))
        {
            FatalErrorInFunction
                << "Cell " << celli << ": dt |L|/maxStrainPerSubstep = "
                << ratio << " (dt " << dt << ", |L| " << mag(L)
                << ", maxStrainPerSubstep " << maxStrainPerSubstep_
                << ") would need more than " << maxN << " sub-steps"
                << exit(FatalError);
        }
        // A ratio within a relative 1e-9 above a whole number is not
        // rounded up: round-off in fvc::grad(U) (e.g. |L| = 1 + 1e-15 in
        // simple shear at dt |L|/s = 10) would otherwise give some cells
        // of a uniform flow one sub-step more than others
        const label n =
            max(label(1), label(std::ceil((1 - 1e-9)*ratio)));
        cycleMaxSubsteps = max(cycleMaxSubsteps, n);
        if (n > 1)
        {
            ++cycleSubstepped;
        }

        const symmTensor& a0 = Ai[celli];
        const symmTensor a1 = integrateLocal(a0, L, dt, n);
        symmTensor r;
        for (direction i = 0; i < symmTensor::nComponents; ++i)
        {
            r[i] = (a1[i] - a0[i])/dt;
        }
        Ri[celli] = r;
    }

    reduce(cycleMaxSubsteps, maxOp<label>());
    reduce(cycleSubstepped, sumOp<label>());
    maxSubsteps = max(maxSubsteps, cycleMaxSubsteps);
    nSubstepped = max(nSubstepped, cycleSubstepped);
}

bool Foam::functionObjects::fiberOrientation::write()
{
    if (time_.writeTime())
    {
        volSymmTensorField& A = orientationField();

        Log << type() << ' ' << name() << " write: " << A.name()
            << " at time " << time_.timeName() << endl;

        A.write();
    }

    return true;
}


// ************************************************************************* //
