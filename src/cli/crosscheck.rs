//! `foamfit crosscheck`: compare an OpenFOAM run's orientation with foamfit's integration
//! of the same model.

use anyhow::{bail, Context, Result};
use clap::Args;
use foamfit::numerics::tensor::{SymTensor, COMPONENT_NAMES};
use foamfit::openfoam::check::crosscheck::{
    compare_cases, crosscheck, Crosscheck, ParamsCheck, REFERENCE_RTOL,
};
use foamfit::openfoam::format::parse::EntryValue;
use foamfit::openfoam::read_dict;
use std::io::Write;
use std::path::{Path, PathBuf};

mod disk;

#[derive(Args, Debug)]
#[command(after_long_help = CROSSCHECK_HELP)]
pub struct CrosscheckArgs {
    /// Case directory, after `foamfit run`.
    pub dir: PathBuf,
    /// Largest allowed max |dA| (any component, any write time) between OpenFOAM's centre
    /// cell and foamfit's explicit Euler at the same dt (with the function object's
    /// maxStrainPerSubstep: the dopri5 reference).
    /// Disk cases (prepare disk): the largest allowed max |A_OF - A_ref| over all cells
    /// against the streamline reference. [default: 1e-3; disk: 0.03]
    #[arg(long, visible_alias = "tolerance", allow_hyphen_values = true)]
    pub tol: Option<f64>,
    /// Plot (.png or .svg) of A11, A12, A22, A33 like the paper's Fig. 8.
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Microscale data to overlay on the plot (mean and min/max band of the files).
    #[arg(long, num_args = 1..)]
    pub micro: Vec<PathBuf>,
    /// CSV of t, OpenFOAM centre cell, foamfit Euler and the dopri5 reference.
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// The fiberOrientation function object to check. [default: the first]
    #[arg(long)]
    pub object: Option<String>,
    /// Another run of the same case (e.g. serial, for a --np 2 run): compare its A and U
    /// cell by cell at every common write time.
    #[arg(long)]
    pub against: Option<PathBuf>,
    /// Largest allowed difference to --against (any component, cell and time).
    #[arg(long, default_value_t = 1e-8, allow_hyphen_values = true)]
    pub against_tol: f64,
}

const CROSSCHECK_HELP: &str = "\
Reads the model and its parameters from the case's own system/controlDict (the
fiberOrientation function object), deltaT, the velocity gradient by a least-squares fit of
0/U against the cell centres 0/C, and A at every time directory (ASCII or binary,
compressed or not, reconstructed from processor* if needed). Compares the cell nearest the
centre with foamfit's explicit Euler at the same dt (projection as the function object
does it), reports the spread over all cells and the distance of both to a Dormand-Prince
reference. Exits non-zero when max |dA| exceeds --tol.";

fn fmt_row(label: &str, v: impl Iterator<Item = f64>) -> String {
    let mut s = format!("  {label:<28}");
    for x in v {
        s.push_str(&format!(" {x:>10.3e}"));
    }
    s
}

fn viscosity_label(case: &Path) -> &'static str {
    for p in ["constant/fvOptions", "system/fvOptions"] {
        if let Ok(parsed) = read_dict(&case.join(p)) {
            let aniso = parsed.body.entries.iter().any(|e| match &e.value {
                EntryValue::Dict(d) => d.get_word("type") == Some("anisotropicViscosity"),
                _ => false,
            });
            if aniso {
                return "aniso";
            }
        }
    }
    "newtonian"
}

