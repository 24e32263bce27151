//! Fitting orientation models to microscale data (paper Sect. 2.3), faster and with more
//! diagnostics than the paper's Matlab procedure.
//!
//! # Objective
//! [`Objective::evaluate`] solves the model once from `A0` (the first data row, projected
//! onto trace 1 and positive semi-definite) over the data's time span and takes `A` at
//! every data time. `MSE6` is the squared error of the six independent components
//! `A11, A12, A13, A22, A23, A33`, averaged over all data times and the six components,
//! without weighting (the paper's objective). Data that start at `t0 != 0` are shifted to
//! start at 0: the flow is constant, so the model is autonomous.
//!
//! # Search space
//! Only physically valid parameters are evaluated: `C_I >= 0`, `0 < kappa <= 1`, and for
//! ARD-RSC a rotary diffusion tensor `C` (paper eq. 16) that is positive semi-definite
//! (smallest eigenvalue `>= -C_PSD_TOL`) at every data time of the solved trajectory. An
//! invalid point, or one where the solve leaves the physical set, costs
//! [`PENALTY`] plus the size of the violation (so Nelder-Mead is pushed back).
//!
//! The optimizers work in the unit cube; each parameter has a [`Scale`]:
//! * `kappa`: log10-uniform on `[1e-3, 1]`;
//! * `C_I` and `b1`: "signed log" `v = s sinh(u)` with `s = 1e-6`, `u` uniform, which is
//!   log-uniform from `1e-6` to the bound (`0.1`) and linear through 0, so `0` itself is
//!   reachable;
//! * `b2..b5`: the same signed log on `[-0.1, 0.1]`. They may be negative: only `C`'s
//!   positive semi-definiteness along the trajectory is required (`b1 >= 0` because at
//!   `A0 = e1 e1` in simple shear `C`'s smallest eigenvalue is `b1`).
//!
//! # Optimizer
//! A real-coded genetic algorithm (tournament selection, SBX crossover, polynomial
//! mutation, elitism; Deb & Agrawal 1995), the population evaluated in parallel with rayon,
//! then Nelder-Mead refinement (argmin) from the best distinct GA points. All random draws
//! come from one ChaCha8 stream per stage seeded from `--seed`, drawn on one thread, so a
//! fit is deterministic for a given seed, whatever the number of threads.
//!
//! Nested models are fitted first and seed the larger model's search: RSC starts from
//! FT's optimum (`kappa = 1`) and ARD-RSC from RSC's (`b = (C_I, 0, 0, 0, 0)`, which is RSC
//! exactly). Elitism and Nelder-Mead never lose the seed, so a fitted ARD-RSC is never worse
//! than the fitted RSC, nor RSC than FT.
//!
//! # Beyond the paper
//! * every realization is also fitted on its own (Nelder-Mead from the ensemble optimum,
//!   plus a short GA in the `thorough` budget), and each parameter's spread over
//!   realizations is reported;
//! * local sensitivity: the relative rise of MSE6 when one parameter moves by -10 % and
//!   +10 % with the others fixed. A parameter whose rise is below [`UNDETERMINED_RISE`] on
//!   both sides is flagged as not determined by the data.

use crate::closure::ClosureKind;
use crate::integrate::{IntegratorOptions, Scheme};
use crate::kinematics::VelocityGradient;
use crate::micro::{Ensemble, MicroSeries};
use crate::model::{ArdRsc, ModelKind, ModelSpec};
use crate::simulation::{OrientationProblem, ProblemError};
use crate::tensor::{symmetric_eigen, SymTensor, PAIRS};
use argmin::core::{CostFunction, Executor, State};
use argmin::solver::neldermead::NelderMead;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use std::fmt;
use std::path::PathBuf;
use std::str::FromStr;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::time::Instant;

pub mod lm;
pub mod record;

pub use record::FitRecord;

/// Cost of an invalid parameter set (plus the size of the violation). MSE6 of any
/// orientation tensors is below 4, so every valid point is cheaper.
pub const PENALTY: f64 = 10.0;
/// Allowed negative eigenvalue of the ARD diffusion tensor `C`.
pub const C_PSD_TOL: f64 = 1e-12;
/// Relative MSE6 rise (for a +-10 % move) under which a parameter is "not determined".
pub const UNDETERMINED_RISE: f64 = 1e-3;
/// Relative MSE6 rise under which a parameter is only "weakly determined".
pub const WEAK_RISE: f64 = 1e-2;
/// Repairs of a point whose ARD diffusion tensor is not PSD (see
/// [`Objective::evaluate_repaired`]).
pub const REPAIR_ITERATIONS: usize = 3;
/// Relative move of the local sensitivity.
pub const SENSITIVITY_STEP: f64 = 0.1;

#[derive(Debug, thiserror::Error)]
pub enum FitError {
    #[error(
        "model '{0}' has no free parameters to fit (expected ft, rsc, ard-rsc, mrd, iard-rpr or pard-rpr)"
    )]
    Model(ModelKind),
    #[error("data: {0}")]
    Data(String),
    #[error(transparent)]
    Problem(#[from] ProblemError),
    #[error("no physically valid parameter set found ({0})")]
    NoValid(String),
    #[error("optimizer: {0}")]
    Optimizer(String),
}

/// How a parameter is mapped from the unit interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Scale {
    /// `v = 10^(lo + z (hi - lo))`.
    Log10 { lo: f64, hi: f64 },
    /// `v = s sinh(u)`, `u = asinh(min/s) + z (asinh(max/s) - asinh(min/s))`: log-uniform in
    /// `|v|` above `s`, linear through 0.
    SignedLog { s: f64, min: f64, max: f64 },
}

impl Scale {
    pub fn decode(&self, z: f64) -> f64 {
        match *self {
            Scale::Log10 { lo, hi } => 10f64.powf(lo + z * (hi - lo)),
            Scale::SignedLog { s, min, max } => {
                let (a, b) = ((min / s).asinh(), (max / s).asinh());
                s * (a + z * (b - a)).sinh()
            }
        }
    }

