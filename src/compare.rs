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

use crate::fsutil::write_atomic;
use crate::openfoam::plate::{PlateError, Scene as PlateScene};
use crate::openfoam::{self, FoamError};
use rand::{Rng, SeedableRng};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The scene metadata a case may carry, relative to the case directory.
pub const SCENE_FILE: &str = "constant/foamfitScene.toml";
/// A CT `z` counts as a cell-centre `z` within this fraction of the smallest spacing of
/// the column's centres.
pub const SAME_Z_TOL: f64 = 0.02;
/// Tolerance of the CT row checks (`0 <= A <= 1`, `A11 + A22 <= 1`, `min <= A <= max`).
pub const CT_TOL: f64 = 1e-6;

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
    Vtk(#[from] crate::vtk::VtkError),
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
// CT profiles
// ---------------------------------------------------------------------------------------

/// A measured (or synthetic) through-thickness profile at one CT position.
#[derive(Debug, Clone, PartialEq)]
pub struct CtProfile {
    /// The file it was read from (empty for generated profiles).
    pub source: PathBuf,
    /// Distance from the sprue-side surface in mm, strictly increasing.
    pub z_mm: Vec<f64>,
    /// Mean `A11` per `z`.
    pub a11: Vec<f64>,
    /// Mean `A22` per `z`.
    pub a22: Vec<f64>,
    /// `A11` min/max over the scans, if given.
    pub a11_band: Option<(Vec<f64>, Vec<f64>)>,
    /// `A22` min/max over the scans, if given.
    pub a22_band: Option<(Vec<f64>, Vec<f64>)>,
}

impl CtProfile {
    /// Number of points.
    pub fn len(&self) -> usize {
        self.z_mm.len()
    }

    /// Whether there are no points.
    pub fn is_empty(&self) -> bool {
        self.z_mm.is_empty()
    }

    /// A reference profile made from a simulated column (a finer run's, for mesh or
    /// time-step convergence): its cell-centre `z`'s and `A11`, `A22`, no scan band.
    pub fn from_column(col: &Column, source: PathBuf) -> CtProfile {
        CtProfile {
            source,
            z_mm: col.z_mm.clone(),
            a11: col.a11(),
            a22: col.a22(),
            a11_band: None,
            a22_band: None,
        }
    }
}

const COLS: [&str; 7] = [
    "z", "a11", "a22", "a11_min", "a11_max", "a22_min", "a22_max",
];

/// Reads and validates a CT profile CSV (see the module documentation).
pub fn read_ct_csv(path: &Path) -> Result<CtProfile, CompareError> {
    let bytes = std::fs::read(path).map_err(|err| CompareError::Io {
        path: path.to_path_buf(),
        err,
    })?;
    let text =
        String::from_utf8(bytes).map_err(|e| row_err(path, 1, format!("not UTF-8 text ({e})")))?;
    parse_ct_csv(path, &text)
}

/// [`read_ct_csv`] on text already in memory; `path` names it in errors.
pub fn parse_ct_csv(path: &Path, text: &str) -> Result<CtProfile, CompareError> {
    // Spreadsheet programs start UTF-8 CSV files with a byte-order mark.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
    let (hline, header) = lines.next().ok_or_else(|| CompareError::Empty {
        path: path.to_path_buf(),
    })?;
    // index of each known column in the file
    let mut idx: [Option<usize>; 7] = [None; 7];
    let names: Vec<&str> = header.split(',').map(str::trim).collect();
    for (i, name) in names.iter().enumerate() {
        let lower = name.to_ascii_lowercase();
        let Some(k) = COLS.iter().position(|c| *c == lower) else {
            if name.parse::<f64>().is_ok() {
                return Err(row_err(
                    path,
                    hline,
                    "expected a header line (z,A11,A22,...), found numbers",
                ));
            }
            return Err(row_err(
                path,
                hline,
                format!(
                    "unknown column '{}' (known: z, A11, A22, A11_min, A11_max, A22_min, A22_max)",
                    crate::limits::quote(name)
                ),
            ));
        };
        if idx[k].is_some() {
            return Err(row_err(path, hline, format!("column '{name}' given twice")));
        }
        idx[k] = Some(i);
    }
    for (k, need) in ["z", "A11", "A22"].iter().enumerate() {
        if idx[k].is_none() {
            return Err(row_err(
                path,
                hline,
                format!("missing column '{need}' (required: z, A11, A22)"),
            ));
        }
    }
    for (lo, hi, name) in [(3, 4, "A11"), (5, 6, "A22")] {
        if idx[lo].is_some() != idx[hi].is_some() {
            return Err(row_err(
                path,
                hline,
                format!("{name}_min and {name}_max must be given together"),
            ));
        }
    }
    let ncols = names.len();
    let mut cols: [Vec<f64>; 7] = Default::default();
    // (line, z) of the last two rows, to blame a jump rather than the row after it.
    let mut prev_z: Option<(usize, f64)> = None;
    let mut prev2_z: Option<f64> = None;
    for (line, row) in lines {
        let fields: Vec<&str> = row.split(',').map(str::trim).collect();
        if fields.len() != ncols {
            return Err(row_err(
                path,
                line,
                format!("{} columns, the header has {ncols}", fields.len()),
            ));
        }
        let mut v = [f64::NAN; 7];
        for k in 0..7 {
            let Some(i) = idx[k] else { continue };
            let s = fields[i];
            let x = s.parse::<f64>().map_err(|_| {
                row_err(
                    path,
                    line,
                    format!(
                        "{}: '{}' is not a number",
                        names[i],
                        crate::limits::quote(s)
                    ),
                )
            })?;
            if !x.is_finite() {
                return Err(row_err(path, line, format!("{}: not finite", names[i])));
            }
            v[k] = x;
        }
        let z = v[0];
        if z < 0.0 {
            return Err(row_err(
                path,
                line,
                format!("z = {z} mm is negative (z is the distance from the sprue-side surface)"),
            ));
        }
        if let Some((pline, p)) = prev_z {
            if z <= p {
                // 0.3, 99, 0.7: the 99 is wrong, not the 0.7.
                if prev2_z.is_some_and(|p2| p2 < z) {
                    return Err(row_err(
                        path,
                        pline,
                        format!(
                            "z = {p} mm jumps out of order (the rows around it have {} and {z} mm)",
                            prev2_z.unwrap_or(0.0)
                        ),
                    ));
                }
                return Err(row_err(
                    path,
                    line,
                    format!("z = {z} mm does not increase (previous row {p} mm)"),
                ));
            }
        }
        prev2_z = prev_z.map(|(_, p)| p);
        prev_z = Some((line, z));
        for k in 1..7 {
            if idx[k].is_some() && !(-CT_TOL..=1.0 + CT_TOL).contains(&v[k]) {
                return Err(row_err(
                    path,
                    line,
                    format!(
                        "{} = {} is outside [0, 1] (a diagonal component of an orientation tensor)",
                        names[idx[k].unwrap_or(0)],
                        v[k]
                    ),
                ));
            }
        }
        if v[1] + v[2] > 1.0 + CT_TOL {
            return Err(row_err(
                path,
                line,
                format!(
                    "A11 + A22 = {} exceeds 1 (the trace of A is 1)",
                    v[1] + v[2]
                ),
            ));
        }
        for (val, lo, hi, name) in [(1, 3, 4, "A11"), (2, 5, 6, "A22")] {
            if idx[lo].is_some() && !(v[lo] - CT_TOL <= v[val] && v[val] <= v[hi] + CT_TOL) {
                return Err(row_err(
                    path,
                    line,
                    format!(
                        "{name} = {} is not within {name}_min = {} .. {name}_max = {}",
                        v[val], v[lo], v[hi]
                    ),
                ));
            }
        }
        for k in 0..7 {
            if idx[k].is_some() {
                cols[k].push(v[k]);
            }
        }
    }
    if cols[0].is_empty() {
        return Err(row_err(path, hline, "no data rows after the header"));
    }
    let [z, a11, a22, a11lo, a11hi, a22lo, a22hi] = cols;
    let band = |lo: Vec<f64>, hi: Vec<f64>| (!lo.is_empty()).then_some((lo, hi));
    Ok(CtProfile {
        source: path.to_path_buf(),
        z_mm: z,
        a11,
        a22,
        a11_band: band(a11lo, a11hi),
        a22_band: band(a22lo, a22hi),
    })
}

/// Renders a CT profile as CSV; `comment` lines (if any) are written first, each
/// prefixed with `# `.
pub fn ct_csv_string(ct: &CtProfile, comment: &str) -> String {
    let mut s = String::new();
    for line in comment.lines() {
        let _ = writeln!(s, "# {line}");
    }
    s.push_str("z,A11,A22");
    if ct.a11_band.is_some() {
        s.push_str(",A11_min,A11_max");
    }
    if ct.a22_band.is_some() {
        s.push_str(",A22_min,A22_max");
    }
    s.push('\n');
    for i in 0..ct.len() {
        let _ = write!(s, "{:.4},{:.4},{:.4}", ct.z_mm[i], ct.a11[i], ct.a22[i]);
        for (lo, hi) in [&ct.a11_band, &ct.a22_band].into_iter().flatten() {
            let _ = write!(s, ",{:.4},{:.4}", lo[i], hi[i]);
        }
        s.push('\n');
    }
    s
}

/// Writes [`ct_csv_string`] atomically.
pub fn write_ct_csv(path: &Path, ct: &CtProfile, comment: &str) -> Result<(), CompareError> {
    write_atomic(path, ct_csv_string(ct, comment).as_bytes()).map_err(|err| CompareError::Io {
        path: path.to_path_buf(),
        err,
    })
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
/// [`crate::openfoam::plate::Scene`].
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
// Reading the case
// ---------------------------------------------------------------------------------------

/// Which time directory to read.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TimeSel {
    /// The latest time that holds the field.
    Latest,
    /// The time directory whose value is this (relative tolerance 1e-9).
    At(f64),
}

impl std::str::FromStr for TimeSel {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let t = s.trim();
        if t.eq_ignore_ascii_case("latest") {
            return Ok(TimeSel::Latest);
        }
        let x = t
            .parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .ok_or_else(|| format!("time '{s}': expected 'latest' or a number"))?;
        if x < 0.0 {
            return Err(format!(
                "time {x}: times of a run are >= 0 (a time directory name or 'latest')"
            ));
        }
        Ok(TimeSel::At(x))
    }
}

