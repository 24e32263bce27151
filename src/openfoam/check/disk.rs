//! Cross-check of a disk run ([`crate::openfoam::scene::disk`]) against the steady orientation along the
//! streamlines ([`crate::numerics::hele_shaw::streamline`]).
//!
//! For every layer of cells (one height x3) the Rust ODE `u_r dA/dr = f(A, L)` is
//! integrated from the inlet plane `r_inner` with the exact Hele-Shaw `L` (the
//! *reference*) and, when the run wrote `grad(U)`, again with the discrete velocity
//! gradient the plugin used (`fvc::grad(U)` at the cell centres, transposed, linearly
//! interpolated in r between the centres: the *discrete-L reference*). Then per cell:
//!
//! * `|A_OF - A_ref|`: the whole discretisation error of the OpenFOAM result;
//! * `|A_ref,discrete - A_ref|`: the part the discrete velocity gradient causes (the ODE
//!   solved exactly, only L differs);
//! * `|A_OF - A_ref,discrete|`: the rest, the transport (advection scheme) error.
//!
//! All in the local frame at x2 = 0 (the cell centres of the wedge): x1 radial, x2 hoop,
//! x3 across; A is read as written (OpenFOAM's xx xy xz yy yz zz).

use std::path::{Path, PathBuf};

use nalgebra::Matrix3;

use crate::numerics::closure::ClosureKind;
use crate::numerics::hele_shaw::{interpolate_gradient, streamline, HeleShaw};
use crate::numerics::model::ModelSpec;
use crate::numerics::tensor::SymTensor;
use crate::openfoam::check::crosscheck::{fiber_object, CrosscheckError, FiberObject};
use crate::openfoam::format::field::{
    read_case_field, read_cell_centres, read_dict, times_after_zero,
};
use crate::openfoam::scene::disk::DISK_RECORD;

/// Layer classes by `|x3|/b`: core below this.
pub const CORE: f64 = 0.3;
/// Near-wall above this (shell in between).
pub const NEAR_WALL: f64 = 0.8;

/// The disk as recorded by `prepare disk`.
#[derive(Debug, Clone, PartialEq)]
pub struct DiskRecord {
    pub r_inner: f64,
    pub r_outer: f64,
    pub gap: f64,
    pub flow_rate: f64,
    pub wedge_deg: f64,
    pub cells_radial: usize,
    pub cells_gap: usize,
    pub div_scheme: String,
    pub max_strain_per_substep: f64,
    pub a_inlet: [f64; 6],
}

/// Whether `case` is a disk case.
pub fn is_disk_case(case: &Path) -> bool {
    case.join(DISK_RECORD).is_file()
}

fn case_err(path: &Path, msg: impl Into<String>) -> CrosscheckError {
    CrosscheckError::Case {
        path: path.to_path_buf(),
        msg: msg.into(),
    }
}

pub fn read_record(case: &Path) -> Result<DiskRecord, CrosscheckError> {
    let path = case.join(DISK_RECORD);
    let d = read_dict(&path)?.body;
    let num = |k: &str| {
        d.get_f64(k)
            .ok_or_else(|| case_err(&path, format!("no numeric '{k}' entry")))
    };
    let a: Vec<f64> = crate::openfoam::plugin::numbers(&d, "aInlet")
        .ok_or_else(|| case_err(&path, "no 'aInlet' entry"))?;
    let a_inlet = <[f64; 6]>::try_from(a.as_slice()).map_err(|_| {
        case_err(
            &path,
            format!("'aInlet' has {} numbers, 6 expected", a.len()),
        )
    })?;
    Ok(DiskRecord {
        r_inner: num("rInner")?,
        r_outer: num("rOuter")?,
        gap: num("gap")?,
        flow_rate: num("flowRate")?,
        wedge_deg: num("wedgeAngle")?,
        cells_radial: num("cellsRadial")? as usize,
        cells_gap: num("cellsGap")? as usize,
        div_scheme: d
            .get_word("divScheme")
            .map(str::to_string)
            .unwrap_or_default(),
        max_strain_per_substep: d.get_f64("maxStrainPerSubstep").unwrap_or(0.0),
        a_inlet,
    })
}

