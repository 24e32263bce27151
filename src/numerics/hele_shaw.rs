//! The centre-gated disk: the Hele-Shaw velocity between two parallel plates fed from a
//! central gate, and the steady orientation along its streamlines.
//!
//! Radial flow of a Newtonian fluid through the gap `-b <= x3 <= b` (Bay & Tucker 1992;
//! Tucker, *Fundamentals of Fiber Orientation*, ch. 7):
//!
//! ```text
//!   u_r(r, x3) = 3 Q / (8 pi r b) (1 - x3^2/b^2),      Q the flow rate of the whole disk.
//! ```
//!
//! In the local frame at angle 0 (x1 radial, x2 hoop, x3 across the gap) the velocity
//! gradient `L_ij = du_i/dx_j` is
//! `L11 = du_r/dr = -u_r/r`, `L22 = u_r/r` (hoop stretching), `L13 = du_r/dx3`, all others
//! zero: trace-free at every point.
//!
//! The orientation does not change in time once the flow is frozen, so along the streamline
//! of height `x3` the material derivative is `u_r dA/dr` and
//! `u_r(r, x3) dA/dr = DA/Dt|model (A, L(r, x3))`, `A(r_inlet) = A_inlet`
//! (an ODE in `r` with a varying `L`), integrated here with foamfit's Dormand-Prince.
//! The models are homogeneous of degree one in `L`, so `A(r, x3)` does not depend on `Q`.

use crate::numerics::closure::{Closure, ClosureKind};
use crate::numerics::integrate::{integrate, IntegratorOptions, SolveReport};
use crate::numerics::kinematics::VelocityGradient;
use crate::numerics::model::{ModelSpec, OrientationModel};
use crate::numerics::simulation::ProblemError;
use crate::numerics::tensor::SymTensor;
use nalgebra::Matrix3;
use std::f64::consts::PI;

/// The Hele-Shaw flow of a centre-gated disk.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeleShaw {
    /// Volume flow rate through the whole disk, m^3/s.
    pub flow_rate: f64,
    /// Half gap `b`, m.
    pub half_gap: f64,
}

impl HeleShaw {
    /// `3 Q / (8 pi b)`, m^2/s: `u_r = amplitude (1 - x3^2/b^2) / r`.
    pub fn amplitude(&self) -> f64 {
        3.0 * self.flow_rate / (8.0 * PI * self.half_gap)
    }

    /// Radial velocity at radius `r` and height `x3`, m/s.
    pub fn u_r(&self, r: f64, x3: f64) -> f64 {
        let z = x3 / self.half_gap;
        self.amplitude() * (1.0 - z * z) / r
    }

    /// The velocity gradient in the local frame (x1 radial, x2 hoop, x3 across).
    pub fn gradient(&self, r: f64, x3: f64) -> Matrix3<f64> {
        let u = self.u_r(r, x3);
        let b = self.half_gap;
        let dudz = -self.amplitude() * 2.0 * x3 / (b * b) / r;
        let mut l = Matrix3::zeros();
        l[(0, 0)] = -u / r;
        l[(1, 1)] = u / r;
        l[(0, 2)] = dudz;
        l
    }

    /// Flux per radian of angle through a cylinder surface of any radius between heights
    /// `z1 < z2`: `amplitude [x3 - x3^3/(3 b^2)]_{z1}^{z2}`, m^3/s per radian. Over the
    /// whole gap and 2 pi it is `Q`; it does not depend on the radius (the field is
    /// divergence-free), so exact face fluxes are exactly conservative cell by cell.
    pub fn layer_flux_per_radian(&self, z1: f64, z2: f64) -> f64 {
        let b2 = self.half_gap * self.half_gap;
        let g = |z: f64| z - z * z * z / (3.0 * b2);
        self.amplitude() * (g(z2) - g(z1))
    }
}

/// The steady orientation along one streamline.
#[derive(Debug, Clone)]
pub struct Streamline {
    /// Radii of the outputs (as requested).
    pub r: Vec<f64>,
    pub a: Vec<SymTensor>,
    pub report: SolveReport,
}

/// Relative tolerance of the streamline reference (Dormand-Prince).
pub const STREAMLINE_RTOL: f64 = 1e-10;