fn has_file(dir: &Path, name: &str) -> bool {
    let p = dir.join(name);
    p.exists() || dir.join(format!("{name}.gz")).exists()
}

/// The time directories of `case` and of its `processor0` (decomposed cases): each as
/// (value, name, holds `field` serially, holds `field` in processor0).
fn candidate_times(case: &Path, field: &str) -> Result<Vec<(f64, String)>, CompareError> {
    if !case.is_dir() {
        return Err(case_err(case, "not a directory"));
    }
    let mut out: Vec<(f64, String)> = Vec::new();
    let mut push = |dirs: Vec<(f64, PathBuf)>| {
        for (t, p) in dirs {
            let Some(name) = p.file_name().and_then(|n| n.to_str()) else {
                continue;
            };
            if has_file(&p, field) && !out.iter().any(|(_, n)| n == name) {
                out.push((t, name.to_string()));
            }
        }
    };
    push(openfoam::time_dirs(case)?);
    if let Some(p0) = openfoam::processor_dirs(case)?.first() {
        push(openfoam::time_dirs(p0)?);
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    Ok(out)
}

/// The name of the time directory selected by `sel` that holds `field` (serial or
/// decomposed).
pub fn resolve_time(case: &Path, sel: TimeSel, field: &str) -> Result<String, CompareError> {
    let times = candidate_times(case, field)?;
    if times.is_empty() {
        return Err(case_err(
            case,
            format!("no time directory holds the field '{field}' (serial or processor*)"),
        ));
    }
    match sel {
        TimeSel::Latest => Ok(times[times.len() - 1].1.clone()),
        TimeSel::At(t) => times
            .iter()
            .find(|(v, _)| (v - t).abs() <= 1e-9 * t.abs().max(1.0))
            .map(|(_, n)| n.clone())
            .ok_or_else(|| {
                let list: Vec<&str> = times.iter().map(|(_, n)| n.as_str()).collect();
                case_err(
                    case,
                    format!(
                        "no time {t} holding '{field}' (times with it: {})",
                        list.join(" ")
                    ),
                )
            }),
    }
}

/// Where the cell centres came from.
#[derive(Debug, Clone, PartialEq)]
pub enum CentreSource {
    /// A `C` field of the case at this time directory.
    Field(String),
    /// Written now by `postProcess -func writeCellCentres` at this time directory.
    PostProcess(String),
    /// Computed from the cells of a VTK file ([`crate::vtk`]); `vertex_mean_cells` cells
    /// (XML polyhedra) got the vertex mean, the others OpenFOAM's centroid.
    Vtk {
        file: PathBuf,
        vertex_mean_cells: usize,
    },
}

/// Reads the cell centres (mesh units) of `case`: the `C` field at `time` if there is one,
/// else one at any other time (the mesh is assumed static), serial or decomposed; else,
/// if `run_postprocess`, runs `postProcess -func writeCellCentres -time T` on the serial
/// case (in OpenFOAM's environment as `foamfit run` sets it) for `T` = `time` or, for a
/// decomposed case without serial times, the first serial time directory.
pub fn read_centres(
    case: &Path,
    time: &str,
    run_postprocess: bool,
) -> Result<(Vec<[f64; 3]>, CentreSource), CompareError> {
    let read = |t: &str| -> Result<Vec<[f64; 3]>, CompareError> {
        let f = openfoam::read_case_field(case, t, "C")?;
        Ok(f.rows::<3>(None)?)
    };
    let serial_has = has_file(&case.join(time), "C");
    let proc_has = openfoam::processor_dirs(case)?
        .first()
        .is_some_and(|p| has_file(&p.join(time), "C"));
    if serial_has || proc_has {
        return Ok((read(time)?, CentreSource::Field(time.to_string())));
    }
    if let Some((_, other)) = candidate_times(case, "C")?.into_iter().next() {
        return Ok((read(&other)?, CentreSource::Field(other)));
    }
    if !run_postprocess {
        return Err(case_err(
            case,
            "no cell centres (C field); run 'postProcess -func writeCellCentres' or allow foamfit to run it",
        ));
    }
    let serial_times = openfoam::time_dirs(case)?;
    let t = if case.join(time).is_dir() {
        time.to_string()
    } else if let Some(name) = serial_times
        .first()
        .and_then(|(_, p)| p.file_name().and_then(|n| n.to_str()).map(String::from))
    {
        name
    } else {
        return Err(case_err(
            case,
            "no C field and no serial time directory to run 'postProcess -func writeCellCentres' on",
        ));
    };
    run_write_cell_centres(case, &t)?;
    Ok((read(&t)?, CentreSource::PostProcess(t)))
}

/// Runs `postProcess -case CASE -func writeCellCentres -time T` with the run module's
/// OpenFOAM environment ([`openfoam::run::post_process`]).
pub fn run_write_cell_centres(case: &Path, time: &str) -> Result<(), CompareError> {
    openfoam::run::post_process(case, "writeCellCentres", time)
        .map_err(|e| case_err(case, e.to_string()))
}

/// Reads the orientation field `name` at `time` (serial or decomposed) for `n_cells`
/// cells, as `[xx, xy, xz, yy, yz, zz]` rows.
pub fn read_orientation(
    case: &Path,
    time: &str,
    name: &str,
    n_cells: usize,
) -> Result<Vec<[f64; 6]>, CompareError> {
    let f = openfoam::read_case_field(case, time, name)?;
    let rows = f.rows::<6>(Some(n_cells))?;
    if rows.len() != n_cells {
        return Err(FoamError::LengthMismatch {
            path: f.source.clone(),
            loc: f.internal_loc,
            entry: "internalField".into(),
            what: "cells (the C field's)".into(),
            expected: n_cells,
            found: rows.len(),
        }
        .into());
    }
    // An unphysical A would give a finite-looking MSE (or NaN) in the table and the plots:
    // checked as the CT rows and the micro data are.
    for (i, a) in rows.iter().enumerate() {
        if let Err(m) = crate::limits::orientation(a, SIM_TRACE_TOL, SIM_PSD_TOL) {
            return Err(FoamError::Invalid {
                path: f.source.clone(),
                loc: f.internal_loc,
                entry: "internalField".into(),
                msg: format!("cell {i}: {m}: not an orientation tensor"),
            }
            .into());
        }
    }
    Ok(rows)
}

/// Allowed `|tr A - 1|` of a simulated cell (OpenFOAM writes 6 significant digits).
pub const SIM_TRACE_TOL: f64 = 1e-3;
/// Allowed negative eigenvalue of a simulated cell.
pub const SIM_PSD_TOL: f64 = 1e-3;

/// A case read for comparison: centres (mm) and `A` at one time.
#[derive(Debug, Clone)]
pub struct CaseData {
    pub case: PathBuf,
    /// The time directory read.
    pub time: String,
    /// Cell centres in mm.
    pub centres_mm: Vec<[f64; 3]>,
    /// `A` per cell.
    pub a: Vec<[f64; 6]>,
    pub centres_from: CentreSource,
    pub scene: CaseScene,
}

/// Reads the scene metadata, the orientation field `field` (normally `A`; a plate case
/// may hold passive models `A_<preset>`) at the selected time and the cell centres of
/// `case`.
pub fn read_case(
    case: &Path,
    field: &str,
    time: TimeSel,
    unit: MeshUnit,
    run_postprocess: bool,
) -> Result<CaseData, CompareError> {
    let scene = read_scene(case)?;
    let t = resolve_time(case, time, field)?;
    let (centres, from) = read_centres(case, &t, run_postprocess)?;
    let a = read_orientation(case, &t, field, centres.len())?;
    let s = unit.to_mm();
    let centres_mm = centres
        .iter()
        .map(|c| [c[0] * s, c[1] * s, c[2] * s])
        .collect();
    Ok(CaseData {
        case: case.to_path_buf(),
        time: t,
        centres_mm,
        a,
        centres_from: from,
        scene,
    })
}

// ---------------------------------------------------------------------------------------
// Through-thickness column
// ---------------------------------------------------------------------------------------

/// How the sprue-side surface is located.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Surface {
    pub side: SprueSide,
    /// The surface's `x3` in mm; `None`: half a cell beyond the outermost centre.
    pub x3_mm: Option<f64>,
}

