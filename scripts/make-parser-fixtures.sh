#!/usr/bin/env bash
# Regenerates tests/data/openfoam/: field files written by OpenFOAM itself, used by
# tests/openfoam_parser.rs.
#
# A tiny 2x3x2 blockMesh case gets hand-written ASCII fields with known per-cell values
# (A: volSymmTensorField, U: volVectorField, T: volTensorField, p: volScalarField);
# OpenFOAM then rewrites them (foamFormatConvert) under each writeFormat/writeCompression,
# and postProcess -func writeCellCentres writes the cell centres C. Only the files that
# OpenFOAM wrote are copied into tests/data/openfoam/<variant>/0/.
#
# Variants: ascii, binary, ascii-gz, binary-gz, uniform (uniform internal fields),
# decomposed (binary, 2 processors: processor*/0/{A,U} and the processor mesh files
# cellProcAddressing, faceProcAddressing, boundary).
#
# Needs OpenFOAM (tested with Debian's v1912). Usage: scripts/make-parser-fixtures.sh
set -euo pipefail

export WM_PROJECT_DIR="${WM_PROJECT_DIR:-/usr/share/openfoam}"
for tool in blockMesh foamFormatConvert postProcess decomposePar foamDictionary; do
    command -v "$tool" >/dev/null || { echo "missing OpenFOAM tool: $tool" >&2; exit 1; }
done

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="$repo/tests/data/openfoam"
work="$(mktemp -d)"
trap '[ -n "${KEEP:-}" ] || rm -rf "$work"' EXIT; echo "work dir: $work"

NX=2 NY=3 NZ=2
NCELLS=$((NX * NY * NZ))

header() { # class object
    cat <<EOF
/*--------------------------------*- C++ -*----------------------------------*\\
  hand-written input for foamfit parser fixtures; OpenFOAM rewrites it
\\*---------------------------------------------------------------------------*/
FoamFile
{
    version     2.0;
    format      ascii;
    class       $1;
    location    "0";
    object      $2;
}
// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

EOF
}

control_dict() { # writeFormat writeCompression
    cat <<EOF
FoamFile { version 2.0; format ascii; class dictionary; location "system"; object controlDict; }
application     pimpleFoam;
startFrom       startTime;
startTime       0;
stopAt          endTime;
endTime         1;
deltaT          1;
writeControl    timeStep;
writeInterval   1;
purgeWrite      0;
writeFormat     $1;
writePrecision  17;
writeCompression $2;
timeFormat      general;
timePrecision   6;
runTimeModifiable false;
EOF
}

make_case() { # dir
    local c="$1"
    mkdir -p "$c/system" "$c/constant" "$c/0"
    control_dict ascii off >"$c/system/controlDict"
    cat >"$c/system/blockMeshDict" <<EOF
FoamFile { version 2.0; format ascii; class dictionary; object blockMeshDict; }
scale 1;
vertices ( (0 0 0) (2 0 0) (2 3 0) (0 3 0) (0 0 2) (2 0 2) (2 3 2) (0 3 2) );
blocks ( hex (0 1 2 3 4 5 6 7) ($NX $NY $NZ) simpleGrading (1 1 1) );
boundary
(
    inlet  { type patch; faces ( (0 4 7 3) ); }
    outlet { type patch; faces ( (1 2 6 5) ); }
    walls  { type wall;  faces ( (0 1 5 4) (3 7 6 2) ); }
    frontAndBack { type patch; faces ( (0 3 2 1) (4 5 6 7) ); }
);
EOF
    cat >"$c/system/fvSchemes" <<EOF
FoamFile { version 2.0; format ascii; class dictionary; object fvSchemes; }
ddtSchemes { default Euler; }
gradSchemes { default Gauss linear; }
divSchemes { default none; }
laplacianSchemes { default Gauss linear corrected; }
interpolationSchemes { default linear; }
snGradSchemes { default corrected; }
EOF
    cat >"$c/system/fvSolution" <<EOF
FoamFile { version 2.0; format ascii; class dictionary; object fvSolution; }
solvers { }
EOF
    cat >"$c/system/decomposeParDict" <<EOF
FoamFile { version 2.0; format ascii; class dictionary; object decomposeParDict; }
numberOfSubdomains 2;
method simple;
coeffs { n (1 2 1); }
EOF
    (cd "$c" && blockMesh >log.blockMesh 2>&1) || { cat "$c/log.blockMesh" >&2; exit 1; }
}

# Known per-cell values (cell i = 0..NCELLS-1); all exactly representable or written with
# 17 significant digits, so every format must parse to identical doubles. Keep in sync
# with tests/openfoam_parser.rs.
nonuniform_fields() { # dir
    local d="$1/0"
    {
        header volSymmTensorField A
        echo "dimensions      [0 0 0 0 0 0 0];"
        echo
        echo "internalField   nonuniform List<symmTensor>"
        echo "$NCELLS"
        echo "("
        for ((i = 0; i < NCELLS; i++)); do
            awk -v i="$i" 'BEGIN { printf "(%.17g %.17g %.17g %.17g %.17g %.17g)\n",
                0.5 + i/64, i/128, -i/256, 0.3 - i/128, 1/32, 0.2 - i/128 }'
        done
        echo ")"
        echo ";"
        cat <<EOF

boundaryField
{
    inlet
    {
        type            fixedValue;
        value           uniform (0.33333333333333331 0 0 0.33333333333333331 0 0.33333333333333331);
    }
    /* every other patch */
    ".*"
    {
        type            zeroGradient;
    }
}
EOF
    } >"$d/A"
    {
        header volVectorField U
        echo "dimensions      [0 1 -1 0 0 0 0];"
        echo "internalField   nonuniform List<vector> $NCELLS("
        for ((i = 0; i < NCELLS; i++)); do
            awk -v i="$i" 'BEGIN { printf "(%.17g %.17g %.17g)\n", i, -i/2, 0.25*i }'
        done
        echo ");"
        cat <<EOF
boundaryField
{
    inlet
    {
        type            fixedValue;
        value           nonuniform List<vector> $((NY * NZ))
        (
            (1 0 0) (2 0 0) (3 0 0) (4 0 0) (5 0 0) (6 0 0)
        );
    }
    outlet
    {
        type            inletOutlet;
        inletValue      uniform (0 0 0);
        value           uniform (0 0 0);
    }
    walls { type noSlip; }
    frontAndBack { type slip; }   // slip writes no value
}
EOF
    } >"$d/U"
    {
        header volTensorField T
        echo "dimensions      [0 0 -1 0 0 0 0];"
        echo "internalField   nonuniform List<tensor> $NCELLS"
        echo "("
        for ((i = 0; i < NCELLS; i++)); do
            awk -v i="$i" 'BEGIN { printf "(%.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g)\n",
                i, 1, 2, 3, -i, 5, 6, 7, i/8 }'
        done
        echo ");"
        cat <<EOF
