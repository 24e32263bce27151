//! The plate scene file (`of-cases/scenes/plate.toml`) and the mesh resolution presets.

use serde::{Deserialize, Serialize};
use std::path::Path;

use crate::openfoam::scene::plate::PlateError;

/// Longest length of a scene, in mm (10 m).
pub const MAX_LENGTH_MM: f64 = 1e4;

/// The scene format version.
pub const SCENE_FORMAT: u32 = 1;

/// The scene file shipped with foamfit (the documented defaults).
pub const DEFAULT_SCENE: &str = include_str!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/of-cases/scenes/plate.toml"
));

/// Plate, sprue, nozzle, chamber and sampling positions; lengths in mm.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    pub format: u32,
    pub plate: PlateGeom,
    pub sprue: SprueGeom,
    pub nozzle: NozzleGeom,
    pub chamber: ChamberGeom,
    pub sampling: Sampling,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlateGeom {
    pub length: f64,
    pub width: f64,
    pub thickness: f64,
    pub footprint: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SprueGeom {
    pub length: f64,
    pub diameter_nozzle: f64,
    pub diameter_plate: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NozzleGeom {
    pub length: f64,
    pub diameter: f64,
    pub head_length: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChamberGeom {
    pub diameter: f64,
    pub length: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sampling {
    pub ct1: [f64; 2],
    pub ct2: [f64; 2],
    pub flow_path_step: f64,
    pub n_times: usize,
    pub fill_margin: f64,
}

impl Default for Scene {
    /// The shipped scene file, [`DEFAULT_SCENE`]: the one place its numbers (the CT
    /// positions 138 and 216 mm among them) are written. It is compiled in and a unit test
    /// parses it (`tests::shipped_scene_parses`), so it cannot fail at run time.
    fn default() -> Self {
        Scene::parse(DEFAULT_SCENE, Path::new("of-cases/scenes/plate.toml"))
            .expect("the shipped of-cases/scenes/plate.toml is a valid scene (unit-tested)")
    }
}

impl Scene {
    pub fn load(path: &Path) -> Result<Scene, PlateError> {
        let text = std::fs::read_to_string(path).map_err(|source| PlateError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Scene::parse(&text, path)
    }

    pub fn parse(text: &str, origin: &Path) -> Result<Scene, PlateError> {
        let s: Scene = toml::from_str(text).map_err(|e| PlateError::Scene {
            path: origin.to_path_buf(),
            message: e.to_string().trim_end().replace('\n', " | "),
        })?;
        s.validate().map_err(|message| PlateError::Scene {
            path: origin.to_path_buf(),
            message,
        })?;
        Ok(s)
    }

    /// Checks that the geometry is consistent (all lengths positive, the sprue foot inside
    /// its footprint block, the footprint and the CT positions inside the plate).
    pub fn validate(&self) -> Result<(), String> {
        if self.format != SCENE_FORMAT {
            return Err(format!(
                "format: this foamfit reads scene format {SCENE_FORMAT}, the file has {}",
                self.format
            ));
        }
        let pos = [
            ("plate.length", self.plate.length),
            ("plate.width", self.plate.width),
            ("plate.thickness", self.plate.thickness),
            ("plate.footprint", self.plate.footprint),
            ("sprue.length", self.sprue.length),
            ("sprue.diameter_nozzle", self.sprue.diameter_nozzle),
            ("sprue.diameter_plate", self.sprue.diameter_plate),
            ("nozzle.length", self.nozzle.length),
            ("nozzle.diameter", self.nozzle.diameter),
            ("nozzle.head_length", self.nozzle.head_length),
            ("chamber.diameter", self.chamber.diameter),
            ("chamber.length", self.chamber.length),
            ("sampling.flow_path_step", self.sampling.flow_path_step),
        ];
        for (name, v) in pos {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("{name}: must be a positive length in mm, got {v}"));
            }
            // A mould of kilometres is a unit mistake, and would mesh into billions of cells.
            if v > MAX_LENGTH_MM {
                return Err(format!(
                    "{name}: {v} mm is longer than {MAX_LENGTH_MM} mm (a length in mm?)"
                ));
            }
        }
        // The flow-path sample lines have one point per step (plate.rs sample_sets):
        // bounded before anything is allocated or written.
        let samples = self.plate.length / self.sampling.flow_path_step;
        if samples > crate::numerics::limits::MAX_FLOW_PATH_SAMPLES {
            return Err(format!(
                "sampling.flow_path_step: {} mm gives {samples:.3e} sample points along the \
                 {} mm plate, more than {:e}; use at least {:.3e} mm",
                self.sampling.flow_path_step,
                self.plate.length,
                crate::numerics::limits::MAX_FLOW_PATH_SAMPLES,
                self.plate.length / crate::numerics::limits::MAX_FLOW_PATH_SAMPLES
            ));
        }
        let r_plate = self.sprue.diameter_plate / 2.0;
        let s = self.plate.footprint;
        // The circle's 45-degree vertices must lie well inside the square corner.
        if s <= r_plate * 1.05 {
            return Err(format!(
                "plate.footprint ({s}) must exceed the sprue's plate-end radius ({r_plate}) by 5 %"
            ));
        }
        if s >= self.plate.length / 2.0 * 0.95 || s >= self.plate.width / 2.0 * 0.95 {
            return Err("plate.footprint: must be well inside the plate".into());
        }
        for (name, ct) in [
            ("sampling.ct1", self.sampling.ct1),
            ("sampling.ct2", self.sampling.ct2),
        ] {
            if !(ct[0].is_finite() && ct[1].is_finite())
                || ct[0].abs() >= self.plate.length / 2.0
                || ct[1].abs() >= self.plate.width / 2.0
            {
                return Err(format!(
                    "{name}: ({}, {}) is not inside the plate",
                    ct[0], ct[1]
                ));
            }
        }
        if self.sampling.n_times == 0 || self.sampling.n_times > 1000 {
            return Err("sampling.n_times: must be in 1..=1000".into());
        }
        if !(self.sampling.fill_margin.is_finite()
            && (0.0..=1.0).contains(&self.sampling.fill_margin))
        {
            return Err("sampling.fill_margin: must be in [0, 1]".into());
        }
        Ok(())
    }

    /// Cavity volume (sprue cone + plate) in mm^3: what the melt has to fill.
    pub fn cavity_volume(&self) -> f64 {
        let (r1, r2) = (
            self.sprue.diameter_nozzle / 2.0,
            self.sprue.diameter_plate / 2.0,
        );
        let cone = std::f64::consts::PI / 3.0 * self.sprue.length * (r1 * r1 + r1 * r2 + r2 * r2);
        cone + self.plate.length * self.plate.width * self.plate.thickness
    }
}

/// Mesh resolution presets, parsed from their [`Resolution::name`]
/// ([`std::str::FromStr`]; the CLI's argument parser uses that).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Resolution {
    /// 5 cells across, 8 x 6 mm in-plane: for trying the pipeline and for CI.
    Quick,
    /// 11 cells across (the paper's thickness resolution), 8 x 6 mm in-plane.
    Standard,
    /// 17 cells across, 6 x 4.5 mm in-plane: the mesh of data/plate-reference (about 22 min
    /// of one core).
    Fine,
    Coarse,
    Medium,
    Paper,
}

impl std::str::FromStr for Resolution {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        crate::openfoam::scene::plate::by_name(s, &Resolution::ALL, Resolution::name)
    }
}

impl std::fmt::Display for Resolution {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl Resolution {
    /// Every preset.
    pub const ALL: [Resolution; 6] = [
        Resolution::Quick,
        Resolution::Standard,
        Resolution::Fine,
        Resolution::Coarse,
        Resolution::Medium,
        Resolution::Paper,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Resolution::Quick => "quick",
            Resolution::Standard => "standard",
            Resolution::Fine => "fine",
            Resolution::Coarse => "coarse",
            Resolution::Medium => "medium",
            Resolution::Paper => "paper",
        }
    }

    /// The cell counts and sizes of the preset.
    pub fn spec(self) -> MeshSpec {
        match self {
            // Paper Sect. 3.3.2: plate 2.3 mm x 1.75 mm x 11 across; sprue and nozzle 32
            // around, 24 across (8 core + 2 x 8 ring), 140 along; chamber cells 1.57 mm
            // along. One conforming hex mesh keeps the 32-around O-grid in the chamber too
            // (the paper's chamber has 64 around and 72 radial).
            Resolution::Paper => MeshSpec {
                n_around: 32,
                n_ring: 8,
                n_thickness: 11,
                dx: 2.3,
                dy: 1.75,
                n_along_sprue_nozzle: 140,
                dz_chamber: 1.57,
                thickness_grading: 1.0,
            },
            Resolution::Medium => MeshSpec {
                n_around: 16,
                n_ring: 4,
                n_thickness: 7,
                dx: 4.6,
                dy: 3.5,
                n_along_sprue_nozzle: 45,
                dz_chamber: 4.0,
                thickness_grading: 1.0,
            },
            // The coarse mesh; with the default quarter model 2,030 cells.
            Resolution::Quick => Resolution::Coarse.spec(),
            // The paper's 11 cells across the thickness (Sect. 3.3.2, after Wittemann et
            // al. 2019: at least 10) on the coarse in-plane mesh. Against the fine preset it
            // is up to 0.11 (CT1) and 0.15 (CT2) off in the core (docs/plate.md).
            Resolution::Standard => MeshSpec {
                n_thickness: 11,
                ..Resolution::Coarse.spec()
            },
            // The reference run's mesh (data/plate-reference): 17 across and 6 x 4.5 mm;
            // at CT2 the in-plane size matters as much as the thickness (17 across at
            // 8 x 6 mm is 0.11 off it there).
            Resolution::Fine => MeshSpec {
                n_thickness: 17,
                dx: 6.0,
                dy: 4.5,
                ..Resolution::Coarse.spec()
            },
            Resolution::Coarse => MeshSpec {
                n_around: 16,
                n_ring: 3,
                n_thickness: 5,
                dx: 8.0,
                dy: 6.0,
                n_along_sprue_nozzle: 18,
                dz_chamber: 8.0,
                thickness_grading: 1.0,
            },
        }
    }
}

/// Per-part resolution.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MeshSpec {
    /// Cells around the round parts (a multiple of 4: core n/4 x n/4).
    pub n_around: usize,
    /// Radial cells of the O-grid ring between core square and circle.
    pub n_ring: usize,
    /// Cells across the plate thickness (odd: a cell centre on the midplane).
    pub n_thickness: usize,
    /// Target in-plane cell sizes of the plate in mm.
    pub dx: f64,
    pub dy: f64,
    /// Cells along the sprue and nozzle bore together (split by length).
    pub n_along_sprue_nozzle: usize,
    /// Cell size along x3 in the nozzle head cone and the chamber, in mm.
    pub dz_chamber: f64,
    /// Thickness of the plate's wall cells over that of its midplane cell: 1 uniform,
    /// above 1 finer at the midplane (where the core's narrow A11 dip is: docs/plate.md),
    /// below 1 finer at the walls; a geometric progression from each wall to the midplane.
    #[serde(default = "uniform_grading")]
    pub thickness_grading: f64,
}

