//! The contract between foamfit and its OpenFOAM plugin (`of-plugin/`): the plugin's
//! dictionaries as typed values, the plugin's model names, the fiber stress its
//! `anisotropicViscosity` fvOption adds, and the one rule for the viscosity the solver
//! treats implicitly.
//!
//! * [`FiberOrientation`]: the `fiberOrientation` function object (`system/controlDict`);
//! * [`AnisotropicViscosity`]: the `anisotropicViscosity` fvOption (`constant/fvOptions`);
//! * [`CastroMacoskoDict`]: the `castroMacosko` viscosity model's coefficients
//!   (`constant/transportProperties`);
//! * [`ThermosetEnergy`]: the `thermosetEnergy` function object.
//!
//! Each has `to_dict` (the entries in the order the case writers have always written
//! them; writers add their comments with [`Dict::before`]) and `from_dict` (what the plugin
//! reads, with its defaults, from a parsed dictionary). The keys and defaults are those of
//! the C++ (`lookupOrDefault`/`get` in each `read`), documented in the `\table` of each
//! plugin header; `tests/plugin_contract.rs` checks this file's keys and defaults against
//! those tables, and the tables against the C++'s lookups.

use crate::numerics::material::{directional_viscosities, PipesViscosities, ViscosityForm};
use crate::numerics::model::{ModelKind, ModelSpec};
use crate::numerics::tensor::{SymTensor, Tensor4};
use crate::numerics::thermoset::{CastroMacosko, KamalSourour};
use crate::openfoam::format::dict::{Dict, Value};
use crate::openfoam::format::error::FoamError;
use crate::openfoam::format::field::read_dict;
use crate::openfoam::format::parse::{EntryValue, FoamDict, TokenKind};

/// The plugin's model names: (kind, the name foamfit writes, every spelling the plugin
/// accepts, lower case). The C++ has the same table (`modelNames` in
/// `of-plugin/core/fiberOrientationModel.C`); `tests/plugin_contract.rs` compares the two
/// through `foamfitFiberRates -models` and `-model`.
const MODEL_NAMES: [(ModelKind, &str, &[&str]); 7] = [
    (ModelKind::Jeffery, "Jeffery", &["jeffery"]),
    (
        ModelKind::FolgarTucker,
        "FT",
        &["ft", "folgar-tucker", "folgartucker"],
    ),
    (ModelKind::Rsc, "RSC", &["rsc"]),
    (
        ModelKind::ArdRsc,
        "ARD-RSC",
        &["ard-rsc", "ardrsc", "ard_rsc"],
    ),
    (ModelKind::Mrd, "MRD", &["mrd"]),
    (
        ModelKind::IardRpr,
        "iARD-RPR",
        &["iard-rpr", "iardrpr", "iard_rpr"],
    ),
    (
        ModelKind::PardRpr,
        "pARD-RPR",
        &["pard-rpr", "pardrpr", "pard_rpr"],
    ),
];

/// The plugin's name for a model (what the case writers put in `model`).
pub fn model_name(kind: ModelKind) -> &'static str {
    MODEL_NAMES
        .iter()
        .find(|(k, _, _)| *k == kind)
        .map(|(_, n, _)| *n)
        .expect("every model kind has a plugin name")
}

/// Every spelling of `kind` the plugin accepts, in lower case (it matches
/// case-insensitively); the first is [`model_name`]'s in lower case.
pub fn model_spellings(kind: ModelKind) -> &'static [&'static str] {
    MODEL_NAMES
        .iter()
        .find(|(k, _, _)| *k == kind)
        .map(|(_, _, s)| *s)
        .expect("every model kind has a plugin name")
}

/// The model a `model` entry names, as the plugin reads it (case-insensitive).
pub fn model_from_name(name: &str) -> Option<ModelKind> {
    let lower = name.to_ascii_lowercase();
    MODEL_NAMES
        .iter()
        .find(|(_, _, spellings)| spellings.contains(&lower.as_str()))
        .map(|(k, _, _)| *k)
}

/// The suspension's viscous stress of eqs. 9-10, `tau_ij = eta_ijkl D_kl`, for the
/// directional viscosities `eta` (eq. 11 in a [`ViscosityForm`]), the orientation `a`, its
/// fourth-order tensor `a4` (the plugin: IBOF5) and the rate of deformation `d`:
/// `tau = c1 A4:D + c2 (tr(D) A + (A:D) I) + 2 c3 (A.D + D.A) + c4 tr(D) I + 2 eta23 D`
/// with `c1 = eta11 - 4 eta12 + eta23`, `c2 = eta23 - eta11/3`, `c3 = eta12 - eta23`,
/// `c4 = eta11/9 - eta23` (the plugin's `fiberStress::extraStress` before the implicit
/// part is taken off). The `tr(D)` terms vanish for an incompressible flow.
pub fn fiber_stress(
    eta: &PipesViscosities,
    a: &SymTensor,
    a4: &Tensor4,
    d: &SymTensor,
) -> SymTensor {
    let c1 = eta.eta11 - 4.0 * eta.eta12 + eta.eta23;
    let c2 = eta.eta23 - eta.eta11 / 3.0;
    let c3 = eta.eta12 - eta.eta23;
    let c4 = eta.eta11 / 9.0 - eta.eta23;
    let tr_d = d.trace();
    a4.ddot(d)
        .scale(c1)
        .add(
            &a.scale(tr_d)
                .add(&SymTensor::IDENTITY.scale(a.ddot(d)))
                .scale(c2),
        )
        // A.D + D.A = 2 sym(A.D)
        .add(&a.dot_sym(d).scale(4.0 * c3))
        .add(&SymTensor::IDENTITY.scale(c4 * tr_d))
        .add(&d.scale(2.0 * eta.eta23))
}

/// What the `anisotropicViscosity` fvOption adds to the momentum equation explicitly
/// (its `tauFiber`, before the phase weighting): [`fiber_stress`] minus the part
/// `2 nu_implicit dev(D)` the solver treats implicitly.
pub fn explicit_fiber_stress(
    eta: &PipesViscosities,
    a: &SymTensor,
    a4: &Tensor4,
    d: &SymTensor,
    nu_implicit: f64,
) -> SymTensor {
    let dev_d = d.sub(&SymTensor::IDENTITY.scale(d.trace() / 3.0));
    fiber_stress(eta, a, a4, d).sub(&dev_d.scale(2.0 * nu_implicit))
}

