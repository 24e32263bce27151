//! Tensor algebra for second- and fourth-order orientation tensors.
//!
//! * [`SymTensor`]: a symmetric 3x3 tensor stored as its six independent components in the
//!   order `[A11, A12, A13, A22, A23, A33]` (the order of foamfit's CSV files and of
//!   OpenFOAM's `symmTensor`: xx, xy, xz, yy, yz, zz).
//! * [`Tensor4`]: a fourth-order tensor with the minor symmetries `ijkl = jikl = ijlk` and the
//!   major symmetry `ijkl = klij`, stored as a symmetric 6x6 matrix over index pairs in the
//!   same order. Fully symmetric closures (IBOF5, linear, ORW3) fill it with a fully symmetric
//!   tensor; the quadratic closure `A_ij A_kl` only has the minor and major symmetries.
//! * [`symmetric_eigen`]: a cyclic Jacobi eigen-decomposition of a symmetric 3x3 matrix with a
//!   hard bound on the number of sweeps, exact for the degenerate inputs that matter here
//!   (diagonal, double and triple eigenvalues).
//! * [`project_orientation`] (the nearest tensor with trace 1 and no negative eigenvalue)
//!   and [`psd_by_minors`] (positive semi-definiteness without an eigen-decomposition).

use nalgebra::Matrix3;

/// Index pairs of the six independent components, in storage order.
pub const PAIRS: [(usize, usize); 6] = [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)];

/// Storage index of the pair `(i, j)` (either order).
pub const fn pair_index(i: usize, j: usize) -> usize {
    const MAP: [[usize; 3]; 3] = [[0, 1, 2], [1, 3, 4], [2, 4, 5]];
    MAP[i][j]
}

/// Multiplicity of a pair in a double contraction: 1 on the diagonal, 2 off it.
pub const PAIR_WEIGHT: [f64; 6] = [1.0, 2.0, 2.0, 1.0, 2.0, 1.0];

/// Component names in storage order, as used in CSV headers.
pub const COMPONENT_NAMES: [&str; 6] = ["A11", "A12", "A13", "A22", "A23", "A33"];

/// A symmetric second-order tensor `[A11, A12, A13, A22, A23, A33]`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SymTensor(pub [f64; 6]);

impl SymTensor {
    /// The identity tensor.
    pub const IDENTITY: SymTensor = SymTensor([1.0, 0.0, 0.0, 1.0, 0.0, 1.0]);

    /// The isotropic orientation state `I/3`.
    pub fn isotropic() -> Self {
        SymTensor([1.0 / 3.0, 0.0, 0.0, 1.0 / 3.0, 0.0, 1.0 / 3.0])
    }

    /// All fibers along the unit vector `p`: `A = p p`.
    pub fn aligned(p: [f64; 3]) -> Self {
        let n = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
        let q = [p[0] / n, p[1] / n, p[2] / n];
        SymTensor(PAIRS.map(|(i, j)| q[i] * q[j]))
    }

    /// Component `(i, j)`, zero-based.
    #[inline]
    pub fn get(&self, i: usize, j: usize) -> f64 {
        self.0[pair_index(i, j)]
    }

    pub fn trace(&self) -> f64 {
        self.0[0] + self.0[3] + self.0[5]
    }

    /// Double contraction `A:B = A_ij B_ij`.
    #[inline]
    pub fn ddot(&self, other: &SymTensor) -> f64 {
        let mut s = 0.0;
        for k in 0..6 {
            s += PAIR_WEIGHT[k] * self.0[k] * other.0[k];
        }
        s
    }

    pub fn determinant(&self) -> f64 {
        let [a11, a12, a13, a22, a23, a33] = self.0;
        a11 * (a22 * a33 - a23 * a23) - a12 * (a12 * a33 - a23 * a13)
            + a13 * (a12 * a23 - a22 * a13)
    }

    /// Second invariant `II = (tr(A)^2 - A:A)/2`.
    pub fn second_invariant(&self) -> f64 {
        let t = self.trace();
        0.5 * (t * t - self.ddot(self))
    }

    /// Matrix product `A.B` of two symmetric tensors, symmetrised (exact when they commute,
    /// as for `A.A`).
    pub fn dot_sym(&self, other: &SymTensor) -> SymTensor {
        SymTensor::from_matrix_sym(&(self.to_matrix() * other.to_matrix()))
    }

