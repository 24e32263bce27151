#!/usr/bin/env bash
# Regenerates the foamToVTK fixtures under tests/data/vtk/ from the committed OpenFOAM
# slab (tests/data/compare/slab, time 1: A and C) with OpenFOAM v1912's own foamToVTK:
#   slab-xml-binary.vtu    foamToVTK -time 1 -fields '(A)' -no-boundary -no-point-data
#   slab-xml-ascii.vtu     ... -ascii
#   slab-legacy-binary.vtk ... -legacy
#   slab-legacy-ascii.vtk  ... -legacy -ascii
# foamToVTK writes float32 points and values and the symmTensor A in VTK's order
# (xx yy zz xy yz xz).
#
#   tests/data/vtk/make-vtk.sh
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
REPO="$(cd "$HERE/../../.." && pwd)"
source "$REPO/scripts/of-env.sh"
WORK="$(mktemp -d)"
trap 'rm -rf "$WORK"' EXIT
cp -r "$REPO/tests/data/compare/slab" "$WORK/slab"
cd "$WORK/slab"
common=(-time 1 -fields '(A)' -no-boundary -no-point-data)
foamToVTK "${common[@]}" -name xb > log.xb 2>&1
foamToVTK "${common[@]}" -ascii -name xa > log.xa 2>&1
foamToVTK "${common[@]}" -legacy -name lb > log.lb 2>&1
foamToVTK "${common[@]}" -legacy -ascii -name la > log.la 2>&1
cp xb/slab_0/internal.vtu "$HERE/slab-xml-binary.vtu"
cp xa/slab_0/internal.vtu "$HERE/slab-xml-ascii.vtu"
cp lb/slab_0.vtk "$HERE/slab-legacy-binary.vtk"
cp la/slab_0.vtk "$HERE/slab-legacy-ascii.vtk"
echo "make-vtk: wrote $HERE/slab-*.vtu, slab-*.vtk"
