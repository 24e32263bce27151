//! Orientation evolution models: the material rate `DA/Dt` of the second-order orientation
//! tensor for a given velocity gradient.
//!
//! All models share the Jeffery part (paper eq. 12, written with foamfit's spin
//! `W = (L - L^T)/2`, see [`crate::numerics::kinematics`]):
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
//! * MRD, Moldflow's rotary diffusion (Bakharev et al. 2018): the ARD diffusion term with
//!   `C = C_I (D1 e1e1 + D2 e2e2 + D3 e3e3)` in the principal axes of `A`.
//! * iARD-RPR (Tseng, Chang & Hsu 2016; RPR: Tseng, Chang & Hsu 2013): the ARD term with
//!   `C = C_I (I - C_M D.D/||D.D||)`, then the retarding principal rate.
//! * pARD-RPR (Tseng, Chang & Hsu 2017): the ARD term with
//!   `C = C_I (e1e1 + Omega e2e2 + (1 - Omega) e3e3)`, then the retarding principal rate.
//!
//! The ARD diffusion term of MRD, iARD and pARD is Phelps & Tucker's (2009) without the
//! RSC: `gd [2C - 2 tr(C) A - 5(C.A + A.C) + 10 A4:C]` (ARD-RSC's term at `kappa = 1`).
//!
//! The contractions with `L4` and `M4` are evaluated without forming them:
//! `L4:B = sum l_n (e_n.B.e_n) e_n e_n` and `M4:B = sum (e_n.B.e_n) e_n e_n`.

