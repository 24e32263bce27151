//! The injection-moulded plate of the paper (Sect. 3.3.2): plate, central sprue, nozzle
//! and part of the screw chamber, filled by VOF (`interFoam`) with the plugin's
//! orientation transport (`fiberOrientation`) and anisotropic viscosity
//! (`anisotropicViscosity` with `phase alpha.melt`).
//!
//! * [`scene`]: the scene file (dimensions, CT positions; documented assumptions) and the
//!   resolution presets;
//! * [`mesh`]: the blockMesh block structure (O-grids joined to the plate blocks);
//! * [`material`], [`presets`]: the material file and the paper's four parameter sets;
//! * [`write_plate_case`]: the whole case directory, one function per file in `system`,
//!   `constant` and `fields` (`0/`).
//!
//! What is modelled: non-isothermal, curing filling (energy eq. 8 with viscous heating,
//! Kamal-Sourour, Castro-Macosko; plugin parts `thermosetEnergy` and `castroMacosko`),
//! or isothermal with a constant matrix viscosity (`thermal: None`); see `docs/plate.md`.

mod constant;
mod fields;
pub mod material;
pub mod mesh;
pub mod presets;
pub mod scene;
mod system;

use std::fs;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::fsutil::write_atomic;
use crate::numerics::model::ModelSpec;
use crate::numerics::params::Params;
use crate::openfoam::format::dict::{Dict, FoamFileWriter, Value};
use crate::openfoam::scene::case_dir::write_case_dir;

pub use material::{
    AirToml, CastroMacoskoToml, KamalSourourToml, Material, MaterialFiber, MaterialMelt,
    ThermalToml, ThermosetMaterial, DEFAULT_MATERIAL,
};
pub use mesh::{Part, PatchKind, PlateMesh, Symmetry};
pub use presets::ModelPreset;
pub use scene::{MeshSpec, Resolution, Scene};

use crate::openfoam::scene::common::{find_plugin_library, PLUGIN_LIBRARY};
/// Flow Courant number limit (creeping flow, implicit momentum: may exceed 1). Where the
/// melt has filled the sprue foot the flow's Courant number, not the interface's, set the
/// step: at 2, 1,440 steps for the quick (quarter, 5 across) fill; at 10, 434 steps and
/// the interface Courant number limits from then on (30: 394 steps). The orientation
/// keeps its accuracy through [`MAX_ORIENTATION_COURANT`] (docs/plate.md).
pub const MAX_CO: f64 = 10.0;
/// The orientation's Courant number limit per sub-cycle (the plugin's `maxCourant`): with
/// the flow frozen over the step, each orientation field is advanced in
/// `ceil(Co / 2)` cycles. Measured on the quick fill at flow maxCo 10: without cycles A
/// differs from the maxCo 2 run by up to 0.035 (core A22 at CT1), with cycles at 2 by at
/// most 0.006, for 2.4x less CPU than the maxCo 2 run.
pub const MAX_ORIENTATION_COURANT: f64 = 2.0;
/// Interface Courant number limit per time step, with semi-implicit MULES
/// (`MULESCorr yes`: a bounded implicit upwind predictor, then the limited explicit
/// correction). Explicit MULES at 0.5 was 3.8x slower (dt 4.8e-4 s against 1.8e-3 s);
/// explicit MULES sub-cycled 4 times at 1.5 went unbounded when the flow changed within a
/// step (the front reaching the side walls, 0.87 s at 50 cm^3/s) and the run blew up.
pub const MAX_ALPHA_CO: f64 = 1.5;
/// Orientation ODE sub-stepping in the plugin: RK4 sub-steps with |L| h at most this.
pub const MAX_STRAIN_PER_SUBSTEP: f64 = 0.25;
/// Initial-residual tolerance of the outer (PIMPLE) iterations on U and p_rgh.
pub const OUTER_TOLERANCE: f64 = 1e-3;
/// Under-relaxation of p_rgh (field) and U (equation) in every outer iteration, the
/// last one included.
pub const P_RELAXATION: f64 = 0.5;
pub const U_RELAXATION: f64 = 0.8;
/// Melt matrix viscosity over the pseudo-air's viscosity.
pub const AIR_VISCOSITY_RATIO: f64 = 100.0;
/// The record of what `prepare plate` wrote, in the case directory.
pub const RECORD_FILE: &str = "foamfit-plate.toml";
/// The VOF solver.
pub const SOLVER: &str = "interFoam";

