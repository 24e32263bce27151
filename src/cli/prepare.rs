//! `foamfit prepare`: write OpenFOAM cases from a params.toml.

use super::parse_list;
use anyhow::{bail, Context, Result};
use clap::{Args, Subcommand};
use foamfit::openfoam::scene::common::{find_plugin_library, ParamsSource};
use foamfit::openfoam::scene::cuboid::{
    write_cuboid, CuboidSpec, Viscosity, WriteFormat, DEFAULT_CELL_SIZE, DEFAULT_NU, SOLVER,
};
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct PrepareArgs {
    #[command(subcommand)]
    pub case: PrepareCase,
}

#[derive(Subcommand, Debug)]
pub enum PrepareCase {
    /// The paper's simple-shear cuboid (Sect. 3.3.1): pimpleFoam with the fiberOrientation
    /// function object and (by default) the anisotropic viscosity.
    #[command(after_long_help = CUBOID_HELP)]
    Cuboid(CuboidArgs),
    /// The paper's injection-moulded plate with sprue, nozzle and screw chamber
    /// (Sect. 3.3.2): interFoam (VOF) filling with the plugin.
    Plate(prepare_plate::PlateArgs),
    /// The centre-gated disk (Bay & Tucker 1992): a wedge with a frozen Hele-Shaw flow,
    /// run to the steady orientation with scalarTransportFoam and the plugin.
    #[command(after_long_help = DISK_HELP)]
    Disk(prepare_disk::DiskArgs),
    /// The compare demo's slab (docs/compare.md): a fixed asymmetric channel flow, run
    /// with scalarTransportFoam and the plugin from the isotropic state.
    #[command(after_long_help = SLAB_HELP)]
    Slab(prepare_slab::SlabArgs),
}

#[path = "prepare_disk.rs"]
mod prepare_disk;
use prepare_disk::DISK_HELP;

#[path = "prepare_slab.rs"]
mod prepare_slab;
use prepare_slab::SLAB_HELP;

#[path = "prepare_plate.rs"]
mod prepare_plate;

#[derive(Args, Debug)]
pub struct CuboidArgs {
    /// Parameters file (params.toml): fiber, model (closure ibof5).
    #[arg(long)]
    pub params: PathBuf,
    /// Case directory to write.
    #[arg(long)]
    pub out: PathBuf,
    /// Replace an existing case that foamfit wrote (its .foamfit-manifest); refused when
    /// anything in it is neither foamfit's nor an OpenFOAM run's (the error names it).
    #[arg(long)]
    pub force: bool,
    /// Cells along x1 (shear gradient), x2 (flow), x3.
    #[arg(long, default_value = "8,10,10", allow_hyphen_values = true)]
    pub cells: String,
    /// Edge lengths in m 'L1,L2,L3'. [default: 1.75 mm per cell]
    #[arg(long, allow_hyphen_values = true)]
    pub size: Option<String>,
    /// End time in s (a whole number of steps).
    #[arg(long, default_value_t = 300.0, allow_hyphen_values = true)]
    pub end_time: f64,
    /// Time step in s (fixed).
    #[arg(long, default_value_t = 0.025, allow_hyphen_values = true)]
    pub dt: f64,
    /// Write interval in s (a whole number of steps). [default: 1, or the end time if shorter]
    #[arg(long, allow_hyphen_values = true)]
    pub write_interval: Option<f64>,
    /// Viscous stress: aniso (paper eqs. 9-11, fvOption anisotropicViscosity) or newtonian.
    #[arg(long, default_value = "aniso")]
    pub viscosity: Viscosity,
    /// Kinematic matrix viscosity in m2/s (1000 Pa s / 1000 kg/m3).
    #[arg(long, default_value_t = DEFAULT_NU, allow_hyphen_values = true)]
    pub nu: f64,
    /// Viscosity the solver treats implicitly with --viscosity aniso, m2/s (the fvOption
    /// adds the rest explicitly). [default: 1.1 x the largest directional viscosity of
    /// eqs. 10-11, which keeps the semi-implicit update stable]
    #[arg(long, allow_hyphen_values = true)]
    pub nu_implicit: Option<f64>,
    /// Shear rate G in 1/s: U = (0, G x1, 0).
    #[arg(long, default_value_t = 1.0, allow_hyphen_values = true)]
    pub shear_rate: f64,
    /// The plugin's projection onto physical states after each step: on or off
    /// (crosscheck integrates with the same setting).
    #[arg(long, default_value = "on")]
    pub projection: OnOff,
    /// The plugin's RK4 sub-steps of the orientation source, at most this strain dt|L|
    /// each (maxStrainPerSubstep; 0: off, the paper's one explicit Euler step per dt).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub max_strain_per_substep: f64,
    /// writeFormat of the results: ascii or binary.
    #[arg(long, default_value = "ascii")]
    pub format: WriteFormat,
    /// Compress the written fields (writeCompression on; v1912 compresses ASCII only).
    #[arg(long)]
    pub compress: bool,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum OnOff {
    On,
    Off,
}

const CUBOID_HELP: &str = "\
Writes blockMeshDict (one hex block), 0/U = (0, G x1, 0) (initial field and fixedValue on
the walls normal to x1, zeroGradient on the others, as in the paper), 0/p, 0/A =
diag(1,0,0), controlDict (pimpleFoam, fixed deltaT, the fiberOrientation function object
with the effective aspect ratio computed from params.toml), fvSchemes, fvSolution,
decomposeParDict, transportProperties, fvOptions (aniso) and foamfitParams.toml
(a copy of the parameters file). The plugin library is taken from $FOAMFIT_PLUGIN_DIR/lib
or else from this repository's build/of-plugin/lib.

