//! Cross-check of an OpenFOAM run against foamfit's own integration of the same model.
//!
//! [`crosscheck`] reads everything from the case itself:
//!
//! * the model from `system/controlDict`'s `fiberOrientation` function object (model,
//!   `aspectRatio` or `xi`, `CI`, `kappa`, `b`, `projection`), and `deltaT`;
//! * the velocity gradient `L` by a least-squares fit of the initial `0/U` against the cell
//!   centres `0/C` (written by `foamfit run` with `postProcess -func writeCellCentres`);
//! * the initial orientation from `0/A` and `A` at every time directory (serial, or
//!   reconstructed from `processor*` on the fly), ASCII or binary, compressed or not.
//!
//! It takes the cell nearest the centre of the cell-centre bounding box, records the spread
//! of `A` over all cells, and integrates the same model in Rust with explicit Euler at the
//! case's `deltaT` (with projection exactly when the function object projects: the same
//! clipping rule and eigen-decomposition), plus a Dormand-Prince reference
//! (`rtol` 1e-10) for the time discretisation error.
//!
//! The copy `foamfitParams.toml` written by `foamfit prepare` is compared with the
//! controlDict values; a difference is reported, the controlDict values are integrated.

use std::path::{Path, PathBuf};

use nalgebra::{Matrix3, Matrix4, Vector4};

use crate::numerics::closure::ClosureKind;
use crate::numerics::integrate::{IntegratorOptions, Scheme, Trajectory};
use crate::numerics::kinematics::VelocityGradient;
use crate::numerics::model::ModelSpec;
use crate::numerics::params::Params;
use crate::numerics::simulation::{OrientationProblem, ProblemError};
use crate::numerics::tensor::SymTensor;
use crate::openfoam::format::error::FoamError;
use crate::openfoam::format::field::{
    mesh_n_cells, processor_dirs, read_case_field, read_cell_centres, read_dict, read_vector_field,
    result_times, time_dirs, times_after_zero,
};
use crate::openfoam::plugin::switch;

/// Relative tolerance of the Dormand-Prince reference.
pub const REFERENCE_RTOL: f64 = 1e-10;

pub use crate::openfoam::plugin::{read_fiber_objects, FiberObject};

