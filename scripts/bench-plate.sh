#!/usr/bin/env bash
# The plate presets' speed/accuracy table, from real runs (issue 16).
#
#   scripts/bench-plate.sh [OPTIONS] [PRESET ...]      (default presets: quick standard)
#
# Options:
#   --np N         ranks for `foamfit run` (default 2)
#   --speed Q      inlet volume flow in cm^3/s (default 50)
#   --runs DIR     where the cases go (default bench-plate/); a finished case there is
#                  reused unless --force
#   --force        prepare and run every case again
#   --ref DIR      reference profiles (default data/plate-reference; without them only
#                  the speed columns): per model field F,
#                  F-ct1.csv and F-ct2.csv (CT-file format: z in mm, A11, A22) from the
#                  fine reference run (see DIR/README.md for its command)
#   -- ARGS        further arguments for `foamfit prepare plate` (e.g. --symmetry full)
#
# Each preset: `foamfit prepare plate --speed Q --resolution PRESET --preset ft-bay
# --also-preset ft-fitted,ard-rsc-pt,ard-rsc-fitted` (the paper's four models, FT Bay
# coupled), `foamfit run --np N` (wall time measured here), then per model
# `foamfit compare` against the reference columns: MSE and the largest |dA11|, |dA22| at
# the reference's cell-centre z's, and along the flow path in the midplane (x1 = 20 mm to
# CT2, the reference row interpolated in x1). Prints one Markdown table (max over the four
# models at CT1/CT2, and per model) and writes RUNS/bench.csv.
set -euo pipefail
REPO_DIR="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
FF="${FOAMFIT:-$REPO_DIR/target/release/foamfit}"
NP=2
SPEED=50
RUNS=bench-plate
REF="$REPO_DIR/data/plate-reference"
FORCE=0
PRESETS=()
EXTRA=()
while (($#)); do
    case "$1" in
        --np) NP="$2"; shift 2 ;;
        --speed) SPEED="$2"; shift 2 ;;
        --runs) RUNS="$2"; shift 2 ;;
        --ref) REF="$2"; shift 2 ;;
        --force) FORCE=1; shift ;;
        --) shift; EXTRA=("$@"); break ;;
        -h|--help) sed -n '2,22p' "$0"; exit 0 ;;
        -*) echo "bench-plate.sh: unknown option $1" >&2; exit 2 ;;
        *) PRESETS+=("$1"); shift ;;
    esac
