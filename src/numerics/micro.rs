//! Microscale orientation data: reading, validating and averaging time series of the
//! second-order orientation tensor, one CSV file per realization.
//!
//! Two layouts are read:
//! * the SPH layout (Meyer et al. 2020, `data/sph/meyer2020/*/*/A.csv`): no header, ten
//!   columns `t, A11, A12, A13, A21, A22, A23, A31, A32, A33` (full tensor, row-major);
//! * foamfit's own layout (what `foamfit solve --out` writes): the header
//!   `t,A11,A12,A13,A22,A23,A33` and seven columns.
//!
//! A ten-column file may also carry the header `t,A11,A12,A13,A21,A22,A23,A31,A32,A33`.
//! Blank lines and lines starting with `#` are skipped.
//!
//! Every row is checked: the right number of columns, numbers that parse and are finite,
//! strictly increasing times, symmetry (ten-column files, within [`SYMMETRY_TOL`]), trace
//! within [`TRACE_TOL`] of 1 and positive semi-definiteness (smallest eigenvalue at least
//! `-PSD_TOL`). An error names the file and the line.
//!
//! Several files are realizations of one experiment: [`average`] puts them on a common
//! time grid (linear interpolation where their times differ), and keeps the mean and the
//! component-wise min/max band.

use crate::numerics::tensor::SymTensor;
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};

/// Allowed `|tr A - 1|` of a data row.
pub const TRACE_TOL: f64 = 1e-3;
/// Allowed `|A_ij - A_ji|` of a ten-column data row.
pub const SYMMETRY_TOL: f64 = 1e-6;
/// Allowed negative eigenvalue of a data row (`lambda_min >= -PSD_TOL`).
pub const PSD_TOL: f64 = 1e-3;
/// Relative tolerance under which two realizations' times count as the same grid.
pub const SAME_TIME_TOL: f64 = 1e-9;

/// The header of foamfit's seven-column layout.
pub const HEADER7: &str = "t,A11,A12,A13,A22,A23,A33";
/// The optional header of the ten-column layout.
pub const HEADER10: &str = "t,A11,A12,A13,A21,A22,A23,A31,A32,A33";

/// Errors reading or combining micro data. Row errors carry the 1-based line number.
#[derive(Debug, thiserror::Error)]
pub enum MicroError {
    #[error("{}: cannot read: {source}", .path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{}: no data rows (empty file?); expected rows 't,A11,...' (10 columns without header, or the header '{HEADER7}')", .path.display())]
    Empty { path: PathBuf },
    #[error("{}: only {rows} data row(s); a time series needs at least 2", .path.display())]
    TooShort { path: PathBuf, rows: usize },
    #[error("{}:{line}: {message}", .path.display())]
    Row {
        path: PathBuf,
        line: usize,
        message: String,
    },
    #[error("no data files given")]
    NoFiles,
    #[error("the time ranges of the realizations do not overlap: {0}")]
    NoOverlap(String),
    #[error("the realizations cover different time ranges ({0}); fitting only their common part would drop data silently: trim the files, or pass --common-range to fit the common range")]
    DifferentRanges(String),
}

/// The column layout of a data file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Layout {
    /// Ten columns: `t` and the full tensor, row-major.
    Full9,
    /// Seven columns: `t` and the six independent components.
    Sym6,
}

impl Layout {
    pub fn columns(self) -> usize {
        match self {
            Layout::Full9 => 10,
            Layout::Sym6 => 7,
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            Layout::Full9 => "t + 9 components (row-major)",
            Layout::Sym6 => "t + 6 components (A11,A12,A13,A22,A23,A33)",
        }
    }
}

/// One realization: `A(t)` at the data times, with where it came from.
#[derive(Debug, Clone, PartialEq)]
pub struct MicroSeries {
    pub path: PathBuf,
    /// SHA-256 of the file's bytes, lower-case hex.
    pub sha256: String,
    pub layout: Layout,
    pub times: Vec<f64>,
    pub states: Vec<SymTensor>,
}

impl MicroSeries {
    pub fn t_start(&self) -> f64 {
        self.times.first().copied().unwrap_or(0.0)
    }
    pub fn t_end(&self) -> f64 {
        self.times.last().copied().unwrap_or(0.0)
    }