Example (paper Fig. 8, ARD-RSC with Table 4's parameters):
  foamfit prepare cuboid --params of-cases/params/ard-rsc-table4.toml --out /tmp/cuboid
  foamfit run /tmp/cuboid
  foamfit crosscheck /tmp/cuboid --plot fig8.png";

pub fn run(args: PrepareArgs) -> Result<()> {
    match args.case {
        PrepareCase::Cuboid(a) => cuboid(a),
        PrepareCase::Plate(a) => prepare_plate::run(a),
        PrepareCase::Disk(a) => prepare_disk::run(a),
        PrepareCase::Slab(a) => prepare_slab::run(a),
    }
}

/// Bounds of `--cells` (the paper's cuboid has 8 x 10 x 10).
const MAX_CELLS_PER_AXIS: i64 = 10_000;
const MAX_CELLS: usize = 10_000_000;

fn cuboid(a: CuboidArgs) -> Result<()> {
    let signed: [i64; 3] = parse_list(&a.cells, "--cells")?;
    if let Some(i) = signed
        .iter()
        .position(|&n| !(1..=MAX_CELLS_PER_AXIS).contains(&n))
    {
        bail!(
            "--cells: item {} is {}, must be a whole number in 1..={MAX_CELLS_PER_AXIS}",
            i + 1,
            signed[i]
        );
    }
    let cells: [usize; 3] = signed.map(|n| n as usize);
    if cells.iter().product::<usize>() > MAX_CELLS {
        bail!("--cells: {cells:?} is more than {MAX_CELLS} cells");
    }
    let size: [f64; 3] = match &a.size {
        Some(s) => parse_list(s, "--size")?,
        // (in mm first: 50 * 1.75 / 1000 prints as 0.0875)
        None => cells.map(|n| n as f64 * (DEFAULT_CELL_SIZE * 1e3) / 1e3),
    };
    if !(a.dt.is_finite() && a.dt > 0.0) {
        bail!("--dt must be > 0, got {}", a.dt);
    }
    if !(a.end_time.is_finite() && a.end_time > 0.0) {
        bail!("--end-time must be > 0, got {}", a.end_time);
    }
    let interval = a.write_interval.unwrap_or(a.end_time.min(1.0));
    if !(interval.is_finite() && interval > 0.0) {
        bail!("--write-interval must be > 0, got {interval}");
    }
    let every = interval / a.dt;
    if (every - every.round()).abs() > 1e-6 * every.max(1.0) || every.round() < 1.0 {
        bail!(
            "--write-interval {interval} is not a whole number of steps of --dt {}",
            a.dt
        );
    }
    if a.compress && a.format == WriteFormat::Binary {
        eprintln!(
            "note: OpenFOAM v1912 ignores writeCompression for binary files (\"Disabled binary format compression\"); use --format ascii --compress for .gz files"
        );
    }
    let source = ParamsSource::load(&a.params)?;
    let lib = find_plugin_library()?;
    let spec = CuboidSpec {
        cells,
        size,
        shear_rate: a.shear_rate,
        end_time: a.end_time,
        dt: a.dt,
        write_every: every.round() as usize,
        viscosity: a.viscosity,
        nu_matrix: a.nu,
        nu_implicit: a.nu_implicit,
        projection: a.projection == OnOff::On,
        max_strain_per_substep: a.max_strain_per_substep,
        a0: source
            .params
            .initial
            .as_ref()
            .map(|i| i.a0)
            .unwrap_or([1.0, 0.0, 0.0, 0.0, 0.0, 0.0]),
        format: a.format,
        compress: a.compress,
        plugin_library: lib,
    };
    let s = write_cuboid(&a.out, &spec, &source, a.force)
        .with_context(|| format!("prepare cuboid {}", a.out.display()))?;
    eprintln!(
        "foamfit prepare cuboid: {} {} ({} cells {}x{}x{}, {} m x {} m x {} m), {SOLVER}, {} steps of {} s to {} s, written every {} steps ({}{})",
        if s.replaced { "replaced" } else { "wrote" },
        s.dir.display(),
        s.n_cells,
        cells[0],
        cells[1],
        cells[2],
        size[0],
        size[1],
        size[2],
        s.n_steps,
        spec.dt,
        s.n_steps as f64 * spec.dt,
        spec.write_every,
        spec.format.name(),
        if spec.compress { ", compressed" } else { "" }
    );
    eprintln!(
        "  model {} with aspect ratio {:.6} ({} of the geometric {}), {}, projection {}",
        s.spec.kind,
        s.spec.aspect_ratio,
        s.equivalent,
        s.geometric_aspect_ratio,
        s.spec.parameter_summary(),
        if spec.projection { "on" } else { "off" }
    );
    if spec.max_strain_per_substep > 0.0 {
        eprintln!(
            "  RK4 sub-steps of the source: maxStrainPerSubstep {} ({} sub-steps per step at shear rate {})",
            spec.max_strain_per_substep,
            ((spec.dt * spec.shear_rate / spec.max_strain_per_substep) * (1.0 - 1e-9))
                .ceil()
                .max(1.0),
            spec.shear_rate
        );
    }
    eprintln!(
        "  viscosity {}: nu_M {} m2/s, implicit nu {} m2/s{}; shear rate {} 1/s",
        spec.viscosity.name(),
        spec.nu_matrix,
        s.nu_implicit,
        match (spec.viscosity, s.volume_fraction) {
            (Viscosity::Anisotropic, Some(phi)) => format!(
                " ({}; fvOption with phi {phi}, r {})",
                if spec.nu_implicit.is_some() {
                    "--nu-implicit"
                } else {
                    "1.1 x the largest directional viscosity"
                },
                s.geometric_aspect_ratio
            ),
            _ => String::new(),
        },
        spec.shear_rate
    );
    eprintln!(
        "  plugin {}; parameters copied to foamfitParams.toml (sha256 {})",
        spec.plugin_library.display(),
        s.params_sha256
    );
    eprintln!("  next: foamfit run {}", s.dir.display());
    Ok(())
}