done
((${#PRESETS[@]})) || PRESETS=(quick standard)
[[ -x "$FF" ]] || { echo "bench-plate.sh: $FF not built (cargo build --release)" >&2; exit 2; }
FIELDS=(A A_ftFitted A_ardRscPt A_ardRscFitted)
# Without reference data (none is committed yet: docs/plate.md) only the speed columns.
HAVE_REF=1
for f in "${FIELDS[@]}"; do
    for p in ct1 ct2; do
        [[ -f "$REF/$f-$p.csv" ]] || HAVE_REF=0
    done
done
((HAVE_REF)) || echo "bench-plate.sh: no reference data in $REF: speed only" >&2
mkdir -p "$RUNS"

echo "preset,speed,cells,cells_across,dx_mm,dy_mm,symmetry,wall_s,steps,outer_per_step,field,position,mse_A11,mse_A22,max_abs_dA11,max_abs_dA22" > "$RUNS/bench.csv"
summary=()
for preset in "${PRESETS[@]}"; do
    case="$RUNS/$preset-$SPEED"
    if [[ $FORCE == 1 || ! -f "$case/bench-wall.txt" ]]; then
        "$FF" prepare plate --speed "$SPEED" --resolution "$preset" --preset ft-bay \
            --also-preset ft-fitted,ard-rsc-pt,ard-rsc-fitted --out "$case" --force \
            "${EXTRA[@]}" >&2
        t0=$(date +%s.%N)
        "$FF" run "$case" --np "$NP" >&2
        t1=$(date +%s.%N)
        echo "$t0 $t1" | awk '{printf "%.1f\n", $2 - $1}' > "$case/bench-wall.txt"
    fi
    wall=$(cat "$case/bench-wall.txt")
    log="$case/log.interFoam"
    steps=$(grep -c '^Time = ' "$log" || true)
    outer=$(awk '/^PIMPLE: (converged in|not converged within)/ { n++; s += ($2 == "converged") ? $4 : $5 }
                 END { if (n) printf "%.1f", s / n; else print "-" }' "$log")
    rec="$case/foamfit-plate.toml"
    cells=$(awk -F' = ' '$1 == "n_cells" { print $2 }' "$rec")
    across=$(awk -F' = ' '$1 == "n_thickness" { print $2 }' "$rec")
    dx=$(awk -F' = ' '$1 == "dx" { print $2 }' "$rec")
    dy=$(awk -F' = ' '$1 == "dy" { print $2 }' "$rec")
    sym=$(awk -F' = ' '$1 == "symmetry" { gsub(/"/, "", $2); print $2 }' "$rec")
    # Thickness grading (wall cell over midplane cell; records before it existed: 1)
    grading=$(awk -F' = ' '$1 == "thickness_grading" { g = $2 } END { print (g == "") ? 1 : g + 0 }' "$rec")
    worst11=-
    worst22=-
    ((HAVE_REF)) && worst11=0 && worst22=0
    for f in "${FIELDS[@]}"; do
        ((HAVE_REF)) || continue
        "$FF" compare "$REF/$f-ct1.csv" "$REF/$f-ct2.csv" --position CT1 --position CT2 \
            --case "$case" --field "$f" --out "$case/bench-$f-mse.csv" \
            --profiles-out "$case/bench-$f-profiles.csv" > /dev/null
        for pos in CT1 CT2; do
            mse=$(awk -F, -v p="$pos" 'NR > 1 && $1 == p { print $(NF-2) "," $(NF-1) }' "$case/bench-$f-mse.csv")
            dmax=$(awk -F, -v p="$pos" 'NR > 1 && $1 == p {
                    d11 = $4 - $6; if (d11 < 0) d11 = -d11; if (d11 > m11) m11 = d11
                    d22 = $5 - $7; if (d22 < 0) d22 = -d22; if (d22 > m22) m22 = d22
                } END { printf "%.4f,%.4f", m11, m22 }' "$case/bench-$f-profiles.csv")
            echo "$preset,$SPEED,$cells,$across,$dx,$dy,$sym,$wall,$steps,$outer,$f,$pos,$mse,$dmax" >> "$RUNS/bench.csv"
            IFS=, read -r d11 d22 <<< "$dmax"
            worst11=$(awk -v a="$worst11" -v b="$d11" 'BEGIN { print (b > a) ? b : a }')
            worst22=$(awk -v a="$worst22" -v b="$d22" 'BEGIN { print (b > a) ? b : a }')
        done
        # Along the flow path in the midplane (Fig. 12): the reference row interpolated
        # linearly in x1 at the case's cell centres, x1 from 20 mm (beyond the sprue
        # foot's O-grid) to CT2.
        "$FF" profile "$case" --along-flow midplane --field "$f" \
            --out "$case/bench-$f-along-midplane.csv" > /dev/null
        along=$(awk -F, 'FNR == 1 { next }
            NR == FNR { n++; rx[n] = $2; r11[n] = $6; r22[n] = $7; next }
            $2 >= 20 && $2 <= 216 {
                for (k = 1; k < n; k++) if (rx[k] <= $2 && $2 <= rx[k + 1]) break
                if (k >= n) next
                w = (rx[k + 1] > rx[k]) ? ($2 - rx[k]) / (rx[k + 1] - rx[k]) : 0
                d11 = $6 - (r11[k] + w * (r11[k + 1] - r11[k])); if (d11 < 0) d11 = -d11
                d22 = $7 - (r22[k] + w * (r22[k + 1] - r22[k])); if (d22 < 0) d22 = -d22
                if (d11 > m11) m11 = d11; if (d22 > m22) m22 = d22
            } END { printf "%.4f,%.4f", m11, m22 }' "$REF/$f-along-midplane.csv" "$case/bench-$f-along-midplane.csv")
        echo "$preset,$SPEED,$cells,$across,$dx,$dy,$sym,$wall,$steps,$outer,$f,along-midplane,,,$along" >> "$RUNS/bench.csv"
    done
    summary+=("| $preset | $SPEED | $cells ($across across, grading $grading, $dx x $dy mm, $sym) | $wall | $steps | $outer | $worst11 / $worst22 |")
done

echo "| preset | cm^3/s | cells (across, thickness grading, in-plane, part) | wall s (--np $NP) | steps | outer its/step | max abs dA11 / dA22, CT1+CT2, 4 models |"
echo "|---|---|---|---|---|---|---|"
printf '%s\n' "${summary[@]}"
echo
echo "| preset | field | position | MSE A11 | MSE A22 | max abs dA11 | max abs dA22 |"
echo "|---|---|---|---|---|---|---|"
awk -F, 'NR > 1 { if ($13 == "") printf "| %s | %s | %s | - | - | %s | %s |\n", $1, $11, $12, $15, $16
                  else printf "| %s | %s | %s | %.2e | %.2e | %s | %s |\n", $1, $11, $12, $13, $14, $15, $16 }' "$RUNS/bench.csv"
echo "wrote $RUNS/bench.csv" >&2
