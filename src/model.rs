//! Orientation evolution models: the material rate `DA/Dt` of the second-order orientation
//! tensor for a given velocity gradient.
//!
//! All models share the Jeffery part (paper eq. 12, written with foamfit's spin
//! `W = (L - L^T)/2`, see [`crate::kinematics`]):
//!
//! `DA/Dt = W.A - A.W + xi (D.A + A.D - 2 A4:D) + diffusion`,
//!
//! with the shape factor `xi = (r^2 - 1)/(r^2 + 1)`. Models are values behind the
//! [`OrientationModel`] trait; [`ModelSpec`] is their serialisable description. Adding a
//! model (say iARD) means a struct, its `impl OrientationModel` and arms in [`ModelKind`] and
//! [`ModelSpec::build`], all in this file.
//!
//! * Jeffery (1922): no diffusion.
//! * Folgar-Tucker (1984), eq. 12: isotropic diffusion `2 C_I gd (I - 3A)`.
//! * RSC, Wang, O'Gara & Tucker (2008): the closure term is replaced by
//!   `A4 + (1 - kappa)(L4 - M4:A4)` with `L4 = sum l_n e_n^4`, `M4 = sum e_n^4` from the
//!   eigen-decomposition of `A`, and the diffusion is scaled by `kappa`.
//! * ARD-RSC, Phelps & Tucker (2009), eqs. 15-16: anisotropic diffusion with
//!   `C = b1 I + b2 A + b3 A.A + (b4/gd) D + (b5/gd^2) D.D`.
//!
//! The contractions with `L4` and `M4` are evaluated without forming them:
//! `L4:B = sum l_n (e_n.B.e_n) e_n e_n` and `M4:B = sum (e_n.B.e_n) e_n e_n`.

use crate::closure::Closure;
use crate::kinematics::VelocityGradient;
use crate::tensor::{symmetric_eigen, SymEigen, SymTensor, PAIRS};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// Below this shear rate (1/s) the diffusion terms, which all carry a factor `gd`, are zero.
/// This avoids `0/0` in the ARD tensor's `D/gd` terms; the neglected rate is below 1e-100.
pub const NO_FLOW_SHEAR_RATE: f64 = 1e-100;

/// An orientation model: `DA/Dt` as a function of `A` and the velocity gradient.
pub trait OrientationModel: Send + Sync {
    /// The CLI/TOML name.
    fn name(&self) -> &'static str;
    /// The material rate `DA/Dt`.
    fn rate(&self, a: &SymTensor, flow: &VelocityGradient, closure: &dyn Closure) -> SymTensor;
}

/// Shape factor `xi = (r^2 - 1)/(r^2 + 1)` of a spheroid of aspect ratio `r`.
pub fn shape_factor(aspect_ratio: f64) -> f64 {
    let r2 = aspect_ratio * aspect_ratio;
    (r2 - 1.0) / (r2 + 1.0)
}

/// The closure evaluated as a homogeneous function of degree one,
/// `A4(A) = tr(A) A4_closure(A / tr A)`.
///
/// Closures are fitted for `tr A = 1` and contract to `A` only there; evaluated at
/// `tr A = 1 + e` their contraction error feeds back into `d(tr A)/dt` and, in elongational
/// flow with IBOF5, roundoff-level drift grows exponentially (seen: 1e-16 to 1e-6 in 120 s).
/// Scaling keeps `A4:I = A` for any trace, so `tr(DA/Dt) = 0` holds exactly for Jeffery and
/// the diffusion terms damp any drift. At `tr A = 1` it changes nothing.
#[inline]
pub fn closure_a4(closure: &dyn Closure, a: &SymTensor) -> crate::tensor::Tensor4 {
    let t = a.trace();
    if t > 0.0 && t != 1.0 {
        let mut a4 = closure.a4(&a.scale(1.0 / t));
        for row in a4.0.iter_mut() {
            for v in row.iter_mut() {
                *v *= t;
            }
        }
        a4
    } else {
        closure.a4(a)
    }
}

/// `A4(A):B` for each `B`, with the closure evaluated homogeneously as in [`closure_a4`].
#[inline]
pub fn closure_contract<const N: usize>(
    closure: &dyn Closure,
    a: &SymTensor,
    bs: &[SymTensor; N],
) -> [SymTensor; N] {
    let mut out = [SymTensor::default(); N];
    let t = a.trace();
    if t > 0.0 && t != 1.0 {
        closure.contract(&a.scale(1.0 / t), bs, &mut out);
        for o in out.iter_mut() {
            *o = o.scale(t);
        }
    } else {
        closure.contract(a, bs, &mut out);
    }
    out
}