/// Factor on [`max_directional_viscosity`] for the implicit viscosity. The bound holds
/// for the exact fourth-order tensor; the plugin uses the IBOF5 closure, whose `A4` is
/// not exactly `<pppp>` (`implicit_part_bounds_the_effective_viscosity` measures how far
/// it goes beyond the bound), and the margin covers that.
pub const STABILITY_MARGIN: f64 = 1.1;

/// The largest directional viscosity `mu = (D : tau(A, D)) / (2 D : D)` of eqs. 9-11 over
/// all orientation states `A = <p p>` and traceless `D`, for the exact fourth-order tensor
/// `A4 = <p p p p>`.
///
/// With trace-free `D` the `delta_kl D_kl` terms of eq. 10 vanish and
/// `D : tau = c1 X + 4 c3 Y + 2 eta23 D:D`, where `c1 = eta11 - 4 eta12 + eta23`,
/// `c3 = eta12 - eta23`, `X = D:A4:D = <(p.D.p)^2>` and `Y = tr(A D D) = <|D p|^2>`.
/// `0 <= X <= Y` (Cauchy-Schwarz, `|p| = 1`) and `Y <= 2/3 D:D` (the largest squared
/// eigenvalue of a traceless `D`), so
/// `mu <= eta23 + max(c1 + 4 c3, 4 c3, 0)/3`: with `c1 + 4 c3` the largest, reached by
/// aligned fibers under uniaxial extension along them (`X = Y = 2/3 D:D`); with `4 c3`,
/// by a shear or extension across them at the largest `Y`; otherwise `eta23`, by a
/// deformation that does not stretch the fibers.
pub fn max_directional_viscosity(eta: &PipesViscosities) -> f64 {
    let c1 = eta.eta11 - 4.0 * eta.eta12 + eta.eta23;
    let c3 = eta.eta12 - eta.eta23;
    eta.eta23 + (c1 + 4.0 * c3).max(4.0 * c3).max(0.0) / 3.0
}

/// The viscosity the solver treats implicitly with the fiber stress, for matrix viscosity
/// `nu_matrix`, volume fraction `phi` and geometric aspect ratio `r` (eq. 11 in `form`):
/// [`STABILITY_MARGIN`] x [`max_directional_viscosity`]. The `anisotropicViscosity`
/// fvOption adds `tau(A, D) - 2 nuImplicit dev(D)` explicitly (lagged); with `nuImplicit`
/// at least every mode's effective viscosity `mu` that explicit part only removes
/// viscosity, and the amplification of a diffusion mode, `|mu - nuImplicit| /
/// nuImplicit`, is below 1 at any time step. With `nu = eta23` (the isotropic part) the
/// explicit remainder is more than twice the implicit part along aligned fibers and the
/// cuboid blew up within 6 s with `A` frozen at `diag(1,0,0)`.
pub fn implicit_viscosity(form: ViscosityForm, nu_matrix: f64, phi: f64, r: f64) -> f64 {
    STABILITY_MARGIN * max_directional_viscosity(&directional_viscosities(form, nu_matrix, phi, r))
}

/// A dictionary the plugin would refuse: the entry and why. Display: `entry: message`
/// (or the message alone for the dictionary as a whole).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{message}")]
pub struct DictError {
    pub message: String,
}

fn bad(message: impl Into<String>) -> DictError {
    DictError {
        message: message.into(),
    }
}

/// The numbers of entry `key` (a list `( ... )` or a `List<scalar>`), None if absent or
/// not all numbers.
pub fn numbers(d: &FoamDict, key: &str) -> Option<Vec<f64>> {
    let toks = d.get_tokens(key)?;
    let mut out = Vec::new();
    for t in toks {
        match &t.kind {
            TokenKind::Punct('(') | TokenKind::Punct(')') => {}
            TokenKind::Num(x) => out.push(*x),
            TokenKind::Int(i) => out.push(*i as f64),
            TokenKind::List { values, .. } => out.extend(values.expand(values.len()?)?),
            _ => return None,
        }
    }
    Some(out)
}

/// The words of entry `key` (a list `(a b)`), None if absent or not all words.
fn words(d: &FoamDict, key: &str) -> Option<Vec<String>> {
    let toks = d.get_tokens(key)?;
    let mut out = Vec::new();
    for t in toks {
        match &t.kind {
            TokenKind::Punct('(') | TokenKind::Punct(')') => {}
            TokenKind::Word(w) | TokenKind::Str(w) => out.push(w.clone()),
            _ => return None,
        }
    }
    Some(out)
}

/// OpenFOAM's Switch words (`on`/`off`, `yes`/`no`, ...), None if absent or not a switch.
pub fn switch(d: &FoamDict, key: &str) -> Option<bool> {
    match d.get_tokens(key)? {
        [t] => match &t.kind {
            TokenKind::Word(w) | TokenKind::Str(w) => match w.to_ascii_lowercase().as_str() {
                "on" | "yes" | "true" | "y" | "t" => Some(true),
                "off" | "no" | "false" | "n" | "f" | "none" => Some(false),
                _ => None,
            },
            TokenKind::Int(i) => Some(*i != 0),
            _ => None,
        },
        _ => None,
    }
}

fn word_or(d: &FoamDict, key: &str, default: &str) -> String {
    d.get_word(key).unwrap_or(default).to_string()
}

fn number(d: &FoamDict, key: &str) -> Result<f64, DictError> {
    d.get_f64(key).ok_or_else(|| bad(format!("no '{key}'")))
}

fn libs_value(libs: &[String]) -> Value {
    Value::list(libs.iter().map(|l| Value::string(l.clone())))
}

