//! `foamfit solve`: integrate A(t) in a constant velocity gradient.

use anyhow::{bail, Context, Result};
use clap::Args;
use foamfit::closure::ClosureKind;
use foamfit::integrate::{output_grid, IntegratorOptions, Scheme, Trajectory};
use foamfit::kinematics::VelocityGradient;
use foamfit::material::Equivalent;
use foamfit::model::ModelKind;
use foamfit::params::{
    parse_ci_arg, ClosureParams, FiberParams, ModelParams, Params, SolverParams, FORMAT,
};
use foamfit::simulation::OrientationProblem;
use foamfit::tensor::{SymTensor, COMPONENT_NAMES};
use std::io::Write;
use std::path::{Path, PathBuf};

#[derive(Args, Debug)]
#[command(after_long_help = SOLVE_HELP)]
pub struct SolveArgs {
    /// Orientation model: jeffery, ft (Folgar-Tucker), rsc, ard-rsc, mrd (Moldflow's
    /// rotary diffusion), iard-rpr, pard-rpr.
    #[arg(long)]
    pub model: Option<ModelKind>,
    /// Interaction coefficient C_I (ft, rsc, mrd, iard-rpr, pard-rpr): a number, or a correlation evaluated at the
    /// geometric aspect ratio and --volume-fraction: auto (Advani's rule), bay, pt.
    /// [default: auto]
    #[arg(long, allow_hyphen_values = true)]
    pub ci: Option<String>,
    /// Strain reduction factor kappa in (0, 1] (rsc, ard-rsc).
    #[arg(long, allow_hyphen_values = true)]
    pub kappa: Option<f64>,
    /// ARD coefficients 'b1,b2,b3,b4,b5' (ard-rsc), C = b1 I + b2 A + b3 A.A + b4/gd D + b5/gd^2 D.D.
    #[arg(long, allow_hyphen_values = true)]
    pub b: Option<String>,
    /// MRD anisotropy factors 'D1,D2,D3' (>= 0; mrd), C = C_I (D1 e1e1 + D2 e2e2 + D3 e3e3)
    /// in the principal axes of A (eigenvalues descending).
    #[arg(long, allow_hyphen_values = true)]
    pub d: Option<String>,
    /// iARD coefficient C_M in [0, 1] (iard-rpr), C = C_I (I - C_M D.D/||D.D||).
    #[arg(long, allow_hyphen_values = true)]
    pub cm: Option<f64>,
    /// pARD coefficient Omega in [0, 1] (pard-rpr), C = C_I (e1e1 + Omega e2e2 + (1-Omega) e3e3).
    #[arg(long, allow_hyphen_values = true)]
    pub omega: Option<f64>,
    /// RPR coefficient alpha in [0, 1) (iard-rpr, pard-rpr). [default: 0]
    #[arg(long, allow_hyphen_values = true)]
    pub alpha: Option<f64>,
    /// RPR coefficient beta >= 0 in s (iard-rpr, pard-rpr). [default: 0]
    #[arg(long, allow_hyphen_values = true)]
    pub beta: Option<f64>,
    /// Geometric fiber aspect ratio l/d.
    #[arg(long, allow_hyphen_values = true)]
    pub aspect_ratio: Option<f64>,
    /// Map the geometric aspect ratio to an ellipsoid's: zhang (paper eq. 17) or none.
    /// [default: zhang]
    #[arg(long)]
    pub equivalent: Option<Equivalent>,
    /// Fiber volume fraction (for the C_I correlations).
    #[arg(long, allow_hyphen_values = true)]
    pub volume_fraction: Option<f64>,
    /// Velocity gradient L_ij = du_i/dx_j as 'L11,L12,L13;L21,L22,L23;L31,L32,L33'.
    /// Simple shear u2 = G x1 is '0,0,0;G,0,0;0,0,0'.
    #[arg(long, allow_hyphen_values = true, conflicts_with = "shear_rate")]
    pub velocity_gradient: Option<String>,
    /// Simple shear rate G in 1/s, meaning L21 = G (flow along x2, gradient along x1).
    /// [default: 1]
    #[arg(long, allow_hyphen_values = true)]
    pub shear_rate: Option<f64>,
    /// Accept a velocity gradient with non-zero trace (compressible flow).
    #[arg(long)]
    pub allow_compressible: bool,
    /// Initial orientation 'A11,A12,A13,A22,A23,A33'. [default: 1,0,0,0,0,0]
    #[arg(long, allow_hyphen_values = true)]
    pub a0: Option<String>,
    /// End time in s.
    #[arg(long, allow_hyphen_values = true)]
    pub t_end: Option<f64>,
    /// Output interval in s. [default: t_end/1000]
    #[arg(long, allow_hyphen_values = true)]
    pub output_interval: Option<f64>,
    /// Integrator: euler, rk4 (fixed dt) or dopri5 (adaptive). [default: dopri5]
    #[arg(long)]
    pub scheme: Option<Scheme>,
    /// Time step of euler and rk4 in s. [default: 0.025, the paper's]
    #[arg(long, allow_hyphen_values = true)]
    pub dt: Option<f64>,
    /// Relative tolerance of dopri5. [default: 1e-8]
    #[arg(long, allow_hyphen_values = true)]
    pub rtol: Option<f64>,
    /// Absolute tolerance of dopri5. [default: 1e-10]
    #[arg(long, allow_hyphen_values = true)]
    pub atol: Option<f64>,
    /// Closure approximation: ibof5, hybrid, quadratic, linear, orw3. [default: ibof5]
    #[arg(long)]
    pub closure: Option<ClosureKind>,
    /// Clip negative eigenvalues and renormalise the trace instead of stopping when A
    /// leaves the physical set; the report counts the projections.
    #[arg(long)]
    pub project: bool,
    /// Parameters file (params.toml); flags override its values.
    #[arg(long)]
    pub params: Option<PathBuf>,
    /// CSV output (t,A11,A12,A13,A22,A23,A33). [default: standard output]
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Plot of the components against time (.png or .svg).
    #[arg(long)]
    pub plot: Option<PathBuf>,
}

