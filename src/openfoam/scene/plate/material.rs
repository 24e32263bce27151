//! The plate's material file (`data/materials/*.toml`): fiber and melt data and the
//! tables of the non-isothermal model (Castro-Macosko, Kamal-Sourour, thermal data).

use std::fs;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::numerics::thermoset::{CastroMacosko, KamalSourour};
use crate::openfoam::scene::plate::{io_err, PlateError};

/// The material file shipped with foamfit.
pub const DEFAULT_MATERIAL: &str = include_str!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/data/materials/phenolic-gf20.toml"
));

/// A material file: fiber and melt data, and the tables of the non-isothermal model
/// (checked by [`Material::thermoset`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Material {
    pub format: u32,
    pub name: String,
    pub fiber: MaterialFiber,
    pub melt: MaterialMelt,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub castro_macosko: Option<CastroMacoskoToml>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kamal_sourour: Option<KamalSourourToml>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub thermal: Option<ThermalToml>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub air: Option<AirToml>,
    #[serde(flatten)]
    pub other: toml::Table,
}

/// `[castro_macosko]` of a material file (names as in the file).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(non_snake_case)]
pub struct CastroMacoskoToml {
    pub n: f64,
    pub tau_star: f64,
    pub B: f64,
    pub Tb: f64,
    pub alpha_gel: f64,
    pub C1: f64,
    pub C2: f64,
    pub eta_max: f64,
}

/// `[kamal_sourour]` of a material file.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(non_snake_case)]
pub struct KamalSourourToml {
    pub A1: f64,
    pub E1: f64,
    pub A2: f64,
    pub E2: f64,
    pub m: f64,
    pub n: f64,
    pub heat_of_reaction: f64,
}

/// `[thermal]` of a material file (the melt's).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ThermalToml {
    pub specific_heat: f64,
    pub conductivity: f64,
}

/// `[air]` of a material file (thermal properties of the gas ahead of the front).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AirToml {
    pub density: f64,
    pub specific_heat: f64,
    pub conductivity: f64,
}