    /// The inverse of [`Scale::decode`] (not clamped; `v <= 0` maps to `-inf` for `Log10`).
    pub fn encode(&self, v: f64) -> f64 {
        match *self {
            Scale::Log10 { lo, hi } => (v.log10() - lo) / (hi - lo),
            Scale::SignedLog { s, min, max } => {
                let (a, b) = ((min / s).asinh(), (max / s).asinh());
                ((v / s).asinh() - a) / (b - a)
            }
        }
    }

    pub fn describe(&self) -> String {
        match *self {
            Scale::Log10 { lo, hi } => format!("log10-uniform on [1e{lo}, 1e{hi}]"),
            Scale::SignedLog { s, min, max } => {
                format!("signed log (s sinh(u), s = {s:e}) on [{min}, {max}]")
            }
        }
    }
}

/// One fitted parameter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParamDef {
    pub name: &'static str,
    pub scale: Scale,
}

const CI_SCALE: Scale = Scale::SignedLog {
    s: 1e-6,
    min: 0.0,
    max: 0.1,
};
const KAPPA_SCALE: Scale = Scale::Log10 { lo: -3.0, hi: 0.0 };
const B_SCALE: Scale = Scale::SignedLog {
    s: 1e-6,
    min: -0.1,
    max: 0.1,
};
/// MRD's `D2, D3` relative to `D1 = 1`: log-uniform from 1e-3, linear through 0, with
/// `1 >= D2 >= D3` required in [`Objective::evaluate`].
const D_SCALE: Scale = Scale::SignedLog {
    s: 1e-3,
    min: 0.0,
    max: 1.0,
};
/// iARD's `C_M` on Tseng's `[0, 1]` (`s sinh(u)` with `s = 1` is nearly linear there).
const CM_SCALE: Scale = Scale::SignedLog {
    s: 1.0,
    min: 0.0,
    max: 1.0,
};
/// pARD's `Omega` on Tseng's `[0.5, 1]`.
const OMEGA_SCALE: Scale = Scale::SignedLog {
    s: 1.0,
    min: 0.5,
    max: 1.0,
};
/// RPR's `alpha` on `[0, 0.99]` (`alpha -> 1` freezes the eigenvalues of A).
const ALPHA_SCALE: Scale = Scale::SignedLog {
    s: 1.0,
    min: 0.0,
    max: 0.99,
};
/// RPR's `beta` (s) on `[0, 1]`, log-uniform from 1e-3.
const BETA_SCALE: Scale = Scale::SignedLog {
    s: 1e-3,
    min: 0.0,
    max: 1.0,
};

/// The parameters fitted for a model, in order.
pub fn param_defs(kind: ModelKind) -> Result<Vec<ParamDef>, FitError> {
    let p = |name, scale| ParamDef { name, scale };
    Ok(match kind {
        ModelKind::FolgarTucker => vec![p("C_I", CI_SCALE)],
        ModelKind::Rsc => vec![p("C_I", CI_SCALE), p("kappa", KAPPA_SCALE)],
        ModelKind::ArdRsc => vec![
            p("kappa", KAPPA_SCALE),
            p("b1", CI_SCALE),
            p("b2", B_SCALE),
            p("b3", B_SCALE),
            p("b4", B_SCALE),
            p("b5", B_SCALE),
        ],
        // D1 = 1: only C_I D_n enters the model (Moldflow's normalisation).
        ModelKind::Mrd => vec![p("C_I", CI_SCALE), p("D2", D_SCALE), p("D3", D_SCALE)],
        ModelKind::IardRpr => vec![
            p("C_I", CI_SCALE),
            p("C_M", CM_SCALE),
            p("alpha", ALPHA_SCALE),
            p("beta", BETA_SCALE),
        ],
        ModelKind::PardRpr => vec![
            p("C_I", CI_SCALE),
            p("Omega", OMEGA_SCALE),
            p("alpha", ALPHA_SCALE),
            p("beta", BETA_SCALE),
        ],
        ModelKind::Jeffery => return Err(FitError::Model(kind)),
    })
}

/// The fitted parameter values of a spec, in [`param_defs`] order.
pub fn spec_values(spec: &ModelSpec) -> Vec<f64> {
    match spec.kind {
        ModelKind::FolgarTucker => vec![spec.ci],
        ModelKind::Rsc => vec![spec.ci, spec.kappa],
        ModelKind::ArdRsc => {
            let mut v = vec![spec.kappa];
            v.extend_from_slice(&spec.b);
            v
        }
        ModelKind::Mrd => vec![spec.ci, spec.d[1], spec.d[2]],
        ModelKind::IardRpr => vec![spec.ci, spec.cm, spec.alpha, spec.beta],
        ModelKind::PardRpr => vec![spec.ci, spec.omega, spec.alpha, spec.beta],
        ModelKind::Jeffery => vec![],
    }
}

/// A spec from parameter values in [`param_defs`] order.
pub fn spec_from_values(kind: ModelKind, aspect_ratio: f64, x: &[f64]) -> ModelSpec {
    let mut spec = ModelSpec::new(kind, aspect_ratio);
    match kind {
        ModelKind::FolgarTucker => spec.ci = x[0],
        ModelKind::Rsc => {
            spec.ci = x[0];
            spec.kappa = x[1];
        }
        ModelKind::ArdRsc => {
            spec.kappa = x[0];
            spec.b.copy_from_slice(&x[1..6]);
        }
        ModelKind::Mrd => {
            spec.ci = x[0];
            spec.d = [1.0, x[1], x[2]];
        }
        ModelKind::IardRpr => {
            spec.ci = x[0];
            spec.cm = x[1];
            spec.alpha = x[2];
            spec.beta = x[3];
        }
        ModelKind::PardRpr => {
            spec.ci = x[0];
            spec.omega = x[1];
            spec.alpha = x[2];
            spec.beta = x[3];
        }
        ModelKind::Jeffery => {}
    }
    spec
}

/// Which global + local optimizer pair a fit uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Optimizer {
    /// The paper's method (Sect. 2.3): a genetic algorithm, then Nelder-Mead.
    GaNm,
    /// A smaller genetic algorithm, then Levenberg-Marquardt on the residual vector
    /// ([`lm`]): the same or lower MSE6 with about a tenth of the evaluations (docs/fit.md).
    #[default]
    GaLm,
}