#[derive(Debug, thiserror::Error)]
pub enum PlateError {
    #[error("{}: {source}", .path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{}: {message}", .path.display())]
    Scene { path: PathBuf, message: String },
    #[error("{}: {message}", .path.display())]
    Material { path: PathBuf, message: String },
    #[error("parameters: {0}")]
    Params(String),
    /// The case directory's policy ([`crate::openfoam::scene::case_dir`]).
    #[error(transparent)]
    Dir(#[from] crate::openfoam::scene::case_dir::CaseDirError),
    #[error("{0}")]
    Invalid(String),
    #[error(transparent)]
    Foam(#[from] crate::openfoam::FoamError),
}

/// The member of `all` whose `name` is `s`; the error lists the names (the `FromStr` of
/// the command-line presets, [`ModelPreset`] and [`Resolution`]).
pub(crate) fn by_name<T: Copy>(
    s: &str,
    all: &[T],
    name: impl Fn(T) -> &'static str,
) -> Result<T, String> {
    all.iter().copied().find(|&t| name(t) == s).ok_or_else(|| {
        let names: Vec<&str> = all.iter().map(|&t| name(t)).collect();
        format!("'{s}': expected one of {}", names.join(", "))
    })
}

pub(crate) fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> PlateError + '_ {
    move |source| PlateError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Everything `write_plate_case` needs.
#[derive(Debug, Clone)]
pub struct PlateCase {
    pub scene: Scene,
    pub resolution: Resolution,
    /// The cell counts and sizes: `resolution.spec()`, or that with changes
    /// (`--cells-across`, `--cell-size`).
    pub mesh: MeshSpec,
    /// The meshed part (full, half or quarter plate with symmetry planes).
    pub symmetry: Symmetry,
    pub material: Material,
    pub params: Params,
    /// Label of where the parameters came from (preset name or file).
    pub params_source: String,
    /// Volume flow at the inlet in cm^3/s (paper Table 1: 50 or 75).
    pub speed_cm3_s: f64,
    /// Stop after this fraction of the filling time (1 = fill completely, plus the
    /// scene's fill margin); < 1 for short test runs.
    pub fill_fraction: f64,
    /// Plugin library to load (absolute path), or None for the bare name on
    /// LD_LIBRARY_PATH.
    pub plugin: Option<PathBuf>,
    /// Add the anisotropic viscosity fvOption (else Newtonian matrix viscosity).
    pub anisotropic: bool,
    /// Non-isothermal, curing run (energy eq. 8 with viscous heating, Kamal-Sourour,
    /// Castro-Macosko); None: isothermal with the material's constant viscosity.
    pub thermal: Option<ThermosetMaterial>,
    /// Further orientation models transported on the same flow (fields `A_<name>`,
    /// not fed back into the viscosity): several models from one run.
    pub passive: Vec<(String, Params)>,
}

/// What was written (also saved as `foamfit-plate.toml` in the case).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlateRecord {
    pub resolution: String,
    /// The meshed part; `speed_cm3_s`, `cavity_volume` and `initial_melt_volume` are the
    /// whole part's, the mesh holds `symmetry.fraction()` of them.
    #[serde(default)]
    pub symmetry: Symmetry,
    /// The cell counts and sizes used.
    #[serde(default)]
    pub mesh: Option<MeshSpec>,
    pub n_cells: usize,
    pub cells_per_part: Vec<(String, usize)>,
    pub speed_cm3_s: f64,
    /// m^3
    pub cavity_volume: f64,
    /// m^3 of melt at t = 0 (nozzle, head, chamber)
    pub initial_melt_volume: f64,
    /// s: cavity volume / flow rate
    pub fill_time: f64,
    pub end_time: f64,
    pub write_interval: f64,
    pub model: String,
    pub params_source: String,
    pub anisotropic: bool,
    /// Non-isothermal, curing run (energy, Kamal-Sourour, Castro-Macosko melt viscosity).
    #[serde(default)]
    pub thermal: bool,
    /// Kinematic matrix viscosity in m2/s: the melt's constant one when isothermal; with
    /// `thermal`, the material's reference value only (the run's is Castro-Macosko's).
    pub nu_matrix: f64,
    /// Kinematic viscosity the solver treats implicitly, m2/s (isothermal runs).
    pub nu_implicit: f64,
    /// `nu_implicit / nu_matrix`: with `thermal`, the solver's viscosity is this factor x
    /// the cellwise Castro-Macosko `nuMatrix` ([`crate::openfoam::plugin::implicit_viscosity`]: 1.1 x the
    /// largest effective viscosity of eqs. 9-11).
    #[serde(default)]
    pub implicit_factor: f64,
    pub density: f64,
    /// Passive orientation fields (name, model) besides the coupled `A`.
    #[serde(default)]
    pub passive_fields: Vec<(String, String)>,
    /// Sample points (m) of each set, in the order of the sets function object.
    pub sets: Vec<(String, Vec<[f64; 3]>)>,
}

/// The plugin library: `$FOAMFIT_PLUGIN_DIR/lib/libfoamfitFiber.so`, else the build folder
/// of this source tree. None if neither exists.
pub fn find_plugin() -> Option<PathBuf> {
    find_plugin_library().ok()
}

/// Sample points of the sets function object (m).
pub fn sample_sets(
    scene: &Scene,
    mesh: &MeshSpec,
    symmetry: Symmetry,
) -> Vec<(String, Vec<[f64; 3]>)> {
    let mm = 1e-3;
    // On a symmetry plane the points would lie on boundary faces, where the sets'
    // cell search may miss them: 1 um into the meshed part.
    let y_in = if symmetry == Symmetry::Full {
        0.0
    } else {
        1e-3
    };
    let h = scene.plate.thickness;
    let centres = mesh.thickness_centres(h);
    let through = |ct: [f64; 2]| -> Vec<[f64; 3]> {
        // Cell-centre heights, from the sprue-side surface (x3 = 0) down.
        centres
            .iter()
            .map(|d| [ct[0] * mm, (ct[1] + y_in) * mm, -d * mm])
            .collect()
    };
    let end = scene.sampling.ct2[0];
    let steps = (end / scene.sampling.flow_path_step).floor() as usize;
    let along = |z: f64| -> Vec<[f64; 3]> {
        (0..=steps)
            .map(|i| {
                [
                    i as f64 * scene.sampling.flow_path_step * mm,
                    y_in * mm,
                    z * mm,
                ]
            })
            .collect()
    };
    vec![
        ("CT1".into(), through(scene.sampling.ct1)),
        ("CT2".into(), through(scene.sampling.ct2)),
        ("surface".into(), along(-centres[0])),
        ("midplane".into(), along(-0.5 * h)),
    ]
}

pub(super) fn write(w: FoamFileWriter, path: &Path) -> Result<(), PlateError> {
    w.write(path)?;
    Ok(())
}

pub(super) fn banner(what: &str) -> String {
    format!(
        "foamfit plate case (paper Sect. 3.3.2): {what}\nWritten by foamfit {}; regenerate with `foamfit prepare plate` rather than edit.",
        env!("CARGO_PKG_VERSION")
    )
}

pub(super) fn dictionary(object: &str, location: &str, body: Dict) -> FoamFileWriter {
    FoamFileWriter::new("dictionary", object)
        .location(location)
        .banner(banner(object))
        .body(body)
}

pub(super) fn patch(ty: &str) -> Dict {
    Dict::new().entry("type", Value::word(ty))
}

/// What the writers share: the checked models and the quantities derived from the case.
pub(crate) struct Setup<'a> {
    case: &'a PlateCase,
    /// The coupled model (field `A`).
    spec: ModelSpec,
    /// The passive models: (field `A_<name>`, model).
    passive_specs: Vec<(String, ModelSpec)>,
    mesh: PlateMesh,
    sets: Vec<(String, Vec<[f64; 3]>)>,
    /// Inlet volume flow, m3/s.
    q: f64,
    /// Cavity volume, m3.
    cavity: f64,
    fill_time: f64,
    end_time: f64,
    write_interval: f64,
    rho: f64,
    /// Matrix kinematic viscosity, m2/s.
    nu_m: f64,
    /// Fiber volume fraction and geometric aspect ratio (eq. 11).
    phi: f64,
    r_geom: f64,
    /// The viscosity the solver treats implicitly, m2/s.
    nu_impl: f64,
    /// The implicit factor k: solver viscosity over matrix viscosity (>= 1), the same
    /// number in castroMacosko, anisotropicViscosity and thermosetEnergy.
    implicit_factor: f64,
    /// The plugin library as `libs` names it.
    lib: String,
}