/// The cells of one through-thickness column, ordered by `z`.
#[derive(Debug, Clone, PartialEq)]
pub struct Column {
    /// The requested position (mm).
    pub at_mm: [f64; 2],
    /// The column's `(x1, x2)` (the nearest centre's), mm.
    pub centre_mm: [f64; 2],
    /// The horizontal cell sizes `(x1, x2)` used for the selection, mm (infinite when
    /// the mesh has a single column).
    pub cell_size_mm: [f64; 2],
    /// The sprue-side surface's `x3`, mm.
    pub surface_x3_mm: f64,
    /// Cell indices.
    pub cells: Vec<usize>,
    /// `x3` of the cells, mm.
    pub x3_mm: Vec<f64>,
    /// Distance from the sprue-side surface, mm, increasing.
    pub z_mm: Vec<f64>,
    /// `A` of the cells.
    pub a: Vec<[f64; 6]>,
}

impl Column {
    /// `A11` per cell.
    pub fn a11(&self) -> Vec<f64> {
        self.a.iter().map(|a| a[0]).collect()
    }
    /// `A22` per cell.
    pub fn a22(&self) -> Vec<f64> {
        self.a.iter().map(|a| a[3]).collect()
    }
}

fn hdist(c: &[f64; 3], p: [f64; 2]) -> f64 {
    (c[0] - p[0]).hypot(c[1] - p[1])
}

