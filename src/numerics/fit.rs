//! Fitting orientation models to microscale data (paper Sect. 2.3), faster and with more
//! diagnostics than the paper's Matlab procedure.
//!
//! The submodules follow the steps of a fit: [`space`] (what is fitted, and how),
//! [`objective`] (what is minimized), [`ga`], [`nm`] and [`lm`] (the optimizers, each a
//! [`Stage`] of the one interface in [`stage`]), [`budget`] (how hard they try), [`driver`] (nested models, realizations, sensitivity),
//! [`result`] and [`record`] (what a fit produces and writes). Their public items are
//! re-exported here, so `fit::X` names every one of them.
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
//! The optimizers work in the unit cube; each parameter has a [`Scale`] ([`space`]):
//! * `kappa`: log10-uniform on `[1e-3, 1]`;
//! * `C_I` and `b1`: "signed log" `v = s sinh(u)` with `s = 1e-6`, `u` uniform, which is
//!   log-uniform from `1e-6` to the bound (`0.1`) and linear through 0, so `0` itself is
//!   reachable;
//! * `b2..b5`: the same signed log on `[-0.1, 0.1]`. They may be negative: only `C`'s
//!   positive semi-definiteness along the trajectory is required (`b1 >= 0` because at
//!   `A0 = e1 e1` in simple shear `C`'s smallest eigenvalue is `b1`).
//!
//! # Optimizer
//! A real-coded genetic algorithm ([`ga`]: tournament selection, SBX crossover, polynomial
//! mutation, elitism; Deb & Agrawal 1995), the population evaluated in parallel with rayon,
//! then Nelder-Mead refinement ([`nm`], argmin) from the best distinct GA points, or
//! Levenberg-Marquardt ([`lm`]) with the default `ga-lm`. All random draws come from one
//! ChaCha8 stream per stage seeded from `--seed`, drawn on one thread, so a fit is
//! deterministic for a given seed, whatever the number of threads.
//!
//! Nested models are fitted first and seed the larger model's search ([`driver`]): RSC
//! starts from FT's optimum (`kappa = 1`) and ARD-RSC from RSC's (`b = (C_I, 0, 0, 0, 0)`,
//! which is RSC exactly). Elitism and Nelder-Mead never lose the seed, so a fitted ARD-RSC
//! is never worse than the fitted RSC, nor RSC than FT.
//!
//! # Beyond the paper
//! * every realization is also fitted on its own (Nelder-Mead from the ensemble optimum,
//!   plus a short GA in the `thorough` budget), and each parameter's spread over
//!   realizations is reported;
//! * local sensitivity: the relative rise of MSE6 when one parameter moves by -10 % and
//!   +10 % with the others fixed. A parameter whose rise is below [`UNDETERMINED_RISE`] on
//!   both sides is flagged as not determined by the data.

use crate::numerics::model::ModelKind;
use crate::numerics::simulation::ProblemError;

pub mod budget;
pub mod driver;
pub mod ga;
pub mod lm;
pub mod nm;
pub mod objective;
pub mod record;
pub mod result;
pub mod space;
pub mod stage;

pub use budget::{Budget, BudgetSettings, Optimizer};
pub use driver::{
    budget_settings, fit_ensemble, fit_target, fit_target_with, optimize, FitOptions,
};
pub use ga::{genetic_algorithm, GeneticAlgorithm};
pub use lm::LevenbergMarquardt;
pub use nm::{nelder_mead, NelderMead};
pub use objective::{
    default_integrator, ga_integrator, mse6_of, reference_integrator, FitSetup, NoProgress,
    Objective, Outcome, Progress, Target, Violation, C_PSD_TOL, PENALTY, REPAIR_ITERATIONS,
};
pub use record::FitRecord;
pub use result::{
    FitResult, ModelFit, ParamReport, Probe, RealizationFit, Sensitivity, SENSITIVITY_STEP,
    UNDETERMINED_RISE, WEAK_RISE,
};
pub use space::{param_defs, spec_from_values, spec_values, ParamDef, Scale};
pub use stage::{Candidate, Point, Stage, Start};

/// Why a fit failed.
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
