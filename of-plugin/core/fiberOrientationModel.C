/*---------------------------------------------------------------------------*\
  foamfit: fiber orientation for OpenFOAM v1912
-------------------------------------------------------------------------------
License
    MIT (see the foamfit repository). Built against OpenFOAM (GPL v3).

\*---------------------------------------------------------------------------*/

#include "fiberOrientationModel.H"
#include "fiberTensorOps.H"
#include "error.H"

#include <cctype>
#include <cmath>

using namespace Foam::fiberOps;

// * * * * * * * * * * * * * * Static Data Members * * * * * * * * * * * * * //

const Foam::scalar Foam::fiberOrientationModel::noFlowShearRate = 1e-100;

// The one table of model names: the name foamfit writes and the summary
// prints, then every spelling modelTypeFromName accepts, in lower case
// (matched case-insensitively). foamfit's src/openfoam/plugin.rs has the same
// table; tests/plugin_contract.rs checks both against each other through
// foamfitFiberRates -models.
const Foam::fiberOrientationModel::nameEntry
Foam::fiberOrientationModel::modelNames[] =
{
    { modelType::Jeffery, "Jeffery", { "jeffery", nullptr, nullptr } },
    { modelType::FT, "FT", { "ft", "folgar-tucker", "folgartucker" } },
    { modelType::RSC, "RSC", { "rsc", nullptr, nullptr } },
    { modelType::ARD_RSC, "ARD-RSC", { "ard-rsc", "ardrsc", "ard_rsc" } },
    { modelType::MRD, "MRD", { "mrd", nullptr, nullptr } },
    { modelType::iARD_RPR, "iARD-RPR", { "iard-rpr", "iardrpr", "iard_rpr" } },
    { modelType::pARD_RPR, "pARD-RPR", { "pard-rpr", "pardrpr", "pard_rpr" } },
};

const int Foam::fiberOrientationModel::nModelNames =
    sizeof(modelNames)/sizeof(modelNames[0]);


// * * * * * * * * * * * * * * * Local Functions * * * * * * * * * * * * * * //

namespace
{

const Foam::symmTensor unitTensor(1, 0, 0, 1, 0, 1);

// W.A - A.W + xi (D.A + A.D - 2 Q)
inline Foam::symmTensor jefferyWith
(
    const Foam::symmTensor& A,
    const double W[3][3],
    const Foam::symmTensor& D,
    const double xi,
    const Foam::symmTensor& Q
)
{
    const Foam::symmTensor rot = productPlusTranspose(W, A);
    double d[3][3];
    full(D, d);
    const Foam::symmTensor stretch =
        sub(productPlusTranspose(d, A), scale(Q, 2.0));
    return add(rot, scale(stretch, xi));
}

} // End anonymous namespace


// * * * * * * * * * * * * * Static Member Functions * * * * * * * * * * * * //

Foam::List<Foam::fiberOrientationModel::modelType>
Foam::fiberOrientationModel::modelTypes()
{
    List<modelType> models(nModelNames);
    forAll(models, i)
    {
        models[i] = modelNames[i].model;
    }
    return models;
}


Foam::wordList Foam::fiberOrientationModel::modelTypeSpellings
(
    const modelType model
)
{
    wordList spellings;
    for (const nameEntry& e : modelNames)
    {
        if (e.model == model)
        {
            for (const char* s : e.spellings)
            {
                if (s)
                {
                    spellings.append(word(s));
                }
            }
        }
    }
    return spellings;
}


Foam::fiberOrientationModel::modelType
Foam::fiberOrientationModel::modelTypeFromName(const word& name)
{
    std::string lower(name);
    for (char& c : lower)
    {
        c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    }
    for (const nameEntry& e : modelNames)
    {
        for (const char* s : e.spellings)
        {
            if (s && lower == s)
            {
                return e.model;
            }
        }
    }

    std::string valid;
    for (const nameEntry& e : modelNames)
    {
        valid += ' ';
        valid += e.name;
    }
    FatalErrorInFunction
        << "Unknown fiber orientation model '" << name << "'" << nl
        << "    Valid models:" << valid.c_str() << " (case-insensitive)"
        << exit(FatalError);

    return modelType::FT;
}


