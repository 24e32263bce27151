//! Fiber and suspension properties: equivalent aspect ratio (paper eq. 17), shape factor,
//! interaction-coefficient correlations (eqs. 13-14) and the anisotropic viscosity
//! coefficients of Pipes et al. (eq. 11).

use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// How the geometric aspect ratio `l/d` of a cylinder is mapped to the aspect ratio of the
/// ellipsoid used in the orientation models.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Equivalent {
    /// Zhang et al. 2011, paper eq. 17 (the paper's choice).
    #[default]
    Zhang,
    /// Use the geometric aspect ratio as it is.
    None,
}

impl Equivalent {
    pub fn apply(self, geometric_aspect_ratio: f64) -> f64 {
        match self {
            Equivalent::Zhang => zhang_equivalent_aspect_ratio(geometric_aspect_ratio),
            Equivalent::None => geometric_aspect_ratio,
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            Equivalent::Zhang => "zhang",
            Equivalent::None => "none",
        }
    }
}

impl fmt::Display for Equivalent {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Equivalent {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.to_ascii_lowercase().as_str() {
            "zhang" => Ok(Equivalent::Zhang),
            "none" => Ok(Equivalent::None),
            _ => Err(format!(
                "unknown equivalent aspect ratio rule '{s}' (expected zhang or none)"
            )),
        }
    }
}

/// Equivalent ellipsoidal aspect ratio of a cylinder (Zhang et al. 2011, paper eq. 17):
/// `r_e = 0.000035 r^3 - 0.00467 r^2 + 0.764 r + 0.404`. The fit covers roughly
/// `1 < r < 60`; outside it the cubic is extrapolated (it turns over near r = 100), so
/// `validate_zhang_range` warns callers.
pub fn zhang_equivalent_aspect_ratio(r: f64) -> f64 {
    0.000035 * r * r * r - 0.00467 * r * r + 0.764 * r + 0.404
}

/// Upper end of the aspect ratios for which eq. 17 stays monotonic and above 1.
pub const ZHANG_MAX_ASPECT_RATIO: f64 = 60.0;

/// Shape factor `xi = (r^2 - 1)/(r^2 + 1)`.
pub fn shape_factor(aspect_ratio: f64) -> f64 {
    crate::model::shape_factor(aspect_ratio)
}

/// Phan-Thien et al. 2002, paper eq. 13: `C_I = 0.03 (1 - exp(-0.224 phi r))`.
pub fn ci_phan_thien(volume_fraction: f64, aspect_ratio: f64) -> f64 {
    0.03 * (1.0 - (-0.224 * volume_fraction * aspect_ratio).exp())
}

/// Bay 1991, paper eq. 14: `C_I = 0.0184 exp(-0.7148 phi r)`.
pub fn ci_bay(volume_fraction: f64, aspect_ratio: f64) -> f64 {
    0.0184 * (-0.7148 * volume_fraction * aspect_ratio).exp()
}

/// Advani's rule (1994): Phan-Thien where `phi r < 0.1`, Bay otherwise.
pub fn ci_advani(volume_fraction: f64, aspect_ratio: f64) -> f64 {
    if volume_fraction * aspect_ratio < 0.1 {
        ci_phan_thien(volume_fraction, aspect_ratio)
    } else {
        ci_bay(volume_fraction, aspect_ratio)
    }
}

/// Which correlation gives C_I. They take the geometric aspect ratio `l/d`: that is how the
/// paper's Table 3 values (0.0117 and 0.0038 at phi = 0.1, r = 22.16) come out.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CiCorrelation {
    Auto,
    Bay,
    PhanThien,
}

impl CiCorrelation {
    pub fn evaluate(self, volume_fraction: f64, geometric_aspect_ratio: f64) -> f64 {
        match self {
            CiCorrelation::Auto => ci_advani(volume_fraction, geometric_aspect_ratio),
            CiCorrelation::Bay => ci_bay(volume_fraction, geometric_aspect_ratio),
            CiCorrelation::PhanThien => ci_phan_thien(volume_fraction, geometric_aspect_ratio),
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            CiCorrelation::Auto => "auto",
            CiCorrelation::Bay => "bay",
            CiCorrelation::PhanThien => "pt",
        }
    }
}

/// Maximum fiber volume fraction for hexagonal packing, `pi/sqrt(12)` (Pipes et al. 1991).
pub const PHI_MAX_HEXAGONAL: f64 = 0.906_899_682_117_108_9;

/// The three viscosities of a unidirectional suspension (Pipes et al. 1991, paper eq. 11).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PipesViscosities {
    pub eta11: f64,
    pub eta12: f64,
    pub eta23: f64,
}

/// Paper eq. 11 for matrix viscosity `eta_m`, fiber volume fraction `phi` and geometric
/// aspect ratio `r`.
pub fn pipes_viscosities(eta_m: f64, phi: f64, r: f64) -> PipesViscosities {
    let s = (phi / PHI_MAX_HEXAGONAL).sqrt();
    PipesViscosities {
        eta11: eta_m * phi / 2.0 * (s / (1.0 - s)) * r * r,
        eta12: eta_m / 2.0 * ((2.0 - s) / (1.0 - s)),
        eta23: eta_m / (1.0 - phi / PHI_MAX_HEXAGONAL).powi(2),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table3_values() {
        // Paper Table 3: phi = 0.1, r = 22.16.
        assert!((ci_phan_thien(0.1, 22.16) - 0.0117).abs() < 5e-5);
        assert!((ci_bay(0.1, 22.16) - 0.0038).abs() < 5e-5);
        // phi r = 2.2 >= 0.1: Advani picks Bay.
        assert_eq!(ci_advani(0.1, 22.16), ci_bay(0.1, 22.16));
        assert_eq!(ci_advani(0.001, 22.16), ci_phan_thien(0.001, 22.16));
    }

    #[test]
    fn zhang_mapping() {
        // r = 22.16 maps to 15.42 (eq. 17), r = 4.431 (SPH fibers) to 3.70.
        let r = zhang_equivalent_aspect_ratio(22.16);
        assert!((r - 15.4218).abs() < 1e-4, "{r}");
        let s = zhang_equivalent_aspect_ratio(4.431135);
        assert!((s - 3.70074).abs() < 1e-5, "{s}");
        assert_eq!(Equivalent::None.apply(7.0), 7.0);
        assert_eq!("zhang".parse::<Equivalent>().unwrap(), Equivalent::Zhang);
        assert!("zang".parse::<Equivalent>().is_err());
    }

    #[test]
    fn pipes_dilute_limit() {
        // phi -> 0: eta12 and eta23 tend to the matrix viscosity, eta11 to 0.
        let p = pipes_viscosities(1000.0, 1e-12, 20.0);
        assert!((p.eta12 - 1000.0).abs() < 1e-3);
        assert!((p.eta23 - 1000.0).abs() < 1e-6);
        assert!(p.eta11.abs() < 1e-3);
        assert!((PHI_MAX_HEXAGONAL - std::f64::consts::PI / 12f64.sqrt()).abs() < 1e-15);
    }
}