/// Integrates `u_r dA/dr = f(A, L)` from `r0` (where `A = a_inlet`) at height `x3` with the
/// velocity gradient `grad(r)` (the exact [`HeleShaw::gradient`], or a discrete one), and
/// returns `A` at the radii `r_out` (increasing, `>= r0`). `u_r` is always the exact
/// Hele-Shaw velocity (the transport in the OpenFOAM case uses the exact face fluxes).
#[allow(clippy::too_many_arguments)]
pub fn streamline(
    flow: &HeleShaw,
    spec: &ModelSpec,
    closure: ClosureKind,
    x3: f64,
    r0: f64,
    a_inlet: SymTensor,
    r_out: &[f64],
    grad: impl Fn(f64) -> Matrix3<f64>,
) -> Result<Streamline, ProblemError> {
    crate::numerics::simulation::check_orientation_tensor(&a_inlet)
        .map_err(ProblemError::InitialState)?;
    let model: Box<dyn OrientationModel> = spec.build()?;
    let closure: Box<dyn Closure> = closure.build();
    // The integrator's "time" is s = r - r0 (it starts at 0).
    let s_out: Vec<f64> = r_out.iter().map(|r| r - r0).collect();
    let opts = IntegratorOptions {
        rtol: STREAMLINE_RTOL,
        atol: 1e-12,
        ..IntegratorOptions::default()
    };
    let traj = integrate(
        |s, a| {
            let r = r0 + s;
            let l = VelocityGradient::new(grad(r));
            let rate = model.rate(a, &l, closure.as_ref());
            rate.scale(1.0 / flow.u_r(r, x3))
        },
        a_inlet,
        &s_out,
        &opts,
    )?;
    Ok(Streamline {
        r: r_out.to_vec(),
        a: traj.states,
        report: traj.report,
    })
}

