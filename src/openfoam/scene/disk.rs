//! The centre-gated disk case (Bay & Tucker 1992): the steady orientation in a frozen,
//! prescribed Hele-Shaw flow, for checking the plugin's transport (`u.grad(A)`, the
//! discrete `fvc::grad(U)`, inlet and near-wall cells) against the ODE along streamlines
//! ([`crate::numerics::hele_shaw`]).
//!
//! [`write_disk`] writes:
//!
//! * `system/blockMeshDict`: one block, a wedge of angle `wedge_deg` (default 5 degrees)
//!   symmetric about the x1 axis, one cell around, `cells_radial` from `r_inner` to
//!   `r_outer` along x1 and `cells_gap` across the gap `-b <= x3 <= b`. The vertices are at
//!   `(r, +-r tan(wedge/2), x3)`, so the inlet and outlet faces are the planes
//!   `x1 = r_inner`, `x1 = r_outer` and every cell centre lies at `x2 = 0`, where the
//!   local frame is x1 radial, x2 hoop, x3 across. Patches `inlet`, `outlet`, `front` and
//!   `back` (type `wedge`), `bottom` and `top` (walls);
//! * `0/U`: the Hele-Shaw velocity at the cell centres (the exact centroid of the
//!   trapezoidal prism, which is where OpenFOAM puts it), fixedValue with the exact face
//!   values at the inlet and outlet, no-slip walls;
//! * `0/phi`: the **exact face fluxes** `wedge [x3 - x3^3/(3 b^2)]` of each layer through the
//!   planar faces `x1 = const` (the flux of `u_r = c/rho` through the plane `x1 = X` between
//!   `x2 = -+X tan(wedge/2)` is `c * wedge`, independent of `X`), zero through the wedge and
//!   wall faces and between layers. Every cell is then exactly divergence free (the
//!   same number enters and leaves), so the transport is `u.grad(A)` without a continuity
//!   error; `fvc::flux(U)` of the cell-centre velocity would not be. The velocity
//!   gradient the plugin uses is still `fvc::grad(U)` of the cell-centre `U` (as in the
//!   plate), whose error [`crate::openfoam::check::disk`] measures separately;
//! * `0/A`: `a_inlet` everywhere initially and fixedValue at the inlet; `0/T`: a dummy
//!   scalar for `scalarTransportFoam` (zero, diffusivity zero);
//! * `system/controlDict`: `scalarTransportFoam`, which reads `U` and `phi` (phi from the
//!   file when present) and never changes them; the `fiberOrientation` function object
//!   marches `A` in pseudo-time to its steady state, and the stock `grad` function object
//!   writes `grad(U)` at the write times (for the discrete-gradient reference);
//! * the stock `runTimeControl` function object ends the run (and writes) when the
//!   initial residual of the A equation falls below `steady_residual`;
//! * `system/foamfitDisk`: the geometry and flow, read by `foamfit crosscheck`;
//! * `foamfitParams.toml`: a copy of the parameters file.

use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use crate::numerics::hele_shaw::HeleShaw;
use crate::numerics::model::ModelSpec;
use crate::openfoam::format::dict::{Dict, FoamFileWriter, Value};
use crate::openfoam::scene::case_dir::write_case_dir;
use crate::openfoam::scene::case_files::{
    self, annotated_fiber_orientation, aspect_ratio_rule, fiber_orientation_object, one_block_mesh,
    plugin_library, scalar_transport, Banner, CaseFiles, FiberOrientationNotes, RunControl,
};
use crate::openfoam::scene::common::{plugin_model, CaseError, ParamsSource, FUNCTION_OBJECT};

/// The application the disk runs.
pub const DISK_SOLVER: &str = "scalarTransportFoam";

/// The geometry record in the case (relative path).
pub const DISK_RECORD: &str = "system/foamfitDisk";

