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
    crate::numerics::model::shape_factor(aspect_ratio)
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

/// How the three directional viscosities that eq. 10 takes are obtained.
///
/// Eq. 10 gives, for aligned fibers in uniaxial extension `eps` along them,
/// `tau11 - tau22 = eta11 eps`: its `eta11` is the suspension's whole extensional
/// (Trouton) viscosity, whose dilute limit is the matrix's `3 eta_M`. Eq. 11's `eta11`
/// (Pipes et al. 1991) is the fibers' increase alone (it vanishes with `phi`), so eqs.
/// 10-11 as printed do not reduce to the Newtonian `2 eta_M D` at `phi -> 0`: isotropic
/// `A` gives `1.6 eta_M D`, extension along aligned fibers no stress at all. The forms:
/// * `Printed`: eq. 11 as printed (to reproduce the paper);
/// * `Consistent`: eq. 11 with the matrix's Trouton viscosity added to `eta11`
///   (`eta11 + 3 eta_M`): at `phi -> 0` the coefficients of `A4`, of `A d + d A` and of
///   `A.D + D.A` in eq. 10 vanish and `tau = 2 eta_M D` for every `A` (trace-free `D`);
/// * `DinhArmstrong`: Dinh & Armstrong 1984 (Moldflow's form),
///   `tau = 2 eta_M D + eta_M N A4:D` with `N = pi n L^3 / (6 ln(2h/d))`, `n` fibers per
///   volume and the spacing of aligned fibers `h = (n L)^(-1/2)`; in `phi` and the
///   geometric aspect ratio `r`, `N = 4 phi r^2 / (3 ln(pi/phi))` (Batchelor's 1971
///   extensional-viscosity increase). Written as eq. 10 with `eta12 = eta23 = eta_M`
///   and `eta11 = 3 eta_M + eta_M N`, so that the plugin evaluates one formula.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ViscosityForm {
    #[default]
    Printed,
    Consistent,
    DinhArmstrong,
}

impl ViscosityForm {
    /// The name in params.toml and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            ViscosityForm::Printed => "printed",
            ViscosityForm::Consistent => "consistent",
            ViscosityForm::DinhArmstrong => "dinh-armstrong",
        }
    }
    /// The plugin's `viscosityForm` word (OpenFOAM's camelCase).
    pub fn foam_name(self) -> &'static str {
        match self {
            ViscosityForm::Printed => "printed",
            ViscosityForm::Consistent => "consistent",
            ViscosityForm::DinhArmstrong => "dinhArmstrong",
        }
    }
    /// The form the plugin's `viscosityForm` word names (exactly, as OpenFOAM's Enum
    /// reads it).
    pub fn from_foam_name(word: &str) -> Option<ViscosityForm> {
        ViscosityForm::ALL
            .into_iter()
            .find(|f| f.foam_name() == word)
    }
    pub const ALL: [ViscosityForm; 3] = [
        ViscosityForm::Printed,
        ViscosityForm::Consistent,
        ViscosityForm::DinhArmstrong,
    ];
}

impl fmt::Display for ViscosityForm {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for ViscosityForm {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        ViscosityForm::ALL
            .into_iter()
            .find(|f| s.eq_ignore_ascii_case(f.name()) || s.eq_ignore_ascii_case(f.foam_name()))
            .ok_or_else(|| {
                format!("unknown viscosity form '{s}' (printed, consistent, dinh-armstrong)")
            })
    }
}

/// The directional viscosities eq. 10 takes under `form`, for matrix viscosity `eta_m`,
/// fiber volume fraction `phi` and geometric aspect ratio `r` (see [`ViscosityForm`]).
pub fn directional_viscosities(
    form: ViscosityForm,
    eta_m: f64,
    phi: f64,
    r: f64,
) -> PipesViscosities {
    match form {
        ViscosityForm::Printed => pipes_viscosities(eta_m, phi, r),
        ViscosityForm::Consistent => {
            let p = pipes_viscosities(eta_m, phi, r);
            PipesViscosities {
                eta11: p.eta11 + 3.0 * eta_m,
                ..p
            }
        }
        ViscosityForm::DinhArmstrong => PipesViscosities {
            eta11: eta_m * (3.0 + dinh_armstrong_number(phi, r)),
            eta12: eta_m,
            eta23: eta_m,
        },
    }
}

