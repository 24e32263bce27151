//! Closure approximations `A4 ~ f(A)` for the fourth-order orientation tensor.
//!
//! Every closure is a value behind the [`Closure`] trait; [`ClosureKind`] names them for the
//! CLI and TOML files. Adding a closure means adding a struct, its `impl Closure` and one arm
//! in [`ClosureKind`], all in this file.
//!
//! * IBOF5: invariant-based optimal fitting, Chung & Kwon, J. Rheol. 46 (2002) 169, with the
//!   coefficient table used by Tucker's book tools (fully symmetric, contracts exactly).
//! * Linear (Hand 1962 / Advani & Tucker 1987, 3-D form), quadratic (Doi, `A_ij A_kl`,
//!   exact for perfectly aligned fibers), hybrid (Advani & Tucker 1990,
//!   `f = 1 - 27 det A`), ORW3 (Chung & Kwon, Polym. Compos. 22 (2001) 636).
//!
//! The quadratic closure, and therefore the hybrid, have only the minor and major index
//! symmetries and contract to `A` over the last index pair only: that is the closures'
//! nature, not an implementation shortcut ([`Closure::fully_symmetric`] says which).

use crate::numerics::tensor::{symmetric_eigen, SymTensor, Tensor4};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// A closure approximation.
pub trait Closure: Send + Sync {
    /// The CLI/TOML name.
    fn name(&self) -> &'static str;
    /// The approximated fourth-order tensor.
    fn a4(&self, a: &SymTensor) -> Tensor4;
    /// Whether the result is symmetric in all four indices.
    fn fully_symmetric(&self) -> bool {
        true
    }
    /// `A4(A):B` for each `B` in `bs`, written to the same position of `out`. The models
    /// only ever need these contractions; closures may compute them without forming `A4`.
    fn contract(&self, a: &SymTensor, bs: &[SymTensor], out: &mut [SymTensor]) {
        let a4 = self.a4(a);
        for (b, o) in bs.iter().zip(out.iter_mut()) {
            *o = a4.ddot(b);
        }
    }
}

/// The closures foamfit knows, by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum ClosureKind {
    #[default]
    Ibof5,
    Hybrid,
    Quadratic,
    Linear,
    Orw3,
}

impl ClosureKind {
    pub const ALL: [ClosureKind; 5] = [
        ClosureKind::Ibof5,
        ClosureKind::Hybrid,
        ClosureKind::Quadratic,
        ClosureKind::Linear,
        ClosureKind::Orw3,
    ];

    pub fn build(self) -> Box<dyn Closure> {
        match self {
            ClosureKind::Ibof5 => Box::new(Ibof5),
            ClosureKind::Hybrid => Box::new(Hybrid),
            ClosureKind::Quadratic => Box::new(Quadratic),
            ClosureKind::Linear => Box::new(Linear),
            ClosureKind::Orw3 => Box::new(Orw3),
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            ClosureKind::Ibof5 => "ibof5",
            ClosureKind::Hybrid => "hybrid",
            ClosureKind::Quadratic => "quadratic",
            ClosureKind::Linear => "linear",
            ClosureKind::Orw3 => "orw3",
        }
    }
}

impl fmt::Display for ClosureKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for ClosureKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        ClosureKind::ALL
            .into_iter()
            .find(|k| k.name() == s.to_ascii_lowercase())
            .ok_or_else(|| {
                format!("unknown closure '{s}' (expected one of: ibof5, hybrid, quadratic, linear, orw3)")
            })
    }
}

/// Fully symmetric part of the dyadic product of two symmetric tensors,
/// `Sym(X Y)_ijkl = (X_ij Y_kl + X_ik Y_jl + X_il Y_jk + X_kl Y_ij + X_jl Y_ik + X_jk Y_il)/6`.
#[inline]
fn sym_dyad(x: &[[f64; 3]; 3], y: &[[f64; 3]; 3], i: usize, j: usize, k: usize, l: usize) -> f64 {
    (x[i][j] * y[k][l]
        + x[i][k] * y[j][l]
        + x[i][l] * y[j][k]
        + x[k][l] * y[i][j]
        + x[j][l] * y[i][k]
        + x[j][k] * y[i][l])
        / 6.0
}