/// One cell's comparison.
#[derive(Debug, Clone, PartialEq)]
pub struct CellCheck {
    pub cell: usize,
    /// Cell centre x1 (= r) and x3.
    pub r: f64,
    pub x3: f64,
    pub openfoam: SymTensor,
    pub reference: SymTensor,
    /// The reference with the discrete L (if grad(U) was written).
    pub discrete: Option<SymTensor>,
}

impl CellCheck {
    /// `x3/b`.
    pub fn zeta(&self, b: f64) -> f64 {
        self.x3 / b
    }
    pub fn error(&self) -> f64 {
        self.openfoam.max_abs_diff(&self.reference)
    }
    pub fn gradient_error(&self) -> Option<f64> {
        self.discrete.map(|d| d.max_abs_diff(&self.reference))
    }
    pub fn transport_error(&self) -> Option<f64> {
        self.discrete.map(|d| self.openfoam.max_abs_diff(&d))
    }
}

/// Layer class of `|x3|/b`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Layer {
    Core,
    Shell,
    NearWall,
}

impl Layer {
    pub fn of(zeta: f64) -> Layer {
        let z = zeta.abs();
        if z < CORE {
            Layer::Core
        } else if z > NEAR_WALL {
            Layer::NearWall
        } else {
            Layer::Shell
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            Layer::Core => "core |x3| < 0.3 b",
            Layer::Shell => "shell",
            Layer::NearWall => "near-wall |x3| > 0.8 b",
        }
    }
    pub const ALL: [Layer; 3] = [Layer::Core, Layer::Shell, Layer::NearWall];
}

/// The comparison of a disk run.
#[derive(Debug, Clone)]
pub struct DiskCheck {
    pub case: PathBuf,
    pub record: DiskRecord,
    pub object: FiberObject,
    pub spec: ModelSpec,
    /// Time of the compared (last) write and of the one before it.
    pub time: String,
    pub previous_time: Option<String>,
    /// `max |A(last) - A(previous write)|` over the cells: how steady the run is.
    pub steady_change: Option<f64>,
    /// Cells in layer order (bottom to top), radially increasing within a layer.
    pub cells: Vec<CellCheck>,
    /// Right-hand-side evaluations of all streamline integrations.
    pub rhs_evaluations: u64,
}

impl DiskCheck {
    pub fn half_gap(&self) -> f64 {
        0.5 * self.record.gap
    }

    /// max over cells of `metric` (NaN-propagating), restricted to `layer` if given.
    pub fn max_of(&self, layer: Option<Layer>, metric: impl Fn(&CellCheck) -> Option<f64>) -> f64 {
        let b = self.half_gap();
        let mut m: f64 = 0.0;
        for c in &self.cells {
            if layer.is_some_and(|l| Layer::of(c.zeta(b)) != l) {
                continue;
            }
            if let Some(e) = metric(c) {
                if e.is_nan() || m.is_nan() {
                    m = f64::NAN;
                } else {
                    m = m.max(e);
                }
            }
        }
        m
    }

    pub fn max_error(&self) -> f64 {
        self.max_of(None, |c| Some(c.error()))
    }

    /// Root-mean-square over cells of the per-cell max component error.
    pub fn rms_error(&self) -> f64 {
        let n = self.cells.len().max(1) as f64;
        (self.cells.iter().map(|c| c.error().powi(2)).sum::<f64>() / n).sqrt()
    }

