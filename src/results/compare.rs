//! Validation against CT scans (paper Sect. 4.3, Figs. 9 to 12): through-thickness `A11`
//! and `A22` of an OpenFOAM case at a CT position, the mean squared error against a CT
//! profile, and profiles along the flow path.
//!
//! # CT profiles
//! A CSV file with a header; columns (any order, names case-insensitive) `z` (mm from the
//! sprue-side surface), `A11`, `A22`, and optionally the scatter over scans `A11_min`,
//! `A11_max`, `A22_min`, `A22_max` (each `_min` with its `_max`). Blank lines and lines
//! starting with `#` are skipped. Every row is checked (column count, finite numbers,
//! `z >= 0` strictly increasing, `0 <= A11, A22 <= 1`, `A11 + A22 <= 1`,
//! `min <= value <= max`); an error names the file and the line ([`read_ct_csv`]).
//!
//! # Simulation side
//! `A` (a `volSymmTensorField`) and the cell centres `C` are read with the native field
//! parser ([`crate::openfoam`]), serial or decomposed (reconstructed through
//! `cellProcAddressing`), at the latest or a chosen time ([`TimeSel`]). When no `C` field
//! exists, `postProcess -func writeCellCentres` is run ([`read_centres`]).
//!
//! Meshes are in metres (OpenFOAM's convention after `convertToMeters`); positions and `z`
//! here are in mm ([`MeshUnit`] converts).
//!
//! The column at `(x1, x2)` ([`extract_column`]): the cell whose centre is horizontally
//! nearest to the vertical line, and every cell whose centre lies within half a cell size
//! of that centre's `(x1, x2)`, along `x1` and along `x2` separately (a cell size is the
//! smallest non-zero offset of another centre), sorted by `x3`. `z` is measured from
//! the sprue-side surface: an explicit `x3` of that surface, or, by default, half a cell
//! beyond the outermost centre on the sprue side (exact for a uniform spacing over the
//! thickness, as in the paper's eleven layers).
//!
//! The simulation is brought to the CT `z`'s ([`sample_column`]) as the paper does, at the
//! cell centres: when every CT `z` coincides with a cell-centre `z` (within
//! [`SAME_Z_TOL`] of the smallest spacing) those cells are used directly; otherwise the
//! values are interpolated linearly in `z` between the neighbouring centres, and held
//! constant beyond the outermost centres (counted as "clamped").
//!
//! The MSE ([`mse`]) is the mean over the CT points of the squared difference, for `A11`
//! and `A22` separately; the paper's Fig. 11 also ranks by their sum.
//!
//! # Layout
//! The CT files (`compare/ct.rs`), the simulated columns read from the case
//! (`compare/column.rs`) and the profiles along the flow path (`compare/along_flow.rs`)
//! are private submodules whose items are re-exported here; this file holds the scene
//! metadata ([`CaseScene`], [`default_ct`]), the MSE table ([`Comparison`]) and the
//! errors ([`CompareError`]).

mod along_flow;
mod column;
mod ct;

pub use crate::results::common::{TimeSel, SIM_PSD_TOL, SIM_TRACE_TOL};
pub use along_flow::{along_flow, FlowProfile, Layer};
pub use column::{
    extract_column, interp_linear, read_any_case, read_case, read_centres, read_orientation,
    read_vtk_case, resolve_time, run_write_cell_centres, sample_column, CaseData, CentreSource,
    Column, Sampling, Surface, SAME_Z_TOL,
};
pub use ct::{
    ct_csv_string, parse_ct_csv, read_ct_csv, synthetic_ct, write_ct_csv, CtProfile, CT_TOL,
};

use crate::openfoam::scene::plate::{PlateError, Scene as PlateScene};
use crate::openfoam::FoamError;
use std::path::{Path, PathBuf};

/// The scene metadata a case may carry, relative to the case directory.
pub const SCENE_FILE: &str = "constant/foamfitScene.toml";

