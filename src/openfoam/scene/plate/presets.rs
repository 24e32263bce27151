//! The four orientation models the paper compares on the plate (Sect. 4.3), as
//! parameter sets.

use serde::{Deserialize, Serialize};

use crate::numerics::params::{FiberParams, Params};
use crate::openfoam::scene::plate::Material;

/// The four orientation models the paper compares (Sect. 4.3). Parsed from its
/// [`ModelPreset::cli_name`] ([`std::str::FromStr`]; the CLI's argument parser uses that).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum ModelPreset {
    /// Folgar-Tucker, C_I from Bay (eq. 14; 0.0038, Table 3).
    FtBay,
    /// Folgar-Tucker, C_I fitted to the SPH results (0.0010, Table 3).
    FtFitted,
    /// ARD-RSC with Phelps and Tucker's parameters (b = 1.924e-4 .. 0, kappa = 1/30).
    ArdRscPt,
    /// ARD-RSC fitted to the SPH results (Table 4).
    ArdRscFitted,
}

impl ModelPreset {
    /// Every preset, in the paper's order.
    pub const ALL: [ModelPreset; 4] = [
        ModelPreset::FtBay,
        ModelPreset::FtFitted,
        ModelPreset::ArdRscPt,
        ModelPreset::ArdRscFitted,
    ];

    /// The preset's params.toml in `data/params/` (compiled in: the files are the one
    /// source of these numbers).
    pub fn params_text(self) -> &'static str {
        match self {
            ModelPreset::FtBay => include_str!(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/data/params/ft-bay.toml"
            )),
            ModelPreset::FtFitted => include_str!(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/data/params/ft-fitted.toml"
            )),
            ModelPreset::ArdRscPt => include_str!(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/data/params/ard-rsc-pt.toml"
            )),
            ModelPreset::ArdRscFitted => {
                include_str!(concat!(
                    env!("CARGO_MANIFEST_DIR"),
                    "/data/params/ard-rsc-fitted.toml"
                ))
            }
        }
    }

    /// The file `params_text` comes from, relative to the repository.
    pub fn params_file(self) -> String {
        format!("data/params/{}.toml", self.cli_name())
    }

    /// The preset's name on the command line (`ft-bay`, ...).
    pub fn cli_name(self) -> &'static str {
        match self {
            ModelPreset::FtBay => "ft-bay",
            ModelPreset::FtFitted => "ft-fitted",
            ModelPreset::ArdRscPt => "ard-rsc-pt",
            ModelPreset::ArdRscFitted => "ard-rsc-fitted",
        }
    }

    /// The preset as a params.toml (its file in `data/params/`), with the fiber of
    /// `material` (the files hold the paper's, Table 2, which is the default material's).
    pub fn params(self, material: &Material) -> Params {
        let mut params = Params::parse(
            self.params_text(),
            std::path::Path::new(&self.params_file()),
        )
        .expect("the preset files in data/params are valid (tested)");
        params.fiber = FiberParams {
            aspect_ratio: material.fiber.aspect_ratio,
            equivalent: crate::numerics::material::Equivalent::Zhang,
            volume_fraction: Some(material.fiber.volume_fraction),
            viscosity_form: params.fiber.viscosity_form,
        };
        params
    }
}

impl std::str::FromStr for ModelPreset {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        crate::openfoam::scene::plate::by_name(s, &ModelPreset::ALL, ModelPreset::cli_name)
    }
}

impl std::fmt::Display for ModelPreset {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.cli_name())
    }
}

impl ModelPreset {
    /// An OpenFOAM-word name of the preset (field suffixes): ftBay, ftFitted, ...
    pub fn field_name(self) -> &'static str {
        match self {
            ModelPreset::FtBay => "ftBay",
            ModelPreset::FtFitted => "ftFitted",
            ModelPreset::ArdRscPt => "ardRscPt",
            ModelPreset::ArdRscFitted => "ardRscFitted",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_resolve() {
        let m = Material::default_material();
        for p in [
            ModelPreset::FtBay,
            ModelPreset::FtFitted,
            ModelPreset::ArdRscPt,
            ModelPreset::ArdRscFitted,
        ] {
            let spec = p.params(&m).model_spec().unwrap();
            assert!((spec.aspect_ratio - 15.42).abs() < 0.01);
        }
        let bay = ModelPreset::FtBay.params(&m).model_spec().unwrap();
        assert!((bay.ci - 0.0038).abs() < 5e-5);
        // The files carry the paper's numbers (Tables 3 and 4, Phelps and Tucker).
        let fitted = ModelPreset::FtFitted.params(&m).model_spec().unwrap();
        assert_eq!(fitted.ci, 0.0010);
        let pt = ModelPreset::ArdRscPt.params(&m).model_spec().unwrap();
        assert_eq!(pt.kappa, 1.0 / 30.0);
        assert_eq!(pt.b, [1.924e-4, 5.839e-3, 0.04, 1.168e-5, 0.0]);
        let t4 = ModelPreset::ArdRscFitted.params(&m).model_spec().unwrap();
        assert_eq!(t4.kappa, 0.5275);
        assert_eq!(
            t4.b,
            [8.2314e-4, 2.6519e-12, 0.0099, 6.5115e-15, 2.3331e-14]
        );
        // The default material's fiber is the files' own.
        for p in [ModelPreset::FtBay, ModelPreset::ArdRscFitted] {
            let file = Params::parse(p.params_text(), std::path::Path::new("f")).unwrap();
            assert_eq!(p.params(&m), file);
        }
    }

    /// The command-line names parse back (the CLI parses them with FromStr, the library
    /// has no clap), and a wrong one is an error that lists them.
    #[test]
    fn names_parse() {
        for p in ModelPreset::ALL {
            assert_eq!(p.cli_name().parse::<ModelPreset>(), Ok(p));
            assert_eq!(p.to_string(), p.cli_name());
        }
        let e = "ft".parse::<ModelPreset>().unwrap_err();
        assert_eq!(
            e,
            "'ft': expected one of ft-bay, ft-fitted, ard-rsc-pt, ard-rsc-fitted"
        );
    }
}