#[derive(Debug, thiserror::Error)]
pub enum CrosscheckError {
    #[error(transparent)]
    Foam(#[from] FoamError),
    #[error("{}: {msg}", .path.display())]
    Case { path: PathBuf, msg: String },
    #[error("foamfit's integration: {0}")]
    Rust(#[from] ProblemError),
}

fn case_err(path: &Path, msg: impl Into<String>) -> CrosscheckError {
    CrosscheckError::Case {
        path: path.to_path_buf(),
        msg: msg.into(),
    }
}

impl FiberObject {
    /// The model as foamfit's [`ModelSpec`], as the plugin reads it
    /// ([`crate::openfoam::plugin::FiberOrientation::from_dict`]).
    pub fn model_spec(&self, control: &Path) -> Result<ModelSpec, CrosscheckError> {
        match &self.config {
            Ok(c) => Ok(c.model),
            Err(e) => Err(case_err(control, format!("functions/{}: {e}", self.name))),
        }
    }
}

/// How the case's parameters compare with `foamfitParams.toml`.
#[derive(Debug, Clone, PartialEq)]
pub enum ParamsCheck {
    /// No copy in the case.
    Missing,
    /// The copy could not be read or resolved.
    Unreadable(String),
    /// Same model and parameters (to 1e-12 relative).
    Matches,
    /// What differs.
    Differs(Vec<String>),
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * a.abs().max(b.abs()).max(1e-300)
}

fn compare_params(case: &Path, spec: &ModelSpec) -> ParamsCheck {
    let path = case.join(crate::openfoam::scene::common::PARAMS_COPY);
    if !path.is_file() {
        return ParamsCheck::Missing;
    }
    let p = match Params::load(&path) {
        Ok(p) => p,
        Err(e) => return ParamsCheck::Unreadable(e.to_string()),
    };
    let f = match p.model_spec() {
        Ok(s) => s,
        Err(e) => return ParamsCheck::Unreadable(e.to_string()),
    };
    let mut d = Vec::new();
    if f.kind != spec.kind {
        d.push(format!(
            "model {} (file) vs {} (controlDict)",
            f.kind, spec.kind
        ));
    }
    if !close(f.aspect_ratio, spec.aspect_ratio) {
        d.push(format!(
            "effective aspect ratio {} vs {}",
            f.aspect_ratio, spec.aspect_ratio
        ));
    }
    if spec.kind.uses_ci() && !close(f.ci, spec.ci) {
        d.push(format!("C_I {} vs {}", f.ci, spec.ci));
    }
    if spec.kind.uses_kappa() && !close(f.kappa, spec.kappa) {
        d.push(format!("kappa {} vs {}", f.kappa, spec.kappa));
    }
    if spec.kind.uses_b() && !f.b.iter().zip(&spec.b).all(|(a, b)| close(*a, *b)) {
        d.push(format!("b {:?} vs {:?}", f.b, spec.b));
    }
    if p.closure.name != ClosureKind::Ibof5 {
        d.push(format!(
            "closure {} (file) vs ibof5 (the plugin's only closure)",
            p.closure.name.name()
        ));
    }
    if d.is_empty() {
        ParamsCheck::Matches
    } else {
        ParamsCheck::Differs(d)
    }
}

/// `U = U0 + L (x - x0)` fitted by least squares: `L` and the largest residual.
pub fn fit_velocity_gradient(centres: &[[f64; 3]], u: &[[f64; 3]]) -> Option<(Matrix3<f64>, f64)> {
    if centres.len() != u.len() || centres.is_empty() {
        return None;
    }
    let n = centres.len() as f64;
    let mean: [f64; 3] = std::array::from_fn(|d| centres.iter().map(|c| c[d]).sum::<f64>() / n);
    // Normal equations for [U0, L_i1, L_i2, L_i3] per component, in centred coordinates.
    let mut m = Matrix4::<f64>::zeros();
    let mut rhs = [Vector4::<f64>::zeros(); 3];
    for (c, v) in centres.iter().zip(u) {
        let x = Vector4::new(1.0, c[0] - mean[0], c[1] - mean[1], c[2] - mean[2]);
        m += x * x.transpose();
        for i in 0..3 {
            rhs[i] += x * v[i];
        }
    }
    let pinv = m.pseudo_inverse(1e-12 * m.norm()).ok()?;
    let mut l = Matrix3::zeros();
    let mut u0 = [0.0; 3];
    for i in 0..3 {
        let s = pinv * rhs[i];
        u0[i] = s[0];
        for j in 0..3 {
            l[(i, j)] = s[j + 1];
        }
    }
    let mut resid: f64 = 0.0;
    for (c, v) in centres.iter().zip(u) {
        for i in 0..3 {
            let mut f = u0[i];
            for j in 0..3 {
                f += l[(i, j)] * (c[j] - mean[j]);
            }
            resid = resid.max((f - v[i]).abs());
        }
    }
    Some((l, resid))
}

/// The comparison.
#[derive(Debug, Clone)]
pub struct Crosscheck {
    pub case: PathBuf,
    pub object: FiberObject,
    pub spec: ModelSpec,
    pub dt: f64,
    /// From `0/U`.
    pub flow: VelocityGradient,
    /// Largest deviation of `0/U` from the fitted linear field, m/s.
    pub flow_residual: f64,
    /// `max |L(last time) - L(0)|`, when `U` was written at the last time.
    pub flow_change: Option<f64>,
    pub a0: SymTensor,
    pub n_cells: usize,
    pub centre_cell: usize,
    pub centre: [f64; 3],
    /// Times of the time directories (0 first) and their step numbers.
    pub times: Vec<f64>,
    pub steps: Vec<u64>,
    /// `A` in the centre cell.
    pub openfoam: Vec<SymTensor>,
    /// Component-wise min and max of `A` over all cells.
    pub cell_min: Vec<SymTensor>,
    pub cell_max: Vec<SymTensor>,
    /// `max |A_cell - A_centre|` per component, over cells and times.
    pub spread: [f64; 6],
    /// Explicit Euler at `dt` on the step times.
    pub rust: Trajectory,
    /// Dormand-Prince at `rtol` [`REFERENCE_RTOL`] on the same times.
    pub reference: Trajectory,
    pub params: ParamsCheck,
    /// Whether the field was read from `processor*` directories (not reconstructed).
    pub decomposed: bool,
}

/// Per component (A11, A12, A13, A22, A23, A33): the largest difference and its time.
pub type ComponentMax = [(f64, f64); 6];

/// Component-wise `max_t |a(t) - b(t)|` and the time of the maximum.
pub fn max_diff(times: &[f64], a: &[SymTensor], b: &[SymTensor]) -> ComponentMax {
    let mut out = [(0.0, 0.0); 6];
    for ((t, x), y) in times.iter().zip(a).zip(b) {
        for k in 0..6 {
            let d = (x.0[k] - y.0[k]).abs();
            if d > out[k].0 || d.is_nan() {
                out[k] = (d, *t);
            }
        }
    }
    out
}

impl Crosscheck {
    /// OpenFOAM (centre cell) against foamfit's Euler, per component.
    pub fn diff(&self) -> ComponentMax {
        max_diff(&self.times, &self.openfoam, &self.rust.states)
    }

    /// The largest component of [`Crosscheck::diff`] (NaN if any is NaN).
    pub fn max_abs_diff(&self) -> f64 {
        largest(&self.diff())
    }

    /// What the check holds OpenFOAM to: foamfit's Euler at the same `deltaT` (the
    /// plugin's own scheme), or with `maxStrainPerSubstep` the Dormand-Prince reference
    /// (the plugin's RK4 sub-steps are not Euler's). Returns the largest component and
    /// the reference's name.
    pub fn checked_diff(&self) -> (f64, &'static str) {
        if self.object.substeps() {
            (largest(&self.reference_diff().0), "dopri5 reference")
        } else {
            (self.max_abs_diff(), "foamfit Euler at deltaT")
        }
    }

    /// OpenFOAM and foamfit's Euler against the Dormand-Prince reference.
    pub fn reference_diff(&self) -> (ComponentMax, ComponentMax) {
        (
            max_diff(&self.times, &self.openfoam, &self.reference.states),
            max_diff(&self.times, &self.rust.states, &self.reference.states),
        )
    }
}

/// The largest of the component maxima (NaN if any is NaN).
pub fn largest(d: &ComponentMax) -> f64 {
    d.iter().map(|d| d.0).fold(0.0, |m: f64, d| {
        if d.is_nan() || m.is_nan() {
            f64::NAN
        } else {
            m.max(d)
        }
    })
}

fn dir_name(p: &Path) -> String {
    p.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// The `fiberOrientation` function object of `case` named `object`, else the first one
/// in its controlDict (the cuboid's and the disk's cross-checks pick theirs alike).
pub(crate) fn fiber_object(
    case: &Path,
    object: Option<&str>,
) -> Result<FiberObject, CrosscheckError> {
    let control = case.join("system").join("controlDict");
    let objects = read_fiber_objects(case)?;
    let fo = match object {
        Some(n) => objects.iter().find(|o| o.name == n).ok_or_else(|| {
            case_err(
                &control,
                format!("no fiberOrientation function object '{n}'"),
            )
        })?,
        None => objects.first().ok_or_else(|| {
            case_err(&control, "no fiberOrientation function object in functions")
        })?,
    };
    Ok(fo.clone())
}

/// controlDict's `deltaT`; an error unless it is positive and fixed.
fn fixed_time_step(control: &Path) -> Result<f64, CrosscheckError> {
    let cd = read_dict(control)?;
    let dt = cd
        .body
        .get_f64("deltaT")
        .filter(|d| d.is_finite() && *d > 0.0)
        .ok_or_else(|| case_err(control, "no positive 'deltaT'"))?;
    if switch(&cd.body, "adjustTimeStep") == Some(true) {
        return Err(case_err(
            control,
            "adjustTimeStep is on: the cross-check needs a fixed deltaT",
        ));
    }
    Ok(dt)
}

/// The cell centres `0/C` (one per cell of the mesh).
fn cell_centres(case: &Path) -> Result<Vec<[f64; 3]>, CrosscheckError> {
    let c_path = case.join("0").join("C");
    if !(c_path.is_file() || case.join("0").join("C.gz").is_file()) {
        return Err(case_err(
            case,
            "no cell centres 0/C: run the case with `foamfit run` (or `postProcess -func writeCellCentres -time 0`)",
        ));
    }
    let centres = read_cell_centres(&c_path)?;
    let n_cells = mesh_n_cells(case)?;
    if centres.len() != n_cells {
        return Err(case_err(
            &c_path,
            format!(
                "{} cell centres for a mesh of {n_cells} cells",
                centres.len()
            ),
        ));
    }
    Ok(centres)
}

/// The cell nearest the centre of the cells' bounding box (ties, with an even number of
/// cells along an axis, go to the lowest index).
fn centre_cell(centres: &[[f64; 3]]) -> usize {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for c in centres {
        for d in 0..3 {
            lo[d] = lo[d].min(c[d]);
            hi[d] = hi[d].max(c[d]);
        }
    }
    let mid: [f64; 3] = std::array::from_fn(|d| 0.5 * (lo[d] + hi[d]));
    let dist2 = |c: &[f64; 3]| (0..3).map(|d| (c[d] - mid[d]).powi(2)).sum::<f64>();
    let mut best = 0;
    for (i, c) in centres.iter().enumerate() {
        if dist2(c) < dist2(&centres[best]) * (1.0 - 1e-9) {
            best = i;
        }
    }
    best
}

/// The case's time directories (time, name): serial, else those of processor0 (read
/// reconstructed); whether they are decomposed. An error without 0 or without results.
fn times_with_initial(case: &Path) -> Result<(Vec<(f64, String)>, bool), CrosscheckError> {
    let mut dirs: Vec<(f64, String)> = time_dirs(case)?
        .into_iter()
        .map(|(t, p)| (t, dir_name(&p)))
        .collect();
    let mut decomposed = false;
    if dirs.iter().all(|(t, _)| *t <= 0.0) {
        if let Some(p0) = processor_dirs(case)?.first() {
            let pd = times_after_zero(p0)?;
            if !pd.is_empty() {
                decomposed = true;
                dirs.extend(pd);
            }
        }
    }
    if !dirs.iter().any(|(t, _)| *t == 0.0) {
        return Err(case_err(case, "no time directory 0"));
    }
    if dirs.len() < 2 {
        return Err(case_err(
            case,
            format!(
                "no results: only the initial time directory (run the case first: foamfit run {})",
                case.display()
            ),
        ));
    }
    Ok((dirs, decomposed))
}

/// OpenFOAM's orientation at every written time: at the centre cell, and the cellwise
/// minimum, maximum and largest deviation from the centre cell.
#[derive(Default)]
struct History {
    times: Vec<f64>,
    steps: Vec<u64>,
    centre: Vec<SymTensor>,
    cell_min: Vec<SymTensor>,
    cell_max: Vec<SymTensor>,
    spread: [f64; 6],
}

/// Reads `field` at every time of `dirs` (each a whole number of steps of `dt`).
fn read_history(
    case: &Path,
    dirs: &[(f64, String)],
    dt: f64,
    field: &str,
    n_cells: usize,
    centre: usize,
) -> Result<History, CrosscheckError> {
    let mut h = History::default();
    for (t, name) in dirs {
        let n = (t / dt).round();
        if (t - n * dt).abs() > 1e-3 * dt {
            return Err(case_err(
                &case.join(name),
                format!("time {t} is not a whole number of steps of deltaT = {dt}"),
            ));
        }
        let values = read_case_field(case, name, field)?;
        let rows = values.rows::<6>(Some(n_cells))?;
        if rows.len() != n_cells {
            return Err(case_err(
                &values.source,
                format!("{} values for {n_cells} cells", rows.len()),
            ));
        }
        let c = SymTensor(rows[centre]);
        let mut mn = [f64::INFINITY; 6];
        let mut mx = [f64::NEG_INFINITY; 6];
        for r in &rows {
            for k in 0..6 {
                mn[k] = mn[k].min(r[k]);
                mx[k] = mx[k].max(r[k]);
                let d = (r[k] - c.0[k]).abs();
                if d > h.spread[k] || d.is_nan() {
                    h.spread[k] = d;
                }
            }
        }
        h.times.push(*t);
        h.steps.push(n as u64);
        h.centre.push(c);
        h.cell_min.push(SymTensor(mn));
        h.cell_max.push(SymTensor(mx));
    }
    Ok(h)
}

/// foamfit's explicit Euler as the plugin steps (projection as the function object's; no
/// physical-set checks without it, as the plugin has none) and the dopri5 reference, on
/// the step grid n dt (as fixed_step marches).
fn rust_solutions(
    problem: &OrientationProblem,
    steps: &[u64],
    dt: f64,
    projection: bool,
) -> Result<(Trajectory, Trajectory), CrosscheckError> {
    let grid: Vec<f64> = steps.iter().map(|&n| n as f64 * dt).collect();
    let defaults = IntegratorOptions::default();
    let unchecked = |tol: f64| if projection { tol } else { f64::INFINITY };
    let euler = IntegratorOptions {
        scheme: Scheme::Euler,
        dt,
        project: projection,
        eigen_tol: unchecked(defaults.eigen_tol),
        trace_tol: unchecked(defaults.trace_tol),
        ..defaults
    };
    let rust = problem.solve(&grid, &euler)?;
    let reference = problem.solve(
        &grid,
        &IntegratorOptions {
            scheme: Scheme::Dopri5,
            rtol: REFERENCE_RTOL,
            atol: REFERENCE_RTOL * 1e-2,
            project: true,
            ..defaults
        },
    )?;
    Ok((rust, reference))
}

/// Runs the cross-check on `case`. `object` picks a function object by name (default: the
/// first `fiberOrientation` in controlDict).
pub fn crosscheck(case: &Path, object: Option<&str>) -> Result<Crosscheck, CrosscheckError> {
    let control = case.join("system").join("controlDict");
    let fo = fiber_object(case, object)?;
    let spec = fo.model_spec(&control)?;
    let dt = fixed_time_step(&control)?;

    // Geometry and flow.
    let centres = cell_centres(case)?;
    let n_cells = centres.len();
    let centre = centre_cell(&centres);
    let u0 = read_vector_field(&case.join("0").join("U"))?;
    let u0 = if u0.len() == 1 && n_cells > 1 {
        vec![u0[0]; n_cells]
    } else {
        u0
    };
    let (l, flow_residual) = fit_velocity_gradient(&centres, &u0)
        .ok_or_else(|| case_err(&case.join("0/U"), "cannot fit a velocity gradient to 0/U"))?;
    let flow = VelocityGradient::new(l);

    let (dirs, decomposed) = times_with_initial(case)?;
    let history = read_history(case, &dirs, dt, &fo.field, n_cells, centre)?;
    let flow_change = dirs
        .last()
        .filter(|_| !decomposed)
        .and_then(|(_, name)| read_vector_field(&case.join(name).join("U")).ok())
        .filter(|u| u.len() == n_cells)
        .and_then(|u| fit_velocity_gradient(&centres, &u))
        .map(|(l1, _)| (l1 - l).abs().max());

    let a0 = history.centre[0];
    let problem = OrientationProblem::new(spec, ClosureKind::Ibof5, flow, a0)?;
    let (rust, reference) = rust_solutions(&problem, &history.steps, dt, fo.projection)?;
    let params = compare_params(case, &spec);
    Ok(Crosscheck {
        case: case.to_path_buf(),
        object: fo,
        spec,
        dt,
        flow,
        flow_residual,
        flow_change,
        a0,
        n_cells,
        centre_cell: centre,
        centre: centres[centre],
        times: history.times,
        steps: history.steps,
        openfoam: history.centre,
        cell_min: history.cell_min,
        cell_max: history.cell_max,
        spread: history.spread,
        rust,
        reference,
        params,
        decomposed,
    })
}

/// The difference between the same field in two runs of a case (e.g. parallel and serial).
#[derive(Debug, Clone, PartialEq)]
pub struct CaseDiff {
    pub field: String,
    /// Time directories (after 0) present in both, as named in the first case.
    pub times: Vec<String>,
    /// Time directories of the first case missing in the second.
    pub missing: Vec<String>,
    /// Per component, over all cells and common times: the largest difference and the time.
    pub max: Vec<(f64, f64)>,
}

impl CaseDiff {
    pub fn max_abs(&self) -> f64 {
        self.max.iter().map(|d| d.0).fold(0.0, |m: f64, d| {
            if d.is_nan() || m.is_nan() {
                f64::NAN
            } else {
                m.max(d)
            }
        })
    }
}

/// Compares `field` of `a` and `b` cell by cell at every time directory of `a` (after 0)
/// that `b` has too (serial or reconstructed from `processor*`).
pub fn compare_cases(a: &Path, b: &Path, field: &str) -> Result<CaseDiff, CrosscheckError> {
    let da = result_times(a)?;
    let db = result_times(b)?;
    if da.is_empty() {
        return Err(case_err(a, "no time directories after 0"));
    }
    let mut times = Vec::new();
    let mut missing = Vec::new();
    let mut max: Vec<(f64, f64)> = Vec::new();
    for (t, name) in &da {
        let Some((_, other)) = db
            .iter()
            .find(|(u, _)| (u - t).abs() <= 1e-9 * t.abs().max(1.0))
        else {
            missing.push(name.clone());
            continue;
        };
        let fa = read_case_field(a, name, field)?;
        let fb = read_case_field(b, other, field)?;
        let nc = fa.class.kind.n_components();
        if fb.class.kind != fa.class.kind {
            return Err(case_err(
                &fb.source,
                format!("{} here, {} in {}", fb.class, fa.class, fa.source.display()),
            ));
        }
        let n = fa
            .n_cells()
            .or(fb.n_cells())
            .map(Ok)
            .unwrap_or_else(|| mesh_n_cells(a))?;
        let va = fa.expand(n)?;
        let vb = fb.expand(n)?;
        if va.len() != vb.len() {
            return Err(case_err(
                &fb.source,
                format!(
                    "{} values here, {} in {}",
                    vb.len(),
                    va.len(),
                    fa.source.display()
                ),
            ));
        }
        if max.is_empty() {
            max = vec![(0.0, 0.0); nc];
        }
        for (i, (x, y)) in va.iter().zip(&vb).enumerate() {
            let d = (x - y).abs();
            let k = i % nc;
            if d > max[k].0 || d.is_nan() {
                max[k] = (d, *t);
            }
        }
        times.push(name.clone());
    }
    if times.is_empty() {
        return Err(case_err(
            b,
            format!("no time directory in common with {}", a.display()),
        ));
    }
    Ok(CaseDiff {
        field: field.to_string(),
        times,
        missing,
        max,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fits_a_linear_field() {
        let mut c = Vec::new();
        let mut u = Vec::new();
        for i in 0..4 {
            for j in 0..3 {
                for k in 0..2 {
                    let x = [i as f64 * 0.1, j as f64 * 0.2, k as f64 * 0.3];
                    c.push(x);
                    u.push([1.0 + 0.5 * x[1], 2.0 * x[0] - 0.5 * x[0], 0.25 * x[2]]);
                }
            }
        }
        let (l, r) = fit_velocity_gradient(&c, &u).unwrap();
        assert!(r < 1e-12);
        assert!((l[(0, 1)] - 0.5).abs() < 1e-12);
        assert!((l[(1, 0)] - 1.5).abs() < 1e-12);
        assert!((l[(2, 2)] - 0.25).abs() < 1e-12);
        assert!(l[(0, 0)].abs() < 1e-12);
        // A mesh one cell thick along x3: that column of L is zero.
        let flat: Vec<[f64; 3]> = c.iter().map(|x| [x[0], x[1], 0.0]).collect();
        let (l, _) = fit_velocity_gradient(&flat, &u).unwrap();
        assert!(l[(2, 2)].abs() < 1e-9);
    }

    #[test]
    fn max_diff_finds_time() {
        let t = [0.0, 1.0, 2.0];
        let a = vec![SymTensor([0.0; 6]); 3];
        let mut b = a.clone();
        b[1].0[3] = -0.5;
        let d = max_diff(&t, &a, &b);
        assert_eq!(d[3], (0.5, 1.0));
        assert_eq!(d[0], (0.0, 0.0));
    }
}