fn uniform_grading() -> f64 {
    1.0
}

impl MeshSpec {
    /// The plate's cell thicknesses across `thickness` (mm), from one wall to the other
    /// (symmetric): `m = (n - 1)/2` cells from each wall with ratio
    /// `q = grading^(-1/m)` from one to the next, then the midplane cell.
    pub fn thickness_cells(&self, thickness: f64) -> Vec<f64> {
        let n = self.n_thickness;
        let m = n / 2;
        if m == 0 || self.thickness_grading == 1.0 {
            return vec![thickness / n as f64; n];
        }
        let q = self.thickness_grading.powf(-1.0 / m as f64);
        let rel: Vec<f64> = (0..n).map(|k| q.powi(k.min(n - 1 - k) as i32)).collect();
        let sum: f64 = rel.iter().sum();
        rel.iter().map(|r| r / sum * thickness).collect()
    }

    /// The plate's cell-centre depths below the sprue-side surface, mm (ascending).
    pub fn thickness_centres(&self, thickness: f64) -> Vec<f64> {
        let mut depth = 0.0;
        self.thickness_cells(thickness)
            .into_iter()
            .map(|h| {
                let c = depth + 0.5 * h;
                depth += h;
                c
            })
            .collect()
    }

    /// Checks the counts the block structure needs.
    pub fn validate(&self) -> Result<(), String> {
        if self.n_around < 8 || !self.n_around.is_multiple_of(8) {
            return Err(format!(
                "cells around the round parts must be a multiple of 8 (the O-grid is built from quarters), got {}",
                self.n_around
            ));
        }
        if self.n_thickness.is_multiple_of(2) || self.n_thickness > 201 {
            return Err(format!(
                "cells across the thickness must be odd (a cell centre on the midplane) and at most 201, got {}",
                self.n_thickness
            ));
        }
        for (name, v) in [
            ("dx", self.dx),
            ("dy", self.dy),
            ("dz_chamber", self.dz_chamber),
        ] {
            if !(v.is_finite() && (0.05..=100.0).contains(&v)) {
                return Err(format!(
                    "in-plane/chamber cell size {name} must be in 0.05..100 mm, got {v}"
                ));
            }
        }
        if !(self.thickness_grading.is_finite() && (0.1..=10.0).contains(&self.thickness_grading)) {
            return Err(format!(
                "the thickness grading (wall cell over midplane cell) must be in 0.1..10, got {}",
                self.thickness_grading
            ));
        }
        if self.n_ring == 0 || self.n_along_sprue_nozzle < 2 {
            return Err("the O-grid ring and the sprue need at least 1 and 2 cells".into());
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thickness_grading_is_a_symmetric_geometric_progression() {
        for (n, g) in [(11, 3.0), (11, 0.5), (5, 2.0), (3, 4.0), (17, 1.0)] {
            let spec = MeshSpec {
                n_thickness: n,
                thickness_grading: g,
                ..Resolution::Coarse.spec()
            };
            let h = spec.thickness_cells(1.98);
            assert_eq!(h.len(), n);
            assert!((h.iter().sum::<f64>() - 1.98).abs() < 1e-12);
            let mid = n / 2;
            assert!((h[0] / h[mid] - g).abs() < 1e-12, "{n} {g}: {h:?}");
            for k in 0..n {
                assert!((h[k] - h[n - 1 - k]).abs() < 1e-15);
            }
            // One ratio from each wall to the midplane.
            let q = h[1] / h[0];
            for k in 1..=mid {
                assert!((h[k] / h[k - 1] - q).abs() < 1e-12, "{n} {g}: {h:?}");
            }
            let c = spec.thickness_centres(1.98);
            assert!(
                (c[mid] - 0.99).abs() < 1e-12,
                "a centre on the midplane: {c:?}"
            );
        }
        let bad = MeshSpec {
            thickness_grading: 0.0,
            ..Resolution::Coarse.spec()
        };
        assert!(bad.validate().unwrap_err().contains("0.1..10"));
    }

    #[test]
    fn shipped_scene_parses() {
        let s = Scene::parse(DEFAULT_SCENE, Path::new("plate.toml")).unwrap();
        assert_eq!(s.sprue.diameter_plate, 15.5);
        assert_eq!(s, Scene::default());
    }

    #[test]
    fn resolution_names_parse() {
        for r in Resolution::ALL {
            assert_eq!(r.name().parse::<Resolution>(), Ok(r));
            assert_eq!(r.to_string(), r.name());
        }
        let e = "huge".parse::<Resolution>().unwrap_err();
        assert!(
            e.contains("quick, standard, fine, coarse, medium, paper"),
            "{e}"
        );
    }

    #[test]
    fn bad_scene_is_an_error() {
        let bad = DEFAULT_SCENE.replace("thickness = 1.98", "thickness = -1");
        let e = Scene::parse(&bad, Path::new("x.toml")).unwrap_err();
        assert!(e.to_string().contains("plate.thickness"), "{e}");
        let bad = DEFAULT_SCENE.replace("ct2 = [216.0, 0.0]", "ct2 = [316.0, 0.0]");
        assert!(Scene::parse(&bad, Path::new("x.toml")).is_err());
        assert!(Scene::parse("format = 1", Path::new("x.toml")).is_err());
        let bad = DEFAULT_SCENE.replace("flow_path_step = 1.0", "flow_path_step = 1e-9");
        assert_ne!(bad, DEFAULT_SCENE);
        let e = Scene::parse(&bad, Path::new("x.toml")).unwrap_err();
        assert!(e.to_string().contains("sampling.flow_path_step"), "{e}");
        let bad = DEFAULT_SCENE.replace("length = 480.0", "length = 1e300");
        assert_ne!(bad, DEFAULT_SCENE);
        assert!(Scene::parse(&bad, Path::new("x.toml")).is_err());
    }
}