use crate::numerics::closure::Closure;
use crate::numerics::kinematics::VelocityGradient;
use crate::numerics::tensor::{symmetric_eigen, SymEigen, SymTensor, PAIRS};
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
pub fn closure_a4(closure: &dyn Closure, a: &SymTensor) -> crate::numerics::tensor::Tensor4 {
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
    // A loop, not `PAIRS.map` (see `SymTensor::from_matrix_sym`).
    let mut r = [0.0; 6];
    for (k, &(i, j)) in PAIRS.iter().enumerate() {
        r[k] = ma[i][j] + ma[j][i];
    }
    SymTensor(r)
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

/// The ARD diffusion term of Phelps & Tucker (2009), with the RSC of ARD-RSC (paper
/// eq. 15), without the factor `gd`:
/// `2[C - (1-kappa) M4:C] - 2 kappa tr(C) A - 5(C.A + A.C) + 10 [A4 + (1-kappa)(L4 - M4:A4)]:C`.
/// At `kappa = 1` it is the plain ARD term `2C - 2 tr(C) A - 5(C.A + A.C) + 10 A4:C` of
/// MRD, iARD and pARD.
#[inline]
fn ard_term(e: &SymEigen, a: &SymTensor, c: &SymTensor, a4c: &SymTensor, kappa: f64) -> SymTensor {
    let k1 = 1.0 - kappa;
    // 2[C - (1-kappa) M4:C]
    let t1 = c
        .sub(&spectral_contraction(e, [1.0; 3], c).scale(k1))
        .scale(2.0);
    // -2 kappa tr(C) A
    let t2 = a.scale(-2.0 * kappa * c.trace());
    // -5 (C.A + A.C)
    let t3 = product_plus_transpose(&c.to_matrix(), a).scale(-5.0);
    // 10 [A4 + (1-kappa)(L4 - M4:A4)]:C
    let t4 = rsc_term(e, a4c, c, kappa).scale(10.0);
    t1.add(&t2).add(&t3).add(&t4)
}

/// `sum_n w_n e_n e_n` in the principal axes of `A` (eigenvalues descending), scaled by `s`.
#[inline]
fn principal_tensor(e: &SymEigen, w: [f64; 3], s: f64) -> SymTensor {
    let mut r = [0.0; 6];
    for n in 0..3 {
        let v = e.vectors[n];
        let c = s * w[n];
        for (k, &(i, j)) in PAIRS.iter().enumerate() {
            r[k] += c * v[i] * v[j];
        }
    }
    SymTensor(r)
}

/// The retarding principal rate (RPR) of Tseng, Chang & Hsu, J. Rheol. 57 (2013) 1597,
/// eqs. 20-22: with the eigenvalue rates of the uncorrected model in the principal axes
/// of `A`, `ldot_n = e_n . (DA/Dt) . e_n`, the intrinsic orientation kinetics
/// `ldot_n^IOK = alpha [ldot_n - beta (ldot_n^2 + 2 ldot_j ldot_k)]` (`j, k` the other two
/// axes) are subtracted: `DA/Dt - sum_n ldot_n^IOK e_n e_n`. It slows the growth and decay
/// of the eigenvalues (alpha) and leaves the rotation of the axes alone. Because
/// `sum_n ldot_n = tr(DA/Dt) = 0`, `sum_n ldot_n^IOK = alpha [0 - beta 0^2] = 0`: the
/// correction is trace-free. `beta` multiplies a rate squared, so it has the unit of time
/// (s): with `beta != 0` the model is no longer independent of the shear rate's magnitude.
#[inline]
fn rpr_correct(e: &SymEigen, rate: &SymTensor, alpha: f64, beta: f64) -> SymTensor {
    if alpha == 0.0 {
        return *rate;
    }
    let mut ld = [0.0; 3];
    for (n, l) in ld.iter_mut().enumerate() {
        let v = e.vectors[n];
        let mut s = 0.0;
        for (k, &(i, j)) in PAIRS.iter().enumerate() {
            let f = if i == j { 1.0 } else { 2.0 };
            s += f * rate.0[k] * v[i] * v[j];
        }
        *l = s;
    }
    let iok = [
        alpha * (ld[0] - beta * (ld[0] * ld[0] + 2.0 * ld[1] * ld[2])),
        alpha * (ld[1] - beta * (ld[1] * ld[1] + 2.0 * ld[0] * ld[2])),
        alpha * (ld[2] - beta * (ld[2] * ld[2] + 2.0 * ld[0] * ld[1])),
    ];
    rate.sub(&principal_tensor(e, iok, 1.0))
}

/// Jeffery's rate plus the plain ARD term (`kappa = 1`) for a diffusion tensor `C`, the
/// common part of MRD, iARD and pARD. `c` is only called for `gd >= NO_FLOW_SHEAR_RATE`.
#[inline]
fn jeffery_plus_ard(
    a: &SymTensor,
    flow: &VelocityGradient,
    xi: f64,
    e: &SymEigen,
    closure: &dyn Closure,
    c: impl FnOnce(f64) -> SymTensor,
) -> SymTensor {
    let gd = flow.shear_rate();
    if gd < NO_FLOW_SHEAR_RATE {
        let [a4d] = closure_contract(closure, a, &[*flow.d()]);
        return jeffery_with(a, flow, xi, &a4d);
    }
    let c = c(gd);
    let [a4d, a4c] = closure_contract(closure, a, &[*flow.d(), c]);
    let jeff = jeffery_with(a, flow, xi, &a4d);
    jeff.add(&ard_term(e, a, &c, &a4c, 1.0).scale(gd))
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
        let diffusion = ard_term(&e, a, &c, &a4c, self.kappa).scale(gd);
        jeff.add(&diffusion)
    }
}