/// `M.A + (M.A)^T` for a general 3x3 `M` and symmetric `A`, which is `W.A - A.W` for an
/// antisymmetric `W` and `D.A + A.D` for a symmetric `D`.
#[inline]
fn product_plus_transpose(m: &nalgebra::Matrix3<f64>, a: &SymTensor) -> SymTensor {
    let mut ma = [[0.0; 3]; 3];
    for (i, row) in ma.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            *v = m[(i, 0)] * a.get(0, j) + m[(i, 1)] * a.get(1, j) + m[(i, 2)] * a.get(2, j);
        }
    }
    SymTensor(PAIRS.map(|(i, j)| ma[i][j] + ma[j][i]))
}

/// The Jeffery rate with a given "closure term" `Q` standing for `A4:D`:
/// `W.A - A.W + xi (D.A + A.D - 2 Q)`.
#[inline]
fn jeffery_with(a: &SymTensor, flow: &VelocityGradient, xi: f64, q: &SymTensor) -> SymTensor {
    let rot = product_plus_transpose(flow.w(), a);
    let d = flow.d().to_matrix();
    let stretch = product_plus_transpose(&d, a).sub(&q.scale(2.0));
    rot.add(&stretch.scale(xi))
}

/// `sum_n w_n (e_n.B.e_n) e_n e_n`: `M4:B` for `w = 1`, `L4:B` for `w = eigenvalues`.
#[inline]
fn spectral_contraction(e: &SymEigen, weights: [f64; 3], b: &SymTensor) -> SymTensor {
    let mut r = [0.0; 6];
    for n in 0..3 {
        let v = e.vectors[n];
        let mut bvv = 0.0;
        for (s, &(i, j)) in PAIRS.iter().enumerate() {
            let f = if i == j { 1.0 } else { 2.0 };
            bvv += f * b.0[s] * v[i] * v[j];
        }
        let c = weights[n] * bvv;
        for (s, &(i, j)) in PAIRS.iter().enumerate() {
            r[s] += c * v[i] * v[j];
        }
    }
    SymTensor(r)
}

/// RSC closure term `X + (1 - kappa)(L4:B - M4:X)` with `X = A4:B`.
#[inline]
fn rsc_term(e: &SymEigen, a4b: &SymTensor, b: &SymTensor, kappa: f64) -> SymTensor {
    if kappa == 1.0 {
        return *a4b;
    }
    let l4b = spectral_contraction(e, e.values, b);
    let m4x = spectral_contraction(e, [1.0; 3], a4b);
    a4b.add(&l4b.sub(&m4x).scale(1.0 - kappa))
}

/// Jeffery's equation for a spheroid (no fiber interaction).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Jeffery {
    pub xi: f64,
}

impl OrientationModel for Jeffery {
    fn name(&self) -> &'static str {
        "jeffery"
    }
    fn rate(&self, a: &SymTensor, flow: &VelocityGradient, closure: &dyn Closure) -> SymTensor {
        let [a4d] = closure_contract(closure, a, &[*flow.d()]);
        jeffery_with(a, flow, self.xi, &a4d)
    }
}

/// Folgar-Tucker, paper eq. 12.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FolgarTucker {
    pub xi: f64,
    pub ci: f64,
}

impl OrientationModel for FolgarTucker {
    fn name(&self) -> &'static str {
        "ft"
    }
    fn rate(&self, a: &SymTensor, flow: &VelocityGradient, closure: &dyn Closure) -> SymTensor {
        let [a4d] = closure_contract(closure, a, &[*flow.d()]);
        let jeff = jeffery_with(a, flow, self.xi, &a4d);
        let gd = flow.shear_rate();
        if gd < NO_FLOW_SHEAR_RATE {
            return jeff;
        }
        let diffusion = SymTensor::IDENTITY
            .sub(&a.scale(3.0))
            .scale(2.0 * self.ci * gd);
        jeff.add(&diffusion)
    }
}

/// Reduced strain closure model (Wang, O'Gara & Tucker 2008) with isotropic diffusion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rsc {
    pub xi: f64,
    pub ci: f64,
    pub kappa: f64,
}

