//! `foamfit micro`: the SPH bead-chain shear box; realizations to `DIR/<k>/A.csv`.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use anyhow::{bail, Context, Result};
use clap::{Args, ValueEnum};
use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;

use foamfit::numerics::micro::read_ensemble;
use foamfit::numerics::sph::run::{
    prepare_study, run_realization, RealizationRecord, Schedule, Status,
};
use foamfit::numerics::sph::setup::{Density, Stiffness};
use foamfit::numerics::sph::{InitialOrientation, MicroSetup, Preset};
use foamfit::results::plot::{plot_panels, Band, Color, Panel, Series};

#[derive(Clone, Copy, ValueEnum)]
pub enum PresetArg {
    /// The bundled SPH data's set-up (PySPH's rve.py, Meyer et al. 2020): r = 4.43, box 15 dx
    Meyer2020,
    /// The paper's Table 2: r = 22.16, box 30 dx (1.2 fiber lengths), 300 s
    Paper,
}

#[derive(Clone, Copy, ValueEnum)]
pub enum InitialArg {
    /// Along x1 (the gradient direction), as in both papers
    AlignedX1,
    /// Isotropic random directions
    Random,
}

/// Run the SPH bead-chain shear box (a direct simulation of a sheared fiber suspension)
/// and write the orientation series `foamfit fit` takes: DIR/<k>/A.csv per realization.
///
/// Flow along x2, gradient along x1 (L21 = G, Lees-Edwards boundaries). A run continues
/// from its checkpoints when started again with the same parameters; Ctrl-C leaves a
/// readable partial A.csv and a checkpoint.
#[derive(Args)]
#[command(
    after_help = "Example: foamfit micro --preset meyer2020 --volume-fraction 0.1 --realizations 5 --out runs/m10\n         foamfit fit --model rsc runs/m10/*/A.csv"
)]
pub struct MicroArgs {
    /// The set-up to start from
    #[arg(long, value_enum, default_value = "meyer2020")]
    pub preset: PresetArg,
    /// A micro.toml (as foamfit writes into DIR) instead of the preset; flags override it
    #[arg(long)]
    pub params: Option<PathBuf>,
    /// Fiber volume fraction
    #[arg(long)]
    pub volume_fraction: Option<f64>,
    /// Number of realizations
    #[arg(long)]
    pub realizations: Option<usize>,
    /// Run only realization K (1-based; same seed rule and output tree, for batch systems)
    #[arg(long, value_name = "K")]
    pub realization: Option<usize>,
    /// Seed of realization 1 (realization k uses seed + k - 1)
    #[arg(long)]
    pub seed: Option<u64>,
    /// Simulated time (s)
    #[arg(long, conflicts_with = "end_strain")]
    pub end_time: Option<f64>,
    /// Simulated shear strain (G t)
    #[arg(long)]
    pub end_strain: Option<f64>,
    /// Time between output rows (s)
    #[arg(long)]
    pub output_interval: Option<f64>,
    /// Box edge in particle spacings
    #[arg(long)]
    pub box_edge: Option<usize>,
    /// Particles per fiber
    #[arg(long)]
    pub fiber_particles: Option<usize>,
    /// Dimensionless fiber stiffness S = pi E / (4 mu G r)
    #[arg(long, conflicts_with = "youngs_modulus")]
    pub stiffness: Option<f64>,
    /// Young's modulus of the fibers (Pa)
    #[arg(long)]
    pub youngs_modulus: Option<f64>,
    /// Matrix viscosity (Pa s)
    #[arg(long)]
    pub viscosity: Option<f64>,
    /// Shear rate G (1/s)
    #[arg(long)]
    pub shear_rate: Option<f64>,
    /// Initial fiber orientation
    #[arg(long, value_enum)]
    pub initial: Option<InitialArg>,
    /// Coulomb friction coefficient of the fiber contacts
    #[arg(long)]
    pub contact_friction: Option<f64>,
    /// Start the fibers out of contact (no fibers on neighbouring lattice lines; the
    /// paper preset's default) or as PySPH's example places them (meyer2020's default)
    #[arg(long)]
    pub separated: Option<bool>,
    /// Time step as a fraction of the stability limit (<= 1)
    #[arg(long, default_value_t = 1.0)]
    pub dt_factor: f64,
    /// Output directory
    #[arg(long)]
    pub out: PathBuf,
    /// Start afresh: replace DIR/micro.toml and the realizations' own files
    #[arg(long)]
    pub force: bool,
    /// Do not write DIR/A.png
    #[arg(long)]
    pub no_plot: bool,
}