/// MRD, Moldflow's rotary diffusion model: Bakharev, Yu, Ray, Speight & Wang, "Using new
/// anisotropic rotational diffusion model to improve prediction of short fibers in
/// thermoplastic injection molding", ANTEC 2018. The diffusion tensor is coaxial with `A`,
/// `C = C_I (D1 e1e1 + D2 e2e2 + D3 e3e3)` with `e1, e2, e3` the eigenvectors of `A` for
/// its eigenvalues in descending order, and enters Phelps & Tucker's ARD term
/// `gd [2C - 2 tr(C) A - 5(C.A + A.C) + 10 A4:C]` (without RSC).
///
/// We follow the ARD form as Favaloro & Tucker (Compos. A 126, 2019, 105605) analyse MRD,
/// and as fiberoripy 1.4.0 (`mrd_ode`) and the OpenFOAM Journal code of Ramoa et al.
/// (whose MRD reference curves `tests/ofj_curves.rs` matches) implement it; the ANTEC
/// paper is not openly available to check its own wording. With `D1 = D2 = D3 = 1` the
/// model is Folgar-Tucker (tested). Only `C_I D_n` enters, so Moldflow normalises
/// `D1 = 1`; `foamfit fit` does the same. Where two eigenvalues of `A` are equal the
/// axes, and with `D2 != D3` the rate, depend on the eigen-solver's choice (as in every
/// implementation); the Jacobi of [`crate::numerics::tensor`] keeps the coordinate axes for a
/// diagonal `A`, in the order x1, x2, x3 among equal eigenvalues. Use `D1 >= D2 >= D3`:
/// with more diffusion along a smaller eigenvalue's axis the two eigenvalues are driven
/// together from both sides and `C` flips at every crossing, a sliding mode an adaptive
/// integrator crawls through (measured: `D = (1, 0, 4)` in shear from `A0` near `e1e1`,
/// 2.1 million RHS evaluations for 146 s at rtol 1e-6; `D = (1, 4, 0)`: 1,100). pARD's
/// `(1, Omega, 1 - Omega)` is ordered for Tseng's `Omega >= 1/2`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mrd {
    pub xi: f64,
    pub ci: f64,
    pub d: [f64; 3],
}

impl Mrd {
    /// The diffusion tensor `C_I sum D_n e_n e_n`.
    pub fn diffusion_tensor(&self, e: &SymEigen) -> SymTensor {
        principal_tensor(e, self.d, self.ci)
    }
}

impl OrientationModel for Mrd {
    fn name(&self) -> &'static str {
        "mrd"
    }
    fn rate(&self, a: &SymTensor, flow: &VelocityGradient, closure: &dyn Closure) -> SymTensor {
        let e = symmetric_eigen(a);
        jeffery_plus_ard(a, flow, self.xi, &e, closure, |_| self.diffusion_tensor(&e))
    }
}

/// iARD-RPR: the improved ARD of Tseng, Chang & Hsu, "An objective tensor to predict
/// anisotropic fiber orientation in concentrated suspensions", J. Rheol. 60 (2016) 215,
/// eqs. 13-15, with the retarding principal rate of Tseng, Chang & Hsu, "Phenomenological
/// improvements to predictive models of fiber orientation in concentrated suspensions",
/// J. Rheol. 57 (2013) 1597 (see `rpr_correct`).
///
/// `C = C_I (I - C_M Lt)`, `Lt = D.D / ||D.D||`, `||X|| = sqrt(X:X / 2)` (the norm as in
/// fiberoripy 1.4.0 and the OpenFOAM Journal code; in simple shear `Lt = diag(1, 1, 0)`
/// in the flow-gradient plane, so `C_M -> 1` switches the in-plane diffusion off), in the
/// ARD term `gd [2C - 2 tr(C) A - 5(C.A + A.C) + 10 A4:C]`; `C` depends only on the flow,
/// hence "objective". With `C_M = 0` and `alpha = 0` it is Folgar-Tucker (tested).
/// Tseng's range is `0 <= C_M <= 1`; `C` is then positive semi-definite in simple shear,
/// but not in every flow (uniaxial elongation: `Lt`'s largest eigenvalue is 4/3, so `C`
/// is indefinite for `C_M > 3/4`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IardRpr {
    pub xi: f64,
    pub ci: f64,
    pub cm: f64,
    pub alpha: f64,
    pub beta: f64,
}

impl IardRpr {
    /// The diffusion tensor `C_I (I - C_M D.D/||D.D||)` (requires `gd > 0`).
    pub fn diffusion_tensor(&self, flow: &VelocityGradient) -> SymTensor {
        let d2 = flow.d().dot_sym(flow.d());
        let norm = (0.5 * d2.ddot(&d2)).sqrt();
        SymTensor::IDENTITY
            .sub(&d2.scale(self.cm / norm))
            .scale(self.ci)
    }
}

