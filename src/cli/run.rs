//! `foamfit run`: run an OpenFOAM case (mesh, decomposition, solver, reconstruction).

use anyhow::{bail, Context, Result};
use clap::Args;
use foamfit::openfoam::run::{run_case, Progress, RunOptions};
use foamfit::openfoam::scene::plate;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::path::PathBuf;

#[derive(Args, Debug)]
#[command(after_long_help = RUN_HELP)]
pub struct RunArgs {
    /// Case directory (e.g. written by `foamfit prepare cuboid`).
    pub dir: PathBuf,
    /// MPI ranks: more than 1 decomposes (simple, slabs along x2), runs
    /// `mpirun -np N SOLVER -parallel` and reconstructs.
    #[arg(long, default_value_t = 1)]
    pub np: usize,
    /// Keep earlier results (by default time directories after 0, processor*, log.* and
    /// postProcessing are removed first).
    #[arg(long)]
    pub keep: bool,
}

const RUN_HELP: &str = "\
Runs blockMesh, postProcess -func writeCellCentres -time 0 (0/C, for crosscheck),
decomposePar -force (--np > 1), the controlDict's application (pimpleFoam for the cuboid),
reconstructPar (--np > 1). Logs: DIR/log.<tool>. WM_PROJECT_DIR defaults to
/usr/share/openfoam; no bashrc is sourced.

Fails when a tool fails, when the solver log says a library or function object did not load
(OpenFOAM only warns and runs without it), when a fiberOrientation function object did not
execute at every time step, or when its field is missing at a write time.

interFoam (the plate) runs from foamfit's own build of the stock v1912 source
(build/of-plugin/bin/interFoam, made by scripts/build-plugin.sh): Debian's binary is
miscompiled and diverges. For a plate case (foamfit-plate.toml present) a sanity report
follows: fill fraction at the CT positions, melt volume against the injected volume,
tr A and the smallest eigenvalue of A, T and cure ranges; also written to sanity.toml.";

pub fn run(args: RunArgs) -> Result<()> {
    if args.np == 0 {
        bail!("--np must be at least 1");
    }
    let bar = if std::io::stderr().is_terminal() {
        let b = ProgressBar::with_draw_target(Some(1000), ProgressDrawTarget::stderr());
        if let Ok(style) =
            ProgressStyle::with_template("{prefix:>14} [{bar:40}] {percent:>3}% {msg} (eta {eta})")
        {
            b.set_style(style.progress_chars("=> "));
        }
        b
    } else {
        ProgressBar::hidden()
    };
    let opts = RunOptions {
        np: args.np,
        clean: !args.keep,
    };
    // Ctrl-C (and SIGTERM): stop the tool, record where the run stopped, say so.
    if let Err(e) = ctrlc::set_handler(foamfit::openfoam::run::request_interrupt) {
        eprintln!("warning: no Ctrl-C handler ({e}): an interrupt ends foamfit without a record");
    }
    let result = run_case(&args.dir, &opts, |p| match p {
        Progress::Tool(t) => {
            bar.set_prefix(t);
            bar.set_message("");
        }
        Progress::Time { t, end } => {
            if end > 0.0 {
                bar.set_position(((t / end).clamp(0.0, 1.0) * 1000.0) as u64);
            }
            bar.set_message(format!("t = {t} s"));
        }
    });
    bar.finish_and_clear();
    if let Err(e @ foamfit::openfoam::run::RunError::Interrupted { .. }) = &result {
        eprintln!("foamfit run: {}: {e}", args.dir.display());
        if args.dir.join(plate::RECORD_FILE).is_file() {
            sanity_report(&args.dir, Some(&e.to_string()))?;
        }
        std::process::exit(130);
    }
    let s = result.with_context(|| format!("run {}", args.dir.display()))?;
    eprintln!(
        "foamfit run: {} ({}), {} steps in {:.2} s wall{}",
        args.dir.display(),
        if s.np > 1 {
            format!("{} on {} ranks", s.solver, s.np)
        } else {
            format!("{} serial", s.solver)
        },
        s.steps,
        s.solver_wall.as_secs_f64(),
        match (s.cpu_per_step, s.execution_time) {
            (Some(c), Some(e)) => format!(
                ", ExecutionTime {e} s, {:.3} ms CPU per step (rank 0, without the first and last step)",
                c * 1e3
            ),
            _ => String::new(),
        }
    );
    if s.removed > 0 {
        eprintln!("  removed {} entries of an earlier run first", s.removed);
    }
    for (fo, n) in &s.function_objects {
        eprintln!(
            "  function object {}: executed {n} times, field {} written at {} times",
            fo.name,
            fo.field,
            s.write_times.len()
        );
    }
    if s.function_objects.is_empty() {
        eprintln!("  no fiberOrientation function object in controlDict");
    }
    eprintln!(
        "  logs: {}",
        s.logs
            .iter()
            .filter_map(|p| p.file_name().map(|n| n.to_string_lossy().into_owned()))
            .collect::<Vec<_>>()
            .join(", ")
    );
    if args.dir.join(plate::RECORD_FILE).is_file() {
        sanity_report(&args.dir, None)?;
    }
    Ok(())
}

/// The plate's sanity report (stderr and sanity.toml); `partial` says why the run is
/// partial (then the report is headed so, in both).
fn sanity_report(dir: &std::path::Path, partial: Option<&str>) -> Result<()> {
    // The report only reports: a finished run is not failed because of it.
    let sanity = match foamfit::openfoam::check::plate::check(dir) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("warning: no sanity report for {}: {e}", dir.display());
            return Ok(());
        }
    };
    let head = match partial {
        Some(why) => format!("PARTIAL run: {why}\n"),
        None => String::new(),
    };
    eprint!("{head}{}", sanity.summary());
    let path = dir.join("sanity.toml");
    let text = toml::to_string_pretty(&sanity).context("sanity.toml")?;
    let comment = match partial {
        Some(why) => format!("# PARTIAL run ({why}): the sanity of what was computed.\n"),
        None => String::new(),
    };
    foamfit::fsutil::write_atomic(
        &path,
        format!("# Physical sanity of this plate run (foamfit run).\n{comment}{text}").as_bytes(),
    )
    .with_context(|| format!("write {}", path.display()))?;
    eprintln!("  wrote {}", path.display());
    Ok(())
}