fn extent(centres: &[[f64; 3]]) -> f64 {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for c in centres {
        for k in 0..3 {
            lo[k] = lo[k].min(c[k]);
            hi[k] = hi[k].max(c[k]);
        }
    }
    (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max)
}

/// The through-thickness column at `at_mm = (x1, x2)` (see the module documentation).
/// `centres_mm` and `a` are per cell. Errors if the position is more than one horizontal
/// cell size from every centre (outside the mesh), or the column has no cells.
pub fn extract_column(
    centres_mm: &[[f64; 3]],
    a: &[[f64; 6]],
    at_mm: [f64; 2],
    surface: Surface,
) -> Result<Column, CompareError> {
    let input = |m: String| CompareError::Input(m);
    if centres_mm.len() != a.len() {
        return Err(input(format!(
            "{} cell centres but {} values of A",
            centres_mm.len(),
            a.len()
        )));
    }
    let finite = |c: &[f64; 3]| c.iter().all(|x| x.is_finite());
    let (i0, d0) = centres_mm
        .iter()
        .enumerate()
        .filter(|(_, c)| finite(c))
        .map(|(i, c)| (i, hdist(c, at_mm)))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .ok_or_else(|| input("no (finite) cell centres".into()))?;
    let p0 = [centres_mm[i0][0], centres_mm[i0][1]];
    let tiny = 1e-9 * extent(centres_mm).max(1e-300);
    // Horizontal cell sizes along x1 and x2: the smallest non-zero centre offset along
    // x_k among the cells of the same row (same x3 and same other horizontal coordinate
    // as the nearest centre); on an unstructured or multi-block mesh (the plate's
    // O-grids) a global minimum would pick up unrelated cells. Falls back to the global
    // minimum when the row has no other cell.
    let z0 = centres_mm[i0][2];
    let size = |k: usize| {
        let j = 1 - k;
        let in_row = centres_mm
            .iter()
            .filter(|c| finite(c))
            .filter(|c| (c[2] - z0).abs() <= tiny && (c[j] - p0[j]).abs() <= tiny)
            .map(|c| (c[k] - p0[k]).abs())
            .filter(|&d| d > tiny)
            .fold(f64::INFINITY, f64::min);
        if in_row.is_finite() {
            return in_row;
        }
        centres_mm
            .iter()
            .filter(|c| finite(c))
            .map(|c| (c[k] - p0[k]).abs())
            .filter(|&d| d > tiny)
            .fold(f64::INFINITY, f64::min)
    };
    let h = [size(0), size(1)];
    let off = [(at_mm[0] - p0[0]).abs(), (at_mm[1] - p0[1]).abs()];
    if (0..2).any(|k| h[k].is_finite() && off[k] > h[k]) {
        return Err(input(format!(
            "position x1 = {} mm, x2 = {} mm is not on the mesh: the nearest cell centre \
             is {d0:.3} mm away at ({:.3}, {:.3}) mm (cell sizes {:.3}, {:.3} mm; is the \
             mesh unit right?)",
            at_mm[0], at_mm[1], p0[0], p0[1], h[0], h[1]
        )));
    }
    let mut cells: Vec<usize> = centres_mm
        .iter()
        .enumerate()
        .filter(|(_, c)| {
            finite(c) && (0..2).all(|k| (c[k] - p0[k]).abs() <= 0.5 * h[k].min(f64::MAX))
        })
        .map(|(i, _)| i)
        .collect();
    cells.sort_by(|&i, &j| centres_mm[i][2].total_cmp(&centres_mm[j][2]));
    let x3: Vec<f64> = cells.iter().map(|&i| centres_mm[i][2]).collect();
    let n = x3.len();
    let surface_x3 = match surface.x3_mm {
        Some(s) => s,
        None => {
            if n < 2 {
                return Err(input(format!(
                    "the column at ({:.3}, {:.3}) mm has {n} cell(s); give the sprue-side \
                     surface's x3 explicitly",
                    p0[0], p0[1]
                )));
            }
            match surface.side {
                SprueSide::Min => x3[0] - 0.5 * (x3[1] - x3[0]),
                SprueSide::Max => x3[n - 1] + 0.5 * (x3[n - 1] - x3[n - 2]),
            }
        }
    };
    let mut order: Vec<usize> = (0..n).collect();
    if surface.side == SprueSide::Max {
        order.reverse();
    }
    let z: Vec<f64> = order.iter().map(|&k| (x3[k] - surface_x3).abs()).collect();
    Ok(Column {
        at_mm,
        centre_mm: p0,
        cell_size_mm: h,
        surface_x3_mm: surface_x3,
        cells: order.iter().map(|&k| cells[k]).collect(),
        x3_mm: order.iter().map(|&k| x3[k]).collect(),
        z_mm: z,
        a: order.iter().map(|&k| a[cells[k]]).collect(),
    })
}

