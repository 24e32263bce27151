//! Building OpenFOAM cases from a `params.toml`: the paper's simple-shear cuboid
//! (Sect. 3.3.1), run with `pimpleFoam` and foamfit's plugin (`of-plugin/`).
//!
//! [`write_cuboid`] writes a complete case directory:
//!
//! * `system/blockMeshDict`: one hex block of `nx x ny x nz` cells (default 8 x 10 x 10),
//!   patches `x1Min`/`x1Max` (walls normal to x1) and `x2Min` .. `x3Max`;
//! * `0/U`: simple shear `U = (0, G x1, 0)` as the initial field (cell centres of the
//!   uniform block, in blockMesh's cell order) and as `fixedValue` on the walls normal to
//!   x1; `zeroGradient` on the four other patches, as in the paper. (For this linear
//!   field zeroGradient is exact on the x2 and x3 patches: U does not vary along x2 or
//!   x3, so no cyclic patches are needed.) `0/p`: zeroGradient everywhere, the level fixed
//!   by `pRefCell`;
//! * `0/A`: the initial orientation (default `diag(1,0,0)`), zeroGradient;
//! * `system/controlDict`: `pimpleFoam`, fixed `deltaT`, writes every `write_every`
//!   steps, the `fiberOrientation` function object with the *effective* aspect ratio
//!   (computed here from the geometric one and the `params.toml` rule) and the model
//!   parameters, and `libs` with the plugin's absolute path;
//! * `constant/fvOptions` (anisotropic viscosity only): the `anisotropicViscosity`
//!   fvOption with the *geometric* aspect ratio and the volume fraction (paper eq. 11);
//! * `constant/transportProperties`: the viscosity the solver treats implicitly: the
//!   matrix viscosity (Newtonian), or (anisotropic) [`STABILITY_MARGIN`] times the largest
//!   directional viscosity of eqs. 10-11 over all orientation states and deformations,
//!   [`max_directional_viscosity`]. The fvOption adds `tau(A, D) - 2 nu dev(D)`
//!   explicitly; with `nu` at least the largest directional viscosity that explicit part
//!   only removes viscosity and the semi-implicit update is stable. With `nu = eta23` (the
//!   isotropic part) the explicit remainder is more than twice the implicit part
//!   along aligned fibers and the run blows up when A stays aligned (seen within 6 s with
//!   A frozen at diag(1,0,0));
//! * `system/fvSchemes`, `system/fvSolution`, `system/decomposeParDict`;
//! * `foamfitParams.toml` (in the case folder itself: OpenFOAM utilities such as
//!   `postProcess` try to read every file in `constant/` as an OpenFOAM object and warn):
//!   a verbatim copy of the parameters file, with its SHA-256 and path in a comment
//!   header.
//!
//! All files are plain dictionaries with the `FoamFile` header, written by
//! [`crate::openfoam::format::dict`], readable by `foamDictionary`.

use std::path::{Path, PathBuf};

use crate::numerics::material::{directional_viscosities, Equivalent};
use crate::numerics::model::ModelSpec;
use crate::numerics::params::Params;
use crate::openfoam::format::dict::{Dict, FoamFileWriter, Value};
use crate::openfoam::plugin::{AnisotropicViscosity, MatrixViscosity};
use crate::openfoam::scene::case_dir::write_case_dir;
use crate::openfoam::scene::case_files::{
    self, annotated_fiber_orientation, aspect_ratio_rule, decompose_par_dict,
    fiber_orientation_object, linear_solver, one_block_mesh, plugin_library, Banner, CaseFiles,
    FiberOrientationNotes, RunControl,
};
use crate::openfoam::scene::common::{plugin_model, CaseError, ParamsSource, FUNCTION_OBJECT};

/// The solver the cuboid case runs.
pub const SOLVER: &str = "pimpleFoam";

/// The paper's matrix viscosity (Table 2: 1000 Pa s) over a melt density of 1000 kg/m3.
pub const DEFAULT_NU: f64 = 1.0;

/// Default cell size of the cuboid, m (cubic cells, about the plate's 1.75 mm).
pub const DEFAULT_CELL_SIZE: f64 = 1.75e-3;

/// How the viscous stress is modelled.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Viscosity {
    /// Pipes' orientation-dependent viscosity (paper eqs. 9-11) through the
    /// `anisotropicViscosity` fvOption.
    Anisotropic,
    /// The matrix viscosity only.
    Newtonian,
}