    pub fn to_matrix(&self) -> Matrix3<f64> {
        let [a11, a12, a13, a22, a23, a33] = self.0;
        Matrix3::new(a11, a12, a13, a12, a22, a23, a13, a23, a33)
    }

    /// The symmetric part of a 3x3 matrix. (A loop, not `PAIRS.map`: on the hot path of
    /// every rate, and rustc did not always inline the array map's closure.)
    #[inline]
    pub fn from_matrix_sym(m: &Matrix3<f64>) -> SymTensor {
        let mut r = [0.0; 6];
        for (k, &(i, j)) in PAIRS.iter().enumerate() {
            r[k] = 0.5 * (m[(i, j)] + m[(j, i)]);
        }
        SymTensor(r)
    }

    pub fn scale(&self, s: f64) -> SymTensor {
        SymTensor(self.0.map(|x| x * s))
    }

    pub fn add(&self, other: &SymTensor) -> SymTensor {
        let mut r = self.0;
        for (x, y) in r.iter_mut().zip(other.0.iter()) {
            *x += y;
        }
        SymTensor(r)
    }

    pub fn sub(&self, other: &SymTensor) -> SymTensor {
        self.add(&other.scale(-1.0))
    }

    /// Largest absolute component difference.
    pub fn max_abs_diff(&self, other: &SymTensor) -> f64 {
        self.0
            .iter()
            .zip(other.0.iter())
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max)
    }

    pub fn is_finite(&self) -> bool {
        self.0.iter().all(|x| x.is_finite())
    }

    /// Eigenvalues in descending order.
    pub fn eigenvalues(&self) -> [f64; 3] {
        symmetric_eigen(self).values
    }

    pub fn min_eigenvalue(&self) -> f64 {
        self.eigenvalues()[2]
    }

    /// Whether every eigenvalue is at least `m`: `A - m I` positive semi-definite, by its
    /// seven principal minors (all non-negative: Sylvester's criterion for
    /// semi-definiteness). About 30 flops against the several hundred (and the square
    /// roots) of a Jacobi eigen-decomposition, so a cheap certificate where only a bound
    /// is needed.
    pub fn eigenvalues_at_least(&self, m: f64) -> bool {
        let [a, b, d, e, f, g] = self.0;
        // [[a, b, d], [b, e, f], [d, f, g]] shifted by -m.
        let (a, e, g) = (a - m, e - m, g - m);
        let m2 = [a * e - b * b, a * g - d * d, e * g - f * f];
        let det = a * (e * g - f * f) - b * (b * g - f * d) + d * (b * f - e * d);
        a >= 0.0 && e >= 0.0 && g >= 0.0 && m2.iter().all(|&x| x >= 0.0) && det >= 0.0
    }
}

/// A fourth-order tensor with minor and major symmetries, as a 6x6 matrix over index pairs
/// (storage order of [`PAIRS`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tensor4(pub [[f64; 6]; 6]);

impl Tensor4 {
    pub fn zero() -> Self {
        Tensor4([[0.0; 6]; 6])
    }

    /// Component `ijkl`, zero-based.
    #[inline]
    pub fn get(&self, i: usize, j: usize, k: usize, l: usize) -> f64 {
        self.0[pair_index(i, j)][pair_index(k, l)]
    }

    /// Double contraction on the last pair, `(T:B)_ij = T_ijkl B_kl`.
    #[inline]
    pub fn ddot(&self, b: &SymTensor) -> SymTensor {
        let mut w = [0.0; 6];
        for t in 0..6 {
            w[t] = PAIR_WEIGHT[t] * b.0[t];
        }
        let mut r = [0.0; 6];
        for s in 0..6 {
            let row = &self.0[s];
            r[s] = row[0] * w[0]
                + row[1] * w[1]
                + row[2] * w[2]
                + row[3] * w[3]
                + row[4] * w[4]
                + row[5] * w[5];
        }
        SymTensor(r)
    }

    /// Fill a tensor from a function of the four indices evaluated once per pair of pairs.
    pub fn from_fn(f: impl Fn(usize, usize, usize, usize) -> f64) -> Self {
        let mut m = [[0.0; 6]; 6];
        for s in 0..6 {
            for t in s..6 {
                let (i, j) = PAIRS[s];
                let (k, l) = PAIRS[t];
                let v = f(i, j, k, l);
                m[s][t] = v;
                m[t][s] = v;
            }
        }
        Tensor4(m)
    }