impl OrientationModel for IardRpr {
    fn name(&self) -> &'static str {
        "iard-rpr"
    }
    fn rate(&self, a: &SymTensor, flow: &VelocityGradient, closure: &dyn Closure) -> SymTensor {
        let e = symmetric_eigen(a);
        let r = jeffery_plus_ard(a, flow, self.xi, &e, closure, |_| {
            self.diffusion_tensor(flow)
        });
        rpr_correct(&e, &r, self.alpha, self.beta)
    }
}

/// pARD-RPR: the principal ARD of Tseng, Chang & Hsu, "The use of principal spatial
/// tensor to predict anisotropic fiber orientation in concentrated fiber suspensions",
/// J. Rheol. 62 (2018; online 2017) 313, with the retarding principal rate of Tseng et al.
/// 2013 (see `rpr_correct`).
///
/// `C = C_I (e1e1 + Omega e2e2 + (1 - Omega) e3e3)` in the principal axes of `A`
/// (eigenvalues descending) in the ARD term `gd [2C - 2 tr(C) A - 5(C.A + A.C) + 10 A4:C]`
/// (Tseng: `0.5 < Omega < 1`). The RPR is applied with both `alpha` and `beta` as it is
/// defined (2013); fiberoripy 1.4.0's `pardrpr_ode` and the OpenFOAM Journal code take only
/// `alpha` (their `beta = 0`), so the cross-check with fiberoripy is at `beta = 0` and the
/// `beta` term is checked through iARD-RPR, which shares `rpr_correct`. pARD is MRD with
/// `D = (1, Omega, 1 - Omega)` (tested); it does not contain Folgar-Tucker.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PardRpr {
    pub xi: f64,
    pub ci: f64,
    pub omega: f64,
    pub alpha: f64,
    pub beta: f64,
}

impl OrientationModel for PardRpr {
    fn name(&self) -> &'static str {
        "pard-rpr"
    }
    fn rate(&self, a: &SymTensor, flow: &VelocityGradient, closure: &dyn Closure) -> SymTensor {
        let e = symmetric_eigen(a);
        let w = [1.0, self.omega, 1.0 - self.omega];
        let r = jeffery_plus_ard(a, flow, self.xi, &e, closure, |_| {
            principal_tensor(&e, w, self.ci)
        });
        rpr_correct(&e, &r, self.alpha, self.beta)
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
    #[serde(rename = "mrd")]
    Mrd,
    #[serde(rename = "iard-rpr")]
    IardRpr,
    #[serde(rename = "pard-rpr")]
    PardRpr,
}

impl ModelKind {
    pub const ALL: [ModelKind; 7] = [
        ModelKind::Jeffery,
        ModelKind::FolgarTucker,
        ModelKind::Rsc,
        ModelKind::ArdRsc,
        ModelKind::Mrd,
        ModelKind::IardRpr,
        ModelKind::PardRpr,
    ];

