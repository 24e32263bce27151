//! `foamfit prepare disk`.

use super::parse_list;
use anyhow::{Context, Result};
use clap::Args;
use foamfit::openfoam::scene::common::{find_plugin_library, ParamsSource};
use foamfit::openfoam::scene::disk::{write_disk, DiskSpec, DivScheme, DISK_SOLVER, DT_FACTOR};
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct DiskArgs {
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
    /// Cells along the radius.
    #[arg(long, default_value_t = 100)]
    pub cells_radial: usize,
    /// Cells across the gap.
    #[arg(long, default_value_t = 21)]
    pub cells_gap: usize,
    /// Advection scheme of A: upwind, linearUpwind, limitedLinear, vanLeer, or an
    /// OpenFOAM scheme as written after Gauss (e.g. 'LUST grad(A)').
    #[arg(long, default_value = "upwind")]
    pub div_scheme: DivScheme,
    /// Inlet (gate) radius, m.
    #[arg(long, default_value_t = 0.01, allow_hyphen_values = true)]
    pub r_inner: f64,
    /// Outer radius, m.
    #[arg(long, default_value_t = 0.12, allow_hyphen_values = true)]
    pub r_outer: f64,
    /// Gap (thickness 2b), m.
    #[arg(long, default_value_t = 3e-3, allow_hyphen_values = true)]
    pub gap: f64,
    /// Flow rate of the whole disk, m3/s (A does not depend on it).
    #[arg(long, default_value_t = 1.34774e-4, allow_hyphen_values = true)]
    pub flow_rate: f64,
    /// Orientation at the inlet 'A11,A12,A13,A22,A23,A33'. [default: I/3]
    #[arg(long, allow_hyphen_values = true)]
    pub a_inlet: Option<String>,
    /// Wedge angle, degrees.
    #[arg(long, default_value_t = 5.0, allow_hyphen_values = true)]
    pub wedge: f64,
    /// The plugin's RK4 sub-steps of the source, at most this strain dt|L| each
    /// (0: off, one explicit step per pseudo time step).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub max_strain_per_substep: f64,
    /// Pseudo time step, s. [default: 0.8 / max |L| over the cell centres]
    #[arg(long, allow_hyphen_values = true)]
    pub dt: Option<f64>,
    /// Largest number of pseudo time steps.
    #[arg(long, default_value_t = 20_000)]
    pub max_steps: usize,
    /// Write every this many steps (and at the steady state).
    #[arg(long, default_value_t = 500)]
    pub write_every: usize,
    /// Steady state: the initial residual of the A equation below this (runTimeControl).
    #[arg(long, default_value_t = 1e-10, allow_hyphen_values = true)]
    pub steady_residual: f64,
}

pub const DISK_HELP: &str = "\
Writes a wedge of the centre-gated disk (one cell around, symmetric about x1, so the cell
centres lie at x2 = 0: x1 radial, x2 hoop, x3 across the gap), the Hele-Shaw velocity
u_r = 3Q/(8 pi r b)(1 - x3^2/b^2) at the cell centres (0/U) and its exact face fluxes
(0/phi), A = a-inlet at the inlet, and scalarTransportFoam with the fiberOrientation
function object, which marches A in pseudo-time to the steady state (a runTimeControl
function object stops the run when the initial residual of the A equation is below
--steady-residual). The velocity gradient the plugin uses is fvc::grad(U), as in the plate.

Example (FT, C_I 0.01; Bay & Tucker's disk):
  foamfit prepare disk --params of-cases/params/ft-ci0.01.toml --out /tmp/disk
  foamfit run /tmp/disk
  foamfit crosscheck /tmp/disk --plot disk.png";

pub fn run(a: DiskArgs) -> Result<()> {
    let source = ParamsSource::load(&a.params)?;
    let lib = find_plugin_library()?;
    let mut spec = DiskSpec::bay_tucker(a.cells_radial, a.cells_gap, lib);
    spec.r_inner = a.r_inner;
    spec.r_outer = a.r_outer;
    spec.gap = a.gap;
    spec.flow_rate = a.flow_rate;
    spec.wedge_deg = a.wedge;
    spec.div_scheme = a.div_scheme.clone();
    spec.max_strain_per_substep = a.max_strain_per_substep;
    spec.dt = a.dt;
    spec.max_steps = a.max_steps;
    spec.write_every = a.write_every;
    spec.steady_residual = a.steady_residual;
    if let Some(s) = &a.a_inlet {
        spec.a_inlet = parse_list(s, "--a-inlet")?;
    } else if let Some(i) = &source.params.initial {
        spec.a_inlet = i.a0;
    }
    let s = write_disk(&a.out, &spec, &source, a.force)
        .with_context(|| format!("prepare disk {}", a.out.display()))?;
    eprintln!(
        "foamfit prepare disk: {} {} ({} cells: {} radial x {} across, r {}..{} m, gap {} m, wedge {} deg), {DISK_SOLVER}",
        if s.replaced { "replaced" } else { "wrote" },
        s.dir.display(),
        s.n_cells,
        spec.cells_radial,
        spec.cells_gap,
        spec.r_inner,
        spec.r_outer,
        spec.gap,
        spec.wedge_deg,
    );
    eprintln!(
        "  model {} (aspect ratio {:.6}, C_I {}), div(phi,A) Gauss {}, dt {:.4e} s ({}{DT_FACTOR} / max |L| = {:.4e} 1/s), at most {} steps, steady at residual {}{}",
        s.spec.kind,
        s.spec.aspect_ratio,
        s.spec.ci,
        spec.div_scheme.entry(),
        s.dt,
        if a.dt.is_some() { "--dt; default " } else { "" },
        s.max_gradient,
        spec.max_steps,
        spec.steady_residual,
        if spec.max_strain_per_substep > 0.0 {
            format!(", maxStrainPerSubstep {}", spec.max_strain_per_substep)
        } else {
            String::new()
        }
    );
    eprintln!("  next: foamfit run {}", s.dir.display());
    Ok(())
}