/// Piecewise-linear interpolation of the velocity gradient between the cell-centre radii
/// `r` (increasing) of one layer, constant beyond the first and last centre: the
/// reference that sees the discrete `fvc::grad(U)` of the OpenFOAM case.
pub fn interpolate_gradient(r: &[f64], l: &[Matrix3<f64>], at: f64) -> Matrix3<f64> {
    debug_assert_eq!(r.len(), l.len());
    if r.is_empty() {
        return Matrix3::zeros();
    }
    if at <= r[0] {
        return l[0];
    }
    let n = r.len();
    if at >= r[n - 1] {
        return l[n - 1];
    }
    let k = r.partition_point(|&x| x <= at).clamp(1, n - 1);
    let w = (at - r[k - 1]) / (r[k] - r[k - 1]);
    l[k - 1] * (1.0 - w) + l[k] * w
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numerics::model::ModelKind;

    fn disk() -> HeleShaw {
        HeleShaw {
            flow_rate: 1.34774e-4,
            half_gap: 1.5e-3,
        }
    }

    #[test]
    fn flux_is_q_and_gradient_trace_free() {
        let f = disk();
        let q = 2.0 * PI * f.layer_flux_per_radian(-f.half_gap, f.half_gap);
        assert!(
            (q - f.flow_rate).abs() < 1e-15 * f.flow_rate.max(1.0),
            "{q}"
        );
        // The flux through a cylinder from the velocity by quadrature (Simpson, exact
        // for the parabola), at two radii.
        for r in [0.01, 0.12] {
            let n = 10;
            let h = 2.0 * f.half_gap / n as f64;
            let mut s = 0.0;
            for k in 0..=n {
                let z = -f.half_gap + k as f64 * h;
                let w = if k == 0 || k == n {
                    1.0
                } else if k % 2 == 1 {
                    4.0
                } else {
                    2.0
                };
                s += w * f.u_r(r, z);
            }
            let q = 2.0 * PI * r * s * h / 3.0;
            assert!((q - f.flow_rate).abs() < 1e-12 * f.flow_rate, "r {r}: {q}");
        }
        for (r, z) in [(0.01, 0.0), (0.05, 1e-3), (0.12, -1.4e-3)] {
            let l = f.gradient(r, z);
            assert!(l.trace().abs() < 1e-12 * l.norm(), "{l}");
            // L13 = du_r/dx3 by central differences; L11 = du_r/dr.
            let h = 1e-7;
            let d13 = (f.u_r(r, z + h) - f.u_r(r, z - h)) / (2.0 * h);
            let d11 = (f.u_r(r + h, z) - f.u_r(r - h, z)) / (2.0 * h);
            assert!((l[(0, 2)] - d13).abs() < 1e-6 * d13.abs().max(1.0));
            assert!((l[(0, 0)] - d11).abs() < 1e-6 * d11.abs().max(1.0));
        }
        // Wall: no flow.
        assert_eq!(f.u_r(0.05, f.half_gap), 0.0);
    }

    fn ft() -> ModelSpec {
        ModelSpec {
            ci: 0.01,
            ..ModelSpec::new(ModelKind::FolgarTucker, 15.0)
        }
    }

    /// Along the midplane the streamline ODE in r must equal the ODE in time with
    /// L(t) = L(r(t)), r(t)^2 = r0^2 + 2 c t (u_r = c/r there).
    #[test]
    fn midplane_matches_time_integration() {
        let f = disk();
        let spec = ft();
        let r0 = 0.01;
        let a0 = SymTensor::isotropic();
        let r_out: Vec<f64> = (0..=10).map(|k| r0 + 0.011 * k as f64).collect();
        let sl = streamline(&f, &spec, ClosureKind::Ibof5, 0.0, r0, a0, &r_out, |r| {
            f.gradient(r, 0.0)
        })
        .unwrap();
        // Along the midplane r(t)^2 = r0^2 + 2 c t with c = amplitude: integrate in t.
        let c = f.amplitude();
        let model = spec.build().unwrap();
        let closure = ClosureKind::Ibof5.build();
        let t_out: Vec<f64> = r_out
            .iter()
            .map(|r| (r * r - r0 * r0) / (2.0 * c))
            .collect();
        let opts = IntegratorOptions {
            rtol: 1e-11,
            atol: 1e-13,
            ..IntegratorOptions::default()
        };
        let tr = integrate(
            |t, a| {
                let r = (r0 * r0 + 2.0 * c * t).sqrt();
                model.rate(
                    a,
                    &VelocityGradient::new(f.gradient(r, 0.0)),
                    closure.as_ref(),
                )
            },
            a0,
            &t_out,
            &opts,
        )
        .unwrap();
        for (x, y) in sl.a.iter().zip(&tr.states) {
            assert!(x.max_abs_diff(y) < 1e-8, "{x:?} vs {y:?}");
        }
        // Planar elongation in the midplane: fibers turn to the hoop direction.
        let last = sl.a.last().unwrap();
        assert!(last.0[3] > 0.6 && last.0[0] < 0.2, "{last:?}");
        assert!((last.trace() - 1.0).abs() < 1e-9);
    }

    /// Jeffery at xi = 1 in the midplane is the affine deformation of material lines:
    /// with u_r = c/r a fiber along p at r0 points along F p, F = diag(r0/r, r/r0, 1), at
    /// r. For a single fiber (A0 = p p) the quadratic closure is exact, so A must be
    /// (F p)(F p)^T / |F p|^2 to the integrator's accuracy.
    #[test]
    fn jeffery_midplane_is_affine() {
        let f = disk();
        let spec = ModelSpec {
            ci: 0.0,
            ..ModelSpec::new(ModelKind::Jeffery, 1e8)
        };
        let r0 = 0.01;
        let p = [0.8f64, 0.6, 0.0];
        let a0 = SymTensor::aligned(p);
        let r_out = [0.02, 0.04];
        let sl = streamline(
            &f,
            &spec,
            ClosureKind::Quadratic,
            0.0,
            r0,
            a0,
            &r_out,
            |r| f.gradient(r, 0.0),
        )
        .unwrap();
        for (r, a) in r_out.iter().zip(&sl.a) {
            let q = [p[0] * r0 / r, p[1] * r / r0, 0.0];
            let n = (q[0] * q[0] + q[1] * q[1]).sqrt();
            let exact = SymTensor::aligned([q[0] / n, q[1] / n, 0.0]);
            let d = a.max_abs_diff(&exact);
            assert!(d < 1e-7, "r {r}: {a:?} vs {exact:?} ({d})");
        }
    }

    #[test]
    fn interpolation_is_piecewise_linear() {
        let r = [1.0, 2.0, 4.0];
        let l: Vec<Matrix3<f64>> = r.iter().map(|x| Matrix3::identity() * *x).collect();
        assert_eq!(interpolate_gradient(&r, &l, 0.5)[(0, 0)], 1.0);
        assert_eq!(interpolate_gradient(&r, &l, 3.0)[(0, 0)], 3.0);
        assert_eq!(interpolate_gradient(&r, &l, 5.0)[(0, 0)], 4.0);
        assert_eq!(interpolate_gradient(&r, &l, 2.0)[(0, 0)], 2.0);
    }
}
