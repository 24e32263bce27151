//! `foamfit solve`: integrate A(t) in a constant velocity gradient.

use anyhow::{bail, Context, Result};
use clap::Args;
use foamfit::numerics::closure::ClosureKind;
use foamfit::numerics::integrate::{output_grid, Scheme, Trajectory};
use foamfit::numerics::kinematics::VelocityGradient;
use foamfit::numerics::material::Equivalent;
use foamfit::numerics::model::ModelKind;
use foamfit::numerics::params::{
    parse_ci_arg, ModelOverrides, Params, ParamsFile, SolveOverrides, SolveSetup,
};
use foamfit::numerics::simulation::OrientationProblem;
use foamfit::numerics::tensor::{SymTensor, COMPONENT_NAMES};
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

/// The flags as overrides of the parameters file: the strings parsed here, the rules
/// (what overrides what, the defaults, the checks) in [`SolveSetup::from_overrides`].
fn overrides(args: &SolveArgs) -> Result<SolveOverrides> {
    let ci = args
        .ci
        .as_deref()
        .map(|ci| parse_ci_arg(ci).map_err(|e| anyhow::anyhow!("--ci: {e}")))
        .transpose()?;
    let b = args
        .b
        .as_deref()
        .map(|b| parse_finite::<5>(b, "--b"))
        .transpose()?;
    let d = args
        .d
        .as_deref()
        .map(|d| parse_finite::<3>(d, "--d"))
        .transpose()?;
    let velocity_gradient = args
        .velocity_gradient
        .as_deref()
        .map(str::parse::<VelocityGradient>)
        .transpose()?;
    let a0 = args
        .a0
        .as_deref()
        .map(|a| parse_finite::<6>(a, "--a0").map(SymTensor))
        .transpose()?;
    Ok(SolveOverrides {
        model: ModelOverrides {
            model: args.model,
            ci,
            kappa: args.kappa,
            b,
            d,
            cm: args.cm,
            omega: args.omega,
            alpha: args.alpha,
            beta: args.beta,
            aspect_ratio: args.aspect_ratio,
            equivalent: args.equivalent,
            volume_fraction: args.volume_fraction,
            closure: args.closure,
        },
        velocity_gradient,
        shear_rate: args.shear_rate,
        allow_compressible: args.allow_compressible,
        a0,
        t_end: args.t_end,
        output_interval: args.output_interval,
        scheme: args.scheme,
        dt: args.dt,
        rtol: args.rtol,
        atol: args.atol,
        project: args.project,
    })
}

/// Everything `solve` needs, after merging the parameters file and the flags.
pub fn resolve(args: &SolveArgs) -> Result<SolveSetup> {
    let params = args.params.as_deref().map(Params::load).transpose()?;
    let overrides = overrides(args)?;
    let file = args
        .params
        .as_deref()
        .zip(params.as_ref())
        .map(|(path, params)| ParamsFile { path, params });
    Ok(SolveSetup::from_overrides(file, &overrides)?)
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
    use foamfit::results::plot::{plot_panels, Color, Panel, Series};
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