fn full(a: &SymTensor) -> [[f64; 3]; 3] {
    let [a11, a12, a13, a22, a23, a33] = a.0;
    [[a11, a12, a13], [a12, a22, a23], [a13, a23, a33]]
}

const DELTA: [[f64; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

/// Linear closure (exact for the isotropic state).
#[derive(Debug, Clone, Copy)]
pub struct Linear;

impl Closure for Linear {
    fn name(&self) -> &'static str {
        "linear"
    }
    fn a4(&self, a: &SymTensor) -> Tensor4 {
        let m = full(a);
        // -1/35 (3 delta-delta pairings) + 1/7 (6 A-delta pairings)
        Tensor4::from_fn(|i, j, k, l| {
            -3.0 / 35.0 * sym_dyad(&DELTA, &DELTA, i, j, k, l)
                + 6.0 / 7.0 * sym_dyad(&DELTA, &m, i, j, k, l)
        })
    }
}

/// Quadratic closure `A_ijkl = A_ij A_kl` (exact for `A = pp`).
#[derive(Debug, Clone, Copy)]
pub struct Quadratic;

impl Closure for Quadratic {
    fn name(&self) -> &'static str {
        "quadratic"
    }
    fn a4(&self, a: &SymTensor) -> Tensor4 {
        let mut t = [[0.0; 6]; 6];
        for (s, row) in t.iter_mut().enumerate() {
            for (u, v) in row.iter_mut().enumerate() {
                *v = a.0[s] * a.0[u];
            }
        }
        Tensor4(t)
    }
    fn fully_symmetric(&self) -> bool {
        false
    }
}

/// Hybrid closure `(1 - f) linear + f quadratic`, `f = 1 - 27 det A`.
#[derive(Debug, Clone, Copy)]
pub struct Hybrid;

impl Closure for Hybrid {
    fn name(&self) -> &'static str {
        "hybrid"
    }
    fn a4(&self, a: &SymTensor) -> Tensor4 {
        let f = 1.0 - 27.0 * a.determinant();
        let lin = Linear.a4(a);
        let quad = Quadratic.a4(a);
        let mut t = [[0.0; 6]; 6];
        for s in 0..6 {
            for u in 0..6 {
                t[s][u] = (1.0 - f) * lin.0[s][u] + f * quad.0[s][u];
            }
        }
        Tensor4(t)
    }
    fn fully_symmetric(&self) -> bool {
        false
    }
}

/// IBOF5 coefficients of beta3, beta4, beta6 (Chung & Kwon 2002, Table 1) on the monomials
/// `1, II, II^2, III, III^2, II III, II^2 III, II III^2, II^3, III^3, II^3 III, II^2 III^2,
///  II III^3, II^4, III^4, II^4 III, II^3 III^2, II^2 III^3, II III^4, II^5, III^5`.
const IBOF_BETA3: [f64; 21] = [
    0.24940908165786e2,
    -0.435101153160329e3,
    0.372389335663877e4,
    0.703443657916476e4,
    0.823995187366106e6,
    -0.133931929894245e6,
    0.880683515327916e6,
    -0.991630690741981e7,
    -0.159392396237307e5,
    0.800970026849796e7,
    -0.237010458689252e7,
    0.379010599355267e8,
    -0.337010820273821e8,
    0.322219416256417e5,
    -0.257258805870567e9,
    0.214419090344474e7,
    -0.449275591851490e8,
    -0.213133920223355e8,
    0.157076702372204e10,
    -0.232153488525298e5,
    -0.395769398304473e10,
];
const IBOF_BETA4: [f64; 21] = [
    -0.497217790110754e0,
    0.234980797511405e2,
    -0.391044251397838e3,
    0.153965820593506e3,
    0.152772950743819e6,
    -0.213755248785646e4,
    -0.400138947092812e4,
    -0.185949305922308e7,
    0.296004865275814e4,
    0.247717810054366e7,
    0.101013983339062e6,
    0.732341494213578e7,
    -0.147919027644202e8,
    -0.104092072189767e5,
    -0.635149929624336e8,
    -0.247435106210237e6,
    -0.902980378929272e7,
    0.724969796807399e7,
    0.487093452892595e9,
    0.138088690964946e5,
    -0.160162178614234e10,
];
const IBOF_BETA6: [f64; 21] = [
    0.234146291570999e2,
    -0.412048043372534e3,
    0.319553200392089e4,
    0.573259594331015e4,
    -0.485212803064813e5,
    -0.605006113515592e5,
    -0.477173740017567e5,
    0.599066486689836e7,
    -0.110656935176569e5,
    -0.460543580680696e8,
    0.203042960322874e7,
    -0.556606156734835e8,
    0.567424911007837e9,
    0.128967058686204e5,
    -0.152752854956514e10,
    -0.499321746092534e7,
    0.132124828143333e9,
    -0.162359994620983e10,
    0.792526849882218e10,
    0.466767581292985e4,
    -0.128050778279459e11,
];