impl Optimizer {
    pub fn name(self) -> &'static str {
        match self {
            Optimizer::GaNm => "ga-nm",
            Optimizer::GaLm => "ga-lm",
        }
    }
}

impl fmt::Display for Optimizer {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Optimizer {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.to_ascii_lowercase().as_str() {
            "ga-nm" => Ok(Optimizer::GaNm),
            "ga-lm" => Ok(Optimizer::GaLm),
            _ => Err(format!("unknown optimizer '{s}' (expected ga-lm or ga-nm)")),
        }
    }
}

/// Optimizer effort.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Budget {
    Quick,
    #[default]
    Default,
    Thorough,
}

impl Budget {
    pub fn name(self) -> &'static str {
        match self {
            Budget::Quick => "quick",
            Budget::Default => "default",
            Budget::Thorough => "thorough",
        }
    }

    /// The budget of the nested models fitted first (one level lower: their one or two
    /// parameters converge with less).
    pub fn nested(self) -> Budget {
        match self {
            Budget::Quick | Budget::Default => Budget::Quick,
            Budget::Thorough => Budget::Default,
        }
    }

    /// The settings for a model with `dim` parameters.
    pub fn settings(self, dim: usize, optimizer: Optimizer) -> BudgetSettings {
        let d = dim;
        if optimizer == Optimizer::GaLm {
            return self.lm_settings(d);
        }
        self.nm_settings(d, optimizer)
    }

    /// The settings for `kind` with `dim` parameters. ga-lm's small GA relies on the
    /// nested seed lying in the optimum's basin, as RSC's does for ARD-RSC. MRD, iARD-RPR
    /// and pARD-RPR start from FT, which is a corner of their box (D = (1, 1, 1),
    /// C_M = alpha = beta = 0) and there a local minimum of the bounded problem (MRD on
    /// volfrac10: D3 10 % lower raises MSE6 by 5 %, while D3 = 0.37 with a higher C_I is
    /// 10 % lower). The small GA missed that basin (MRD stayed at FT, pARD-RPR ended 7 %
    /// above ga-nm's optimum), so these families get ga-nm's GA, then Levenberg-Marquardt.
    pub fn settings_for(self, kind: ModelKind, dim: usize, optimizer: Optimizer) -> BudgetSettings {
        let s = self.settings(dim, optimizer);
        let seed_in_basin = !matches!(
            kind,
            ModelKind::Mrd | ModelKind::IardRpr | ModelKind::PardRpr
        );
        if optimizer != Optimizer::GaLm || seed_in_basin {
            return s;
        }
        let nm = self.nm_settings(dim, Optimizer::GaNm);
        BudgetSettings {
            population: s.population.max(nm.population),
            generations: s.generations.max(nm.generations),
            ..s
        }
    }

    /// ga-nm's settings (with `optimizer` recorded).
    fn nm_settings(self, d: usize, optimizer: Optimizer) -> BudgetSettings {
        let lm = BudgetSettings {
            optimizer,
            lm_starts: 0,
            lm_max_iters: 0,
            realization_lm_iters: 0,
            ..self.lm_settings(d)
        };
        let nm = match self {
            Budget::Quick => BudgetSettings {
                population: 8 + 4 * d,
                generations: 5 + 2 * d,
                nm_starts: 1,
                nm_max_iters: 40 * d as u64,
                nm_restarts: 0,
                realization_nm_iters: 10 * d as u64,
                realization_ga: false,

                ..lm
            },
            Budget::Default => BudgetSettings {
                population: 12 + 6 * d,
                generations: 8 + 3 * d,
                nm_starts: 2,
                nm_max_iters: 35 * d as u64,
                nm_restarts: 2,
                realization_nm_iters: 15 * d as u64,
                realization_ga: false,

                ..lm
            },
            Budget::Thorough => BudgetSettings {
                population: 20 + 10 * d,
                generations: 20 + 5 * d,
                nm_starts: 4,
                nm_max_iters: 300 * d as u64,
                nm_restarts: 2,
                realization_nm_iters: 150 * d as u64,
                realization_ga: true,
                ..lm
            },
        };
        BudgetSettings { optimizer, ..nm }
    }

    /// `ga-lm`: the GA only has to land in the right basin (Levenberg-Marquardt converges
    /// from there in tens of iterations), so it is a third to a fifth the size.
    fn lm_settings(self, d: usize) -> BudgetSettings {
        let (population, generations, lm_starts, lm_max_iters, realization_lm_iters) = match self {
            Budget::Quick => (4 + 2 * d, 2 + d / 2, 1, 20, 4),
            Budget::Default => (6 + 2 * d, 3 + d / 2, 2, 40, 6),
            Budget::Thorough => (20 + 10 * d, 20 + 5 * d, 4, 200, 40),
        };
        BudgetSettings {
            optimizer: Optimizer::GaLm,
            population,
            generations,
            nm_starts: 0,
            nm_max_iters: 0,
            nm_restarts: 0,
            realization_nm_iters: 0,
            realization_ga: self == Budget::Thorough,
            lm_starts,
            lm_max_iters,
            realization_lm_iters,
        }
    }
}

impl fmt::Display for Budget {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Budget {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.to_ascii_lowercase().as_str() {
            "quick" => Ok(Budget::Quick),
            "default" => Ok(Budget::Default),
            "thorough" => Ok(Budget::Thorough),
            _ => Err(format!(
                "unknown budget '{s}' (expected quick, default or thorough)"
            )),
        }
    }
}

/// The optimizer settings of one model's fit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BudgetSettings {
    pub optimizer: Optimizer,
    pub population: usize,
    pub generations: usize,
    /// Nelder-Mead runs from the best distinct GA points (in parallel).
    pub nm_starts: usize,
    pub nm_max_iters: u64,
    /// Restarts of each Nelder-Mead run from its result with a smaller simplex.
    pub nm_restarts: usize,
    /// Nelder-Mead iterations of each per-realization fit.
    pub realization_nm_iters: u64,
    /// Whether each per-realization fit also runs a (half-size) GA first.
    pub realization_ga: bool,
    /// `ga-lm`: Levenberg-Marquardt runs from the best distinct GA points and the seeds.
    pub lm_starts: usize,
    /// `ga-lm`: iterations of each run (one Jacobian and one or two trial steps each).
    pub lm_max_iters: usize,
    /// `ga-lm`: iterations of each per-realization fit.
    pub realization_lm_iters: usize,
}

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