/// The `fiberOrientation` function object: transports and evolves an orientation field.
#[derive(Debug, Clone, PartialEq)]
pub struct FiberOrientation {
    /// `libs`: the plugin library (empty: not written; the top-level `libs` loads it).
    pub libs: Vec<String>,
    /// `field`: the orientation field (default `A`).
    pub field: String,
    /// `U`, `phi`: the velocity and flux fields (defaults `U`, `phi`).
    pub u: String,
    pub phi: String,
    /// `model` and its parameters; `aspectRatio` is the *effective* one (eq. 17 applied).
    pub model: ModelSpec,
    /// `projection`: clip negative eigenvalues and renormalise after each step.
    pub projection: bool,
    /// `maxStrainPerSubstep`: RK4 sub-steps of the source with `|L| h` at most this
    /// (None, or 0: one Euler step per time step).
    pub max_strain_per_substep: Option<f64>,
    /// `maxCourant`: orientation sub-cycles of at most this Courant number with the flow
    /// frozen over the step (None, or 0: one cycle).
    pub max_courant: Option<f64>,
}

impl FiberOrientation {
    /// A function object for `model` on field `field` with the default `U` and `phi`,
    /// projection off, no sub-steps.
    pub fn new(libs: Vec<String>, field: impl Into<String>, model: ModelSpec) -> Self {
        FiberOrientation {
            libs,
            field: field.into(),
            u: "U".into(),
            phi: "phi".into(),
            model,
            projection: false,
            max_strain_per_substep: None,
            max_courant: None,
        }
    }

    /// Whether the plugin sub-steps the source (then it does not take the paper's one
    /// Euler step per `deltaT`).
    pub fn substeps(&self) -> bool {
        self.max_strain_per_substep.unwrap_or(0.0) > 0.0
    }

    /// `type libs field U phi model aspectRatio [CI] [kappa] [b] [D] [CM] [Omega]
    /// [alpha beta] projection [maxStrainPerSubstep] [maxCourant]`.
    pub fn to_dict(&self) -> Dict {
        let m = &self.model;
        let mut d = Dict::new().entry("type", Value::word("fiberOrientation"));
        if !self.libs.is_empty() {
            d.push_entry("libs", libs_value(&self.libs));
        }
        let mut d = d
            .entry("field", Value::word(self.field.clone()))
            .entry("U", Value::word(self.u.clone()))
            .entry("phi", Value::word(self.phi.clone()))
            .entry("model", Value::word(model_name(m.kind)))
            .entry("aspectRatio", m.aspect_ratio);
        if m.kind.uses_ci() {
            d.push_entry("CI", m.ci);
        }
        if m.kind.uses_kappa() {
            d.push_entry("kappa", m.kappa);
        }
        if m.kind.uses_b() {
            d.push_entry("b", Value::list(m.b));
        }
        if m.kind.uses_d() {
            d.push_entry("D", Value::list(m.d));
        }
        if m.kind.uses_cm() {
            d.push_entry("CM", m.cm);
        }
        if m.kind.uses_omega() {
            d.push_entry("Omega", m.omega);
        }
        if m.kind.uses_rpr() {
            d.push_entry("alpha", m.alpha);
            d.push_entry("beta", m.beta);
        }
        d.push_entry(
            "projection",
            Value::word(if self.projection { "on" } else { "off" }),
        );
        if let Some(s) = self.max_strain_per_substep {
            d.push_entry("maxStrainPerSubstep", s);
        }
        if let Some(c) = self.max_courant {
            d.push_entry("maxCourant", c);
        }
        d
    }

    /// The function object as the plugin reads it: `aspectRatio` or `xi` (turned back
    /// into the aspect ratio `sqrt((1 + xi)/(1 - xi))`), the model's parameters, the
    /// defaults of the C++.
    pub fn from_dict(d: &FoamDict) -> Result<FiberOrientation, DictError> {
        let name = d.get_word("model").ok_or_else(|| bad("no 'model'"))?;
        let kind = model_from_name(name).ok_or_else(|| bad(format!("unknown model '{name}'")))?;
        let aspect_ratio = match (d.get_f64("aspectRatio"), d.get_f64("xi")) {
            (Some(r), None) => r,
            (None, Some(xi)) if xi > -1.0 && xi < 1.0 => ((1.0 + xi) / (1.0 - xi)).sqrt(),
            (None, Some(xi)) => return Err(bad(format!("xi = {xi} is not in (-1, 1)"))),
            _ => return Err(bad("give exactly one of 'aspectRatio' and 'xi'")),
        };
        let ci = if kind.uses_ci() {
            number(d, "CI")?
        } else {
            0.0
        };
        let kappa = if kind.uses_kappa() {
            number(d, "kappa")?
        } else {
            1.0
        };
        let b = if kind.uses_b() {
            let v = numbers(d, "b").ok_or_else(|| bad("no 'b'"))?;
            <[f64; 5]>::try_from(v.as_slice())
                .map_err(|_| bad(format!("'b' has {} numbers, 5 expected", v.len())))?
        } else {
            [0.0; 5]
        };
        let mut model = ModelSpec {
            ci,
            kappa,
            b,
            ..ModelSpec::new(kind, aspect_ratio)
        };
        if kind.uses_d() {
            let v = numbers(d, "D").ok_or_else(|| bad("no 'D'"))?;
            model.d = <[f64; 3]>::try_from(v.as_slice())
                .map_err(|_| bad(format!("'D' has {} numbers, 3 expected", v.len())))?;
        }
        if kind.uses_cm() {
            model.cm = number(d, "CM")?;
        }
        if kind.uses_omega() {
            model.omega = number(d, "Omega")?;
        }
        if kind.uses_rpr() {
            // `lookupOrDefault` in the plugin: 0 when absent.
            model.alpha = d.get_f64("alpha").unwrap_or(0.0);
            model.beta = d.get_f64("beta").unwrap_or(0.0);
        }
        model.validate().map_err(|e| bad(e.to_string()))?;
        Ok(FiberOrientation {
            libs: words(d, "libs").unwrap_or_default(),
            field: word_or(d, "field", "A"),
            u: word_or(d, "U", "U"),
            phi: word_or(d, "phi", "phi"),
            model,
            projection: switch(d, "projection").unwrap_or(false),
            max_strain_per_substep: d.get_f64("maxStrainPerSubstep"),
            max_courant: d.get_f64("maxCourant"),
        })
    }
}