const SOLVE_HELP: &str = "\
Conventions: L_ij = du_i/dx_j, D = (L + L^T)/2, W = (L - L^T)/2, shear rate sqrt(2 D:D).
The paper's simple shear (flow along x2, gradient along x1, fibers starting along x1) is
`--shear-rate 1` = `--velocity-gradient '0,0,0;1,0,0;0,0,0'`. Passing L^T by mistake is a
different flow.

Example (paper Fig. 7, Folgar-Tucker with C_I from Bay):
  foamfit solve --model ft --ci bay --volume-fraction 0.1 --aspect-ratio 22.16 \\
      --shear-rate 1 --t-end 300 --out ft.csv --plot ft.png";

/// `N` finite numbers of a flag.
fn parse_finite<const N: usize>(s: &str, what: &str) -> Result<[f64; N]> {
    let v: [f64; N] = super::parse_list(s, what)?;
    if let Some(i) = v.iter().position(|x| !x.is_finite()) {
        bail!("{what}: item {} is not finite", i + 1);
    }
    Ok(v)
}

/// Everything `solve` needs, after merging the parameters file and the flags.
pub struct ResolvedSolve {
    pub params: Params,
    pub flow: VelocityGradient,
    pub a0: SymTensor,
    pub t_end: f64,
    pub output_interval: f64,
    pub opts: IntegratorOptions,
}