/// Default time step factor: `dt = DT_FACTOR / max |L|` over the cells (the explicit
/// source of the plugin was stable at 1 and blew up at 2 on the 40 x 10 disk, and the
/// steady state does not depend on dt without sub-stepping; see docs/disk.md).
pub const DT_FACTOR: f64 = 0.8;

/// The advection scheme of `div(phi,A)`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum DivScheme {
    Upwind,
    LinearUpwind,
    LimitedLinear,
    VanLeer,
    /// Any other `Gauss ...` scheme, written as is after `Gauss`.
    Other(String),
}

impl DivScheme {
    /// The `fvSchemes` entry after `Gauss`.
    pub fn entry(&self) -> String {
        match self {
            DivScheme::Upwind => "upwind".into(),
            DivScheme::LinearUpwind => "linearUpwind grad(A)".into(),
            DivScheme::LimitedLinear => "limitedLinear 1".into(),
            DivScheme::VanLeer => "vanLeer".into(),
            DivScheme::Other(s) => s.clone(),
        }
    }
}

impl std::str::FromStr for DivScheme {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let t = s.trim();
        match t.to_ascii_lowercase().as_str() {
            "upwind" => Ok(DivScheme::Upwind),
            "linearupwind" => Ok(DivScheme::LinearUpwind),
            "limitedlinear" => Ok(DivScheme::LimitedLinear),
            "vanleer" => Ok(DivScheme::VanLeer),
            _ if t.starts_with("bounded") => Err(format!(
                "'{t}': not a bounded scheme (the function object subtracts div(phi) A itself)"
            )),
            _ if !t.is_empty()
                && t.chars().all(|c| c.is_ascii_alphanumeric() || " ().,_-".contains(c)) =>
            {
                Ok(DivScheme::Other(t.to_string()))
            }
            _ => Err(format!(
                "unknown advection scheme '{s}' (upwind, linearUpwind, limitedLinear, vanLeer, or an OpenFOAM scheme as written after Gauss)"
            )),
        }
    }
}

/// The settings of a disk case.
#[derive(Debug, Clone, PartialEq)]
pub struct DiskSpec {
    pub cells_radial: usize,
    pub cells_gap: usize,
    /// Inlet radius, m.
    pub r_inner: f64,
    /// Outlet radius, m.
    pub r_outer: f64,
    /// Full gap `2 b`, m.
    pub gap: f64,
    /// Flow rate of the whole disk, m^3/s.
    pub flow_rate: f64,
    /// Wedge angle, degrees.
    pub wedge_deg: f64,
    /// A at the inlet (and initially everywhere).
    pub a_inlet: [f64; 6],
    pub div_scheme: DivScheme,
    /// The plugin's `maxStrainPerSubstep` (0: off).
    pub max_strain_per_substep: f64,
    /// Pseudo time step, s; `None`: [`DT_FACTOR`] / max |L|.
    pub dt: Option<f64>,
    /// Largest number of pseudo-time steps.
    pub max_steps: usize,
    /// Write every this many steps (and at convergence).
    pub write_every: usize,
    /// The run stops when the initial residual of the A equation is below this.
    pub steady_residual: f64,
    pub projection: bool,
    /// Absolute path of `libfoamfitFiber.so`.
    pub plugin_library: PathBuf,
}

impl DiskSpec {
    /// Bay & Tucker's disk (r 10..120 mm, gap 3 mm, Q = 1.34774e-4 m^3/s, A = I/3 at the
    /// inlet) at the given resolution.
    pub fn bay_tucker(cells_radial: usize, cells_gap: usize, plugin_library: PathBuf) -> Self {
        let third = 1.0 / 3.0;
        DiskSpec {
            cells_radial,
            cells_gap,
            r_inner: 0.01,
            r_outer: 0.12,
            gap: 3e-3,
            flow_rate: 1.34774e-4,
            wedge_deg: 5.0,
            a_inlet: [third, 0.0, 0.0, third, 0.0, third],
            div_scheme: DivScheme::Upwind,
            max_strain_per_substep: 0.0,
            dt: None,
            max_steps: 20_000,
            write_every: 100,
            steady_residual: 1e-10,
            projection: false,
            plugin_library,
        }
    }

