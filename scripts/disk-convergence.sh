#!/usr/bin/env bash
# The centre-gated disk against the streamline reference: error and cost for a set of
# resolutions and advection schemes (docs/disk.md). Each run is prepared, run (niced) and
# cross-checked; one CSV row per run:
#   scheme,cells_radial,cells_gap,cells,steps,cpu_s,max,rms,core,shell,near_wall,
#   max_r_ge_2ri,gradient,transport,steady_change
# (max |A_OF - A_ref| over the cells of each group, any component; max_r_ge_2ri: only
# cells with r >= 2 r_inner, away from the gate; gradient: the streamline ODE with the
# discrete L = T(fvc::grad(U)) against the exact L; transport: OpenFOAM against that.)
#
# Usage: scripts/disk-convergence.sh OUT.csv PARAMS.toml "SCHEME:NR:NZ ..." [prepare flags]
#   e.g. scripts/disk-convergence.sh docs/disk-convergence.csv of-cases/params/ft-ci0.01.toml \
#          "upwind:100:5 upwind:100:11 linearUpwind:100:11"
# Environment: FOAMFIT (the binary; default target/release/foamfit), WORK (scratch
# folder; default a temporary one, removed at the end), KEEP=1 keeps the cases.
set -euo pipefail
out=${1:?usage: $0 OUT.csv PARAMS.toml "SCHEME:NR:NZ ..." [prepare flags]}
params=${2:?params file}
runs=${3:?runs}
shift 3
here=$(cd "$(dirname "$0")/.." && pwd)
foamfit=${FOAMFIT:-$here/target/release/foamfit}
work=${WORK:-$(mktemp -d /tmp/disk-convergence.XXXXXX)}
mkdir -p "$work"
[ -s "$out" ] || echo "scheme,cells_radial,cells_gap,cells,steps,cpu_s,max,rms,core,shell,near_wall,max_r_ge_2ri,gradient,transport,steady_change" >"$out"
for run in $runs; do
    IFS=: read -r scheme nr nz <<<"$run"
    case="$work/disk-$scheme-$nr-$nz"
    nice -n 10 "$foamfit" prepare disk --params "$params" --cells-radial "$nr" --cells-gap "$nz" \
        --div-scheme "$scheme" --out "$case" --force "$@" 2>"$case.prepare.log"
    # cpu_s: user + system CPU seconds of `foamfit run` (blockMesh, writeCellCentres and
    # the solver; scalarTransportFoam prints no ExecutionTime per step)
    /usr/bin/time -f '%U %S' -o "$case.time" nice -n 10 "$foamfit" run "$case" >"$case.run.log" 2>&1
    # crosscheck exits non-zero above its tolerance; the table wants the numbers anyway
    nice -n 10 "$foamfit" crosscheck "$case" --tol 1e9 --csv "$case.csv" 2>"$case.check.log"
    log="$case/log.scalarTransportFoam"
    steps=$(grep -c '^Time = ' "$log")
    cpu=$(awk '{printf "%.2f", $1 + $2}' "$case.time")
    steady=$(grep 'steady: max' "$case.check.log" | sed 's/.*= \([^ ]*\) over all cells.*/\1/')
    ri=$(awk '/^rInner/ {gsub(";","",$2); print $2}' "$case/system/foamfitDisk")
    awk -F, -v s="$scheme" -v nr="$nr" -v nz="$nz" -v steps="$steps" -v cpu="$cpu" \
        -v ri="$ri" -v steady="$steady" '
        NR == 1 { for (i = 1; i <= NF; i++) col[$i] = i; next }
        {
            e = $col["err"]; z = $col["x3_over_b"]; if (z < 0) z = -z
            n++; ss += e * e; if (e > m) m = e
            if (z < 0.3) { if (e > core) core = e } else if (z > 0.8) { if (e > wall) wall = e } else { if (e > shell) shell = e }
            if ($col["r"] >= 2 * ri && e > far) far = e
            g = $col["err_gradient"]; t = $col["err_transport"]
            if (g != "" && g > gm) gm = g
            if (t != "" && t > tm) tm = t
        }
        END {
            printf "%s,%d,%d,%d,%d,%s,%.4e,%.4e,%.4e,%.4e,%.4e,%.4e,%.4e,%.4e,%s\n",
                s, nr, nz, n, steps, cpu, m, sqrt(ss / n), core, shell, wall, far, gm, tm, steady
        }' "$case.csv" | tee -a "$out"
    [ "${KEEP:-0}" = 1 ] || rm -rf "$case"
done
[ -n "${WORK:-}" ] || [ "${KEEP:-0}" = 1 ] || rm -rf "$work"