Foam::word Foam::fiberOrientationModel::modelTypeName(const modelType model)
{
    for (const nameEntry& e : modelNames)
    {
        if (e.model == model)
        {
            return e.name;
        }
    }
    return "unknown";
}


bool Foam::fiberOrientationModel::usesCI(const modelType model)
{
    return
        model == modelType::FT || model == modelType::RSC
     || model == modelType::MRD || model == modelType::iARD_RPR
     || model == modelType::pARD_RPR;
}


bool Foam::fiberOrientationModel::usesKappa(const modelType model)
{
    return model == modelType::RSC || model == modelType::ARD_RSC;
}


bool Foam::fiberOrientationModel::usesB(const modelType model)
{
    return model == modelType::ARD_RSC;
}


bool Foam::fiberOrientationModel::usesD(const modelType model)
{
    return model == modelType::MRD;
}


bool Foam::fiberOrientationModel::usesCM(const modelType model)
{
    return model == modelType::iARD_RPR;
}


bool Foam::fiberOrientationModel::usesOmega(const modelType model)
{
    return model == modelType::pARD_RPR;
}


bool Foam::fiberOrientationModel::usesRPR(const modelType model)
{
    return model == modelType::iARD_RPR || model == modelType::pARD_RPR;
}


Foam::scalar Foam::fiberOrientationModel::shapeFactor(const scalar r)
{
    const double r2 = r*r;
    return (r2 - 1.0)/(r2 + 1.0);
}


Foam::symmTensor Foam::fiberOrientationModel::spectralContraction
(
    const fiberEigen& eig,
    const FixedList<scalar, 3>& weights,
    const symmTensor& B
)
{
    double r[6] = {0, 0, 0, 0, 0, 0};
    for (int n = 0; n < 3; ++n)
    {
        const vector& v = eig.vectors[n];
        double bvv = 0.0;
        for (int s = 0; s < 6; ++s)
        {
            const int i = pairs[s][0];
            const int j = pairs[s][1];
            const double f = (i == j) ? 1.0 : 2.0;
            bvv += f*B[s]*v[i]*v[j];
        }
        const double c = weights[n]*bvv;
        for (int s = 0; s < 6; ++s)
        {
            r[s] += c*v[pairs[s][0]]*v[pairs[s][1]];
        }
    }
    return symmTensor(r[0], r[1], r[2], r[3], r[4], r[5]);
}


Foam::symmTensor Foam::fiberOrientationModel::rscTerm
(
    const fiberEigen& eig,
    const symmTensor& A4B,
    const symmTensor& B,
    const scalar kappa
)
{
    if (kappa == 1.0)
    {
        return A4B;
    }
    static const FixedList<scalar, 3> ones(1.0);
    const symmTensor L4B = spectralContraction(eig, eig.values, B);
    const symmTensor M4X = spectralContraction(eig, ones, A4B);
    return add(A4B, scale(sub(L4B, M4X), 1.0 - kappa));
}


Foam::symmTensor Foam::fiberOrientationModel::ardTerm
(
    const fiberEigen& eig,
    const symmTensor& A,
    const symmTensor& C,
    const symmTensor& A4C,
    const scalar kappa
)
{
    static const FixedList<scalar, 3> ones(1.0);

    const double k1 = 1.0 - kappa;

    // 2[C - (1-kappa) M4:C]
    const symmTensor t1 =
        scale(sub(C, scale(spectralContraction(eig, ones, C), k1)), 2.0);

    // -2 kappa tr(C) A
    const symmTensor t2 = scale(A, -2.0*kappa*trace(C));

    // -5 (C.A + A.C)
    double c[3][3];
    full(C, c);
    const symmTensor t3 = scale(productPlusTranspose(c, A), -5.0);

    // 10 [A4 + (1-kappa)(L4 - M4:A4)]:C
    const symmTensor t4 = scale(rscTerm(eig, A4C, C, kappa), 10.0);

    return add(add(add(t1, t2), t3), t4);
}


