//! The objective of a fit (paper Sect. 2.3): the data it compares against ([`Target`]),
//! the integrator choices ([`default_integrator`], [`reference_integrator`],
//! [`ga_integrator`]), MSE6 ([`mse6_of`]), and one evaluation with its validity checks and
//! the ARD-RSC repair ([`Objective`], [`Outcome`], [`Violation`]).

use crate::numerics::closure::ClosureKind;
use crate::numerics::fit::space::{param_defs, spec_from_values, ParamDef};
use crate::numerics::fit::FitError;
use crate::numerics::integrate::{IntegratorOptions, Scheme};
use crate::numerics::kinematics::VelocityGradient;
use crate::numerics::micro::MicroSeries;
use crate::numerics::model::{ArdRsc, ModelKind, ModelSpec};
use crate::numerics::simulation::{OrientationProblem, ProblemError};
use crate::numerics::tensor::{project_orientation, psd_by_minors, SymTensor};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;

/// Cost of an invalid parameter set (plus the size of the violation). MSE6 of any
/// orientation tensors is below 4, so every valid point is cheaper.
pub const PENALTY: f64 = 10.0;
/// Allowed negative eigenvalue of the ARD diffusion tensor `C`.
pub const C_PSD_TOL: f64 = 1e-12;
/// Repairs of a point whose ARD diffusion tensor is not PSD (see
/// [`Objective::evaluate_repaired`]).
pub const REPAIR_ITERATIONS: usize = 3;

/// Progress reporting (the CLI draws a progress bar with it).
pub trait Progress: Sync {
    /// A new stage starts, expected to take about `planned` objective evaluations.
    fn stage(&self, name: &str, planned: u64);
    /// `n` more evaluations are done.
    fn advance(&self, n: u64);
}

/// No progress reporting.
pub struct NoProgress;

impl Progress for NoProgress {
    fn stage(&self, _name: &str, _planned: u64) {}
    fn advance(&self, _n: u64) {}
}

/// The data one objective compares against: times shifted to start at 0, and `A0`.
#[derive(Debug, Clone, PartialEq)]
pub struct Target {
    pub label: String,
    /// The first data time (subtracted from `times`).
    pub t0: f64,
    /// Data times minus `t0`.
    pub times: Vec<f64>,
    pub data: Vec<SymTensor>,
    /// The first data row projected onto the physical set (trace 1, PSD).
    pub a0: SymTensor,
}

impl Target {
    pub fn from_series(s: &MicroSeries) -> Result<Target, FitError> {
        let label = s.path.display().to_string();
        if s.times.len() < 2 || s.times.len() != s.states.len() {
            return Err(FitError::Data(format!(
                "{label}: need at least 2 rows with one state each"
            )));
        }
        let t0 = s.times[0];
        let a0 = project_orientation(&s.states[0]).ok_or_else(|| {
            FitError::Data(format!(
                "{label}: the first row is not an orientation tensor"
            ))
        })?;
        Ok(Target {
            label,
            t0,
            times: s.times.iter().map(|t| (t - t0).max(0.0)).collect(),
            data: s.states.clone(),
            a0,
        })
    }

    pub fn span(&self) -> f64 {
        self.times.last().copied().unwrap_or(0.0)
    }
}

/// Model-independent settings of a fit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FitSetup {
    /// Effective aspect ratio (after the equivalent-ellipsoid mapping).
    pub aspect_ratio: f64,
    pub closure: ClosureKind,
    pub flow: VelocityGradient,
    pub integrator: IntegratorOptions,
}

/// The integrator settings `fit` uses by default (see `docs/fit.md` for the measurement
/// behind the choice): adaptive Dormand-Prince at `rtol = 1e-6`, `atol = 1e-8`.
pub fn default_integrator() -> IntegratorOptions {
    IntegratorOptions {
        scheme: Scheme::Dopri5,
        rtol: 1e-6,
        atol: 1e-8,
        ..IntegratorOptions::default()
    }
}

