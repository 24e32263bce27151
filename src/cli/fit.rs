//! `foamfit fit`: fit FT, RSC, ARD-RSC, MRD, iARD-RPR or pARD-RPR parameters to microscale
//! orientation data.

use anyhow::{bail, Context, Result};
use clap::Args;
use foamfit::numerics::closure::ClosureKind;
use foamfit::numerics::fit::{
    default_integrator, fit_ensemble, param_defs, Budget, FitOptions, FitResult, FitSetup,
    ModelFit, Optimizer, Progress,
};
use foamfit::numerics::integrate::Scheme;
use foamfit::numerics::kinematics::VelocityGradient;
use foamfit::numerics::material::Equivalent;
use foamfit::numerics::micro::{read_ensemble, Ensemble};
use foamfit::numerics::model::{ModelKind, ModelSpec};
use foamfit::numerics::params::{FiberParams, Params};
use foamfit::numerics::tensor::COMPONENT_NAMES;
use foamfit::results::plot::{plot_panels, Band, Color, LineStyle, Panel, Series};
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

#[derive(Args, Debug)]
#[command(after_long_help = FIT_HELP)]
pub struct FitArgs {
    /// Model to fit: ft (C_I), rsc (C_I, kappa), ard-rsc (kappa, b1..b5), mrd (C_I, D2, D3
    /// with D1 = 1), iard-rpr (C_I, C_M, alpha, beta) or pard-rpr (C_I, Omega, alpha, beta).
    #[arg(long)]
    pub model: ModelKind,
    /// Geometric fiber aspect ratio l/d of the micro simulation (SPH data: 4.431135);
    /// by default taken from the micro.toml that `foamfit micro` wrote beside the data.
    #[arg(long)]
    pub aspect_ratio: Option<f64>,
    /// Map the geometric aspect ratio to an ellipsoid's: zhang (paper eq. 17) or none.
    #[arg(long, default_value = "zhang")]
    pub equivalent: Equivalent,
    /// Fiber volume fraction (only recorded in the parameters file); by default from the
    /// data's micro.toml when there is one.
    #[arg(long)]
    pub volume_fraction: Option<f64>,
    /// Micro data, one CSV per realization: 10 columns without header (t and the 9
    /// row-major components) or the header t,A11,A12,A13,A22,A23,A33.
    #[arg(required = true, value_name = "DATA.csv")]
    pub data: Vec<PathBuf>,
    /// Accept realizations of different time ranges and fit their common range (by
    /// default that is an error).
    #[arg(long)]
    pub common_range: bool,
    /// Parameters file to write (the format `foamfit solve --params` reads).
    #[arg(long)]
    pub out: PathBuf,
    /// Plot of A11, A12, A22, A33: data mean with min/max band and the fitted model(s)
    /// (.png or .svg).
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Random seed of the genetic algorithm (a fit is deterministic for a given seed).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Optimizer effort: quick, default or thorough.
    #[arg(long, default_value = "default")]
    pub budget: Budget,
    /// Optimizer: ga-lm (a small genetic algorithm, then Levenberg-Marquardt on the
    /// residuals; the default: same or lower MSE6 in about a tenth of the evaluations) or
    /// ga-nm (the paper's genetic algorithm, then Nelder-Mead).
    #[arg(long, default_value = "ga-lm")]
    pub optimizer: Optimizer,
    /// Simple shear rate G in 1/s, meaning L21 = G. [default: 1]
    #[arg(long, allow_hyphen_values = true, conflicts_with = "velocity_gradient")]
    pub shear_rate: Option<f64>,
    /// Velocity gradient L_ij = du_i/dx_j as 'L11,L12,L13;L21,L22,L23;L31,L32,L33'.
    #[arg(long, allow_hyphen_values = true)]
    pub velocity_gradient: Option<String>,
    /// Closure approximation: ibof5, hybrid, quadratic, linear, orw3.
    #[arg(long, default_value = "ibof5")]
    pub closure: ClosureKind,
    /// Integrator of each objective evaluation: dopri5 (adaptive), euler or rk4 (fixed dt).
    /// [default: dopri5]
    #[arg(long)]
    pub scheme: Option<Scheme>,
    /// Time step of euler and rk4 in s. [default: 0.025, the paper's]
    #[arg(long)]
    pub dt: Option<f64>,
    /// Relative tolerance of dopri5. [default: 1e-6]
    #[arg(long)]
    pub rtol: Option<f64>,
    /// Absolute tolerance of dopri5. [default: 1e-8]
    #[arg(long)]
    pub atol: Option<f64>,
    /// Skip the per-realization fits (and so the parameter spread).
    #[arg(long)]
    pub no_realizations: bool,
    /// Worker threads. [default: all cores]
    #[arg(long)]
    pub threads: Option<usize>,
}