/// Clips negative eigenvalues and renormalises the trace.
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

/// Whether `c + tol I` is positive semi-definite, by its seven principal minors (all must
/// be non-negative: Sylvester's criterion for semi-definiteness).
pub fn psd_by_minors(c: &SymTensor, tol: f64) -> bool {
    // `a - (-tol)` is `a + tol` bit for bit.
    c.eigenvalues_at_least(-tol)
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
    /// residuals of Levenberg-Marquardt, [`lm`]).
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
            let iard = crate::model::IardRpr {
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

/// A point in the unit cube and its cost.
#[derive(Debug, Clone, PartialEq)]
pub struct Candidate {
    pub z: Vec<f64>,
    pub cost: f64,
}

fn sort_candidates(v: &mut [Candidate]) {
    v.sort_by(|a, b| a.cost.total_cmp(&b.cost));
}

fn evaluate_all(obj: &Objective<'_>, zs: Vec<Vec<f64>>) -> Vec<Candidate> {
    zs.into_par_iter()
        .map(|z| {
            let cost = obj.cost_z(&z);
            Candidate { z, cost }
        })
        .collect()
}

/// SBX crossover and polynomial mutation constants (Deb & Agrawal 1995).
const ETA_C: f64 = 15.0;
const ETA_M: f64 = 20.0;
const CROSSOVER_PROB: f64 = 0.9;
const TOURNAMENT: usize = 3;

fn tournament<'c>(pop: &'c [Candidate], rng: &mut ChaCha8Rng) -> &'c Candidate {
    let mut best = &pop[rng.gen_range(0..pop.len())];
    for _ in 1..TOURNAMENT {
        let c = &pop[rng.gen_range(0..pop.len())];
        if c.cost < best.cost {
            best = c;
        }
    }
    best
}

fn sbx(a: f64, b: f64, rng: &mut ChaCha8Rng) -> (f64, f64) {
    let u: f64 = rng.gen();
    let beta = if u <= 0.5 {
        (2.0 * u).powf(1.0 / (ETA_C + 1.0))
    } else {
        (1.0 / (2.0 * (1.0 - u))).powf(1.0 / (ETA_C + 1.0))
    };
    let c1 = 0.5 * ((1.0 + beta) * a + (1.0 - beta) * b);
    let c2 = 0.5 * ((1.0 - beta) * a + (1.0 + beta) * b);
    (c1.clamp(0.0, 1.0), c2.clamp(0.0, 1.0))
}

fn mutate(x: f64, rng: &mut ChaCha8Rng) -> f64 {
    let u: f64 = rng.gen();
    let delta = if u < 0.5 {
        (2.0 * u).powf(1.0 / (ETA_M + 1.0)) - 1.0
    } else {
        1.0 - (2.0 * (1.0 - u)).powf(1.0 / (ETA_M + 1.0))
    };
    (x + delta).clamp(0.0, 1.0)
}

/// The genetic algorithm. `seeds` (unit-cube points) join the initial population, the rest
/// is a Latin hypercube sample. Returns the final population, best first.
pub fn genetic_algorithm(
    obj: &Objective<'_>,
    seeds: &[Vec<f64>],
    population: usize,
    generations: usize,
    rng: &mut ChaCha8Rng,
) -> Vec<Candidate> {
    let d = obj.dim();
    let p = population.max(4);
    let mut init: Vec<Vec<f64>> = seeds
        .iter()
        .take(p)
        .map(|s| s.iter().map(|v| v.clamp(0.0, 1.0)).collect())
        .collect();
    let n_random = p - init.len();
    if n_random > 0 {
        // Latin hypercube: one point per stratum and dimension, strata shuffled.
        let mut strata: Vec<Vec<usize>> = (0..d).map(|_| (0..n_random).collect()).collect();
        for s in strata.iter_mut() {
            for i in (1..s.len()).rev() {
                let j = rng.gen_range(0..=i);
                s.swap(i, j);
            }
        }
        for k in 0..n_random {
            init.push(
                strata
                    .iter()
                    .map(|st| (st[k] as f64 + rng.gen::<f64>()) / n_random as f64)
                    .collect(),
            );
        }
    }
    let mut pop = evaluate_all(obj, init);
    sort_candidates(&mut pop);
    let elite = (p / 10).max(2).min(p);
    let pm = 1.0 / d as f64;
    for _ in 0..generations {
        let mut children: Vec<Vec<f64>> = Vec::with_capacity(p - elite);
        while children.len() < p - elite {
            let a = tournament(&pop, rng).z.clone();
            let b = tournament(&pop, rng).z.clone();
            let (mut c1, mut c2) = (a.clone(), b.clone());
            if rng.gen::<f64>() < CROSSOVER_PROB {
                for j in 0..d {
                    if rng.gen::<f64>() < 0.5 {
                        let (x, y) = sbx(a[j], b[j], rng);
                        c1[j] = x;
                        c2[j] = y;
                    }
                }
            }
            for c in [&mut c1, &mut c2] {
                for v in c.iter_mut() {
                    if rng.gen::<f64>() < pm {
                        *v = mutate(*v, rng);
                    }
                }
            }
            children.push(c1);
            if children.len() < p - elite {
                children.push(c2);
            }
        }
        let mut next: Vec<Candidate> = pop[..elite].to_vec();
        next.extend(evaluate_all(obj, children));
        sort_candidates(&mut next);
        pop = next;
    }
    pop
}

struct NmCost<'o, 'a> {
    obj: &'o Objective<'a>,
}

impl CostFunction for NmCost<'_, '_> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, z: &Self::Param) -> Result<f64, argmin::core::Error> {
        Ok(self.obj.cost_z(z))
    }
}