/// The enabled `fiberOrientation` function objects of a parsed `controlDict`: (name,
/// dictionary), in file order.
pub fn fiber_orientation_objects(control: &FoamDict) -> Vec<(&str, &FoamDict)> {
    let Some(functions) = control.get_dict("functions") else {
        return Vec::new();
    };
    functions
        .entries
        .iter()
        .filter_map(|e| match &e.value {
            EntryValue::Dict(d)
                if d.get_word("type") == Some("fiberOrientation")
                    && switch(d, "enabled") != Some(false) =>
            {
                Some((e.key.as_str(), d))
            }
            _ => None,
        })
        .collect()
}

/// A `fiberOrientation` function object of a case's `controlDict`.
#[derive(Debug, Clone, PartialEq)]
pub struct FiberObject {
    /// Its name in `functions`.
    pub name: String,
    /// The orientation field (`field`, default `A`).
    pub field: String,
    /// `projection` (default off).
    pub projection: bool,
    /// `maxStrainPerSubstep` (per-cell RK4 sub-steps of the source; 0 or absent: off).
    pub max_strain_per_substep: f64,
    /// The whole dictionary as the plugin reads it, or why the plugin would refuse it.
    pub config: Result<FiberOrientation, DictError>,
}

impl FiberObject {
    /// Whether the plugin sub-steps the source (then it does not take the paper's one
    /// Euler step per `deltaT`, and the checked reference is Dormand-Prince).
    pub fn substeps(&self) -> bool {
        self.max_strain_per_substep > 0.0
    }
}

/// The enabled `fiberOrientation` function objects of `case/system/controlDict`, in file
/// order.
pub fn read_fiber_objects(case: &std::path::Path) -> Result<Vec<FiberObject>, FoamError> {
    let parsed = read_dict(&case.join("system").join("controlDict"))?;
    Ok(fiber_orientation_objects(&parsed.body)
        .into_iter()
        .map(|(name, d)| FiberObject {
            name: name.to_string(),
            field: word_or(d, "field", "A"),
            projection: switch(d, "projection").unwrap_or(false),
            max_strain_per_substep: d.get_f64("maxStrainPerSubstep").unwrap_or(0.0),
            config: FiberOrientation::from_dict(d),
        })
        .collect())
}

/// The matrix viscosity of the `anisotropicViscosity` fvOption.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MatrixViscosity {
    /// `nu` (kinematic, m2/s), and `nuImplicit` (None: the solver's `nu`).
    Constant { nu: f64, nu_implicit: Option<f64> },
    /// `nuField` (a registered kinematic viscosity field, e.g. `castroMacosko`'s
    /// `nuMatrix`) and `implicitFactor` (the solver's viscosity over the field's; None:
    /// the one the field's viscosity model publishes, see [`CastroMacoskoDict`], else 1).
    Field {
        nu_field: &'static str,
        implicit_factor: Option<f64>,
    },
}

/// The `anisotropicViscosity` fvOption: the Pipes fiber stress (eqs. 9-11) in the
/// momentum equation, the part beyond the solver's implicit viscosity explicitly.
#[derive(Debug, Clone, PartialEq)]
pub struct AnisotropicViscosity {
    /// `fields` (default `(U)`).
    pub fields: Vec<String>,
    /// `A`: the orientation field (default `A`).
    pub a: String,
    /// `volumeFraction` and the *geometric* `aspectRatio` (eq. 11 takes it).
    pub volume_fraction: f64,
    pub aspect_ratio: f64,
    /// `phase`: the VOF phase fraction the stress is weighted with (interFoam).
    pub phase: Option<String>,
    pub matrix: MatrixViscosity,
    /// `viscosityForm` (default `printed`): how eq. 11 feeds eq. 10.
    pub viscosity_form: ViscosityForm,
}

impl AnisotropicViscosity {
    /// The fvOption's entry (`type anisotropicViscosity; active yes;
    /// anisotropicViscosityCoeffs { ... }`), to be put under a name in `fvOptions`.
    pub fn to_dict(&self) -> Dict {
        let mut c = Dict::new()
            .entry(
                "fields",
                Value::list(self.fields.iter().map(|f| Value::word(f.clone()))),
            )
            .entry("A", Value::word(self.a.clone()))
            .entry("volumeFraction", self.volume_fraction)
            .entry("aspectRatio", self.aspect_ratio)
            .entry(
                "viscosityForm",
                Value::word(self.viscosity_form.foam_name()),
            );
        if let Some(p) = &self.phase {
            c.push_entry("phase", Value::word(p.clone()));
        }
        match self.matrix {
            MatrixViscosity::Constant { nu, nu_implicit } => {
                c.push_entry("nu", nu);
                if let Some(n) = nu_implicit {
                    c.push_entry("nuImplicit", n);
                }
            }
            MatrixViscosity::Field {
                nu_field,
                implicit_factor,
            } => {
                c.push_entry("nuField", Value::word(nu_field));
                if let Some(k) = implicit_factor {
                    c.push_entry("implicitFactor", k);
                }
            }
        }
        Dict::new()
            .entry("type", Value::word("anisotropicViscosity"))
            .entry("active", Value::word("yes"))
            .sub("anisotropicViscosityCoeffs", c)
    }

    /// The fvOption as the plugin reads it (`d`: the fvOption's entry). `mu` with `rho`
    /// is turned into `nu`; a `nuField` other than `nuMatrix` is refused (foamfit only
    /// writes that one).
    pub fn from_dict(d: &FoamDict) -> Result<AnisotropicViscosity, DictError> {
        if d.get_word("type") != Some("anisotropicViscosity") {
            return Err(bad("type: not anisotropicViscosity"));
        }
        let c = d
            .get_dict("anisotropicViscosityCoeffs")
            .ok_or_else(|| bad("no 'anisotropicViscosityCoeffs'"))?;
        let matrix = match (c.get_word("nuField"), c.get_f64("nu"), c.get_f64("mu")) {
            (Some("nuMatrix"), None, None) => MatrixViscosity::Field {
                nu_field: "nuMatrix",
                implicit_factor: c.get_f64("implicitFactor"),
            },
            (Some(f), None, None) => {
                return Err(bad(format!("nuField '{f}': foamfit knows only nuMatrix")))
            }
            (None, Some(nu), None) => MatrixViscosity::Constant {
                nu,
                nu_implicit: c.get_f64("nuImplicit"),
            },
            (None, None, Some(mu)) => MatrixViscosity::Constant {
                nu: mu / number(c, "rho")?,
                nu_implicit: c.get_f64("nuImplicit"),
            },
            _ => {
                return Err(bad(
                    "give exactly one of 'nu', 'mu' (with 'rho') and 'nuField'",
                ))
            }
        };
        Ok(AnisotropicViscosity {
            fields: words(c, "fields").unwrap_or_else(|| vec!["U".into()]),
            a: word_or(c, "A", "A"),
            volume_fraction: number(c, "volumeFraction")?,
            aspect_ratio: number(c, "aspectRatio")?,
            phase: c
                .get_word("phase")
                .filter(|p| *p != "none")
                .map(str::to_string),
            matrix,
            viscosity_form: match c.get_word("viscosityForm") {
                None => ViscosityForm::Printed,
                Some(w) => ViscosityForm::from_foam_name(w).ok_or_else(|| {
                    bad(format!(
                        "viscosityForm '{w}': printed, consistent or dinhArmstrong"
                    ))
                })?,
            },
        })
    }
}