    pub fn flow(&self) -> HeleShaw {
        HeleShaw {
            flow_rate: self.flow_rate,
            half_gap: 0.5 * self.gap,
        }
    }

    pub fn n_cells(&self) -> usize {
        self.cells_radial * self.cells_gap
    }

    /// Wedge angle in radians.
    pub fn wedge(&self) -> f64 {
        self.wedge_deg * PI / 180.0
    }

    /// Radii of the radial cell faces (planes x1 = r), uniform.
    pub fn radial_faces(&self) -> Vec<f64> {
        let n = self.cells_radial;
        (0..=n)
            .map(|i| self.r_inner + (self.r_outer - self.r_inner) * i as f64 / n as f64)
            .collect()
    }

    /// Heights of the layer faces, uniform from -b to b.
    pub fn gap_faces(&self) -> Vec<f64> {
        let n = self.cells_gap;
        let b = 0.5 * self.gap;
        (0..=n)
            .map(|k| -b + self.gap * k as f64 / n as f64)
            .collect()
    }

    /// x1 of the centroid of radial cell `i`: the prism between the planes x1 = X1, X2 of
    /// a wedge (a trapezoid in the x1-x2 plane whose width grows linearly with x1) has its
    /// centroid at 2/3 (X2^3 - X1^3)/(X2^2 - X1^2).
    pub fn centre_radius(&self, i: usize) -> f64 {
        let f = self.radial_faces();
        let (a, b) = (f[i], f[i + 1]);
        2.0 / 3.0 * (b * b * b - a * a * a) / (b * b - a * a)
    }

    /// Height of the centre of layer `k`.
    pub fn centre_height(&self, k: usize) -> f64 {
        let f = self.gap_faces();
        0.5 * (f[k] + f[k + 1])
    }

    /// Cell index in blockMesh's order (x1 fastest, then x3; one cell along x2).
    pub fn cell_index(&self, i: usize, k: usize) -> usize {
        i + self.cells_radial * k
    }

    /// The largest Frobenius norm of the exact L over the cell centres.
    pub fn max_gradient(&self) -> f64 {
        let flow = self.flow();
        let mut m: f64 = 0.0;
        for k in 0..self.cells_gap {
            m = m.max(
                flow.gradient(self.centre_radius(0), self.centre_height(k))
                    .norm(),
            );
        }
        m
    }

    /// The pseudo time step.
    pub fn time_step(&self) -> f64 {
        self.dt.unwrap_or_else(|| DT_FACTOR / self.max_gradient())
    }

    fn check(&self) -> Result<(), CaseError> {
        let bad = |m: String| Err(CaseError::Settings(m));
        if !(1..=100_000).contains(&self.cells_radial) || !(1..=10_000).contains(&self.cells_gap) {
            return bad(format!(
                "cells must be 1..100000 radially and 1..10000 across the gap, got {} x {}",
                self.cells_radial, self.cells_gap
            ));
        }
        if self.n_cells() > 20_000_000 {
            return bad(format!("{} cells is too many", self.n_cells()));
        }
        let pos = |x: f64| x.is_finite() && x > 0.0;
        if !(pos(self.r_inner) && pos(self.r_outer) && self.r_outer > self.r_inner) {
            return bad(format!(
                "radii must be 0 < r-inner < r-outer, got {} and {}",
                self.r_inner, self.r_outer
            ));
        }
        if !pos(self.gap) {
            return bad(format!("gap must be > 0, got {}", self.gap));
        }
        if !pos(self.flow_rate) {
            return bad(format!("flow rate must be > 0, got {}", self.flow_rate));
        }
        if !(self.wedge_deg.is_finite() && self.wedge_deg > 0.0 && self.wedge_deg <= 10.0) {
            return bad(format!(
                "wedge angle must be in (0, 10] degrees, got {}",
                self.wedge_deg
            ));
        }
        if !(self.max_strain_per_substep.is_finite() && self.max_strain_per_substep >= 0.0) {
            return bad(format!(
                "max strain per substep must be >= 0 (0: off), got {}",
                self.max_strain_per_substep
            ));
        }
        if let Some(dt) = self.dt {
            if !pos(dt) {
                return bad(format!("dt must be > 0, got {dt}"));
            }
        }
        if self.max_steps == 0 || self.max_steps > 100_000_000 || self.write_every == 0 {
            return bad("max steps and write interval must be at least 1".into());
        }
        if !pos(self.steady_residual) {
            return bad(format!(
                "steady residual must be > 0, got {}",
                self.steady_residual
            ));
        }
        crate::numerics::simulation::check_orientation_tensor(&crate::numerics::tensor::SymTensor(
            self.a_inlet,
        ))
        .map_err(|m| CaseError::Settings(format!("inlet orientation: {m}")))?;
        if !self.plugin_library.is_absolute() {
            return bad(format!(
                "plugin library path must be absolute, got {}",
                self.plugin_library.display()
            ));
        }
        Ok(())
    }
}

