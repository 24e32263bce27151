#!/usr/bin/env bash
# The README's main job: an end-to-end demo on bundled data, on a fresh Debian 12 machine as
# root. Results (CSV, params.toml, PNG plots, OpenFOAM cases) go to demo-output/ (or $1).
#
#   scripts/demo.sh [OUTPUT_DIR]
#
# 1. solve: the paper's simple-shear cases (Fig. 7: FT with C_I from Phan-Thien, Bay and
#    the micro fit of Table 3; Fig. 8: ARD-RSC with Table 4), r = 22.16, 300 s.
# 2. fit: FT, RSC and ARD-RSC to the bundled SPH data (Meyer et al. 2020, 10 vol-%).
#    micro: a short SPH shear box of foamfit's own (foamfit micro: 2 realizations, a small
#    box, 2 strain units, seconds) fitted with FT, to show the data-making half end to end.
# 3. OpenFOAM: the cuboid shear case with the fitted ARD-RSC, run with the plugin, and the
#    Rust/OpenFOAM cross-check (paper Sect. 3.3.1 and Fig. 8).
# 4. compare: four models on a small OpenFOAM slab case (foamfit prepare slab + run) against
#    the SYNTHETIC CT profiles of data/ct (MSE table, Figs. 9-12-like plots): FT with Bay's
#    C_I and ARD-RSC of Phelps & Tucker (data/params/), and the FT and ARD-RSC fitted in
#    stage 2 (fit/*.toml) applied to the plate's fibers (r = 22.16, 10 vol-%).
# 5. plate: the injection-moulded plate (standard preset: quarter model, 11 cells across; 50 cm^3/s, non-isothermal, curing,
#    anisotropic; FT with Bay's C_I coupled to the flow and the other three models of the
#    paper transported on the same flow), its sanity report, and the four models against
#    the SYNTHETIC CT profiles at CT1/CT2 and along the flow path. Skipped with
#    FOAMFIT_DEMO_SKIP_PLATE=1.
set -euo pipefail
REPO_DIR="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$REPO_DIR"
OUT="${1:-demo-output}"
mkdir -p "$OUT"/solve "$OUT"/fit

echo "== setup: OpenFOAM v1912 + plugin, foamfit (release)"
bash scripts/build-plugin.sh
cargo build --release --quiet
FF="$REPO_DIR/target/release/foamfit"

echo "== 1. solve: paper Fig. 7 and Fig. 8 cases (r = 22.16, phi = 0.1, simple shear L21 = 1/s)"
COMMON=(--aspect-ratio 22.16 --equivalent zhang --volume-fraction 0.1 --shear-rate 1 --t-end 300)
for ci in pt bay 0.0010; do
    "$FF" solve --model ft --ci "$ci" "${COMMON[@]}" \
        --out "$OUT/solve/ft-ci-$ci.csv" --plot "$OUT/solve/ft-ci-$ci.png"
done
"$FF" solve --model ard-rsc --kappa 0.5275 --b 8.2314e-4,2.6519e-12,0.0099,6.5115e-15,2.3331e-14 \
    "${COMMON[@]}" --out "$OUT/solve/ard-rsc-table4.csv" --plot "$OUT/solve/ard-rsc-table4.png"