pub fn run(args: CrosscheckArgs) -> Result<()> {
    if let Some(t) = args.tol {
        if !(t.is_finite() && t >= 0.0) {
            bail!("--tol must be a finite number >= 0, got {t}");
        }
    }
    if foamfit::openfoam::check::disk::is_disk_case(&args.dir) {
        return disk::run(&args);
    }
    let tol = args.tol.unwrap_or(1e-3);
    let c = crosscheck(&args.dir, args.object.as_deref())
        .with_context(|| format!("crosscheck {}", args.dir.display()))?;
    let visc = viscosity_label(&args.dir);
    report(&c, visc);
    if let Some(csv) = &args.csv {
        write_csv(csv, &c).with_context(|| format!("--csv {}", csv.display()))?;
        eprintln!("  wrote {}", csv.display());
    }
    if let Some(plot) = &args.plot {
        plot_fig8(plot, &c, visc, &args.micro)?;
        eprintln!("  wrote {}", plot.display());
    }
    let mut against_failed = None;
    if let Some(other) = &args.against {
        if !(args.against_tol.is_finite() && args.against_tol >= 0.0) {
            bail!("--against-tol must be a finite number >= 0");
        }
        for field in [c.object.field.as_str(), "U"] {
            let d = compare_cases(&args.dir, other, field)
                .with_context(|| format!("--against {}", other.display()))?;
            let comps = if d.max.len() == 6 {
                COMPONENT_NAMES.to_vec()
            } else {
                ["x", "y", "z"].iter().take(d.max.len()).copied().collect()
            };
            eprintln!(
                "  vs {}: max |{field} - {field}_other| over all cells at {} common times: {:.3e} ({}){}",
                other.display(),
                d.times.len(),
                d.max_abs(),
                comps
                    .iter()
                    .zip(&d.max)
                    .map(|(n, (v, t))| format!("{n} {v:.1e} at t = {t}"))
                    .collect::<Vec<_>>()
                    .join(", "),
                if d.missing.is_empty() {
                    String::new()
                } else {
                    format!("; {} times missing there", d.missing.len())
                }
            );
            let m = d.max_abs();
            if m.is_nan() || m > args.against_tol || !d.missing.is_empty() {
                against_failed = Some(format!(
                    "{field} differs from {} by {m:.3e} (--against-tol {:e}){}",
                    other.display(),
                    args.against_tol,
                    if d.missing.is_empty() {
                        String::new()
                    } else {
                        format!(", and it lacks times {}", d.missing.join(" "))
                    }
                ));
            }
        }
    }
    let (m, against) = c.checked_diff();
    if let Some(msg) = against_failed {
        bail!("{msg}");
    }
    if let Some(why) = foamfit::openfoam::run::record::partial(&args.dir) {
        bail!(
            "{}: partial run: {why}; max |dA| = {m:.3e} over the times present only: not OK",
            args.dir.display()
        );
    }
    if m.is_nan() || m > tol {
        bail!("max |dA| = {m:.3e} between OpenFOAM and the {against} exceeds --tol {tol:e}");
    }
    eprintln!("  max |dA| = {m:.3e} <= tol {tol:e} (against the {against}): OK");
    Ok(())
}

