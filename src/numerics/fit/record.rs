//! What a fit records about itself in a params.toml (`[fit]`, [`FitResult::record`]). The
//! params.toml of a fit is [`crate::numerics::params::Params::from_fit`]: a library user of
//! [`crate::numerics::fit::fit_ensemble`] gets the same file `foamfit fit` writes.
//!
//! The optimizer descriptions are made from the constants of the code they describe
//! ([`global_description`], [`local_description`]), so they cannot drift from it.
//!
//! Field order: [`FitRecord::mse6`] first, the rest alphabetical, as the untyped table
//! that came before wrote them (a `toml::Table` sorts its keys), so params.toml files are
//! byte-identical to the earlier ones.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::numerics::fit::ga::{ETA_C, ETA_M, TOURNAMENT};
use crate::numerics::fit::{param_defs, spec_values, FitOptions, FitResult, Optimizer, Probe};
use crate::numerics::integrate::Scheme;
use crate::numerics::micro::Ensemble;
use crate::numerics::model::ModelKind;

/// The objective, as recorded (paper Sect. 2.3; [`crate::numerics::fit::mse6_of`]).
pub const OBJECTIVE: &str = "MSE6: mean over the data times and the components A11, A12, \
A13, A22, A23, A33 of the squared error, unweighted";

/// The constraints of the search space, as the objective checks them
/// ([`crate::numerics::fit::Objective::evaluate`]).
pub const CONSTRAINTS: &str = "C_I >= 0, 0 < kappa <= 1, ARD-RSC: C positive semi-definite \
at every data time; MRD: D1 = 1 >= D2 >= D3 >= 0; iARD: 0 <= C_M <= 1; pARD: 0.5 <= Omega \
<= 1; RPR: 0 <= alpha < 1, beta >= 0";

/// The argmin release whose Nelder-Mead the `ga-nm` local stage runs (Cargo.toml's
/// `argmin` requirement; a unit test checks the two agree).
pub const ARGMIN_VERSION: &str = "0.10";

/// The global stage: the genetic algorithm with its constants ([`crate::numerics::fit::genetic_algorithm`]).
pub fn global_description() -> String {
    format!(
        "genetic algorithm (tournament {TOURNAMENT}, SBX eta {ETA_C}, polynomial mutation \
         eta {ETA_M}, elitism), rayon-parallel population"
    )
}

/// The local stage of `optimizer` ([`crate::numerics::fit::nelder_mead`], [`crate::numerics::fit::lm`]).
pub fn local_description(optimizer: Optimizer) -> String {
    match optimizer {
        Optimizer::GaNm => {
            format!("Nelder-Mead (argmin {ARGMIN_VERSION}) in the unit-cube coordinates")
        }
        Optimizer::GaLm => "Levenberg-Marquardt on the 6 x N residuals, forward-difference \
                            Jacobian (parallel), in scaled physical coordinates"
            .to_string(),
    }
}

/// The `[fit]` table of a params.toml: how the parameters were obtained.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FitRecord {
    /// Unweighted mean squared error over the six independent components and all data
    /// times.
    pub mse6: f64,
    /// The aspect ratio the models used (after the equivalent-ellipsoid mapping).
    pub aspect_ratio_effective: f64,
    /// `quick`, `default` or `thorough`.
    pub budget: String,
    /// The data files fitted.
    pub data: Vec<DataRecord>,
    /// Objective evaluations of the whole fit.
    pub evaluations: u64,
    pub foamfit_version: String,
    pub model: ModelKind,
    /// MSE6 per component (A11, A12, A13, A22, A23, A33).
    pub mse6_components: [f64; 6],
    /// MSE6 of the fitted parameters re-solved with the tight reference integrator.
    pub mse6_reference_solve: f64,
    /// The nested models fitted first, by model name.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub nested: BTreeMap<String, NestedRecord>,
    pub objective: String,
    pub optimizer: OptimizerRecord,
    /// Per fitted parameter, by name.
    pub parameters: BTreeMap<String, ParameterRecord>,
    /// MSE6 of each realization's own fit (empty when not run).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub realization_mse6: Vec<f64>,
    pub seed: u64,
    /// The first data time (the model starts there from the data's A).
    pub t0: f64,
    /// Wall time of the fit, s (rounded to ms).
    pub wall_time_s: f64,
}