/// The `castroMacosko` viscosity model's coefficients (`castroMacoskoCoeffs`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CastroMacoskoDict {
    pub model: CastroMacosko,
    /// `rho` (kg/m3): `nu = eta/rho`.
    pub rho: f64,
    /// `implicitFactor`: the solver's viscosity over `nuMatrix` (default 1). The one
    /// place of the factor: the plugin publishes it as `implicitFactor(nuMatrix)`, and the
    /// `anisotropicViscosity` fvOption and `thermosetEnergy` read it from there
    /// (`of-plugin/core/matrixImplicitFactor.H`); their own entry, if given, must agree.
    pub implicit_factor: f64,
    /// `TDefault` (K): the temperature until `T` is registered.
    pub t_default: f64,
}

impl CastroMacoskoDict {
    /// `castroMacoskoCoeffs { B Tb n tauStar alphaGel C1 C2 etaMax rho implicitFactor T
    /// cure TDefault nuMatrix }` (fields `T`, `cure`, `nuMatrix`).
    pub fn to_dict(&self) -> Dict {
        let cm = &self.model;
        Dict::new()
            .entry("B", cm.b)
            .entry("Tb", cm.tb)
            .entry("n", cm.n)
            .entry("tauStar", cm.tau_star)
            .entry("alphaGel", cm.alpha_gel)
            .entry("C1", cm.c1)
            .entry("C2", cm.c2)
            .entry("etaMax", cm.eta_max)
            .entry("rho", self.rho)
            .entry("implicitFactor", self.implicit_factor)
            .entry("T", Value::word("T"))
            .entry("cure", Value::word("cure"))
            .entry("TDefault", self.t_default)
            .entry("nuMatrix", Value::word("nuMatrix"))
    }

    /// The coefficients as the plugin reads them (`d`: `castroMacoskoCoeffs`).
    pub fn from_dict(d: &FoamDict) -> Result<CastroMacoskoDict, DictError> {
        let model = CastroMacosko {
            b: number(d, "B")?,
            tb: number(d, "Tb")?,
            n: number(d, "n")?,
            tau_star: number(d, "tauStar")?,
            alpha_gel: number(d, "alphaGel")?,
            c1: number(d, "C1")?,
            c2: number(d, "C2")?,
            eta_max: number(d, "etaMax")?,
        };
        model.validate().map_err(|e| bad(e.to_string()))?;
        Ok(CastroMacoskoDict {
            model,
            rho: number(d, "rho")?,
            implicit_factor: d.get_f64("implicitFactor").unwrap_or(1.0),
            t_default: number(d, "TDefault")?,
        })
    }
}

/// Density, specific heat and conductivity of a phase (`melt { rho cp lambda }`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhaseThermal {
    pub rho: f64,
    pub cp: f64,
    pub lambda: f64,
}

impl PhaseThermal {
    fn to_dict(self) -> Dict {
        Dict::new()
            .entry("rho", self.rho)
            .entry("cp", self.cp)
            .entry("lambda", self.lambda)
    }
    fn from_dict(d: &FoamDict, name: &str) -> Result<PhaseThermal, DictError> {
        let d = d
            .get_dict(name)
            .ok_or_else(|| bad(format!("no '{name}'")))?;
        let get = |k: &str| number(d, k).map_err(|e| bad(format!("{name}: {e}")));
        Ok(PhaseThermal {
            rho: get("rho")?,
            cp: get("cp")?,
            lambda: get("lambda")?,
        })
    }
}

/// The `thermosetEnergy` function object: degree of cure (Kamal-Sourour) and temperature
/// (eq. 8 with viscous heating), with the matrix viscosity from the field `nuMatrix`.
#[derive(Debug, Clone, PartialEq)]
pub struct ThermosetEnergy {
    pub libs: Vec<String>,
    /// `phase`: the melt's VOF phase fraction (interFoam; then `air` is needed).
    pub phase: Option<String>,
    /// `implicitFactor` (None: with `nuMatrix`, the castroMacosko one, which foamfit
    /// writes; given, it must agree with it).
    pub implicit_factor: Option<f64>,
    pub viscous_heating: bool,
    pub melt: PhaseThermal,
    pub air: Option<PhaseThermal>,
    pub cure: KamalSourour,
}

impl ThermosetEnergy {
    /// `type libs T cure [phase] phi U nuMatrix tauFiber implicitFactor viscousHeating
    /// melt [air] kamalSourour` (fields `T`, `cure`, `phi`, `U`, `nuMatrix`, `tauFiber`).
    pub fn to_dict(&self) -> Dict {
        let mut d = Dict::new().entry("type", Value::word("thermosetEnergy"));
        if !self.libs.is_empty() {
            d.push_entry("libs", libs_value(&self.libs));
        }
        let mut d = d
            .entry("T", Value::word("T"))
            .entry("cure", Value::word("cure"));
        if let Some(p) = &self.phase {
            d.push_entry("phase", Value::word(p.clone()));
        }
        let ks = &self.cure;
        let mut d = d
            .entry("phi", Value::word("phi"))
            .entry("U", Value::word("U"))
            .entry("nuMatrix", Value::word("nuMatrix"))
            .entry("tauFiber", Value::word("tauFiber"));
        if let Some(k) = self.implicit_factor {
            d.push_entry("implicitFactor", k);
        }
        let mut d = d
            .entry(
                "viscousHeating",
                Value::word(if self.viscous_heating { "yes" } else { "no" }),
            )
            .sub("melt", self.melt.to_dict());
        if let Some(air) = self.air {
            d.push_sub("air", air.to_dict());
        }
        d.sub(
            "kamalSourour",
            Dict::new()
                .entry("A1", ks.a1)
                .entry("E1", ks.e1)
                .entry("A2", ks.a2)
                .entry("E2", ks.e2)
                .entry("m", ks.m)
                .entry("n", ks.n)
                .entry("heatOfReaction", ks.heat_of_reaction),
        )
    }