/// What was written.
#[derive(Debug, Clone, PartialEq)]
pub struct DiskSummary {
    pub dir: PathBuf,
    pub spec: ModelSpec,
    pub n_cells: usize,
    pub dt: f64,
    pub end_time: f64,
    pub max_gradient: f64,
    pub params_sha256: String,
    pub replaced: bool,
}

/// Writes the disk case into `dir` (see the module documentation).
pub fn write_disk(
    dir: &Path,
    spec: &DiskSpec,
    source: &ParamsSource,
    force: bool,
) -> Result<DiskSummary, CaseError> {
    spec.check()?;
    if !spec.plugin_library.is_file() {
        return Err(CaseError::PluginMissing(spec.plugin_library.clone()));
    }
    let model = plugin_model(&source.params)?;
    let dt = spec.time_step();
    let replaced = write_case_dir(dir, force, |root| write_files(root, spec, source, &model))?;
    Ok(DiskSummary {
        dir: dir.to_path_buf(),
        spec: model,
        n_cells: spec.n_cells(),
        dt,
        end_time: dt * spec.max_steps as f64,
        max_gradient: spec.max_gradient(),
        params_sha256: source.sha256(),
        replaced,
    })
}

/// The banner of the disk's files.
const BANNER: Banner = Banner {
    scene: "centre-gated disk (Bay & Tucker 1992), frozen Hele-Shaw flow",
    command: "prepare disk",
};

fn write_files(
    root: &Path,
    spec: &DiskSpec,
    source: &ParamsSource,
    model: &ModelSpec,
) -> Result<(), CaseError> {
    let mut files = CaseFiles::create(root, BANNER)?;
    files.put("system/blockMeshDict", block_mesh_dict(spec))?;
    files.put("system/controlDict", control_dict(spec, source, model)?)?;
    files.put("system/fvSchemes", fv_schemes(spec))?;
    files.put("system/fvSolution", fv_solution())?;
    files.put(DISK_RECORD, record(spec))?;
    files.put(
        "constant/transportProperties",
        scalar_transport::transport_properties(BANNER, 0.0),
    )?;
    files.put("0/U", velocity_field(spec))?;
    files.put("0/phi", flux_field(spec))?;
    files.put("0/A", orientation_field(spec))?;
    files.put(
        "0/T",
        scalar_transport::dummy_scalar(BANNER, disk_boundary(Value::uniform(&[0.0]))),
    )?;
    files.params_copy(source, FUNCTION_OBJECT, ".\n", &source.text)
}