/// Errors of this module. Row errors carry the 1-based line number.
#[derive(Debug, thiserror::Error)]
pub enum CompareError {
    #[error("{}: {err}", .path.display())]
    Io { path: PathBuf, err: std::io::Error },
    #[error("{}: no header line; expected a header with the columns z,A11,A22 (optionally A11_min,A11_max,A22_min,A22_max)", .path.display())]
    Empty { path: PathBuf },
    #[error("{}:{line}: {message}", .path.display())]
    Row {
        path: PathBuf,
        line: usize,
        message: String,
    },
    #[error(transparent)]
    Foam(#[from] FoamError),
    #[error(transparent)]
    Vtk(#[from] crate::results::vtk::VtkError),
    #[error("{}: {message}", .case.display())]
    Case { case: PathBuf, message: String },
    #[error("{}: {message}", .path.display())]
    Scene { path: PathBuf, message: String },
    #[error("{0}")]
    Input(String),
}

fn row_err(path: &Path, line: usize, message: impl Into<String>) -> CompareError {
    CompareError::Row {
        path: path.to_path_buf(),
        line,
        message: message.into(),
    }
}

fn case_err(case: &Path, message: impl Into<String>) -> CompareError {
    CompareError::Case {
        case: case.to_path_buf(),
        message: message.into(),
    }
}

// ---------------------------------------------------------------------------------------
// Positions, units, scene metadata
// ---------------------------------------------------------------------------------------

/// Which `x3` face of the plate is the sprue-side surface (`z = 0`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SprueSide {
    /// The face at the smallest `x3`.
    #[default]
    Min,
    /// The face at the largest `x3`.
    Max,
}

impl std::str::FromStr for SprueSide {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.trim().to_ascii_lowercase().as_str() {
            "min" => Ok(SprueSide::Min),
            "max" => Ok(SprueSide::Max),
            _ => Err(format!("sprue side '{s}': expected min or max")),
        }
    }
}

impl std::fmt::Display for SprueSide {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            SprueSide::Min => "min",
            SprueSide::Max => "max",
        })
    }
}

/// Length unit of the mesh coordinates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MeshUnit {
    /// Metres (OpenFOAM's convention).
    #[default]
    M,
    /// Millimetres (a mesh written without `convertToMeters`).
    Mm,
}

impl MeshUnit {
    /// Millimetres per mesh unit.
    pub fn to_mm(self) -> f64 {
        match self {
            MeshUnit::M => 1000.0,
            MeshUnit::Mm => 1.0,
        }
    }
}

impl std::str::FromStr for MeshUnit {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.trim().to_ascii_lowercase().as_str() {
            "m" => Ok(MeshUnit::M),
            "mm" => Ok(MeshUnit::Mm),
            _ => Err(format!("mesh unit '{s}': expected m or mm")),
        }
    }
}

/// A CT position: a name (`CT1`, `CT2`) or explicit coordinates.
#[derive(Debug, Clone, PartialEq)]
pub enum Position {
    /// CT1: the case's scene's, else the shipped plate scene's `[sampling] ct1`
    /// ([`default_ct`]).
    Ct1,
    /// CT2: likewise `ct2`.
    Ct2,
    /// `(x1, x2)` in mm.
    At([f64; 2]),
}

impl std::str::FromStr for Position {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let t = s.trim();
        match t.to_ascii_lowercase().as_str() {
            "ct1" => return Ok(Position::Ct1),
            "ct2" => return Ok(Position::Ct2),
            _ => {}
        }
        let parts: Vec<&str> = t.split(',').map(str::trim).collect();
        if parts.len() != 2 {
            return Err(format!(
                "position '{s}': expected CT1, CT2 or 'x1,x2' in mm"
            ));
        }
        let mut xy = [0.0; 2];
        for (k, p) in parts.iter().enumerate() {
            xy[k] = p
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| format!("position '{s}': '{p}' is not a finite number"))?;
        }
        Ok(Position::At(xy))
    }
}

impl Position {
    /// A short name: `CT1`, `CT2` or `x1=..,x2=..`.
    pub fn name(&self) -> String {
        match self {
            Position::Ct1 => "CT1".into(),
            Position::Ct2 => "CT2".into(),
            Position::At([a, b]) => format!("x1={a},x2={b}"),
        }
    }

    /// `(x1, x2)` in mm, the case's scene's positions overriding the defaults
    /// ([`default_ct`]).
    pub fn resolve(&self, scene: &CaseScene) -> [f64; 2] {
        match self {
            Position::Ct1 => scene.ct1_mm.unwrap_or_else(|| default_ct()[0]),
            Position::Ct2 => scene.ct2_mm.unwrap_or_else(|| default_ct()[1]),
            Position::At(xy) => *xy,
        }
    }
}

/// CT1 and CT2 `(x1, x2)` in mm of the plate scene shipped with foamfit
/// (`of-cases/scenes/plate.toml`, `[sampling]`; paper Fig. 1, sprue centre at the origin):
/// the positions a case without scene metadata is compared at. The scene file is the one
/// place these numbers are written.
pub fn default_ct() -> [[f64; 2]; 2] {
    let s = &PlateScene::default().sampling;
    [s.ct1, s.ct2]
}

