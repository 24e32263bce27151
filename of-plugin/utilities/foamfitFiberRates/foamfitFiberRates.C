/*---------------------------------------------------------------------------*\
  foamfit: fiber orientation for OpenFOAM v1912
-------------------------------------------------------------------------------
License
    MIT (see the foamfit repository). Built against OpenFOAM (GPL v3).

Application
    foamfitFiberRates

Description
    Evaluates the plugin's fiber numerics at given points, for comparison
    with foamfit's Rust implementation (tests/plugin_rates.rs,
    tests/plugin_contract.rs): the code the fiberOrientation function object
    (Foam::IBOF5, Foam::fiberOrientationModel) and the anisotropicViscosity
    fvOption (Foam::fiberStress) run.

    Rates (default): input lines of 31 fields
    \verbatim
        model aspectRatio CI kappa b1 b2 b3 b4 b5 CM D1 D2 D3 Omega alpha beta
            Axx Axy Axz Ayy Ayz Azz
            L11 L12 L13 L21 L22 L23 L31 L32 L33
    \endverbatim
    model by any name fiberOrientationModel accepts (case-insensitive);
    aspectRatio is the effective one (xi = (r^2-1)/(r^2+1)); parameters a
    model does not use are ignored; L is row-major, L_ij = du_i/dx_j. The
    older 24-field lines (without CM ... beta) are still read, with
    D = (1 1 1), CM 0, Omega 0.5, alpha = beta = 0. Output: 12 numbers per
    point, the IBOF5 contraction A4(A):D (the plain closure,
    IBOF5::contract), then the model rate DA/Dt (the models use the closure
    homogeneous of degree one, identical at tr(A) = 1); symmTensor order
    xx xy xz yy yz zz.

    Stress (-stress): input lines of 20 fields
    \verbatim
        viscosityForm volumeFraction aspectRatio nu nuImplicit
            Axx Axy Axz Ayy Ayz Azz  L11 ... L33
    \endverbatim
    (the geometric aspect ratio of eq. 11, kinematic viscosities). Output: 9
    numbers per point, eta11 eta12 eta23 of eq. 11 in that form, then the
    fvOption's explicit stress tau(A, D) - 2 nuImplicit dev(D)
    (fiberStress::extraStress with grad(U) = L^T).

    Names (-models): one line per model of the name table, the name foamfit
    writes followed by every accepted spelling in lower case. (-model WORD
    ...): for each WORD, the model a fiberOrientation dictionary with
    "model WORD;" selects, by its canonical name (a FatalError for an
    unknown name).

    Numbers are written in full double precision (%.17g); a header line
    starts with '#'; empty lines and lines starting with '#' are skipped.

Usage
    \verbatim
        WM_PROJECT_DIR=/usr/share/openfoam foamfitFiberRates [-stress]
            [INPUT|- [OUTPUT]]
        foamfitFiberRates -models
        foamfitFiberRates -model WORD...
    \endverbatim
    (libOpenFOAM reads etc/controlDict at load time, hence WM_PROJECT_DIR.)

    Exit status 0 on success, 1 on a malformed line (with its number) or an
    unknown model name, 2 on a usage error.

\*---------------------------------------------------------------------------*/

#include "fiberOrientationModel.H"
#include "fiberStress.H"
#include "fiberTensorOps.H"
#include "dictionary.H"
#include "IStringStream.H"

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

using namespace Foam;