fn block_mesh_dict(spec: &DiskSpec) -> FoamFileWriter {
    let t = (0.5 * spec.wedge()).tan();
    let b = 0.5 * spec.gap;
    let (ri, ro) = (spec.r_inner, spec.r_outer);
    let vertices: Vec<Value> = [
        [ri, -ri * t, -b],
        [ro, -ro * t, -b],
        [ro, ro * t, -b],
        [ri, ri * t, -b],
        [ri, -ri * t, b],
        [ro, -ro * t, b],
        [ro, ro * t, b],
        [ri, ri * t, b],
    ]
    .into_iter()
    .map(Value::from)
    .collect();
    let hex = Value::seq([
        Value::word("hex"),
        Value::list((0..8).map(|i: i64| Value::Int(i))),
        Value::list([spec.cells_radial, 1, spec.cells_gap].map(Value::from)),
        Value::word("simpleGrading"),
        Value::list([1, 1, 1].map(Value::from)),
    ]);
    let mut boundary = Vec::new();
    for (name, kind, face) in [
        ("inlet", "patch", [0, 4, 7, 3]),
        ("outlet", "patch", [1, 2, 6, 5]),
        ("front", "wedge", [0, 1, 5, 4]),
        ("back", "wedge", [3, 7, 6, 2]),
        ("bottom", "wall", [0, 3, 2, 1]),
        ("top", "wall", [4, 5, 6, 7]),
    ] {
        boundary.push(Value::word(name));
        boundary.push(
            Dict::new()
                .entry("type", Value::word(kind))
                .entry("faces", Value::list([Value::list(face.map(Value::Int))]))
                .into(),
        );
    }
    let about = format!(
        "Wedge of {} degrees about the x3 axis, symmetric about the x1 axis (cell centres\n\
             at x2 = 0): r = x1 from {ri} to {ro} m, gap {} m (x3 from -b to b). Cells\n\
             {} x 1 x {}, x1 fastest, then x3 (0/U and 0/phi rely on this order).",
        spec.wedge_deg, spec.gap, spec.cells_radial, spec.cells_gap
    );
    let body = one_block_mesh(about, vertices, hex, boundary);
    BANNER.dictionary("system", "blockMeshDict", "Mesh: one wedge block.", body)
}

