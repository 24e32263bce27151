#!/usr/bin/env bash
# Fits FT, RSC, ARD-RSC, MRD, iARD-RPR and pARD-RPR to the bundled SPH data at 1, 10 and
# 30 vol-% and prints a markdown table (the table in docs/fit.md): MSE6, the number of
# fitted parameters, the parameters, each parameter's relative spread over the
# single-realization fits (rel. std), its local sensitivity verdict (MSE6 rise for a
# +-10 % move: yes >= 1 %, weak >= 0.1 %, NO below; n/a where a move leaves the
# admissible set) and the wall/CPU time of the whole command (/usr/bin/time: CPU = user +
# sys), with the load average before and after (the machine may be shared: then the CPU
# time is the comparable figure).
#   scripts/fit-table.sh [budget] [models...]   (default: default budget, all six models)
#   OPTIMIZER=ga-nm scripts/fit-table.sh ...    (default: foamfit's default, ga-lm)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
cargo build --release --quiet
FF=target/release/foamfit
BUDGET="${1:-default}"
shift || true
MODELS=("$@")
[[ ${#MODELS[@]} -gt 0 ]] || MODELS=(ft rsc ard-rsc mrd iard-rpr pard-rpr)
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT
OPT_ARGS=()
[[ -z "${OPTIMIZER:-}" ]] || OPT_ARGS=(--optimizer "$OPTIMIZER")
echo "foamfit fit --model M --aspect-ratio 4.431135 --volume-fraction 0.V data/sph/meyer2020/volfracV/*/A.csv --out p.toml --budget $BUDGET ${OPT_ARGS[*]:-(optimizer: default, ga-lm)}"
echo "load average at start: $(cut -d' ' -f1-3 /proc/loadavg), $(nproc) cores"
echo
echo "| volfrac | model | n | MSE6 | parameters | rel. spread over realizations | determined (+-10 %) | wall (CPU) s |"
echo "|---|---|---|---|---|---|---|---|"
for vf in 1 10 30; do
    for model in "${MODELS[@]}"; do
        /usr/bin/time -f "%e %U %S" -o "$TMP/time" "$FF" fit --model "$model" \
            --aspect-ratio 4.431135 --volume-fraction "0.$(printf %02d "$vf")" \
            data/sph/meyer2020/volfrac$vf/*/A.csv --out "$TMP/p.toml" --budget "$BUDGET" \
            ${OPT_ARGS[@]+"${OPT_ARGS[@]}"} > "$TMP/out" 2>&1
        mse=$(grep -m1 '^MSE6 = ' "$TMP/out" | awk '{print $3}')
        params=$(grep -m1 "^stage $model " "$TMP/out" | sed -E 's/.*\((.*)\);.*/\1/')
        # The parameter table: name, value, "min .. max" (3 fields), rel.std, the two
        # probes (which may contain spaces) and the verdict (last; "NO (MSE6 flat)").
        table=$(sed -n '/^param /,/^MSE6 = /p' "$TMP/out" | sed '1d;$d')
        n=$(printf '%s\n' "$table" | grep -c .)
        spread=$(printf '%s\n' "$table" | awk '{printf "%s%s %s", (NR>1?", ":""), $1, $6}')
        det=$(printf '%s\n' "$table" | awk '{v=$NF; if (v=="flat)") v="NO";
            printf "%s%s %s", (NR>1?", ":""), $1, v}')
        read -r wall user sys < "$TMP/time"
        cpu=$(echo "$user + $sys" | bc)
        echo "| $vf | $model | $n | $mse | $params | $spread | $det | $wall ($cpu) |"
    done
done
echo
echo "load average at end: $(cut -d' ' -f1-3 /proc/loadavg)"
