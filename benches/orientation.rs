//! Criterion benchmarks of the orientation core: one IBOF5 closure evaluation, one ARD-RSC
//! rate, and one 300 s ARD-RSC simple-shear solve with the paper's Table 4 parameters
//! (dopri5 at rtol 1e-8 and 1e-10, euler and rk4 at dt 0.025).
//!
//! Run: `cargo bench --bench orientation`

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use foamfit::numerics::closure::{Closure, ClosureKind, Ibof5};
use foamfit::numerics::integrate::{output_grid, IntegratorOptions, Scheme};
use foamfit::numerics::kinematics::VelocityGradient;
use foamfit::numerics::material::zhang_equivalent_aspect_ratio;
use foamfit::numerics::model::{ModelKind, ModelSpec};
use foamfit::numerics::simulation::OrientationProblem;
use foamfit::numerics::tensor::SymTensor;

/// The paper's Table 4 ARD-RSC parameters, fibers of r = 22.16 (Zhang, eq. 17).
fn table4() -> ModelSpec {
    ModelSpec {
        kappa: 0.5275,
        b: [8.2314e-4, 2.6519e-12, 0.0099, 6.5115e-15, 2.3331e-14],
        ..ModelSpec::new(ModelKind::ArdRsc, zhang_equivalent_aspect_ratio(22.16))
    }
}

fn bench(c: &mut Criterion) {
    let a = SymTensor([0.6, 0.1, 0.05, 0.3, -0.02, 0.1]);
    c.bench_function("ibof5 closure (A4 from A)", |b| {
        b.iter(|| Ibof5.a4(black_box(&a)))
    });
    let problem = OrientationProblem::new(
        table4(),
        ClosureKind::Ibof5,
        VelocityGradient::simple_shear(1.0),
        SymTensor([1.0, 0.0, 0.0, 0.0, 0.0, 0.0]),
    )
    .unwrap();
    c.bench_function("ard-rsc rate (ibof5)", |b| {
        b.iter(|| problem.rate(black_box(&a)))
    });
    let times = output_grid(300.0, 1.0);
    let mut group = c.benchmark_group("ard-rsc 300 s simple shear");
    for (name, opts) in [
        (
            "dopri5 rtol 1e-8",
            IntegratorOptions {
                rtol: 1e-8,
                atol: 1e-10,
                ..Default::default()
            },
        ),
        (
            "dopri5 rtol 1e-10",
            IntegratorOptions {
                rtol: 1e-10,
                atol: 1e-12,
                ..Default::default()
            },
        ),
        (
            // Explicit steps from A0 = e1e1 leave the PSD set by about -dt^2 in the first
            // step (A12 = dt while A22 = 0), so the fixed-step schemes run with projection.
            "euler dt 0.025 (projected)",
            IntegratorOptions {
                scheme: Scheme::Euler,
                dt: 0.025,
                project: true,
                ..Default::default()
            },
        ),
        (
            "rk4 dt 0.025 (projected)",
            IntegratorOptions {
                scheme: Scheme::Rk4,
                dt: 0.025,
                project: true,
                ..Default::default()
            },
        ),
    ] {
        group.bench_function(name, |b| {
            b.iter(|| problem.solve(black_box(&times), &opts).unwrap())
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
