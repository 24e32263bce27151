//! `foamfit prepare plate`: the injection-moulded plate of the paper (Sect. 3.3.2).

use anyhow::{bail, Context, Result};
use clap::Args;
use foamfit::numerics::params::Params;
use foamfit::openfoam::scene::common::PLUGIN_DIR_ENV;
use foamfit::openfoam::scene::plate::{
    find_plugin, write_plate_case, Material, ModelPreset, PlateCase, Resolution, Scene, Symmetry,
};
use std::path::PathBuf;

/// Cell count of the paper's mesh (Sect. 3.3.2).
const PAPER_CELLS: usize = 313_088;

#[derive(Args, Debug)]
#[command(after_long_help = PLATE_HELP)]
pub struct PlateArgs {
    /// Inlet volume flow in cm^3/s (paper Table 1: 50 or 75).
    #[arg(long, allow_hyphen_values = true)]
    pub speed: f64,
    /// Orientation model from a params.toml (fiber, model; closure ibof5).
    #[arg(long, conflicts_with = "preset")]
    pub params: Option<PathBuf>,
    /// One of the four models the paper compares (Sect. 4.3): ft-bay (Folgar-Tucker, C_I
    /// from Bay, eq. 14: 0.0038, Table 3), ft-fitted (C_I fitted to the SPH results:
    /// 0.0010), ard-rsc-pt (Phelps and Tucker's parameters), ard-rsc-fitted (Table 4).
    /// [default: ft-bay]
    #[arg(long)]
    pub preset: Option<ModelPreset>,
    /// Mesh resolution: quick (5 across, CI), standard (11 across, the paper's thickness
    /// resolution), fine (17 across, 6 x 4.5 mm: the mesh of data/plate-reference), coarse,
    /// medium, paper (the paper's in-plane and thickness resolution).
    #[arg(long, default_value = "standard")]
    pub resolution: Resolution,
    /// Cells across the plate thickness (odd: one centre on the midplane), instead of
    /// the resolution preset's.
    #[arg(long)]
    pub cells_across: Option<usize>,
    /// Thickness of the plate's wall cells over its midplane cell (a geometric
    /// progression from each wall): > 1 refines the core, where the A11 dip is narrow;
    /// < 1 the shells. [default: 1, uniform]
    #[arg(long, allow_hyphen_values = true)]
    pub thickness_grading: Option<f64>,
    /// In-plane cell size of the plate in mm, `DX` or `DX,DY`, instead of the preset's.
    #[arg(long, value_delimiter = ',', num_args = 1..=2)]
    pub cell_size: Vec<f64>,
    /// Meshed part: full, half (x2 >= 0, symmetry plane x2 = 0 through CT1/CT2) or
    /// quarter (x1, x2 >= 0); the sprue is on the plate's centre, so all three describe
    /// the same flow.
    #[arg(long, default_value = "quarter")]
    pub symmetry: Symmetry,
    /// Scene file (dimensions, CT positions). [default: of-cases/scenes/plate.toml]
    #[arg(long)]
    pub scene: Option<PathBuf>,
    /// Material file. [default: data/materials/phenolic-gf20.toml]
    #[arg(long)]
    pub material: Option<PathBuf>,
    /// Newtonian matrix only (no anisotropicViscosity fvOption).
    #[arg(long)]
    pub newtonian: bool,
    /// How eq. 11 feeds eq. 10 in the anisotropic viscosity: printed (the paper's),
    /// consistent (eta11 + 3 eta_M: the Newtonian limit at phi -> 0) or dinh-armstrong
    /// (Moldflow's form); instead of --params' [fiber] viscosity_form (default printed).
    #[arg(long)]
    pub viscosity_form: Option<foamfit::numerics::material::ViscosityForm>,
    /// Isothermal run with the material's constant viscosity (no energy equation, no
    /// cure, no Castro-Macosko).
    #[arg(long)]
    pub isothermal: bool,
    /// Also transport these presets' orientation on the same flow (ft-bay, ft-fitted,
    /// ard-rsc-pt, ard-rsc-fitted; fields A_<name>,
    /// e.g. A_ftFitted; not fed back into the viscosity), comma separated or repeated:
    /// several models from one run for `foamfit compare --field`.
    #[arg(long = "also-preset", value_delimiter = ',')]
    pub also_presets: Vec<ModelPreset>,
    /// Also transport the models of these params.toml files on the same flow (e.g. the
    /// output of `foamfit fit`), comma separated or repeated: field A_<file stem in
    /// camelCase> (fit/ard-rsc.toml: A_ardRsc), not fed back into the viscosity.
    #[arg(long = "also-params", value_delimiter = ',')]
    pub also_params: Vec<PathBuf>,
    /// Stop after this fraction of the filling time (short test runs).
    #[arg(long, default_value_t = 1.0, allow_hyphen_values = true)]
    pub fill_fraction: f64,
    /// Case directory to write.
    #[arg(long)]
    pub out: PathBuf,
    /// Replace an existing case that foamfit wrote (its .foamfit-manifest); refused when
    /// anything in it is neither foamfit's nor an OpenFOAM run's (the error names it).
    #[arg(long)]
    pub force: bool,
}