/// The six IBOF5 coefficients `beta1..beta6` at the invariants `II`, `III` of `A`.
pub fn ibof5_betas(ii: f64, iii: f64) -> [f64; 6] {
    let (i2, i3) = (ii * ii, iii * iii);
    let mono = [
        1.0,
        ii,
        i2,
        iii,
        i3,
        ii * iii,
        i2 * iii,
        ii * i3,
        i2 * ii,
        i3 * iii,
        i2 * ii * iii,
        i2 * i3,
        ii * i3 * iii,
        i2 * i2,
        i3 * i3,
        i2 * i2 * iii,
        i2 * ii * i3,
        i2 * i3 * iii,
        ii * i3 * i3,
        i2 * i2 * ii,
        i3 * i3 * iii,
    ];
    let poly = |c: &[f64; 21]| -> f64 { c.iter().zip(mono.iter()).map(|(c, m)| c * m).sum() };
    let b3 = poly(&IBOF_BETA3);
    let b4 = poly(&IBOF_BETA4);
    let b6 = poly(&IBOF_BETA6);
    // beta1, beta2, beta5 follow from the normalisation and contraction conditions
    // (Chung & Kwon 2002, eq. 39).
    let b1 = 3.0 / 5.0
        * (-1.0 / 7.0 + 1.0 / 5.0 * b3 * (1.0 / 7.0 + 4.0 / 7.0 * ii + 8.0 / 3.0 * iii)
            - b4 * (1.0 / 5.0 - 8.0 / 15.0 * ii - 14.0 / 15.0 * iii)
            - b6 * (1.0 / 35.0 - 24.0 / 105.0 * iii - 4.0 / 35.0 * ii
                + 16.0 / 15.0 * ii * iii
                + 8.0 / 35.0 * i2));
    let b2 = 6.0 / 7.0
        * (1.0 - 1.0 / 5.0 * b3 * (1.0 + 4.0 * ii) + 7.0 / 5.0 * b4 * (1.0 / 6.0 - ii)
            - b6 * (-1.0 / 5.0 + 2.0 / 3.0 * iii + 4.0 / 5.0 * ii - 8.0 / 5.0 * i2));
    let b5 = -4.0 / 5.0 * b3 - 7.0 / 5.0 * b4 - 6.0 / 5.0 * b6 * (1.0 - 4.0 / 3.0 * ii);
    [b1, b2, b3, b4, b5, b6]
}

/// IBOF5 closure (Chung & Kwon 2002).
#[derive(Debug, Clone, Copy)]
pub struct Ibof5;