impl Viscosity {
    pub fn name(self) -> &'static str {
        match self {
            Viscosity::Anisotropic => "aniso",
            Viscosity::Newtonian => "newtonian",
        }
    }
}

impl std::str::FromStr for Viscosity {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.to_ascii_lowercase().as_str() {
            "aniso" | "anisotropic" => Ok(Viscosity::Anisotropic),
            "newtonian" => Ok(Viscosity::Newtonian),
            _ => Err(format!(
                "unknown viscosity '{s}' (expected aniso or newtonian)"
            )),
        }
    }
}

/// `writeFormat` of the case.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WriteFormat {
    Ascii,
    Binary,
}

impl WriteFormat {
    pub fn name(self) -> &'static str {
        match self {
            WriteFormat::Ascii => "ascii",
            WriteFormat::Binary => "binary",
        }
    }
}

impl std::str::FromStr for WriteFormat {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.to_ascii_lowercase().as_str() {
            "ascii" => Ok(WriteFormat::Ascii),
            "binary" => Ok(WriteFormat::Binary),
            _ => Err(format!("unknown format '{s}' (expected ascii or binary)")),
        }
    }
}

/// The settings of a cuboid case.
#[derive(Debug, Clone, PartialEq)]
pub struct CuboidSpec {
    /// Cells along x1 (shear gradient), x2 (flow) and x3.
    pub cells: [usize; 3],
    /// Edge lengths in m.
    pub size: [f64; 3],
    /// Shear rate G in 1/s: `U = (0, G x1, 0)`.
    pub shear_rate: f64,
    /// End time in s (a whole number of steps).
    pub end_time: f64,
    /// Time step in s.
    pub dt: f64,
    /// Write every this many steps.
    pub write_every: usize,
    pub viscosity: Viscosity,
    /// Kinematic matrix viscosity, m2/s.
    pub nu_matrix: f64,
    /// The viscosity the solver treats implicitly with the anisotropic viscosity, m2/s.
    /// `None`: [`STABILITY_MARGIN`] times [`max_directional_viscosity`].
    pub nu_implicit: Option<f64>,
    /// The plugin's projection onto physical states after each step.
    pub projection: bool,
    /// The plugin's `maxStrainPerSubstep`: RK4 sub-steps of the source of at most this
    /// strain `dt |L|` each (0: off, one explicit Euler step per `dt`).
    pub max_strain_per_substep: f64,
    /// Initial orientation (A11, A12, A13, A22, A23, A33).
    pub a0: [f64; 6],
    pub format: WriteFormat,
    /// `writeCompression`.
    pub compress: bool,
    /// Absolute path of `libfoamfitFiber.so`.
    pub plugin_library: PathBuf,
}