impl<'a> Setup<'a> {
    /// Checks the case and derives what the files need.
    fn new(case: &'a PlateCase) -> Result<Setup<'a>, PlateError> {
        case.scene
            .validate()
            .map_err(|m| PlateError::Invalid(format!("scene: {m}")))?;
        // The library's callers get the CLI's range check too (1e300 would give a fill
        // time of 0.000 s).
        crate::numerics::limits::speed_cm3_s("speed", case.speed_cm3_s)
            .map_err(PlateError::Invalid)?;
        if !(case.fill_fraction > 0.0 && case.fill_fraction <= 1.0) {
            return Err(PlateError::Invalid(format!(
                "fill fraction must be in (0, 1], got {}",
                case.fill_fraction
            )));
        }
        let spec: ModelSpec = case
            .params
            .model_spec()
            .map_err(|e| PlateError::Params(e.to_string()))?;
        if case.params.closure.name != crate::numerics::closure::ClosureKind::Ibof5 {
            return Err(PlateError::Params(
                "closure: the OpenFOAM plugin implements only ibof5".into(),
            ));
        }
        let mut passive_specs = Vec::new();
        for (name, params) in &case.passive {
            let s = params
                .model_spec()
                .map_err(|e| PlateError::Params(format!("{name}: {e}")))?;
            passive_specs.push((format!("A_{name}"), s));
        }
        let mspec = case.mesh;
        mspec
            .validate()
            .map_err(|m| PlateError::Invalid(format!("mesh: {m}")))?;
        let mesh = PlateMesh::build(&case.scene, &mspec, case.symmetry);
        let scene = &case.scene;
        let q = case.speed_cm3_s * 1e-6; // m3/s, the whole part
        let cavity = scene.cavity_volume() * 1e-9;
        let fill_time = cavity / q;
        let end_time = fill_time * (1.0 + scene.sampling.fill_margin) * case.fill_fraction;
        let write_interval = end_time / scene.sampling.n_times as f64;
        let rho = case.material.melt.density;
        let nu_m = case.material.melt.viscosity / rho;
        let phi = case
            .params
            .fiber
            .volume_fraction
            .unwrap_or(case.material.fiber.volume_fraction);
        let r_geom = case.params.fiber.aspect_ratio;
        let nu_impl = if case.anisotropic {
            crate::openfoam::plugin::implicit_viscosity(
                case.params.fiber.viscosity_form,
                nu_m,
                phi,
                r_geom,
            )
        } else {
            nu_m
        };
        // The implicit factor k: solver viscosity over matrix viscosity (>= 1), the same
        // number in castroMacosko, anisotropicViscosity and thermosetEnergy.
        let implicit_factor = nu_impl / nu_m;
        let lib = match &case.plugin {
            Some(p) => p.display().to_string(),
            None => PLUGIN_LIBRARY.to_string(),
        };

        let sets = sample_sets(scene, &mspec, case.symmetry);
        Ok(Setup {
            case,
            spec,
            passive_specs,
            mesh,
            sets,
            q,
            cavity,
            fill_time,
            end_time,
            write_interval,
            rho,
            nu_m,
            phi,
            r_geom,
            nu_impl,
            implicit_factor,
            lib,
        })
    }
}

/// Writes the case to `out` (which must be absent or empty, or an OpenFOAM case with
/// `force`, under [`crate::openfoam::scene::case_dir`]'s policy: built beside and renamed into place).
/// Returns the record.
pub fn write_plate_case(
    case: &PlateCase,
    out: &Path,
    force: bool,
) -> Result<PlateRecord, PlateError> {
    let s = Setup::new(case)?;
    let mut record = None;
    write_case_dir(out, force, |out: &Path| {
        for d in ["system", "constant", "0"] {
            fs::create_dir_all(out.join(d)).map_err(io_err(out))?;
        }
        system::block_mesh_dict(&s, out)?;
        system::control_dict(&s, out)?;
        system::fv_schemes(&s, out)?;
        system::fv_solution(out)?;
        system::decompose_par_dict(out)?;
        constant::transport_properties(&s, out)?;
        constant::turbulence_properties(out)?;
        constant::gravity(out)?;
        constant::fv_options(&s, out)?;
        fields::alpha(&s, out)?;
        fields::velocity(&s, out)?;
        fields::pressure(&s, out)?;
        for name in
            std::iter::once("A".to_string()).chain(s.passive_specs.iter().map(|(f, _)| f.clone()))
        {
            fields::orientation(&s, &name, out)?;
        }
        if let Some(th) = &case.thermal {
            fields::temperature(&s, th, out)?;
            fields::cure(&s, out)?;
        }
        write_record(&s, out).map(|r| record = Some(r))
    })?;
    record.ok_or_else(|| PlateError::Invalid("the case writer returned no record".into()))
}

/// `foamfit-plate.toml` (the record), `params.toml` and `scene.toml`.
fn write_record(s: &Setup, out: &Path) -> Result<PlateRecord, PlateError> {
    let (case, mesh, scene) = (s.case, &s.mesh, &s.case.scene);
    let initial_melt_volume = initial_melt_volume(scene);
    let record = PlateRecord {
        resolution: case.resolution.name().into(),
        symmetry: case.symmetry,
        mesh: Some(case.mesh),
        n_cells: mesh.n_cells(),
        cells_per_part: mesh
            .cells_per_part()
            .into_iter()
            .map(|(p, n)| (p.name().to_string(), n))
            .collect(),
        speed_cm3_s: case.speed_cm3_s,
        cavity_volume: s.cavity,
        initial_melt_volume,
        fill_time: s.fill_time,
        end_time: s.end_time,
        write_interval: s.write_interval,
        model: s.spec.kind.name().into(),
        params_source: case.params_source.clone(),
        anisotropic: case.anisotropic,
        thermal: case.thermal.is_some(),
        nu_matrix: s.nu_m,
        nu_implicit: s.nu_impl,
        implicit_factor: s.implicit_factor,
        density: s.rho,
        passive_fields: s
            .passive_specs
            .iter()
            .map(|(f, m)| (f.clone(), m.kind.name().to_string()))
            .collect(),
        sets: s.sets.clone(),
    };
    let mut text =
        String::from("# What `foamfit prepare plate` wrote (read by tests and post-processing).\n");
    text.push_str(
        &toml::to_string_pretty(&record).map_err(|e| PlateError::Invalid(e.to_string()))?,
    );
    write_atomic(&out.join(RECORD_FILE), text.as_bytes()).map_err(io_err(out))?;
    case.params
        .save(
            &out.join("params.toml"),
            "Orientation model of this plate case",
        )
        .map_err(io_err(out))?;
    write_atomic(
        &out.join("scene.toml"),
        toml::to_string_pretty(scene)
            .map_err(|e| PlateError::Invalid(e.to_string()))?
            .as_bytes(),
    )
    .map_err(io_err(out))?;
    Ok(record)
}

/// Volume of the round parts upstream of the sprue (melt at t = 0), m^3. The blockMesh
/// O-grid approximates each circle; this is the exact (cylinder/cone) volume.
pub fn initial_melt_volume(s: &Scene) -> f64 {
    let pi = std::f64::consts::PI;
    let rn = s.nozzle.diameter / 2.0;
    let rc = s.chamber.diameter / 2.0;
    let bore = pi * rn * rn * s.nozzle.length;
    let head = pi / 3.0 * s.nozzle.head_length * (rn * rn + rn * rc + rc * rc);
    let chamber = pi * rc * rc * s.chamber.length;
    (bore + head + chamber) * 1e-9
}
