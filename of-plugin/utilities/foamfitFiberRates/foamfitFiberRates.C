/*---------------------------------------------------------------------------*\
  foamfit: fiber orientation for OpenFOAM v1912
-------------------------------------------------------------------------------
License
    MIT (see the foamfit repository). Built against OpenFOAM (GPL v3).

Application
    foamfitFiberRates

Description
    Evaluates the plugin's fiber numerics (Foam::IBOF5, Foam::fiberOrientationModel,
    the code the fiberOrientation function object runs) at given points, for
    comparison with foamfit's Rust implementation (tests/plugin_rates.rs).

    Input: a plain text file (or stdin), one point per line, 31 fields
    separated by white space; empty lines and lines starting with '#' are
    skipped:
    \verbatim
        model aspectRatio CI kappa b1 b2 b3 b4 b5 CM D1 D2 D3 Omega alpha beta
            Axx Axy Axz Ayy Ayz Azz
            L11 L12 L13 L21 L22 L23 L31 L32 L33
    \endverbatim
    model is FT, RSC, ARD-RSC, MRD, iARD-RPR, pARD-RPR or Jeffery
    (case-insensitive); aspectRatio is the effective one
    (xi = (r^2-1)/(r^2+1)); parameters a model does not use are ignored; L is
    row-major, L_ij = du_i/dx_j. The older 24-field lines (without CM ...
    beta) are still read, with D = (1 1 1), CM 0, Omega 0.5, alpha = beta = 0.

    Output (a file or stdout): one line per point with 12 numbers in full
    double precision (%.17g), the IBOF5 contraction A4(A):D (xx xy xz yy yz
    zz; the plain closure, IBOF5::contract) followed by the model rate DA/Dt
    (xx xy xz yy yz zz; the models use the closure homogeneous of degree one,
    tr(A) A4(A/tr A), identical at tr(A) = 1). A header line
    starts with '#'.

Usage
    \verbatim
        WM_PROJECT_DIR=/usr/share/openfoam foamfitFiberRates [INPUT|- [OUTPUT]]
    \endverbatim
    (libOpenFOAM reads etc/controlDict at load time, hence WM_PROJECT_DIR.)

    Exit status 0 on success, 1 on a malformed line (with its number).

\*---------------------------------------------------------------------------*/

#include "fiberOrientationModel.H"
#include "fiberTensorOps.H"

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
    os  << "usage: foamfitFiberRates [INPUT|- [OUTPUT]]\n"
        << "  INPUT lines: model aspectRatio CI kappa b1..b5 "
        << "CM D1 D2 D3 Omega alpha beta "
        << "Axx Axy Axz Ayy Ayz Azz L11 L12 L13 L21 L22 L23 L31 L32 L33\n"
        << "  (or the 24-field form without CM .. beta)\n"
        << "  OUTPUT lines: A4:D (6 components) then DA/Dt (6 components)\n";
}

bool parseNumber(const std::string& s, double& x)
{
    const char* begin = s.c_str();
    char* end = nullptr;
    errno = 0;
    x = std::strtod(begin, &end);
    return end != begin && *end == '\0' && errno != ERANGE;
}

} // End anonymous namespace


int main(int argc, char* argv[])
{
    if
    (
        argc > 3
     || (argc > 1 && (!std::strcmp(argv[1], "-h") || !std::strcmp(argv[1], "-help")
      || !std::strcmp(argv[1], "--help")))
    )
    {
        usage(argc > 3 ? std::cerr : std::cout);
        return argc > 3 ? 2 : 0;
    }

    std::ifstream inFile;
    std::istream* in = &std::cin;
    if (argc > 1 && std::strcmp(argv[1], "-") != 0)
    {
        inFile.open(argv[1]);
        if (!inFile)
        {
            std::cerr << "foamfitFiberRates: cannot open input " << argv[1] << '\n';
            return 1;
        }
        in = &inFile;
    }

    std::FILE* out = stdout;
    if (argc > 2)
    {
        out = std::fopen(argv[2], "w");
        if (!out)
        {
            std::cerr << "foamfitFiberRates: cannot open output " << argv[2] << '\n';
            return 1;
        }
    }

    std::fprintf
    (
        out,
        "# A4D_xx A4D_xy A4D_xz A4D_yy A4D_yz A4D_zz"
        " rate_xx rate_xy rate_xz rate_yy rate_yz rate_zz\n"
    );

    std::string line;
    long lineNo = 0;
    long nPoints = 0;
    while (std::getline(*in, line))
    {
        ++lineNo;
        std::istringstream ls(line);
        std::vector<std::string> tok;
        std::string t;
        while (ls >> t)
        {
            tok.push_back(t);
        }
        if (tok.empty() || tok[0][0] == '#')
        {
            continue;
        }
        if (tok.size() != 31 && tok.size() != 24)
        {
            std::cerr << "foamfitFiberRates: line " << lineNo << ": expected 31"
                << " (or 24) fields, got " << tok.size() << '\n';
            return 1;
        }
        const int nv = static_cast<int>(tok.size()) - 1;

        double v[30];
        for (int k = 0; k < nv; ++k)
        {
            if (!parseNumber(tok[k + 1], v[k]))
            {
                std::cerr << "foamfitFiberRates: line " << lineNo << ": field "
                    << k + 2 << " '" << tok[k + 1] << "' is not a number\n";
                return 1;
            }
        }

        const fiberOrientationModel::modelType type =
            fiberOrientationModel::modelTypeFromName(word(tok[0]));
        FixedList<scalar, 5> b;
        for (int k = 0; k < 5; ++k)
        {
            b[k] = v[3 + k];
        }
        // The new families' parameters (31-field lines) or their defaults
        const bool full = (nv == 30);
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
        const tensor L
        (
            v[o + 6], v[o + 7], v[o + 8],
            v[o + 9], v[o + 10], v[o + 11],
            v[o + 12], v[o + 13], v[o + 14]
        );

        // The plain closure contraction A4(A):D, D = (L + L^T)/2
        const symmTensor A4D = IBOF5::contract(A, fiberOps::symmPart(L));
        const symmTensor R = model.rate(A, L);

        for (int k = 0; k < 6; ++k)
        {
            std::fprintf(out, "%.17g ", A4D[k]);
        }
        for (int k = 0; k < 6; ++k)
        {
            std::fprintf(out, k < 5 ? "%.17g " : "%.17g\n", R[k]);
        }
        ++nPoints;
    }

    if (out != stdout)
    {
        std::fclose(out);
    }
    else
    {
        std::fflush(out);
    }
    std::cerr << "foamfitFiberRates: " << nPoints << " points\n";

    return 0;
}


// ************************************************************************* //