fn report(c: &Crosscheck, visc: &str) {
    let s = &c.spec;
    let params = s.parameter_summary();
    let last_step = c.steps.last().copied().unwrap_or(0);
    eprintln!("foamfit crosscheck: {}", c.case.display());
    eprintln!(
        "  function object {} (field {}): model {}, aspect ratio {}, {params}, projection {}",
        c.object.name,
        c.object.field,
        s.kind,
        s.aspect_ratio,
        if c.object.projection { "on" } else { "off" }
    );
    eprintln!(
        "  viscosity {visc}; deltaT {} s, {} steps to t = {}, {} write times{}, {} cells",
        c.dt,
        last_step,
        c.times.last().copied().unwrap_or(0.0),
        c.times.len() - 1,
        if c.decomposed {
            " (read from processor*)"
        } else {
            ""
        },
        c.n_cells
    );
    let rows = c.flow.rows();
    eprintln!(
        "  velocity gradient from 0/U: L = [{}], shear rate {:.6} 1/s; fit residual {:.1e} m/s{}",
        rows.iter()
            .map(|r| r
                .iter()
                .map(|&x| if x.abs() < 5e-7 {
                    "0".into()
                } else {
                    format!("{x:.6}")
                })
                .collect::<Vec<_>>()
                .join(", "))
            .collect::<Vec<_>>()
            .join("; "),
        c.flow.shear_rate(),
        c.flow_residual,
        match c.flow_change {
            Some(d) => format!("; max |L(end) - L(0)| = {d:.1e} 1/s"),
            None => String::new(),
        }
    );
    eprintln!(
        "  centre cell {} at ({:.6}, {:.6}, {:.6}); A0 = [{}]",
        c.centre_cell,
        c.centre[0],
        c.centre[1],
        c.centre[2],
        c.a0.0
            .iter()
            .map(|x| format!("{x}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    match &c.params {
        ParamsCheck::Matches => {
            eprintln!("  parameters: controlDict matches foamfitParams.toml")
        }
        ParamsCheck::Missing => {
            eprintln!("  parameters: no foamfitParams.toml, controlDict values used")
        }
        ParamsCheck::Unreadable(e) => {
            eprintln!("  warning: foamfitParams.toml unreadable ({e}); controlDict values used")
        }
        ParamsCheck::Differs(d) => eprintln!(
            "  warning: controlDict differs from foamfitParams.toml: {}; controlDict values used",
            d.join(", ")
        ),
    }
    if c.object.substeps() {
        eprintln!(
            "  note: maxStrainPerSubstep {} -- the plugin sub-steps the source with RK4, so it \
             differs from foamfit's Euler at deltaT by Euler's error; the check is against the \
             dopri5 reference",
            c.object.max_strain_per_substep
        );
    }
    let diff = c.diff();
    let (of_ref, eu_ref) = c.reference_diff();
    let mut head = format!("  {:<28}", "max over time");
    for n in COMPONENT_NAMES {
        head.push_str(&format!(" {n:>10}"));
    }
    eprintln!("{head}");
    eprintln!(
        "{}",
        fmt_row("|OpenFOAM - foamfit Euler|", diff.iter().map(|d| d.0))
    );
    eprintln!("{}", fmt_row("  at t [s]", diff.iter().map(|d| d.1)));
    eprintln!("{}", fmt_row("spread over cells", c.spread.iter().copied()));
    eprintln!(
        "{}",
        fmt_row(
            &format!("|OpenFOAM - dopri5 {REFERENCE_RTOL:.0e}|"),
            of_ref.iter().map(|d| d.0)
        )
    );
    eprintln!(
        "{}",
        fmt_row("|foamfit Euler - dopri5|", eu_ref.iter().map(|d| d.0))
    );
    eprintln!(
        "  foamfit Euler: {}; dopri5: {}",
        c.rust.report, c.reference.report
    );
}

fn write_csv(path: &Path, c: &Crosscheck) -> Result<()> {
    foamfit::fsutil::write_atomic_with(path, |f| {
        let mut w = std::io::BufWriter::new(f);
        let mut head = vec!["t".to_string()];
        for pre in ["openfoam", "euler", "dopri5", "cellmin", "cellmax"] {
            for n in COMPONENT_NAMES {
                head.push(format!("{pre}_{n}"));
            }
        }
        writeln!(w, "{}", head.join(","))?;
        for i in 0..c.times.len() {
            write!(w, "{}", c.times[i])?;
            for a in [
                &c.openfoam[i],
                &c.rust.states[i],
                &c.reference.states[i],
                &c.cell_min[i],
                &c.cell_max[i],
            ] {
                for x in a.0 {
                    write!(w, ",{x}")?;
                }
            }
            writeln!(w)?;
        }
        w.flush()
    })?;
    Ok(())
}

fn plot_fig8(path: &Path, c: &Crosscheck, visc: &str, micro: &[PathBuf]) -> Result<()> {
    use foamfit::results::plot::{plot_panels, Band, Color, LineStyle, Panel, Series};
    let ensemble = if micro.is_empty() {
        None
    } else {
        Some(foamfit::numerics::micro::read_ensemble(micro).context("--micro")?)
    };
    let comp = |v: &[SymTensor], k: usize| v.iter().map(|a| a.0[k]).collect::<Vec<_>>();
    let model = c.spec.kind.name().to_ascii_uppercase();
    let panels: Vec<Panel> = [0usize, 1, 3, 5]
        .iter()
        .enumerate()
        .map(|(i, &k)| {
            let name = COMPONENT_NAMES[k];
            let mut p = Panel::new(name, "t [s]", name);
            if let Some(e) = &ensemble {
                p.bands.push(Band::new(
                    "SPH min/max",
                    e.times.clone(),
                    comp(&e.min, k),
                    comp(&e.max, k),
                ));
                p.series
                    .push(Series::new("SPH mean", e.times.clone(), comp(&e.mean, k)));
            }
            p.bands.push(
                Band::new(
                    "OpenFOAM min/max over cells",
                    c.times.clone(),
                    comp(&c.cell_min, k),
                    comp(&c.cell_max, k),
                )
                .with_color(Color::Green),
            );
            p.series.push(
                Series::new(
                    format!("{model} foamfit (Euler, dt {})", c.dt),
                    c.rust.times.clone(),
                    comp(&c.rust.states, k),
                )
                .with_color(Color::Purple)
                .with_style(LineStyle::DashDot),
            );
            p.series.push(
                Series::new(
                    format!("{model} OpenFOAM '{visc}' (centre cell)"),
                    c.times.clone(),
                    comp(&c.openfoam, k),
                )
                .with_color(Color::Green)
                .with_style(LineStyle::Dashed),
            );
            p.legend = i == 0;
            p
        })
        .collect();
    plot_panels(
        path,
        &format!(
            "{model} in simple shear: OpenFOAM vs foamfit (max |dA| = {:.1e})",
            c.max_abs_diff()
        ),
        &panels,
        2,
    )
    .with_context(|| format!("--plot {}", path.display()))?;
    Ok(())
}