/// One data file of a fit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DataRecord {
    pub path: String,
    pub rows: usize,
    pub sha256: String,
    pub t_end: f64,
    pub t_start: f64,
}

/// A nested model of a fit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NestedRecord {
    pub mse6: f64,
    /// Its fitted values ([`crate::numerics::fit::spec_values`] order).
    pub values: Vec<f64>,
}

/// The optimizer's settings. The `nm_*` entries are written for `ga-nm`, the `lm_*` ones
/// for `ga-lm`; `rtol`/`atol` for dopri5, `dt`/`project` for the fixed-step schemes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OptimizerRecord {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub atol: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dt: Option<f64>,
    pub generations: usize,
    /// [`global_description`].
    pub global: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lm_max_iters: Option<usize>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lm_starts: Option<usize>,
    /// [`local_description`].
    pub local: String,
    pub name: Optimizer,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub nm_max_iters: Option<u64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub nm_restarts: Option<usize>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub nm_starts: Option<usize>,
    pub population: usize,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub project: Option<bool>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub realization_lm_iters: Option<usize>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub realization_nm_iters: Option<u64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rtol: Option<f64>,
    pub scheme: Scheme,
    /// Each fitted parameter's scale ([`crate::numerics::fit::Scale::describe`]) and `constraints`
    /// ([`CONSTRAINTS`]).
    pub search_space: BTreeMap<String, String>,
}

/// One fitted parameter: value, spread over the realizations, local sensitivity.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ParameterRecord {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub determined: Option<bool>,
    pub mse6_rise_minus10: ProbeRecord,
    pub mse6_rise_plus10: ProbeRecord,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub per_realization: Vec<f64>,
    pub value: f64,
    /// `yes`, `weak` or `no` ([`crate::numerics::fit::Sensitivity::verdict`]).
    pub verdict: String,
}

/// A sensitivity probe ([`Probe`]): the relative MSE6 rise, or why there is none.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum ProbeRecord {
    Rise(f64),
    Note(String),
}

impl From<Probe> for ProbeRecord {
    fn from(p: Probe) -> Self {
        match p {
            Probe::Rise(r) => ProbeRecord::Rise(r),
            other => ProbeRecord::Note(other.to_string()),
        }
    }
}