fn setup_from(args: &MicroArgs) -> Result<MicroSetup> {
    let mut s = match &args.params {
        Some(p) => MicroSetup::read(p)?,
        None => match args.preset {
            PresetArg::Meyer2020 => Preset::Meyer2020.setup(),
            PresetArg::Paper => Preset::Paper.setup(),
        },
    };
    macro_rules! set {
        ($field:ident) => {
            if let Some(v) = args.$field {
                s.$field = v;
            }
        };
    }
    set!(volume_fraction);
    set!(realizations);
    set!(seed);
    set!(end_time);
    set!(output_interval);
    set!(box_edge);
    set!(fiber_particles);
    set!(viscosity);
    set!(shear_rate);
    set!(contact_friction);
    set!(separated);
    if let Some(g) = args.end_strain {
        s.end_time = g / s.shear_rate;
    }
    if let Some(v) = args.stiffness {
        s.stiffness = Stiffness::Dimensionless(v);
    }
    if let Some(v) = args.youngs_modulus {
        s.stiffness = Stiffness::YoungsModulus(v);
    }
    if let Some(i) = args.initial {
        s.initial = match i {
            InitialArg::AlignedX1 => InitialOrientation::AlignedX1,
            InitialArg::Random => InitialOrientation::Random,
        };
    }
    if s.output_interval > s.end_time && args.output_interval.is_none() {
        s.output_interval = s.end_time / 10.0;
    }
    s.check()?;
    if !(args.dt_factor > 0.0 && args.dt_factor <= 1.0) {
        bail!(
            "--dt-factor {}: must be in (0, 1] (the time step is at most the stability limit)",
            args.dt_factor
        );
    }
    Ok(s)
}

pub fn run(args: MicroArgs) -> Result<()> {
    let setup = setup_from(&args)?;
    let d = setup.derived();
    let schedule = Schedule::new(&setup, &d, args.dt_factor);
    let which: Vec<usize> = match args.realization {
        Some(k) if k == 0 || k > setup.realizations => {
            bail!(
                "--realization {k}: must be 1..={} (the study's realizations)",
                setup.realizations
            )
        }
        Some(k) => vec![k],
        None => (1..=setup.realizations).collect(),
    };
    prepare_study(&args.out, &setup, args.force)?;
    let density = match setup.density {
        Density::Value(v) => format!("rho {v:.4e} kg/m^3 (Re {:.3e})", d.reynolds),
        Density::Reynolds(re) => format!("Re {re} (rho {:.4e} kg/m^3)", d.rho0),
    };
    eprintln!(
        "foamfit micro: {} fibers of {} particles (r = {:.4}) in a box of {}^3 ({} particles), phi {}, G {} 1/s, mu {} Pa s, {density}, E {:.4e} Pa (S {:.4})",
        d.n_fibers, setup.fiber_particles, d.aspect_ratio, setup.box_edge, d.n_lattice, setup.volume_fraction, setup.shear_rate, setup.viscosity, d.youngs_modulus, d.dimensionless_stiffness
    );
    eprintln!(
        "  dt {:.4e} s (limits: viscous {:.3e}, CFL {:.3e}, tension {:.3e}, bending {:.3e}), {} steps per row, {} rows to t = {:.4} s; realizations {:?} -> {}",
        schedule.dt, d.dt_viscous, d.dt_cfl, d.dt_tension, d.dt_bending, schedule.steps_per_output, schedule.outputs, schedule.outputs as f64 * setup.output_interval, which, args.out.display()
    );
    let interrupt = Arc::new(AtomicBool::new(false));
    {
        let flag = interrupt.clone();
        let _ = ctrlc::set_handler(move || flag.store(true, Ordering::Relaxed));
    }
    let terminal = std::io::IsTerminal::is_terminal(&std::io::stderr());
    let multi = MultiProgress::with_draw_target(if terminal {
        ProgressDrawTarget::stderr()
    } else {
        ProgressDrawTarget::hidden()
    });
    let style =
        ProgressStyle::with_template("{prefix:>6} [{bar:40}] {pos}/{len} rows {msg} (eta {eta})")
            .map(|s| s.progress_chars("=> "))
            .unwrap_or_else(|_| ProgressStyle::default_bar());
    let results: Vec<(usize, Result<RealizationRecord, _>)> = which
        .par_iter()
        .map(|&k| {
            let bar = multi.add(ProgressBar::new(schedule.outputs as u64));
            bar.set_style(style.clone());
            bar.set_prefix(format!("#{k}"));
            let end = schedule.outputs as f64 * setup.output_interval;
            let started = std::time::Instant::now();
            let progress = |t: f64| {
                let row = (t / end * schedule.outputs as f64).round() as u64;
                bar.set_position(row);
                bar.set_message(format!("t {t:.3} s"));
                // a log line every 5 % when stderr is a file (batch runs)
                let step = (schedule.outputs as u64 / 20).max(1);
                if !terminal && row.is_multiple_of(step) {
                    eprintln!(
                        "  realization {k}: t = {t:.3} s ({:.0} %), {:.0} s wall",
                        100.0 * t / end,
                        started.elapsed().as_secs_f64()
                    );
                }
            };
            let r = run_realization(
                &args.out, &setup, &schedule, k, args.force, &interrupt, &progress,
            );
            bar.finish_and_clear();
            (k, r)
        })
        .collect();
    let mut failed = Vec::new();
    let mut interrupted = false;
    eprintln!("  realization  status       steps   wall s  max|drho|  max link strain  max overlap/d  broken  |tr A-1|   min eig    MSE6(pysph est.)");
    for (k, r) in &results {
        match r {
            Ok(rec) => {
                interrupted |= rec.status == Status::Interrupted;
                eprintln!(
                    "  {:>11}  {:<11} {:>8} {:>8.1}  {:>9.2e}  {:>15.2e}  {:>13.3}  {:>6}  {:>8.1e}  {:>8.1e}  {:.2e}",
                    k,
                    format!("{:?}", rec.status).to_lowercase(),
                    rec.steps,
                    rec.wall_time_s,
                    rec.max_density_variation,
                    rec.max_link_strain,
                    rec.max_contact_overlap,
                    rec.broken_links,
                    rec.max_trace_drift,
                    rec.min_eigenvalue,
                    rec.estimator_mse6
                );
            }
            Err(e) => {
                eprintln!("  {k:>11}  error: {e}");
                failed.push(*k);
            }
        }
    }
    if !args.no_plot {
        if let Err(e) = plot_study(&args.out, &setup) {
            eprintln!("  no plot: {e:#}");
        }
    }
    if interrupted {
        eprintln!("interrupted: each realization's A.csv holds the rows so far and checkpoint.bin its state; run the same command again to continue");
        std::process::exit(130);
    }
    if !failed.is_empty() {
        bail!("realization(s) {failed:?} failed (see above); their A.csv holds the series up to the failure");
    }
    eprintln!(
        "  next: foamfit fit --model rsc {}/*/A.csv",
        args.out.display()
    );
    Ok(())
}