/// MSE6 of a model trajectory against data at the same times, and the mean squared error
/// of each component.
pub fn mse6_of(model: &[SymTensor], data: &[SymTensor]) -> (f64, [f64; 6]) {
    let mut per = [0.0; 6];
    for (m, d) in model.iter().zip(data) {
        for (p, (x, y)) in per.iter_mut().zip(m.0.iter().zip(d.0.iter())) {
            *p += (x - y) * (x - y);
        }
    }
    let n = model.len().min(data.len()).max(1) as f64;
    let per_component = per.map(|s| s / n);
    (per_component.iter().sum::<f64>() / 6.0, per_component)
}

/// The tight integrator used to re-evaluate a fitted MSE6: dopri5, `rtol = 1e-10`,
/// `atol = 1e-12`.
pub fn reference_integrator() -> IntegratorOptions {
    IntegratorOptions {
        scheme: Scheme::Dopri5,
        rtol: 1e-10,
        atol: 1e-12,
        ..IntegratorOptions::default()
    }
}

/// The result of one objective evaluation.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    Valid {
        mse6: f64,
        /// Mean squared error of each component (storage order); their mean is `mse6`.
        per_component: [f64; 6],
    },
    Invalid {
        what: Violation,
        reason: String,
        /// How far outside the valid set (0 when not measurable).
        violation: f64,
    },
}

/// Why a parameter set is not valid.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Violation {
    /// `C_I < 0`, `kappa` outside `(0, 1]`, or `b1 < 0`.
    Bounds,
    /// The ARD diffusion tensor `C` is not positive semi-definite somewhere on the trajectory.
    DiffusionNotPsd,
    /// The solve failed (left the physical set, too stiff) or gave a non-finite MSE6.
    Solve,
}

impl Violation {
    pub fn label(self) -> &'static str {
        match self {
            Violation::Bounds => "out of bounds",
            Violation::DiffusionNotPsd => "C not PSD",
            Violation::Solve => "solve fails",
        }
    }
}

impl Outcome {
    pub fn cost(&self) -> f64 {
        match self {
            Outcome::Valid { mse6, .. } => *mse6,
            Outcome::Invalid { violation, .. } => PENALTY + violation.min(1e6),
        }
    }
    pub fn mse6(&self) -> Option<f64> {
        match self {
            Outcome::Valid { mse6, .. } => Some(*mse6),
            Outcome::Invalid { .. } => None,
        }
    }
}

/// MSE6 of a model against one [`Target`], with an evaluation counter.
pub struct Objective<'a> {
    pub kind: ModelKind,
    pub setup: &'a FitSetup,
    pub target: &'a Target,
    pub defs: Vec<ParamDef>,
    evaluations: Arc<AtomicU64>,
    progress: &'a dyn Progress,
}

impl<'a> Objective<'a> {
    pub fn new(
        kind: ModelKind,
        setup: &'a FitSetup,
        target: &'a Target,
        progress: &'a dyn Progress,
    ) -> Result<Self, FitError> {
        Ok(Objective {
            kind,
            setup,
            target,
            defs: param_defs(kind)?,
            evaluations: Arc::new(AtomicU64::new(0)),
            progress,
        })
    }

    pub fn dim(&self) -> usize {
        self.defs.len()
    }