impl OrientationModel for Rsc {
    fn name(&self) -> &'static str {
        "rsc"
    }
    fn rate(&self, a: &SymTensor, flow: &VelocityGradient, closure: &dyn Closure) -> SymTensor {
        let [a4d] = closure_contract(closure, a, &[*flow.d()]);
        let e = symmetric_eigen(a);
        let q = rsc_term(&e, &a4d, flow.d(), self.kappa);
        let jeff = jeffery_with(a, flow, self.xi, &q);
        let gd = flow.shear_rate();
        if gd < NO_FLOW_SHEAR_RATE {
            return jeff;
        }
        let diffusion = SymTensor::IDENTITY
            .sub(&a.scale(3.0))
            .scale(2.0 * self.kappa * self.ci * gd);
        jeff.add(&diffusion)
    }
}

/// ARD-RSC (Phelps & Tucker 2009), paper eqs. 15-16.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArdRsc {
    pub xi: f64,
    pub kappa: f64,
    pub b: [f64; 5],
}

impl ArdRsc {
    /// The rotary diffusion tensor `C` of eq. 16 (requires `gd > 0`).
    pub fn diffusion_tensor(&self, a: &SymTensor, flow: &VelocityGradient) -> SymTensor {
        let gd = flow.shear_rate();
        let d = flow.d();
        let [b1, b2, b3, b4, b5] = self.b;
        SymTensor::IDENTITY
            .scale(b1)
            .add(&a.scale(b2))
            .add(&a.dot_sym(a).scale(b3))
            .add(&d.scale(b4 / gd))
            .add(&d.dot_sym(d).scale(b5 / (gd * gd)))
    }
}

impl OrientationModel for ArdRsc {
    fn name(&self) -> &'static str {
        "ard-rsc"
    }
    fn rate(&self, a: &SymTensor, flow: &VelocityGradient, closure: &dyn Closure) -> SymTensor {
        let e = symmetric_eigen(a);
        let gd = flow.shear_rate();
        if gd < NO_FLOW_SHEAR_RATE {
            let [a4d] = closure_contract(closure, a, &[*flow.d()]);
            let q = rsc_term(&e, &a4d, flow.d(), self.kappa);
            return jeffery_with(a, flow, self.xi, &q);
        }
        let c = self.diffusion_tensor(a, flow);
        // One closure evaluation for both contractions, A4:D and A4:C.
        let [a4d, a4c] = closure_contract(closure, a, &[*flow.d(), c]);
        let q = rsc_term(&e, &a4d, flow.d(), self.kappa);
        let jeff = jeffery_with(a, flow, self.xi, &q);
        let k1 = 1.0 - self.kappa;
        // 2[C - (1-kappa) M4:C]
        let t1 = c
            .sub(&spectral_contraction(&e, [1.0; 3], &c).scale(k1))
            .scale(2.0);
        // -2 kappa tr(C) A
        let t2 = a.scale(-2.0 * self.kappa * c.trace());
        // -5 (C.A + A.C)
        let t3 = product_plus_transpose(&c.to_matrix(), a).scale(-5.0);
        // 10 [A4 + (1-kappa)(L4 - M4:A4)]:C
        let t4 = rsc_term(&e, &a4c, &c, self.kappa).scale(10.0);
        let diffusion = t1.add(&t2).add(&t3).add(&t4).scale(gd);
        jeff.add(&diffusion)
    }
}

/// The models foamfit knows, by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum ModelKind {
    #[serde(rename = "jeffery")]
    Jeffery,
    #[serde(rename = "ft")]
    FolgarTucker,
    #[serde(rename = "rsc")]
    Rsc,
    #[serde(rename = "ard-rsc")]
    ArdRsc,
}

impl ModelKind {
    pub const ALL: [ModelKind; 4] = [
        ModelKind::Jeffery,
        ModelKind::FolgarTucker,
        ModelKind::Rsc,
        ModelKind::ArdRsc,
    ];

    pub fn name(self) -> &'static str {
        match self {
            ModelKind::Jeffery => "jeffery",
            ModelKind::FolgarTucker => "ft",
            ModelKind::Rsc => "rsc",
            ModelKind::ArdRsc => "ard-rsc",
        }
    }

    pub fn uses_ci(self) -> bool {
        matches!(self, ModelKind::FolgarTucker | ModelKind::Rsc)
    }

    pub fn uses_kappa(self) -> bool {
        matches!(self, ModelKind::Rsc | ModelKind::ArdRsc)
    }

    pub fn uses_b(self) -> bool {
        matches!(self, ModelKind::ArdRsc)
    }
}

impl fmt::Display for ModelKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for ModelKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        ModelKind::ALL
            .into_iter()
            .find(|k| k.name() == s.to_ascii_lowercase())
            .ok_or_else(|| {
                format!("unknown model '{s}' (expected one of: jeffery, ft, rsc, ard-rsc)")
            })
    }
}

