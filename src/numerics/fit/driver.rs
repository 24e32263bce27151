//! The driver of a fit: one objective optimized with either optimizer pair
//! ([`optimize`]), the nested models fitted first and seeding the next ([`fit_target_with`]),
//! and the full fit of an ensemble with per-realization fits and the local sensitivity
//! ([`fit_ensemble`]).

use crate::numerics::fit::budget::{Budget, BudgetSettings, Optimizer};
use crate::numerics::fit::objective::{
    ga_integrator, reference_integrator, FitSetup, Objective, Outcome, Progress, Target, PENALTY,
};
use crate::numerics::fit::result::{
    FitResult, ModelFit, ParamReport, Probe, RealizationFit, Sensitivity, SENSITIVITY_STEP,
};
use crate::numerics::fit::space::{param_defs, spec_values};
use crate::numerics::fit::stage::Candidate;
use crate::numerics::fit::stage::{Stage, Start};
use crate::numerics::fit::FitError;
use crate::numerics::micro::Ensemble;
use crate::numerics::model::{ModelKind, ModelSpec};
use rayon::prelude::*;
use std::time::Instant;

fn distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<f64>()
        .sqrt()
}

/// The fit of one objective with `settings.optimizer`: the global stage (the GA, at the
/// looser [`ga_integrator`], from the seeds), then the local stage from the best distinct
/// GA points and the seeds. `seeds` are physical parameter vectors. The result is never
/// worse (in the objective's cost) than the best seed.
pub fn optimize(
    obj: &Objective<'_>,
    seeds: &[Vec<f64>],
    settings: &BudgetSettings,
    seed: u64,
    progress: &dyn Progress,
) -> Result<Candidate, FitError> {
    let seeds: Vec<Start> = seeds.iter().map(|x| Start::physical(x.clone())).collect();
    let ga_setup = FitSetup {
        integrator: ga_integrator(&obj.setup.integrator),
        ..*obj.setup
    };
    let ga_obj = obj.with_setup(&ga_setup);
    let pop = run_stage(&settings.global_stage(seed), &ga_obj, &seeds, progress)?;
    // The GA's best distinct points (their costs are the looser integrator's, so the
    // local stage re-evaluates them), then the seeds.
    let mut picked: Vec<&[f64]> = Vec::new();
    for c in &pop {
        if picked.len() >= settings.local_starts() {
            break;
        }
        if c.cost < PENALTY && picked.iter().all(|z| distance(z, &c.z) > 0.05) {
            picked.push(&c.z);
        }
    }
    let starts: Vec<Start> = picked
        .into_iter()
        .map(|z| Start::cube(z.to_vec()))
        .chain(seeds)
        .collect();
    let found = run_stage(settings.local_stage().as_ref(), obj, &starts, progress)?;
    found.into_iter().next().ok_or_else(|| {
        FitError::NoValid(match pop.first() {
            Some(c) => match obj.resolve_z(&c.z).1 {
                Outcome::Invalid { reason, .. } => reason,
                Outcome::Valid { .. } => "unknown".into(),
            },
            None => "empty population".into(),
        })
    })
}

/// Announces `stage` to `progress` and runs it.
fn run_stage(
    stage: &dyn Stage,
    obj: &Objective<'_>,
    starts: &[Start],
    progress: &dyn Progress,
) -> Result<Vec<Candidate>, FitError> {
    progress.stage(stage.name(), stage.planned(obj.dim(), starts.len()));
    stage.run(obj, starts)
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
        let (fits, n) = fit_realizations(ensemble, opts, &settings, &obj, &x, progress)?;
        evaluations += n;
        realizations = fits;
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

/// Every realization fitted on its own (in parallel), started from the ensemble optimum
/// `x`: the spread of the parameters over the realizations. Also the evaluations used.
fn fit_realizations(
    ensemble: &Ensemble,
    opts: &FitOptions,
    settings: &BudgetSettings,
    obj: &Objective<'_>,
    x: &[f64],
    progress: &dyn Progress,
) -> Result<(Vec<RealizationFit>, u64), FitError> {
    let targets = ensemble
        .members
        .iter()
        .map(Target::from_series)
        .collect::<Result<Vec<_>, _>>()?;
    let z_best = obj.encode(x);
    let d = obj.dim();
    // (The seed does not change the plan.)
    let planned: u64 = settings
        .realization_stages(0)
        .iter()
        .map(|s| s.planned(d, 1))
        .sum();
    progress.stage("realizations", targets.len() as u64 * planned);
    let results = targets
        .par_iter()
        .enumerate()
        .map(|(i, t)| fit_realization(opts, settings, t, i, &z_best, progress))
        .collect::<Result<Vec<_>, _>>()?;
    let evaluations = results.iter().map(|(_, n)| n).sum();
    Ok((results.into_iter().map(|(r, _)| r).collect(), evaluations))
}

/// Realization `index` fitted from the ensemble optimum `z_best` (unit-cube coordinates):
/// a half-size GA when the budget asks for one, then the local optimizer; never worse
/// than the start.
fn fit_realization(
    opts: &FitOptions,
    settings: &BudgetSettings,
    target: &Target,
    index: usize,
    z_best: &[f64],
    progress: &dyn Progress,
) -> Result<(RealizationFit, u64), FitError> {
    let o = Objective::new(opts.kind, &opts.setup, target, progress)?;
    let start_cost = o.cost_z(z_best);
    let mut start = Candidate {
        z: z_best.to_vec(),
        cost: start_cost,
    };
    let seed = opts.seed.wrapping_add(7919 * (index as u64 + 1));
    for stage in settings.realization_stages(seed) {
        if let Some(c) = stage
            .run(&o, &[Start::candidate(&start)])?
            .into_iter()
            .next()
        {
            if c.cost < start.cost {
                start = c;
            }
        }
    }
    let spec = o.resolve_z(&start.z).0;
    Ok((
        RealizationFit {
            path: target.label.clone().into(),
            spec,
            mse6: start.cost,
            mse6_ensemble_params: start_cost,
        },
        o.evaluations(),
    ))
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
    use crate::numerics::fit::space::spec_from_values;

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
}
