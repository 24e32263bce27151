#!/usr/bin/env bash
# Fits FT, RSC and ARD-RSC to the bundled SPH data at 1, 10 and 30 vol-% and prints a
# markdown table of MSE6, parameters and wall/CPU time (the table in docs/fit.md).
#   scripts/fit-table.sh [budget]     (default budget: default)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
cargo build --release --quiet
FF=target/release/foamfit
BUDGET="${1:-default}"
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT
echo "| volfrac | model | MSE6 | parameters | wall (CPU) s |"
echo "|---|---|---|---|---|"
for vf in 1 10 30; do
    for model in ft rsc ard-rsc; do
        /usr/bin/time -f "%e %U %S" -o "$TMP/time" "$FF" fit --model "$model" \
            --aspect-ratio 4.431135 --volume-fraction "0.$(printf %02d "$vf")" \
            data/sph/meyer2020/volfrac$vf/*/A.csv --out "$TMP/p.toml" --budget "$BUDGET" \
            > "$TMP/out" 2>&1
        mse=$(grep -m1 '^MSE6 = ' "$TMP/out" | awk '{print $3}')
        params=$(grep -m1 "^stage $model " "$TMP/out" | sed -E 's/.*\((.*)\);.*/\1/')
        read -r wall user sys < "$TMP/time"
        cpu=$(echo "$user + $sys" | bc)
        echo "| $vf | $model | $mse | $params | $wall ($cpu) |"
    done
done