boundaryField
{
    ".*" { type zeroGradient; }
}
EOF
    } >"$d/T"
    {
        header volScalarField p
        echo "dimensions      [0 2 -2 0 0 0 0];"
        echo "internalField   nonuniform List<scalar> $NCELLS("
        for ((i = 0; i < NCELLS; i++)); do
            awk -v i="$i" 'BEGIN { printf "%.17g\n", i*0.125 - 1 }'
        done
        echo ");"
        cat <<EOF
boundaryField
{
    outlet { type fixedValue; value uniform 0; }
    ".*"   { type zeroGradient; }
}
EOF
    } >"$d/p"
}

uniform_fields() { # dir
    local d="$1/0"
    {
        header volSymmTensorField A
        cat <<EOF
dimensions      [0 0 0 0 0 0 0];
internalField   uniform (0.5 0 0 0.25 0 0.25);
boundaryField { ".*" { type zeroGradient; } }
EOF
    } >"$d/A"
    {
        header volVectorField U
        cat <<EOF
dimensions      [0 1 -1 0 0 0 0];
internalField   uniform (1 0 -0.5);
boundaryField
{
    inlet  { type fixedValue; value uniform (1 0 -0.5); }
    ".*"   { type zeroGradient; }
}
EOF
    } >"$d/U"
    {
        header volScalarField p
        cat <<EOF
dimensions      [0 2 -2 0 0 0 0];
internalField   uniform 0.375;
boundaryField { ".*" { type zeroGradient; } }
EOF
    } >"$d/p"
}

run() { # dir tool args...
    local c="$1"; shift
    (cd "$c" && "$@" >"log.$1" 2>&1) || { cat "$c/log.$1" >&2; exit 1; }
}

# variant name, writeFormat, writeCompression, field set
build_variant() {
    local name="$1" fmt="$2" comp="$3" set="$4"
    local c="$work/$name"
    make_case "$c"
    "${set}_fields" "$c"
    control_dict "$fmt" "$comp" >"$c/system/controlDict"
    run "$c" foamFormatConvert -noConstant
    if [ "$set" = nonuniform ]; then
        run "$c" postProcess -func writeCellCentres -time 0
    fi
    if [ "$name" = binary-gz ]; then
        # v1912 refuses to compress binary output ("Disabled binary format compression"),
        # but reads compressed binary files. So gzip OpenFOAM's binary files, then check
        # that OpenFOAM reads them back: converting them to ASCII must reproduce the ascii
        # variant (up to whitespace: postProcess and foamFormatConvert space "dimensions" differently).
        for f in A U T p C; do gzip -n -9 "$c/0/$f"; done
        local chk="$work/binary-gz-check"
        make_case "$chk"
        cp "$c"/0/*.gz "$chk/0/"
        run "$chk" foamFormatConvert -noConstant
        for f in A U T p C; do
            diff -q -w -B "$chk/0/$f" "$out/ascii/0/$f" >/dev/null ||
                { echo "OpenFOAM read back $f.gz differently" >&2; exit 1; }
        done
    fi
    rm -rf "$out/$name"
    mkdir -p "$out/$name/0"
    for f in A U T p C; do
        for g in "$c/0/$f" "$c/0/$f.gz"; do
            [ -f "$g" ] && cp "$g" "$out/$name/0/"
        done
    done
    if [ "$set" = uniform ]; then
        # mesh size for uniform fields (owner's header note has nCells)
        mkdir -p "$out/$name/constant/polyMesh"
        cp "$c/constant/polyMesh/owner" "$out/$name/constant/polyMesh/"
    fi
    if [ "$name" = binary ]; then
        # decomposed copy of the binary case
        run "$c" decomposePar -force
        rm -rf "$out/decomposed"
        for p in 0 1; do
            mkdir -p "$out/decomposed/processor$p/0" "$out/decomposed/processor$p/constant/polyMesh"
            cp "$c/processor$p/0/A" "$c/processor$p/0/U" "$out/decomposed/processor$p/0/"
            for m in cellProcAddressing faceProcAddressing boundary; do
                cp "$c/processor$p/constant/polyMesh/$m" "$out/decomposed/processor$p/constant/polyMesh/"
            done
        done
    fi
}

mkdir -p "$out"
build_variant ascii ascii off nonuniform
build_variant binary binary off nonuniform
build_variant ascii-gz ascii on nonuniform
build_variant binary-gz binary on nonuniform
build_variant uniform ascii off uniform

echo "fixtures written to $out:"
(cd "$out" && find . -type f | sort)