fn control_dict(
    spec: &DiskSpec,
    source: &ParamsSource,
    model: &ModelSpec,
) -> Result<FoamFileWriter, CaseError> {
    let lib = plugin_library(&spec.plugin_library)?;
    let object =
        fiber_orientation_object(&lib, model, spec.projection, spec.max_strain_per_substep);
    let fo = annotated_fiber_orientation(
        &object,
        &FiberOrientationNotes {
            source,
            model_note: "",
            aspect_rule: aspect_ratio_rule(&source.params, ""),
            projection: None,
            substeps:
                "RK4 sub-steps of the source (--max-strain-per-substep): the steady state then\n\
                 carries the splitting error of the pseudo time step (docs/disk.md)",
        },
    );
    let grad = Dict::new()
        .entry("type", Value::word("grad"))
        .entry(
            "libs",
            Value::list([Value::string("libfieldFunctionObjects.so")]),
        )
        .entry("field", Value::word("U"))
        .entry("executeControl", Value::word("writeTime"))
        .entry("writeControl", Value::word("writeTime"));
    let steady = Dict::new()
        .entry("type", Value::word("runTimeControl"))
        .entry(
            "libs",
            Value::list([Value::string("libutilityFunctionObjects.so")]),
        )
        .comment(
            "All conditions must hold: the initial residual of A's components xx, xz, yy and\n\
             zz below the threshold. xy and yz are zero by symmetry; their normalised\n\
             residuals stay at round-off noise (1e-6 with linearUpwind) and are left out.",
        )
        .sub("conditions", {
            let mut c = Dict::new();
            for (k, name) in [(0, "xx"), (2, "xz"), (3, "yy"), (5, "zz")] {
                c.push_sub(
                    format!("residualA{name}"),
                    Dict::new()
                        .entry("type", Value::word("equationInitialResidual"))
                        // A bare word: a quoted name is a regular expression, and
                        // v1912 refuses ".component" with those (the function object
                        // is then dropped with a warning)
                        .entry(
                            "fields",
                            Value::list([Value::word(format!("A.component({k})"))]),
                        )
                        .entry("value", spec.steady_residual)
                        .entry("mode", Value::word("minimum")),
                );
            }
            c
        })
        .entry("satisfiedAction", Value::word("end"));
    let dt = spec.time_step();
    let run = RunControl {
        continue_from_latest: false,
        end_time: dt * spec.max_steps as f64,
        end_note: Some(format!(
            "At most {} steps; the runTimeControl function object ends the run at the steady state",
            spec.max_steps
        )),
        delta_t: dt,
        delta_t_note: Some(format!(
            "{DT_FACTOR} / max |L| over the cell centres (max |L| = {:.6e} 1/s) unless --dt",
            spec.max_gradient()
        )),
        write_control: "timeStep",
        write_interval: Value::from(spec.write_every),
        purge_write: 2,
        write_format: "ascii",
        write_precision: 17,
        compress: false,
        time_precision: 12,
    };
    let body = Dict::new()
        .comment(
            "scalarTransportFoam reads U and phi (from 0/phi) and never changes them; its\n\
             dummy scalar T is zero. The orientation is the fiberOrientation function object\n\
             marching A in pseudo-time to the steady state.",
        )
        .entry("application", Value::word(DISK_SOLVER))
        .blank()
        .entry("libs", Value::list([Value::string(lib)]))
        .blank();
    let body = run.append_to(body).blank().sub(
        "functions",
        Dict::new()
            .sub(FUNCTION_OBJECT, fo)
            .comment("After fiberOrientation: it sees this step's A residual")
            .sub("steadyState", steady)
            .sub("gradU", grad),
    );
    Ok(BANNER.dictionary(
        "system",
        "controlDict",
        &format!(
            "scalarTransportFoam with a frozen U and phi; orientation ({}) by the fiberOrientation function object.",
            model.kind.name()
        ),
        body,
    ))
}

fn fv_schemes(spec: &DiskSpec) -> FoamFileWriter {
    let scheme = format!("Gauss {}", spec.div_scheme.entry());
    let div = Dict::new()
        .entry("default", Value::word("none"))
        .entry("div(phi,T)", Value::seq(["Gauss", "upwind"]))
        .comment("The orientation (--div-scheme); not \"bounded\"")
        .entry("div(phi,A)", Value::Raw(scheme));
    let body = case_files::fv_schemes(
        Some("Pseudo time: only the steady state is used"),
        Some("Also the velocity gradient the plugin uses (fvc::grad(U))"),
        div,
    );
    BANNER.dictionary("system", "fvSchemes", "Schemes.", body)
}

fn fv_solution() -> FoamFileWriter {
    let body = Dict::new()
        .sub("solvers", scalar_transport::solvers())
        .blank()
        .sub(
            "SIMPLE",
            Dict::new().entry("nNonOrthogonalCorrectors", 0).comment(
                "The steady state is detected by the runTimeControl function object in\n\
                     controlDict (SIMPLE/residualControl never sees A: the function object\n\
                     solves it after the solver's T, and T's solve at the next time clears it)",
            ),
        );
    BANNER.dictionary("system", "fvSolution", "Solvers.", body)
}

fn record(spec: &DiskSpec) -> FoamFileWriter {
    let body = Dict::new()
        .comment("The disk as foamfit prepare disk wrote it; foamfit crosscheck reads this.")
        .entry("rInner", spec.r_inner)
        .entry("rOuter", spec.r_outer)
        .entry("gap", spec.gap)
        .entry("flowRate", spec.flow_rate)
        .entry("wedgeAngle", spec.wedge_deg)
        .entry("cellsRadial", spec.cells_radial)
        .entry("cellsGap", spec.cells_gap)
        .entry("divScheme", Value::string(spec.div_scheme.entry()))
        .entry("maxStrainPerSubstep", spec.max_strain_per_substep)
        .entry("aInlet", Value::list(spec.a_inlet));
    BANNER.dictionary("system", "foamfitDisk", "Geometry and flow.", body)
}

