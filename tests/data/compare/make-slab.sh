#!/usr/bin/env bash
# Test fixture generator. The user-facing way to build this case is
#   foamfit prepare slab --params FILE --out DIR && foamfit run DIR
# (src/openfoam/slab.rs; tests/slab.rs checks that it writes the same case and that its
# run matches the golden output below). This script stays as the independent generator
# of that golden output.
#
# Regenerates the golden OpenFOAM output under tests/data/compare/slab/ (serial) and
# tests/data/compare/slab-decomposed/ (the same run decomposed in 2 along x2).
#
# The case: blockMesh slab of 6 x 3 x 11 cells, x1 0..0.3 m, x2 -0.015..0.015 m,
# x3 0..0.002 m (sprue-side surface at x3 = 0). A fixed, asymmetric channel flow
#   u1(s) = Um (6 s (1 - s) + 0.3 s),  s = x3 / 0.002 m,  Um = 4 mm/s
# (Poiseuille plus a moving top wall) is written into 0/U by this script and
# scalarTransportFoam (which never changes U) runs the foamfit plugin's
# fiberOrientation function object (Folgar-Tucker, C_I = 0.01, projection on)
# from the isotropic state for 50 steps of 0.02 s. The shear rate varies over the
# thickness, so A does too: a real, non-uniform A written by OpenFOAM. Then
# postProcess -func writeCellCentres writes C.
#
#   tests/data/compare/make-slab.sh        (needs scripts/build-plugin.sh first)
#
# Other models: SLAB_MODEL holds the function object's model lines and SLAB_OUT a
# directory; the run is then copied there (serial, with polyMesh, A and C at 0.5 and 1)
# instead of over the golden data (the demo uses foamfit prepare slab instead), e.g.
#   SLAB_MODEL='model FT; aspectRatio 15.42183412736; CI 0.0038;' SLAB_OUT=/tmp/ft-bay \
#       tests/data/compare/make-slab.sh
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
REPO="$(cd "$HERE/../../.." && pwd)"
source "$REPO/scripts/of-env.sh"
WORK="$(mktemp -d)"
trap 'rm -rf "$WORK"' EXIT
cd "$WORK"
mkdir -p system constant 0

header() { # class location object
cat <<H
FoamFile
{
    version     2.0;
    format      ascii;
    class       $1;
    location    "$2";
    object      $3;
}
H
}

MODEL_LINES="${SLAB_MODEL:-model FT; aspectRatio 15.42183412736; CI 0.01;}"
{ header dictionary system controlDict; cat <<D
application     scalarTransportFoam;
libs            ("libfoamfitFiber.so");
startFrom       startTime;
startTime       0;
stopAt          endTime;
endTime         1;
deltaT          0.02;
writeControl    timeStep;
writeInterval   25;
purgeWrite      0;
writeFormat     ascii;
writePrecision  12;
writeCompression off;
timeFormat      general;
timePrecision   6;
runTimeModifiable false;
functions
{
    fiber
    {
        type            fiberOrientation;
        libs            ("libfoamfitFiber.so");
        field           A;
        U               U;
        phi             phi;
        $MODEL_LINES
        projection      on;
    }
}
D
} > system/controlDict

{ header dictionary system blockMeshDict; cat <<'D'
convertToMeters 1;
vertices
(
    (0   -0.015 0) (0.3 -0.015 0) (0.3 0.015 0) (0   0.015 0)
    (0   -0.015 0.002) (0.3 -0.015 0.002) (0.3 0.015 0.002) (0   0.015 0.002)
);
blocks ( hex (0 1 2 3 4 5 6 7) (6 3 11) simpleGrading (1 1 1) );
boundary
(
    inlet  { type patch; faces ((0 4 7 3)); }
    outlet { type patch; faces ((1 2 6 5)); }
    sides  { type patch; faces ((0 1 5 4) (3 7 6 2)); }
    bottom { type wall;  faces ((0 3 2 1)); }
    top    { type wall;  faces ((4 5 6 7)); }
);
D
} > system/blockMeshDict

{ header dictionary system fvSchemes; cat <<'D'
ddtSchemes { default Euler; }
gradSchemes { default Gauss linear; }
divSchemes { default none; div(phi,T) Gauss upwind; div(phi,A) Gauss upwind; }
laplacianSchemes { default Gauss linear corrected; }
interpolationSchemes { default linear; }
snGradSchemes { default corrected; }
D
} > system/fvSchemes

