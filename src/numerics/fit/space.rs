//! The search space of a fit: each model's fitted parameters ([`param_defs`]), how each is
//! mapped from the optimizers' unit cube ([`Scale`]), and the conversion between a
//! [`ModelSpec`] and its parameter vector ([`spec_values`], [`spec_from_values`]).

use crate::numerics::fit::FitError;
use crate::numerics::model::{ModelKind, ModelSpec};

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
/// `1 >= D2 >= D3` required in [`crate::numerics::fit::Objective::evaluate`].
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
    }
}