fn velocity_field(spec: &DiskSpec) -> FoamFileWriter {
    let flow = spec.flow();
    let mut cells = vec![[0.0; 3]; spec.n_cells()];
    for k in 0..spec.cells_gap {
        for i in 0..spec.cells_radial {
            let r = spec.centre_radius(i);
            cells[spec.cell_index(i, k)] = [flow.u_r(r, spec.centre_height(k)), 0.0, 0.0];
        }
    }
    // Face centres of the inlet/outlet faces: x1 = r, x2 = 0, x3 the layer centre.
    let profile = |r: f64| -> Vec<[f64; 3]> {
        (0..spec.cells_gap)
            .map(|k| [flow.u_r(r, spec.centre_height(k)), 0.0, 0.0])
            .collect()
    };
    let fixed = |v: Vec<[f64; 3]>| {
        Dict::new()
            .entry("type", Value::word("fixedValue"))
            .entry("value", Value::nonuniform_vector(&v))
    };
    let body = Dict::new()
        .comment(format!(
            "Hele-Shaw u_r = 3 Q/(8 pi r b) (1 - x3^2/b^2), Q = {} m3/s, b = {} m, at the cell\n\
             centres (radial: along x1 at x2 = 0); frozen (scalarTransportFoam does not solve it).",
            spec.flow_rate,
            0.5 * spec.gap
        ))
        .entry("dimensions", Value::dimensions([0, 1, -1, 0, 0, 0, 0]))
        .blank()
        .entry("internalField", Value::nonuniform_vector(&cells))
        .blank()
        .sub(
            "boundaryField",
            Dict::new()
                .sub("inlet", fixed(profile(spec.r_inner)))
                .sub("outlet", fixed(profile(spec.r_outer)))
                .sub(
                    "(front|back)",
                    Dict::new().entry("type", Value::word("wedge")),
                )
                .sub(
                    "(bottom|top)",
                    Dict::new().entry("type", Value::word("noSlip")),
                ),
        );
    BANNER.file("volVectorField", "0", "U", "Velocity (prescribed).", body)
}

/// The exact face fluxes in blockMesh's face order: internal faces by owner cell, for
/// each the face to the radial neighbour (i + 1) first, then to the layer above (k + 1);
/// then the patches in the order of the blockMeshDict, faces by layer (inlet, outlet) or
/// by radial index (walls). Checked against the mesh in tests/disk.rs.
pub fn face_fluxes(spec: &DiskSpec) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let flow = spec.flow();
    let zf = spec.gap_faces();
    let layer: Vec<f64> = (0..spec.cells_gap)
        .map(|k| spec.wedge() * flow.layer_flux_per_radian(zf[k], zf[k + 1]))
        .collect();
    let (nr, nz) = (spec.cells_radial, spec.cells_gap);
    let mut internal = Vec::with_capacity(2 * nr * nz);
    for k in 0..nz {
        for i in 0..nr {
            if i + 1 < nr {
                internal.push(layer[k]);
            }
            if k + 1 < nz {
                internal.push(0.0);
            }
        }
    }
    let inlet: Vec<f64> = layer.iter().map(|q| -q).collect();
    (internal, inlet, layer)
}