echo "== 2. fit: FT, RSC, ARD-RSC to the bundled SPH data (volfrac10, 5 realizations)"
DATA=(data/sph/meyer2020/volfrac10/*/A.csv)
for model in ft rsc ard-rsc; do
    "$FF" fit --model "$model" --aspect-ratio 4.431135 --volume-fraction 0.1 "${DATA[@]}" \
        --out "$OUT/fit/$model.toml" --plot "$OUT/fit/$model.png" --seed 1
done

echo "== 2b. micro: a short SPH shear box (box 10 dx, 10 vol-%, 2 strain units, 2 realizations), fitted with FT"
"$FF" micro --preset meyer2020 --volume-fraction 0.1 --box-edge 10 --end-strain 2 --output-interval 0.05 \
    --realizations 2 --out "$OUT/micro" --force
"$FF" fit --model ft "$OUT"/micro/*/A.csv --out "$OUT/micro/ft.toml" --plot "$OUT/micro/ft.png" --seed 1

if "$FF" prepare --help >/dev/null 2>&1; then
    echo "== 3. OpenFOAM cuboid shear case with the fitted ARD-RSC, and the cross-check"
    "$FF" prepare cuboid --params "$OUT/fit/ard-rsc.toml" --out "$OUT/cuboid" --end-time 150 --force
    "$FF" run "$OUT/cuboid"
    "$FF" crosscheck "$OUT/cuboid" --plot "$OUT/cuboid/crosscheck.png"
fi

echo "== 4. compare: four models (FT Bay, ARD-RSC Phelps & Tucker, FT and ARD-RSC fitted in stage 2)"
echo "      on a slab case against the SYNTHETIC CT profiles in data/ct"
mkdir -p "$OUT/compare"
CMP="$(cd "$OUT/compare" && pwd)"
# The fitted models were fitted on the SPH fibers (r = 4.43); the slab takes the plate's
# fibers (r = 22.16, 10 vol-%), as the paper applies Table 4 (data/params/*.toml has them).
PLATE_FIBER=(--aspect-ratio 22.16 --volume-fraction 0.1)
slab() { # NAME PARAMS [prepare slab options]
    local name="$1" params="$2"
    shift 2
    echo "   $name: foamfit prepare slab --params $params${*:+ $*}"
    "$FF" prepare slab --params "$params" "$@" --out "$CMP/$name" --force 2> "$CMP/log.prepare-$name" \
        || { cat "$CMP/log.prepare-$name" >&2; exit 1; }
    sed -n 's/^  model/      model/p' "$CMP/log.prepare-$name"
    "$FF" run "$CMP/$name" > "$CMP/log.run-$name" 2>&1 || { cat "$CMP/log.run-$name" >&2; exit 1; }
}
slab ft-bay data/params/ft-bay.toml
slab ft-micro "$OUT/fit/ft.toml" "${PLATE_FIBER[@]}"
slab ard-soa data/params/ard-rsc-pt.toml
slab ard-micro "$OUT/fit/ard-rsc.toml" "${PLATE_FIBER[@]}"
"$FF" compare data/ct/ct1-synthetic.csv data/ct/ct2-synthetic.csv \
    --case "$CMP/ft-bay" --label "FT C_I Bay" --case "$CMP/ft-micro" --label "FT C_I Micro" \
    --case "$CMP/ard-soa" --label "ARD-RSC SoA" --case "$CMP/ard-micro" --label "ARD-RSC Micro" \
    --out "$CMP/mse.csv" --plot "$CMP/profiles.png"
"$FF" profile "$CMP"/{ft-bay,ft-micro,ard-soa,ard-micro} --label "FT C_I Bay" \
    --label "FT C_I Micro" --label "ARD-RSC SoA" --label "ARD-RSC Micro" --along-flow surface \
    --ct data/ct/ct1-synthetic.csv --ct-position CT1 --ct data/ct/ct2-synthetic.csv \
    --ct-position CT2 --to 300 --out "$CMP/along-surface.csv" --plot "$CMP/along-surface.png"

if [[ "${FOAMFIT_DEMO_SKIP_PLATE:-0}" != 1 ]]; then
    # standard: 11 cells across the thickness (the paper's), quarter model; FOAMFIT_DEMO_PLATE=quick
    # for the 5-across preset (a few minutes)
    RES="${FOAMFIT_DEMO_PLATE:-standard}"
    echo "== 5. plate: $RES preset, 50 cm^3/s, non-isothermal; FT Bay coupled, three models on the same flow"
    PLATE="$OUT/plate"
    "$FF" prepare plate --speed 50 --resolution "$RES" --preset ft-bay \
        --also-preset ft-fitted,ard-rsc-pt,ard-rsc-fitted --out "$PLATE" --force
    # serial: at these cell counts two ranks each do the serial work (docs/plate.md)
    "$FF" run "$PLATE"
    PL=(--case "$PLATE" --field A --label "FT C_I Bay (coupled)"
        --case "$PLATE" --field A_ftFitted --label "FT C_I Micro"
        --case "$PLATE" --field A_ardRscPt --label "ARD-RSC SoA"
        --case "$PLATE" --field A_ardRscFitted --label "ARD-RSC Micro")
    "$FF" compare data/ct/ct1-synthetic.csv data/ct/ct2-synthetic.csv "${PL[@]}" \
        --out "$PLATE/mse.csv" --plot "$PLATE/profiles.png"
    "$FF" profile "$PLATE" "$PLATE" "$PLATE" "$PLATE" --field A --field A_ftFitted \
        --field A_ardRscPt --field A_ardRscFitted --label "FT C_I Bay (coupled)" \
        --label "FT C_I Micro" --label "ARD-RSC SoA" --label "ARD-RSC Micro" \
        --along-flow surface --ct data/ct/ct1-synthetic.csv --ct-position CT1 \
        --ct data/ct/ct2-synthetic.csv --ct-position CT2 \
        --out "$PLATE/along-surface.csv" --plot "$PLATE/along-surface.png"
fi

echo "== done: results in $OUT/"
