//! The `params.toml` format: one description of fiber, model and closure shared by
//! `foamfit solve --params`, written by `foamfit fit`, and read by `foamfit prepare` to put
//! the parameters into OpenFOAM cases. How settings given on top of a file (the `solve`
//! flags) override and complete it: [`SolveOverrides`], [`Params::from_overrides`].
//!
//! ```toml
//! format = 1
//!
//! [fiber]
//! aspect_ratio = 22.16       # geometric l/d
//! equivalent = "zhang"       # "zhang" (paper eq. 17) or "none"
//! volume_fraction = 0.1      # needed for ci = "auto" | "bay" | "pt" and the viscosity
//!
//! [model]
//! name = "ard-rsc"           # "jeffery" | "ft" | "rsc" | "ard-rsc" | "mrd" | "iard-rpr" | "pard-rpr"
//! ci = 0.0038                # number, or "auto" | "bay" | "pt" (ft, rsc, mrd, iard-rpr, pard-rpr)
//! kappa = 0.5275             # (rsc, ard-rsc)
//! b = [8.2314e-4, 2.6519e-12, 0.0099, 6.5115e-15, 2.3331e-14]   # (ard-rsc)
//! # d = [1.0, 0.4796, 0.0120] # (mrd) D1, D2, D3
//! # cm = 0.9977              # (iard-rpr) C_M
//! # omega = 0.9              # (pard-rpr) Omega
//! # alpha = 0.0              # (iard-rpr, pard-rpr) RPR, default 0
//! # beta = 0.0               # (iard-rpr, pard-rpr) RPR in s, default 0
//!
//! [closure]
//! name = "ibof5"             # "ibof5" | "hybrid" | "quadratic" | "linear" | "orw3"
//!
//! # optional: what `solve` integrates when no flags override it
//! [flow]
//! velocity_gradient = [[0, 0, 0], [1, 0, 0], [0, 0, 0]]   # rows of L_ij = du_i/dx_j
//! [initial]
//! a0 = [1, 0, 0, 0, 0, 0]    # A11, A12, A13, A22, A23, A33
//! [solver]
//! scheme = "dopri5"
//! t_end = 300.0
//!
//! # written by `foamfit fit`
//! [fit]
//! mse6 = 1.2e-4
//! ```

use crate::numerics::closure::ClosureKind;
use crate::numerics::fit::{FitOptions, FitResult};
use crate::numerics::integrate::Scheme;
use crate::numerics::material::{CiCorrelation, Equivalent, ViscosityForm};
use crate::numerics::micro::Ensemble;
use crate::numerics::model::{ModelKind, ModelSpec};
use crate::numerics::tensor::{project_orientation, SymTensor};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// What `foamfit fit` records about how the parameters were obtained (`[fit]`; the typed
/// record of the fit module, which sits below this format: [`Params::from_fit`]).
pub use crate::numerics::fit::record::FitRecord;

mod overrides;
pub use overrides::{ModelOverrides, OverrideError, ParamsFile, SolveOverrides, SolveSetup};

/// The current format version.
pub const FORMAT: u32 = 1;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Params {
    pub format: u32,
    pub fiber: FiberParams,
    pub model: ModelParams,
    #[serde(default)]
    pub closure: ClosureParams,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub flow: Option<FlowParams>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub initial: Option<InitialParams>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub solver: Option<SolverParams>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fit: Option<FitRecord>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FiberParams {
    /// Geometric aspect ratio `l/d`.
    pub aspect_ratio: f64,
    #[serde(default)]
    pub equivalent: Equivalent,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub volume_fraction: Option<f64>,
    /// How eq. 10's directional viscosities follow from eq. 11 (the anisotropic
    /// viscosity of the OpenFOAM cases): `printed` (default, the paper's),
    /// `consistent` or `dinh-armstrong` ([`crate::numerics::material::ViscosityForm`]).
    #[serde(default, skip_serializing_if = "is_printed")]
    pub viscosity_form: ViscosityForm,
}

fn is_printed(f: &ViscosityForm) -> bool {
    *f == ViscosityForm::Printed
}

/// `ci = 0.0038` or `ci = "bay"` (a correlation by its [`CiCorrelation::name`]: `"auto"`,
/// `"bay"`, `"pt"`, any case). An unknown name is an error when the file is read, at its
/// line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CiParam {
    Value(f64),
    Correlation(CiCorrelation),
}

