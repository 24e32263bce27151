#!/usr/bin/env bash
# Remakes the SYNTHETIC example CT profiles data/ct/ct1-synthetic.csv and
# data/ct/ct2-synthetic.csv from a simulated OpenFOAM case plus seeded noise.
#
#   data/ct/make-synthetic.sh [CASE] [TIME]
#
# CASE defaults to the golden slab tests/data/compare/slab (the profiles shipped now);
# pass the coarse plate case (e.g. a `foamfit prepare plate` run at 50 cm^3/s with the
# fitted ARD-RSC model) to remake them from the plate. TIME defaults to latest.
# Noise: Gaussian, sd 0.02, 3 synthetic "scans" per point, seeds 1 (CT1) and 2 (CT2).
set -euo pipefail
REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
CASE="${1:-tests/data/compare/slab}"
TIME="${2:-latest}"
cd "$REPO"
FOAMFIT="${FOAMFIT:-target/release/foamfit}"
[[ -x "$FOAMFIT" ]] || FOAMFIT=target/debug/foamfit
[[ -x "$FOAMFIT" ]] || { cargo build -q; FOAMFIT=target/debug/foamfit; }
for i in 1 2; do
    "$FOAMFIT" compare --synthetic-ct "data/ct/ct$i-synthetic.csv" --case "$CASE" \
        --position "CT$i" --time "$TIME" --seed "$i" --noise 0.02 --scans 3
done