/// Nelder-Mead (argmin) in the unit cube from `start`, with an initial simplex of edge
/// `step` (pointing inwards at the bounds), then `restarts` restarts with a 4x smaller
/// simplex. Never returns a point worse than `start`.
pub fn nelder_mead(
    obj: &Objective<'_>,
    start: &Candidate,
    step: f64,
    max_iters: u64,
    restarts: usize,
) -> Result<Candidate, FitError> {
    let mut best = start.clone();
    let mut h = step;
    for _ in 0..=restarts {
        let d = best.z.len();
        let mut simplex = vec![best.z.clone()];
        for i in 0..d {
            let mut v = best.z.clone();
            v[i] = if v[i] + h <= 1.0 { v[i] + h } else { v[i] - h };
            simplex.push(v);
        }
        let tol = (best.cost.abs() * 1e-8).max(1e-18);
        let solver = NelderMead::new(simplex)
            .with_sd_tolerance(tol)
            .map_err(|e| FitError::Optimizer(e.to_string()))?;
        let res = Executor::new(NmCost { obj }, solver)
            .configure(|s| s.max_iters(max_iters))
            .run()
            .map_err(|e| FitError::Optimizer(e.to_string()))?;
        let state = res.state();
        if let Some(z) = state.get_best_param() {
            let c = state.get_best_cost();
            if c < best.cost {
                best = Candidate {
                    z: z.clone(),
                    cost: c,
                };
            }
        }
        h *= 0.25;
    }
    Ok(best)
}

fn distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<f64>()
        .sqrt()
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

/// The fit of one objective with `settings.optimizer`. `seeds` are physical parameter
/// vectors. The result is never worse (in the objective's cost) than the best seed.
pub fn optimize(
    obj: &Objective<'_>,
    seeds: &[Vec<f64>],
    settings: &BudgetSettings,
    seed: u64,
    progress: &dyn Progress,
) -> Result<Candidate, FitError> {
    match settings.optimizer {
        Optimizer::GaNm => optimize_ga_nm(obj, seeds, settings, seed, progress),
        Optimizer::GaLm => optimize_ga_lm(obj, seeds, settings, seed, progress),
    }
}

/// The GA of either optimizer, at the looser [`ga_integrator`]; the final population,
/// best first.
fn global_stage(
    obj: &Objective<'_>,
    zseeds: &[Vec<f64>],
    settings: &BudgetSettings,
    rng: &mut ChaCha8Rng,
    progress: &dyn Progress,
) -> Vec<Candidate> {
    progress.stage(
        "GA",
        (settings.population * (settings.generations + 1)) as u64,
    );
    let ga_setup = FitSetup {
        integrator: ga_integrator(&obj.setup.integrator),
        ..*obj.setup
    };
    let ga_obj = obj.with_setup(&ga_setup);
    genetic_algorithm(
        &ga_obj,
        zseeds,
        settings.population,
        settings.generations,
        rng,
    )
}

/// GA + Levenberg-Marquardt: LM runs (in parallel) from the best distinct GA points and
/// from every seed, so the result is never worse than a seed.
fn optimize_ga_lm(
    obj: &Objective<'_>,
    seeds: &[Vec<f64>],
    settings: &BudgetSettings,
    seed: u64,
    progress: &dyn Progress,
) -> Result<Candidate, FitError> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let zseeds: Vec<Vec<f64>> = seeds.iter().map(|x| obj.encode(x)).collect();
    let pop = global_stage(obj, &zseeds, settings, &mut rng, progress);
    let mut picked: Vec<Vec<f64>> = Vec::new();
    for c in &pop {
        if picked.len() >= settings.lm_starts.max(1) {
            break;
        }
        if c.cost < PENALTY && picked.iter().all(|z| distance(z, &c.z) > 0.05) {
            picked.push(c.z.clone());
        }
    }
    let mut starts: Vec<Vec<f64>> = picked.iter().map(|z| obj.decode(z)).collect();
    for x in seeds {
        if !starts.iter().any(|s| s == x) {
            starts.push(x.clone());
        }
    }
    let d = obj.dim() as u64;
    progress.stage(
        "Levenberg-Marquardt",
        starts.len() as u64 * settings.lm_max_iters as u64 * (d + 2),
    );
    let mut all: Vec<Candidate> = starts
        .par_iter()
        .filter_map(|x| lm::levenberg_marquardt(obj, x, settings.lm_max_iters))
        .map(|r| r.best)
        .collect();
    sort_candidates(&mut all);
    match all.into_iter().next() {
        Some(c) => Ok(c),
        None => {
            let reason = match pop.first() {
                Some(c) => match obj.resolve_z(&c.z).1 {
                    Outcome::Invalid { reason, .. } => reason,
                    Outcome::Valid { .. } => "unknown".into(),
                },
                None => "empty population".into(),
            };
            Err(FitError::NoValid(reason))
        }
    }
}

