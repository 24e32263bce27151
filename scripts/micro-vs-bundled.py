#!/usr/bin/env python3
"""Cross-check of foamfit micro against the bundled SPH data: the MSE6 between the mean of
our realizations and the bundled five-run mean over the common time window, against what two
independent means are expected to differ by (the per-run scatter s^2 estimated from the
bundled runs, s^2 (1/n1 + 1/n2)); the issue asks for at most twice that.

   scripts/micro-vs-bundled.py OURS_DIR data/sph/meyer2020/volfrac10 [A.csv|A-pysph.csv]
"""
import glob, sys, bisect
def load(f):
    return [list(map(float, l.split(','))) for l in open(f) if l.strip()]
def interp(rows, t):
    ts = [r[0] for r in rows]; i = bisect.bisect_left(ts, t)
    if i == 0: return rows[0][1:]
    if i >= len(rows): return rows[-1][1:]
    a, b = rows[i-1], rows[i]; w = (t - a[0]) / (b[0] - a[0])
    return [x + w*(y-x) for x, y in zip(a[1:], b[1:])]
IDX = [0, 1, 2, 4, 5, 8]  # A11 A12 A13 A22 A23 A33 in the 9 components
NAME = sys.argv[3] if len(sys.argv) > 3 else 'A.csv'
ours = [load(f) for f in sorted(glob.glob(sys.argv[1] + '/*/' + NAME))]
ref = [load(f) for f in sorted(glob.glob(sys.argv[2] + '/*/A.csv'))]
tmax = min(r[-1][0] for r in ours + ref)
grid = [r[0] for r in ref[0] if r[0] <= tmax]
def mean(sets, t):
    v = [interp(s, t) for s in sets]; return [sum(c)/len(c) for c in zip(*v)]
def mse6(a, b): return sum((a[k]-b[k])**2 for k in IDX)/6
m_ours = [mean(ours, t) for t in grid]; m_ref = [mean(ref, t) for t in grid]
d = sum(mse6(a, b) for a, b in zip(m_ours, m_ref)) / len(grid)
# per-realization scatter of the reference: each run against the mean of the others
s2 = 0
for k in range(len(ref)):
    others = ref[:k] + ref[k+1:]
    s2 += sum(mse6(interp(ref[k], t), mean(others, t)) for t in grid) / len(grid)
s2 /= len(ref)
n1, n2 = len(ours), len(ref)
# two independent means of n1 and n2 runs differ by s2 (1/n1 + 1/n2) in expectation;
# s2 above is against a mean of n-1 others: per-run variance = s2 * (n-1)/n
var = s2 * (n2 - 1) / n2
expected = var * (1/n1 + 1/n2)
print(f"window 0..{tmax:.2f} s, {len(grid)} times; ours {n1} runs, reference {n2} runs")
print(f"MSE6(our mean, reference mean) = {d:.3e}; per-run scatter s^2 = {var:.3e}; expected for independent means {expected:.3e}; criterion 2x = {2*expected:.3e}: {'within' if d <= 2*expected else 'NOT within'}")
for t in [1, 2, 4, 8, 12.9, 20, 40, 80, 146]:
    if t <= tmax:
        a = mean(ours, t); b = mean(ref, t)
        print(f"  t {t:6.1f}: ours A11 {a[0]:.3f} A22 {a[4]:.3f} A33 {a[8]:.3f} | reference A11 {b[0]:.3f} A22 {b[4]:.3f} A33 {b[8]:.3f}")