    /// The same objective with another setup (e.g. a looser integrator), sharing the
    /// evaluation counter.
    pub fn with_setup<'b>(&self, setup: &'b FitSetup) -> Objective<'b>
    where
        'a: 'b,
    {
        Objective {
            kind: self.kind,
            setup,
            target: self.target,
            defs: self.defs.clone(),
            evaluations: Arc::clone(&self.evaluations),
            progress: self.progress,
        }
    }

    pub fn evaluations(&self) -> u64 {
        self.evaluations.load(Ordering::Relaxed)
    }

    pub fn spec(&self, x: &[f64]) -> ModelSpec {
        spec_from_values(self.kind, self.setup.aspect_ratio, x)
    }

    pub fn decode(&self, z: &[f64]) -> Vec<f64> {
        self.defs
            .iter()
            .zip(z)
            .map(|(d, &zi)| d.scale.decode(zi))
            .collect()
    }

    pub fn encode(&self, x: &[f64]) -> Vec<f64> {
        self.defs
            .iter()
            .zip(x)
            .map(|(d, &xi)| d.scale.encode(xi))
            .collect()
    }

    /// Solves the model and returns `A` at the data times.
    pub fn trajectory(&self, spec: &ModelSpec) -> Result<Vec<SymTensor>, ProblemError> {
        let problem =
            OrientationProblem::new(*spec, self.setup.closure, self.setup.flow, self.target.a0)?;
        Ok(problem
            .solve(&self.target.times, &self.setup.integrator)?
            .states)
    }

    /// One evaluation: validity checks, one solve, MSE6.
    pub fn evaluate(&self, spec: &ModelSpec) -> Outcome {
        self.evaluate_states(spec).0
    }

    /// [`Objective::evaluate`], with the solved states at the data times when valid (the
    /// residuals of Levenberg-Marquardt, [`crate::numerics::fit::lm`]).
    pub fn evaluate_states(&self, spec: &ModelSpec) -> (Outcome, Option<Vec<SymTensor>>) {
        match self.check_and_solve(spec) {
            Ok((outcome, states)) => (outcome, Some(states)),
            Err(outcome) => (outcome, None),
        }
    }

    fn check_and_solve(&self, spec: &ModelSpec) -> Result<(Outcome, Vec<SymTensor>), Outcome> {
        self.evaluations.fetch_add(1, Ordering::Relaxed);
        self.progress.advance(1);
        // Parameter bounds first (cheap).
        if self.kind.uses_ci() && !(spec.ci >= 0.0 && spec.ci.is_finite()) {
            return Err(Outcome::Invalid {
                what: Violation::Bounds,
                reason: format!("C_I = {} < 0", spec.ci),
                violation: (-spec.ci).max(0.0),
            });
        }
        if self.kind.uses_kappa() && !(spec.kappa > 0.0 && spec.kappa <= 1.0) {
            let v = if spec.kappa > 1.0 {
                spec.kappa - 1.0
            } else {
                (-spec.kappa).max(0.0)
            };
            return Err(Outcome::Invalid {
                what: Violation::Bounds,
                reason: format!("kappa = {} outside (0, 1]", spec.kappa),
                violation: if v.is_finite() { v } else { 1e6 },
            });
        }
        if let Err(e) = spec.validate() {
            // The new families' bounds (D >= 0, C_M and Omega in [0, 1], 0 <= alpha < 1,
            // beta >= 0); C_I and kappa are checked above with a graded violation.
            if !self.kind.uses_b() && !self.kind.uses_kappa() {
                return Err(Outcome::Invalid {
                    what: Violation::Bounds,
                    reason: e.to_string(),
                    violation: 1.0,
                });
            }
        }
        if self.kind.uses_d() && !(spec.d[1] <= spec.d[0] && spec.d[2] <= spec.d[1]) {
            // D1 >= D2 >= D3: MRD's C follows the order of A's eigenvalues, so with more
            // diffusion along a smaller eigenvalue's axis (D3 > D2) diffusion pulls the two
            // eigenvalues together from both sides and the rate flips at every crossing: a
            // sliding mode (D = (1, 0, 4) from A0 near e1e1 in shear: 2.1 million RHS
            // evaluations for 146 s at rtol 1e-6, against 1,100 for D = (1, 4, 0)).
            return Err(Outcome::Invalid {
                what: Violation::Bounds,
                reason: format!(
                    "MRD needs D1 >= D2 >= D3, got {} {} {}",
                    spec.d[0], spec.d[1], spec.d[2]
                ),
                violation: (spec.d[1] - spec.d[0]).max(0.0) + (spec.d[2] - spec.d[1]).max(0.0),
            });
        }
        if self.kind.uses_cm() {
            // iARD's C = C_I (I - C_M Lt) depends only on the (constant) flow: its smallest
            // eigenvalue is C_I (1 - C_M max eig Lt), 0 at C_M = 1 in simple shear.
            let iard = crate::numerics::model::IardRpr {
                xi: spec.xi(),
                ci: spec.ci,
                cm: spec.cm,
                alpha: 0.0,
                beta: 0.0,
            };
            if self.setup.flow.shear_rate() > 0.0 {
                let lmin = iard.diffusion_tensor(&self.setup.flow).min_eigenvalue();
                if lmin < -C_PSD_TOL {
                    return Err(Outcome::Invalid {
                        what: Violation::DiffusionNotPsd,
                        reason: format!(
                            "iARD diffusion tensor C not positive semi-definite in this flow (smallest eigenvalue {lmin:.3e})"
                        ),
                        violation: -lmin,
                    });
                }
            }
        }
        if self.kind.uses_b() && spec.b[0] < 0.0 {
            return Err(Outcome::Invalid {
                what: Violation::Bounds,
                reason: format!("b1 = {} < 0 makes C indefinite at A0", spec.b[0]),
                violation: -spec.b[0],
            });
        }
        let states = match self.trajectory(spec) {
            Ok(s) => s,
            Err(e) => {
                return Err(Outcome::Invalid {
                    what: Violation::Solve,
                    reason: e.to_string(),
                    violation: 0.0,
                })
            }
        };
        if self.kind.uses_b() {
            let worst = -self.diffusion_deficit(spec, &states);
            if worst < -C_PSD_TOL {
                return Err(Outcome::Invalid {
                    what: Violation::DiffusionNotPsd,
                    reason: format!(
                        "diffusion tensor C not positive semi-definite along the trajectory (smallest eigenvalue {worst:.3e})"
                    ),
                    violation: -worst,
                });
            }
        }
        let (mse6, per_component) = mse6_of(&states, &self.target.data);
        if !mse6.is_finite() {
            return Err(Outcome::Invalid {
                what: Violation::Solve,
                reason: "MSE6 is not finite".into(),
                violation: 0.0,
            });
        }
        Ok((
            Outcome::Valid {
                mse6,
                per_component,
            },
            states,
        ))
    }

    /// `max(0, -min lambda_min(C(A)))` over `states`: how much `C` (ARD-RSC) misses being
    /// positive semi-definite.
    pub fn diffusion_deficit(&self, spec: &ModelSpec, states: &[SymTensor]) -> f64 {
        let ard = ArdRsc {
            xi: spec.xi(),
            kappa: spec.kappa,
            b: spec.b,
        };
        let mut worst = 0.0f64;
        for a in states {
            let c = ard.diffusion_tensor(a, &self.setup.flow);
            // Cheap exact test first; the eigenvalue only where it fails.
            if !psd_by_minors(&c, C_PSD_TOL) {
                worst = worst.min(c.min_eigenvalue());
            }
        }
        -worst
    }

    /// MSE6 without the validity checks (only the solve), e.g. to re-evaluate a fitted point
    /// with another integrator.
    pub fn mse6_unconstrained(&self, spec: &ModelSpec) -> Result<f64, ProblemError> {
        let states = self.trajectory(spec)?;
        Ok(mse6_of(&states, &self.target.data).0)
    }

    /// [`Objective::evaluate`], and for ARD-RSC a repair of a point whose `C` is not
    /// positive semi-definite: `b1` (the isotropic part of `C`, so `lambda_min(C)` moves one
    /// for one with it) is raised by the deficit and the model solved again, up to
    /// [`REPAIR_ITERATIONS`] times. This puts the active constraint `lambda_min(C) = 0`
    /// inside the search space instead of behind a penalty. Returns the (repaired) spec.
    pub fn evaluate_repaired(&self, spec: &ModelSpec) -> (ModelSpec, Outcome) {
        let (spec, out, _) = self.evaluate_repaired_states(spec);
        (spec, out)
    }

    /// [`Objective::evaluate_repaired`] with the solved states of a valid point.
    pub fn evaluate_repaired_states(
        &self,
        spec: &ModelSpec,
    ) -> (ModelSpec, Outcome, Option<Vec<SymTensor>>) {
        let mut spec = *spec;
        if !self.kind.uses_b() {
            let (out, states) = self.evaluate_states(&spec);
            return (spec, out, states);
        }
        // Pre-repair on the data's states (close to the model's, and free: no solve).
        if spec.b[0] >= 0.0 && spec.b.iter().all(|b| b.is_finite()) {
            let deficit = self.diffusion_deficit(&spec, &self.target.data);
            if deficit > C_PSD_TOL {
                spec.b[0] += deficit * (1.0 + 1e-6) + 2.0 * C_PSD_TOL;
            }
        }
        let (mut out, mut states) = self.evaluate_states(&spec);
        for _ in 0..REPAIR_ITERATIONS {
            match out {
                Outcome::Invalid {
                    what: Violation::DiffusionNotPsd,
                    violation,
                    ..
                } => {
                    spec.b[0] += violation * (1.0 + 1e-6) + 2.0 * C_PSD_TOL;
                    (out, states) = self.evaluate_states(&spec);
                }
                _ => break,
            }
        }
        (spec, out, states)
    }

    /// The spec a unit-cube point stands for (after the repair of
    /// [`Objective::evaluate_repaired`]) and its outcome.
    pub fn resolve_z(&self, z: &[f64]) -> (ModelSpec, Outcome) {
        self.evaluate_repaired(&self.spec(&self.decode(z)))
    }

    /// Cost in physical coordinates.
    pub fn cost(&self, x: &[f64]) -> f64 {
        let c = self.evaluate_repaired(&self.spec(x)).1.cost();
        if c.is_nan() {
            2.0 * PENALTY
        } else {
            c
        }
    }

    /// Cost in unit-cube coordinates (outside the cube: penalty, no solve).
    pub fn cost_z(&self, z: &[f64]) -> f64 {
        let out: f64 = z
            .iter()
            .map(|&v| {
                if v.is_nan() {
                    1.0
                } else {
                    (v - v.clamp(0.0, 1.0)).abs()
                }
            })
            .sum();
        if out > 0.0 {
            return PENALTY + out;
        }
        self.cost(&self.decode(z))
    }
}

