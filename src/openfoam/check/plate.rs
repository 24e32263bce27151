//! Physical sanity of a finished plate run (issue 5's "must show"): does the cavity fill,
//! is the melt volume the injected one, do temperature and degree of cure stay in their
//! ranges, is A an orientation tensor in every cell.
//!
//! Everything is read from the files OpenFOAM wrote (serial or decomposed): `alpha.melt`,
//! `A`, and when present `T`, `cure`, `p`; the cell volumes come from
//! `postProcess -func writeCellVolumes` (run once, written to `0/V`), the cell centres
//! from `writeCellCentres` (`0/C`, written by `foamfit run`).

use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::numerics::tensor::SymTensor;
use crate::openfoam::format::field::{read_case_field, result_times};
use crate::openfoam::run::post_process;
use crate::openfoam::scene::plate::{PlateError, PlateRecord, RECORD_FILE};

/// Fill fraction of the through-thickness column above which a CT position counts as
/// filled (the interface is smeared over a cell or two).
pub const FILLED: f64 = 0.99;

/// One write time of the melt volume balance.
#[derive(Debug, Clone, Serialize)]
pub struct VolumePoint {
    /// s
    pub time: f64,
    /// Melt volume in the domain, sum(alpha V), m^3.
    pub melt_volume: f64,
    /// Melt at t = 0 plus the volume flow times t, m^3.
    pub injected: f64,
    /// (melt_volume - injected) / (injected - initial): the error relative to what
    /// entered, the quantity the 2 % criterion is about.
    pub rel_error: f64,
    /// Melt volume entered so far over the cavity volume.
    pub nominal_fill: f64,
}

/// The sanity figures of one run.
#[derive(Debug, Clone, Serialize)]
pub struct Sanity {
    pub case: PathBuf,
    /// Latest time directory, the one the ranges below are taken at.
    pub time: String,
    pub n_cells: usize,
    /// Volume balance at every write time whose nominal fill is below 0.97 (later the
    /// melt reaches the vents and leaves the domain).
    pub volume: Vec<VolumePoint>,
    /// Mean melt fraction of the cells within half a cell of each CT line, latest time.
    pub fill_ct: Vec<(String, f64)>,
    /// Overall melt fraction of the cavity (sprue and plate) at the latest time.
    pub fill_cavity: f64,
    /// max |tr A - 1| over all cells, latest time.
    pub trace_error: f64,
    /// Smallest eigenvalue of A over all cells, latest time.
    pub min_eigenvalue: f64,
    /// Temperature range (K) in the melt (alpha > 0.5), latest time, if T exists.
    pub temperature: Option<(f64, f64)>,
    /// Degree of cure range in the melt, latest time, if `cure` exists.
    pub cure: Option<(f64, f64)>,
    /// Largest pressure (Pa) at the latest time, if `p` exists (for the viscous-heating
    /// margin: all dissipated work heats the melt by at most p / (rho cp)).
    pub max_pressure: Option<f64>,
}

fn err(case: &Path, m: impl Into<String>) -> PlateError {
    PlateError::Invalid(format!("{}: {}", case.display(), m.into()))
}

fn scalars(case: &Path, time: &str, name: &str, n: usize) -> Result<Vec<f64>, PlateError> {
    let f = read_case_field(case, time, name).map_err(|e| err(case, e.to_string()))?;
    let rows = f.rows::<1>(Some(n)).map_err(|e| err(case, e.to_string()))?;
    Ok(rows.into_iter().map(|r| r[0]).collect())
}

fn has_field(case: &Path, time: &str, name: &str) -> bool {
    let serial = case.join(time).join(name);
    serial.is_file() || case.join("processor0").join(time).join(name).is_file()
}

/// Runs `postProcess -func NAME -time 0` unless `0/FIELD` exists.
fn ensure_post_field(case: &Path, func: &str, field: &str) -> Result<(), PlateError> {
    if case.join("0").join(field).is_file() {
        return Ok(());
    }
    post_process(case, func, "0").map_err(|e| err(case, e.to_string()))?;
    if !case.join("0").join(field).is_file() {
        return Err(err(
            case,
            format!("postProcess -func {func} succeeded but wrote no 0/{field}"),
        ));
    }
    Ok(())
}

/// Reads the record `prepare plate` wrote.
pub fn read_record(case: &Path) -> Result<PlateRecord, PlateError> {
    let path = case.join(RECORD_FILE);
    let text = std::fs::read_to_string(&path).map_err(|source| PlateError::Io {
        path: path.clone(),
        source,
    })?;
    toml::from_str(&text).map_err(|e| err(&path, format!("not a plate record: {e}")))
}