{ header dictionary system fvSolution; cat <<'D'
solvers
{
    T { solver PBiCGStab; preconditioner DILU; tolerance 1e-12; relTol 0; }
    A { solver PBiCGStab; preconditioner DILU; tolerance 1e-14; relTol 0; }
}
SIMPLE { nNonOrthogonalCorrectors 0; }
D
} > system/fvSolution

{ header dictionary system decomposeParDict; cat <<'D'
numberOfSubdomains 2;
method          simple;
coeffs { n (1 2 1); delta 0.001; }
D
} > system/decomposeParDict

{ header dictionary constant transportProperties; echo "DT DT [0 2 -1 0 0 0 0] 1e-9;"; } \
    > constant/transportProperties

{ header volScalarField 0 T; cat <<'D'
dimensions [0 0 0 1 0 0 0];
internalField uniform 0;
boundaryField { ".*" { type zeroGradient; } }
D
} > 0/T

{ header volSymmTensorField 0 A; cat <<'D'
dimensions [0 0 0 0 0 0 0];
internalField uniform (0.333333333333 0 0 0.333333333333 0 0.333333333333);
boundaryField
{
    inlet { type fixedValue; value uniform (0.333333333333 0 0 0.333333333333 0 0.333333333333); }
    ".*"  { type zeroGradient; }
}
D
} > 0/A

# blockMesh cell order: i (x1) fastest, then j (x2), then k (x3).
python3 - <<'P' > 0/U.body
um, h, nz = 0.004, 0.002, 11
def u(s): return um * (6 * s * (1 - s) + 0.3 * s)
rows = []
for k in range(nz):
    s = (k + 0.5) / nz
    for j in range(3):
        for i in range(6):
            rows.append("(%.12g 0 0)" % u(s))
print("dimensions [0 1 -1 0 0 0 0];")
print("internalField nonuniform List<vector> %d\n(" % len(rows))
print("\n".join(rows))
print(");")
print("boundaryField {")
print("  bottom { type fixedValue; value uniform (0 0 0); }")
print("  top { type fixedValue; value uniform (%.12g 0 0); }" % u(1.0))
print("  \".*\" { type zeroGradient; }")
print("}")
P
{ header volVectorField 0 U; cat 0/U.body; } > 0/U && rm 0/U.body

blockMesh > log.blockMesh 2>&1
scalarTransportFoam > log.scalarTransportFoam 2>&1
if grep -n -i -E "warning|could not load|unknown function" log.scalarTransportFoam; then
    echo "make-slab: warnings in log.scalarTransportFoam" >&2; exit 1
fi
postProcess -func writeCellCentres -latestTime > log.postProcess 2>&1
decomposePar -latestTime > log.decomposePar 2>&1

if [[ -n "${SLAB_OUT:-}" ]]; then
    mkdir -p "$SLAB_OUT"
    cp -r system constant 0 0.5 1 "$SLAB_OUT/"
    echo "make-slab: wrote $SLAB_OUT"
    exit 0
fi
out="$HERE/slab"
rm -rf "$out" "$HERE/slab-decomposed"
mkdir -p "$out/constant/polyMesh" "$out/1" "$out/system"
cp system/{controlDict,blockMeshDict,fvSchemes,fvSolution} "$out/system/"
cp constant/polyMesh/{points,faces,owner,neighbour,boundary} "$out/constant/polyMesh/"
cp 0.5/A "$out/0.5/A" 2>/dev/null || { mkdir -p "$out/0.5"; cp 0.5/A "$out/0.5/A"; }
cp 1/A 1/C "$out/1/"
mkdir -p "$out/0"; cp 0/A 0/U "$out/0/"
dec="$HERE/slab-decomposed"
for p in processor0 processor1; do
    mkdir -p "$dec/$p/1" "$dec/$p/constant/polyMesh"
    cp $p/1/A $p/1/C "$dec/$p/1/"
    cp $p/constant/polyMesh/cellProcAddressing "$dec/$p/constant/polyMesh/"
done
mkdir -p "$dec/system"; cp system/controlDict "$dec/system/"
echo "make-slab: wrote $out and $dec"
