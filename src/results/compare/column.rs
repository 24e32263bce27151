//! The simulated columns: the case read for comparison (time resolution, the cell
//! centres, the orientation field `A`; [`read_case`], or a VTK input through
//! [`crate::results::vtk`]: [`read_vtk_case`], either: [`read_any_case`]) and the
//! through-thickness column at
//! a CT position ([`extract_column`]) sampled at the CT `z`'s ([`sample_column`]), as the
//! [`super`] module documentation describes.

use crate::openfoam::{self, FoamError};
use crate::results::common::{TimeSel, SIM_PSD_TOL, SIM_TRACE_TOL};
use crate::results::compare::{case_err, read_scene, CaseScene, CompareError, MeshUnit, SprueSide};
use crate::results::vtk::{is_vtk_input, read_vtk, SymOrder, VtkError};
use std::path::{Path, PathBuf};

/// A CT `z` counts as a cell-centre `z` within this fraction of the smallest spacing of
/// the column's centres.
pub const SAME_Z_TOL: f64 = 0.02;

// ---------------------------------------------------------------------------------------
// Reading the case
// ---------------------------------------------------------------------------------------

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
    /// Computed from the cells of a VTK file ([`crate::results::vtk`]); `vertex_mean_cells` cells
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
        if let Err(m) = crate::numerics::limits::orientation(a, SIM_TRACE_TOL, SIM_PSD_TOL) {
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

/// [`read_vtk`] as the [`CaseData`] of `compare` and `profile` (centres scaled to mm, no
/// scene metadata: positions and the sprue side come from the command line).
pub fn read_vtk_case(
    path: &Path,
    field: &str,
    time: TimeSel,
    unit: MeshUnit,
    order: SymOrder,
) -> Result<CaseData, VtkError> {
    let v = read_vtk(path, field, time, order)?;
    let s = unit.to_mm();
    Ok(CaseData {
        case: path.to_path_buf(),
        time: v.time.map(|t| t.to_string()).unwrap_or_else(|| "-".into()),
        centres_mm: v.centres.iter().map(|c| c.map(|x| x * s)).collect(),
        a: v.a,
        centres_from: CentreSource::Vtk {
            file: v.file,
            vertex_mean_cells: v.vertex_mean_cells,
        },
        scene: CaseScene::default(),
    })
}

/// An OpenFOAM case or a VTK input ([`is_vtk_input`]), read for `compare`/`profile`.
pub fn read_any_case(
    path: &Path,
    field: &str,
    time: TimeSel,
    unit: MeshUnit,
    run_postprocess: bool,
    order: SymOrder,
) -> Result<CaseData, CompareError> {
    if is_vtk_input(path) {
        return Ok(read_vtk_case(path, field, time, unit, order)?);
    }
    read_case(path, field, time, unit, run_postprocess)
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

/// The largest extent of the centres along any axis (the scale of the tolerances).
pub(super) fn extent(centres: &[[f64; 3]]) -> f64 {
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