    /// The largest error at each radial column (over all heights): (r, error).
    pub fn error_against_r(&self, metric: impl Fn(&CellCheck) -> Option<f64>) -> Vec<(f64, f64)> {
        let n = self.record.cells_radial;
        let mut out: Vec<(f64, f64)> = Vec::with_capacity(n);
        for (j, c) in self.cells.iter().enumerate() {
            let i = j % n;
            if out.len() <= i {
                out.push((c.r, 0.0));
            }
            if let Some(e) = metric(c) {
                out[i].1 = out[i].1.max(e);
            }
        }
        out
    }

    pub fn has_discrete(&self) -> bool {
        self.cells.iter().all(|c| c.discrete.is_some()) && !self.cells.is_empty()
    }
}

/// Runs the comparison on the last write of `case`.
pub fn check_disk(case: &Path, object: Option<&str>) -> Result<DiskCheck, CrosscheckError> {
    let record = read_record(case)?;
    let fo = fiber_object(case, object)?;
    let spec = fo.model_spec(&case.join("system").join("controlDict"))?;
    let c_path = case.join("0").join("C");
    let centres = read_centres(&c_path, &record)?;
    let writes = LastWrites::read(case, &fo.field, centres.len())?;
    let reference = Reference {
        flow: HeleShaw {
            flow_rate: record.flow_rate,
            half_gap: 0.5 * record.gap,
        },
        spec: &spec,
        r_inner: record.r_inner,
        a_inlet: SymTensor(record.a_inlet),
    };
    let mut cells = Vec::with_capacity(centres.len());
    let mut rhs = 0u64;
    for k in 0..record.cells_gap {
        let layer = LayerCells::of(&centres, &record, k, &c_path)?;
        rhs += reference.compare(&layer, &writes, &mut cells)?;
    }
    Ok(DiskCheck {
        case: case.to_path_buf(),
        record,
        object: fo,
        spec,
        time: writes.time,
        previous_time: writes.previous_time,
        steady_change: writes.steady_change,
        cells,
        rhs_evaluations: rhs,
    })
}

/// The cell centres (`0/C`), as many as the record's `cells_radial x cells_gap`.
fn read_centres(c_path: &Path, record: &DiskRecord) -> Result<Vec<[f64; 3]>, CrosscheckError> {
    let centres = read_cell_centres(c_path)?;
    let n = centres.len();
    if n != record.cells_radial * record.cells_gap {
        return Err(case_err(
            c_path,
            format!(
                "{n} cell centres, {} x {} cells recorded",
                record.cells_radial, record.cells_gap
            ),
        ));
    }
    Ok(centres)
}

/// What the run wrote at its last time: the orientation, how much it still changed
/// since the write before, and the velocity gradient when `grad(U)` was written.
struct LastWrites {
    time: String,
    previous_time: Option<String>,
    /// `A` per cell (OpenFOAM's xx xy xz yy yz zz).
    a_of: Vec<[f64; 6]>,
    /// `max |A(last) - A(previous write)|` over the cells.
    steady_change: Option<f64>,
    /// `fvc::grad(U)` per cell (row i: du_j/dx_i).
    grad: Option<Vec<[f64; 9]>>,
}

impl LastWrites {
    fn read(case: &Path, field: &str, n: usize) -> Result<LastWrites, CrosscheckError> {
        let times = times_after_zero(case)?;
        let (_, time) = times
            .last()
            .cloned()
            .ok_or_else(|| case_err(case, "no time directory after 0: run the case first"))?;
        let a_of = read_case_field(case, &time, field)?.rows::<6>(Some(n))?;
        let previous_time = times.len().checked_sub(2).map(|k| times[k].1.clone());
        let steady_change = match &previous_time {
            Some(t) => {
                let prev = read_case_field(case, t, field)?.rows::<6>(Some(n))?;
                Some(
                    a_of.iter()
                        .zip(&prev)
                        .map(|(a, p)| SymTensor(*a).max_abs_diff(&SymTensor(*p)))
                        .fold(0.0, f64::max),
                )
            }
            None => None,
        };
        let grad = if case.join(&time).join("grad(U)").is_file() {
            Some(read_case_field(case, &time, "grad(U)")?.rows::<9>(Some(n))?)
        } else {
            None
        };
        Ok(LastWrites {
            time,
            previous_time,
            a_of,
            steady_change,
            grad,
        })
    }
}