Foam::symmTensor Foam::fiberOrientationModel::principalTensor
(
    const fiberEigen& eig,
    const FixedList<scalar, 3>& w,
    const scalar s
)
{
    double r[6] = {0, 0, 0, 0, 0, 0};
    for (int n = 0; n < 3; ++n)
    {
        const vector& v = eig.vectors[n];
        const double c = s*w[n];
        for (int k = 0; k < 6; ++k)
        {
            r[k] += c*v[pairs[k][0]]*v[pairs[k][1]];
        }
    }
    return symmTensor(r[0], r[1], r[2], r[3], r[4], r[5]);
}


Foam::symmTensor Foam::fiberOrientationModel::rprCorrect
(
    const fiberEigen& eig,
    const symmTensor& R,
    const scalar alpha,
    const scalar beta
)
{
    if (alpha == 0.0)
    {
        return R;
    }

    // Eigenvalue rates of R in the principal axes of A
    double ld[3];
    for (int n = 0; n < 3; ++n)
    {
        const vector& v = eig.vectors[n];
        double s = 0.0;
        for (int k = 0; k < 6; ++k)
        {
            const int i = pairs[k][0];
            const int j = pairs[k][1];
            const double f = (i == j) ? 1.0 : 2.0;
            s += f*R[k]*v[i]*v[j];
        }
        ld[n] = s;
    }

    // Intrinsic orientation kinetics (Tseng, Chang & Hsu 2013)
    FixedList<scalar, 3> iok;
    iok[0] = alpha*(ld[0] - beta*(ld[0]*ld[0] + 2.0*ld[1]*ld[2]));
    iok[1] = alpha*(ld[1] - beta*(ld[1]*ld[1] + 2.0*ld[0]*ld[2]));
    iok[2] = alpha*(ld[2] - beta*(ld[2]*ld[2] + 2.0*ld[0]*ld[1]));

    return sub(R, principalTensor(eig, iok, 1.0));
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::fiberOrientationModel::fiberOrientationModel
(
    const modelType model,
    const scalar xi,
    const scalar CI,
    const scalar kappa,
    const FixedList<scalar, 5>& b,
    const FixedList<scalar, 3>& D,
    const scalar CM,
    const scalar Omega,
    const scalar alpha,
    const scalar beta
)
:
    model_(model),
    xi_(xi),
    CI_(CI),
    kappa_(kappa),
    b_(b),
    D_(D),
    CM_(CM),
    Omega_(Omega),
    alpha_(alpha),
    beta_(beta)
{
    validate();
}


Foam::fiberOrientationModel::fiberOrientationModel(const dictionary& dict)
:
    model_(modelTypeFromName(dict.get<word>("model"))),
    xi_(0),
    CI_(0),
    kappa_(1),
    b_(scalar(0)),
    D_(scalar(1)),
    CM_(0),
    Omega_(0.5),
    alpha_(0),
    beta_(0)
{
    const bool hasR = dict.found("aspectRatio");
    const bool hasXi = dict.found("xi");
    if (hasR == hasXi)
    {
        FatalIOErrorInFunction(dict)
            << "Give exactly one of 'aspectRatio' (effective aspect ratio)"
            << " or 'xi' (shape factor)" << exit(FatalIOError);
    }
    if (hasR)
    {
        const scalar r = dict.get<scalar>("aspectRatio");
        if (!(std::isfinite(r) && r >= 1))
        {
            FatalIOErrorInFunction(dict)
                << "aspectRatio must be finite and >= 1, got " << r
                << exit(FatalIOError);
        }
        xi_ = shapeFactor(r);
    }
    else
    {
        xi_ = dict.get<scalar>("xi");
    }

    if (usesCI(model_))
    {
        CI_ = dict.get<scalar>("CI");
    }
    if (usesKappa(model_))
    {
        kappa_ = dict.get<scalar>("kappa");
    }
    if (usesB(model_))
    {
        b_ = dict.get<FixedList<scalar, 5>>("b");
    }
    if (usesD(model_))
    {
        D_ = dict.get<FixedList<scalar, 3>>("D");
    }
    if (usesCM(model_))
    {
        CM_ = dict.get<scalar>("CM");
    }
    if (usesOmega(model_))
    {
        Omega_ = dict.get<scalar>("Omega");
    }
    if (usesRPR(model_))
    {
        alpha_ = dict.lookupOrDefault<scalar>("alpha", 0);
        beta_ = dict.lookupOrDefault<scalar>("beta", 0);
    }

    validate();
}


// * * * * * * * * * * * * Private Member Functions  * * * * * * * * * * * * //

void Foam::fiberOrientationModel::validate() const
{
    if (!(std::isfinite(xi_) && xi_ >= -1 && xi_ <= 1))
    {
        FatalErrorInFunction
            << "Shape factor xi must be in [-1, 1], got " << xi_
            << exit(FatalError);
    }
    if (usesCI(model_) && !(std::isfinite(CI_) && CI_ >= 0))
    {
        FatalErrorInFunction
            << "Interaction coefficient CI must be finite and >= 0, got "
            << CI_ << exit(FatalError);
    }
    if (usesKappa(model_) && !(kappa_ > 0 && kappa_ <= 1))
    {
        FatalErrorInFunction
            << "Strain reduction factor kappa must be in (0, 1], got "
            << kappa_ << exit(FatalError);
    }
    if (model_ == modelType::ARD_RSC)
    {
        forAll(b_, i)
        {
            if (!std::isfinite(b_[i]))
            {
                FatalErrorInFunction
                    << "ARD coefficient b" << i + 1 << " must be finite, got "
                    << b_[i] << exit(FatalError);
            }
        }
    }
    if (usesD(model_))
    {
        forAll(D_, i)
        {
            if (!(std::isfinite(D_[i]) && D_[i] >= 0))
            {
                FatalErrorInFunction
                    << "MRD anisotropy factor D" << i + 1
                    << " must be finite and >= 0, got " << D_[i]
                    << exit(FatalError);
            }
        }
    }
    if (usesCM(model_) && !(CM_ >= 0 && CM_ <= 1))
    {
        FatalErrorInFunction
            << "iARD coefficient CM must be in [0, 1], got " << CM_
            << exit(FatalError);
    }
    if (usesOmega(model_) && !(Omega_ >= 0 && Omega_ <= 1))
    {
        FatalErrorInFunction
            << "pARD coefficient Omega must be in [0, 1], got " << Omega_
            << exit(FatalError);
    }
    if (usesRPR(model_))
    {
        if (!(alpha_ >= 0 && alpha_ < 1))
        {
            FatalErrorInFunction
                << "RPR coefficient alpha must be in [0, 1), got " << alpha_
                << exit(FatalError);
        }
        if (!(std::isfinite(beta_) && beta_ >= 0))
        {
            FatalErrorInFunction
                << "RPR coefficient beta must be finite and >= 0, got "
                << beta_ << exit(FatalError);
        }
    }
}


Foam::symmTensor Foam::fiberOrientationModel::diffusionTensor
(
    const fiberEigen& eig,
    const symmTensor& D
) const
{
    switch (model_)
    {
        case modelType::MRD:
        {
            return principalTensor(eig, D_, CI_);
        }
        case modelType::iARD_RPR:
        {
            // CI (I - CM D.D/||D.D||), ||X|| = sqrt(X:X/2)
            const symmTensor D2 = dotSym(D, D);
            const double norm = std::sqrt(0.5*ddot(D2, D2));
            return scale(sub(unitTensor, scale(D2, CM_/norm)), CI_);
        }
        case modelType::pARD_RPR:
        {
            FixedList<scalar, 3> w;
            w[0] = 1.0;
            w[1] = Omega_;
            w[2] = 1.0 - Omega_;
            return principalTensor(eig, w, CI_);
        }
        default:
            break;
    }
    return symmTensor::zero;
}


Foam::symmTensor Foam::fiberOrientationModel::ardDiffusion
(
    const symmTensor& A,
    const fiberTensor4& A4,
    const fiberEigen& eig,
    const symmTensor& D,
    const scalar gd
) const
{
    // Rotary diffusion tensor, eq. 16
    const symmTensor C =
        add
        (
            add
            (
                add
                (
                    add(scale(unitTensor, b_[0]), scale(A, b_[1])),
                    scale(dotSym(A, A), b_[2])
                ),
                scale(D, b_[3]/gd)
            ),
            scale(dotSym(D, D), b_[4]/(gd*gd))
        );

    const symmTensor A4C = A4.ddot(C);

    return scale(ardTerm(eig, A, C, A4C, kappa_), gd);
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

Foam::symmTensor Foam::fiberOrientationModel::rate
(
    const symmTensor& A,
    const tensor& L,
    symmTensor& A4D
) const
{
    // Kinematics: D = (L + L^T)/2, W = (L - L^T)/2, gd = sqrt(2 D:D)
    const symmTensor D = symmPart(L);
    double W[3][3];
    for (int i = 0; i < 3; ++i)
    {
        for (int j = 0; j < 3; ++j)
        {
            W[i][j] = 0.5*(L[3*i + j] - L[3*j + i]);
        }
    }
    const double gd = std::sqrt(2.0*ddot(D, D));

    const fiberTensor4 A4 = IBOF5::A4homogeneous(A);
    A4D = A4.ddot(D);

    switch (model_)
    {
        case modelType::Jeffery:
        {
            return jefferyWith(A, W, D, xi_, A4D);
        }

        case modelType::FT:
        {
            const symmTensor jeff = jefferyWith(A, W, D, xi_, A4D);
            if (gd < noFlowShearRate)
            {
                return jeff;
            }
            const symmTensor diffusion =
                scale(sub(unitTensor, scale(A, 3.0)), 2.0*CI_*gd);
            return add(jeff, diffusion);
        }

        case modelType::RSC:
        {
            const fiberEigen eig(A);
            const symmTensor Q = rscTerm(eig, A4D, D, kappa_);
            const symmTensor jeff = jefferyWith(A, W, D, xi_, Q);
            if (gd < noFlowShearRate)
            {
                return jeff;
            }
            const symmTensor diffusion =
                scale(sub(unitTensor, scale(A, 3.0)), 2.0*kappa_*CI_*gd);
            return add(jeff, diffusion);
        }

        case modelType::ARD_RSC:
        {
            const fiberEigen eig(A);
            const symmTensor Q = rscTerm(eig, A4D, D, kappa_);
            const symmTensor jeff = jefferyWith(A, W, D, xi_, Q);
            if (gd < noFlowShearRate)
            {
                return jeff;
            }
            return add(jeff, ardDiffusion(A, A4, eig, D, gd));
        }

        case modelType::MRD:
        case modelType::iARD_RPR:
        case modelType::pARD_RPR:
        {
            const fiberEigen eig(A);
            const symmTensor jeff = jefferyWith(A, W, D, xi_, A4D);
            symmTensor R = jeff;
            if (gd >= noFlowShearRate)
            {
                const symmTensor C = diffusionTensor(eig, D);
                const symmTensor A4C = A4.ddot(C);
                R = add(jeff, scale(ardTerm(eig, A, C, A4C, 1.0), gd));
            }
            // MRD has no RPR (its alpha_, if given, is ignored as in the Rust)
            return usesRPR(model_) ? rprCorrect(eig, R, alpha_, beta_) : R;
        }
    }

    return symmTensor::zero;
}


Foam::symmTensor Foam::fiberOrientationModel::rate
(
    const symmTensor& A,
    const tensor& L
) const
{
    symmTensor A4D;
    return rate(A, L, A4D);
}


void Foam::fiberOrientationModel::writeSummary(Ostream& os) const
{
    os  << "model " << modelTypeName(model_) << ", xi " << xi_;
    if (usesCI(model_))
    {
        os  << ", CI " << CI_;
    }
    if (usesKappa(model_))
    {
        os  << ", kappa " << kappa_;
    }
    if (model_ == modelType::ARD_RSC)
    {
        os  << ", b " << b_;
    }
    if (usesD(model_))
    {
        os  << ", D " << D_;
    }
    if (usesCM(model_))
    {
        os  << ", CM " << CM_;
    }
    if (usesOmega(model_))
    {
        os  << ", Omega " << Omega_;
    }
    if (usesRPR(model_))
    {
        os  << ", alpha " << alpha_ << ", beta " << beta_;
    }
    os  << ", closure IBOF5";
}


// ************************************************************************* //