pub fn resolve(args: &SolveArgs) -> Result<ResolvedSolve> {
    let file = match &args.params {
        Some(p) => Some(Params::load(p)?),
        None => None,
    };
    let params_path = args.params.clone().unwrap_or_default();
    let from_file = |table: &str, key: &str| format!("{}: [{table}] {key}", params_path.display());
    let model_name = match (args.model, &file) {
        (Some(m), _) => m,
        (None, Some(f)) => f.model.name,
        (None, None) => bail!("--model is required (or --params FILE)"),
    };
    let aspect_ratio = match (args.aspect_ratio, &file) {
        (Some(r), _) => {
            foamfit::limits::aspect_ratio("--aspect-ratio", r).map_err(anyhow::Error::msg)?;
            r
        }
        (None, Some(f)) => f.fiber.aspect_ratio,
        (None, None) => bail!("--aspect-ratio is required (or --params FILE)"),
    };
    let mut fiber = file
        .as_ref()
        .map(|f| f.fiber.clone())
        .unwrap_or(FiberParams {
            aspect_ratio,
            equivalent: Equivalent::Zhang,
            volume_fraction: None,
            viscosity_form: Default::default(),
        });
    fiber.aspect_ratio = aspect_ratio;
    if let Some(e) = args.equivalent {
        fiber.equivalent = e;
    }
    if args.volume_fraction.is_some() {
        fiber.volume_fraction = args.volume_fraction;
    }
    // Model parameters: a file's values only apply if it describes the same model.
    let same_model = file.as_ref().is_some_and(|f| f.model.name == model_name);
    let mut model = match (&file, same_model) {
        (Some(f), true) => f.model.clone(),
        _ => ModelParams::named(model_name),
    };
    model.name = model_name;
    if let Some(ci) = &args.ci {
        let c = parse_ci_arg(ci).map_err(|e| anyhow::anyhow!("--ci: {e}"))?;
        if let foamfit::params::CiParam::Value(v) = c {
            foamfit::limits::ci("--ci", v).map_err(anyhow::Error::msg)?;
        }
        model.ci = Some(c);
    }
    if model.ci.is_none() && model_name.uses_ci() {
        if fiber.volume_fraction.is_none() {
            bail!(
                "model '{model_name}' needs --ci (a number, or auto/bay/pt with --volume-fraction)"
            );
        }
        model.ci = Some(parse_ci_arg("auto").map_err(|e| anyhow::anyhow!(e))?);
    }
    if let Some(k) = args.kappa {
        model.kappa = Some(k);
    }
    if model.kappa.is_none() && model_name.uses_kappa() {
        bail!("model '{model_name}' needs --kappa (in (0, 1])");
    }
    if let Some(b) = &args.b {
        let b = parse_finite::<5>(b, "--b")?;
        foamfit::limits::ard_b("--b", &b).map_err(anyhow::Error::msg)?;
        model.b = Some(b);
    }
    if model.b.is_none() && model_name.uses_b() {
        bail!("model '{model_name}' needs --b b1,b2,b3,b4,b5");
    }
    if let Some(d) = &args.d {
        model.d = Some(parse_finite::<3>(d, "--d")?);
    }
    if model.d.is_none() && model_name.uses_d() {
        bail!("model '{model_name}' needs --d D1,D2,D3");
    }
    if let Some(cm) = args.cm {
        model.cm = Some(cm);
    }
    if model.cm.is_none() && model_name.uses_cm() {
        bail!("model '{model_name}' needs --cm (in [0, 1])");
    }
    if let Some(w) = args.omega {
        model.omega = Some(w);
    }
    if model.omega.is_none() && model_name.uses_omega() {
        bail!("model '{model_name}' needs --omega (in [0, 1])");
    }
    if let Some(a) = args.alpha {
        model.alpha = Some(a);
    }
    if let Some(b) = args.beta {
        model.beta = Some(b);
    }
    let closure = ClosureParams {
        name: args
            .closure
            .or(file.as_ref().map(|f| f.closure.name))
            .unwrap_or_default(),
    };
    let flow = if let Some(l) = &args.velocity_gradient {
        l.parse::<VelocityGradient>()?
    } else if let Some(g) = args.shear_rate {
        foamfit::limits::rate("--shear-rate", g).map_err(anyhow::Error::msg)?;
        VelocityGradient::simple_shear(g)
    } else if let Some(fl) = file.as_ref().and_then(|f| f.flow.as_ref()) {
        VelocityGradient::from_rows(fl.velocity_gradient)
    } else {
        VelocityGradient::simple_shear(1.0)
    };
    let flow_source = if args.velocity_gradient.is_some() {
        "--velocity-gradient".to_string()
    } else {
        from_file("flow", "velocity_gradient")
    };
    for (i, row) in flow.rows().iter().enumerate() {
        for (j, &v) in row.iter().enumerate() {
            foamfit::limits::rate(&format!("{flow_source}: L{}{}", i + 1, j + 1), v)
                .map_err(anyhow::Error::msg)?;
        }
    }
    if !args.allow_compressible {
        flow.check_traceless()
            .context("pass --allow-compressible to accept it")?;
    }
    let a0 = if let Some(a) = &args.a0 {
        SymTensor(parse_finite::<6>(a, "--a0")?)
    } else if let Some(i) = file.as_ref().and_then(|f| f.initial.as_ref()) {
        SymTensor(i.a0)
    } else {
        SymTensor([1.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    };
    let solver = file
        .as_ref()
        .and_then(|f| f.solver.clone())
        .unwrap_or_default();
    // Where a solver setting came from, for messages: the flag, or the file and key.
    let source = |flag: &str, given: bool, key: &str| {
        if given {
            flag.to_string()
        } else {
            from_file("solver", key)
        }
    };
    let t_end = args.t_end.or(solver.t_end).context("--t-end is required")?;
    let t_end_src = source("--t-end", args.t_end.is_some(), "t_end");
    if !(t_end.is_finite() && t_end > 0.0) {
        bail!("{t_end_src} must be > 0, got {t_end}");
    }
    let output_interval = args
        .output_interval
        .or(solver.output_interval)
        .unwrap_or(t_end / 1000.0);
    let interval_src = if args.output_interval.is_none() && solver.output_interval.is_none() {
        format!("the default output interval (t_end/1000 of {t_end_src})")
    } else {
        source(
            "--output-interval",
            args.output_interval.is_some(),
            "output_interval",
        )
    };
    if !(output_interval.is_finite() && output_interval > 0.0) {
        bail!("{interval_src} must be > 0, got {output_interval}");
    }
    foamfit::limits::output_times(t_end, output_interval, &interval_src)
        .map_err(anyhow::Error::msg)?;
    let defaults = IntegratorOptions::default();
    let opts = IntegratorOptions {
        scheme: args.scheme.or(solver.scheme).unwrap_or(defaults.scheme),
        dt: args.dt.or(solver.dt).unwrap_or(defaults.dt),
        rtol: args.rtol.or(solver.rtol).unwrap_or(defaults.rtol),
        atol: args.atol.or(solver.atol).unwrap_or(defaults.atol),
        project: args.project,
        ..defaults
    };
    if !(opts.dt.is_finite() && opts.dt > 0.0) {
        bail!(
            "{} must be > 0, got {}",
            source("--dt", args.dt.is_some(), "dt"),
            opts.dt
        );
    }
    for (flag, given, key, v) in [
        ("--rtol", args.rtol.is_some(), "rtol", opts.rtol),
        ("--atol", args.atol.is_some(), "atol", opts.atol),
    ] {
        if !(v.is_finite() && v > 0.0) {
            bail!("{} must be > 0, got {v}", source(flag, given, key));
        }
    }
    let params = Params {
        format: FORMAT,
        fiber,
        model,
        closure,
        flow: None,
        initial: None,
        solver: Some(SolverParams {
            scheme: Some(opts.scheme),
            t_end: Some(t_end),
            ..Default::default()
        }),
        fit: None,
    };
    let origin = args
        .params
        .clone()
        .unwrap_or_else(|| PathBuf::from("command line"));
    // Validate the merged description as if it were a file, naming the field.
    params
        .model_spec()
        .map_err(|e| anyhow::anyhow!("{}: {e}", origin.display()))?;
    Ok(ResolvedSolve {
        params,
        flow,
        a0,
        t_end,
        output_interval,
        opts,
    })
}

/// Writes a trajectory as CSV (`t,A11,A12,A13,A22,A23,A33`).
pub fn write_csv(w: &mut dyn Write, tr: &Trajectory) -> std::io::Result<()> {
    writeln!(w, "t,{}", COMPONENT_NAMES.join(","))?;
    for (t, a) in tr.times.iter().zip(tr.states.iter()) {
        write!(w, "{t}")?;
        for x in a.0 {
            write!(w, ",{x}")?;
        }
        writeln!(w)?;
    }
    Ok(())
}

pub fn run(args: SolveArgs) -> Result<()> {
    let r = resolve(&args)?;
    // Refuse a bad output before solving, so nothing is written for nothing.
    use super::outputs::{check_all, Kind};
    check_all(&[
        ("--out", args.out.as_deref(), Kind::File),
        ("--plot", args.plot.as_deref(), Kind::Plot),
    ])?;
    let spec = r.params.model_spec()?;
    let problem = OrientationProblem::new(spec, r.params.closure.name, r.flow, r.a0)?;
    let times = output_grid(r.t_end, r.output_interval);
    let tr = problem.solve(&times, &r.opts)?;
    let scheme = match r.opts.scheme {
        Scheme::Dopri5 => format!("dopri5 (rtol {:e}, atol {:e})", r.opts.rtol, r.opts.atol),
        s => format!("{s} (dt {})", r.opts.dt),
    };
    eprintln!(
        "foamfit solve: model {} (aspect ratio {:.4}, {}), closure {}, {}, L = {} , shear rate {:.4} 1/s, t_end {} s",
        spec.kind,
        spec.aspect_ratio,
        spec.parameter_summary(),
        r.params.closure.name,
        scheme,
        r.flow,
        r.flow.shear_rate(),
        r.t_end
    );
    eprintln!("  {}", tr.report);
    if let Some(last) = tr.states.last() {
        eprintln!(
            "  A({}) = [{}]",
            r.t_end,
            last.0
                .iter()
                .zip(COMPONENT_NAMES)
                .map(|(x, n)| format!("{n} {x:.6}"))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    match &args.out {
        Some(path) => {
            foamfit::fsutil::write_atomic_with(path, |f| {
                let mut w = std::io::BufWriter::new(f);
                write_csv(&mut w, &tr)?;
                w.flush()
            })
            .with_context(|| format!("writing {}", path.display()))?;
            eprintln!("  wrote {}", path.display());
        }
        None => {
            let stdout = std::io::stdout();
            let mut lock = stdout.lock();
            write_csv(&mut lock, &tr)?;
        }
    }
    if let Some(plot) = &args.plot {
        plot_trajectory(
            plot,
            &tr,
            &format!("{} ({})", spec.kind, r.params.closure.name),
        )?;
        eprintln!("  wrote {}", plot.display());
    }
    Ok(())
}

fn plot_trajectory(path: &Path, tr: &Trajectory, label: &str) -> Result<()> {
    use foamfit::plot::{plot_panels, Color, Panel, Series};
    // All six components: in simple shear A13 and A23 stay zero, in general flows not.
    let panels: Vec<Panel> = (0..6)
        .map(|k| {
            let mut p = Panel::new(COMPONENT_NAMES[k], "t [s]", COMPONENT_NAMES[k]);
            let y = tr.states.iter().map(|a| a.0[k]).collect();
            p.series
                .push(Series::new(label, tr.times.clone(), y).with_color(Color::Blue));
            p.legend = k == 0;
            p
        })
        .collect();
    plot_panels(path, &format!("foamfit solve: {label}"), &panels, 3)
        .with_context(|| format!("--plot {}", path.display()))?;
    Ok(())
}