/// Dinh & Armstrong's `N = pi n L^3 / (6 ln(2h/d))` for aligned fibers
/// (`h = (n L)^(-1/2)`): `4 phi r^2 / (3 ln(pi/phi))`, 0 at `phi = 0`.
pub fn dinh_armstrong_number(phi: f64, r: f64) -> f64 {
    if phi <= 0.0 {
        0.0
    } else {
        4.0 * phi * r * r / (3.0 * (std::f64::consts::PI / phi).ln())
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

    /// tau = eta_ijkl D_kl (eq. 10) for aligned fibers along x1 (exact A4 = p p p p).
    fn aligned_stress(eta: &PipesViscosities, d: [[f64; 3]; 3]) -> [[f64; 3]; 3] {
        // tau = c1 (p.D.p) pp + c2 (tr D pp + (p.D.p) I) + 2 c3 (pp.D + D.pp)
        //       + c4 tr D I + 2 eta23 D
        let c1 = eta.eta11 - 4.0 * eta.eta12 + eta.eta23;
        let c2 = eta.eta23 - eta.eta11 / 3.0;
        let c3 = eta.eta12 - eta.eta23;
        let c4 = eta.eta11 / 9.0 - eta.eta23;
        let tr = d[0][0] + d[1][1] + d[2][2];
        let mut t = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                let pp = (i == 0 && j == 0) as u8 as f64;
                let del = (i == j) as u8 as f64;
                let pd = (i == 0) as u8 as f64 * d[0][j] + (j == 0) as u8 as f64 * d[i][0];
                t[i][j] = c1 * d[0][0] * pp
                    + c2 * (tr * pp + d[0][0] * del)
                    + 2.0 * c3 * pd
                    + c4 * tr * del
                    + 2.0 * eta.eta23 * d[i][j];
            }
        }
        t
    }

    #[test]
    fn viscosity_forms_at_phi_to_zero() {
        // Isotropic A (exact A4: (d d + 2 sym)/15), trace-free D: tau = mu_iso 2 D with
        // mu_iso = c1/15 + 2 c3/3 + eta23. The consistent and Dinh-Armstrong forms give
        // the matrix's 2 eta_M D; the printed one 1.6 eta_M D (c1 = -3 eta_M).
        let eta_m = 1000.0;
        for (form, expected) in [
            (ViscosityForm::Printed, 0.8),
            (ViscosityForm::Consistent, 1.0),
            (ViscosityForm::DinhArmstrong, 1.0),
        ] {
            let e = directional_viscosities(form, eta_m, 1e-24, 22.16);
            let c1 = e.eta11 - 4.0 * e.eta12 + e.eta23;
            let c3 = e.eta12 - e.eta23;
            let mu_iso = c1 / 15.0 + 2.0 * c3 / 3.0 + e.eta23;
            assert!(
                (mu_iso / eta_m - expected).abs() < 1e-9,
                "{form}: isotropic viscosity {} eta_M",
                mu_iso / eta_m
            );
            // Every A: only eta23 survives in the consistent forms (c1 = c2 = c3 = 0).
            if form != ViscosityForm::Printed {
                let c2 = e.eta23 - e.eta11 / 3.0;
                for c in [c1, c2, c3] {
                    assert!(c.abs() < 1e-9 * eta_m, "{form}: {c}");
                }
            }
        }
        assert_eq!(dinh_armstrong_number(0.0, 22.16), 0.0);
    }

    #[test]
    fn aligned_extension_gives_the_trouton_viscosity() {
        // Extension eps along aligned fibers: tau11 - tau22 = eta11 eps (eq. 10), i.e.
        // 3 eta_M in the matrix alone; the consistent form 3 eta_M + eq. 11's increase,
        // Dinh-Armstrong 3 eta_M (1 + 4 phi r^2 / (9 ln(pi/phi))) (Batchelor 1971), the
        // printed form eq. 11's increase only.
        let (eta_m, eps) = (1000.0, 2.0);
        let d = [
            [eps, 0.0, 0.0],
            [0.0, -eps / 2.0, 0.0],
            [0.0, 0.0, -eps / 2.0],
        ];
        for (phi, r) in [(0.1, 22.16), (1e-12, 22.16), (0.3, 5.0)] {
            let increase = pipes_viscosities(eta_m, phi, r).eta11;
            let batchelor =
                3.0 * eta_m * (1.0 + 4.0 * phi * r * r / (9.0 * (std::f64::consts::PI / phi).ln()));
            for (form, trouton) in [
                (ViscosityForm::Printed, increase),
                (ViscosityForm::Consistent, 3.0 * eta_m + increase),
                (ViscosityForm::DinhArmstrong, batchelor),
            ] {
                let t = aligned_stress(&directional_viscosities(form, eta_m, phi, r), d);
                let got = (t[0][0] - t[1][1]) / eps;
                assert!(
                    (got - trouton).abs() < 1e-9 * trouton.max(eta_m),
                    "{form} phi {phi}: {got} vs {trouton}"
                );
                // Transverse isotropy: tau22 = tau33, no shear stress.
                assert!((t[1][1] - t[2][2]).abs() < 1e-9 * eta_m);
                assert!(t[0][1].abs() + t[0][2].abs() + t[1][2].abs() < 1e-9 * eta_m);
            }
        }
    }

    #[test]
    fn viscosity_form_names_round_trip() {
        for f in ViscosityForm::ALL {
            assert_eq!(f.name().parse::<ViscosityForm>().unwrap(), f);
            assert_eq!(f.foam_name().parse::<ViscosityForm>().unwrap(), f);
        }
        let e = "pipes".parse::<ViscosityForm>().unwrap_err();
        assert!(e.contains("printed, consistent, dinh-armstrong"), "{e}");
    }
}