    /// The function object as the plugin reads it (with `nuMatrix`, not a constant `nu`).
    pub fn from_dict(d: &FoamDict) -> Result<ThermosetEnergy, DictError> {
        if d.get("nu").is_some() {
            return Err(bad("'nu': foamfit reads only the nuMatrix form"));
        }
        let phase = d
            .get_word("phase")
            .filter(|p| *p != "none")
            .map(str::to_string);
        let ks = d
            .get_dict("kamalSourour")
            .ok_or_else(|| bad("no 'kamalSourour'"))?;
        let k = |key: &str| number(ks, key).map_err(|e| bad(format!("kamalSourour: {e}")));
        let cure = KamalSourour {
            a1: k("A1")?,
            e1: k("E1")?,
            a2: k("A2")?,
            e2: k("E2")?,
            m: k("m")?,
            n: k("n")?,
            heat_of_reaction: k("heatOfReaction")?,
        };
        cure.validate()
            .map_err(|e| bad(format!("kamalSourour: {e}")))?;
        Ok(ThermosetEnergy {
            libs: words(d, "libs").unwrap_or_default(),
            air: match phase {
                Some(_) => Some(PhaseThermal::from_dict(d, "air")?),
                None => None,
            },
            phase,
            implicit_factor: d.get_f64("implicitFactor"),
            viscous_heating: switch(d, "viscousHeating").unwrap_or(true),
            melt: PhaseThermal::from_dict(d, "melt")?,
            cure,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numerics::closure::ClosureKind;
    use crate::openfoam::format::dict::FoamFileWriter;
    use crate::openfoam::format::parse::parse_bytes;
    use std::path::Path;

    fn parse(d: Dict) -> FoamDict {
        let text = FoamFileWriter::new("dictionary", "test")
            .body(Dict::new().sub("x", d))
            .render()
            .unwrap();
        parse_bytes(Path::new("test"), text.as_bytes())
            .unwrap()
            .body
            .get_dict("x")
            .unwrap()
            .clone()
    }

    #[test]
    fn model_names_round_trip_and_take_the_plugins_spellings() {
        for kind in ModelKind::ALL {
            assert_eq!(model_from_name(model_name(kind)), Some(kind));
            assert_eq!(
                model_spellings(kind)[0],
                model_name(kind).to_ascii_lowercase()
            );
            for s in model_spellings(kind) {
                assert_eq!(model_from_name(&s.to_ascii_uppercase()), Some(kind));
            }
        }
        assert_eq!(
            model_from_name("Folgar-Tucker"),
            Some(ModelKind::FolgarTucker)
        );
        assert_eq!(model_from_name("ard_RSC"), Some(ModelKind::ArdRsc));
        assert_eq!(model_from_name("ARD"), None);
    }

    #[test]
    fn dictionaries_round_trip() {
        let ard = ModelSpec {
            kappa: 0.5275,
            b: [8.2314e-4, 2.6519e-12, 0.0099, 6.5115e-15, 2.3331e-14],
            ..ModelSpec::new(ModelKind::ArdRsc, 15.42)
        };
        let mrd = ModelSpec {
            ci: 0.0198,
            d: [1.0, 0.4796, 0.012],
            ..ModelSpec::new(ModelKind::Mrd, 15.42)
        };
        let iard = ModelSpec {
            ci: 0.0562,
            cm: 0.9977,
            alpha: 0.6,
            beta: 0.05,
            ..ModelSpec::new(ModelKind::IardRpr, 15.42)
        };
        let pard = ModelSpec {
            ci: 0.02,
            omega: 0.9,
            alpha: 0.6,
            ..ModelSpec::new(ModelKind::PardRpr, 15.42)
        };
        for model in [ard, mrd, iard, pard] {
            let mut fo = FiberOrientation::new(vec!["/x/libfoamfitFiber.so".into()], "A_ft", model);
            fo.projection = true;
            fo.max_strain_per_substep = Some(0.25);
            fo.max_courant = Some(2.0);
            assert_eq!(
                FiberOrientation::from_dict(&parse(fo.to_dict())).unwrap(),
                fo
            );
        }
        // RPR's alpha and beta are optional in the plugin (0 when absent).
        let d = FiberOrientation::new(vec![], "A", iard)
            .to_dict()
            .without("alpha")
            .without("beta");
        let read = FiberOrientation::from_dict(&parse(d)).unwrap();
        assert_eq!((read.model.alpha, read.model.beta), (0.0, 0.0));
        // A missing required entry is named.
        let d = FiberOrientation::new(vec![], "A", mrd)
            .to_dict()
            .without("D");
        assert_eq!(
            FiberOrientation::from_dict(&parse(d)).unwrap_err().message,
            "no 'D'"
        );

        for (matrix, viscosity_form) in [
            (
                MatrixViscosity::Constant {
                    nu: 0.787,
                    nu_implicit: Some(3.5),
                },
                ViscosityForm::Printed,
            ),
            (
                MatrixViscosity::Field {
                    nu_field: "nuMatrix",
                    implicit_factor: Some(3.6),
                },
                ViscosityForm::DinhArmstrong,
            ),
            (
                MatrixViscosity::Field {
                    nu_field: "nuMatrix",
                    implicit_factor: None,
                },
                ViscosityForm::Consistent,
            ),
        ] {
            let av = AnisotropicViscosity {
                fields: vec!["U".into()],
                a: "A".into(),
                volume_fraction: 0.1,
                aspect_ratio: 22.16,
                phase: Some("alpha.melt".into()),
                matrix,
                viscosity_form,
            };
            assert_eq!(
                AnisotropicViscosity::from_dict(&parse(av.to_dict())).unwrap(),
                av
            );
        }

        let material = crate::openfoam::scene::plate::Material::default_material();
        let th = material.thermoset(Path::new("m.toml")).unwrap();
        let cm = CastroMacoskoDict {
            model: th.viscosity,
            rho: 1270.0,
            implicit_factor: 3.6,
            t_default: th.temperature_inlet,
        };
        assert_eq!(
            CastroMacoskoDict::from_dict(&parse(cm.to_dict())).unwrap(),
            cm
        );
        let te = ThermosetEnergy {
            libs: vec!["libfoamfitFiber.so".into()],
            phase: Some("alpha.melt".into()),
            implicit_factor: None,
            viscous_heating: true,
            melt: PhaseThermal {
                rho: 1270.0,
                cp: 1500.0,
                lambda: 0.5,
            },
            air: Some(PhaseThermal {
                rho: 1.0,
                cp: 1006.0,
                lambda: 0.026,
            }),
            cure: th.cure,
        };
        assert_eq!(
            ThermosetEnergy::from_dict(&parse(te.to_dict())).unwrap(),
            te
        );
    }

    #[test]
    fn readers_refuse_what_the_plugin_refuses() {
        let fo = |extra: Dict| parse(extra.entry("type", Value::word("fiberOrientation")));
        let e = FiberOrientation::from_dict(&fo(Dict::new()
            .entry("model", Value::word("FT"))
            .entry("aspectRatio", 10.0)))
        .unwrap_err();
        assert_eq!(e.to_string(), "no 'CI'");
        let e = FiberOrientation::from_dict(&fo(Dict::new()
            .entry("model", Value::word("FT"))
            .entry("aspectRatio", 10.0)
            .entry("xi", 0.9)
            .entry("CI", 0.01)))
        .unwrap_err();
        assert!(e.to_string().contains("exactly one"), "{e}");
        let e = AnisotropicViscosity::from_dict(&parse(
            Dict::new()
                .entry("type", Value::word("anisotropicViscosity"))
                .sub(
                    "anisotropicViscosityCoeffs",
                    Dict::new()
                        .entry("volumeFraction", 0.1)
                        .entry("aspectRatio", 20.0)
                        .entry("nu", 1.0)
                        .entry("viscosityForm", Value::word("pipes")),
                ),
        ))
        .unwrap_err();
        assert!(
            e.to_string()
                .contains("viscosityForm 'pipes': printed, consistent or dinhArmstrong"),
            "{e}"
        );
        let e = AnisotropicViscosity::from_dict(&parse(
            Dict::new()
                .entry("type", Value::word("anisotropicViscosity"))
                .sub(
                    "anisotropicViscosityCoeffs",
                    Dict::new()
                        .entry("volumeFraction", 0.1)
                        .entry("aspectRatio", 20.0)
                        .entry("nu", 1.0)
                        .entry("nuField", Value::word("nuMatrix")),
                ),
        ))
        .unwrap_err();
        assert!(e.to_string().contains("exactly one"), "{e}");
    }

    /// eq. 9-10 in full index form: tau_ij = eta_ijkl D_kl.
    fn tau(
        eta: &PipesViscosities,
        a: &SymTensor,
        a4: &Tensor4,
        d: &[[f64; 3]; 3],
    ) -> [[f64; 3]; 3] {
        let del = |i: usize, j: usize| if i == j { 1.0 } else { 0.0 };
        let (e11, e12, e23) = (eta.eta11, eta.eta12, eta.eta23);
        let mut t = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                for k in 0..3 {
                    for l in 0..3 {
                        let v = (e11 - 4.0 * e12 + e23) * a4.get(i, j, k, l)
                            + (-e11 / 3.0 + e23)
                                * (a.get(i, j) * del(k, l) + a.get(k, l) * del(i, j))
                            + (e12 - e23)
                                * (a.get(i, k) * del(j, l)
                                    + a.get(i, l) * del(j, k)
                                    + a.get(j, l) * del(i, k)
                                    + a.get(j, k) * del(i, l))
                            + (e11 / 9.0 - e23) * del(i, j) * del(k, l)
                            + e23 * (del(i, k) * del(j, l) + del(i, l) * del(j, k));
                        t[i][j] += v * d[k][l];
                    }
                }
            }
        }
        t
    }

    /// The effective viscosity `D:tau / (2 D:D)` of a deformation.
    fn mu(eta: &PipesViscosities, a: &SymTensor, a4: &Tensor4, d: &[[f64; 3]; 3]) -> f64 {
        let t = tau(eta, a, a4, d);
        let (mut dt, mut dd) = (0.0, 0.0);
        for i in 0..3 {
            for j in 0..3 {
                dt += d[i][j] * t[i][j];
                dd += d[i][j] * d[i][j];
            }
        }
        dt / (2.0 * dd)
    }

    /// `<pppp>` of fibers along `ps` with weights `ws` (sum 1): the exact A4 and its A.
    fn exact(ps: &[[f64; 3]], ws: &[f64]) -> (SymTensor, Tensor4) {
        let a4 = Tensor4::from_fn(|i, j, k, l| {
            ps.iter()
                .zip(ws)
                .map(|(p, w)| w * p[i] * p[j] * p[k] * p[l])
                .sum()
        });
        let mut a = [0.0; 6];
        for (p, w) in ps.iter().zip(ws) {
            let s = SymTensor::aligned(*p).0;
            for c in 0..6 {
                a[c] += w * s[c];
            }
        }
        (SymTensor(a), a4)
    }

    /// A small deterministic generator (tests only): uniform in [0, 1).
    struct Lcg(u64);
    impl Lcg {
        fn next(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
        fn unit(&mut self) -> [f64; 3] {
            loop {
                let v = [
                    2.0 * self.next() - 1.0,
                    2.0 * self.next() - 1.0,
                    2.0 * self.next() - 1.0,
                ];
                let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
                if n > 0.1 && n <= 1.0 {
                    return [v[0] / n, v[1] / n, v[2] / n];
                }
            }
        }
        fn traceless(&mut self) -> [[f64; 3]; 3] {
            let mut d = [[0.0; 3]; 3];
            for i in 0..3 {
                for j in i..3 {
                    let v = 2.0 * self.next() - 1.0;
                    d[i][j] = v;
                    d[j][i] = v;
                }
            }
            let tr = (d[0][0] + d[1][1] + d[2][2]) / 3.0;
            for (i, row) in d.iter_mut().enumerate() {
                row[i] -= tr;
            }
            d
        }
    }

    #[test]
    fn implicit_part_bounds_the_effective_viscosity() {
        let extension = [[1.0, 0.0, 0.0], [0.0, -0.5, 0.0], [0.0, 0.0, -0.5]];
        let shear = [[0.0, 0.5, 0.0], [0.5, 0.0, 0.0], [0.0, 0.0, 0.0]];
        let mut rng = Lcg(11);
        let mut ibof_ratio: f64 = 0.0;
        // The paper's suspension (Table 2: phi 0.1, r 22.16), a dilute and a short-fiber
        // one where c3 = eta12 - eta23 > 0 (the aligned-extension value is then not the
        // largest: 4 c3 / 3 is missing from c1/3 + eta23).
        let cases = [(0.1, 22.16), (0.01, 3.0), (0.3, 40.0), (1e-4, 1.0)];
        for (form, (phi, r)) in ViscosityForm::ALL
            .into_iter()
            .flat_map(|f| cases.into_iter().map(move |c| (f, c)))
        {
            let eta = directional_viscosities(form, 1.0, phi, r);
            let bound = max_directional_viscosity(&eta);
            let nu_i = implicit_viscosity(form, 1.0, phi, r);
            let c1 = eta.eta11 - 4.0 * eta.eta12 + eta.eta23;
            let c3 = eta.eta12 - eta.eta23;
            // Aligned fibers, extension along them: exactly eta23 + (c1 + 4 c3)/3.
            let (a, a4) = exact(&[[1.0, 0.0, 0.0]], &[1.0]);
            let aligned_ext = mu(&eta, &a, &a4, &extension);
            assert!((aligned_ext - (eta.eta23 + (c1 + 4.0 * c3) / 3.0)).abs() < 1e-12 * bound);
            // Shear of aligned fibers and of an isotropic state (6 directions +-).
            let aligned_shear = mu(&eta, &a, &a4, &shear);
            let axes = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
            let (ai, a4i) = exact(&axes, &[1.0 / 3.0; 3]);
            for m in [
                aligned_ext,
                aligned_shear,
                mu(&eta, &ai, &a4i, &extension),
                mu(&eta, &ai, &a4i, &shear),
            ] {
                assert!(m <= bound * (1.0 + 1e-12) && m < nu_i, "{m} {bound}");
            }
            // The bound is attained (it is the largest, not just an upper estimate).
            if c1 >= 0.0 && c1 + 4.0 * c3 >= 0.0 {
                assert!(
                    aligned_ext >= bound * (1.0 - 1e-12),
                    "{aligned_ext} {bound}"
                );
            }
            // Random exact states (up to 4 fiber directions) and deformations.
            for _ in 0..2000 {
                let n = 1 + (rng.next() * 4.0) as usize;
                let ps: Vec<[f64; 3]> = (0..n).map(|_| rng.unit()).collect();
                let mut ws: Vec<f64> = (0..n).map(|_| rng.next() + 1e-3).collect();
                let s: f64 = ws.iter().sum();
                ws.iter_mut().for_each(|w| *w /= s);
                let (a, a4) = exact(&ps, &ws);
                let d = rng.traceless();
                let m = mu(&eta, &a, &a4, &d);
                assert!(m <= bound * (1.0 + 1e-12), "{m} > {bound}");
                // The plugin's IBOF5 closure instead of the exact A4.
                let ibof = ClosureKind::Ibof5.build().a4(&a);
                ibof_ratio = ibof_ratio.max(mu(&eta, &a, &ibof, &d) / bound);
            }
        }
        // The margin covers the closure (measured: see the report of this test's run).
        assert!(
            ibof_ratio < STABILITY_MARGIN,
            "IBOF5 reaches {ibof_ratio} x the bound"
        );
        eprintln!("IBOF5: largest effective viscosity / bound = {ibof_ratio:.4}");
    }
    #[test]
    fn fiber_stress_is_eq_10_contracted() {
        // Random exact states, IBOF5 and exact A4, deformations with and without a trace
        // (the tr(D) terms), every viscosity form: the contracted form against the full
        // index sum of eqs. 9-10.
        let mut rng = Lcg(5);
        for form in ViscosityForm::ALL {
            let eta = directional_viscosities(form, 0.7, 0.15, 18.0);
            for n in 0..300 {
                let k = 1 + n % 4;
                let ps: Vec<[f64; 3]> = (0..k).map(|_| rng.unit()).collect();
                let ws = vec![1.0 / k as f64; k];
                let (a, exact_a4) = exact(&ps, &ws);
                let mut d = rng.traceless();
                if n % 2 == 1 {
                    let t = 2.0 * rng.next() - 1.0;
                    (0..3).for_each(|i| d[i][i] += t);
                }
                let ds = SymTensor([d[0][0], d[0][1], d[0][2], d[1][1], d[1][2], d[2][2]]);
                for a4 in [exact_a4, ClosureKind::Ibof5.build().a4(&a)] {
                    let full = tau(&eta, &a, &a4, &d);
                    let full = SymTensor([
                        full[0][0], full[0][1], full[0][2], full[1][1], full[1][2], full[2][2],
                    ]);
                    let scale = full.0.iter().fold(eta.eta11, |m, x| m.max(x.abs()));
                    let got = fiber_stress(&eta, &a, &a4, &ds);
                    assert!(
                        got.max_abs_diff(&full) <= 1e-13 * scale,
                        "{form}: {got:?} vs {full:?}"
                    );
                    // The explicit part: the implicit 2 nu dev(D) off, the rest unchanged.
                    let nu = 3.0;
                    let explicit = explicit_fiber_stress(&eta, &a, &a4, &ds, nu);
                    let dev = ds.sub(&SymTensor::IDENTITY.scale(ds.trace() / 3.0));
                    assert!(explicit.add(&dev.scale(2.0 * nu)).max_abs_diff(&got) <= 1e-13 * scale);
                }
            }
        }
    }
}