/// The integrator of the GA stage: for dopri5, tolerances 100x looser than the
/// objective's (the GA only ranks; Nelder-Mead and the reported MSE6 use the objective's).
pub fn ga_integrator(opts: &IntegratorOptions) -> IntegratorOptions {
    match opts.scheme {
        Scheme::Dopri5 => IntegratorOptions {
            rtol: (opts.rtol * 100.0).min(1e-4).max(opts.rtol),
            atol: (opts.atol * 100.0).min(1e-6).max(opts.atol),
            ..*opts
        },
        _ => *opts,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    #[test]
    fn targets_start_at_zero_with_a_physical_a0() {
        let s = MicroSeries {
            path: PathBuf::from("late.csv"),
            sha256: String::new(),
            layout: crate::numerics::micro::Layout::Sym6,
            times: vec![10.0, 10.5, 11.0],
            states: vec![
                SymTensor([1.0005, 0.0, 0.0, -0.0002, 0.0, 0.0]),
                SymTensor([0.9, 0.1, 0.0, 0.1, 0.0, 0.0]),
                SymTensor([0.8, 0.1, 0.0, 0.2, 0.0, 0.0]),
            ],
        };
        let t = Target::from_series(&s).unwrap();
        assert_eq!(t.times, vec![0.0, 0.5, 1.0]);
        assert_eq!(t.t0, 10.0);
        assert!(crate::numerics::simulation::check_orientation_tensor(&t.a0).is_ok());
        assert!((t.a0.0[0] - 1.0).abs() < 1e-12);
    }
}