/// GA + Nelder-Mead on one objective (the paper's method). `seeds` are physical
/// parameter vectors. The result is never worse (in the objective's cost) than the best
/// seed.
fn optimize_ga_nm(
    obj: &Objective<'_>,
    seeds: &[Vec<f64>],
    settings: &BudgetSettings,
    seed: u64,
    progress: &dyn Progress,
) -> Result<Candidate, FitError> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let zseeds: Vec<Vec<f64>> = seeds.iter().map(|x| obj.encode(x)).collect();
    let d = obj.dim() as u64;
    let pop = global_stage(obj, &zseeds, settings, &mut rng, progress);
    // Nelder-Mead from the best distinct points, costs re-evaluated with the objective's
    // integrator.
    let mut picked: Vec<Vec<f64>> = Vec::new();
    for c in &pop {
        if picked.len() >= settings.nm_starts.max(1) {
            break;
        }
        if c.cost < PENALTY && picked.iter().all(|z| distance(z, &c.z) > 0.05) {
            picked.push(c.z.clone());
        }
    }
    // The seeds too, so that the result is never worse than them.
    for z in &zseeds {
        if z.iter().all(|v| (0.0..=1.0).contains(v)) && picked.iter().all(|p| p != z) {
            picked.push(z.clone());
        }
    }
    let mut starts = evaluate_all(obj, picked);
    starts.retain(|c| c.cost < PENALTY);
    sort_candidates(&mut starts);
    // Refine the GA's best distinct points; a seed that is not among them is kept as it is.
    let n_refine = settings.nm_starts.max(1).min(starts.len());
    let kept: Vec<Candidate> = starts.split_off(n_refine);
    if starts.is_empty() {
        let reason = match pop.first() {
            Some(c) => match obj.resolve_z(&c.z).1 {
                Outcome::Invalid { reason, .. } => reason,
                Outcome::Valid { .. } => "unknown".into(),
            },
            None => "empty population".into(),
        };
        return Err(FitError::NoValid(reason));
    }
    progress.stage(
        "Nelder-Mead",
        starts.len() as u64
            * (settings.nm_max_iters * 3 / 2 + d + 1)
            * (settings.nm_restarts as u64 + 1),
    );
    let refined = starts
        .par_iter()
        .map(|s| nelder_mead(obj, s, 0.05, settings.nm_max_iters, settings.nm_restarts))
        .collect::<Result<Vec<_>, _>>()?;
    let mut all: Vec<Candidate> = refined;
    all.extend(kept);
    sort_candidates(&mut all);
    all.into_iter()
        .next()
        .ok_or_else(|| FitError::NoValid("no candidate".into()))
}

/// The MSE6 of a moved parameter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Probe {
    /// Relative MSE6 rise `(MSE6' - MSE6) / MSE6`.
    Rise(f64),
    /// The moved point is not valid (a constraint is active at the optimum): what fails.
    Invalid(&'static str),
    /// The value is 0, so a relative move is no move.
    Zero,
}

impl Probe {
    pub fn rise(&self) -> Option<f64> {
        match self {
            Probe::Rise(r) => Some(*r),
            _ => None,
        }
    }
}

impl fmt::Display for Probe {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Probe::Rise(r) if r.abs() < 10.0 => write!(f, "{:+.2}%", 100.0 * r),
            Probe::Rise(r) => write!(f, "{:+.2e}%", 100.0 * r),
            Probe::Invalid(what) => f.write_str(what),
            Probe::Zero => f.write_str("n/a (0)"),
        }
    }
}

/// Local sensitivity of one parameter: MSE6 at `value * 0.9` and `value * 1.1`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sensitivity {
    pub minus: Probe,
    pub plus: Probe,
}

impl Sensitivity {
    /// The larger valid rise.
    pub fn max_rise(&self) -> Option<f64> {
        match (self.minus.rise(), self.plus.rise()) {
            (Some(a), Some(b)) => Some(a.max(b)),
            (a, b) => a.or(b),
        }
    }
    /// Whether the data determine the parameter at all (see [`UNDETERMINED_RISE`]); `None`
    /// when neither move is valid.
    pub fn determined(&self) -> Option<bool> {
        self.max_rise().map(|r| r >= UNDETERMINED_RISE)
    }

    /// A verdict for tables: `yes` (a 10 % move raises MSE6 by at least [`WEAK_RISE`]),
    /// `weak` (at least [`UNDETERMINED_RISE`]), `NO` (less: the data do not determine it),
    /// `n/a` (neither move is valid: both sides are constrained).
    pub fn verdict(&self) -> &'static str {
        match self.max_rise() {
            Some(r) if r >= WEAK_RISE => "yes",
            Some(r) if r >= UNDETERMINED_RISE => "weak",
            Some(_) => "NO (MSE6 flat)",
            None => "n/a",
        }
    }
}

/// The fitted value of one parameter with its diagnostics.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamReport {
    pub name: &'static str,
    pub value: f64,
    /// The value fitted to each realization alone (empty if not run).
    pub per_realization: Vec<f64>,
    pub sensitivity: Sensitivity,
}

impl ParamReport {
    pub fn spread(&self) -> Option<(f64, f64, f64)> {
        if self.per_realization.is_empty() {
            return None;
        }
        let n = self.per_realization.len() as f64;
        let lo = self
            .per_realization
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min);
        let hi = self
            .per_realization
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max);
        let mean = self.per_realization.iter().sum::<f64>() / n;
        let var = self
            .per_realization
            .iter()
            .map(|v| (v - mean) * (v - mean))
            .sum::<f64>()
            / (n - 1.0).max(1.0);
        Some((lo, hi, var.sqrt()))
    }
}

/// One model fitted to one target.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelFit {
    pub spec: ModelSpec,
    pub mse6: f64,
    pub per_component: [f64; 6],
    /// `A` of the fitted model at the data times.
    pub trajectory: Vec<SymTensor>,
    pub evaluations: u64,
    pub seconds: f64,
}

/// One realization fitted on its own.
#[derive(Debug, Clone, PartialEq)]
pub struct RealizationFit {
    pub path: PathBuf,
    pub spec: ModelSpec,
    pub mse6: f64,
    /// MSE6 of the ensemble's parameters on this realization.
    pub mse6_ensemble_params: f64,
}

/// Everything a fit produces.
#[derive(Debug, Clone, PartialEq)]
pub struct FitResult {
    pub kind: ModelKind,
    /// The fit of the requested model to the ensemble mean.
    pub best: ModelFit,
    /// The nested models fitted first (FT for RSC; FT and RSC for ARD-RSC).
    pub nested: Vec<ModelFit>,
    pub params: Vec<ParamReport>,
    pub realizations: Vec<RealizationFit>,
    pub settings: BudgetSettings,
    /// MSE6 of the fitted parameters re-evaluated with a tight reference integrator
    /// ([`reference_integrator`]), which shows the integrator error of the objective.
    pub reference_mse6: f64,
    /// Wall time of the per-realization fits.
    pub realization_seconds: f64,
    pub evaluations: u64,
    pub seconds: f64,
    /// The data times (not shifted) for plotting.
    pub times: Vec<f64>,
}

/// How to fit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FitOptions {
    pub kind: ModelKind,
    pub setup: FitSetup,
    pub budget: Budget,
    pub optimizer: Optimizer,
    pub seed: u64,
    /// Whether to fit each realization on its own too (needs at least 2).
    pub realizations: bool,
}