    /// Largest deviation from full index symmetry, `max |T_ijkl - T_ikjl|` over all indices.
    /// Zero for a fully symmetric tensor (minor and major symmetries hold by storage).
    pub fn full_symmetry_defect(&self) -> f64 {
        let mut worst: f64 = 0.0;
        for i in 0..3 {
            for j in 0..3 {
                for k in 0..3 {
                    for l in 0..3 {
                        worst = worst.max((self.get(i, j, k, l) - self.get(i, k, j, l)).abs());
                    }
                }
            }
        }
        worst
    }
}

/// Eigen-decomposition of a symmetric 3x3 tensor.
#[derive(Debug, Clone, Copy)]
pub struct SymEigen {
    /// Eigenvalues, descending.
    pub values: [f64; 3],
    /// Unit eigenvectors, `vectors[n]` belongs to `values[n]`.
    pub vectors: [[f64; 3]; 3],
    /// Jacobi sweeps used (bounded by [`MAX_JACOBI_SWEEPS`]).
    pub sweeps: u32,
}

/// Hard bound on Jacobi sweeps. Cyclic Jacobi converges quadratically; double precision is
/// reached in 4 to 6 sweeps for any 3x3 input, so the bound is never the limiting factor,
/// it only guarantees termination (the reason not to use an unbounded iterative solver).
pub const MAX_JACOBI_SWEEPS: u32 = 32;

/// Cyclic Jacobi eigen-decomposition (Golub & Van Loan, Alg. 8.5.3) of a symmetric 3x3
/// tensor. Terminates in at most [`MAX_JACOBI_SWEEPS`] sweeps; diagonal inputs (including
/// degenerate ones such as `diag(1,0,0)` or `I/3`) are returned exactly after zero rotations.
pub fn symmetric_eigen(a: &SymTensor) -> SymEigen {
    let mut m = [[0.0f64; 3]; 3];
    for (s, &(i, j)) in PAIRS.iter().enumerate() {
        m[i][j] = a.0[s];
        m[j][i] = a.0[s];
    }
    let mut v = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let mut sweeps = 0;
    let scale = (m[0][0] * m[0][0]
        + m[1][1] * m[1][1]
        + m[2][2] * m[2][2]
        + 2.0 * (m[0][1] * m[0][1] + m[0][2] * m[0][2] + m[1][2] * m[1][2]))
        .sqrt();
    let tiny = f64::EPSILON * f64::EPSILON * scale.max(f64::MIN_POSITIVE);
    while sweeps < MAX_JACOBI_SWEEPS {
        let off = m[0][1] * m[0][1] + m[0][2] * m[0][2] + m[1][2] * m[1][2];
        if off.sqrt() <= tiny || !off.is_finite() {
            break;
        }
        sweeps += 1;
        for &(p, q) in &[(0usize, 1usize), (0, 2), (1, 2)] {
            let apq = m[p][q];
            if apq == 0.0 {
                continue;
            }
            let theta = (m[q][q] - m[p][p]) / (2.0 * apq);
            let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
            let t = if theta == 0.0 { 1.0 } else { t };
            let c = 1.0 / (t * t + 1.0).sqrt();
            let s = t * c;
            // Rotate rows/columns p and q of m (m <- J^T m J).
            for k in 0..3 {
                let mkp = m[k][p];
                let mkq = m[k][q];
                m[k][p] = c * mkp - s * mkq;
                m[k][q] = s * mkp + c * mkq;
            }
            for k in 0..3 {
                let mpk = m[p][k];
                let mqk = m[q][k];
                m[p][k] = c * mpk - s * mqk;
                m[q][k] = s * mpk + c * mqk;
            }
            m[p][q] = 0.0;
            m[q][p] = 0.0;
            for row in v.iter_mut() {
                let vkp = row[p];
                let vkq = row[q];
                row[p] = c * vkp - s * vkq;
                row[q] = s * vkp + c * vkq;
            }
        }
    }
    let mut order = [0usize, 1, 2];
    order.sort_by(|&x, &y| m[y][y].total_cmp(&m[x][x]));
    let values = order.map(|n| m[n][n]);
    let vectors = order.map(|n| [v[0][n], v[1][n], v[2][n]]);
    SymEigen {
        values,
        vectors,
        sweeps,
    }
}