/// Numerical model parameters, resolved (C_I already a number, aspect ratio already the
/// effective one).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelSpec {
    pub kind: ModelKind,
    /// Effective (ellipsoidal) aspect ratio used in the shape factor.
    pub aspect_ratio: f64,
    pub ci: f64,
    pub kappa: f64,
    pub b: [f64; 5],
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelError {
    #[error("aspect ratio must be finite and >= 1, got {0}")]
    AspectRatio(f64),
    #[error("interaction coefficient C_I must be finite and >= 0, got {0}")]
    Ci(f64),
    #[error("strain reduction factor kappa must be in (0, 1], got {0}")]
    Kappa(f64),
    #[error("ARD coefficient b{index} must be finite, got {value}")]
    B { index: usize, value: f64 },
}

impl ModelSpec {
    /// Checks the parameters the model uses.
    pub fn validate(&self) -> Result<(), ModelError> {
        if !(self.aspect_ratio.is_finite() && self.aspect_ratio >= 1.0) {
            return Err(ModelError::AspectRatio(self.aspect_ratio));
        }
        if self.kind.uses_ci() && !(self.ci.is_finite() && self.ci >= 0.0) {
            return Err(ModelError::Ci(self.ci));
        }
        if self.kind.uses_kappa() && !(self.kappa > 0.0 && self.kappa <= 1.0) {
            return Err(ModelError::Kappa(self.kappa));
        }
        if self.kind.uses_b() {
            for (n, &v) in self.b.iter().enumerate() {
                if !v.is_finite() {
                    return Err(ModelError::B {
                        index: n + 1,
                        value: v,
                    });
                }
            }
        }
        Ok(())
    }

    pub fn xi(&self) -> f64 {
        shape_factor(self.aspect_ratio)
    }