/// What a compared case says about its scene ([`read_scene`]): the CT positions and the
/// sprue-side surface, each `None` when the case does not say. A plate case's full scene is
/// [`crate::openfoam::scene::plate::Scene`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CaseScene {
    /// CT1 `(x1, x2)`, mm.
    pub ct1_mm: Option<[f64; 2]>,
    /// CT2 `(x1, x2)`, mm.
    pub ct2_mm: Option<[f64; 2]>,
    pub sprue_side: Option<SprueSide>,
    /// `x3` of the sprue-side surface, mm.
    pub sprue_surface_x3_mm: Option<f64>,
}

impl CaseScene {
    /// The sprue-side surface: the user's side and `x3` where given, else the scene's. The
    /// scene's surface `x3` is only used with the scene's own side.
    pub fn surface(&self, side: Option<SprueSide>, x3_mm: Option<f64>) -> Surface {
        let side = side.or(self.sprue_side).unwrap_or_default();
        let scene_x3 = self
            .sprue_surface_x3_mm
            .filter(|_| self.sprue_side.is_none_or(|s| s == side));
        Surface {
            side,
            x3_mm: x3_mm.or(scene_x3),
        }
    }
}

/// The scene file `foamfit prepare plate` copies into a plate case.
pub const PLATE_SCENE_FILE: &str = "scene.toml";

/// Reads a case's scene metadata, all `None` when it carries none:
/// * [`SCENE_FILE`] (`constant/foamfitScene.toml`), keys at the top level or in a
///   first-level table, all optional: `ct1_mm = [x1, x2]`, `ct2_mm = [x1, x2]`,
///   `sprue_side = "min" | "max"`, `sprue_surface_x3_mm = x3`;
/// * else [`PLATE_SCENE_FILE`] (`scene.toml`, the plate scene `foamfit prepare plate`
///   copies into its case, lengths in mm), read as the [`PlateScene`] it is (every field,
///   validated): `[sampling] ct1`, `ct2`, and the plate convention, sprue-side surface at
///   `x3 = 0` with the plate below it (`sprue_side = max`, `sprue_surface_x3_mm = 0`).
pub fn read_scene(case: &Path) -> Result<CaseScene, CompareError> {
    let generic = case.join(SCENE_FILE);
    let plate = case.join(PLATE_SCENE_FILE);
    let path = if generic.exists() {
        generic
    } else if plate.exists() {
        return read_plate_scene(&plate);
    } else {
        return Ok(CaseScene::default());
    };
    let text = std::fs::read_to_string(&path).map_err(|err| CompareError::Io {
        path: path.clone(),
        err,
    })?;
    let bad = |message: String| CompareError::Scene {
        path: path.clone(),
        message,
    };
    let root: toml::Table = text.parse().map_err(|e| bad(format!("not TOML: {e}")))?;
    let find = |key: &str| -> Option<&toml::Value> {
        root.get(key).or_else(|| {
            root.values()
                .filter_map(|v| v.as_table())
                .find_map(|t| t.get(key))
        })
    };
    let num = |v: &toml::Value| v.as_float().or_else(|| v.as_integer().map(|i| i as f64));
    let pair = |key: &str| -> Result<Option<[f64; 2]>, CompareError> {
        let Some(v) = find(key) else { return Ok(None) };
        let arr = v
            .as_array()
            .filter(|a| a.len() == 2)
            .ok_or_else(|| bad(format!("{key}: expected [x1, x2] in mm")))?;
        let mut out = [0.0; 2];
        for (k, x) in arr.iter().enumerate() {
            out[k] = num(x)
                .filter(|x| x.is_finite())
                .ok_or_else(|| bad(format!("{key}: expected [x1, x2] in mm")))?;
        }
        Ok(Some(out))
    };
    let sprue_side = match find("sprue_side") {
        None => None,
        Some(v) => Some(
            v.as_str()
                .ok_or_else(|| bad("sprue_side: expected \"min\" or \"max\"".into()))?
                .parse::<SprueSide>()
                .map_err(bad)?,
        ),
    };
    let sprue_surface_x3_mm = match find("sprue_surface_x3_mm") {
        None => None,
        Some(v) => Some(
            num(v)
                .filter(|x| x.is_finite())
                .ok_or_else(|| bad("sprue_surface_x3_mm: expected a number (mm)".into()))?,
        ),
    };
    Ok(CaseScene {
        ct1_mm: pair("ct1_mm")?,
        ct2_mm: pair("ct2_mm")?,
        sprue_side,
        sprue_surface_x3_mm,
    })
}

