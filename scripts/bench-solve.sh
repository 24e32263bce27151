#!/usr/bin/env bash
# The objective solve's speed: objective evaluations per CPU second of `foamfit fit` with a
# previous build (BEFORE, e.g. a copy of target/release/foamfit made before a change)
# against this worktree's release build, alternating in one run, and the ratio.
#   scripts/bench-solve.sh BEFORE [runs] [model] [volfrac]   (default: 3, ard-rsc, 10)
#   AFTER=other/foamfit scripts/bench-solve.sh BEFORE ...     (instead of building)
# Each run is `foamfit fit --model M ... --no-realizations --threads 1` (one thread, so
# that the CPU time is the work and not rayon's idle spinning). Both builds must give the
# same fit: the script compares the written [model] and [fit] mse6 lines and says so.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
BEFORE="${1:?usage: scripts/bench-solve.sh BEFORE [runs] [model] [volfrac]}"
BEFORE="$(realpath "$BEFORE")"
if [[ -n "${AFTER:-}" ]]; then
    AFTER="$(realpath "$AFTER")"
else
    cargo build --release --quiet
    AFTER=target/release/foamfit
fi
RUNS="${2:-3}"
MODEL="${3:-ard-rsc}"
VF="${4:-10}"
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT
echo "foamfit fit --model $MODEL --aspect-ratio 4.431135 --volume-fraction 0.$(printf %02d "$VF") data/sph/meyer2020/volfrac$VF/*/A.csv --out p.toml --no-realizations --threads 1"
echo "load average at start: $(cut -d' ' -f1-3 /proc/loadavg), $(nproc) cores"
printf '%-7s %-4s %8s %8s %12s %14s %24s\n' build run wall_s cpu_s evaluations evals_per_cpu_s MSE6
for run in $(seq 1 "$RUNS"); do
    for which in before after; do
        bin="$AFTER"
        [[ $which == before ]] && bin="$BEFORE"
        /usr/bin/time -f "%e %U %S" -o "$TMP/time" "$bin" fit --model "$MODEL" \
            --aspect-ratio 4.431135 --volume-fraction "0.$(printf %02d "$VF")" \
            data/sph/meyer2020/volfrac"$VF"/*/A.csv --out "$TMP/$which.toml" \
            --no-realizations --threads 1 > "$TMP/out" 2>&1
        read -r wall user sys < "$TMP/time"
        cpu=$(echo "$user + $sys" | bc)
        evals=$(grep -m1 '^evaluations = ' "$TMP/$which.toml" | awk '{print $3}')
        mse=$(grep -m1 '^mse6 = ' "$TMP/$which.toml" | awk '{print $3}')
        rate=$(echo "scale=1; $evals / $cpu" | bc)
        printf '%-7s %-4s %8s %8s %12s %14s %24s\n' "$which" "$run" "$wall" "$cpu" "$evals" "$rate" "$mse"
        echo "$which $cpu $evals" >> "$TMP/all"
        sed -n '/^\[model\]/,/^$/p' "$TMP/$which.toml" > "$TMP/$which.model"
        grep -E '^mse6' "$TMP/$which.toml" >> "$TMP/$which.model"
    done
    if cmp -s "$TMP/before.model" "$TMP/after.model"; then
        echo "run $run: the same [model] parameters and MSE6 to all 17 digits"
    else
        echo "run $run: the fits DIFFER:"
        diff "$TMP/before.model" "$TMP/after.model" || true
    fi
done
echo "load average at end: $(cut -d' ' -f1-3 /proc/loadavg)"
awk '
function median(a, n,   i, j, t) {
    for (i = 1; i <= n; i++) for (j = i + 1; j <= n; j++) if (a[j] < a[i]) { t = a[i]; a[i] = a[j]; a[j] = t }
    return (n % 2) ? a[(n + 1) / 2] : (a[n / 2] + a[n / 2 + 1]) / 2
}
{ k = $1; n[k]++; c[k, n[k]] = $2; e[k] = $3 }
END {
    for (k in n) {
        for (i = 1; i <= n[k]; i++) cc[i] = c[k, i]
        mc[k] = median(cc, n[k])
        printf "%-6s median CPU %.3f s, %d evaluations, %.1f evaluations per CPU s\n", k, mc[k], e[k], e[k] / mc[k]
    }
    printf "ratio after / before in evaluations per CPU s: %.3f\n", (e["after"] / mc["after"]) / (e["before"] / mc["before"])
}' "$TMP/all"
