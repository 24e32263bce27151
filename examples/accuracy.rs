//! Accuracy and cost of the integrators on the paper's Folgar-Tucker case
//! (C_I = 0.0038, r = 22.16 mapped by Zhang's eq. 17, simple shear L21 = 1 1/s,
//! A0 = e1 e1, 300 s) and on the paper's Table 4 ARD-RSC case.
//!
//! Run: `cargo run --release --example accuracy`
//!
//! The reference is dopri5 at rtol 1e-12; errors are max |dA_ij| over the 301 output
//! times 0, 1, ..., 300 s; cost is RHS evaluations and wall time relative to dopri5 at
//! rtol 1e-8, all measured in this one run.

use foamfit::numerics::closure::ClosureKind;
use foamfit::numerics::integrate::{output_grid, IntegratorOptions, Scheme, Trajectory};
use foamfit::numerics::kinematics::VelocityGradient;
use foamfit::numerics::material::zhang_equivalent_aspect_ratio;
use foamfit::numerics::model::{ModelKind, ModelSpec};
use foamfit::numerics::simulation::OrientationProblem;
use foamfit::numerics::tensor::SymTensor;
use std::time::Instant;

fn max_err(a: &Trajectory, b: &Trajectory) -> f64 {
    a.states
        .iter()
        .zip(b.states.iter())
        .map(|(x, y)| x.max_abs_diff(y))
        .fold(0.0, f64::max)
}

fn timed(p: &OrientationProblem, times: &[f64], opts: &IntegratorOptions) -> (Trajectory, f64) {
    // Best of several runs, to keep noise from other processes out of the ratios.
    let mut best = f64::INFINITY;
    let mut out = None;
    for _ in 0..5 {
        let t0 = Instant::now();
        let tr = p.solve(times, opts).expect("solve");
        best = best.min(t0.elapsed().as_secs_f64());
        out = Some(tr);
    }
    (out.expect("at least one run"), best)
}

fn study(name: &str, spec: ModelSpec) {
    let p = OrientationProblem::new(
        spec,
        ClosureKind::Ibof5,
        VelocityGradient::simple_shear(1.0),
        SymTensor([1.0, 0.0, 0.0, 0.0, 0.0, 0.0]),
    )
    .expect("problem");
    let times = output_grid(300.0, 1.0);
    let reference = p
        .solve(
            &times,
            &IntegratorOptions {
                rtol: 1e-12,
                atol: 1e-14,
                ..Default::default()
            },
        )
        .expect("reference");
    let a = reference.states.last().expect("states").0;
    println!("\n## {name}\n");
    println!(
        "A(300) (dopri5, rtol 1e-12): A11 {:.6}, A12 {:.6}, A13 {:.1e}, A22 {:.6}, A23 {:.1e}, A33 {:.6}\n",
        a[0], a[1], a[2], a[3], a[4], a[5]
    );
    let (_, t_base) = timed(&p, &times, &IntegratorOptions::default());
    println!("| scheme | setting | max abs error in A | error in A(300) | RHS evaluations | projections | wall time / dopri5(1e-8) |");
    println!("|---|---|---|---|---|---|---|");
    let mut rows: Vec<(String, IntegratorOptions)> = vec![];
    for rtol in [1e-4, 1e-6, 1e-8, 1e-10] {
        rows.push((
            format!("rtol {rtol:.0e}"),
            IntegratorOptions {
                rtol,
                atol: rtol * 1e-2,
                ..Default::default()
            },
        ));
    }
    for scheme in [Scheme::Euler, Scheme::Rk4] {
        for dt in [0.1, 0.05, 0.025, 0.0125] {
            rows.push((
                format!("dt {dt}"),
                IntegratorOptions {
                    scheme,
                    dt,
                    project: true,
                    ..Default::default()
                },
            ));
        }
    }
    for (setting, opts) in rows {
        let (tr, t) = timed(&p, &times, &opts);
        let last = tr
            .states
            .last()
            .expect("states")
            .max_abs_diff(&SymTensor(a));
        println!(
            "| {} | {} | {:.2e} | {:.2e} | {} | {} | {:.2} |",
            opts.scheme,
            setting,
            max_err(&tr, &reference),
            last,
            tr.report.rhs_evaluations,
            tr.report.projections,
            t / t_base
        );
    }
}

fn main() {
    let r = zhang_equivalent_aspect_ratio(22.16);
    study(
        "Folgar-Tucker, C_I = 0.0038, r = 22.16 (Zhang: 15.42), simple shear, 300 s",
        ModelSpec {
            ci: 0.0038,
            ..ModelSpec::new(ModelKind::FolgarTucker, r)
        },
    );
    study(
        "ARD-RSC, paper Table 4, r = 22.16 (Zhang: 15.42), simple shear, 300 s",
        ModelSpec {
            kappa: 0.5275,
            b: [8.2314e-4, 2.6519e-12, 0.0099, 6.5115e-15, 2.3331e-14],
            ..ModelSpec::new(ModelKind::ArdRsc, r)
        },
    );
}