/// A plate case's `scene.toml`, deserialized as the [`PlateScene`] the plate writer wrote.
fn read_plate_scene(path: &Path) -> Result<CaseScene, CompareError> {
    let scene = PlateScene::load(path).map_err(|e| match e {
        PlateError::Io { source, .. } => CompareError::Io {
            path: path.to_path_buf(),
            err: source,
        },
        PlateError::Scene { message, .. } => CompareError::Scene {
            path: path.to_path_buf(),
            message,
        },
        other => CompareError::Scene {
            path: path.to_path_buf(),
            message: other.to_string(),
        },
    })?;
    // The plate writer's convention (plate/mesh.rs): the sprue enters at x3 = 0 and the
    // plate lies below it.
    Ok(CaseScene {
        ct1_mm: Some(scene.sampling.ct1),
        ct2_mm: Some(scene.sampling.ct2),
        sprue_side: Some(SprueSide::Max),
        sprue_surface_x3_mm: Some(0.0),
    })
}

// ---------------------------------------------------------------------------------------
// The MSE table
// ---------------------------------------------------------------------------------------

/// Mean squared error `mean((sim - ct)^2)`; NaN for empty or mismatched input.
pub fn mse(sim: &[f64], ct: &[f64]) -> f64 {
    if sim.is_empty() || sim.len() != ct.len() {
        return f64::NAN;
    }
    sim.iter()
        .zip(ct)
        .map(|(s, c)| (s - c) * (s - c))
        .sum::<f64>()
        / sim.len() as f64
}

/// One case compared with one CT profile.
#[derive(Debug, Clone)]
pub struct Comparison {
    pub column: Column,
    /// Simulated `A11` at the CT `z`'s.
    pub a11_at_ct: Vec<f64>,
    /// Simulated `A22` at the CT `z`'s.
    pub a22_at_ct: Vec<f64>,
    pub sampling: Sampling,
    pub mse_a11: f64,
    pub mse_a22: f64,
}

impl Comparison {
    /// `MSE(A11) + MSE(A22)`.
    pub fn mse_sum(&self) -> f64 {
        self.mse_a11 + self.mse_a22
    }
}

/// The part's thickness at a column: the far wall half a cell beyond the outermost
/// centre (the near wall is `z = 0`), and the far cell's size.
pub fn column_thickness(col: &Column) -> (f64, f64) {
    let n = col.z_mm.len();
    let last = col.z_mm.last().copied().unwrap_or(0.0);
    let h = match n {
        0 => 0.0,
        1 => 2.0 * last,
        _ => last - col.z_mm[n - 2],
    };
    (last + 0.5 * h, h)
}

/// Checks the CT `z`'s against the part's thickness at `col` ([`column_thickness`]):
/// beyond it by more than one cell is an error (a CT file of another part, or z in the
/// wrong unit); within one cell of the wall it is the count of such points, for a
/// warning (the clamped values are the outermost cell's).
pub fn check_ct_thickness(col: &Column, ct: &CtProfile) -> Result<usize, CompareError> {
    let (thickness, h) = column_thickness(col);
    let beyond: Vec<f64> = ct.z_mm.iter().copied().filter(|&z| z > thickness).collect();
    if let Some(&worst) = beyond.iter().max_by(|a, b| a.total_cmp(b)) {
        if worst > thickness + h {
            return Err(CompareError::Input(format!(
                "{}: {} CT point(s) lie outside the part, up to z = {worst} mm, but the part \
                 is {thickness:.4} mm thick at ({:.3}, {:.3}) mm ({} cells of about {h:.4} mm); \
                 is z in mm from the sprue-side surface, and the file for this position?",
                ct.source.display(),
                beyond.len(),
                col.centre_mm[0],
                col.centre_mm[1],
                col.z_mm.len()
            )));
        }
    }
    Ok(beyond.len())
}

/// Compares a column with a CT profile.
pub fn compare_column(col: Column, ct: &CtProfile) -> Comparison {
    let (a11, a22, sampling) = sample_column(&col, &ct.z_mm);
    let mse_a11 = mse(&a11, &ct.a11);
    let mse_a22 = mse(&a22, &ct.a22);
    Comparison {
        column: col,
        a11_at_ct: a11,
        a22_at_ct: a22,
        sampling,
        mse_a11,
        mse_a22,
    }
}