impl Closure for Ibof5 {
    fn name(&self) -> &'static str {
        "ibof5"
    }
    /// Direct contraction with `Sym(X Y):B = (X (Y:B) + Y (X:B) + 2 (X.B.Y + Y.B.X))/6`
    /// for the six dyads, about three times cheaper than forming `A4` (same result to
    /// roundoff, tested).
    fn contract(&self, a: &SymTensor, bs: &[SymTensor], out: &mut [SymTensor]) {
        let [b1, b2, b3, b4, b5, b6] = ibof5_betas(a.second_invariant(), a.determinant());
        let am = a.to_matrix();
        let a2 = am * am;
        let id = nalgebra::Matrix3::<f64>::identity();
        let ddot = |x: &nalgebra::Matrix3<f64>, y: &nalgebra::Matrix3<f64>| x.dot(y);
        for (b, o) in bs.iter().zip(out.iter_mut()) {
            let bm = b.to_matrix();
            let tr_b = bm.trace();
            let a_b = ddot(&am, &bm);
            let a2_b = ddot(&a2, &bm);
            let ab = am * bm;
            let a2b = a2 * bm;
            let aba = ab * am;
            let aba2 = ab * a2;
            let a2ba2 = a2b * a2;
            // (X.B.Y + Y.B.X) for the mixed dyads; X.B.Y is the transpose of Y.B.X.
            let m = (id * (2.0 * tr_b) + bm * 4.0) * b1
                + (id * a_b + am * tr_b + (ab + ab.transpose()) * 2.0) * b2
                + (am * (2.0 * a_b) + aba * 4.0) * b3
                + (id * a2_b + a2 * tr_b + (a2b + a2b.transpose()) * 2.0) * b4
                + (am * a2_b + a2 * a_b + (aba2 + aba2.transpose()) * 2.0) * b5
                + (a2 * (2.0 * a2_b) + a2ba2 * 4.0) * b6;
            *o = SymTensor::from_matrix_sym(&(m / 6.0));
        }
    }
    fn a4(&self, a: &SymTensor) -> Tensor4 {
        let [b1, b2, b3, b4, b5, b6] = ibof5_betas(a.second_invariant(), a.determinant());
        let m = full(a);
        let m2 = full(&a.dot_sym(a));
        // The six fully symmetric dyads; 15 distinct components (fully symmetric result).
        Tensor4::from_fn(|i, j, k, l| {
            b1 * sym_dyad(&DELTA, &DELTA, i, j, k, l)
                + b2 * sym_dyad(&DELTA, &m, i, j, k, l)
                + b3 * sym_dyad(&m, &m, i, j, k, l)
                + b4 * sym_dyad(&DELTA, &m2, i, j, k, l)
                + b5 * sym_dyad(&m, &m2, i, j, k, l)
                + b6 * sym_dyad(&m2, &m2, i, j, k, l)
        })
    }
}

/// ORW3 coefficients (Chung & Kwon 2001) for the principal components `A1111, A2222, A3333`
/// on `1, l1, l1^2, l2, l2^2, l1 l2, l1^2 l2, l1 l2^2, l1^3, l2^3` (l1 >= l2 >= l3).
const ORW3: [[f64; 10]; 3] = [
    [
        -0.1480648093,
        0.8084618453,
        0.3722003446,
        0.7765597096,
        -1.3431772379,
        -1.7366749542,
        0.8895946393,
        1.7367571741,
        -0.0324756095,
        0.6631716575,
    ],
    [
        -0.2106349673,
        0.9092350296,
        -1.2840654776,
        1.1104441966,
        0.1260059291,
        -2.5375632310,
        1.9988098293,
        1.4863151577,
        0.5856304774,
        -0.0756740034,
    ],
    [
        0.4868019601,
        0.5776328438,
        -2.2462007509,
        0.4605743789,
        -1.9088154281,
        -4.8900459209,
        4.0544348937,
        3.8542602127,
        1.1817992322,
        0.9512305286,
    ],
];

/// ORW3 orthotropic closure (Chung & Kwon 2001), built in the principal frame of `A`.
#[derive(Debug, Clone, Copy)]
pub struct Orw3;