/// How the simulation was brought to the CT `z`'s.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sampling {
    /// Every CT `z` is a cell-centre `z`: values taken directly.
    CellCentres,
    /// Linear interpolation in `z`; `clamped` CT points lay beyond the outermost centres
    /// and took the outermost value.
    Interpolated { clamped: usize },
}

impl std::fmt::Display for Sampling {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Sampling::CellCentres => f.write_str("cell-centres"),
            Sampling::Interpolated { clamped: 0 } => f.write_str("interpolated"),
            Sampling::Interpolated { clamped } => write!(f, "interpolated({clamped} clamped)"),
        }
    }
}

/// Values of `y` (given at increasing `x`) at `xq`: linear interpolation, constant beyond
/// the ends. Returns the values and how many queries were beyond the ends.
pub fn interp_linear(x: &[f64], y: &[f64], xq: &[f64]) -> (Vec<f64>, usize) {
    let mut clamped = 0;
    let out = xq
        .iter()
        .map(|&q| {
            if x.is_empty() {
                return f64::NAN;
            }
            let n = x.len();
            if q <= x[0] {
                if q < x[0] {
                    clamped += 1;
                }
                return y[0];
            }
            if q >= x[n - 1] {
                if q > x[n - 1] {
                    clamped += 1;
                }
                return y[n - 1];
            }
            let k = x.partition_point(|&v| v <= q).clamp(1, n - 1);
            let (x0, x1) = (x[k - 1], x[k]);
            let w = if x1 > x0 { (q - x0) / (x1 - x0) } else { 0.0 };
            y[k - 1] + w * (y[k] - y[k - 1])
        })
        .collect();
    (out, clamped)
}

