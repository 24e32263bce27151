//! The CT files: the measured (or synthetic) through-thickness profiles
//! ([`CtProfile`]), read and validated from CSV ([`read_ct_csv`], [`parse_ct_csv`]),
//! written back ([`ct_csv_string`], [`write_ct_csv`]), and the synthetic profiles made from
//! a simulated column ([`synthetic_ct`]). The file format is in the [`super`] module
//! documentation.

use crate::fsutil::write_atomic;
use crate::results::compare::column::Column;
use crate::results::compare::{row_err, CompareError};
use rand::{Rng, SeedableRng};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Tolerance of the CT row checks (`0 <= A <= 1`, `A11 + A22 <= 1`, `min <= A <= max`).
pub const CT_TOL: f64 = 1e-6;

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

/// The known columns (lower case), in the order of a row's values.
const COLS: [&str; 7] = [
    "z", "a11", "a22", "a11_min", "a11_max", "a22_min", "a22_max",
];

/// The scan bands: indices into [`COLS`] of the mean, its min and its max, and the name.
const BANDS: [(usize, usize, usize, &str); 2] = [(1, 3, 4, "A11"), (2, 5, 6, "A22")];

/// A CT file's header line: where each of [`COLS`] is in a row.
struct CtHeader<'a> {
    /// The header's 1-based line number.
    line: usize,
    /// The column names as written.
    names: Vec<&'a str>,
    /// The field index of each of [`COLS`], `None` when the file has no such column.
    idx: [Option<usize>; 7],
}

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
///
/// The steps: the header (`parse_header`), then per data row its numbers (`parse_row`),
/// the order of `z` (`ZOrder`) and the values (`check_values`).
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
    let header = parse_header(path, hline, header)?;
    let mut cols: [Vec<f64>; 7] = Default::default();
    let mut z_order = ZOrder::default();
    for (line, row) in lines {
        let v = parse_row(path, line, row, &header)?;
        z_order.push(path, line, v[0])?;
        check_values(path, line, &v, &header)?;
        for (k, col) in cols.iter_mut().enumerate() {
            if header.idx[k].is_some() {
                col.push(v[k]);
            }
        }
    }
    if cols[0].is_empty() {
        return Err(row_err(path, header.line, "no data rows after the header"));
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

/// The header at line `line`: every name one of [`COLS`] (case-insensitive) and given
/// once, `z`, `A11`, `A22` present, each `_min` with its `_max`.
fn parse_header<'a>(
    path: &Path,
    line: usize,
    header: &'a str,
) -> Result<CtHeader<'a>, CompareError> {
    let mut idx: [Option<usize>; 7] = [None; 7];
    let names: Vec<&str> = header.split(',').map(str::trim).collect();
    for (i, name) in names.iter().enumerate() {
        let lower = name.to_ascii_lowercase();
        let Some(k) = COLS.iter().position(|c| *c == lower) else {
            if name.parse::<f64>().is_ok() {
                return Err(row_err(
                    path,
                    line,
                    "expected a header line (z,A11,A22,...), found numbers",
                ));
            }
            return Err(row_err(
                path,
                line,
                format!(
                    "unknown column '{}' (known: z, A11, A22, A11_min, A11_max, A22_min, A22_max)",
                    crate::numerics::limits::quote(name)
                ),
            ));
        };
        if idx[k].is_some() {
            return Err(row_err(path, line, format!("column '{name}' given twice")));
        }
        idx[k] = Some(i);
    }
    for (k, need) in ["z", "A11", "A22"].iter().enumerate() {
        if idx[k].is_none() {
            return Err(row_err(
                path,
                line,
                format!("missing column '{need}' (required: z, A11, A22)"),
            ));
        }
    }
    for (_, lo, hi, name) in BANDS {
        if idx[lo].is_some() != idx[hi].is_some() {
            return Err(row_err(
                path,
                line,
                format!("{name}_min and {name}_max must be given together"),
            ));
        }
    }
    Ok(CtHeader { line, names, idx })
}

/// The values of the data row at line `line` in [`COLS`] order (NaN for a column the
/// file does not have): as many fields as the header, each present column a finite
/// number.
fn parse_row(
    path: &Path,
    line: usize,
    row: &str,
    header: &CtHeader,
) -> Result<[f64; 7], CompareError> {
    let fields: Vec<&str> = row.split(',').map(str::trim).collect();
    let ncols = header.names.len();
    if fields.len() != ncols {
        return Err(row_err(
            path,
            line,
            format!("{} columns, the header has {ncols}", fields.len()),
        ));
    }
    let mut v = [f64::NAN; 7];
    for (k, slot) in header.idx.iter().enumerate() {
        let Some(i) = *slot else { continue };
        let s = fields[i];
        let x = s.parse::<f64>().map_err(|_| {
            row_err(
                path,
                line,
                format!(
                    "{}: '{}' is not a number",
                    header.names[i],
                    crate::numerics::limits::quote(s)
                ),
            )
        })?;
        if !x.is_finite() {
            return Err(row_err(
                path,
                line,
                format!("{}: not finite", header.names[i]),
            ));
        }
        v[k] = x;
    }
    Ok(v)
}

/// The `z` of the rows so far: each `z >= 0` and larger than the one before. It keeps
/// the last two rows, to blame a jump rather than the row after it.
#[derive(Default)]
struct ZOrder {
    /// (line, z) of the previous row.
    prev: Option<(usize, f64)>,
    /// `z` of the row before that.
    prev2: Option<f64>,
}

impl ZOrder {
    /// Checks the `z` of the row at line `line` and records it.
    fn push(&mut self, path: &Path, line: usize, z: f64) -> Result<(), CompareError> {
        if z < 0.0 {
            return Err(row_err(
                path,
                line,
                format!("z = {z} mm is negative (z is the distance from the sprue-side surface)"),
            ));
        }
        if let Some((pline, p)) = self.prev {
            if z <= p {
                // 0.3, 99, 0.7: the 99 is wrong, not the 0.7.
                if let Some(p2) = self.prev2.filter(|&p2| p2 < z) {
                    return Err(row_err(
                        path,
                        pline,
                        format!(
                            "z = {p} mm jumps out of order (the rows around it have {p2} and {z} mm)"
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
        self.prev2 = self.prev.map(|(_, p)| p);
        self.prev = Some((line, z));
        Ok(())
    }
}

/// The value checks of the row at line `line` (within [`CT_TOL`]): every `A` column in
/// `[0, 1]` (diagonal components of an orientation tensor), `A11 + A22 <= 1`, each mean
/// within its scan band.
fn check_values(
    path: &Path,
    line: usize,
    v: &[f64; 7],
    header: &CtHeader,
) -> Result<(), CompareError> {
    for k in 1..7 {
        let Some(i) = header.idx[k] else { continue };
        if !(-CT_TOL..=1.0 + CT_TOL).contains(&v[k]) {
            return Err(row_err(
                path,
                line,
                format!(
                    "{} = {} is outside [0, 1] (a diagonal component of an orientation tensor)",
                    header.names[i], v[k]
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
    for (val, lo, hi, name) in BANDS {
        if header.idx[lo].is_some() && !(v[lo] - CT_TOL <= v[val] && v[val] <= v[hi] + CT_TOL) {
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
    Ok(())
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