fn nested_chain(kind: ModelKind) -> Result<Vec<ModelKind>, FitError> {
    Ok(match kind {
        ModelKind::FolgarTucker => vec![ModelKind::FolgarTucker],
        ModelKind::Rsc => vec![ModelKind::FolgarTucker, ModelKind::Rsc],
        ModelKind::ArdRsc => vec![ModelKind::FolgarTucker, ModelKind::Rsc, ModelKind::ArdRsc],
        // MRD with D = (1, 1, 1) and iARD-RPR with C_M = alpha = beta = 0 are FT.
        ModelKind::Mrd => vec![ModelKind::FolgarTucker, ModelKind::Mrd],
        ModelKind::IardRpr => vec![ModelKind::FolgarTucker, ModelKind::IardRpr],
        // pARD-RPR contains no smaller model; FT's C_I is only a starting point.
        ModelKind::PardRpr => vec![ModelKind::FolgarTucker, ModelKind::PardRpr],
        ModelKind::Jeffery => return Err(FitError::Model(kind)),
    })
}

/// The nested model's optimum as a starting point of the next model.
fn embed(from: &ModelSpec, to: ModelKind) -> Vec<f64> {
    match (from.kind, to) {
        (ModelKind::FolgarTucker, ModelKind::Rsc) => vec![from.ci, 1.0],
        (ModelKind::Rsc, ModelKind::ArdRsc) => vec![from.kappa, from.ci, 0.0, 0.0, 0.0, 0.0],
        (ModelKind::FolgarTucker, ModelKind::ArdRsc) => vec![1.0, from.ci, 0.0, 0.0, 0.0, 0.0],
        (ModelKind::FolgarTucker, ModelKind::Mrd) => vec![from.ci, 1.0, 1.0],
        (ModelKind::FolgarTucker, ModelKind::IardRpr) => vec![from.ci, 0.0, 0.0, 0.0],
        // Not an embedding: pARD's C has trace 2 C_I for any Omega against FT's 3 C_I, so
        // C_I is scaled by 3/2 to keep the mean diffusivity.
        (ModelKind::FolgarTucker, ModelKind::PardRpr) => vec![1.5 * from.ci, 0.5, 0.0, 0.0],
        _ => spec_values(from),
    }
}

fn finish_fit(
    obj: &Objective<'_>,
    best: &Candidate,
    started: Instant,
) -> Result<ModelFit, FitError> {
    let (spec, outcome) = obj.resolve_z(&best.z);
    match outcome {
        Outcome::Valid {
            mse6,
            per_component,
        } => Ok(ModelFit {
            spec,
            mse6,
            per_component,
            trajectory: obj.trajectory(&spec)?,
            evaluations: obj.evaluations(),
            seconds: started.elapsed().as_secs_f64(),
        }),
        Outcome::Invalid { reason, .. } => Err(FitError::NoValid(reason)),
    }
}

/// Fits one model (and its nested models) to one target with the default optimizer.
pub fn fit_target(
    kind: ModelKind,
    setup: &FitSetup,
    target: &Target,
    budget: Budget,
    seed: u64,
    progress: &dyn Progress,
) -> Result<Vec<ModelFit>, FitError> {
    fit_target_with(
        kind,
        setup,
        target,
        budget,
        Optimizer::default(),
        seed,
        progress,
    )
}

/// Fits one model (and its nested models) to one target.
pub fn fit_target_with(
    kind: ModelKind,
    setup: &FitSetup,
    target: &Target,
    budget: Budget,
    optimizer: Optimizer,
    seed: u64,
    progress: &dyn Progress,
) -> Result<Vec<ModelFit>, FitError> {
    let mut fits: Vec<ModelFit> = Vec::new();
    for (stage, k) in nested_chain(kind)?.into_iter().enumerate() {
        let started = Instant::now();
        let obj = Objective::new(k, setup, target, progress)?;
        let seeds: Vec<Vec<f64>> = fits
            .last()
            .map(|f| vec![embed(&f.spec, k)])
            .unwrap_or_default();
        let stage_budget = if k == kind { budget } else { budget.nested() };
        let settings = stage_budget.settings_for(k, obj.dim(), optimizer);
        let best = optimize(
            &obj,
            &seeds,
            &settings,
            seed.wrapping_add(1000 * stage as u64),
            progress,
        )?;
        fits.push(finish_fit(&obj, &best, started)?);
    }
    Ok(fits)
}

fn sensitivity(obj: &Objective<'_>, x: &[f64], mse6: f64) -> Vec<Sensitivity> {
    (0..x.len())
        .into_par_iter()
        .map(|i| {
            let at = |f: f64| -> Probe {
                if x[i] == 0.0 {
                    return Probe::Zero;
                }
                let mut y = x.to_vec();
                y[i] *= f;
                match obj.evaluate(&obj.spec(&y)) {
                    Outcome::Valid { mse6: m, .. } => {
                        Probe::Rise((m - mse6) / mse6.max(f64::MIN_POSITIVE))
                    }
                    Outcome::Invalid { what, .. } => Probe::Invalid(what.label()),
                }
            };
            Sensitivity {
                minus: at(1.0 - SENSITIVITY_STEP),
                plus: at(1.0 + SENSITIVITY_STEP),
            }
        })
        .collect()
}

