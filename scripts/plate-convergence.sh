#!/usr/bin/env bash
# Mesh convergence of the plate presets: a coarser run against a finer one at CT1 and CT2,
# for the coupled model (A) and the passive models the cases have in common.
#
#   scripts/plate-convergence.sh COARSE_CASE FINE_CASE [OUT_DIR]
#
# Both cases are `foamfit prepare plate` cases after `foamfit run`, read at their latest
# time (the end of filling). Per field: `foamfit compare --reference-case FINE` (MSE of
# A11, A22 at the fine run's cell-centre z's, the coarse column interpolated linearly in
# z), the largest |dA11|, |dA22| over those z's, and a profile plot. Prints one Markdown
# table; writes OUT_DIR/convergence.csv and OUT_DIR/<field>.png.
set -euo pipefail
if [[ $# -lt 2 ]]; then
    sed -n '2,11p' "$0" >&2
    exit 2
fi
COARSE="$1"
FINE="$2"
OUT="${3:-plate-convergence}"
REPO_DIR="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
FF="${FOAMFIT:-$REPO_DIR/target/release/foamfit}"
for c in "$COARSE" "$FINE"; do
    [[ -f "$c/foamfit-plate.toml" ]] || {
        echo "$c: not a plate case (no foamfit-plate.toml)" >&2
        exit 2
    }
done
mkdir -p "$OUT"

# the fields of the coarse case that the fine case has too
fields=(A)
while IFS= read -r f; do
    if grep -q "\"$f\"" "$FINE/foamfit-plate.toml"; then
        fields+=("$f")
    fi
done < <(grep -o '"A_[A-Za-z0-9]*"' "$COARSE/foamfit-plate.toml" | tr -d '"')

echo "position,field,mse_A11,mse_A22,mse_sum,max_abs_dA11,max_abs_dA22" > "$OUT/convergence.csv"
echo "| position | field | MSE A11 | MSE A22 | max abs dA11 | max abs dA22 |"
echo "|---|---|---|---|---|---|"
for f in "${fields[@]}"; do
    "$FF" compare --reference-case "$FINE" --case "$COARSE" --field "$f" \
        --out "$OUT/$f-mse.csv" --profiles-out "$OUT/$f-profiles.csv" \
        --plot "$OUT/$f.png" > /dev/null
    for pos in CT1 CT2; do
        mse=$(awk -F, -v p="$pos" 'NR > 1 && $1 == p { print $(NF-2) "," $(NF-1) "," $NF }' \
            "$OUT/$f-mse.csv")
        dmax=$(awk -F, -v p="$pos" 'NR > 1 && $1 == p {
                d11 = $4 - $6; if (d11 < 0) d11 = -d11; if (d11 > m11) m11 = d11
                d22 = $5 - $7; if (d22 < 0) d22 = -d22; if (d22 > m22) m22 = d22
            } END { printf "%.3g,%.3g", m11, m22 }' "$OUT/$f-profiles.csv")
        echo "$pos,$f,$mse,$dmax" >> "$OUT/convergence.csv"
        IFS=, read -r m11 m22 _ <<< "$mse"
        IFS=, read -r d11 d22 <<< "$dmax"
        printf '| %s | %s | %.2e | %.2e | %s | %s |\n' "$pos" "$f" "$m11" "$m22" "$d11" "$d22"
    done
done
echo "wrote $OUT/convergence.csv and the plots $OUT/<field>.png" >&2