/// DIR/A.png: the realizations' mean A11, A22, A33, A12 with their min/max band (as the
/// paper's Fig. 6).
fn plot_study(dir: &Path, setup: &MicroSetup) -> Result<()> {
    let mut files: Vec<PathBuf> = (1..=setup.realizations)
        .map(|k| dir.join(k.to_string()).join("A.csv"))
        .filter(|p| p.exists())
        .collect();
    files.sort();
    if files.is_empty() {
        return Ok(());
    }
    let ens = read_ensemble(&files)
        .or_else(|_| foamfit::numerics::micro::read_ensemble_common(&files))
        .context("reading the realizations")?;
    let comps = [("A11", 0, 0), ("A22", 1, 1), ("A33", 2, 2), ("A12", 0, 1)];
    let panels: Vec<Panel> = comps
        .iter()
        .enumerate()
        .map(|(c, &(name, i, j))| {
            let mut p = Panel::new(name, "t (s)", name);
            let color = Color::model(c);
            p.bands.push(
                Band::new(
                    format!("{} realizations, min-max", ens.members.len()),
                    ens.times.clone(),
                    ens.min.iter().map(|a| a.get(i, j)).collect(),
                    ens.max.iter().map(|a| a.get(i, j)).collect(),
                )
                .with_color(color),
            );
            p.series.push(
                Series::new(
                    "mean",
                    ens.times.clone(),
                    ens.mean.iter().map(|a| a.get(i, j)).collect(),
                )
                .with_color(color),
            );
            p
        })
        .collect();
    let title = format!(
        "foamfit micro: {} fibers, r = {:.2}, phi = {}, G = {} 1/s",
        setup.n_fibers(),
        setup.aspect_ratio(),
        setup.volume_fraction,
        setup.shear_rate
    );
    plot_panels(&dir.join("A.png"), &title, &panels, 2)?;
    Ok(())
}
