//! Along the flow path (paper Fig. 12): `A11`, `A22` along `x1` in one layer of cells
//! (under the sprue-side surface or at the midplane) at one `x2` ([`along_flow`]).

use crate::results::compare::column::{extent, Surface};
use crate::results::compare::{CompareError, SprueSide};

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
/// plate's centre range. `z` is measured as in [`extract_column`](crate::results::compare::extract_column)
/// with the default surface (half a cell beyond the outermost centre) unless
/// `surface.x3_mm` is given.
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
    let cols = columns_by_x1_x2(centres_mm, &ok, tiny);
    let groups = group_by_x1(centres_mm, &cols, x1_range_mm, tiny);
    let best = nearest_in_x2(centres_mm, &cols, &groups, x2_mm, tiny);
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
    let columns = split_by_x1(centres_mm, row, tiny);
    let x3_range = plate_x3_range(centres_mm, &columns);
    let mut prof = FlowProfile {
        x2_mm: near,
        x1_mm: Vec::new(),
        x3_mm: Vec::new(),
        z_mm: Vec::new(),
        cells: Vec::new(),
        a11: Vec::new(),
        a22: Vec::new(),
    };
    for col in &columns {
        let Some((i, x3, z)) = pick_cell(centres_mm, col, x3_range, layer, surface, tiny) else {
            continue;
        };
        prof.x1_mm.push(centres_mm[i][0]);
        prof.x3_mm.push(x3);
        prof.z_mm.push(z);
        prof.cells.push(i);
        prof.a11.push(a[i][0]);
        prof.a22.push(a[i][3]);
    }
    Ok(prof)
}

/// The cells `ok` as columns of equal `(x1, x2)`, in order of their first cell, keyed
/// by `(x1, x2)` quantised at `tiny` (ASCII centres of one column differ by ~1e-7 mm
/// between layers).
fn columns_by_x1_x2(centres_mm: &[[f64; 3]], ok: &[usize], tiny: f64) -> Vec<Vec<usize>> {
    let q = |v: f64| (v / tiny).round() as i64;
    let mut col_of: std::collections::HashMap<(i64, i64), usize> = Default::default();
    let mut cols: Vec<Vec<usize>> = Vec::new();
    for &i in ok {
        let c = centres_mm[i];
        let k = *col_of.entry((q(c[0]), q(c[1]))).or_insert_with(|| {
            cols.push(Vec::new());
            cols.len() - 1
        });
        cols[k].push(i);
    }
    cols
}

/// The columns with `x1` in `x1_range_mm`, grouped by `x1` (within `10 tiny`) in
/// increasing `x1`: each group's first `x1` and its column indices.
fn group_by_x1(
    centres_mm: &[[f64; 3]],
    cols: &[Vec<usize>],
    x1_range_mm: (f64, f64),
    tiny: f64,
) -> Vec<(f64, Vec<usize>)> {
    let mut groups: Vec<(f64, Vec<usize>)> = Vec::new();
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
    groups
}

/// In each group the column nearest to `x2_mm`, kept only if it is within half the `x2`
/// spacing of its group (lone columns of an O-grid far off the line drop out; a lone
/// column is judged by the typical spacing of the others): `(x1, column)` per group.
fn nearest_in_x2(
    centres_mm: &[[f64; 3]],
    cols: &[Vec<usize>],
    groups: &[(f64, Vec<usize>)],
    x2_mm: f64,
    tiny: f64,
) -> Vec<(f64, usize)> {
    let x2_of = |k: usize| centres_mm[cols[k][0]][1];
    let mut choice: Vec<(usize, Option<f64>)> = Vec::new(); // (column, x2 spacing)
    for (_, members) in groups {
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
    choice
        .iter()
        .filter(|&&(k, s)| match s.or(typical) {
            Some(h) => (x2_of(k) - x2_mm).abs() <= 0.5 * h + tiny,
            None => true,
        })
        .map(|&(k, _)| (centres_mm[cols[k][0]][0], k))
        .collect()
}

/// The cells of `row` as columns of equal `x1` (within `tiny`), in increasing `x1`, each
/// sorted by `x3`.
fn split_by_x1(centres_mm: &[[f64; 3]], mut row: Vec<usize>, tiny: f64) -> Vec<Vec<usize>> {
    row.sort_by(|&i, &j| {
        centres_mm[i][0]
            .total_cmp(&centres_mm[j][0])
            .then(centres_mm[i][2].total_cmp(&centres_mm[j][2]))
    });
    let mut columns: Vec<Vec<usize>> = Vec::new();
    for i in row {
        match columns.last_mut() {
            Some(col) if (centres_mm[col[0]][0] - centres_mm[i][0]).abs() <= tiny => col.push(i),
            _ => columns.push(vec![i]),
        }
    }
    for col in &mut columns {
        col.sort_by(|&i, &j| centres_mm[i][2].total_cmp(&centres_mm[j][2]));
    }
    columns
}

/// The plate's range of centre `x3`s: over the columns with the most common cell count
/// (the sprue's columns have more; on a tie the fewer cells).
fn plate_x3_range(centres_mm: &[[f64; 3]], columns: &[Vec<usize>]) -> (f64, f64) {
    let mut counts: Vec<(usize, usize)> = Vec::new();
    for col in columns {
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
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for col in columns.iter().filter(|c| c.len() == modal) {
        lo = lo.min(centres_mm[col[0]][2]);
        hi = hi.max(centres_mm[col[col.len() - 1]][2]);
    }
    (lo, hi)
}

/// The cell of `col` (sorted by `x3`) that `layer` takes among those within the plate's
/// `x3_range`, with its `x3` and `z`; `None` when no cell of the column is in the plate.
fn pick_cell(
    centres_mm: &[[f64; 3]],
    col: &[usize],
    (lo, hi): (f64, f64),
    layer: Layer,
    surface: Surface,
    tiny: f64,
) -> Option<(usize, f64, f64)> {
    let mid = 0.5 * (lo + hi);
    let inside: Vec<usize> = col
        .iter()
        .copied()
        .filter(|&i| centres_mm[i][2] >= lo - tiny && centres_mm[i][2] <= hi + tiny)
        .collect();
    if inside.is_empty() {
        return None;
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
    Some((inside[k], x3[k], (x3[k] - s).abs()))
}