/// `A11` and `A22` of the column at the CT `z`'s.
pub fn sample_column(col: &Column, z_ct: &[f64]) -> (Vec<f64>, Vec<f64>, Sampling) {
    let spacing = col
        .z_mm
        .windows(2)
        .map(|w| w[1] - w[0])
        .filter(|d| *d > 0.0)
        .fold(f64::INFINITY, f64::min);
    let tol = if spacing.is_finite() {
        SAME_Z_TOL * spacing
    } else {
        1e-9
    };
    let direct: Option<Vec<usize>> = z_ct
        .iter()
        .map(|&z| {
            col.z_mm
                .iter()
                .enumerate()
                .map(|(k, &zc)| (k, (zc - z).abs()))
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .filter(|(_, d)| *d <= tol)
                .map(|(k, _)| k)
        })
        .collect();
    if let Some(ks) = direct {
        let a11 = ks.iter().map(|&k| col.a[k][0]).collect();
        let a22 = ks.iter().map(|&k| col.a[k][3]).collect();
        return (a11, a22, Sampling::CellCentres);
    }
    let (a11, c) = interp_linear(&col.z_mm, &col.a11(), z_ct);
    let (a22, _) = interp_linear(&col.z_mm, &col.a22(), z_ct);
    (a11, a22, Sampling::Interpolated { clamped: c })
}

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

// ---------------------------------------------------------------------------------------
// Along the flow path
// ---------------------------------------------------------------------------------------

/// Which layer of cells an along-flow profile follows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Layer {
    /// The row of cells right under the sprue-side surface (paper Fig. 12a).
    Surface,
    /// The cells nearest to the midplane (Fig. 12b).
    Midplane,
}

impl std::str::FromStr for Layer {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.trim().to_ascii_lowercase().as_str() {
            "surface" => Ok(Layer::Surface),
            "midplane" => Ok(Layer::Midplane),
            _ => Err(format!("layer '{s}': expected surface or midplane")),
        }
    }
}

/// `A11`, `A22` along `x1` in one layer of cells at one `x2`.
#[derive(Debug, Clone, PartialEq)]
pub struct FlowProfile {
    /// The `x2` of the row of cells used, mm.
    pub x2_mm: f64,
    pub x1_mm: Vec<f64>,
    pub x3_mm: Vec<f64>,
    /// Distance of the cell centre from the sprue-side surface, mm.
    pub z_mm: Vec<f64>,
    pub cells: Vec<usize>,
    pub a11: Vec<f64>,
    pub a22: Vec<f64>,
}