/// One layer of cells (one height x3) in blockMesh's disk order.
struct LayerCells {
    /// Cell indices, radially increasing.
    idx: Vec<usize>,
    x3: f64,
    /// Their radii (x1).
    r: Vec<f64>,
}

impl LayerCells {
    /// Layer `k` of the disk's cells: `cells_radial` consecutive cells at one height, on
    /// x2 = 0, radially increasing; anything else is not the mesh `prepare disk` wrote.
    fn of(
        centres: &[[f64; 3]],
        record: &DiskRecord,
        k: usize,
        c_path: &Path,
    ) -> Result<LayerCells, CrosscheckError> {
        let nr = record.cells_radial;
        let idx: Vec<usize> = (0..nr).map(|i| i + nr * k).collect();
        let x3 = centres[idx[0]][2];
        let r: Vec<f64> = idx.iter().map(|&c| centres[c][0]).collect();
        for (j, &c) in idx.iter().enumerate() {
            let p = centres[c];
            if (p[2] - x3).abs() > 1e-9 * record.gap
                || p[1].abs() > 1e-9 * record.r_outer
                || (j > 0 && p[0] <= r[j - 1])
            {
                return Err(case_err(
                    c_path,
                    format!(
                        "cell {c} at {p:?}: not in blockMesh's disk order (layer {k}, radial {j})"
                    ),
                ));
            }
        }
        Ok(LayerCells { idx, x3, r })
    }
}

/// The streamline reference: the Hele-Shaw flow, the model (IBOF5 closure) and the inlet
/// orientation at `r_inner`.
struct Reference<'a> {
    flow: HeleShaw,
    spec: &'a ModelSpec,
    r_inner: f64,
    a_inlet: SymTensor,
}

impl Reference<'_> {
    /// Integrates the layer's streamline with the exact L and, when `grad(U)` was
    /// written, with the discrete one; appends the layer's cells to `cells`. Returns the
    /// right-hand-side evaluations.
    fn compare(
        &self,
        layer: &LayerCells,
        writes: &LastWrites,
        cells: &mut Vec<CellCheck>,
    ) -> Result<u64, CrosscheckError> {
        let (idx, x3, r) = (&layer.idx, layer.x3, &layer.r);
        let along = |grad: &dyn Fn(f64) -> Matrix3<f64>| {
            streamline(
                &self.flow,
                self.spec,
                ClosureKind::Ibof5,
                x3,
                self.r_inner,
                self.a_inlet,
                r,
                grad,
            )
        };
        let exact = along(&|rr| self.flow.gradient(rr, x3))?;
        let mut rhs = exact.report.rhs_evaluations;
        let discrete = match &writes.grad {
            Some(g) => {
                // fvc::grad(U) is du_j/dx_i (row i): L = its transpose.
                let ls: Vec<Matrix3<f64>> = idx
                    .iter()
                    .map(|&c| Matrix3::from_row_slice(&g[c]).transpose())
                    .collect();
                let sl = along(&|rr| interpolate_gradient(r, &ls, rr))?;
                rhs += sl.report.rhs_evaluations;
                Some(sl.a)
            }
            None => None,
        };
        for (j, &c) in idx.iter().enumerate() {
            cells.push(CellCheck {
                cell: c,
                r: r[j],
                x3,
                openfoam: SymTensor(writes.a_of[c]),
                reference: exact.a[j],
                discrete: discrete.as_ref().map(|d| d[j]),
            });
        }
        Ok(rhs)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layers() {
        assert_eq!(Layer::of(0.0), Layer::Core);
        assert_eq!(Layer::of(-0.29), Layer::Core);
        assert_eq!(Layer::of(0.5), Layer::Shell);
        assert_eq!(Layer::of(-0.95), Layer::NearWall);
    }
}
