//! The four orientation models the paper compares on the plate (Sect. 4.3), as
//! parameter sets.

use serde::{Deserialize, Serialize};

use super::Material;
use crate::model::ModelKind;
use crate::params::{CiParam, ClosureParams, FiberParams, ModelParams, Params, FORMAT};

/// The four orientation models the paper compares (Sect. 4.3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, Serialize, Deserialize)]
pub enum ModelPreset {
    /// Folgar-Tucker, C_I from Bay (eq. 14; 0.0038, Table 3).
    #[value(name = "ft-bay")]
    FtBay,
    /// Folgar-Tucker, C_I fitted to the SPH results (0.0010, Table 3).
    #[value(name = "ft-fitted")]
    FtFitted,
    /// ARD-RSC with Phelps and Tucker's parameters (b = 1.924e-4 .. 0, kappa = 1/30).
    #[value(name = "ard-rsc-pt")]
    ArdRscPt,
    /// ARD-RSC fitted to the SPH results (Table 4).
    #[value(name = "ard-rsc-fitted")]
    ArdRscFitted,
}

impl ModelPreset {
    /// The preset as a params.toml (fiber from `material`, IBOF5, Zhang's equivalent
    /// aspect ratio as in the paper).
    pub fn params(self, material: &Material) -> Params {
        let model = match self {
            ModelPreset::FtBay => ModelParams {
                name: ModelKind::FolgarTucker,
                ci: Some(CiParam::Correlation("bay".into())),
                kappa: None,
                b: None,
                ..ModelParams::named(ModelKind::FolgarTucker)
            },
            ModelPreset::FtFitted => ModelParams {
                name: ModelKind::FolgarTucker,
                ci: Some(CiParam::Value(0.0010)),
                kappa: None,
                b: None,
                ..ModelParams::named(ModelKind::FolgarTucker)
            },
            ModelPreset::ArdRscPt => ModelParams {
                name: ModelKind::ArdRsc,
                ci: None,
                kappa: Some(1.0 / 30.0),
                b: Some([1.924e-4, 5.839e-3, 0.04, 1.168e-5, 0.0]),
                ..ModelParams::named(ModelKind::ArdRsc)
            },
            ModelPreset::ArdRscFitted => ModelParams {
                name: ModelKind::ArdRsc,
                ci: None,
                kappa: Some(0.5275),
                b: Some([8.2314e-4, 2.6519e-12, 0.0099, 6.5115e-15, 2.3331e-14]),
                ..ModelParams::named(ModelKind::ArdRsc)
            },
        };
        Params {
            format: FORMAT,
            fiber: FiberParams {
                aspect_ratio: material.fiber.aspect_ratio,
                equivalent: crate::material::Equivalent::Zhang,
                volume_fraction: Some(material.fiber.volume_fraction),
            },
            model,
            closure: ClosureParams::default(),
            flow: None,
            initial: None,
            solver: None,
            fit: None,
        }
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
    }
}