const FIT_HELP: &str = "\
Objective (paper Sect. 2.3): the model is solved from A0 = the first row of the averaged
data over the data's time span; MSE6 is the squared error of A11, A12, A13, A22, A23, A33 at
every data time, averaged over times and components, unweighted. The optimizer is a genetic
algorithm (population evaluated in parallel) followed by a local search: Levenberg-Marquardt
on the 6 x N residuals with a parallel finite-difference Jacobian (--optimizer ga-lm, the
default), or the paper's Nelder-Mead after a larger GA (--optimizer ga-nm). RSC is seeded with the
fitted FT, ARD-RSC with the fitted RSC, MRD and iARD-RPR with the fitted FT (which they
contain), so the larger model is never worse. pARD-RPR contains no smaller model; it is
seeded near FT (Omega 1/2, alpha = beta = 0) without that guarantee.

Example (bundled SPH data, 10 % fibers):
  foamfit fit --model ard-rsc --aspect-ratio 4.431135 --volume-fraction 0.1 \\
      data/sph/meyer2020/volfrac10/*/A.csv --out ard-rsc.toml --plot ard-rsc.png";

/// A progress bar on stderr (hidden when stderr is not a terminal).
struct Bar(ProgressBar);

impl Progress for Bar {
    fn stage(&self, name: &str, planned: u64) {
        self.0.inc_length(planned);
        self.0.set_message(name.to_string());
    }
    fn advance(&self, n: u64) {
        self.0.inc(n);
        // The plan is an estimate (repairs, restarts): never show more done than planned.
        let pos = self.0.position();
        if self.0.length().is_some_and(|len| pos >= len) {
            self.0.set_length(pos + 1);
        }
    }
}

fn make_bar() -> Bar {
    if !std::io::stderr().is_terminal() {
        return Bar(ProgressBar::hidden());
    }
    let pb = ProgressBar::new(0);
    if let Ok(style) = ProgressStyle::with_template(
        "{spinner} fit [{elapsed_precise}] {bar:30} {pos}/~{len} evaluations, {msg}",
    ) {
        pb.set_style(style);
    }
    Bar(pb)
}

fn flow_from(args: &FitArgs) -> Result<VelocityGradient> {
    let flow = if let Some(l) = &args.velocity_gradient {
        l.parse::<VelocityGradient>()?
    } else {
        let g = args.shear_rate.unwrap_or(1.0);
        if !(g.is_finite() && g != 0.0) {
            bail!("--shear-rate must be finite and non-zero, got {g}");
        }
        foamfit::numerics::limits::rate("--shear-rate", g).map_err(anyhow::Error::msg)?;
        VelocityGradient::simple_shear(g)
    };
    for (i, row) in flow.rows().iter().enumerate() {
        for (j, &v) in row.iter().enumerate() {
            foamfit::numerics::limits::rate(&format!("--velocity-gradient L{}{}", i + 1, j + 1), v)
                .map_err(anyhow::Error::msg)?;
        }
    }
    flow.check_traceless()?;
    if flow.shear_rate() <= 0.0 {
        bail!("the velocity gradient has no deformation (shear rate 0): nothing to fit");
    }
    Ok(flow)
}

fn table(res: &FitResult, ens: &Ensemble) -> String {
    let mut s = String::new();
    s.push_str(&format!(
        "{:<7} {:>12} {:>27} {:>9} {:>11} {:>11}  {}\n",
        "param",
        "value",
        "realizations min .. max",
        "rel.std",
        "MSE6 -10%",
        "MSE6 +10%",
        "determined"
    ));
    for p in &res.params {
        let (range, rel) = match p.spread() {
            Some((lo, hi, sd)) => (
                format!("{lo:.4e} .. {hi:.4e}"),
                if p.value != 0.0 {
                    format!("{:.1}%", 100.0 * sd / p.value.abs())
                } else {
                    "n/a".into()
                },
            ),
            None => ("-".into(), "-".into()),
        };
        let det = p.sensitivity.verdict();
        s.push_str(&format!(
            "{:<7} {:>12.4e} {:>27} {:>9} {:>11} {:>11}  {}\n",
            p.name,
            p.value,
            range,
            rel,
            p.sensitivity.minus.to_string(),
            p.sensitivity.plus.to_string(),
            det
        ));
    }
    s.push_str(&format!(
        "MSE6 = {:.4e}   per component: {}\n",
        res.best.mse6,
        COMPONENT_NAMES
            .iter()
            .zip(res.best.per_component)
            .map(|(n, v)| format!("{n} {v:.2e}"))
            .collect::<Vec<_>>()
            .join(", ")
    ));
    s.push_str(&format!(
        "MSE6 with a reference solve (dopri5, rtol 1e-10) = {:.4e}\n",
        res.reference_mse6
    ));
    for n in res.nested.iter().chain(std::iter::once(&res.best)) {
        s.push_str(&format!(
            "stage {:<8} MSE6 = {:.4e}  ({}); {} evaluations in {:.2} s\n",
            n.spec.kind.name(),
            n.mse6,
            describe_spec(&n.spec),
            n.evaluations,
            n.seconds
        ));
    }
    if !res.realizations.is_empty() {
        s.push_str(&format!(
            "per-realization fits: {:.2} s\n",
            res.realization_seconds
        ));
        s.push_str("realization                                   MSE6 own fit   MSE6 with the ensemble's parameters\n");
        for r in &res.realizations {
            s.push_str(&format!(
                "{:<45} {:>12.4e}   {:>12.4e}\n",
                r.path.display(),
                r.mse6,
                r.mse6_ensemble_params
            ));
        }
    }
    s.push_str(&format!(
        "{} realization(s), {} data times ({} to {} s){}; {} objective evaluations in {:.2} s\n",
        ens.members.len(),
        ens.times.len(),
        ens.times.first().copied().unwrap_or(0.0),
        ens.times.last().copied().unwrap_or(0.0),
        if ens.interpolated {
            ", realizations interpolated onto a common grid"
        } else {
            ""
        },
        res.evaluations,
        res.seconds
    ));
    s
}

fn describe_spec(spec: &ModelSpec) -> String {
    match spec.kind {
        ModelKind::FolgarTucker => format!("C_I {:.4e}", spec.ci),
        ModelKind::Rsc => format!("C_I {:.4e}, kappa {:.4}", spec.ci, spec.kappa),
        ModelKind::ArdRsc => format!(
            "kappa {:.4}, b {}",
            spec.kappa,
            spec.b
                .iter()
                .map(|b| format!("{b:.3e}"))
                .collect::<Vec<_>>()
                .join(" ")
        ),
        ModelKind::Mrd => format!(
            "C_I {:.4e}, D {:.4} {:.4} {:.4}",
            spec.ci, spec.d[0], spec.d[1], spec.d[2]
        ),
        ModelKind::IardRpr => format!(
            "C_I {:.4e}, C_M {:.4}, alpha {:.4}, beta {:.4}",
            spec.ci, spec.cm, spec.alpha, spec.beta
        ),
        ModelKind::PardRpr => format!(
            "C_I {:.4e}, Omega {:.4}, alpha {:.4}, beta {:.4}",
            spec.ci, spec.omega, spec.alpha, spec.beta
        ),
        ModelKind::Jeffery => String::new(),
    }
}

fn model_color(kind: ModelKind) -> Color {
    match kind {
        ModelKind::FolgarTucker => Color::Green,
        ModelKind::Rsc => Color::Red,
        ModelKind::ArdRsc => Color::Blue,
        ModelKind::Jeffery => Color::Orange,
        ModelKind::Mrd => Color::Purple,
        ModelKind::IardRpr => Color::Orange,
        ModelKind::PardRpr => Color::Grey,
    }
}

fn plot_fit(path: &Path, res: &FitResult, ens: &Ensemble) -> Result<()> {
    // A11, A12, A22, A33 (storage indices 0, 1, 3, 5), as in the paper's Figs. 7 and 8.
    let comps = [(0usize, "A11"), (1, "A12"), (3, "A22"), (5, "A33")];
    let t = &ens.times;
    let mut fits: Vec<&ModelFit> = res.nested.iter().collect();
    fits.push(&res.best);
    let panels: Vec<Panel> = comps
        .iter()
        .map(|&(c, name)| {
            let mut p = Panel::new(name, "t in s", name);
            p.bands.push(Band::new(
                format!("data min/max ({})", ens.members.len()),
                t.clone(),
                ens.min.iter().map(|a| a.0[c]).collect(),
                ens.max.iter().map(|a| a.0[c]).collect(),
            ));
            p.series.push(Series::new(
                "data mean",
                t.clone(),
                ens.mean.iter().map(|a| a.0[c]).collect(),
            ));
            for f in &fits {
                let style = if f.spec.kind == res.kind {
                    LineStyle::Solid
                } else {
                    LineStyle::Dashed
                };
                p.series.push(
                    Series::new(
                        format!("{} (MSE6 {:.2e})", f.spec.kind.name(), f.mse6),
                        t.clone(),
                        f.trajectory.iter().map(|a| a.0[c]).collect(),
                    )
                    .with_color(model_color(f.spec.kind))
                    .with_style(style),
                );
            }
            p
        })
        .collect();
    plot_panels(
        path,
        &format!(
            "foamfit fit: {} ({})",
            res.kind.name(),
            describe_spec(&res.best.spec)
        ),
        &panels,
        2,
    )?;
    Ok(())
}

pub fn run(args: FitArgs) -> Result<()> {
    if param_defs(args.model).is_err() {
        bail!(
            "--model {}: nothing to fit (expected ft, rsc, ard-rsc, mrd, iard-rpr or pard-rpr)",
            args.model
        );
    }
    let mut args = args;
    let aspect_ratio = resolve_fiber(&mut args)?;
    foamfit::numerics::limits::aspect_ratio("--aspect-ratio", aspect_ratio)
        .map_err(anyhow::Error::msg)?;
    if let Some(phi) = args.volume_fraction {
        if !(phi > 0.0 && phi < foamfit::numerics::material::PHI_MAX_HEXAGONAL) {
            bail!("--volume-fraction must be in (0, pi/sqrt(12)), got {phi}");
        }
    }
    if let Some(n) = args.threads {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n.max(1))
            .build_global()
            .context("--threads")?;
    }
    let flow = flow_from(&args)?;
    let mut integrator = default_integrator();
    if let Some(s) = args.scheme {
        integrator.scheme = s;
        // From A0 = e1 e1 (on the boundary of the physical set) a fixed explicit step leaves
        // it at once; the paper's Matlab scheme did not check. Clip and renormalise instead.
        integrator.project = s != Scheme::Dopri5;
    }
    if let Some(dt) = args.dt {
        if !(dt.is_finite() && dt > 0.0) {
            bail!("--dt must be > 0, got {dt}");
        }
        integrator.dt = dt;
    }
    if let Some(r) = args.rtol {
        integrator.rtol = r;
    }
    if let Some(a) = args.atol {
        integrator.atol = a;
    }
    if !(integrator.rtol > 0.0 && integrator.atol > 0.0) {
        bail!("--rtol and --atol must be > 0");
    }
    {
        use super::outputs::{check_all, Kind};
        check_all(&[
            ("--out", Some(args.out.as_path()), Kind::File),
            ("--plot", args.plot.as_deref(), Kind::Plot),
        ])?;
    }
    let ens = if args.common_range {
        foamfit::numerics::micro::read_ensemble_common(&args.data)?
    } else {
        read_ensemble(&args.data)?
    };
    let setup = FitSetup {
        aspect_ratio: args.equivalent.apply(aspect_ratio),
        closure: args.closure,
        flow,
        integrator,
    };
    let opts = FitOptions {
        kind: args.model,
        setup,
        budget: args.budget,
        optimizer: args.optimizer,
        seed: args.seed,
        realizations: !args.no_realizations,
    };
    let scheme = match integrator.scheme {
        Scheme::Dopri5 => format!(
            "dopri5 (rtol {:e}, atol {:e})",
            integrator.rtol, integrator.atol
        ),
        s => format!("{s} (dt {})", integrator.dt),
    };
    eprintln!(
        "foamfit fit: {} on {} file(s), aspect ratio {} -> {:.5} ({}), closure {}, L = {}, {}, optimizer {}, budget {}, seed {}",
        args.model,
        ens.members.len(),
        aspect_ratio,
        setup.aspect_ratio,
        args.equivalent,
        args.closure,
        flow,
        scheme,
        args.optimizer,
        args.budget,
        args.seed
    );
    let bar = make_bar();
    let res = fit_ensemble(&ens, &opts, &bar);
    bar.0.finish_and_clear();
    let res = res?;
    print!("{}", table(&res, &ens));
    let params = Params::from_fit(
        &res,
        &ens,
        &opts,
        FiberParams {
            aspect_ratio,
            equivalent: args.equivalent,
            volume_fraction: args.volume_fraction,
            viscosity_form: Default::default(),
        },
    );
    let existed = args.out.exists();
    params
        .save(
            &args.out,
            &format!(
                "written by foamfit {} fit --model {} (MSE6 {:.4e}); see [fit] for the data and settings",
                env!("CARGO_PKG_VERSION"),
                res.kind.name(),
                res.best.mse6
            ),
        )
        .with_context(|| format!("writing {}", args.out.display()))?;
    eprintln!(
        "  {} {}",
        if existed { "replaced" } else { "wrote" },
        args.out.display()
    );
    if let Some(plot) = &args.plot {
        plot_fit(plot, &res, &ens).with_context(|| format!("--plot {}", plot.display()))?;
        eprintln!("  wrote {}", plot.display());
    }
    Ok(())
}

/// The fiber (geometric aspect ratio, volume fraction) of data that `foamfit micro` wrote:
/// `DIR/micro.toml` beside `DIR/<k>/A.csv`. All files must come from one study.
fn fiber_from_micro_toml(data: &[PathBuf]) -> Result<Option<(PathBuf, f64, f64)>> {
    let mut found: Option<(PathBuf, f64, f64)> = None;
    for p in data {
        let candidate = p
            .parent()
            .and_then(Path::parent)
            .map(|d| d.join("micro.toml"))
            .filter(|m| m.is_file());
        let Some(m) = candidate else {
            if found.is_some() {
                bail!("{}: no micro.toml beside it, but other data files have one: fit one study at a time, or give --aspect-ratio and --volume-fraction", p.display());
            }
            continue;
        };
        let setup = foamfit::numerics::sph::MicroSetup::read(&m)?;
        let (r, phi) = (setup.aspect_ratio(), setup.volume_fraction);
        match &found {
            Some((first, r0, phi0)) if (*r0, *phi0) != (r, phi) => bail!(
                "{} and {} describe different fibers (aspect ratio {r0} / {r}, volume fraction {phi0} / {phi}): fit one study at a time",
                first.display(),
                m.display()
            ),
            Some(_) => {}
            None => found = Some((m, r, phi)),
        }
    }
    Ok(found)
}

/// The aspect ratio (and, where no flag gives it, the volume fraction) from the flags or
/// else from the micro.toml beside the data.
fn resolve_fiber(args: &mut FitArgs) -> Result<f64> {
    let from_micro = fiber_from_micro_toml(&args.data)?;
    if args.aspect_ratio.is_none() || args.volume_fraction.is_none() {
        if let Some((path, r, phi)) = &from_micro {
            eprintln!(
                "foamfit fit: the fiber from {}: {}{}",
                path.display(),
                if args.aspect_ratio.is_none() {
                    format!("aspect ratio {r:.6}")
                } else {
                    String::new()
                },
                if args.volume_fraction.is_none() {
                    format!(" volume fraction {phi}")
                } else {
                    String::new()
                },
            );
            args.aspect_ratio.get_or_insert(*r);
            args.volume_fraction.get_or_insert(*phi);
        }
    }
    let Some(aspect_ratio) = args.aspect_ratio else {
        bail!("--aspect-ratio is needed: the data have no micro.toml of `foamfit micro` beside them (the bundled SPH data: --aspect-ratio 4.431135)");
    };
    Ok(aspect_ratio)
}