impl Serialize for CiParam {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            CiParam::Value(v) => s.serialize_f64(*v),
            CiParam::Correlation(c) => s.serialize_str(c.name()),
        }
    }
}

impl<'de> Deserialize<'de> for CiParam {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct CiVisitor;
        impl serde::de::Visitor<'_> for CiVisitor {
            type Value = CiParam;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a number or a correlation (auto, bay, pt)")
            }
            fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<CiParam, E> {
                Ok(CiParam::Value(v))
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<CiParam, E> {
                Ok(CiParam::Value(v as f64))
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<CiParam, E> {
                Ok(CiParam::Value(v as f64))
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<CiParam, E> {
                parse_ci_correlation(v)
                    .map(CiParam::Correlation)
                    .map_err(E::custom)
            }
        }
        d.deserialize_any(CiVisitor)
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelParams {
    pub name: ModelKind,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ci: Option<CiParam>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kappa: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub b: Option<[f64; 5]>,
    /// MRD's `D1, D2, D3`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub d: Option<[f64; 3]>,
    /// iARD's `C_M`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cm: Option<f64>,
    /// pARD's `Omega`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub omega: Option<f64>,
    /// RPR's `alpha` (iard-rpr, pard-rpr; 0 when absent).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alpha: Option<f64>,
    /// RPR's `beta` in s (iard-rpr, pard-rpr; 0 when absent).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub beta: Option<f64>,
}

impl ModelParams {
    /// Only the name; every parameter unset.
    pub fn named(name: ModelKind) -> ModelParams {
        ModelParams {
            name,
            ci: None,
            kappa: None,
            b: None,
            d: None,
            cm: None,
            omega: None,
            alpha: None,
            beta: None,
        }
    }

    /// The entries of `spec` that its model uses (C_I as a number).
    pub fn from_spec(spec: &ModelSpec) -> ModelParams {
        let k = spec.kind;
        ModelParams {
            name: k,
            ci: k.uses_ci().then_some(CiParam::Value(spec.ci)),
            kappa: k.uses_kappa().then_some(spec.kappa),
            b: k.uses_b().then_some(spec.b),
            d: k.uses_d().then_some(spec.d),
            cm: k.uses_cm().then_some(spec.cm),
            omega: k.uses_omega().then_some(spec.omega),
            alpha: k.uses_rpr().then_some(spec.alpha),
            beta: k.uses_rpr().then_some(spec.beta),
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct ClosureParams {
    pub name: ClosureKind,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FlowParams {
    /// Rows of `L_ij = du_i/dx_j`.
    pub velocity_gradient: [[f64; 3]; 3],
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InitialParams {
    /// `A11, A12, A13, A22, A23, A33`.
    pub a0: [f64; 6],
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct SolverParams {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scheme: Option<Scheme>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dt: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rtol: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub atol: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub t_end: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub output_interval: Option<f64>,
}

#[derive(Debug, thiserror::Error)]
pub enum ParamsError {
    #[error("{path}: cannot read: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{path}: {message}")]
    Syntax { path: PathBuf, message: String },
    #[error("{path}: field '{field}': {message}")]
    Invalid {
        path: PathBuf,
        field: String,
        message: String,
    },
}

/// Why a [`Params`] does not describe a valid model: the field (`model.ci`, a path in
/// the file's tables) and what is wrong with it. Displayed as `field: message`, as every
/// caller reports it.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{field}: {message}")]
pub struct SpecError {
    pub field: &'static str,
    pub message: String,
}

impl SpecError {
    fn new(field: &'static str, message: impl Into<String>) -> SpecError {
        SpecError {
            field,
            message: message.into(),
        }
    }
}

impl Params {
    /// Reads and checks a parameters file. Errors name the file, and for syntax errors the
    /// line, column and field (from the TOML parser).
    pub fn load(path: &Path) -> Result<Params, ParamsError> {
        let text = std::fs::read_to_string(path).map_err(|source| ParamsError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::parse(&text, path)
    }

    /// Parses the text of a parameters file (`origin` names it in errors).
    pub fn parse(text: &str, origin: &Path) -> Result<Params, ParamsError> {
        let p: Params = toml::from_str(text).map_err(|e| ParamsError::Syntax {
            path: origin.to_path_buf(),
            message: e.to_string().trim_end().replace('\n', " | "),
        })?;
        if p.format != FORMAT {
            return Err(ParamsError::Invalid {
                path: origin.to_path_buf(),
                field: "format".into(),
                message: format!(
                    "this foamfit reads format {FORMAT}, the file has {}",
                    p.format
                ),
            });
        }
        // Resolve once so every problem is reported at load time.
        p.model_spec().map_err(|e| ParamsError::Invalid {
            path: origin.to_path_buf(),
            field: e.field.to_string(),
            message: e.message,
        })?;
        Ok(p)
    }

    /// The resolved numerical model. Errors name the field (`model.ci`, ...).
    pub fn model_spec(&self) -> Result<ModelSpec, SpecError> {
        let kind = self.model.name;
        let r = self.fiber.aspect_ratio;
        crate::numerics::limits::aspect_ratio("aspect_ratio", r)
            .map_err(|m| SpecError::new("fiber.aspect_ratio", m))?;
        if let Some(phi) = self.fiber.volume_fraction {
            if !(phi > 0.0 && phi < crate::numerics::material::PHI_MAX_HEXAGONAL) {
                return Err(SpecError::new(
                    "fiber.volume_fraction",
                    format!("must be in (0, pi/sqrt(12)), got {phi}"),
                ));
            }
        }
        let ci = if kind.uses_ci() {
            match &self.model.ci {
                None => {
                    return Err(SpecError::new(
                        "model.ci",
                        format!("model '{kind}' needs ci"),
                    ))
                }
                Some(c) => resolve_ci(c, r, self.fiber.volume_fraction)
                    .map_err(|m| SpecError::new("model.ci", m))?,
            }
        } else {
            0.0
        };
        if kind.uses_ci() {
            crate::numerics::limits::ci("ci", ci).map_err(|m| SpecError::new("model.ci", m))?;
        }
        let kappa = if kind.uses_kappa() {
            self.model.kappa.ok_or_else(|| {
                SpecError::new("model.kappa", format!("model '{kind}' needs kappa"))
            })?
        } else {
            1.0
        };
        let b = if kind.uses_b() {
            self.model.b.ok_or_else(|| {
                SpecError::new(
                    "model.b",
                    format!("model '{kind}' needs b = [b1, b2, b3, b4, b5]"),
                )
            })?
        } else {
            [0.0; 5]
        };
        if kind.uses_b() {
            crate::numerics::limits::ard_b("b", &b).map_err(|m| SpecError::new("model.b", m))?;
        }
        let need = |v: Option<f64>, uses: bool, field: &'static str, what: &str| match (v, uses) {
            (Some(v), true) => Ok(Some(v)),
            (None, true) => {
                let key = field.trim_start_matches("model.");
                Err(SpecError::new(
                    field,
                    format!("model '{kind}' needs {key} ({what})"),
                ))
            }
            (_, false) => Ok(None),
        };
        let d = if kind.uses_d() {
            self.model.d.ok_or_else(|| {
                SpecError::new("model.d", format!("model '{kind}' needs d = [D1, D2, D3]"))
            })?
        } else {
            [1.0; 3]
        };
        let cm = need(self.model.cm, kind.uses_cm(), "model.cm", "C_M in [0, 1]")?;
        let omega = need(
            self.model.omega,
            kind.uses_omega(),
            "model.omega",
            "Omega in [0, 1]",
        )?;
        let mut spec = ModelSpec {
            ci,
            kappa,
            b,
            d,
            ..ModelSpec::new(kind, self.fiber.equivalent.apply(r))
        };
        if let Some(cm) = cm {
            spec.cm = cm;
        }
        if let Some(omega) = omega {
            spec.omega = omega;
        }
        if kind.uses_rpr() {
            spec.alpha = self.model.alpha.unwrap_or(0.0);
            spec.beta = self.model.beta.unwrap_or(0.0);
        }
        spec.validate().map_err(|e| {
            let field = match e {
                crate::numerics::model::ModelError::AspectRatio(_) => "fiber.aspect_ratio",
                crate::numerics::model::ModelError::Ci(_) => "model.ci",
                crate::numerics::model::ModelError::Kappa(_) => "model.kappa",
                crate::numerics::model::ModelError::B { .. } => "model.b",
                crate::numerics::model::ModelError::D { .. } => "model.d",
                crate::numerics::model::ModelError::Cm(_) => "model.cm",
                crate::numerics::model::ModelError::Omega(_) => "model.omega",
                crate::numerics::model::ModelError::Alpha(_) => "model.alpha",
                crate::numerics::model::ModelError::Beta(_) => "model.beta",
            };
            SpecError::new(field, e.to_string())
        })?;
        Ok(spec)
    }

    /// Writes the file atomically, with a comment header.
    pub fn save(&self, path: &Path, header: &str) -> std::io::Result<()> {
        let body = toml::to_string(self).map_err(std::io::Error::other)?;
        let mut text = String::new();
        for line in header.lines() {
            text.push_str("# ");
            text.push_str(line);
            text.push('\n');
        }
        text.push_str(&body);
        crate::fsutil::write_atomic(path, text.as_bytes())
    }

    /// The params.toml of a fit's result `fit` (fitted to `ens` with `opts`): `fiber` (the
    /// geometric aspect ratio and its mapping, as given to the fit), the fitted model, the
    /// closure, flow and integrator of the objective, `A0` = the first data mean (projected
    /// onto the physical set) and `t_end` = the data span, so `foamfit solve --params`
    /// replays the fit; and the fit's record ([`FitResult::record`]). What `foamfit fit`
    /// writes.
    pub fn from_fit(
        fit: &FitResult,
        ens: &Ensemble,
        opts: &FitOptions,
        fiber: FiberParams,
    ) -> Params {
        let setup = &opts.setup;
        let a0 = ens
            .mean
            .first()
            .map(|a| a.0)
            .unwrap_or([1.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
        let a0 = project_orientation(&SymTensor(a0))
            .map(|a| a.0)
            .unwrap_or(a0);
        let integ = &setup.integrator;
        let dopri = integ.scheme == Scheme::Dopri5;
        let span =
            ens.times.last().copied().unwrap_or(0.0) - ens.times.first().copied().unwrap_or(0.0);
        Params {
            format: FORMAT,
            fiber,
            model: ModelParams::from_spec(&fit.best.spec),
            closure: ClosureParams {
                name: setup.closure,
            },
            flow: Some(FlowParams {
                velocity_gradient: setup.flow.rows(),
            }),
            initial: Some(InitialParams { a0 }),
            solver: Some(SolverParams {
                scheme: Some(integ.scheme),
                dt: (!dopri).then_some(integ.dt),
                rtol: dopri.then_some(integ.rtol),
                atol: dopri.then_some(integ.atol),
                t_end: Some(span),
                output_interval: None,
            }),
            fit: Some(fit.record(ens, opts)),
        }
    }
}

/// Resolves a `ci` entry: a number, or a correlation evaluated at the geometric aspect
/// ratio `r` and the volume fraction.
pub fn resolve_ci(c: &CiParam, r: f64, volume_fraction: Option<f64>) -> Result<f64, String> {
    match c {
        CiParam::Value(v) => Ok(*v),
        CiParam::Correlation(corr) => {
            let phi = volume_fraction
                .ok_or_else(|| format!("ci = '{}' needs the fiber volume fraction", corr.name()))?;
            Ok(corr.evaluate(phi, r))
        }
    }
}

pub fn parse_ci_correlation(name: &str) -> Result<CiCorrelation, String> {
    match name.to_ascii_lowercase().as_str() {
        "auto" => Ok(CiCorrelation::Auto),
        "bay" => Ok(CiCorrelation::Bay),
        "pt" => Ok(CiCorrelation::PhanThien),
        _ => Err(format!(
            "'{name}' is neither a number nor a correlation (auto, bay, pt)"
        )),
    }
}

/// Parses a CLI `--ci` value: a number, `auto`, `bay` or `pt`.
pub fn parse_ci_arg(s: &str) -> Result<CiParam, String> {
    if let Ok(v) = s.trim().parse::<f64>() {
        return Ok(CiParam::Value(v));
    }
    parse_ci_correlation(s.trim()).map(CiParam::Correlation)
}

#[cfg(test)]
mod tests {
    use super::*;

    const EXAMPLE: &str = r#"
format = 1
[fiber]
aspect_ratio = 22.16
equivalent = "zhang"
volume_fraction = 0.1
[model]
name = "ft"
ci = "bay"
[closure]
name = "ibof5"
"#;

    #[test]
    fn example_resolves() {
        let p = Params::parse(EXAMPLE, Path::new("p.toml")).unwrap();
        let s = p.model_spec().unwrap();
        assert!((s.ci - 0.0038).abs() < 5e-5);
        assert!((s.aspect_ratio - 15.4218).abs() < 1e-3);
    }

    #[test]
    fn round_trip() {
        // (with a [fit] record: crate::numerics::fit::record's tests)
        let p = Params::parse(EXAMPLE, Path::new("p.toml")).unwrap();
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("out.toml");
        p.save(&path, "written by a test").unwrap();
        let q = Params::load(&path).unwrap();
        assert_eq!(p, q);
    }

    #[test]
    fn errors_name_file_line_and_field() {
        let bad = EXAMPLE.replace("aspect_ratio = 22.16", "aspect_ratio = \"long\"");
        let e = Params::parse(&bad, Path::new("p.toml"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("p.toml") && e.contains("line 4") && e.contains("aspect_ratio"),
            "{e}"
        );
        let bad = EXAMPLE.replace("ci = \"bay\"", "ci = -0.1");
        let e = Params::parse(&bad, Path::new("p.toml"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("model.ci"), "{e}");
        let bad = EXAMPLE.replace("name = \"ft\"", "name = \"rsc\"");
        let e = Params::parse(&bad, Path::new("p.toml"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("model.kappa"), "{e}");
        let bad = EXAMPLE.replace("format = 1", "format = 2");
        assert!(Params::parse(&bad, Path::new("p.toml")).is_err());
        let bad = EXAMPLE.replace("[closure]", "[closure]\nfoo = 1");
        let e = Params::parse(&bad, Path::new("p.toml"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("foo"), "{e}");
        let bad = EXAMPLE.replace("volume_fraction = 0.1\n", "");
        let e = Params::parse(&bad, Path::new("p.toml"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("volume fraction"), "{e}");
    }

    #[test]
    fn new_model_families_read_their_keys() {
        let mrd = EXAMPLE.replace(
            "name = \"ft\"\nci = \"bay\"",
            "name = \"mrd\"\nci = 0.0198\nd = [1.0, 0.4796, 0.0120]",
        );
        let s = Params::parse(&mrd, Path::new("p.toml"))
            .unwrap()
            .model_spec()
            .unwrap();
        assert_eq!(
            (s.kind, s.ci, s.d),
            (ModelKind::Mrd, 0.0198, [1.0, 0.4796, 0.012])
        );
        let e = Params::parse(
            &mrd.replace("d = [1.0, 0.4796, 0.0120]", ""),
            Path::new("p.toml"),
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("model.d"), "{e}");
        let e = Params::parse(&mrd.replace("0.4796", "-0.4796"), Path::new("p.toml"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("model.d") && e.contains("D2"), "{e}");
        let iard = EXAMPLE.replace(
            "name = \"ft\"",
            "name = \"iard-rpr\"\ncm = 0.9977\nalpha = 0.5\nbeta = 0.1",
        );
        let s = Params::parse(&iard, Path::new("p.toml"))
            .unwrap()
            .model_spec()
            .unwrap();
        assert_eq!((s.cm, s.alpha, s.beta), (0.9977, 0.5, 0.1));
        assert!((s.ci - 0.0038).abs() < 5e-5, "C_I from Bay");
        let e = Params::parse(
            &iard.replace("alpha = 0.5", "alpha = 1.5"),
            Path::new("p.toml"),
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("model.alpha"), "{e}");
        let e = Params::parse(&iard.replace("cm = 0.9977\n", ""), Path::new("p.toml"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("model.cm"), "{e}");
        let pard = EXAMPLE.replace("name = \"ft\"", "name = \"pard-rpr\"\nomega = 0.9");
        let s = Params::parse(&pard, Path::new("p.toml"))
            .unwrap()
            .model_spec()
            .unwrap();
        // alpha and beta default to 0 (no RPR).
        assert_eq!((s.omega, s.alpha, s.beta), (0.9, 0.0, 0.0));
        let e = Params::parse(
            &pard.replace("omega = 0.9", "omega = 2"),
            Path::new("p.toml"),
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("model.omega"), "{e}");
        // from_spec writes what the model uses and reads back to the same spec.
        let p = Params::parse(&iard, Path::new("p.toml")).unwrap();
        let spec = p.model_spec().unwrap();
        let q = Params {
            model: ModelParams::from_spec(&spec),
            ..p.clone()
        };
        assert_eq!(q.model_spec().unwrap(), spec);
        assert!(q.model.d.is_none() && q.model.kappa.is_none());
    }

    #[test]
    fn ci_arg() {
        assert_eq!(parse_ci_arg("0.01").unwrap(), CiParam::Value(0.01));
        assert_eq!(
            parse_ci_arg("Bay").unwrap(),
            CiParam::Correlation(CiCorrelation::Bay)
        );
        assert!(parse_ci_arg("lots").is_err());
    }

    /// The toml of `ci` is what it was with the string variant: a number or a name (read
    /// in any case, written as the name), an unknown name an error at its line.
    #[test]
    fn ci_toml() {
        let bay = EXAMPLE.replace("ci = \"bay\"", "ci = \"Bay\"");
        assert_ne!(bay, EXAMPLE);
        let p = Params::parse(&bay, Path::new("p.toml")).unwrap();
        assert_eq!(p.model.ci, Some(CiParam::Correlation(CiCorrelation::Bay)));
        assert!(toml::to_string(&p).unwrap().contains("ci = \"bay\"\n"));
        for (name, c) in [
            ("auto", CiCorrelation::Auto),
            ("pt", CiCorrelation::PhanThien),
        ] {
            let t = EXAMPLE.replace("ci = \"bay\"", &format!("ci = \"{name}\""));
            let p = Params::parse(&t, Path::new("p.toml")).unwrap();
            assert_eq!(p.model.ci, Some(CiParam::Correlation(c)));
            assert_eq!(
                Params::parse(&toml::to_string(&p).unwrap(), Path::new("q")).unwrap(),
                p
            );
        }
        let int = EXAMPLE.replace("ci = \"bay\"", "ci = 0");
        let p = Params::parse(&int, Path::new("p.toml")).unwrap();
        assert_eq!(p.model.ci, Some(CiParam::Value(0.0)));
        let lots = EXAMPLE.replace("ci = \"bay\"", "ci = \"lots\"");
        let e = Params::parse(&lots, Path::new("p.toml"))
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("p.toml: ") && e.contains("line ") && e.contains("'lots' is neither"),
            "{e}"
        );
    }
}