    pub fn name(self) -> &'static str {
        match self {
            ModelKind::Jeffery => "jeffery",
            ModelKind::FolgarTucker => "ft",
            ModelKind::Rsc => "rsc",
            ModelKind::ArdRsc => "ard-rsc",
            ModelKind::Mrd => "mrd",
            ModelKind::IardRpr => "iard-rpr",
            ModelKind::PardRpr => "pard-rpr",
        }
    }

    pub fn uses_ci(self) -> bool {
        matches!(
            self,
            ModelKind::FolgarTucker
                | ModelKind::Rsc
                | ModelKind::Mrd
                | ModelKind::IardRpr
                | ModelKind::PardRpr
        )
    }

    /// MRD's `D1, D2, D3`.
    pub fn uses_d(self) -> bool {
        matches!(self, ModelKind::Mrd)
    }

    /// iARD's `C_M`.
    pub fn uses_cm(self) -> bool {
        matches!(self, ModelKind::IardRpr)
    }

    /// pARD's `Omega`.
    pub fn uses_omega(self) -> bool {
        matches!(self, ModelKind::PardRpr)
    }

    /// The retarding principal rate's `alpha` and `beta`.
    pub fn uses_rpr(self) -> bool {
        matches!(self, ModelKind::IardRpr | ModelKind::PardRpr)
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
                format!(
                    "unknown model '{s}' (expected one of: jeffery, ft, rsc, ard-rsc, mrd, iard-rpr, pard-rpr)"
                )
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
    /// MRD's anisotropy factors `D1, D2, D3`.
    pub d: [f64; 3],
    /// iARD's `C_M`.
    pub cm: f64,
    /// pARD's `Omega`.
    pub omega: f64,
    /// RPR's `alpha` (iARD-RPR, pARD-RPR).
    pub alpha: f64,
    /// RPR's `beta` in s (iARD-RPR, pARD-RPR).
    pub beta: f64,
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
    #[error("MRD anisotropy factor D{index} must be finite and >= 0, got {value}")]
    D { index: usize, value: f64 },
    #[error("iARD coefficient C_M must be in [0, 1], got {0}")]
    Cm(f64),
    #[error("pARD coefficient Omega must be in [0, 1], got {0}")]
    Omega(f64),
    #[error("RPR coefficient alpha must be in [0, 1), got {0}")]
    Alpha(f64),
    #[error("RPR coefficient beta must be finite and >= 0, got {0}")]
    Beta(f64),
}