    /// `A` at `t` by linear interpolation (clamped to the end values outside the range).
    pub fn interpolate(&self, t: f64) -> SymTensor {
        let n = self.times.len();
        if n == 0 {
            return SymTensor::default();
        }
        if t <= self.times[0] {
            return self.states[0];
        }
        if t >= self.times[n - 1] {
            return self.states[n - 1];
        }
        // First index with times[i] > t; 1 <= i <= n - 1 here.
        let i = self.times.partition_point(|&x| x <= t);
        let (t0, t1) = (self.times[i - 1], self.times[i]);
        let w = (t - t0) / (t1 - t0);
        self.states[i - 1]
            .scale(1.0 - w)
            .add(&self.states[i].scale(w))
    }
}

fn row_err(path: &Path, line: usize, message: impl Into<String>) -> MicroError {
    MicroError::Row {
        path: path.to_path_buf(),
        line,
        message: message.into(),
    }
}

fn normalized_header(line: &str) -> String {
    line.split(',')
        .map(|s| s.trim().to_ascii_lowercase())
        .collect::<Vec<_>>()
        .join(",")
}

/// Reads and validates one data file.
pub fn read_series(path: &Path) -> Result<MicroSeries, MicroError> {
    let bytes = std::fs::read(path).map_err(|source| MicroError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let sha256 = Sha256::digest(&bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect::<String>();
    let text = String::from_utf8(bytes).map_err(|e| {
        // Report the line of the first invalid byte.
        let upto = e.utf8_error().valid_up_to();
        let line = e.as_bytes()[..upto].iter().filter(|&&b| b == b'\n').count() + 1;
        row_err(path, line, "not UTF-8 text (is this a CSV file?)")
    })?;
    let mut s = parse_series(&text, path)?;
    s.sha256 = sha256;
    Ok(s)
}

/// Parses the text of a data file (`path` names it in errors; the checksum is left empty).
pub fn parse_series(text: &str, path: &Path) -> Result<MicroSeries, MicroError> {
    // Spreadsheet programs start UTF-8 CSV files with a byte-order mark.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut layout: Option<Layout> = None;
    let mut times: Vec<f64> = Vec::new();
    let mut states: Vec<SymTensor> = Vec::new();
    for (idx, raw) in text.lines().enumerate() {
        let line_no = idx + 1;
        let line = raw.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        if layout.is_none() && times.is_empty() && line.starts_with(|c: char| c.is_alphabetic()) {
            layout = Some(header_layout(line, path, line_no)?);
            continue;
        }
        let lay = *layout.get_or_insert(Layout::Full9);
        let v = row_numbers(line, lay, path, line_no)?;
        let t = v[0];
        check_time(t, times.last().copied(), path, line_no)?;
        let a = row_tensor(&v, lay, path, line_no)?;
        check_orientation(&a, t, path, line_no)?;
        times.push(t);
        states.push(a);
    }
    match times.len() {
        0 => Err(MicroError::Empty {
            path: path.to_path_buf(),
        }),
        1 => Err(MicroError::TooShort {
            path: path.to_path_buf(),
            rows: 1,
        }),
        _ => Ok(MicroSeries {
            path: path.to_path_buf(),
            sha256: String::new(),
            layout: layout.unwrap_or(Layout::Full9),
            times,
            states,
        }),
    }
}

/// The layout a header line names (7 or 10 columns, case and spacing ignored).
fn header_layout(line: &str, path: &Path, line_no: usize) -> Result<Layout, MicroError> {
    let h = normalized_header(line);
    if h == HEADER7.to_ascii_lowercase() {
        Ok(Layout::Sym6)
    } else if h == HEADER10.to_ascii_lowercase() {
        Ok(Layout::Full9)
    } else {
        Err(row_err(
            path,
            line_no,
            format!(
                "unknown header '{}'; expected '{HEADER7}', '{HEADER10}', or no header with 10 columns",
                crate::numerics::limits::quote(line)
            ),
        ))
    }
}

/// A data row's finite numbers, as many as the layout has columns (`v[0]` is the time).
fn row_numbers(
    line: &str,
    lay: Layout,
    path: &Path,
    line_no: usize,
) -> Result<[f64; 10], MicroError> {
    let fields: Vec<&str> = line.split(',').map(str::trim).collect();
    if fields.len() != lay.columns() {
        return Err(row_err(
            path,
            line_no,
            format!(
                "expected {} columns ({}), found {}",
                lay.columns(),
                lay.name(),
                fields.len()
            ),
        ));
    }
    let mut v = [0.0; 10];
    for (c, f) in fields.iter().enumerate() {
        let x: f64 = f.parse().map_err(|_| {
            row_err(
                path,
                line_no,
                format!(
                    "column {}: '{}' is not a number",
                    c + 1,
                    crate::numerics::limits::quote(f)
                ),
            )
        })?;
        if !x.is_finite() {
            return Err(row_err(
                path,
                line_no,
                format!("column {}: value '{f}' is not finite", c + 1),
            ));
        }
        v[c] = x;
    }
    Ok(v)
}

/// Times start at or after 0 (s since the start of the flow) and increase strictly.
fn check_time(t: f64, prev: Option<f64>, path: &Path, line_no: usize) -> Result<(), MicroError> {
    match prev {
        None if t < 0.0 => Err(row_err(
            path,
            line_no,
            format!("the first time is {t} s: times are s since the start of the flow, >= 0"),
        )),
        Some(prev) if t <= prev => Err(row_err(
            path,
            line_no,
            format!("time {t} does not increase (previous row: {prev})"),
        )),
        _ => Ok(()),
    }
}

/// The row's orientation tensor; a 9-component row must be symmetric within
/// `SYMMETRY_TOL` and gives the mean of each off-diagonal pair.
fn row_tensor(
    v: &[f64; 10],
    lay: Layout,
    path: &Path,
    line_no: usize,
) -> Result<SymTensor, MicroError> {
    match lay {
        Layout::Sym6 => Ok(SymTensor([v[1], v[2], v[3], v[4], v[5], v[6]])),
        Layout::Full9 => {
            // v[1..10] = A11 A12 A13 A21 A22 A23 A31 A32 A33
            let pairs = [
                (2, 4, "A12", "A21"),
                (3, 7, "A13", "A31"),
                (6, 8, "A23", "A32"),
            ];
            for (i, j, ni, nj) in pairs {
                let d = (v[i] - v[j]).abs();
                if d > SYMMETRY_TOL {
                    return Err(row_err(
                        path,
                        line_no,
                        format!(
                            "not symmetric: {ni} = {} but {nj} = {} (|difference| {d:.3e} > {SYMMETRY_TOL:e})",
                            v[i], v[j]
                        ),
                    ));
                }
            }
            Ok(SymTensor([
                v[1],
                0.5 * (v[2] + v[4]),
                0.5 * (v[3] + v[7]),
                v[5],
                0.5 * (v[6] + v[8]),
                v[9],
            ]))
        }
    }
}

/// A is an orientation tensor: trace 1 within `TRACE_TOL`, eigenvalues >= -`PSD_TOL`.
fn check_orientation(a: &SymTensor, t: f64, path: &Path, line_no: usize) -> Result<(), MicroError> {
    let tr = a.trace();
    if (tr - 1.0).abs() > TRACE_TOL {
        return Err(row_err(
            path,
            line_no,
            format!("trace A11 + A22 + A33 = {tr} at t = {t}, must be 1 within {TRACE_TOL:e}"),
        ));
    }
    let lmin = a.min_eigenvalue();
    if lmin < -PSD_TOL {
        return Err(row_err(
            path,
            line_no,
            format!(
                "not positive semi-definite at t = {t}: smallest eigenvalue {lmin:.4e} < -{PSD_TOL:e}"
            ),
        ));
    }
    Ok(())
}

/// Realizations on a common time grid: mean and component-wise min/max.
#[derive(Debug, Clone, PartialEq)]
pub struct Ensemble {
    pub times: Vec<f64>,
    pub mean: Vec<SymTensor>,
    pub min: Vec<SymTensor>,
    pub max: Vec<SymTensor>,
    /// The realizations as read (their own times).
    pub members: Vec<MicroSeries>,
    /// Whether the members had to be interpolated onto the grid.
    pub interpolated: bool,
}

impl Ensemble {
    /// The mean as a series (for fitting), named after the first member.
    pub fn mean_series(&self) -> MicroSeries {
        MicroSeries {
            path: PathBuf::from(format!("mean of {} realization(s)", self.members.len())),
            sha256: String::new(),
            layout: Layout::Sym6,
            times: self.times.clone(),
            states: self.mean.clone(),
        }
    }
}

fn same_times(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len()
        && a.iter()
            .zip(b)
            .all(|(x, y)| (x - y).abs() <= SAME_TIME_TOL * x.abs().max(y.abs()).max(1.0))
}

/// Averages realizations. Identical time grids are averaged point by point; otherwise the
/// grid is the first file's times inside the common range `[max start, min end]`, and every
/// realization is linearly interpolated onto it. Ranges that do not overlap are refused.
pub fn average(members: Vec<MicroSeries>) -> Result<Ensemble, MicroError> {
    let first = members.first().ok_or(MicroError::NoFiles)?;
    let all_same = members.iter().all(|m| same_times(&m.times, &first.times));
    let times: Vec<f64> = if all_same {
        first.times.clone()
    } else {
        let lo = members
            .iter()
            .map(MicroSeries::t_start)
            .fold(f64::NEG_INFINITY, f64::max);
        let hi = members
            .iter()
            .map(MicroSeries::t_end)
            .fold(f64::INFINITY, f64::min);
        let describe = || {
            members
                .iter()
                .map(|m| format!("{}: {} to {}", m.path.display(), m.t_start(), m.t_end()))
                .collect::<Vec<_>>()
                .join("; ")
        };
        if lo >= hi {
            return Err(MicroError::NoOverlap(describe()));
        }
        let grid: Vec<f64> = first
            .times
            .iter()
            .copied()
            .filter(|&t| t >= lo && t <= hi)
            .collect();
        if grid.len() < 2 {
            return Err(MicroError::NoOverlap(format!(
                "fewer than 2 times of {} fall into the common range [{lo}, {hi}] ({})",
                first.path.display(),
                describe()
            )));
        }
        grid
    };
    let n = members.len() as f64;
    let mut mean = Vec::with_capacity(times.len());
    let mut min = Vec::with_capacity(times.len());
    let mut max = Vec::with_capacity(times.len());
    for (k, &t) in times.iter().enumerate() {
        let mut s = [0.0; 6];
        let mut lo = [f64::INFINITY; 6];
        let mut hi = [f64::NEG_INFINITY; 6];
        for m in &members {
            let a = if all_same {
                m.states[k]
            } else {
                m.interpolate(t)
            };
            for c in 0..6 {
                s[c] += a.0[c];
                lo[c] = lo[c].min(a.0[c]);
                hi[c] = hi[c].max(a.0[c]);
            }
        }
        mean.push(SymTensor(s.map(|x| x / n)));
        min.push(SymTensor(lo));
        max.push(SymTensor(hi));
    }
    Ok(Ensemble {
        times,
        mean,
        min,
        max,
        members,
        interpolated: !all_same,
    })
}

/// Reads every file and averages them.
/// Realizations of different time ranges are refused ([`MicroError::DifferentRanges`]);
/// [`read_ensemble_common`] fits their common range instead.
pub fn read_ensemble(paths: &[PathBuf]) -> Result<Ensemble, MicroError> {
    let members = read_members(paths)?;
    check_same_range(&members)?;
    average(members)
}

/// [`read_ensemble`] that accepts different time ranges and keeps the common one.
pub fn read_ensemble_common(paths: &[PathBuf]) -> Result<Ensemble, MicroError> {
    average(read_members(paths)?)
}

fn read_members(paths: &[PathBuf]) -> Result<Vec<MicroSeries>, MicroError> {
    if paths.is_empty() {
        return Err(MicroError::NoFiles);
    }
    paths.iter().map(|p| read_series(p)).collect()
}

/// Checks that all realizations start and end at the same time (within
/// [`SAME_TIME_TOL`]).
pub fn check_same_range(members: &[MicroSeries]) -> Result<(), MicroError> {
    let Some(first) = members.first() else {
        return Ok(());
    };
    let same = |a: f64, b: f64| (a - b).abs() <= SAME_TIME_TOL * a.abs().max(b.abs()).max(1.0);
    if members
        .iter()
        .all(|m| same(m.t_start(), first.t_start()) && same(m.t_end(), first.t_end()))
    {
        return Ok(());
    }
    Err(MicroError::DifferentRanges(
        members
            .iter()
            .map(|m| {
                format!(
                    "{}: {} to {} s, {} rows",
                    m.path.display(),
                    m.t_start(),
                    m.t_end(),
                    m.times.len()
                )
            })
            .collect::<Vec<_>>()
            .join("; "),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p() -> &'static Path {
        Path::new("x.csv")
    }

    #[test]
    fn both_layouts() {
        let s = parse_series(
            "t,A11,A12,A13,A22,A23,A33\n0,1,0,0,0,0,0\n1,0.5,0.1,0,0.5,0,0\n",
            p(),
        )
        .unwrap();
        assert_eq!(s.layout, Layout::Sym6);
        assert_eq!(s.states[1].0[1], 0.1);
        let s = parse_series(
            "0,1,0,0,0,0,0,0,0,0\r\n\r\n# comment\n1,0.5,0.1,0,0.1,0.5,0,0,0,0\n",
            p(),
        )
        .unwrap();
        assert_eq!(s.layout, Layout::Full9);
        assert_eq!(s.times, vec![0.0, 1.0]);
    }

    #[test]
    fn row_errors_name_the_line() {
        let cases = [
            (
                "0,1,0,0,0,0,0,0,0,0\n1,0.5,0.2,0,0.1,0.5,0,0,0,0\n",
                "not symmetric",
            ),
            ("0,1,0,0,0,0,0,0,0,0\n1,1.3,0,0,0,0,0,0,0,0\n", "trace"),
            (
                "0,1,0,0,0,0,0,0,0,0\n1,0.5,0.6,0,0.6,0.5,0,0,0,0\n",
                "positive semi-definite",
            ),
            ("0,1,0,0,0,0,0,0,0,0\n1,x,0,0,0,0,0,0,0,0\n", "not a number"),
            ("0,1,0,0,0,0,0,0,0,0\n1,NaN,0,0,0,0,0,0,0,0\n", "not finite"),
            (
                "0,1,0,0,0,0,0,0,0,0\n1,1,0,0,0,0,0,0,0\n",
                "expected 10 columns",
            ),
            (
                "0,1,0,0,0,0,0,0,0,0\n0,1,0,0,0,0,0,0,0,0\n",
                "does not increase",
            ),
        ];
        for (text, what) in cases {
            let e = parse_series(text, p()).unwrap_err().to_string();
            assert!(e.starts_with("x.csv:2: ") && e.contains(what), "{e}");
        }
        assert!(matches!(
            parse_series("", p()),
            Err(MicroError::Empty { .. })
        ));
        assert!(parse_series("t,B\n", p()).is_err());
    }

    #[test]
    fn averaging_interpolates_and_refuses_disjoint_ranges() {
        let mk = |times: Vec<f64>, a11: Vec<f64>| MicroSeries {
            path: PathBuf::from("m"),
            sha256: String::new(),
            layout: Layout::Sym6,
            states: a11
                .iter()
                .map(|&x| SymTensor([x, 0.0, 0.0, 1.0 - x, 0.0, 0.0]))
                .collect(),
            times,
        };
        let a = mk(vec![0.0, 1.0, 2.0], vec![1.0, 0.5, 0.0]);
        let b = mk(vec![0.5, 1.5, 2.5], vec![1.0, 1.0, 1.0]);
        let e = average(vec![a.clone(), b.clone()]).unwrap();
        assert!(e.interpolated);
        assert_eq!(e.times, vec![1.0, 2.0]);
        assert!((e.mean[0].0[0] - 0.75).abs() < 1e-15);
        assert_eq!(e.min[1].0[0], 0.0);
        assert_eq!(e.max[1].0[0], 1.0);
        let c = mk(vec![3.0, 4.0], vec![1.0, 1.0]);
        assert!(matches!(
            average(vec![a.clone(), c]),
            Err(MicroError::NoOverlap(_))
        ));
        let same = average(vec![a.clone(), a]).unwrap();
        assert!(!same.interpolated && same.times.len() == 3);
    }
}