namespace
{

void usage(std::ostream& os)
{
    os  << "usage: foamfitFiberRates [-stress] [INPUT|- [OUTPUT]]\n"
        << "       foamfitFiberRates -models\n"
        << "       foamfitFiberRates -model WORD...\n"
        << "  rate lines: model aspectRatio CI kappa b1..b5 "
        << "CM D1 D2 D3 Omega alpha beta "
        << "Axx Axy Axz Ayy Ayz Azz L11 L12 L13 L21 L22 L23 L31 L32 L33\n"
        << "  (or the 24-field form without CM .. beta)\n"
        << "  -> A4:D (6 components) then DA/Dt (6 components)\n"
        << "  stress lines: viscosityForm volumeFraction aspectRatio nu "
        << "nuImplicit Axx..Azz L11..L33\n"
        << "  -> eta11 eta12 eta23 then tau - 2 nuImplicit dev(D) "
        << "(6 components)\n";
}

bool parseNumber(const std::string& s, double& x)
{
    const char* begin = s.c_str();
    char* end = nullptr;
    errno = 0;
    x = std::strtod(begin, &end);
    return end != begin && *end == '\0' && errno != ERANGE;
}

void writeNumbers(std::FILE* out, const double* v, const int n, const bool last)
{
    for (int k = 0; k < n; ++k)
    {
        std::fprintf(out, (last && k == n - 1) ? "%.17g\n" : "%.17g ", v[k]);
    }
}

//- The white-space separated fields of a line
std::vector<std::string> split(const std::string& line)
{
    std::istringstream ls(line);
    std::vector<std::string> tok;
    std::string t;
    while (ls >> t)
    {
        tok.push_back(t);
    }
    return tok;
}

//- Fields first.. of tok as numbers into v; false (with a message naming
//  the line and field) if one is not a number
bool parseFields
(
    const std::vector<std::string>& tok,
    const size_t first,
    const long lineNo,
    double* v
)
{
    for (size_t k = first; k < tok.size(); ++k)
    {
        if (!parseNumber(tok[k], v[k - first]))
        {
            std::cerr << "foamfitFiberRates: line " << lineNo << ": field "
                << k + 1 << " '" << tok[k] << "' is not a number\n";
            return false;
        }
    }
    return true;
}

//- The row-major L_ij of nine numbers
tensor velocityGradient(const double* v)
{
    return tensor(v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7], v[8]);
}

//- One rate point: A4:D and DA/Dt; false on a malformed line
bool ratePoint
(
    const std::vector<std::string>& tok,
    const long lineNo,
    std::FILE* out
)
{
    if (tok.size() != 31 && tok.size() != 24)
    {
        std::cerr << "foamfitFiberRates: line " << lineNo << ": expected 31"
            << " (or 24) fields, got " << tok.size() << '\n';
        return false;
    }
    double v[30];
    if (!parseFields(tok, 1, lineNo, v))
    {
        return false;
    }

    const fiberOrientationModel::modelType type =
        fiberOrientationModel::modelTypeFromName(word(tok[0]));
    FixedList<scalar, 5> b;
    for (int k = 0; k < 5; ++k)
    {
        b[k] = v[3 + k];
    }
    // The new families' parameters (31-field lines) or their defaults
    const bool full = (tok.size() == 31);
    const int o = full ? 15 : 8;
    FixedList<scalar, 3> D(scalar(1));
    scalar CM = 0, Omega = 0.5, alpha = 0, beta = 0;
    if (full)
    {
        CM = v[8];
        D[0] = v[9];
        D[1] = v[10];
        D[2] = v[11];
        Omega = v[12];
        alpha = v[13];
        beta = v[14];
    }
    typedef fiberOrientationModel fom;
    const fiberOrientationModel model
    (
        type,
        fom::shapeFactor(v[0]),
        fom::usesCI(type) ? v[1] : 0.0,
        fom::usesKappa(type) ? v[2] : 1.0,
        b,
        D,
        CM,
        Omega,
        alpha,
        beta
    );

    const symmTensor A(v[o], v[o + 1], v[o + 2], v[o + 3], v[o + 4], v[o + 5]);
    const tensor L(velocityGradient(v + o + 6));

    // The plain closure contraction A4(A):D, D = (L + L^T)/2
    const symmTensor A4D = IBOF5::contract(A, fiberOps::symmPart(L));
    const symmTensor R = model.rate(A, L);

    writeNumbers(out, A4D.v_, 6, false);
    writeNumbers(out, R.v_, 6, true);
    return true;
}

//- One stress point: eta11 eta12 eta23 and the explicit fiber stress
bool stressPoint
(
    const std::vector<std::string>& tok,
    const long lineNo,
    std::FILE* out
)
{
    if (tok.size() != 20)
    {
        std::cerr << "foamfitFiberRates: line " << lineNo << ": expected 20"
            << " fields, got " << tok.size() << '\n';
        return false;
    }
    if (!fiberStress::viscosityFormNames.found(word(tok[0])))
    {
        std::cerr << "foamfitFiberRates: line " << lineNo << ": unknown"
            << " viscosityForm '" << tok[0] << "'\n";
        return false;
    }
    double v[19];
    if (!parseFields(tok, 1, lineNo, v))
    {
        return false;
    }

    const fiberStress::viscosityForm form =
        fiberStress::viscosityFormNames[word(tok[0])];
    double eta[3];
    fiberStress::directionalViscosities
    (
        form, v[2], v[0], v[1], eta[0], eta[1], eta[2]
    );
    const symmTensor A(v[4], v[5], v[6], v[7], v[8], v[9]);
    const tensor L(velocityGradient(v + 10));
    const symmTensor tau =
        fiberStress::extraStress(A, L.T(), eta[0], eta[1], eta[2], v[3]);

    writeNumbers(out, eta, 3, false);
    writeNumbers(out, tau.v_, 6, true);
    return true;
}

