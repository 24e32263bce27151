//! `foamfit prepare slab`.

use anyhow::{Context, Result};
use clap::Args;
use foamfit::openfoam::scene::common::{find_plugin_library, ParamsSource};
use foamfit::openfoam::scene::slab::{write_slab, FiberOverride, SlabSpec, SLAB_SOLVER};
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct SlabArgs {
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
    /// Geometric fiber aspect ratio l/d, instead of the parameters file's [fiber]
    /// aspect_ratio (e.g. a model fitted on the SPH fibers, r = 4.43, applied to the
    /// plate's, r = 22.16). The file's equivalent rule (eq. 17) applies to it.
    #[arg(long, allow_hyphen_values = true)]
    pub aspect_ratio: Option<f64>,
    /// Fiber volume fraction, instead of the parameters file's [fiber] volume_fraction.
    #[arg(long, allow_hyphen_values = true)]
    pub volume_fraction: Option<f64>,
}

pub const SLAB_HELP: &str = "\
Writes the slab of docs/compare.md: one block, x1 0..0.3 m (flow), x2 -0.015..0.015 m,
x3 0..0.002 m (the sprue-side surface at x3 = 0), 6 x 3 x 11 cells; the fixed asymmetric
channel flow u1 = 6 Um s (1 - s) + 0.3 Um s (s = x3/2 mm, Um = 4 mm/s) in 0/U; A = I/3
initially and at the inlet; and scalarTransportFoam (which never changes U) with the
fiberOrientation function object (projection on): 50 steps of 0.02 s, A written at 0.5
and 1 s. The model comes from the parameters file; the effective aspect ratio of eq. 17 is
computed from its [fiber].

--aspect-ratio and --volume-fraction replace the file's [fiber] values: the model's
parameters stay, what depends on the fiber follows it (the effective aspect ratio, and C_I
when the file gives a correlation such as ci = \"bay\"). This is how the paper applies the
parameters fitted on the SPH fibers (r = 4.43) to the plate's fibers (r = 22.16, 10 vol-%)
with Table 4. foamfitParams.toml in the case then holds the parameters as used.

Example (the demo's stage 4, the ARD-RSC fitted in stage 2 on the plate's fibers):
  foamfit prepare slab --params demo-output/fit/ard-rsc.toml --aspect-ratio 22.16 \\
      --volume-fraction 0.1 --out /tmp/ard-fitted
  foamfit run /tmp/ard-fitted
  foamfit compare data/ct/ct1-synthetic.csv data/ct/ct2-synthetic.csv --case /tmp/ard-fitted";

pub fn run(a: SlabArgs) -> Result<()> {
    let source = ParamsSource::load(&a.params)?;
    let lib = find_plugin_library()?;
    let spec = SlabSpec::standard(lib);
    let fiber = FiberOverride {
        aspect_ratio: a.aspect_ratio,
        volume_fraction: a.volume_fraction,
    };
    let s = write_slab(&a.out, &spec, &source, &fiber, a.force)
        .with_context(|| format!("prepare slab {}", a.out.display()))?;
    let [nx, ny, nz] = spec.cells;
    eprintln!(
        "foamfit prepare slab: {} {} ({} cells: {nx} x {ny} x {nz}, {} x {} x {} m), {SLAB_SOLVER}, {} steps of {} s",
        if s.replaced { "replaced" } else { "wrote" },
        s.dir.display(),
        s.n_cells,
        spec.length,
        spec.width,
        spec.thickness,
        spec.n_steps,
        spec.dt,
    );
    let f = &s.params.fiber;
    let mark = |overridden: bool| {
        if overridden {
            " (from the command line)"
        } else {
            ""
        }
    };
    eprintln!(
        "  model {} from {} (effective aspect ratio {:.6}{}); fiber r = {}{}, phi = {}{}",
        s.spec.kind,
        a.params.display(),
        s.spec.aspect_ratio,
        if s.spec.kind.uses_ci() {
            format!(", C_I {}", s.spec.ci)
        } else {
            String::new()
        },
        f.aspect_ratio,
        mark(a.aspect_ratio.is_some()),
        f.volume_fraction
            .map_or("unset".to_string(), |p| p.to_string()),
        mark(a.volume_fraction.is_some()),
    );
    eprintln!("  next: foamfit run {}", s.dir.display());
    Ok(())
}