/// The sanity figures of the finished run in `case`.
pub fn check(case: &Path) -> Result<Sanity, PlateError> {
    let record = read_record(case)?;
    ensure_post_field(case, "writeCellVolumes", "V")?;
    ensure_post_field(case, "writeCellCentres", "C")?;
    let n = record.n_cells;
    let volumes = scalars(case, "0", "V", n)?;
    let centres = rows::<3>(case, "0", "C", n)?;
    let initial = melt_volume(&scalars(case, "0", "alpha.melt", n)?, &volumes);
    let times = result_times(case).map_err(|e| err(case, e.to_string()))?;
    let Some((_, latest)) = times.last().cloned() else {
        return Err(err(case, "no time directory after 0: has the case run?"));
    };
    let volume = volume_balance(case, &record, &times, &volumes, initial)?;

    let alpha = scalars(case, &latest, "alpha.melt", n)?;
    // The cavity is x3 <= sprue length (mesh units m); the nozzle starts above it.
    let z_top = record_sprue_top(case)?;
    let fill_cavity = cavity_fill(&alpha, &volumes, &centres, z_top);
    let fill_ct = fill_at_ct_lines(case, &record.sets, &centres, &alpha)?;
    let (trace_error, min_eigenvalue) = orientation_bounds(case, &latest, n)?;
    let temperature = melt_range(case, &latest, "T", n, &alpha)?;
    let cure = melt_range(case, &latest, "cure", n, &alpha)?;
    let max_pressure = max_pressure(case, &latest, n)?;
    Ok(Sanity {
        case: case.to_path_buf(),
        time: latest,
        n_cells: n,
        volume,
        fill_ct,
        fill_cavity,
        trace_error,
        min_eigenvalue,
        temperature,
        cure,
        max_pressure,
    })
}

/// The `N`-component rows of a field, one per cell.
fn rows<const N: usize>(
    case: &Path,
    time: &str,
    name: &str,
    n: usize,
) -> Result<Vec<[f64; N]>, PlateError> {
    let f = read_case_field(case, time, name).map_err(|e| err(case, e.to_string()))?;
    f.rows::<N>(Some(n)).map_err(|e| err(case, e.to_string()))
}

/// The melt volume against the injected one at every write time whose nominal fill is
/// below 0.97 (later the melt reaches the vents and leaves the domain); `initial` is the
/// melt volume at t = 0.
fn volume_balance(
    case: &Path,
    record: &PlateRecord,
    times: &[(f64, String)],
    volumes: &[f64],
    initial: f64,
) -> Result<Vec<VolumePoint>, PlateError> {
    let n = record.n_cells;
    // A half or quarter model holds its share of the flow and of the cavity.
    let fraction = record.symmetry.fraction();
    let q = record.speed_cm3_s * 1e-6 * fraction;
    let mut volume = Vec::new();
    for (t, name) in times {
        let nominal = q * t / (record.cavity_volume * fraction);
        if nominal >= 0.97 {
            continue;
        }
        let melt = melt_volume(&scalars(case, name, "alpha.melt", n)?, volumes);
        let injected = initial + q * t;
        volume.push(VolumePoint {
            time: *t,
            melt_volume: melt,
            injected,
            rel_error: (melt - injected) / (q * t),
            nominal_fill: nominal,
        });
    }
    Ok(volume)
}

/// sum(alpha V): the melt volume, m^3.
fn melt_volume(alpha: &[f64], volumes: &[f64]) -> f64 {
    alpha.iter().zip(volumes).map(|(a, v)| a * v).sum()
}

/// The melt fraction of the cells with centres at x3 <= `z_top` (sprue and plate),
/// volume-weighted; 0 without such cells.
fn cavity_fill(alpha: &[f64], volumes: &[f64], centres: &[[f64; 3]], z_top: f64) -> f64 {
    let (mut va, mut vt) = (0.0, 0.0);
    for ((a, v), c) in alpha.iter().zip(volumes).zip(centres) {
        if c[2] <= z_top {
            va += a * v;
            vt += v;
        }
    }
    if vt > 0.0 {
        va / vt
    } else {
        0.0
    }
}