//- The name table: canonical name, then every accepted spelling
void listModels()
{
    for (const auto model : fiberOrientationModel::modelTypes())
    {
        std::cout << fiberOrientationModel::modelTypeName(model);
        for (const word& s : fiberOrientationModel::modelTypeSpellings(model))
        {
            std::cout << ' ' << s;
        }
        std::cout << '\n';
    }
}

//- The canonical name of the model a fiberOrientation dictionary with
//  "model name;" selects (every parameter given, so that any model builds)
void selectModel(const std::string& name)
{
    IStringStream is
    (
        "aspectRatio 10; CI 0.01; kappa 0.5; b (0 0 0 0 0); D (1 0.5 0.1);"
        " CM 0.5; Omega 0.5;"
    );
    dictionary dict(is);
    dict.add("model", word(name));
    const fiberOrientationModel model(dict);
    std::cout << fiberOrientationModel::modelTypeName(model.model()) << '\n';
}

//- Evaluates every point of in (ratePoint or stressPoint) into out;
//  the exit status
int evaluatePoints(std::istream& in, std::FILE* out, const bool stress)
{
    std::fprintf
    (
        out,
        stress
      ? "# eta11 eta12 eta23 tau_xx tau_xy tau_xz tau_yy tau_yz tau_zz\n"
      : "# A4D_xx A4D_xy A4D_xz A4D_yy A4D_yz A4D_zz"
        " rate_xx rate_xy rate_xz rate_yy rate_yz rate_zz\n"
    );

    std::string line;
    long lineNo = 0;
    long nPoints = 0;
    while (std::getline(in, line))
    {
        ++lineNo;
        const std::vector<std::string> tok = split(line);
        if (tok.empty() || tok[0][0] == '#')
        {
            continue;
        }
        const bool ok =
            stress
          ? stressPoint(tok, lineNo, out)
          : ratePoint(tok, lineNo, out);
        if (!ok)
        {
            return 1;
        }
        ++nPoints;
    }
    std::fflush(out);
    std::cerr << "foamfitFiberRates: " << nPoints << " points\n";
    return 0;
}

bool isHelp(const char* arg)
{
    return
        !std::strcmp(arg, "-h") || !std::strcmp(arg, "-help")
     || !std::strcmp(arg, "--help");
}

} // End anonymous namespace


int main(int argc, char* argv[])
{
    if (argc > 1 && isHelp(argv[1]))
    {
        usage(std::cout);
        return 0;
    }
    if (argc > 1 && !std::strcmp(argv[1], "-models"))
    {
        listModels();
        return 0;
    }
    if (argc > 1 && !std::strcmp(argv[1], "-model"))
    {
        for (int i = 2; i < argc; ++i)
        {
            selectModel(argv[i]);
        }
        return 0;
    }

    const bool stress = argc > 1 && !std::strcmp(argv[1], "-stress");
    const int first = stress ? 2 : 1;
    if (argc > first + 2)
    {
        usage(std::cerr);
        return 2;
    }

    std::ifstream inFile;
    if (argc > first && std::strcmp(argv[first], "-") != 0)
    {
        inFile.open(argv[first]);
        if (!inFile)
        {
            std::cerr << "foamfitFiberRates: cannot open input "
                << argv[first] << '\n';
            return 1;
        }
    }
    std::istream& in = inFile.is_open() ? inFile : std::cin;

    std::FILE* out = stdout;
    if (argc > first + 1)
    {
        out = std::fopen(argv[first + 1], "w");
        if (!out)
        {
            std::cerr << "foamfitFiberRates: cannot open output "
                << argv[first + 1] << '\n';
            return 1;
        }
    }

    const int status = evaluatePoints(in, out, stress);
    if (out != stdout)
    {
        std::fclose(out);
    }
    return status;
}


// ************************************************************************* //