impl CuboidSpec {
    /// The paper's cuboid (8 x 10 x 10 cells of [`DEFAULT_CELL_SIZE`], G = 1/s, 300 s at
    /// 0.025 s, written every second, anisotropic viscosity, projection on) with the given
    /// plugin library.
    pub fn paper(plugin_library: PathBuf) -> Self {
        let cells = [8, 10, 10];
        CuboidSpec {
            cells,
            size: cells.map(|n| n as f64 * (DEFAULT_CELL_SIZE * 1e3) / 1e3),
            shear_rate: 1.0,
            end_time: 300.0,
            dt: 0.025,
            write_every: 40,
            viscosity: Viscosity::Anisotropic,
            nu_matrix: DEFAULT_NU,
            nu_implicit: None,
            projection: true,
            max_strain_per_substep: 0.0,
            a0: [1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            format: WriteFormat::Ascii,
            compress: false,
            plugin_library,
        }
    }

    /// Number of time steps.
    pub fn n_steps(&self) -> usize {
        (self.end_time / self.dt).round() as usize
    }

    pub fn n_cells(&self) -> usize {
        self.cells.iter().product()
    }

    /// Index of cell `(i, j, k)` in blockMesh's order (x1 fastest, then x2, then x3).
    pub fn cell_index(&self, i: usize, j: usize, k: usize) -> usize {
        i + self.cells[0] * (j + self.cells[1] * k)
    }

    /// Centre of cell `(i, j, k)`.
    pub fn cell_centre(&self, i: usize, j: usize, k: usize) -> [f64; 3] {
        let idx = [i, j, k];
        std::array::from_fn(|d| (idx[d] as f64 + 0.5) * self.size[d] / self.cells[d] as f64)
    }

    fn check(&self) -> Result<(), CaseError> {
        let bad = |m: String| Err(CaseError::Settings(m));
        if self.cells.iter().any(|&n| n == 0 || n > 10_000) {
            return bad(format!("cells must be 1..10000 each, got {:?}", self.cells));
        }
        if self.n_cells() > 50_000_000 {
            return bad(format!("{} cells is too many", self.n_cells()));
        }
        if self.size.iter().any(|&l| !(l.is_finite() && l > 0.0)) {
            return bad(format!("edge lengths must be > 0, got {:?}", self.size));
        }
        if !(self.shear_rate.is_finite() && self.shear_rate > 0.0) {
            return bad(format!("shear rate must be > 0, got {}", self.shear_rate));
        }
        if !(self.dt.is_finite() && self.dt > 0.0) {
            return bad(format!("dt must be > 0, got {}", self.dt));
        }
        if !(self.end_time.is_finite() && self.end_time > 0.0) {
            return bad(format!("end time must be > 0, got {}", self.end_time));
        }
        let n = self.end_time / self.dt;
        if n > 1e8 {
            return bad(format!("{n:.0} time steps is too many"));
        }
        if (n - n.round()).abs() > 1e-6 * n.max(1.0) || n.round() < 1.0 {
            return bad(format!(
                "end time {} is not a whole number of steps of {} (ratio {n})",
                self.end_time, self.dt
            ));
        }
        if self.write_every == 0 {
            return bad("write interval must be at least one step".into());
        }
        if !(self.nu_matrix.is_finite() && self.nu_matrix > 0.0) {
            return bad(format!(
                "matrix viscosity must be > 0, got {}",
                self.nu_matrix
            ));
        }
        if let Some(nu) = self.nu_implicit {
            if !(nu.is_finite() && nu > 0.0) {
                return bad(format!("implicit viscosity must be > 0, got {nu}"));
            }
        }
        if !(self.max_strain_per_substep.is_finite() && self.max_strain_per_substep >= 0.0) {
            return bad(format!(
                "max strain per substep must be >= 0 (0: off), got {}",
                self.max_strain_per_substep
            ));
        }
        if self.a0.iter().any(|x| !x.is_finite()) {
            return bad("initial orientation must be finite".into());
        }
        crate::numerics::simulation::check_orientation_tensor(&crate::numerics::tensor::SymTensor(
            self.a0,
        ))
        .map_err(|m| CaseError::Settings(format!("initial orientation: {m}")))?;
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
pub struct CaseSummary {
    pub dir: PathBuf,
    pub spec: ModelSpec,
    pub geometric_aspect_ratio: f64,
    pub equivalent: Equivalent,
    pub volume_fraction: Option<f64>,
    /// Kinematic viscosity the solver treats implicitly (transportProperties nu).
    pub nu_implicit: f64,
    pub n_cells: usize,
    pub n_steps: usize,
    pub params_sha256: String,
    /// Whether an existing case was replaced (`force`).
    pub replaced: bool,
    pub files: Vec<PathBuf>,
}

/// The banner of the cuboid's files.
const BANNER: Banner = Banner {
    scene: "simple-shear cuboid (paper Sect. 3.3.1)",
    command: "prepare cuboid",
};

/// Writes the cuboid case into `dir` under the case-directory policy
/// ([`crate::openfoam::scene::case_dir`]: built beside and renamed into place; an existing case replaced
/// only with `force` and only if foamfit wrote it and nothing of a user's is in it).
pub fn write_cuboid(
    dir: &Path,
    spec: &CuboidSpec,
    source: &ParamsSource,
    force: bool,
) -> Result<CaseSummary, CaseError> {
    spec.check()?;
    if !spec.plugin_library.is_file() {
        return Err(CaseError::PluginMissing(spec.plugin_library.clone()));
    }
    let params = &source.params;
    let model = plugin_model(params)?;
    if spec.viscosity == Viscosity::Anisotropic && params.fiber.volume_fraction.is_none() {
        return Err(CaseError::Params(
            "fiber.volume_fraction: the anisotropic viscosity (eq. 11) needs it".into(),
        ));
    }
    let mut files = Vec::new();
    let replaced = write_case_dir(dir, force, |root| {
        files = write_cuboid_files(root, spec, source, &model)?
            .into_iter()
            .filter_map(|p| p.strip_prefix(root).ok().map(|r| dir.join(r)))
            .collect();
        Ok::<(), CaseError>(())
    })?;
    let nu_implicit = implicit_viscosity(spec, params);
    Ok(CaseSummary {
        dir: dir.to_path_buf(),
        spec: model,
        geometric_aspect_ratio: params.fiber.aspect_ratio,
        equivalent: params.fiber.equivalent,
        volume_fraction: params.fiber.volume_fraction,
        nu_implicit,
        n_cells: spec.n_cells(),
        n_steps: spec.n_steps(),
        params_sha256: source.sha256(),
        replaced,
        files,
    })
}

pub use crate::openfoam::plugin::{max_directional_viscosity, STABILITY_MARGIN};

/// transportProperties nu: with the fiber stress [`STABILITY_MARGIN`] times the largest
/// directional viscosity (unless `nu_implicit` is given), else the matrix's.
fn implicit_viscosity(spec: &CuboidSpec, params: &Params) -> f64 {
    match (spec.viscosity, params.fiber.volume_fraction) {
        (Viscosity::Anisotropic, Some(phi)) => spec.nu_implicit.unwrap_or_else(|| {
            crate::openfoam::plugin::implicit_viscosity(
                params.fiber.viscosity_form,
                spec.nu_matrix,
                phi,
                params.fiber.aspect_ratio,
            )
        }),
        _ => spec.nu_matrix,
    }
}

fn write_cuboid_files(
    root: &Path,
    spec: &CuboidSpec,
    source: &ParamsSource,
    model: &ModelSpec,
) -> Result<Vec<PathBuf>, CaseError> {
    let params = &source.params;
    let mut files = CaseFiles::create(root, BANNER)?;
    files.put("system/blockMeshDict", block_mesh_dict(spec))?;
    files.put("system/controlDict", control_dict(spec, source, model)?)?;
    files.put("system/fvSchemes", fv_schemes())?;
    files.put("system/fvSolution", fv_solution())?;
    files.put("system/decomposeParDict", decompose_par_dict(2))?;
    files.put(
        "constant/transportProperties",
        transport_properties(spec, params),
    )?;
    files.put("constant/turbulenceProperties", turbulence_properties())?;
    if spec.viscosity == Viscosity::Anisotropic {
        files.put("constant/fvOptions", fv_options(spec, params)?)?;
    }
    files.put("0/U", velocity_field(spec))?;
    files.put("0/p", pressure_field())?;
    files.put("0/A", orientation_field(spec))?;
    files.params_copy(
        source,
        FUNCTION_OBJECT,
        ";\n# foamfit crosscheck reads those and compares them with this file.\n",
        &source.text,
    )?;
    Ok(files.into_written())
}

fn block_mesh_dict(spec: &CuboidSpec) -> FoamFileWriter {
    let [l1, l2, l3] = spec.size;
    let [nx, ny, nz] = spec.cells;
    let vertices: Vec<Value> = [
        [0.0, 0.0, 0.0],
        [l1, 0.0, 0.0],
        [l1, l2, 0.0],
        [0.0, l2, 0.0],
        [0.0, 0.0, l3],
        [l1, 0.0, l3],
        [l1, l2, l3],
        [0.0, l2, l3],
    ]
    .into_iter()
    .map(Value::from)
    .collect();
    let hex = Value::seq([
        Value::word("hex"),
        Value::list((0..8).map(|i: i64| Value::Int(i))),
        Value::list([nx, ny, nz].map(Value::from)),
        Value::word("simpleGrading"),
        Value::list([1, 1, 1].map(Value::from)),
    ]);
    let mut boundary = Vec::new();
    for (name, kind, face) in [
        ("x1Min", "wall", [0, 4, 7, 3]),
        ("x1Max", "wall", [1, 2, 6, 5]),
        ("x2Min", "patch", [0, 1, 5, 4]),
        ("x2Max", "patch", [3, 7, 6, 2]),
        ("x3Min", "patch", [0, 3, 2, 1]),
        ("x3Max", "patch", [4, 5, 6, 7]),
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
        "Cuboid of {l1} x {l2} x {l3} m, {nx} x {ny} x {nz} cells: x1 is the shear gradient\n\
             (walls x1Min/x1Max), x2 the flow direction, x3 neutral. Cell order: x1 fastest,\n\
             then x2, then x3 (0/U relies on it)."
    );
    let body = one_block_mesh(about, vertices, hex, boundary);
    BANNER.dictionary("system", "blockMeshDict", "Mesh: one hex block.", body)
}

fn control_dict(
    spec: &CuboidSpec,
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
            projection: Some(
                "Clip negative eigenvalues and renormalise after each step (explicit Euler from\n\
                 diag(1,0,0) leaves the positive semi-definite set by about -dt^2 in the first\n\
                 step); foamfit crosscheck integrates with the same setting (--project).",
            ),
            substeps: "RK4 sub-steps of the source, at most this strain dt|L| each\n\
                 (--max-strain-per-substep; foamfit crosscheck then checks against dopri5)",
        },
    );
    let n_steps = spec.n_steps();
    let run = RunControl {
        continue_from_latest: false,
        end_time: n_steps as f64 * spec.dt,
        end_note: Some(format!("{n_steps} steps of deltaT")),
        delta_t: spec.dt,
        delta_t_note: None,
        write_control: "timeStep",
        write_interval: Value::from(spec.write_every),
        purge_write: 0,
        write_format: spec.format.name(),
        write_precision: 17,
        compress: spec.compress,
        time_precision: 10,
    };
    let body = Dict::new()
        .entry("application", Value::word(SOLVER))
        .blank()
        .comment(
            "foamfit's plugin (function object fiberOrientation, fvOption anisotropicViscosity),\n\
             by absolute path; loaded at the top level so that the fvOption type is known\n\
             when the solver builds its fvOptions.",
        )
        .entry("libs", Value::list([Value::string(lib)]))
        .blank();
    let body = run
        .append_to(body)
        .blank()
        .sub("functions", Dict::new().sub(FUNCTION_OBJECT, fo));
    Ok(BANNER.dictionary(
        "system",
        "controlDict",
        &format!(
            "pimpleFoam, fixed time step; orientation by the fiberOrientation function object ({}).",
            model.kind.name()
        ),
        body,
    ))
}

fn fv_schemes() -> FoamFileWriter {
    let div = Dict::new()
        .entry("default", Value::word("none"))
        .entry("div(phi,U)", Value::seq(["Gauss", "linear"]))
        .entry(
            "div((nuEff*dev2(T(grad(U)))))",
            Value::seq(["Gauss", "linear"]),
        )
        .comment("Not \"bounded\": the function object subtracts div(phi) A itself")
        .entry("div(phi,A)", Value::seq(["Gauss", "upwind"]))
        .comment("The anisotropicViscosity fvOption's explicit stress")
        .entry("div(tauFiber)", Value::seq(["Gauss", "linear"]));
    let body = case_files::fv_schemes(
        Some("Euler: the orientation update is explicit Euler in time"),
        None,
        div,
    );
    BANNER.dictionary("system", "fvSchemes", "Schemes.", body)
}

fn fv_solution() -> FoamFileWriter {
    let body = Dict::new()
        .sub(
            "solvers",
            Dict::new()
                .sub("p", linear_solver("PCG", "DIC", 1e-12, 0.0))
                .sub("pFinal", Dict::new().raw("$p;"))
                .sub(
                    "(U|UFinal)",
                    linear_solver("smoothSolver", "symGaussSeidel", 1e-12, 0.0),
                )
                .comment(
                    "Orientation (fiberOrientation function object); tight, so that a\n\
                     uniform A is updated exactly by explicit Euler",
                )
                .sub("A", linear_solver("PBiCGStab", "DILU", 1e-14, 0.0)),
        )
        .blank()
        .sub(
            "PIMPLE",
            Dict::new()
                .comment(
                    "No momentum predictor: at the viscous numbers nu dt/dx^2 of this case\n\
                     (4e3 to 1.5e5 with 1.75 mm cells) PISO with the predictor amplifies\n\
                     round-off until the run blows up (within 20 s, Newtonian as well as\n\
                     anisotropic); without it U stays the exact shear field.",
                )
                .entry("momentumPredictor", Value::word("no"))
                .entry("nOuterCorrectors", 1)
                .entry("nCorrectors", 2)
                .entry("nNonOrthogonalCorrectors", 0)
                .comment("p is zeroGradient on every patch: fix its level in one cell")
                .entry("pRefCell", 0)
                .entry("pRefValue", 0),
        );
    BANNER.dictionary("system", "fvSolution", "Solvers.", body)
}

fn transport_properties(spec: &CuboidSpec, params: &Params) -> FoamFileWriter {
    let nu = implicit_viscosity(spec, params);
    let comment = match spec.viscosity {
        Viscosity::Anisotropic => {
            let eta = directional_viscosities(
                params.fiber.viscosity_form,
                spec.nu_matrix,
                params.fiber.volume_fraction.unwrap_or(0.0),
                params.fiber.aspect_ratio,
            );
            format!(
                "Implicit part of the suspension's viscosity. Matrix nu_M = {} m2/s (the paper's\n\
                 1000 Pa s over 1000 kg/m3); paper eq. 11 ({} form) with phi = {}, r = {}: eta11 = {:.6},\n\
                 eta12 = {:.6}, eta23 = {:.6} m2/s. The largest directional viscosity of eq. 10\n\
                 (aligned fibers, extension along them) is {:.6} m2/s; nu is {}.\n\
                 constant/fvOptions adds tau(A, D) - 2 nu dev(D) explicitly: with nu at least\n\
                 that large the explicit part only removes viscosity and the update is stable\n\
                 (nu = eta23 blows up within 6 s when A stays aligned).",
                spec.nu_matrix,
                params.fiber.viscosity_form,
                params.fiber.volume_fraction.unwrap_or(f64::NAN),
                params.fiber.aspect_ratio,
                eta.eta11,
                eta.eta12,
                eta.eta23,
                max_directional_viscosity(&eta),
                match spec.nu_implicit {
                    Some(_) => "given by --nu-implicit".to_string(),
                    None => format!("{STABILITY_MARGIN} times that"),
                }
            )
        }
        Viscosity::Newtonian => format!(
            "Newtonian: the matrix viscosity only, nu_M = {} m2/s (the paper's 1000 Pa s over a\n\
             density of 1000 kg/m3).",
            spec.nu_matrix
        ),
    };
    let body = Dict::new()
        .comment(comment)
        .entry("transportModel", Value::word("Newtonian"))
        .entry("nu", nu);
    BANNER.dictionary(
        "constant",
        "transportProperties",
        "Viscosity (kinematic, m2/s).",
        body,
    )
}

fn turbulence_properties() -> FoamFileWriter {
    BANNER.dictionary(
        "constant",
        "turbulenceProperties",
        "Laminar flow.",
        Dict::new().entry("simulationType", Value::word("laminar")),
    )
}

fn fv_options(spec: &CuboidSpec, params: &Params) -> Result<FoamFileWriter, CaseError> {
    let phi = params.fiber.volume_fraction.ok_or_else(|| {
        CaseError::Params("fiber.volume_fraction: the anisotropic viscosity needs it".into())
    })?;
    let option = AnisotropicViscosity {
        fields: vec!["U".into()],
        a: "A".into(),
        volume_fraction: phi,
        aspect_ratio: params.fiber.aspect_ratio,
        phase: None,
        matrix: MatrixViscosity::Constant {
            nu: spec.nu_matrix,
            nu_implicit: None,
        },
        viscosity_form: params.fiber.viscosity_form,
    };
    let mut fiber = option
        .to_dict()
        .before("anisotropicViscosityCoeffs", Dict::new().blank());
    let coeffs = fiber
        .sub_mut("anisotropicViscosityCoeffs")
        .expect("to_dict writes the coefficients");
    *coeffs = std::mem::take(coeffs)
        .before(
            "aspectRatio",
            Dict::new()
                .comment("Geometric aspect ratio l/d (eq. 11 uses it, not the effective one)"),
        )
        .before(
            "nu",
            Dict::new().comment("Matrix viscosity nu_M, m2/s (1000 Pa s / 1000 kg/m3)"),
        )
        .comment("nuImplicit: not given, read from transportProperties (nu)");
    let body = Dict::new()
        .comment("Anisotropic (Pipes) viscosity of the suspension, paper eqs. 9-11")
        .sub("fiberViscosity", fiber);
    Ok(BANNER.dictionary(
        "constant",
        "fvOptions",
        "Fiber stress in the momentum equation.",
        body,
    ))
}

fn velocity_field(spec: &CuboidSpec) -> FoamFileWriter {
    let [nx, ny, nz] = spec.cells;
    let g = spec.shear_rate;
    let mut cells = Vec::with_capacity(spec.n_cells());
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                let c = spec.cell_centre(i, j, k);
                cells.push([0.0, g * c[0], 0.0]);
            }
        }
    }
    let fixed = |v: [f64; 3]| {
        Dict::new()
            .entry("type", Value::word("fixedValue"))
            .entry("value", Value::uniform(&v))
    };
    let body = Dict::new()
        .comment(format!(
            "Simple shear U = (0, G x1, 0), G = {g} 1/s: L21 = du2/dx1 = G. Initial field at\n\
             the cell centres; fixedValue on the walls normal to x1, zeroGradient on the others\n\
             (exact for this field, which does not vary along x2 or x3)."
        ))
        .entry("dimensions", Value::dimensions([0, 1, -1, 0, 0, 0, 0]))
        .blank()
        .entry("internalField", Value::nonuniform_vector(&cells))
        .blank()
        .sub(
            "boundaryField",
            Dict::new()
                .sub("x1Min", fixed([0.0, 0.0, 0.0]))
                .sub("x1Max", fixed([0.0, g * spec.size[0], 0.0]))
                .sub(
                    "x[23].*",
                    Dict::new().entry("type", Value::word("zeroGradient")),
                ),
        );
    BANNER.file("volVectorField", "0", "U", "Velocity.", body)
}