/// The full fit: the model (with its nested models) on the ensemble mean, every
/// realization on its own, and the local sensitivity.
pub fn fit_ensemble(
    ensemble: &Ensemble,
    opts: &FitOptions,
    progress: &dyn Progress,
) -> Result<FitResult, FitError> {
    let started = Instant::now();
    let mean = Target::from_series(&ensemble.mean_series())?;
    let fits = fit_target_with(
        opts.kind,
        &opts.setup,
        &mean,
        opts.budget,
        opts.optimizer,
        opts.seed,
        progress,
    )?;
    let mut evaluations: u64 = fits.iter().map(|f| f.evaluations).sum();
    let Some((best, nested)) = fits.split_last() else {
        return Err(FitError::NoValid("no model fitted".into()));
    };
    let settings = budget_settings(opts)?;
    let obj = Objective::new(opts.kind, &opts.setup, &mean, progress)?;
    let x = spec_values(&best.spec);
    progress.stage("sensitivity", 2 * x.len() as u64);
    let sens = sensitivity(&obj, &x, best.mse6);
    evaluations += obj.evaluations();

    let ref_setup = FitSetup {
        integrator: reference_integrator(),
        ..opts.setup
    };
    let reference_mse6 = Objective::new(opts.kind, &ref_setup, &mean, progress)?
        .mse6_unconstrained(&best.spec)
        .unwrap_or(f64::NAN);

    // Per-realization fits, from the ensemble optimum.
    let realizations_started = Instant::now();
    let mut realizations = Vec::new();
    if opts.realizations && ensemble.members.len() >= 2 {
        let targets = ensemble
            .members
            .iter()
            .map(Target::from_series)
            .collect::<Result<Vec<_>, _>>()?;
        let z_best = obj.encode(&x);
        let planned = match settings.optimizer {
            Optimizer::GaNm => settings.realization_nm_iters * 2,
            Optimizer::GaLm => settings.realization_lm_iters as u64 * (obj.dim() as u64 + 2),
        };
        progress.stage("realizations", targets.len() as u64 * planned);
        let results = targets
            .par_iter()
            .enumerate()
            .map(|(i, t)| -> Result<(RealizationFit, u64), FitError> {
                let o = Objective::new(opts.kind, &opts.setup, t, progress)?;
                let start_cost = o.cost_z(&z_best);
                let mut start = Candidate {
                    z: z_best.clone(),
                    cost: start_cost,
                };
                if settings.realization_ga {
                    let mut rng =
                        ChaCha8Rng::seed_from_u64(opts.seed.wrapping_add(7919 * (i as u64 + 1)));
                    let pop = genetic_algorithm(
                        &o,
                        std::slice::from_ref(&z_best),
                        settings.population / 2,
                        settings.generations / 2,
                        &mut rng,
                    );
                    if let Some(c) = pop.first() {
                        if c.cost < start.cost {
                            start = c.clone();
                        }
                    }
                }
                let r = match settings.optimizer {
                    Optimizer::GaNm => {
                        nelder_mead(&o, &start, 0.02, settings.realization_nm_iters, 0)?
                    }
                    Optimizer::GaLm => {
                        let x0 = o.decode(&start.z);
                        match lm::levenberg_marquardt(&o, &x0, settings.realization_lm_iters) {
                            Some(r) if r.best.cost < start.cost => r.best,
                            _ => start.clone(),
                        }
                    }
                };
                let spec = o.resolve_z(&r.z).0;
                Ok((
                    RealizationFit {
                        path: t.label.clone().into(),
                        spec,
                        mse6: r.cost,
                        mse6_ensemble_params: start_cost,
                    },
                    o.evaluations(),
                ))
            })
            .collect::<Result<Vec<_>, _>>()?;
        for (r, n) in results {
            evaluations += n;
            realizations.push(r);
        }
    }
    let realization_seconds = realizations_started.elapsed().as_secs_f64();
    let params = obj
        .defs
        .iter()
        .enumerate()
        .map(|(i, d)| ParamReport {
            name: d.name,
            value: x[i],
            per_realization: realizations
                .iter()
                .map(|r| spec_values(&r.spec)[i])
                .collect(),
            sensitivity: sens[i],
        })
        .collect();
    Ok(FitResult {
        kind: opts.kind,
        best: best.clone(),
        nested: nested.to_vec(),
        params,
        realizations,
        settings,
        reference_mse6,
        realization_seconds,
        evaluations,
        seconds: started.elapsed().as_secs_f64(),
        times: ensemble.times.clone(),
    })
}

/// The budget settings of the requested model.
pub fn budget_settings(opts: &FitOptions) -> Result<BudgetSettings, FitError> {
    Ok(opts
        .budget
        .settings_for(opts.kind, param_defs(opts.kind)?.len(), opts.optimizer))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scales_round_trip_and_reach_zero() {
        for s in [CI_SCALE, KAPPA_SCALE, B_SCALE] {
            for z in [0.0, 0.1, 0.5, 0.77, 1.0] {
                let v = s.decode(z);
                assert!((s.encode(v) - z).abs() < 1e-12, "{s:?} {z}");
            }
        }
        assert_eq!(CI_SCALE.decode(0.0), 0.0);
        assert!((CI_SCALE.decode(1.0) - 0.1).abs() < 1e-15);
        assert!(B_SCALE.decode(0.5).abs() < 1e-20);
        assert!((B_SCALE.decode(0.0) + 0.1).abs() < 1e-15);
        assert!((KAPPA_SCALE.decode(1.0) - 1.0).abs() < 1e-15);
        assert!("Thorough".parse::<Budget>().unwrap() == Budget::Thorough);
        assert!("slow".parse::<Budget>().is_err());
    }

    #[test]
    fn embedding_rsc_in_ard_rsc_is_exact() {
        let rsc = ModelSpec {
            ci: 0.01,
            kappa: 0.3,
            ..ModelSpec::new(ModelKind::Rsc, 5.0)
        };
        let x = embed(&rsc, ModelKind::ArdRsc);
        let ard = spec_from_values(ModelKind::ArdRsc, 5.0, &x);
        assert_eq!(ard.kappa, 0.3);
        assert_eq!(ard.b, [0.01, 0.0, 0.0, 0.0, 0.0]);
        let z: Vec<f64> = param_defs(ModelKind::ArdRsc)
            .unwrap()
            .iter()
            .zip(&x)
            .map(|(d, &v)| d.scale.encode(v))
            .collect();
        assert!(z.iter().all(|v| (0.0..=1.0).contains(v)), "{z:?}");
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
    fn targets_start_at_zero_with_a_physical_a0() {
        let s = MicroSeries {
            path: PathBuf::from("late.csv"),
            sha256: String::new(),
            layout: crate::micro::Layout::Sym6,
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
        assert!(crate::simulation::check_orientation_tensor(&t.a0).is_ok());
        assert!((t.a0.0[0] - 1.0).abs() < 1e-12);
    }
}