    pub fn build(&self) -> Result<Box<dyn OrientationModel>, ModelError> {
        self.validate()?;
        let xi = self.xi();
        Ok(match self.kind {
            ModelKind::Jeffery => Box::new(Jeffery { xi }),
            ModelKind::FolgarTucker => Box::new(FolgarTucker { xi, ci: self.ci }),
            ModelKind::Rsc => Box::new(Rsc {
                xi,
                ci: self.ci,
                kappa: self.kappa,
            }),
            ModelKind::ArdRsc => Box::new(ArdRsc {
                xi,
                kappa: self.kappa,
                b: self.b,
            }),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::closure::{ClosureKind, Ibof5};

    fn random_states(n: usize, seed: u64) -> Vec<SymTensor> {
        let mut s = seed;
        let mut rnd = move || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        (0..n)
            .map(|_| {
                let mut a = SymTensor([0.0; 6]);
                let mut wsum = 0.0;
                for _ in 0..3 {
                    let w = rnd();
                    a = a
                        .add(&SymTensor::aligned([rnd() - 0.5, rnd() - 0.5, rnd() - 0.5]).scale(w));
                    wsum += w;
                }
                a.scale(1.0 / wsum)
            })
            .collect()
    }

    fn flows() -> Vec<VelocityGradient> {
        vec![
            VelocityGradient::simple_shear(1.0),
            VelocityGradient::simple_shear(37.0),
            "0.3,1.2,-0.4;0.1,-0.5,0.8;0.7,0.2,0.2".parse().unwrap(),
            "1,0,0;0,-0.5,0;0,0,-0.5".parse().unwrap(),
        ]
    }

    #[test]
    fn ard_rsc_with_isotropic_c_is_rsc_and_rsc_with_kappa_one_is_ft() {
        for closure in ClosureKind::ALL.map(|k| k.build()) {
            for flow in flows() {
                for a in random_states(50, 7) {
                    let xi = shape_factor(13.0);
                    let ci = 0.0123;
                    let kappa = 0.37;
                    let rsc = Rsc { xi, ci, kappa }.rate(&a, &flow, closure.as_ref());
                    let ard = ArdRsc {
                        xi,
                        kappa,
                        b: [ci, 0.0, 0.0, 0.0, 0.0],
                    }
                    .rate(&a, &flow, closure.as_ref());
                    assert!(ard.max_abs_diff(&rsc) < 1e-12 * (1.0 + flow.shear_rate()));
                    let rsc1 = Rsc { xi, ci, kappa: 1.0 }.rate(&a, &flow, closure.as_ref());
                    let ft = FolgarTucker { xi, ci }.rate(&a, &flow, closure.as_ref());
                    assert!(rsc1.max_abs_diff(&ft) < 1e-14 * (1.0 + flow.shear_rate()));
                }
            }
        }
    }

    #[test]
    fn rates_are_trace_free() {
        // tr(DA/Dt) = 0 keeps tr A = 1; it needs a closure that contracts (IBOF5 does).
        for flow in flows() {
            for a in random_states(50, 11) {
                let models: [Box<dyn OrientationModel>; 4] = [
                    Box::new(Jeffery { xi: 0.9 }),
                    Box::new(FolgarTucker { xi: 0.9, ci: 0.01 }),
                    Box::new(Rsc {
                        xi: 0.9,
                        ci: 0.01,
                        kappa: 0.2,
                    }),
                    Box::new(ArdRsc {
                        xi: 0.9,
                        kappa: 1.0 / 30.0,
                        b: [1.924e-4, 5.839e-3, 0.04, 1.168e-5, 0.0],
                    }),
                ];
                for m in models.iter() {
                    let r = m.rate(&a, &flow, &Ibof5);
                    assert!(
                        r.trace().abs() < 1e-13 * (1.0 + flow.shear_rate()),
                        "{}",
                        m.name()
                    );
                    assert!(r.is_finite());
                }
            }
        }
    }

    #[test]
    fn homogeneous_closure_contracts_at_any_trace() {
        // A4 = tr(A) A4(A/tr A): A4:I = A even when the trace has drifted off 1.
        for closure in ClosureKind::ALL.map(|k| k.build()) {
            for a in random_states(20, 3) {
                let drifted = a.scale(1.0 + 1e-3);
                let a4 = closure_a4(closure.as_ref(), &drifted);
                assert!(a4.ddot(&SymTensor::IDENTITY).max_abs_diff(&drifted) < 1e-12);
                let [c] = closure_contract(closure.as_ref(), &drifted, &[SymTensor::IDENTITY]);
                assert!(c.max_abs_diff(&drifted) < 1e-12, "{}", closure.name());
            }
        }
    }

    #[test]
    fn no_flow_gives_zero_rate_without_nan() {
        let flow = VelocityGradient::new(nalgebra::Matrix3::zeros());
        let a = SymTensor([0.5, 0.1, 0.0, 0.3, 0.0, 0.2]);
        let m = ArdRsc {
            xi: 0.99,
            kappa: 0.5,
            b: [1e-3, 1e-3, 1e-2, 1e-3, 1e-3],
        };
        let r = m.rate(&a, &flow, &Ibof5);
        assert_eq!(r, SymTensor([0.0; 6]));
    }

    #[test]
    fn pure_rotation_rotates_rigidly() {
        // Rigid rotation (L antisymmetric): DA/Dt = W.A - A.W, independent of the model.
        let flow: VelocityGradient = "0,-2,0;2,0,0;0,0,0".parse().unwrap();
        let a = SymTensor([0.7, 0.0, 0.0, 0.2, 0.0, 0.1]);
        let r = ArdRsc {
            xi: 0.9,
            kappa: 0.5,
            b: [1e-3, 0.0, 0.0, 0.0, 0.0],
        }
        .rate(&a, &flow, &Ibof5);
        // W.A - A.W with W21 = 2: dA12/dt = W12 A22 - A11 W12 = -2*0.2 + 2*0.7 = 1.0
        assert!((r.get(0, 1) - 1.0).abs() < 1e-14);
        assert!(r.get(0, 0).abs() < 1e-14 && r.get(1, 1).abs() < 1e-14);
    }

    #[test]
    fn validation() {
        let base = ModelSpec {
            kind: ModelKind::Rsc,
            aspect_ratio: 10.0,
            ci: 0.01,
            kappa: 0.5,
            b: [0.0; 5],
        };
        assert!(base.validate().is_ok());
        assert_eq!(
            ModelSpec { ci: -1e-3, ..base }.validate(),
            Err(ModelError::Ci(-1e-3))
        );
        assert!(ModelSpec { kappa: 0.0, ..base }.validate().is_err());
        assert!(ModelSpec { kappa: 1.5, ..base }.validate().is_err());
        assert!(ModelSpec {
            aspect_ratio: 0.5,
            ..base
        }
        .validate()
        .is_err());
        // Jeffery ignores C_I.
        assert!(ModelSpec {
            kind: ModelKind::Jeffery,
            ci: -1.0,
            ..base
        }
        .validate()
        .is_ok());
        assert!("ard-rsc".parse::<ModelKind>().unwrap() == ModelKind::ArdRsc);
        assert!("iard".parse::<ModelKind>().is_err());
    }
}
