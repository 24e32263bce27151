#!/usr/bin/env bash
# The fit's cost: the README's headline fit command with the paper's optimizer (ga-nm) and
# the default (ga-lm), alternating in one run, and the ratio of their wall and CPU times.
#   scripts/bench-fit.sh [runs] [model] [volfrac]   (default: 3 runs, ard-rsc, 10)
# Prints per run wall and CPU (user + sys) seconds, objective evaluations and MSE6, then the
# medians and ratios ga-nm / ga-lm, and the load average (the machine may be shared: the
# CPU time and the ratios are the comparable figures then).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
cargo build --release --quiet
FF=target/release/foamfit
RUNS="${1:-3}"
MODEL="${2:-ard-rsc}"
VF="${3:-10}"
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT
echo "foamfit fit --model $MODEL --aspect-ratio 4.431135 --volume-fraction 0.$(printf %02d "$VF") data/sph/meyer2020/volfrac$VF/*/A.csv --out p.toml --optimizer OPT"
echo "load average at start: $(cut -d' ' -f1-3 /proc/loadavg), $(nproc) cores"
printf '%-6s %-4s %8s %8s %12s %12s\n' optimizer run wall_s cpu_s evaluations MSE6
for run in $(seq 1 "$RUNS"); do
    for opt in ga-nm ga-lm; do
        /usr/bin/time -f "%e %U %S" -o "$TMP/time" "$FF" fit --model "$MODEL" \
            --aspect-ratio 4.431135 --volume-fraction "0.$(printf %02d "$VF")" \
            data/sph/meyer2020/volfrac"$VF"/*/A.csv --out "$TMP/p.toml" --optimizer "$opt" \
            > "$TMP/out" 2>&1
        read -r wall user sys < "$TMP/time"
        cpu=$(echo "$user + $sys" | bc)
        mse=$(grep -m1 '^MSE6 = ' "$TMP/out" | awk '{print $3}')
        evals=$(grep -m1 'objective evaluations in' "$TMP/out" | sed -E 's/.*; ([0-9]+) objective.*/\1/')
        printf '%-9s %-4s %8s %8s %12s %12s\n' "$opt" "$run" "$wall" "$cpu" "$evals" "$mse"
        echo "$opt $wall $cpu $evals $mse" >> "$TMP/all"
    done
done
echo "load average at end: $(cut -d' ' -f1-3 /proc/loadavg)"
awk '
function median(a, n,   i, j, t) {
    for (i = 1; i <= n; i++) for (j = i + 1; j <= n; j++) if (a[j] < a[i]) { t = a[i]; a[i] = a[j]; a[j] = t }
    return (n % 2) ? a[(n + 1) / 2] : (a[n / 2] + a[n / 2 + 1]) / 2
}
{ k = $1; n[k]++; w[k, n[k]] = $2; c[k, n[k]] = $3; e[k] = $4; m[k] = $5 }
END {
    for (k in n) {
        for (i = 1; i <= n[k]; i++) { ww[i] = w[k, i]; cc[i] = c[k, i] }
        mw[k] = median(ww, n[k]); mc[k] = median(cc, n[k])
        printf "%-6s median wall %.2f s, median CPU %.2f s, %d evaluations, MSE6 %s\n", k, mw[k], mc[k], e[k], m[k]
    }
    printf "ratio ga-nm / ga-lm: wall %.2f, CPU %.2f, evaluations %.2f, MSE6 ga-lm / ga-nm %.5f\n",
        mw["ga-nm"] / mw["ga-lm"], mc["ga-nm"] / mc["ga-lm"], e["ga-nm"] / e["ga-lm"], m["ga-lm"] / m["ga-nm"]
}' "$TMP/all"