/// Everything the non-isothermal, curing run needs, validated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThermosetMaterial {
    pub viscosity: CastroMacosko,
    pub cure: KamalSourour,
    /// melt: J/(kg K), W/(m K)
    pub specific_heat: f64,
    pub conductivity: f64,
    pub air: AirToml,
    /// K
    pub temperature_inlet: f64,
    pub temperature_wall: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MaterialFiber {
    pub volume_fraction: f64,
    pub aspect_ratio: f64,
    #[serde(flatten)]
    pub other: toml::Table,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MaterialMelt {
    /// kg/m3
    pub density: f64,
    /// Pa s
    pub viscosity: f64,
    /// K (paper Table 1: 120 C)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub temperature_inlet: Option<f64>,
    /// K (paper Table 1: 175 C)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub temperature_wall: Option<f64>,
    #[serde(flatten)]
    pub other: toml::Table,
}

impl Material {
    pub fn parse(text: &str, origin: &Path) -> Result<Material, PlateError> {
        let err = |message: String| PlateError::Material {
            path: origin.to_path_buf(),
            message,
        };
        let m: Material =
            toml::from_str(text).map_err(|e| err(e.to_string().trim_end().replace('\n', " | ")))?;
        if m.format != 1 {
            return Err(err(format!("format: expected 1, got {}", m.format)));
        }
        let checks = [
            ("melt.density", m.melt.density),
            ("melt.viscosity", m.melt.viscosity),
            ("fiber.aspect_ratio", m.fiber.aspect_ratio),
        ];
        for (name, v) in checks {
            if !(v.is_finite() && v > 0.0) {
                return Err(err(format!("{name}: must be positive, got {v}")));
            }
        }
        let phi = m.fiber.volume_fraction;
        if !(phi > 0.0 && phi < crate::numerics::material::PHI_MAX_HEXAGONAL) {
            return Err(err(format!(
                "fiber.volume_fraction: must be in (0, pi/sqrt(12)), got {phi}"
            )));
        }
        Ok(m)
    }

    /// The non-isothermal model's data; `origin` names the file in errors.
    pub fn thermoset(&self, origin: &Path) -> Result<ThermosetMaterial, PlateError> {
        let err = |message: String| PlateError::Material {
            path: origin.to_path_buf(),
            message,
        };
        let missing = |t: &str| {
            err(format!(
                "[{t}]: missing (needed by the non-isothermal run; --isothermal does without)"
            ))
        };
        let cm = self
            .castro_macosko
            .ok_or_else(|| missing("castro_macosko"))?;
        let ks = self.kamal_sourour.ok_or_else(|| missing("kamal_sourour"))?;
        let th = self.thermal.ok_or_else(|| missing("thermal"))?;
        let air = self.air.ok_or_else(|| missing("air"))?;
        let viscosity = CastroMacosko {
            b: cm.B,
            tb: cm.Tb,
            n: cm.n,
            tau_star: cm.tau_star,
            alpha_gel: cm.alpha_gel,
            c1: cm.C1,
            c2: cm.C2,
            eta_max: cm.eta_max,
        };
        viscosity
            .validate()
            .map_err(|e| err(format!("[castro_macosko]: {e}")))?;
        let cure = KamalSourour {
            a1: ks.A1,
            e1: ks.E1,
            a2: ks.A2,
            e2: ks.E2,
            m: ks.m,
            n: ks.n,
            heat_of_reaction: ks.heat_of_reaction,
        };
        cure.validate()
            .map_err(|e| err(format!("[kamal_sourour]: {e}")))?;
        let positive = [
            ("thermal.specific_heat", th.specific_heat),
            ("thermal.conductivity", th.conductivity),
            ("air.density", air.density),
            ("air.specific_heat", air.specific_heat),
            ("air.conductivity", air.conductivity),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(err(format!("{name}: must be positive, got {v}")));
            }
        }
        let temperature = |name: &str, v: Option<f64>| -> Result<f64, PlateError> {
            match v {
                Some(t) if t.is_finite() && t > 0.0 => Ok(t),
                Some(t) => Err(err(format!(
                    "melt.{name}: must be a positive temperature in K, got {t}"
                ))),
                None => Err(err(format!("melt.{name}: missing (K)"))),
            }
        };
        Ok(ThermosetMaterial {
            viscosity,
            cure,
            specific_heat: th.specific_heat,
            conductivity: th.conductivity,
            air,
            temperature_inlet: temperature("temperature_inlet", self.melt.temperature_inlet)?,
            temperature_wall: temperature("temperature_wall", self.melt.temperature_wall)?,
        })
    }

    pub fn load(path: &Path) -> Result<Material, PlateError> {
        let text = fs::read_to_string(path).map_err(io_err(path))?;
        Material::parse(&text, path)
    }

    pub fn default_material() -> Material {
        // Checked by a unit test.
        Material::parse(DEFAULT_MATERIAL, Path::new("phenolic-gf20.toml"))
            .expect("the shipped material file parses")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shipped_material_parses() {
        let m = Material::default_material();
        assert_eq!(m.fiber.volume_fraction, 0.1);
        assert_eq!(m.melt.density, 1270.0);
        let bad = DEFAULT_MATERIAL.replace("viscosity = 1000.0", "viscosity = -1");
        assert!(Material::parse(&bad, Path::new("m.toml")).is_err());
    }

    #[test]
    fn shipped_material_has_the_thermoset_model() {
        let m = Material::default_material();
        let th = m.thermoset(Path::new("m.toml")).unwrap();
        assert_eq!(th.temperature_inlet, 393.15);
        assert_eq!(th.temperature_wall, 448.15);
        // The material file's consistency statement: 1e3 Pa s at 120 C and 100 1/s.
        let eta = th.viscosity.eta(393.15, 100.0, 0.0);
        assert!((eta / 1000.0 - 1.0).abs() < 0.02, "{eta}");
        assert!(th.cure.rate(448.15, 0.0) > th.cure.rate(393.15, 0.0));
    }

    #[test]
    fn thermoset_errors_name_the_table_and_key() {
        let path = Path::new("m.toml");
        let no_air = DEFAULT_MATERIAL
            .split("\n[air]")
            .next()
            .unwrap()
            .to_string();
        let e = Material::parse(&no_air, path)
            .unwrap()
            .thermoset(path)
            .unwrap_err()
            .to_string();
        assert!(e.contains("m.toml") && e.contains("[air]"), "{e}");
        let bad = DEFAULT_MATERIAL.replace("alpha_gel = 0.3", "alpha_gel = 1.5");
        let e = Material::parse(&bad, path)
            .unwrap()
            .thermoset(path)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("castro_macosko") && e.contains("alpha_gel"),
            "{e}"
        );
        let typo = DEFAULT_MATERIAL.replace("tau_star =", "tau_str =");
        assert!(Material::parse(&typo, path).is_err());
    }
}