/// The along-flow profile at `x2_mm` in `layer`, for `x1` within `x1_range_mm`.
///
/// The row: the cells whose `x2` is nearest to `x2_mm` (within half an `x2` cell size).
/// It is split into columns of equal `x1` (structured in `x3`, as blockMesh plates are);
/// only columns with the most common number of cells count as plate (the sprue's columns
/// have more), and their `x3` range bounds the plate. Per column, `surface` takes the
/// cell nearest the sprue-side surface, `midplane` the one nearest the middle of the
/// plate's centre range. `z` is measured as in [`extract_column`] with the default
/// surface (half a cell beyond the outermost centre) unless `surface.x3_mm` is given.
pub fn along_flow(
    centres_mm: &[[f64; 3]],
    a: &[[f64; 6]],
    x2_mm: f64,
    layer: Layer,
    surface: Surface,
    x1_range_mm: (f64, f64),
) -> Result<FlowProfile, CompareError> {
    let input = |m: String| CompareError::Input(m);
    if centres_mm.len() != a.len() {
        return Err(input(format!(
            "{} cell centres but {} values of A",
            centres_mm.len(),
            a.len()
        )));
    }
    // Only cells on the plate's side of a known sprue-side surface (a plate case: the
    // sprue and nozzle above x3 = 0 are other blocks with their own x2 rows).
    let on_plate_side = |c: &[f64; 3]| match (surface.x3_mm, surface.side) {
        (Some(s), SprueSide::Max) => c[2] < s,
        (Some(s), SprueSide::Min) => c[2] > s,
        (None, _) => true,
    };
    let ok: Vec<usize> = (0..centres_mm.len())
        .filter(|&i| centres_mm[i].iter().all(|x| x.is_finite()) && on_plate_side(&centres_mm[i]))
        .collect();
    let ext = extent(centres_mm).max(1e-300);
    let tiny = 1e-6 * ext;
    // Columns (cells of equal x1 and x2), then for every x1 the column whose x2 is the
    // nearest to x2_mm: a row that follows the mesh also where x2_mm is a face between
    // two cell rows or where blocks of different layout meet (the plate's O-grid).
    // Columns keyed by (x1, x2) quantised at `tiny` (ASCII centres of one column differ
    // by ~1e-7 mm between layers).
    let q = |v: f64| (v / tiny).round() as i64;
    let mut col_of: std::collections::HashMap<(i64, i64), usize> = Default::default();
    let mut cols: Vec<Vec<usize>> = Vec::new();
    for &i in &ok {
        let c = centres_mm[i];
        let k = *col_of.entry((q(c[0]), q(c[1]))).or_insert_with(|| {
            cols.push(Vec::new());
            cols.len() - 1
        });
        cols[k].push(i);
    }
    // Group the columns by x1; in each group the column nearest to x2_mm, kept only if it
    // is within half the x2 spacing of its group (lone columns of an O-grid far off the
    // line drop out; a lone column is judged by the typical spacing of the others).
    let mut groups: Vec<(f64, Vec<usize>)> = Vec::new();
    {
        let mut order: Vec<usize> = (0..cols.len()).collect();
        order.sort_by(|&a, &b| centres_mm[cols[a][0]][0].total_cmp(&centres_mm[cols[b][0]][0]));
        for k in order {
            let x1 = centres_mm[cols[k][0]][0];
            if x1 < x1_range_mm.0 - tiny || x1 > x1_range_mm.1 + tiny {
                continue;
            }
            match groups.last_mut() {
                Some((g, members)) if (x1 - *g).abs() <= 10.0 * tiny => members.push(k),
                _ => groups.push((x1, vec![k])),
            }
        }
    }
    let x2_of = |k: usize| centres_mm[cols[k][0]][1];
    let mut choice: Vec<(usize, Option<f64>)> = Vec::new(); // (column, x2 spacing)
    for (_, members) in &groups {
        let Some(&k) = members.iter().min_by(|&&a, &&b| {
            (x2_of(a) - x2_mm)
                .abs()
                .total_cmp(&(x2_of(b) - x2_mm).abs())
        }) else {
            continue;
        };
        let spacing = members
            .iter()
            .filter(|&&m| m != k)
            .map(|&m| (x2_of(m) - x2_of(k)).abs())
            .filter(|&d| d > tiny)
            .fold(f64::INFINITY, f64::min);
        choice.push((k, spacing.is_finite().then_some(spacing)));
    }
    let mut spacings: Vec<f64> = choice.iter().filter_map(|c| c.1).collect();
    spacings.sort_by(f64::total_cmp);
    let typical = spacings.get(spacings.len() / 2).copied();
    let best: Vec<(f64, usize)> = choice
        .iter()
        .filter(|&&(k, s)| match s.or(typical) {
            Some(h) => (x2_of(k) - x2_mm).abs() <= 0.5 * h + tiny,
            None => true,
        })
        .map(|&(k, _)| (centres_mm[cols[k][0]][0], k))
        .collect();
    let near = best
        .iter()
        .map(|&(_, k)| centres_mm[cols[k][0]][1])
        .min_by(|p, q| (p - x2_mm).abs().total_cmp(&(q - x2_mm).abs()))
        .unwrap_or(x2_mm);
    let row: Vec<usize> = best
        .iter()
        .flat_map(|&(_, k)| cols[k].iter().copied())
        .collect();
    if row.is_empty() {
        return Err(input(format!(
            "no cells with x1 in {} .. {} mm at x2 = {near:.3} mm",
            x1_range_mm.0, x1_range_mm.1
        )));
    }
    // columns of equal x1
    let mut sorted = row.clone();
    sorted.sort_by(|&i, &j| {
        centres_mm[i][0]
            .total_cmp(&centres_mm[j][0])
            .then(centres_mm[i][2].total_cmp(&centres_mm[j][2]))
    });
    let mut columns: Vec<Vec<usize>> = Vec::new();
    for i in sorted {
        match columns.last_mut() {
            Some(col) if (centres_mm[col[0]][0] - centres_mm[i][0]).abs() <= tiny => col.push(i),
            _ => columns.push(vec![i]),
        }
    }
    for col in &mut columns {
        col.sort_by(|&i, &j| centres_mm[i][2].total_cmp(&centres_mm[j][2]));
    }
    // the plate: columns with the most common cell count
    let mut counts: Vec<(usize, usize)> = Vec::new();
    for col in &columns {
        match counts.iter_mut().find(|(n, _)| *n == col.len()) {
            Some(c) => c.1 += 1,
            None => counts.push((col.len(), 1)),
        }
    }
    let modal = counts
        .iter()
        .max_by(|a, b| a.1.cmp(&b.1).then(b.0.cmp(&a.0)))
        .map(|c| c.0)
        .unwrap_or(0);
    let plate: Vec<&Vec<usize>> = columns.iter().filter(|c| c.len() == modal).collect();
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for col in &plate {
        lo = lo.min(centres_mm[col[0]][2]);
        hi = hi.max(centres_mm[col[col.len() - 1]][2]);
    }
    let mut prof = FlowProfile {
        x2_mm: near,
        x1_mm: Vec::new(),
        x3_mm: Vec::new(),
        z_mm: Vec::new(),
        cells: Vec::new(),
        a11: Vec::new(),
        a22: Vec::new(),
    };
    let mid = 0.5 * (lo + hi);
    for col in &columns {
        let inside: Vec<usize> = col
            .iter()
            .copied()
            .filter(|&i| centres_mm[i][2] >= lo - tiny && centres_mm[i][2] <= hi + tiny)
            .collect();
        if inside.is_empty() {
            continue;
        }
        let x3: Vec<f64> = inside.iter().map(|&i| centres_mm[i][2]).collect();
        let n = x3.len();
        let k = match (layer, surface.side) {
            (Layer::Surface, SprueSide::Min) => 0,
            (Layer::Surface, SprueSide::Max) => n - 1,
            (Layer::Midplane, _) => (0..n)
                .min_by(|&p, &q| (x3[p] - mid).abs().total_cmp(&(x3[q] - mid).abs()))
                .unwrap_or(0),
        };
        let s = match surface.x3_mm {
            Some(s) => s,
            None if n >= 2 => match surface.side {
                SprueSide::Min => x3[0] - 0.5 * (x3[1] - x3[0]),
                SprueSide::Max => x3[n - 1] + 0.5 * (x3[n - 1] - x3[n - 2]),
            },
            None => f64::NAN,
        };
        let i = inside[k];
        prof.x1_mm.push(centres_mm[i][0]);
        prof.x3_mm.push(x3[k]);
        prof.z_mm.push((x3[k] - s).abs());
        prof.cells.push(i);
        prof.a11.push(a[i][0]);
        prof.a22.push(a[i][3]);
    }
    Ok(prof)
}