fn flux_field(spec: &DiskSpec) -> FoamFileWriter {
    let (internal, inlet, outlet) = face_fluxes(spec);
    let fixed = |v: &[f64]| {
        Dict::new()
            .entry("type", Value::word("calculated"))
            .entry("value", Value::nonuniform_scalar(v))
    };
    let zero = |kind: &str| {
        Dict::new()
            .entry("type", Value::word(kind))
            .entry("value", Value::uniform(&[0.0]))
    };
    let body = Dict::new()
        .comment(
            "Exact volume fluxes of the Hele-Shaw field: per layer wedge * 3Q/(8 pi b)\n\
             [x3 - x3^3/(3 b^2)] through every radial face (the same at every radius, so each\n\
             cell is exactly divergence free); zero between layers, at the walls and wedges.",
        )
        .entry("dimensions", Value::dimensions([0, 3, -1, 0, 0, 0, 0]))
        .blank()
        .entry("internalField", Value::nonuniform_scalar(&internal))
        .blank()
        .sub(
            "boundaryField",
            Dict::new()
                .sub("inlet", fixed(&inlet))
                .sub("outlet", fixed(&outlet))
                .sub("(front|back)", zero("wedge"))
                .sub("(bottom|top)", zero("calculated")),
        );
    BANNER.file(
        "surfaceScalarField",
        "0",
        "phi",
        "Face flux (prescribed).",
        body,
    )
}

/// The disk's boundaryField for a transported field: `inlet_value` at the inlet, the
/// wedge's front and back, zero gradient elsewhere.
fn disk_boundary(inlet_value: Value) -> Dict {
    Dict::new()
        .sub(
            "inlet",
            Dict::new()
                .entry("type", Value::word("fixedValue"))
                .entry("value", inlet_value),
        )
        .sub(
            "(front|back)",
            Dict::new().entry("type", Value::word("wedge")),
        )
        .sub(
            "(outlet|bottom|top)",
            Dict::new().entry("type", Value::word("zeroGradient")),
        )
}

fn orientation_field(spec: &DiskSpec) -> FoamFileWriter {
    let body = Dict::new()
        .comment("Orientation tensor (xx xy xz yy yz zz): the inlet value everywhere at first.")
        .entry("dimensions", Value::dimensions([0; 7]))
        .blank()
        .entry("internalField", Value::uniform(&spec.a_inlet))
        .blank()
        .sub(
            "boundaryField",
            disk_boundary(Value::uniform(&spec.a_inlet)),
        );
    BANNER.file("volSymmTensorField", "0", "A", "Fiber orientation.", body)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fluxes_are_conservative_and_sum_to_the_wedge_share_of_q() {
        let spec = DiskSpec::bay_tucker(7, 5, PathBuf::from("/x.so"));
        let (internal, inlet, outlet) = face_fluxes(&spec);
        assert_eq!(internal.len(), 6 * 5 + 7 * 4);
        let q: f64 = outlet.iter().sum();
        let share = spec.flow_rate * spec.wedge() / (2.0 * PI);
        assert!((q - share).abs() < 1e-15, "{q} vs {share}");
        assert!((inlet.iter().sum::<f64>() + q).abs() < 1e-18);
        // Symmetric about the midplane (to round-off: the layer heights are not exact).
        assert!((outlet[0] - outlet[4]).abs() < 1e-14 * outlet[0]);
    }

    #[test]
    fn centroid_of_the_wedge_cell() {
        let spec = DiskSpec::bay_tucker(1, 1, PathBuf::from("/x.so"));
        // Numerically: the centroid of the trapezoid with half-width x tan(w/2).
        let n = 100_000;
        let (a, b) = (spec.r_inner, spec.r_outer);
        let (mut m, mut s) = (0.0, 0.0);
        for j in 0..n {
            let x = a + (b - a) * (j as f64 + 0.5) / n as f64;
            m += x * x;
            s += x;
        }
        assert!((spec.centre_radius(0) - m / s).abs() < 1e-9);
    }

    #[test]
    fn schemes_parse() {
        assert_eq!("upwind".parse::<DivScheme>().unwrap(), DivScheme::Upwind);
        assert_eq!(
            "limitedLinear".parse::<DivScheme>().unwrap().entry(),
            "limitedLinear 1"
        );
        assert!("bounded Gauss upwind".parse::<DivScheme>().is_err());
        assert!("x; y".parse::<DivScheme>().is_err());
    }
}