fn pressure_field() -> FoamFileWriter {
    let body = Dict::new()
        .entry("dimensions", Value::dimensions([0, 2, -2, 0, 0, 0, 0]))
        .blank()
        .entry("internalField", Value::uniform(&[0.0]))
        .blank()
        .sub(
            "boundaryField",
            Dict::new().sub(".*", Dict::new().entry("type", Value::word("zeroGradient"))),
        );
    BANNER.file("volScalarField", "0", "p", "Kinematic pressure.", body)
}

fn orientation_field(spec: &CuboidSpec) -> FoamFileWriter {
    let body = Dict::new()
        .comment("Second-order fiber orientation tensor (xx xy xz yy yz zz); initially all\nfibers along x1, as the paper's simple-shear case.")
        .entry("dimensions", Value::dimensions([0; 7]))
        .blank()
        .entry("internalField", Value::uniform(&spec.a0))
        .blank()
        .sub(
            "boundaryField",
            Dict::new().sub(
                ".*",
                Dict::new().entry("type", Value::word("zeroGradient")),
            ),
        );
    BANNER.file("volSymmTensorField", "0", "A", "Fiber orientation.", body)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numerics::closure::ClosureKind;
    use crate::openfoam::scene::case_dir::CaseDirError;
    use crate::openfoam::scene::common::{PARAMS_COPY, PLUGIN_LIBRARY};
    use std::fs;

    fn source() -> ParamsSource {
        let text = "format = 1\n[fiber]\naspect_ratio = 22.16\nvolume_fraction = 0.1\n[model]\nname = \"ard-rsc\"\nkappa = 0.5275\nb = [8.2314e-4, 2.6519e-12, 0.0099, 6.5115e-15, 2.3331e-14]\n";
        ParamsSource {
            path: PathBuf::from("t4.toml"),
            text: text.into(),
            params: Params::parse(text, Path::new("t4.toml")).unwrap(),
        }
    }

    fn fake_lib(dir: &Path) -> PathBuf {
        let p = dir.join(PLUGIN_LIBRARY);
        fs::write(&p, b"").unwrap();
        fs::canonicalize(p).unwrap()
    }

    #[test]
    fn writes_and_refuses_and_replaces() {
        let tmp = tempfile::tempdir().unwrap();
        let spec = CuboidSpec::paper(fake_lib(tmp.path()));
        let dir = tmp.path().join("case");
        let s = write_cuboid(&dir, &spec, &source(), false).unwrap();
        assert_eq!(s.n_cells, 800);
        assert_eq!(s.n_steps, 12000);
        assert!((s.spec.aspect_ratio - 15.4218).abs() < 1e-3);
        let cd = fs::read_to_string(dir.join("system/controlDict")).unwrap();
        assert!(cd.contains("aspectRatio     15.42"), "{cd}");
        assert!(cd.contains("projection      on;"), "{cd}");
        assert!(
            cd.contains("b               (0.00082314 2.6519e-12 0.0099 6.5115e-15 2.3331e-14);"),
            "{cd}"
        );
        let fvo = fs::read_to_string(dir.join("constant/fvOptions")).unwrap();
        assert!(fvo.contains("aspectRatio     22.16;"), "{fvo}");
        let bm = fs::read_to_string(dir.join("system/blockMeshDict")).unwrap();
        assert!(bm.contains("x1Min"), "{bm}");
        assert!(
            bm.contains("hex (0 1 2 3 4 5 6 7) (8 10 10) simpleGrading (1 1 1)"),
            "{bm}"
        );
        let copy = fs::read_to_string(dir.join(PARAMS_COPY)).unwrap();
        assert!(copy.ends_with(&source().text));
        // Existing: refused, then replaced with force.
        assert!(matches!(
            write_cuboid(&dir, &spec, &source(), false),
            Err(CaseError::Dir(CaseDirError::Exists(_)))
        ));
        let s = write_cuboid(&dir, &spec, &source(), true).unwrap();
        assert!(s.replaced);
        // Not foamfit's: refused even with force.
        let other = tmp.path().join("other");
        fs::create_dir(&other).unwrap();
        fs::write(other.join("notes.txt"), "keep").unwrap();
        assert!(matches!(
            write_cuboid(&other, &spec, &source(), true),
            Err(CaseError::Dir(CaseDirError::NotFoamfit(_)))
        ));
        assert!(other.join("notes.txt").exists());
    }

    #[test]
    fn velocity_is_linear_in_blockmesh_order() {
        let tmp = tempfile::tempdir().unwrap();
        let spec = CuboidSpec::paper(fake_lib(tmp.path()));
        let dir = tmp.path().join("case");
        write_cuboid(&dir, &spec, &source(), false).unwrap();
        let u = crate::openfoam::read_vector_field(&dir.join("0/U")).unwrap();
        assert_eq!(u.len(), 800);
        for (n, v) in u.iter().enumerate() {
            let i = n % 8;
            let x1 = (i as f64 + 0.5) * DEFAULT_CELL_SIZE;
            assert!((v[1] - x1).abs() < 1e-15 && v[0] == 0.0 && v[2] == 0.0);
        }
        assert_eq!(spec.cell_index(7, 9, 9), 799);
    }

    #[test]
    fn directional_viscosity_bound_is_reached_and_not_exceeded() {
        // Exact A4 of aligned fibers along x1, A = e1 e1: D:A4:D = D11^2,
        // tr(A D D) = D11^2 + D12^2 + D13^2.
        let eta = crate::numerics::material::pipes_viscosities(1.0, 0.1, 22.16);
        let c1 = eta.eta11 - 4.0 * eta.eta12 + eta.eta23;
        let c3 = eta.eta12 - eta.eta23;
        let mu = |d: [f64; 6]| {
            let [d11, d12, d13, d22, d23, d33] = d;
            let dd = d11 * d11 + d22 * d22 + d33 * d33 + 2.0 * (d12 * d12 + d13 * d13 + d23 * d23);
            let dtau = c1 * d11 * d11
                + 4.0 * c3 * (d11 * d11 + d12 * d12 + d13 * d13)
                + 2.0 * eta.eta23 * dd;
            dtau / (2.0 * dd)
        };
        let bound = max_directional_viscosity(&eta);
        let top = mu([2.0, 0.0, 0.0, -1.0, 0.0, -1.0]);
        assert!((top - bound).abs() < 1e-12 * bound, "{top} vs {bound}");
        let mut x: u64 = 12345;
        let mut rnd = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for _ in 0..10_000 {
            let mut d = [rnd(), rnd(), rnd(), rnd(), rnd(), 0.0];
            d[5] = -d[0] - d[3];
            assert!(mu(d) <= bound * (1.0 + 1e-12) && mu(d) > 0.0);
        }
        assert!((bound - 4.069).abs() < 0.001, "{bound}");
    }

    #[test]
    fn bad_settings() {
        let tmp = tempfile::tempdir().unwrap();
        let lib = fake_lib(tmp.path());
        let dir = tmp.path().join("case");
        let mut spec = CuboidSpec::paper(lib.clone());
        spec.end_time = 1.01;
        spec.dt = 0.025;
        let e = write_cuboid(&dir, &spec, &source(), false).unwrap_err();
        assert!(e.to_string().contains("whole number of steps"), "{e}");
        let mut spec = CuboidSpec::paper(lib.clone());
        spec.cells = [0, 1, 1];
        assert!(write_cuboid(&dir, &spec, &source(), false).is_err());
        let spec = CuboidSpec::paper(tmp.path().join("missing.so"));
        let e = write_cuboid(&dir, &spec, &source(), false).unwrap_err();
        assert!(e.to_string().contains("build-plugin.sh"), "{e}");
        let mut src = source();
        src.params.closure.name = ClosureKind::Hybrid;
        let e = write_cuboid(&dir, &CuboidSpec::paper(lib), &src, false).unwrap_err();
        assert!(e.to_string().contains("ibof5"), "{e}");
        assert!(!dir.exists());
    }
}
