#!/usr/bin/env bash
# Cost of the orientation transport: pimpleFoam CPU time per time step with and without
# the fiberOrientation function object, on the paper's cuboid (8 x 10 x 10 = 800 cells)
# and on a box of 40 x 50 x 50 = 100,000 cells, with the Newtonian and the anisotropic
# viscosity (docs/cuboid.md reports the result).
#
#   scripts/bench-transport.sh            # prints a Markdown table
#   REPEATS=5 KEEP=1 scripts/bench-transport.sh
#
# Each case is written by `foamfit prepare cuboid` (Table 4 ARD-RSC, dt 0.025 s, fields
# written only at the end); the variant "without" is the same case with
# functions/fiberOrientation removed from controlDict (foamDictionary -remove). With the
# anisotropic viscosity the fvOption then reads A once from 0/A and keeps it constant, so
# "without" still pays for the fiber stress: the difference is the transport alone.
# `foamfit run` reports the CPU time per step from the solver's ExecutionTime lines
# (rank 0, serial here), without the first step (start-up) and the last (the final write).
# With and without alternate, REPEATS times each; the minimum is kept (the machine is
# shared: the minimum is the least disturbed run).
#
# Environment: FOAMFIT (the foamfit binary; default target/release/foamfit, built if
# missing), REPEATS (default 3), BENCH_DIR (work folder; default a temporary one),
# KEEP=1 (keep the cases), CUBOID_STEPS (default 400), BOX_STEPS (default 30), CASES
# (default "cuboid box").
set -euo pipefail

REPO_DIR="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# shellcheck source=of-env.sh
source "$REPO_DIR/scripts/of-env.sh"

die() { echo "bench-transport.sh: error: $*" >&2; exit 1; }

FOAMFIT="${FOAMFIT:-$REPO_DIR/target/release/foamfit}"
if [[ ! -x "$FOAMFIT" ]]; then
    (cd "$REPO_DIR" && cargo build --release --quiet) || die "cargo build --release failed"
fi
REPEATS="${REPEATS:-3}"
CUBOID_STEPS="${CUBOID_STEPS:-400}"
BOX_STEPS="${BOX_STEPS:-30}"
PARAMS="$REPO_DIR/of-cases/params/ard-rsc-table4.toml"
DT=0.025
command -v foamDictionary >/dev/null || die "foamDictionary not found (scripts/install-openfoam.sh)"

if [[ -n "${BENCH_DIR:-}" ]]; then
    WORK="$BENCH_DIR"
    mkdir -p "$WORK"
else
    WORK="$(mktemp -d -t foamfit-bench.XXXXXX)"
fi
if [[ "${KEEP:-0}" != 1 && -z "${BENCH_DIR:-}" ]]; then
    trap 'rm -rf "$WORK"' EXIT
fi

# cpu_per_step CASE: runs the case, prints ms of CPU per step.
cpu_per_step() {
    local out
    out="$("$FOAMFIT" run "$1" 2>&1)" || { echo "$out" >&2; die "foamfit run $1 failed"; }
    sed -n 's/.*, \([0-9.]*\) ms CPU per step.*/\1/p' <<<"$out" | head -n1
}

min() { awk 'BEGIN { m = "" } { if (m == "" || $1 < m) m = $1 } END { print m }'; }

echo "| case | cells | viscosity | steps | with [ms/step] | without [ms/step] | ratio | transport [ms/step] | transport [us/cell/step] |"
echo "|------|------:|-----------|------:|---------------:|------------------:|------:|--------------------:|-------------------------:|"
for spec in "cuboid 8,10,10 $CUBOID_STEPS 800" "box 40,50,50 $BOX_STEPS 100000"; do
    read -r name cells steps ncells <<<"$spec"
    [[ " ${CASES:-cuboid box} " == *" $name "* ]] || continue
    end=$(awk -v n="$steps" -v dt="$DT" 'BEGIN { printf "%.10g", n*dt }')
    for visc in newtonian aniso; do
        with="$WORK/$name-$visc-with"
        without="$WORK/$name-$visc-without"
        "$FOAMFIT" prepare cuboid --params "$PARAMS" --out "$with" --cells "$cells" \
            --end-time "$end" --dt "$DT" --write-interval "$end" --viscosity "$visc" \
            --force 2>/dev/null || die "prepare $with failed"
        rm -rf "$without"
        cp -r "$with" "$without"
        foamDictionary -entry functions/fiberOrientation -remove \
            "$without/system/controlDict" >/dev/null 2>&1 ||
            die "foamDictionary -remove failed on $without"
        grep -q "type *fiberOrientation" "$without/system/controlDict" &&
            die "the function object is still in $without/system/controlDict"
        t_with=()
        t_without=()
        for ((r = 0; r < REPEATS; r++)); do
            t_with+=("$(cpu_per_step "$with")")
            t_without+=("$(cpu_per_step "$without")")
        done
        echo "$name $visc: with ${t_with[*]}, without ${t_without[*]} ms/step" >&2
        a=$(printf '%s\n' "${t_with[@]}" | min)
        b=$(printf '%s\n' "${t_without[@]}" | min)
        awk -v n="$name" -v c="$ncells" -v v="$visc" -v s="$steps" -v a="$a" -v b="$b" 'BEGIN {
            printf "| %s | %d | %s | %d | %.3f | %.3f | %.3f | %.3f | %.3f |\n",
                n, c, v, s, a, b, a/b, a - b, (a - b)*1e3/c
        }'
    done
done
echo "REPEATS=$REPEATS; the table has the minimum of the runs listed above" >&2