/// The mean melt fraction under each CT line (the sample sets named `CT...`): the plate
/// cells (x3 <= 0) of the column of centres closest to the line in x1-x2, i.e. within
/// half the local cell size.
fn fill_at_ct_lines(
    case: &Path,
    sets: &[(String, Vec<[f64; 3]>)],
    centres: &[[f64; 3]],
    alpha: &[f64],
) -> Result<Vec<(String, f64)>, PlateError> {
    let mut fill_ct = Vec::new();
    for (name, pts) in sets {
        if !name.starts_with("CT") {
            continue;
        }
        let (x, y) = (pts[0][0], pts[0][1]);
        let d2 = |c: &[f64; 3]| (c[0] - x).powi(2) + (c[1] - y).powi(2);
        let best = centres.iter().map(d2).fold(f64::INFINITY, f64::min);
        let (mut s, mut k) = (0.0, 0usize);
        for (c, a) in centres.iter().zip(alpha) {
            if c[2] <= 0.0 && d2(c) <= best * (1.0 + 1e-9) + 1e-18 {
                s += a;
                k += 1;
            }
        }
        if k == 0 {
            return Err(err(case, format!("no cells under {name}")));
        }
        fill_ct.push((name.clone(), s / k as f64));
    }
    Ok(fill_ct)
}

/// max |tr A - 1| and the smallest eigenvalue of A over all cells at `time`; a
/// non-finite component is an error.
fn orientation_bounds(case: &Path, time: &str, n: usize) -> Result<(f64, f64), PlateError> {
    let a = rows::<6>(case, time, "A", n)?;
    let mut trace_error: f64 = 0.0;
    let mut min_eigenvalue = f64::INFINITY;
    for r in &a {
        if r.iter().any(|x| !x.is_finite()) {
            return Err(err(case, format!("non-finite A at time {time}")));
        }
        let t = SymTensor(*r);
        trace_error = trace_error.max((t.trace() - 1.0).abs());
        min_eigenvalue = min_eigenvalue.min(t.min_eigenvalue());
    }
    Ok((trace_error, min_eigenvalue))
}

/// The range of field `name` in the melt (alpha > 0.5) at `time`; `None` when the run
/// did not write it.
fn melt_range(
    case: &Path,
    time: &str,
    name: &str,
    n: usize,
    alpha: &[f64],
) -> Result<Option<(f64, f64)>, PlateError> {
    if !has_field(case, time, name) {
        return Ok(None);
    }
    let v = scalars(case, time, name, n)?;
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for (x, a) in v.iter().zip(alpha) {
        if *a > 0.5 {
            lo = lo.min(*x);
            hi = hi.max(*x);
        }
    }
    Ok(Some((lo, hi)))
}

/// The largest pressure at `time`; `None` when the run did not write `p`.
fn max_pressure(case: &Path, time: &str, n: usize) -> Result<Option<f64>, PlateError> {
    if !has_field(case, time, "p") {
        return Ok(None);
    }
    Ok(Some(
        scalars(case, time, "p", n)?
            .into_iter()
            .fold(f64::NEG_INFINITY, f64::max),
    ))
}

/// The sprue's top (x3 of the nozzle end, m) from the case's scene copy.
fn record_sprue_top(case: &Path) -> Result<f64, PlateError> {
    let path = case.join("scene.toml");
    let text = std::fs::read_to_string(&path).map_err(|source| PlateError::Io {
        path: path.clone(),
        source,
    })?;
    let scene = crate::openfoam::scene::plate::Scene::parse(&text, &path)?;
    Ok(scene.sprue.length * 1e-3)
}

impl Sanity {
    /// Largest |relative volume error| over the checked write times.
    pub fn max_volume_error(&self) -> f64 {
        self.volume
            .iter()
            .map(|p| p.rel_error.abs())
            .fold(0.0, f64::max)
    }

    /// Human-readable summary, one quantity per line.
    pub fn summary(&self) -> String {
        let mut s = format!("sanity at t = {} s ({} cells):\n", self.time, self.n_cells);
        for (name, f) in &self.fill_ct {
            s.push_str(&format!("  fill fraction at {name}: {f:.4}\n"));
        }
        s.push_str(&format!(
            "  cavity fill fraction: {:.4}\n  melt volume vs injected: max error {:.3} % over {} write times\n",
            self.fill_cavity,
            100.0 * self.max_volume_error(),
            self.volume.len()
        ));
        s.push_str(&format!(
            "  A: max |tr A - 1| = {:.2e}, min eigenvalue = {:.3e}\n",
            self.trace_error, self.min_eigenvalue
        ));
        if let Some((lo, hi)) = self.temperature {
            s.push_str(&format!(
                "  T in the melt: {:.2} .. {:.2} C\n",
                lo - 273.15,
                hi - 273.15
            ));
        }
        if let Some((lo, hi)) = self.cure {
            s.push_str(&format!(
                "  degree of cure in the melt: {lo:.3e} .. {hi:.3e}\n"
            ));
        }
        if let Some(p) = self.max_pressure {
            s.push_str(&format!("  max pressure: {:.3} MPa\n", p * 1e-6));
        }
        s
    }
}