/// The nearest orientation tensor of a measured one: clips negative eigenvalues and
/// renormalises the trace to 1. `None` when nothing positive is left (or not finite).
pub fn project_orientation(a: &SymTensor) -> Option<SymTensor> {
    let e = symmetric_eigen(a);
    let l = e.values.map(|x| x.max(0.0));
    let s: f64 = l.iter().sum();
    if !(s > 0.0 && s.is_finite()) {
        return None;
    }
    let mut r = [0.0; 6];
    for (v, ln) in e.vectors.iter().zip(l) {
        for (k, &(i, j)) in PAIRS.iter().enumerate() {
            r[k] += ln / s * v[i] * v[j];
        }
    }
    Some(SymTensor(r))
}

/// Whether `c + tol I` is positive semi-definite, by its seven principal minors (all must
/// be non-negative: Sylvester's criterion for semi-definiteness).
pub fn psd_by_minors(c: &SymTensor, tol: f64) -> bool {
    // `a - (-tol)` is `a + tol` bit for bit.
    c.eigenvalues_at_least(-tol)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn reconstruct(e: &SymEigen) -> SymTensor {
        SymTensor(PAIRS.map(|(i, j)| {
            (0..3)
                .map(|n| e.values[n] * e.vectors[n][i] * e.vectors[n][j])
                .sum()
        }))
    }

    fn check_orthonormal(e: &SymEigen) {
        for a in 0..3 {
            for b in 0..3 {
                let d: f64 = (0..3).map(|k| e.vectors[a][k] * e.vectors[b][k]).sum();
                let want = if a == b { 1.0 } else { 0.0 };
                assert!((d - want).abs() < 1e-13, "v{a}.v{b} = {d}");
            }
        }
    }

    #[test]
    fn degenerate_inputs_are_exact() {
        for a in [
            SymTensor([1.0, 0.0, 0.0, 0.0, 0.0, 0.0]),
            SymTensor::isotropic(),
            SymTensor([0.5, 0.0, 0.0, 0.5, 0.0, 0.0]),
            SymTensor([0.0; 6]),
        ] {
            let e = symmetric_eigen(&a);
            assert_eq!(e.sweeps, 0);
            check_orthonormal(&e);
            assert!(reconstruct(&e).max_abs_diff(&a) == 0.0);
        }
        let e = symmetric_eigen(&SymTensor([1.0, 0.0, 0.0, 0.0, 0.0, 0.0]));
        assert_eq!(e.values, [1.0, 0.0, 0.0]);
    }

    #[test]
    fn rotated_degenerate_inputs() {
        // A double eigenvalue in a rotated frame: p p with p off-axis, and I/3 + small shear.
        let a = SymTensor::aligned([1.0, 2.0, -0.5]);
        let e = symmetric_eigen(&a);
        check_orthonormal(&e);
        assert!(reconstruct(&e).max_abs_diff(&a) < 1e-14);
        assert!((e.values[0] - 1.0).abs() < 1e-14);
        assert!(e.values[1].abs() < 1e-14 && e.values[2].abs() < 1e-14);
        let b = SymTensor::isotropic().add(&SymTensor([0.0, 1e-12, 0.0, 0.0, 0.0, 0.0]));
        let e = symmetric_eigen(&b);
        check_orthonormal(&e);
        assert!(reconstruct(&e).max_abs_diff(&b) < 1e-15);
        assert!(e.sweeps <= 3);
    }

    #[test]
    fn random_inputs_converge_quickly() {
        let mut seed = 12345u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        };
        for _ in 0..2000 {
            let a = SymTensor([rnd(), rnd(), rnd(), rnd(), rnd(), rnd()]);
            let e = symmetric_eigen(&a);
            assert!(e.sweeps <= 8, "sweeps {}", e.sweeps);
            check_orthonormal(&e);
            assert!(reconstruct(&e).max_abs_diff(&a) < 1e-14);
            assert!(e.values[0] >= e.values[1] && e.values[1] >= e.values[2]);
        }
    }

    /// The minors certificate agrees with the Jacobi eigenvalues: random orientation-like
    /// tensors (`Q diag(l) Q^T` with a random rotation and eigenvalues summing to 1, the
    /// smallest below 1e-4 as near the fit's rank-one start) against shifts `m` away from
    /// the smallest eigenvalue by more than its rounding, and the rank-one and isotropic
    /// states.
    #[test]
    fn eigenvalues_at_least_agrees_with_jacobi() {
        let mut seed = 777u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let (mut above, mut below) = (0, 0);
        for _ in 0..5000 {
            // The second eigenvalue at least 1e-4, so that the shifted determinant
            // (l2 - m)(l3 - m) l1 stays far above its rounding (1e-16) for |m - l3| >= 1e-9.
            let l = [rnd(), 1e-4 + rnd() * rnd(), 1e-4 * rnd().powi(4)];
            let sum: f64 = l.iter().sum();
            let l = l.map(|x| x / sum);
            let axis = [rnd() - 0.5, rnd() - 0.5, rnd() - 0.5];
            let q = nalgebra::Rotation3::from_scaled_axis(nalgebra::Vector3::from(axis) * 6.0);
            let m3 = q.matrix()
                * Matrix3::from_diagonal(&nalgebra::Vector3::from(l))
                * q.matrix().transpose();
            let a = SymTensor::from_matrix_sym(&m3);
            let lmin = a.min_eigenvalue();
            for m in [
                lmin - 1e-9,
                lmin - 1e-6,
                lmin + 1e-9,
                lmin + 1e-6,
                -1e-6,
                0.0,
            ] {
                if (m - lmin).abs() < 1e-9 * 0.5 {
                    continue;
                }
                let want = lmin >= m;
                assert_eq!(a.eigenvalues_at_least(m), want, "{a:?} lmin {lmin} m {m}");
                if want {
                    above += 1;
                } else {
                    below += 1;
                }
            }
        }
        assert!(above > 1000 && below > 1000, "{above} {below}");
        assert!(SymTensor([1.0, 0.0, 0.0, 0.0, 0.0, 0.0]).eigenvalues_at_least(0.0));
        assert!(!SymTensor([1.0, 0.0, 0.0, 0.0, 0.0, 0.0]).eigenvalues_at_least(1e-300));
        assert!(SymTensor::isotropic().eigenvalues_at_least(1.0 / 3.0 - 1e-15));
        assert!(!SymTensor::isotropic().eigenvalues_at_least(1.0 / 3.0 + 1e-15));
    }

    #[test]
    fn non_finite_input_terminates() {
        let e = symmetric_eigen(&SymTensor([f64::NAN, 1.0, 0.0, 1.0, 0.0, 1.0]));
        assert!(e.sweeps <= MAX_JACOBI_SWEEPS);
        let e = symmetric_eigen(&SymTensor([f64::INFINITY, 1.0, 0.0, 1.0, 0.0, 1.0]));
        assert!(e.sweeps <= MAX_JACOBI_SWEEPS);
    }

    #[test]
    fn invariants() {
        let a = SymTensor([0.5, 0.1, 0.05, 0.3, 0.02, 0.2]);
        let m = a.to_matrix();
        assert!((a.determinant() - m.determinant()).abs() < 1e-15);
        let ev = a.eigenvalues();
        let ii = ev[0] * ev[1] + ev[1] * ev[2] + ev[0] * ev[2];
        assert!((a.second_invariant() - ii).abs() < 1e-14);
    }

    #[test]
    fn psd_by_minors_agrees_with_the_eigenvalues() {
        let mut seed = 17u64;
        let mut rnd = move || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for _ in 0..2000 {
            let c = SymTensor([rnd(), rnd(), rnd(), rnd(), rnd(), rnd()]);
            let lmin = c.min_eigenvalue();
            if lmin.abs() > 1e-9 {
                assert_eq!(psd_by_minors(&c, 0.0), lmin >= 0.0, "{c:?} {lmin}");
            }
        }
        // Singular PSD (rank 1) passes with the tolerance.
        assert!(psd_by_minors(&SymTensor::aligned([1.0, 2.0, 0.5]), 1e-12));
    }

    #[test]
    fn projection_keeps_orientation_tensors_and_repairs_near_ones() {
        let a = SymTensor([0.5, 0.1, 0.05, 0.3, 0.02, 0.2]);
        let p = project_orientation(&a).unwrap();
        assert!(p.max_abs_diff(&a) < 1e-14, "{p:?}");
        let near = SymTensor([1.0005, 0.0, 0.0, -0.0002, 0.0, 0.0]);
        let p = project_orientation(&near).unwrap();
        assert!(
            (p.trace() - 1.0).abs() < 1e-14 && p.min_eigenvalue() >= 0.0,
            "{p:?}"
        );
        assert!(project_orientation(&SymTensor([-1.0, 0.0, 0.0, 0.0, 0.0, 0.0])).is_none());
    }
}
