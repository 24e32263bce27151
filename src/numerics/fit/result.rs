//! What a fit produces ([`FitResult`]): the fitted models, each parameter's value with its
//! spread over realizations and its local sensitivity ([`ParamReport`], [`Sensitivity`]).

use crate::numerics::fit::budget::BudgetSettings;
use crate::numerics::model::{ModelKind, ModelSpec};
use crate::numerics::tensor::SymTensor;
use std::fmt;
use std::path::PathBuf;

pub const UNDETERMINED_RISE: f64 = 1e-3;
/// Relative MSE6 rise under which a parameter is only "weakly determined".
pub const WEAK_RISE: f64 = 1e-2;
/// Relative move of the local sensitivity.
pub const SENSITIVITY_STEP: f64 = 0.1;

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
    /// ([`crate::numerics::fit::reference_integrator`]), which shows the integrator error of the objective.
    pub reference_mse6: f64,
    /// Wall time of the per-realization fits.
    pub realization_seconds: f64,
    pub evaluations: u64,
    pub seconds: f64,
    /// The data times (not shifted) for plotting.
    pub times: Vec<f64>,
}