impl FitResult {
    /// The `[fit]` record of this result, fitted to `ens` with `opts`.
    pub fn record(&self, ens: &Ensemble, opts: &FitOptions) -> FitRecord {
        let st = &self.settings;
        let integ = &opts.setup.integrator;
        let (ga_nm, ga_lm) = (
            st.optimizer == Optimizer::GaNm,
            st.optimizer == Optimizer::GaLm,
        );
        let dopri = integ.scheme == Scheme::Dopri5;
        let mut search_space: BTreeMap<String, String> = param_defs(self.kind)
            .map(|defs| {
                defs.into_iter()
                    .map(|d| (d.name.to_string(), d.scale.describe()))
                    .collect()
            })
            .unwrap_or_default();
        search_space.insert("constraints".into(), CONSTRAINTS.into());
        let optimizer = OptimizerRecord {
            atol: dopri.then_some(integ.atol),
            dt: (!dopri).then_some(integ.dt),
            generations: st.generations,
            global: global_description(),
            lm_max_iters: ga_lm.then_some(st.lm_max_iters),
            lm_starts: ga_lm.then_some(st.lm_starts),
            local: local_description(st.optimizer),
            name: st.optimizer,
            nm_max_iters: ga_nm.then_some(st.nm_max_iters),
            nm_restarts: ga_nm.then_some(st.nm_restarts),
            nm_starts: ga_nm.then_some(st.nm_starts),
            population: st.population,
            project: (!dopri).then_some(integ.project),
            realization_lm_iters: ga_lm.then_some(st.realization_lm_iters),
            realization_nm_iters: ga_nm.then_some(st.realization_nm_iters),
            rtol: dopri.then_some(integ.rtol),
            scheme: integ.scheme,
            search_space,
        };
        let data = ens
            .members
            .iter()
            .map(|m| DataRecord {
                path: m.path.display().to_string(),
                rows: m.times.len(),
                sha256: m.sha256.clone(),
                t_end: m.t_end(),
                t_start: m.t_start(),
            })
            .collect();
        let parameters = self
            .params
            .iter()
            .map(|p| {
                let rec = ParameterRecord {
                    determined: p.sensitivity.determined(),
                    mse6_rise_minus10: p.sensitivity.minus.into(),
                    mse6_rise_plus10: p.sensitivity.plus.into(),
                    per_realization: p.per_realization.clone(),
                    value: p.value,
                    verdict: p.sensitivity.verdict().to_string(),
                };
                (p.name.to_string(), rec)
            })
            .collect();
        let nested = self
            .nested
            .iter()
            .map(|f| {
                let rec = NestedRecord {
                    mse6: f.mse6,
                    values: spec_values(&f.spec),
                };
                (f.spec.kind.name().to_string(), rec)
            })
            .collect();
        FitRecord {
            mse6: self.best.mse6,
            aspect_ratio_effective: opts.setup.aspect_ratio,
            budget: opts.budget.name().to_string(),
            data,
            evaluations: self.evaluations,
            foamfit_version: env!("CARGO_PKG_VERSION").to_string(),
            model: self.kind,
            mse6_components: self.best.per_component,
            mse6_reference_solve: self.reference_mse6,
            nested,
            objective: OBJECTIVE.to_string(),
            optimizer,
            parameters,
            realization_mse6: self.realizations.iter().map(|r| r.mse6).collect(),
            seed: opts.seed,
            t0: ens.times.first().copied().unwrap_or(0.0),
            wall_time_s: (self.seconds * 1000.0).round() / 1000.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numerics::params::Params;

    #[test]
    fn argmin_version_is_cargo_tomls() {
        let manifest = include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/Cargo.toml"));
        let line = manifest
            .lines()
            .find(|l| l.starts_with("argmin ="))
            .expect("Cargo.toml has an argmin dependency");
        assert!(
            line.contains(&format!("\"{ARGMIN_VERSION}\"")),
            "{line} vs {ARGMIN_VERSION}"
        );
    }

    #[test]
    fn descriptions_name_the_constants() {
        // The GA's constants as the fit uses them (and as records before the typed
        // record said them).
        assert_eq!(
            global_description(),
            "genetic algorithm (tournament 3, SBX eta 15, polynomial mutation eta 20, \
             elitism), rayon-parallel population"
        );
        assert!(local_description(Optimizer::GaNm).contains("argmin 0.10"));
        assert!(local_description(Optimizer::GaLm).starts_with("Levenberg-Marquardt"));
    }

    /// params.toml files the untyped record wrote (tests/data/fit/README.md) read as typed
    /// records and written back byte for byte.
    #[test]
    fn records_of_foamfit_fit_round_trip_byte_for_byte() {
        let files = [
            include_str!(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/tests/data/fit/ft-ga-lm.toml"
            )),
            include_str!(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/tests/data/fit/rsc-ga-nm-rk4.toml"
            )),
            include_str!(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/tests/data/fit/ard-rsc-ga-nm.toml"
            )),
        ];
        for text in files {
            let p = Params::parse(text, std::path::Path::new("fixture.toml")).unwrap();
            let fit = p.fit.as_ref().unwrap();
            assert_eq!(fit.optimizer.global, global_description());
            assert_eq!(fit.optimizer.local, local_description(fit.optimizer.name));
            assert_eq!(fit.objective, OBJECTIVE);
            assert_eq!(fit.optimizer.search_space["constraints"], CONSTRAINTS);
            let body = text.split_once('\n').unwrap().1;
            assert_eq!(toml::to_string(&p).unwrap(), body);
        }
    }

    #[test]
    fn probe_record_is_a_number_or_a_note() {
        let t: toml::Table = toml::from_str("a = 0.5\nb = \"n/a (0)\"").unwrap();
        let a: ProbeRecord = t["a"].clone().try_into().unwrap();
        let b: ProbeRecord = t["b"].clone().try_into().unwrap();
        assert_eq!(a, ProbeRecord::from(Probe::Rise(0.5)));
        assert_eq!(b, ProbeRecord::from(Probe::Zero));
    }
}
