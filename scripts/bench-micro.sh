#!/usr/bin/env bash
# Speed of `foamfit micro`, printed as ratios measured in one run:
#  1. one meyer2020 realization at 10 vol-% (68 fibers, 3,375 particles) over STRAIN strain
#     units on 1 and on 2 threads, projected to the bundled data's 146 strain units, against
#     PySPH's example on these 2 cores (52 s wall per strain unit, measured here; the bundled
#     run recorded 9,590 CPU-s for 146 strain) and against the issue's 10 min;
#  2. where the time goes (record.toml's [cost]);
#  3. how the cost grows with particles (box 10, 15, 20 dx) and fibers (0, 10, 30 vol-%).
# Run it on a quiet machine; it prints the load.
#
#   scripts/bench-micro.sh [STRAIN]
set -euo pipefail
REPO_DIR="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$REPO_DIR"
STRAIN="${1:-2}"
cargo build --release --quiet
FF="$REPO_DIR/target/release/foamfit"
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT
echo "load before: $(cut -d' ' -f1-3 /proc/loadavg)"

field() { awk -v k="$2" -F' = ' '$1 == k { print $2 }' "$1"; }

run() { # name threads box phi
    local out="$TMP/$1"
    RAYON_NUM_THREADS="$2" "$FF" micro --preset meyer2020 --box-edge "$3" --volume-fraction "$4" \
        --end-strain "$STRAIN" --output-interval 0.1 --realizations 1 --no-plot --out "$out" --force \
        > /dev/null 2>&1
    local rec="$out/1/record.toml"
    local wall steps particles
    wall=$(field "$rec" wall_time_s); steps=$(field "$rec" steps); particles=$(field "$rec" particles)
    echo "$1 $2 $3 $4 $wall $steps $particles"
}

echo
echo "1. one realization, meyer2020, 10 vol-%, $STRAIN strain units"
for threads in 1 2; do
    read -r _ th _ _ wall steps particles < <(run "t$threads" "$threads" 15 0.1)
    awk -v th="$th" -v w="$wall" -v s="$STRAIN" -v n="$steps" -v p="$particles" 'BEGIN {
        per = w / s; full = per * 146.298;
        printf "   %d thread(s): %.2f s wall per strain unit, %.3f ms per step, %.2f us per particle-step\n", th, per, 1e3 * w / n, 1e6 * w * th / (n * p);
        printf "     146 strain units: %.1f min wall (the issue: <= 10 min); PySPH here 52 s/strain: %.1fx faster; PySPH recorded 9590 CPU-s: %.1fx fewer CPU-s\n", full / 60, 52 / per, 9590 / (full * th) }'
done
echo "   where the time goes (2 threads):"
sed -n '/^\[cost\]/,$p' "$TMP/t2/1/record.toml" | awk -F' = ' 'NR > 1 && NF == 2 { t[$1] = $2; s += $2 } END { for (k in t) printf "     %-30s %5.1f %%\n", k, 100 * t[k] / s }'

echo
echo "2. cost with particles and fibers (2 threads, us per particle-step x threads)"
for case in "15 0.0" "15 0.01" "15 0.3" "10 0.1" "20 0.1"; do
    read -r box phi <<< "$case"
    read -r _ th _ _ wall steps particles < <(run "b$box-$phi" 2 "$box" "$phi")
    awk -v b="$box" -v f="$phi" -v w="$wall" -v n="$steps" -v p="$particles" -v th="$th" 'BEGIN {
        printf "   box %2d dx (%5d particles), %4.0f vol-%%: %.2f us per particle-step, %d steps\n", b, p, 100 * f, 1e6 * w * th / (n * p), n }'
done
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