impl Closure for Orw3 {
    fn name(&self) -> &'static str {
        "orw3"
    }
    fn a4(&self, a: &SymTensor) -> Tensor4 {
        let e = symmetric_eigen(a);
        let [l1, l2, l3] = e.values;
        let w = [
            1.0,
            l1,
            l1 * l1,
            l2,
            l2 * l2,
            l1 * l2,
            l1 * l1 * l2,
            l1 * l2 * l2,
            l1 * l1 * l1,
            l2 * l2 * l2,
        ];
        let p: [f64; 3] = ORW3.map(|c| c.iter().zip(w.iter()).map(|(c, w)| c * w).sum());
        // Off-diagonal principal components from the contraction A_iikk = l_i.
        let a2233 = 0.5 * (l3 - p[2] - l1 + p[0] + l2 - p[1]);
        let a1133 = 0.5 * (-p[0] + p[1] - p[2] + l1 - l2 + l3);
        let a1122 = 0.5 * (-p[0] - p[1] + p[2] + l1 + l2 - l3);
        let mut pair = [[0.0; 3]; 3];
        pair[0][1] = a1122;
        pair[1][0] = a1122;
        pair[0][2] = a1133;
        pair[2][0] = a1133;
        pair[1][2] = a2233;
        pair[2][1] = a2233;
        let r = |i: usize, n: usize| e.vectors[n][i];
        Tensor4::from_fn(|i, j, k, l| {
            let mut s = 0.0;
            for n in 0..3 {
                s += p[n] * r(i, n) * r(j, n) * r(k, n) * r(l, n);
                for m in 0..3 {
                    if m != n {
                        s += pair[n][m]
                            * (r(i, n) * r(j, n) * r(k, m) * r(l, m)
                                + r(i, n) * r(j, m) * r(k, n) * r(l, m)
                                + r(i, n) * r(j, m) * r(k, m) * r(l, n));
                    }
                }
            }
            s
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numerics::tensor::PAIRS;

    fn sample_states() -> Vec<SymTensor> {
        let mut v = vec![
            SymTensor([1.0, 0.0, 0.0, 0.0, 0.0, 0.0]),
            SymTensor::isotropic(),
            SymTensor([0.5, 0.0, 0.0, 0.5, 0.0, 0.0]),
            SymTensor::aligned([1.0, 2.0, 3.0]),
            SymTensor([0.6, 0.1, 0.05, 0.3, -0.02, 0.1]),
        ];
        // Random physical states: A = sum of w_n p_n p_n with random weights and directions.
        let mut seed = 99u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..200 {
            let mut a = SymTensor([0.0; 6]);
            let mut wsum = 0.0;
            for _ in 0..3 {
                let w = rnd();
                let p = [rnd() - 0.5, rnd() - 0.5, rnd() - 0.5];
                a = a.add(&SymTensor::aligned(p).scale(w));
                wsum += w;
            }
            v.push(a.scale(1.0 / wsum));
        }
        v
    }

    #[test]
    fn direct_contraction_equals_formed_tensor() {
        let bs = [
            SymTensor([0.0, 0.5, 0.0, 0.0, 0.2, -0.1]),
            SymTensor([1.0, -0.3, 0.2, 0.4, 0.1, 0.7]),
        ];
        for a in sample_states() {
            let mut out = [SymTensor::default(); 2];
            Ibof5.contract(&a, &bs, &mut out);
            let a4 = Ibof5.a4(&a);
            for (b, o) in bs.iter().zip(out.iter()) {
                assert!(o.max_abs_diff(&a4.ddot(b)) < 1e-13, "{a:?}");
            }
        }
    }

    #[test]
    fn ibof5_published_value_at_uniaxial() {
        let a4 = Ibof5.a4(&SymTensor([1.0, 0.0, 0.0, 0.0, 0.0, 0.0]));
        assert!(
            (a4.get(0, 0, 0, 0) - 1.000311).abs() < 5e-7,
            "{}",
            a4.get(0, 0, 0, 0)
        );
        assert!(
            (a4.get(0, 0, 1, 1) + 1.555e-4).abs() < 5e-8,
            "{}",
            a4.get(0, 0, 1, 1)
        );
        assert!((a4.get(0, 1, 0, 1) + 1.555e-4).abs() < 5e-8);
    }

    #[test]
    fn every_closure_contracts_to_a() {
        for kind in ClosureKind::ALL {
            let c = kind.build();
            for a in sample_states() {
                let a4 = c.a4(&a);
                let contracted = a4.ddot(&SymTensor::IDENTITY);
                // IBOF5 and ORW3 are fits that contract exactly by construction.
                let err = contracted.max_abs_diff(&a);
                assert!(err < 1e-12, "{kind}: A_ijkk - A_ij = {err:e} at {a:?}");
            }
        }
    }

    #[test]
    fn symmetric_closures_are_fully_symmetric() {
        for kind in ClosureKind::ALL {
            let c = kind.build();
            for a in sample_states() {
                let defect = c.a4(&a).full_symmetry_defect();
                if c.fully_symmetric() {
                    assert!(defect < 1e-12, "{kind}: defect {defect:e}");
                }
            }
        }
        // The quadratic closure is not: A_1122 = A11 A22 but A_1212 = A12^2.
        let a = SymTensor([0.5, 0.0, 0.0, 0.5, 0.0, 0.0]);
        assert!(Quadratic.a4(&a).full_symmetry_defect() > 0.2);
    }

    #[test]
    fn exact_limits() {
        // Quadratic and hybrid are exact for aligned fibers; linear and hybrid for isotropy.
        let p = [0.3, -0.4, 0.5];
        let a = SymTensor::aligned(p);
        let n = (0.5f64).sqrt();
        let q = [p[0] / n, p[1] / n, p[2] / n];
        for c in [&Quadratic as &dyn Closure, &Hybrid] {
            let a4 = c.a4(&a);
            for i in 0..3 {
                for j in 0..3 {
                    for k in 0..3 {
                        for l in 0..3 {
                            let exact = q[i] * q[j] * q[k] * q[l];
                            assert!((a4.get(i, j, k, l) - exact).abs() < 1e-12);
                        }
                    }
                }
            }
        }
        let iso = SymTensor::isotropic();
        for c in [&Linear as &dyn Closure, &Hybrid] {
            let a4 = c.a4(&iso);
            // <p^4> for the uniform distribution: 1/5 (i=j=k=l), 1/15 (two pairs).
            assert!((a4.get(0, 0, 0, 0) - 0.2).abs() < 1e-14);
            assert!((a4.get(0, 0, 1, 1) - 1.0 / 15.0).abs() < 1e-14);
            assert!((a4.get(0, 1, 0, 1) - 1.0 / 15.0).abs() < 1e-14);
        }
        // IBOF5 and ORW3 are fits: close to exact at both ends.
        for c in [&Ibof5 as &dyn Closure, &Orw3] {
            assert!(
                (c.a4(&iso).get(0, 0, 0, 0) - 0.2).abs() < 2e-3,
                "{}",
                c.name()
            );
            let al = c.a4(&SymTensor([1.0, 0.0, 0.0, 0.0, 0.0, 0.0]));
            assert!((al.get(0, 0, 0, 0) - 1.0).abs() < 2e-3, "{}", c.name());
        }
    }

    #[test]
    fn closures_are_frame_indifferent() {
        // Rotating A rotates A4 (checked on one component pair via a rotated contraction).
        let a = SymTensor([0.6, 0.1, 0.05, 0.3, -0.02, 0.1]);
        let th: f64 = 0.7;
        let r = nalgebra::Matrix3::new(
            th.cos(),
            -th.sin(),
            0.0,
            th.sin(),
            th.cos(),
            0.0,
            0.0,
            0.0,
            1.0,
        );
        let ar = SymTensor::from_matrix_sym(&(r * a.to_matrix() * r.transpose()));
        let d = SymTensor([0.0, 0.5, 0.0, 0.0, 0.2, -0.1]);
        let dr = SymTensor::from_matrix_sym(&(r * d.to_matrix() * r.transpose()));
        for kind in ClosureKind::ALL {
            let c = kind.build();
            let lhs = c.a4(&ar).ddot(&dr);
            let rhs =
                SymTensor::from_matrix_sym(&(r * c.a4(&a).ddot(&d).to_matrix() * r.transpose()));
            assert!(lhs.max_abs_diff(&rhs) < 1e-12, "{kind}");
        }
        let _ = PAIRS;
    }

    #[test]
    fn names_round_trip() {
        for kind in ClosureKind::ALL {
            assert_eq!(kind.name().parse::<ClosureKind>().unwrap(), kind);
            assert_eq!(kind.build().name(), kind.name());
        }
        assert!("bogus".parse::<ClosureKind>().is_err());
    }
}