const PLATE_HELP: &str = "\
Writes an interFoam (VOF) case: blockMeshDict (O-grids for sprue, nozzle and screw
chamber joined to the plate blocks), 0/alpha.melt (melt in nozzle and chamber at t = 0),
0/U (flowRateInletVelocity), 0/p_rgh, 0/A (quasi-isotropic), the fiberOrientation
function object, the anisotropicViscosity fvOption (phase alpha.melt), and a sets
function object sampling A at CT1, CT2 and along the flow path (surface row, midplane).
Non-isothermal by default (paper Sect. 3.3.2): 0/T and 0/cure, the thermosetEnergy
function object (eq. 8 with viscous heating and the Kamal-Sourour exotherm) and the
castroMacosko matrix viscosity (T, shear rate, cure); --isothermal uses the material's
constant viscosity instead (docs/plate.md).

Example:
  foamfit prepare plate --speed 50 --preset ard-rsc-fitted --resolution coarse --out plate50
  foamfit run plate50 --np 2";

pub fn run(args: PlateArgs) -> Result<()> {
    let scene = match &args.scene {
        Some(p) => Scene::load(p)?,
        None => Scene::default(),
    };
    let material_path = args
        .material
        .clone()
        .unwrap_or_else(|| PathBuf::from("data/materials/phenolic-gf20.toml"));
    let material = match &args.material {
        Some(p) => Material::load(p)?,
        None => Material::default_material(),
    };
    let thermal = if args.isothermal {
        None
    } else {
        Some(material.thermoset(&material_path)?)
    };
    let (mut params, source) = match (&args.params, args.preset) {
        (Some(p), _) => (Params::load(p)?, format!("file {}", p.display())),
        (None, Some(preset)) => (
            preset.params(&material),
            format!("preset {}", preset_name(preset)),
        ),
        (None, None) => (
            ModelPreset::FtBay.params(&material),
            "preset ft-bay".to_string(),
        ),
    };
    if let Some(form) = args.viscosity_form {
        params.fiber.viscosity_form = form;
    }
    foamfit::numerics::limits::speed_cm3_s("--speed", args.speed).map_err(anyhow::Error::msg)?;
    let mut mesh = args.resolution.spec();
    if let Some(n) = args.cells_across {
        mesh.n_thickness = n;
    }
    if let Some(g) = args.thickness_grading {
        mesh.thickness_grading = g;
    }
    match args.cell_size[..] {
        [] => {}
        [d] => (mesh.dx, mesh.dy) = (d, d),
        [dx, dy] => (mesh.dx, mesh.dy) = (dx, dy),
        _ => bail!("--cell-size: DX or DX,DY in mm"),
    }
    mesh.validate()
        .map_err(|m| anyhow::anyhow!("--cells-across/--cell-size/--thickness-grading: {m}"))?;
    let plugin = find_plugin();
    if plugin.is_none() {
        eprintln!(
            "warning: plugin library not found (scripts/build-plugin.sh, or {PLUGIN_DIR_ENV}); \
             the case loads libfoamfitFiber.so from LD_LIBRARY_PATH"
        );
    }
    let material_for_passive = material.clone();
    let case = PlateCase {
        scene,
        resolution: args.resolution,
        mesh,
        symmetry: args.symmetry,
        material,
        params,
        params_source: source,
        speed_cm3_s: args.speed,
        fill_fraction: args.fill_fraction,
        plugin,
        anisotropic: !args.newtonian,
        thermal,
        passive: {
            // Each preset once, and not the coupled one again.
            let mut seen: Vec<ModelPreset> = args.preset.into_iter().collect();
            let mut v = Vec::new();
            for p in &args.also_presets {
                if !seen.contains(p) {
                    seen.push(*p);
                    v.push((p.field_name().to_string(), p.params(&material_for_passive)));
                }
            }
            for path in &args.also_params {
                let name = passive_field_name(path)?;
                if v.iter().any(|(n, _)| *n == name) {
                    bail!(
                        "--also-params {}: field A_{name} is already taken (another preset or file)",
                        path.display()
                    );
                }
                v.push((name, Params::load(path)?));
            }
            v
        },
    };
    let rec = write_plate_case(&case, &args.out, args.force)
        .with_context(|| format!("cannot write the plate case {}", args.out.display()))?;
    let parts: Vec<String> = rec
        .cells_per_part
        .iter()
        .map(|(p, n)| format!("{p} {n}"))
        .collect();
    println!(
        "wrote {} ({} cells: {}; the paper's mesh has {PAPER_CELLS}); fill time {:.3} s at {} cm^3/s, end time {:.3} s",
        args.out.display(),
        rec.n_cells,
        parts.join(", "),
        rec.fill_time,
        rec.speed_cm3_s,
        rec.end_time
    );
    Ok(())
}

fn preset_name(p: ModelPreset) -> &'static str {
    p.cli_name()
}

/// The field suffix of an `--also-params` file: its stem in camelCase, letters and digits
/// only (`fit/ard-rsc.toml` -> `ardRsc`), as OpenFOAM words and `foamfit compare --field`
/// want them.
fn passive_field_name(path: &std::path::Path) -> Result<String> {
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let mut name = String::new();
    let mut upper = false;
    for c in stem.chars() {
        if c.is_ascii_alphanumeric() {
            if upper && !name.is_empty() {
                name.push(c.to_ascii_uppercase());
            } else {
                name.push(c);
            }
            upper = false;
        } else {
            upper = true;
        }
    }
    if !name.starts_with(|c: char| c.is_ascii_alphabetic()) {
        bail!(
            "--also-params {}: the file name must start with a letter (it names the field A_<stem>)",
            path.display()
        );
    }
    Ok(name)
}