// ---------------------------------------------------------------------------------------
// Synthetic CT profiles
// ---------------------------------------------------------------------------------------

/// A synthetic CT profile made from a simulated column: at each cell-centre `z`, `scans`
/// noisy copies of the simulated `A11`, `A22` (independent Gaussian noise of standard
/// deviation `sigma`, seeded ChaCha8, values clipped to `[0, 1]` and `A11 + A22 <= 1`);
/// the mean over the scans and their min/max. NOT measured data.
pub fn synthetic_ct(col: &Column, seed: u64, sigma: f64, scans: usize) -> CtProfile {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let scans = scans.max(1);
    let mut normal = move || {
        // Box-Muller
        let u1: f64 = rng.gen::<f64>().max(1e-300);
        let u2: f64 = rng.gen::<f64>();
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    };
    let round = |x: f64| (x * 1e4).round() / 1e4;
    let mut ct = CtProfile {
        source: PathBuf::new(),
        z_mm: Vec::new(),
        a11: Vec::new(),
        a22: Vec::new(),
        a11_band: Some((Vec::new(), Vec::new())),
        a22_band: Some((Vec::new(), Vec::new())),
    };
    for (k, &z) in col.z_mm.iter().enumerate() {
        let mut s11 = Vec::with_capacity(scans);
        let mut s22 = Vec::with_capacity(scans);
        for _ in 0..scans {
            let a11 = (col.a[k][0] + sigma * normal()).clamp(0.0, 1.0);
            let a22 = (col.a[k][3] + sigma * normal()).clamp(0.0, 1.0 - a11);
            s11.push(round(a11));
            s22.push(round(a22));
        }
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        let mn = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min);
        let mx = |v: &[f64]| v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        ct.z_mm.push(round(z));
        ct.a11.push(mean(&s11));
        ct.a22.push(mean(&s22));
        if let Some((lo, hi)) = ct.a11_band.as_mut() {
            lo.push(mn(&s11));
            hi.push(mx(&s11));
        }
        if let Some((lo, hi)) = ct.a22_band.as_mut() {
            lo.push(mn(&s22));
            hi.push(mx(&s22));
        }
    }
    ct
}