impl ModelSpec {
    /// A spec of `kind` with the neutral values of every parameter (C_I 0, kappa 1, b 0,
    /// D (1, 1, 1), C_M 0, Omega 1/2, alpha 0, beta 0); set the ones the model uses.
    pub fn new(kind: ModelKind, aspect_ratio: f64) -> ModelSpec {
        ModelSpec {
            kind,
            aspect_ratio,
            ci: 0.0,
            kappa: 1.0,
            b: [0.0; 5],
            d: [1.0; 3],
            cm: 0.0,
            omega: 0.5,
            alpha: 0.0,
            beta: 0.0,
        }
    }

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
        if self.kind.uses_d() {
            for (n, &v) in self.d.iter().enumerate() {
                if !(v.is_finite() && v >= 0.0) {
                    return Err(ModelError::D {
                        index: n + 1,
                        value: v,
                    });
                }
            }
        }
        if self.kind.uses_cm() && !(self.cm >= 0.0 && self.cm <= 1.0) {
            return Err(ModelError::Cm(self.cm));
        }
        if self.kind.uses_omega() && !(self.omega >= 0.0 && self.omega <= 1.0) {
            return Err(ModelError::Omega(self.omega));
        }
        if self.kind.uses_rpr() {
            // alpha = 1 would freeze the eigenvalues of A altogether.
            if !(self.alpha >= 0.0 && self.alpha < 1.0) {
                return Err(ModelError::Alpha(self.alpha));
            }
            if !(self.beta.is_finite() && self.beta >= 0.0) {
                return Err(ModelError::Beta(self.beta));
            }
        }
        Ok(())
    }

    pub fn xi(&self) -> f64 {
        shape_factor(self.aspect_ratio)
    }

    /// The parameters the model uses, e.g. `C_I 0.0198, D 1 0.4796 0.012`.
    pub fn parameter_summary(&self) -> String {
        let k = self.kind;
        let mut parts = Vec::new();
        if k.uses_ci() {
            parts.push(format!("C_I {:.4e}", self.ci));
        }
        if k.uses_kappa() {
            parts.push(format!("kappa {}", self.kappa));
        }
        if k.uses_b() {
            parts.push(format!(
                "b {} {} {} {} {}",
                self.b[0], self.b[1], self.b[2], self.b[3], self.b[4]
            ));
        }
        if k.uses_d() {
            parts.push(format!("D {} {} {}", self.d[0], self.d[1], self.d[2]));
        }
        if k.uses_cm() {
            parts.push(format!("C_M {}", self.cm));
        }
        if k.uses_omega() {
            parts.push(format!("Omega {}", self.omega));
        }
        if k.uses_rpr() {
            parts.push(format!("alpha {}, beta {}", self.alpha, self.beta));
        }
        if parts.is_empty() {
            "no parameters".into()
        } else {
            parts.join(", ")
        }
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
            ModelKind::Mrd => Box::new(Mrd {
                xi,
                ci: self.ci,
                d: self.d,
            }),
            ModelKind::IardRpr => Box::new(IardRpr {
                xi,
                ci: self.ci,
                cm: self.cm,
                alpha: self.alpha,
                beta: self.beta,
            }),
            ModelKind::PardRpr => Box::new(PardRpr {
                xi,
                ci: self.ci,
                omega: self.omega,
                alpha: self.alpha,
                beta: self.beta,
            }),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numerics::closure::{ClosureKind, Ibof5};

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
    fn mrd_iard_pard_reduce_to_ft_and_to_each_other() {
        // MRD with D = (1, 1, 1) and iARD-RPR with C_M = alpha = 0 are FT; pARD-RPR with
        // alpha = 0 is MRD with D = (1, Omega, 1 - Omega).
        for closure in ClosureKind::ALL.map(|k| k.build()) {
            for flow in flows() {
                for a in random_states(50, 5) {
                    let xi = shape_factor(9.0);
                    let ci = 0.0173;
                    let tol = 1e-13 * (1.0 + flow.shear_rate());
                    let c = closure.as_ref();
                    let ft = FolgarTucker { xi, ci }.rate(&a, &flow, c);
                    let mrd = Mrd {
                        xi,
                        ci,
                        d: [1.0; 3],
                    }
                    .rate(&a, &flow, c);
                    assert!(mrd.max_abs_diff(&ft) < tol, "{}", closure.name());
                    let iard = IardRpr {
                        xi,
                        ci,
                        cm: 0.0,
                        alpha: 0.0,
                        beta: 0.7,
                    }
                    .rate(&a, &flow, c);
                    assert!(iard.max_abs_diff(&ft) < tol, "{}", closure.name());
                    let omega = 0.8;
                    let pard = PardRpr {
                        xi,
                        ci,
                        omega,
                        alpha: 0.0,
                        beta: 0.0,
                    }
                    .rate(&a, &flow, c);
                    let mrd = Mrd {
                        xi,
                        ci,
                        d: [1.0, omega, 1.0 - omega],
                    }
                    .rate(&a, &flow, c);
                    assert!(pard.max_abs_diff(&mrd) < tol, "{}", closure.name());
                }
            }
        }
    }

    /// `e_m . B . e_n` in the principal axes of `A`.
    fn principal_component(e: &SymEigen, b: &SymTensor, m: usize, n: usize) -> f64 {
        let (u, v) = (e.vectors[m], e.vectors[n]);
        (0..3)
            .map(|i| (0..3).map(|j| u[i] * b.get(i, j) * v[j]).sum::<f64>())
            .sum()
    }

    #[test]
    fn rpr_retards_the_eigenvalue_rates_and_keeps_the_rotation() {
        // Tseng et al. 2013: in the principal axes of A the corrected diagonal is
        // ldot_n - alpha (ldot_n - beta (ldot_n^2 + 2 ldot_j ldot_k)); the off-diagonal
        // (rotation of the axes) is untouched.
        for flow in flows() {
            for a in random_states(30, 17) {
                let e = symmetric_eigen(&a);
                let (xi, ci, cm, alpha, beta) = (0.95, 0.02, 0.6, 0.7, 0.3);
                let plain = IardRpr {
                    xi,
                    ci,
                    cm,
                    alpha: 0.0,
                    beta: 0.0,
                }
                .rate(&a, &flow, &Ibof5);
                let rpr = IardRpr {
                    xi,
                    ci,
                    cm,
                    alpha,
                    beta,
                }
                .rate(&a, &flow, &Ibof5);
                let ld: Vec<f64> = (0..3)
                    .map(|n| principal_component(&e, &plain, n, n))
                    .collect();
                let scale = 1.0 + flow.shear_rate() * flow.shear_rate();
                for n in 0..3 {
                    let (j, k) = ((n + 1) % 3, (n + 2) % 3);
                    let want =
                        ld[n] - alpha * (ld[n] - beta * (ld[n] * ld[n] + 2.0 * ld[j] * ld[k]));
                    let got = principal_component(&e, &rpr, n, n);
                    assert!((got - want).abs() < 1e-12 * scale, "{got} {want}");
                    let off = principal_component(&e, &rpr, j, k);
                    let off0 = principal_component(&e, &plain, j, k);
                    assert!((off - off0).abs() < 1e-12 * scale);
                }
            }
        }
    }

    #[test]
    fn rates_are_trace_free() {
        // tr(DA/Dt) = 0 keeps tr A = 1; it needs a closure that contracts (IBOF5 does).
        for flow in flows() {
            for a in random_states(50, 11) {
                let models: [Box<dyn OrientationModel>; 7] = [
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
                    Box::new(Mrd {
                        xi: 0.9,
                        ci: 0.02,
                        d: [1.0, 0.4796, 0.012],
                    }),
                    Box::new(IardRpr {
                        xi: 0.9,
                        ci: 0.05,
                        cm: 0.9977,
                        alpha: 0.8,
                        beta: 0.4,
                    }),
                    Box::new(PardRpr {
                        xi: 0.9,
                        ci: 0.03,
                        omega: 0.9,
                        alpha: 0.8,
                        beta: 0.4,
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
        let others: [Box<dyn OrientationModel>; 3] = [
            Box::new(Mrd {
                xi: 0.99,
                ci: 0.01,
                d: [1.0, 0.5, 0.1],
            }),
            Box::new(IardRpr {
                xi: 0.99,
                ci: 0.01,
                cm: 0.9,
                alpha: 0.5,
                beta: 0.5,
            }),
            Box::new(PardRpr {
                xi: 0.99,
                ci: 0.01,
                omega: 0.9,
                alpha: 0.5,
                beta: 0.5,
            }),
        ];
        for m in others.iter() {
            assert_eq!(
                m.rate(&a, &flow, &Ibof5),
                SymTensor([0.0; 6]),
                "{}",
                m.name()
            );
        }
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
            ci: 0.01,
            kappa: 0.5,
            ..ModelSpec::new(ModelKind::Rsc, 10.0)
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
        for k in ModelKind::ALL {
            assert_eq!(k.name().parse::<ModelKind>().unwrap(), k);
        }
        let mrd = ModelSpec {
            ci: 0.01,
            d: [1.0, 0.5, 0.1],
            ..ModelSpec::new(ModelKind::Mrd, 10.0)
        };
        assert!(mrd.validate().is_ok());
        assert_eq!(
            ModelSpec {
                d: [1.0, -0.1, 0.1],
                ..mrd
            }
            .validate(),
            Err(ModelError::D {
                index: 2,
                value: -0.1
            })
        );
        let iard = ModelSpec {
            ci: 0.01,
            cm: 0.9,
            alpha: 0.5,
            ..ModelSpec::new(ModelKind::IardRpr, 10.0)
        };
        assert!(iard.validate().is_ok());
        assert!(ModelSpec { cm: 1.1, ..iard }.validate().is_err());
        assert!(ModelSpec { alpha: 1.0, ..iard }.validate().is_err());
        assert!(ModelSpec { beta: -0.1, ..iard }.validate().is_err());
        let pard = ModelSpec {
            ci: 0.01,
            omega: 0.9,
            ..ModelSpec::new(ModelKind::PardRpr, 10.0)
        };
        assert!(pard.validate().is_ok());
        assert!(ModelSpec { omega: 1.5, ..pard }.validate().is_err());
        assert!(ModelSpec { ci: -0.1, ..pard }.validate().is_err());
    }
}
