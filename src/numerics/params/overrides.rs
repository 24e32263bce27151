//! Settings given on top of (or instead of) a parameters file: the rules `foamfit solve`
//! applies to its flags, here so that a library user gets the same ones.
//!
//! - A setting given here overrides the file's; the file's applies where none is given.
//! - The file's model parameters only apply if the file describes the same model.
//! - Defaults: equivalent aspect ratio `zhang` (paper eq. 17), C_I from the `auto`
//!   correlation when a volume fraction is known, closure `ibof5`, simple shear of rate 1,
//!   fibers along x1, RPR's alpha and beta 0, the integrator's defaults, an output interval
//!   of t_end/1000.
//! - What a model needs and nobody gave is an error naming the flag; an out-of-range value
//!   is an error naming where it came from (the flag, or `file: [table] key`); the merged
//!   description is then checked as if it were a file ([`Params::model_spec`]).
//!
//! The errors are worded for the command line (they name its flags), as `foamfit solve`
//! reports them.

use crate::numerics::closure::ClosureKind;
use crate::numerics::integrate::{IntegratorOptions, Scheme};
use crate::numerics::kinematics::{KinematicsError, VelocityGradient};
use crate::numerics::material::{CiCorrelation, Equivalent};
use crate::numerics::model::ModelKind;
use crate::numerics::params::{
    CiParam, ClosureParams, FiberParams, ModelParams, Params, SolverParams, SpecError, FORMAT,
};
use crate::numerics::tensor::SymTensor;
use std::path::{Path, PathBuf};

/// Fiber, model and closure settings, each `None` when not given (the `foamfit solve`
/// flags of the same names).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ModelOverrides {
    pub model: Option<ModelKind>,
    /// A value is checked against [`crate::numerics::limits::ci`]; a correlation is evaluated at the
    /// geometric aspect ratio and the volume fraction.
    pub ci: Option<CiParam>,
    pub kappa: Option<f64>,
    pub b: Option<[f64; 5]>,
    pub d: Option<[f64; 3]>,
    pub cm: Option<f64>,
    pub omega: Option<f64>,
    pub alpha: Option<f64>,
    pub beta: Option<f64>,
    /// Geometric aspect ratio `l/d`.
    pub aspect_ratio: Option<f64>,
    pub equivalent: Option<Equivalent>,
    pub volume_fraction: Option<f64>,
    pub closure: Option<ClosureKind>,
}

/// Everything `foamfit solve` integrates, each `None` (or `false`) when not given.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SolveOverrides {
    pub model: ModelOverrides,
    /// Takes precedence over `shear_rate`.
    pub velocity_gradient: Option<VelocityGradient>,
    /// Simple shear `L21 = G` in 1/s.
    pub shear_rate: Option<f64>,
    /// Accept a velocity gradient with non-zero trace.
    pub allow_compressible: bool,
    pub a0: Option<SymTensor>,
    pub t_end: Option<f64>,
    pub output_interval: Option<f64>,
    pub scheme: Option<Scheme>,
    pub dt: Option<f64>,
    pub rtol: Option<f64>,
    pub atol: Option<f64>,
    /// Project A back onto the physical set instead of stopping.
    pub project: bool,
}

/// A parameters file as read, with the path its messages name.
#[derive(Debug, Clone, Copy)]
pub struct ParamsFile<'a> {
    pub path: &'a Path,
    pub params: &'a Params,
}

/// Why merged settings are refused; displayed as `foamfit solve` reports it.
#[derive(Debug, thiserror::Error)]
pub enum OverrideError {
    /// A setting neither given nor in the file; `or_params` when a file could give it.
    #[error("{flag} is required{}", if *.or_params { " (or --params FILE)" } else { "" })]
    Required { flag: &'static str, or_params: bool },
    /// The model needs a parameter nobody gave (`hint`: what to give).
    #[error("model '{model}' needs {flag} {hint}")]
    ModelNeeds {
        model: ModelKind,
        flag: &'static str,
        hint: &'static str,
    },
    /// A value out of its range. `origin` is where it came from: a flag (`--dt`), or
    /// `file: [table] key`; the message names it too.
    #[error("{message}")]
    Invalid { origin: String, message: String },
    /// A velocity gradient with non-zero trace, not allowed.
    #[error("pass --allow-compressible to accept it")]
    Compressible(#[source] KinematicsError),
    /// The merged description is not a valid model; `origin` is the file, or
    /// `command line`.
    #[error("{}: {spec}", origin.display())]
    Spec { origin: PathBuf, spec: SpecError },
}

impl OverrideError {
    fn invalid(origin: &str, message: String) -> OverrideError {
        OverrideError::Invalid {
            origin: origin.to_string(),
            message,
        }
    }

    fn needs(model: ModelKind, flag: &'static str, hint: &'static str) -> OverrideError {
        OverrideError::ModelNeeds { model, flag, hint }
    }
}

/// Where a setting of the file's `[table] key` is named in messages.
fn file_key(file: Option<ParamsFile>, table: &str, key: &str) -> String {
    let path = file.map(|f| f.path).unwrap_or(Path::new(""));
    format!("{}: [{table}] {key}", path.display())
}

/// The origin of the merged description in messages: the file, or `command line`.
fn origin(file: Option<ParamsFile>) -> PathBuf {
    file.map(|f| f.path.to_path_buf())
        .unwrap_or_else(|| PathBuf::from("command line"))
}

/// Checks the merged description as if it were a file, naming the field.
fn validate(params: &Params, file: Option<ParamsFile>) -> Result<(), OverrideError> {
    params
        .model_spec()
        .map(|_| ())
        .map_err(|spec| OverrideError::Spec {
            origin: origin(file),
            spec,
        })
}

impl ModelOverrides {
    /// The fiber, model and closure tables: the file's, overridden and completed.
    /// The description (not yet validated): the fiber, model and closure tables merged,
    /// the file's `[flow]`, `[initial]` and `[solver]` kept, no `[fit]`.
    fn merged(&self, file: Option<&Params>) -> Result<Params, OverrideError> {
        let model_name = self.model_name(file)?;
        let fiber = self.fiber(file)?;
        let model = self.model_params(file, model_name, fiber.volume_fraction)?;
        let closure = ClosureParams {
            name: self
                .closure
                .or(file.map(|f| f.closure.name))
                .unwrap_or_default(),
        };
        Ok(Params {
            format: FORMAT,
            fiber,
            model,
            closure,
            flow: file.and_then(|p| p.flow.clone()),
            initial: file.and_then(|p| p.initial.clone()),
            solver: file.and_then(|p| p.solver.clone()),
            fit: None,
        })
    }

    fn model_name(&self, file: Option<&Params>) -> Result<ModelKind, OverrideError> {
        match (self.model, file) {
            (Some(m), _) => Ok(m),
            (None, Some(f)) => Ok(f.model.name),
            (None, None) => Err(OverrideError::Required {
                flag: "--model",
                or_params: true,
            }),
        }
    }

    /// The fiber table; without a file, `zhang` and no volume fraction.
    fn fiber(&self, file: Option<&Params>) -> Result<FiberParams, OverrideError> {
        let aspect_ratio = match (self.aspect_ratio, file) {
            (Some(r), _) => {
                crate::numerics::limits::aspect_ratio("--aspect-ratio", r)
                    .map_err(|m| OverrideError::invalid("--aspect-ratio", m))?;
                r
            }
            (None, Some(f)) => f.fiber.aspect_ratio,
            (None, None) => {
                return Err(OverrideError::Required {
                    flag: "--aspect-ratio",
                    or_params: true,
                })
            }
        };
        let mut fiber = file.map(|f| f.fiber.clone()).unwrap_or(FiberParams {
            aspect_ratio,
            equivalent: Equivalent::Zhang,
            volume_fraction: None,
            viscosity_form: Default::default(),
        });
        fiber.aspect_ratio = aspect_ratio;
        if let Some(e) = self.equivalent {
            fiber.equivalent = e;
        }
        if self.volume_fraction.is_some() {
            fiber.volume_fraction = self.volume_fraction;
        }
        Ok(fiber)
    }

    /// The model table: the file's values only if it describes the same model, then the
    /// overrides, then C_I from `auto` when a volume fraction allows it; what the model
    /// needs and is still missing is an error.
    fn model_params(
        &self,
        file: Option<&Params>,
        model_name: ModelKind,
        volume_fraction: Option<f64>,
    ) -> Result<ModelParams, OverrideError> {
        let mut model = match file {
            Some(f) if f.model.name == model_name => f.model.clone(),
            _ => ModelParams::named(model_name),
        };
        model.name = model_name;
        if let Some(c) = self.ci {
            if let CiParam::Value(v) = c {
                crate::numerics::limits::ci("--ci", v)
                    .map_err(|m| OverrideError::invalid("--ci", m))?;
            }
            model.ci = Some(c);
        }
        if model.ci.is_none() && model_name.uses_ci() {
            if volume_fraction.is_none() {
                return Err(OverrideError::needs(
                    model_name,
                    "--ci",
                    "(a number, or auto/bay/pt with --volume-fraction)",
                ));
            }
            model.ci = Some(CiParam::Correlation(CiCorrelation::Auto));
        }
        let m = model_name;
        fill(
            &mut model.kappa,
            self.kappa,
            m.uses_kappa(),
            m,
            "--kappa",
            "(in (0, 1])",
        )?;
        if let Some(b) = &self.b {
            crate::numerics::limits::ard_b("--b", b)
                .map_err(|e| OverrideError::invalid("--b", e))?;
        }
        fill(&mut model.b, self.b, m.uses_b(), m, "--b", "b1,b2,b3,b4,b5")?;
        fill(&mut model.d, self.d, m.uses_d(), m, "--d", "D1,D2,D3")?;
        fill(
            &mut model.cm,
            self.cm,
            m.uses_cm(),
            m,
            "--cm",
            "(in [0, 1])",
        )?;
        fill(
            &mut model.omega,
            self.omega,
            m.uses_omega(),
            m,
            "--omega",
            "(in [0, 1])",
        )?;
        fill(&mut model.alpha, self.alpha, false, m, "--alpha", "")?;
        fill(&mut model.beta, self.beta, false, m, "--beta", "")?;
        Ok(model)
    }
}

/// `given` (a flag) overrides `slot` (the file's value); then a model that `needs` the
/// value and has none is an error naming `flag` and what to give (`hint`).
fn fill<T>(
    slot: &mut Option<T>,
    given: Option<T>,
    needs: bool,
    model: ModelKind,
    flag: &'static str,
    hint: &'static str,
) -> Result<(), OverrideError> {
    if given.is_some() {
        *slot = given;
    }
    if slot.is_none() && needs {
        return Err(OverrideError::needs(model, flag, hint));
    }
    Ok(())
}

impl Params {
    /// The file's description (if any) with `overrides` applied and the defaults filled
    /// in (module [`crate::numerics::params`]'s rules for `foamfit solve`), checked as a file would
    /// be. The file's `[flow]`, `[initial]` and `[solver]` are kept, its `[fit]` record is
    /// not (it describes the file's parameters).
    pub fn from_overrides(
        file: Option<ParamsFile>,
        overrides: &ModelOverrides,
    ) -> Result<Params, OverrideError> {
        let params = overrides.merged(file.map(|f| f.params))?;
        validate(&params, file)?;
        Ok(params)
    }
}

/// Everything `foamfit solve` needs, after merging a parameters file and the overrides.
#[derive(Debug, Clone, PartialEq)]
pub struct SolveSetup {
    /// The description to integrate and record: fiber, model, closure, and `[solver]`
    /// with the scheme and t_end (no `[flow]`, `[initial]` or `[fit]`).
    pub params: Params,
    pub flow: VelocityGradient,
    pub a0: SymTensor,
    pub t_end: f64,
    pub output_interval: f64,
    pub opts: IntegratorOptions,
}

impl SolveSetup {
    /// Merges `file` and `overrides` by the rules of this module. Checks run in a fixed
    /// order (model, fiber, model parameters, flow, times, integrator, then the merged
    /// description), so the first problem is the one reported.
    pub fn from_overrides(
        file: Option<ParamsFile>,
        overrides: &SolveOverrides,
    ) -> Result<SolveSetup, OverrideError> {
        let base = file.map(|f| f.params);
        let merged = overrides.model.merged(base)?;
        let flow = overrides.flow(file)?;
        let a0 = overrides
            .a0
            .or(base
                .and_then(|f| f.initial.as_ref())
                .map(|i| SymTensor(i.a0)))
            .unwrap_or(SymTensor([1.0, 0.0, 0.0, 0.0, 0.0, 0.0]));
        let solver = base.and_then(|f| f.solver.clone()).unwrap_or_default();
        let (t_end, output_interval) = overrides.times(file, &solver)?;
        let opts = overrides.integrator(file, &solver)?;
        // What solve records: the integrated description, without the file's flow and A0
        // (given separately) and with the scheme and t_end used.
        let params = Params {
            flow: None,
            initial: None,
            solver: Some(SolverParams {
                scheme: Some(opts.scheme),
                t_end: Some(t_end),
                ..Default::default()
            }),
            ..merged
        };
        validate(&params, file)?;
        Ok(SolveSetup {
            params,
            flow,
            a0,
            t_end,
            output_interval,
            opts,
        })
    }
}

impl SolveOverrides {
    /// Where a setting came from, for messages: the flag if given, else the file and key.
    fn source(file: Option<ParamsFile>, flag: &str, given: bool, key: &str) -> String {
        if given {
            flag.to_string()
        } else {
            file_key(file, "solver", key)
        }
    }

    /// The velocity gradient: given, a given shear rate, the file's, or simple shear of
    /// rate 1; every component within [`crate::numerics::limits::rate`], traceless unless allowed.
    fn flow(&self, file: Option<ParamsFile>) -> Result<VelocityGradient, OverrideError> {
        let flow = if let Some(l) = self.velocity_gradient {
            l
        } else if let Some(g) = self.shear_rate {
            crate::numerics::limits::rate("--shear-rate", g)
                .map_err(|m| OverrideError::invalid("--shear-rate", m))?;
            VelocityGradient::simple_shear(g)
        } else if let Some(fl) = file.and_then(|f| f.params.flow.as_ref()) {
            VelocityGradient::from_rows(fl.velocity_gradient)
        } else {
            VelocityGradient::simple_shear(1.0)
        };
        let flow_source = if self.velocity_gradient.is_some() {
            "--velocity-gradient".to_string()
        } else {
            file_key(file, "flow", "velocity_gradient")
        };
        for (i, row) in flow.rows().iter().enumerate() {
            for (j, &v) in row.iter().enumerate() {
                crate::numerics::limits::rate(&format!("{flow_source}: L{}{}", i + 1, j + 1), v)
                    .map_err(|m| OverrideError::invalid(&flow_source, m))?;
            }
        }
        if !self.allow_compressible {
            flow.check_traceless()
                .map_err(OverrideError::Compressible)?;
        }
        Ok(flow)
    }

    /// `t_end` (required, > 0) and the output interval (> 0, default t_end/1000, within
    /// [`crate::numerics::limits::output_times`]).
    fn times(
        &self,
        file: Option<ParamsFile>,
        solver: &SolverParams,
    ) -> Result<(f64, f64), OverrideError> {
        let t_end = self.t_end.or(solver.t_end).ok_or(OverrideError::Required {
            flag: "--t-end",
            or_params: false,
        })?;
        let t_end_src = Self::source(file, "--t-end", self.t_end.is_some(), "t_end");
        if !(t_end.is_finite() && t_end > 0.0) {
            return Err(OverrideError::invalid(
                &t_end_src,
                format!("{t_end_src} must be > 0, got {t_end}"),
            ));
        }
        let output_interval = self
            .output_interval
            .or(solver.output_interval)
            .unwrap_or(t_end / 1000.0);
        let interval_src = if self.output_interval.is_none() && solver.output_interval.is_none() {
            format!("the default output interval (t_end/1000 of {t_end_src})")
        } else {
            Self::source(
                file,
                "--output-interval",
                self.output_interval.is_some(),
                "output_interval",
            )
        };
        if !(output_interval.is_finite() && output_interval > 0.0) {
            return Err(OverrideError::invalid(
                &interval_src,
                format!("{interval_src} must be > 0, got {output_interval}"),
            ));
        }
        crate::numerics::limits::output_times(t_end, output_interval, &interval_src)
            .map_err(|m| OverrideError::invalid(&interval_src, m))?;
        Ok((t_end, output_interval))
    }

    /// The integrator options: given, the file's, or [`IntegratorOptions::default`];
    /// `dt`, `rtol` and `atol` > 0.
    fn integrator(
        &self,
        file: Option<ParamsFile>,
        solver: &SolverParams,
    ) -> Result<IntegratorOptions, OverrideError> {
        let defaults = IntegratorOptions::default();
        let opts = IntegratorOptions {
            scheme: self.scheme.or(solver.scheme).unwrap_or(defaults.scheme),
            dt: self.dt.or(solver.dt).unwrap_or(defaults.dt),
            rtol: self.rtol.or(solver.rtol).unwrap_or(defaults.rtol),
            atol: self.atol.or(solver.atol).unwrap_or(defaults.atol),
            project: self.project,
            ..defaults
        };
        for (flag, given, key, v) in [
            ("--dt", self.dt.is_some(), "dt", opts.dt),
            ("--rtol", self.rtol.is_some(), "rtol", opts.rtol),
            ("--atol", self.atol.is_some(), "atol", opts.atol),
        ] {
            if !(v.is_finite() && v > 0.0) {
                let src = Self::source(file, flag, given, key);
                return Err(OverrideError::invalid(
                    &src,
                    format!("{src} must be > 0, got {v}"),
                ));
            }
        }
        Ok(opts)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const FILE: &str = r#"
format = 1
[fiber]
aspect_ratio = 22.16
volume_fraction = 0.1
[model]
name = "rsc"
ci = 0.01
kappa = 0.5
[closure]
name = "hybrid"
[solver]
t_end = 5.0
dt = 0.01
"#;

    fn file() -> Params {
        Params::parse(FILE, Path::new("p.toml")).unwrap()
    }

    fn at(params: &Params) -> ParamsFile<'_> {
        ParamsFile {
            path: Path::new("p.toml"),
            params,
        }
    }

    #[test]
    fn defaults_apply_without_a_file() {
        let o = ModelOverrides {
            model: Some(ModelKind::FolgarTucker),
            aspect_ratio: Some(10.0),
            volume_fraction: Some(0.1),
            ..Default::default()
        };
        let p = Params::from_overrides(None, &o).unwrap();
        assert_eq!(p.fiber.equivalent, Equivalent::Zhang);
        assert_eq!(p.model.ci, Some(CiParam::Correlation(CiCorrelation::Auto)));
        assert_eq!(p.closure.name, ClosureKind::default());
        // RPR's alpha and beta default to 0 in the spec, absent in the table.
        let o = ModelOverrides {
            model: Some(ModelKind::PardRpr),
            ci: Some(CiParam::Value(0.01)),
            omega: Some(0.9),
            ..o
        };
        let p = Params::from_overrides(None, &o).unwrap();
        assert_eq!((p.model.alpha, p.model.beta), (None, None));
        let spec = p.model_spec().unwrap();
        assert_eq!((spec.ci, spec.alpha, spec.beta), (0.01, 0.0, 0.0));
        // simple shear of rate 1, fibers along x1, t_end/1000.
        let s = SolveSetup::from_overrides(
            None,
            &SolveOverrides {
                model: o,
                t_end: Some(2.0),
                ..Default::default()
            },
        )
        .unwrap();
        assert_eq!(s.flow, VelocityGradient::simple_shear(1.0));
        assert_eq!(s.a0, SymTensor([1.0, 0.0, 0.0, 0.0, 0.0, 0.0]));
        assert_eq!(s.output_interval, 0.002);
        assert_eq!(s.opts, IntegratorOptions::default());
    }

    #[test]
    fn flags_override_the_file() {
        let f = file();
        let o = ModelOverrides {
            kappa: Some(0.25),
            closure: Some(ClosureKind::Linear),
            ..Default::default()
        };
        let p = Params::from_overrides(Some(at(&f)), &o).unwrap();
        assert_eq!(p.model.name, ModelKind::Rsc);
        assert_eq!(
            (p.model.ci, p.model.kappa),
            (Some(CiParam::Value(0.01)), Some(0.25))
        );
        assert_eq!(p.closure.name, ClosureKind::Linear);
        assert_eq!(p.solver, f.solver, "the file's [solver] is kept");
        // Another model: the file's parameters (ci, kappa) no longer apply.
        let o = ModelOverrides {
            model: Some(ModelKind::FolgarTucker),
            ..Default::default()
        };
        let p = Params::from_overrides(Some(at(&f)), &o).unwrap();
        assert_eq!(p.model.ci, Some(CiParam::Correlation(CiCorrelation::Auto)));
        assert_eq!(p.model.kappa, None);
        let s = SolveSetup::from_overrides(
            Some(at(&f)),
            &SolveOverrides {
                dt: Some(0.5),
                ..Default::default()
            },
        )
        .unwrap();
        assert_eq!((s.t_end, s.opts.dt), (5.0, 0.5));
    }

    #[test]
    fn invalid_values_name_their_flag_or_key() {
        let f = file();
        let e = Params::from_overrides(
            None,
            &ModelOverrides {
                model: Some(ModelKind::FolgarTucker),
                aspect_ratio: Some(0.5),
                ..Default::default()
            },
        )
        .unwrap_err();
        assert!(
            matches!(&e, OverrideError::Invalid { origin, .. } if origin == "--aspect-ratio"),
            "{e:?}"
        );
        assert!(e.to_string().starts_with("--aspect-ratio"), "{e}");
        let e = Params::from_overrides(
            None,
            &ModelOverrides {
                model: Some(ModelKind::Rsc),
                aspect_ratio: Some(10.0),
                ci: Some(CiParam::Value(0.01)),
                ..Default::default()
            },
        )
        .unwrap_err();
        assert_eq!(e.to_string(), "model 'rsc' needs --kappa (in (0, 1])");
        // Out of range in the model: named by its field, at the command line.
        let e = Params::from_overrides(
            Some(at(&f)),
            &ModelOverrides {
                kappa: Some(2.0),
                ..Default::default()
            },
        )
        .unwrap_err();
        assert!(
            matches!(&e, OverrideError::Spec { spec, .. } if spec.field == "model.kappa"),
            "{e:?}"
        );
        assert!(e.to_string().starts_with("p.toml: model.kappa: "), "{e}");
        // A file's value is named by the file and key, a flag's by the flag.
        let bad_dt = Params {
            solver: Some(SolverParams {
                dt: Some(-1.0),
                t_end: Some(1.0),
                ..Default::default()
            }),
            ..f.clone()
        };
        let e =
            SolveSetup::from_overrides(Some(at(&bad_dt)), &SolveOverrides::default()).unwrap_err();
        assert_eq!(e.to_string(), "p.toml: [solver] dt must be > 0, got -1");
        let e = SolveSetup::from_overrides(
            Some(at(&f)),
            &SolveOverrides {
                rtol: Some(0.0),
                ..Default::default()
            },
        )
        .unwrap_err();
        assert_eq!(e.to_string(), "--rtol must be > 0, got 0");
        let e = SolveSetup::from_overrides(
            Some(at(&f)),
            &SolveOverrides {
                velocity_gradient: Some(VelocityGradient::from_rows([
                    [1.0, 0.0, 0.0],
                    [0.0, 0.0, 0.0],
                    [0.0, 0.0, 0.0],
                ])),
                ..Default::default()
            },
        )
        .unwrap_err();
        assert!(matches!(e, OverrideError::Compressible(_)), "{e:?}");
    }
}
