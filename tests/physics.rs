//! Physics tests of the orientation core: analytic solutions, published values, invariants,
//! reductions between models, and stability at the extremes.

use foamfit::numerics::closure::ClosureKind;
use foamfit::numerics::integrate::{output_grid, IntegratorOptions, Scheme, SolveError};
use foamfit::numerics::kinematics::VelocityGradient;
use foamfit::numerics::material::{ci_bay, zhang_equivalent_aspect_ratio};
use foamfit::numerics::model::{ModelKind, ModelSpec};
use foamfit::numerics::simulation::{OrientationProblem, ProblemError};
use foamfit::numerics::tensor::SymTensor;

fn spec(kind: ModelKind, r: f64, ci: f64, kappa: f64, b: [f64; 5]) -> ModelSpec {
    ModelSpec {
        ci,
        kappa,
        b,
        ..ModelSpec::new(kind, r)
    }
}

fn tight() -> IntegratorOptions {
    IntegratorOptions {
        rtol: 1e-11,
        atol: 1e-13,
        ..Default::default()
    }
}

/// Jeffery (1922) in simple shear `u2 = G x1`: a fiber in the x1-x2 plane at angle phi from
/// x1 obeys `tan phi = r tan(G t / (r + 1/r))`, period `2 pi (r + 1/r) / G`. `A = p p` with the
/// quadratic closure (exact for `p p`) must follow it.
#[test]
fn jeffery_orbit_matches_the_analytic_solution() {
    for (r, g) in [(5.0, 1.0), (2.0, 3.5), (15.0, 0.2)] {
        let period = 2.0 * std::f64::consts::PI * (r + 1.0 / r) / g;
        let flow = VelocityGradient::simple_shear(g);
        let a0 = SymTensor::aligned([1.0, 0.0, 0.0]);
        let p = OrientationProblem::new(
            spec(ModelKind::Jeffery, r, 0.0, 1.0, [0.0; 5]),
            ClosureKind::Quadratic,
            flow,
            a0,
        )
        .unwrap();
        let times = output_grid(period, period / 97.0);
        let tr = p.solve(&times, &tight()).unwrap();
        let mut worst: f64 = 0.0;
        for (t, a) in tr.times.iter().zip(tr.states.iter()) {
            // Unwrap the angle continuously: phi = atan2(r sin(w t), cos(w t)).
            let w = g * t / (r + 1.0 / r);
            let phi = (r * w.sin()).atan2(w.cos());
            let exact = SymTensor::aligned([phi.cos(), phi.sin(), 0.0]);
            worst = worst.max(a.max_abs_diff(&exact));
        }
        assert!(worst < 1e-8, "r {r} G {g}: max deviation {worst:e}");
        // One period brings A back (as does half a period: p -> -p).
        let back = tr.states.last().unwrap();
        assert!(back.max_abs_diff(&a0) < 1e-8, "r {r}: A(T) = {back:?}");
    }
}

#[test]
fn jeffery_orbits_out_of_plane_are_periodic() {
    let r = 4.0;
    let period = 2.0 * std::f64::consts::PI * (r + 1.0 / r);
    let a0 = SymTensor::aligned([0.6, 0.0, 0.8]);
    let p = OrientationProblem::new(
        spec(ModelKind::Jeffery, r, 0.0, 1.0, [0.0; 5]),
        ClosureKind::Quadratic,
        VelocityGradient::simple_shear(1.0),
        a0,
    )
    .unwrap();
    let tr = p
        .solve(&[0.0, 0.25 * period, 0.5 * period, period], &tight())
        .unwrap();
    // Half a period turns phi by pi: p -> (-p1, -p2, p3), so A13 and A23 flip sign.
    let flipped = SymTensor([a0.0[0], a0.0[1], -a0.0[2], a0.0[3], -a0.0[4], a0.0[5]]);
    assert!(
        tr.states[2].max_abs_diff(&flipped) < 1e-8,
        "{:?}",
        tr.states[2]
    );
    assert!(tr.states[3].max_abs_diff(&a0) < 1e-8, "{:?}", tr.states[3]);
    // Not trivially constant in between.
    assert!(tr.states[1].max_abs_diff(&a0) > 0.1);
}

/// The published numbers for the convention: FT, C_I = 0.0038, r = 22.16 (Zhang),
/// A11(10 s) is about 0.03 with L21 = 1 and about 0.85 with L12 = 1 (the transpose).
#[test]
fn simple_shear_convention() {
    let s = spec(
        ModelKind::FolgarTucker,
        zhang_equivalent_aspect_ratio(22.16),
        0.0038,
        1.0,
        [0.0; 5],
    );
    let a0 = SymTensor([1.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    let right = OrientationProblem::new(
        s,
        ClosureKind::Ibof5,
        VelocityGradient::simple_shear(1.0),
        a0,
    )
    .unwrap()
    .solve(&[0.0, 10.0], &tight())
    .unwrap();
    assert!(
        (right.states[1].get(0, 0) - 0.03).abs() < 0.005,
        "{:?}",
        right.states[1]
    );
    let transposed: VelocityGradient = "0,1,0;0,0,0;0,0,0".parse().unwrap();
    let wrong = OrientationProblem::new(s, ClosureKind::Ibof5, transposed, a0)
        .unwrap()
        .solve(&[0.0, 10.0], &tight())
        .unwrap();
    assert!(
        (wrong.states[1].get(0, 0) - 0.85).abs() < 0.01,
        "{:?}",
        wrong.states[1]
    );
}

/// Steady state of FT in simple shear does not depend on A0 and is reached.
#[test]
fn folgar_tucker_steady_state_is_unique() {
    let s = spec(
        ModelKind::FolgarTucker,
        15.0,
        ci_bay(0.1, 22.16),
        1.0,
        [0.0; 5],
    );
    let flow = VelocityGradient::simple_shear(1.0);
    let mut finals = vec![];
    for a0 in [
        SymTensor([1.0, 0.0, 0.0, 0.0, 0.0, 0.0]),
        SymTensor::isotropic(),
        SymTensor([0.0, 0.0, 0.0, 0.5, 0.0, 0.5]),
    ] {
        let tr = OrientationProblem::new(s, ClosureKind::Ibof5, flow, a0)
            .unwrap()
            .solve(&[0.0, 2000.0], &tight())
            .unwrap();
        finals.push(tr.states[1]);
    }
    assert!(finals[0].max_abs_diff(&finals[1]) < 1e-7);
    assert!(finals[0].max_abs_diff(&finals[2]) < 1e-7);
    // Fibers end up mostly along the flow direction x2.
    assert!(finals[0].get(1, 1) > 0.6);
}

/// ARD-RSC with b = (C_I, 0, 0, 0, 0) is RSC, and RSC with kappa = 1 is FT, along whole
/// trajectories (not only pointwise rates).
#[test]
fn model_reductions_along_trajectories() {
    let flow: VelocityGradient = "0.1,0.7,0;0.9,-0.2,0.3;0,0.4,0.1".parse().unwrap();
    let a0 = SymTensor::isotropic();
    let times = output_grid(50.0, 1.0);
    let solve = |s: ModelSpec| {
        OrientationProblem::new(s, ClosureKind::Ibof5, flow, a0)
            .unwrap()
            .solve(&times, &tight())
            .unwrap()
    };
    let ard = solve(spec(
        ModelKind::ArdRsc,
        12.0,
        0.0,
        0.3,
        [0.004, 0.0, 0.0, 0.0, 0.0],
    ));
    let rsc = solve(spec(ModelKind::Rsc, 12.0, 0.004, 0.3, [0.0; 5]));
    let rsc1 = solve(spec(ModelKind::Rsc, 12.0, 0.004, 1.0, [0.0; 5]));
    let ft = solve(spec(ModelKind::FolgarTucker, 12.0, 0.004, 1.0, [0.0; 5]));
    for i in 0..times.len() {
        assert!(ard.states[i].max_abs_diff(&rsc.states[i]) < 1e-9);
        assert!(rsc1.states[i].max_abs_diff(&ft.states[i]) < 1e-12);
    }
    // And kappa does change the answer (the reduction is not vacuous).
    assert!(rsc.states[10].max_abs_diff(&ft.states[10]) > 1e-3);
}

/// Long solves keep A an orientation tensor: trace 1, PSD, with every model and closure.
#[test]
fn invariants_over_long_solves() {
    let flows: Vec<VelocityGradient> = vec![
        VelocityGradient::simple_shear(1.0),
        "1,0,0;0,-0.5,0;0,0,-0.5".parse().unwrap(),
        "0.2,0.5,-0.1;1.0,-0.3,0.2;0.3,0.1,0.1".parse().unwrap(),
    ];
    let specs = [
        spec(ModelKind::FolgarTucker, 15.0, 0.01, 1.0, [0.0; 5]),
        spec(ModelKind::Rsc, 15.0, 0.01, 0.1, [0.0; 5]),
        spec(
            ModelKind::ArdRsc,
            15.0,
            0.0,
            1.0 / 30.0,
            [1.924e-4, 5.839e-3, 0.04, 1.168e-5, 0.0],
        ),
        spec(
            ModelKind::ArdRsc,
            zhang_equivalent_aspect_ratio(22.16),
            0.0,
            0.5275,
            [8.2314e-4, 2.6519e-12, 0.0099, 6.5115e-15, 2.3331e-14],
        ),
    ];
    for flow in &flows {
        for s in specs {
            for closure in [ClosureKind::Ibof5, ClosureKind::Orw3, ClosureKind::Hybrid] {
                let times = output_grid(1000.0, 10.0);
                let p = OrientationProblem::new(s, closure, *flow, SymTensor::isotropic()).unwrap();
                let opts = IntegratorOptions::default();
                let tr = match p.solve(&times, &opts) {
                    Ok(tr) => tr,
                    // Closures are approximations: with weak diffusion (ARD-RSC, b1 ~ 1e-4)
                    // in a general 3-D flow A can reach a slightly negative eigenvalue
                    // (seen: -4e-6 with IBOF5). That must be a clean stop, and projection
                    // must then carry the solve through.
                    Err(ProblemError::Solve(SolveError::Unphysical { reason, .. })) => {
                        assert_eq!(s.kind, ModelKind::ArdRsc, "{closure} {flow}: {reason}");
                        assert!(reason.contains("eigenvalue"), "{reason}");
                        let projected = IntegratorOptions {
                            project: true,
                            ..opts
                        };
                        let tr = p.solve(&times, &projected).unwrap();
                        assert!(tr.report.projections > 0);
                        tr
                    }
                    Err(e) => panic!("{:?} {closure} {flow}: {e}", s.kind),
                };
                for a in &tr.states {
                    assert!((a.trace() - 1.0).abs() < 1e-10);
                    assert!(
                        a.min_eigenvalue() > -1e-6,
                        "{:?} {closure} {a:?} min eigenvalue {:e}",
                        s.kind,
                        a.min_eigenvalue()
                    );
                }
            }
        }
    }
}

/// Zero velocity gradient: nothing moves, nothing is NaN.
#[test]
fn no_flow_keeps_a() {
    let a0 = SymTensor([0.6, 0.1, 0.0, 0.3, 0.0, 0.1]);
    let flow = VelocityGradient::new(nalgebra::Matrix3::zeros());
    for s in [
        spec(ModelKind::FolgarTucker, 10.0, 0.01, 1.0, [0.0; 5]),
        spec(
            ModelKind::ArdRsc,
            10.0,
            0.0,
            0.5,
            [1e-3, 1e-3, 1e-2, 1e-3, 1e-3],
        ),
    ] {
        for scheme in [Scheme::Euler, Scheme::Rk4, Scheme::Dopri5] {
            let opts = IntegratorOptions {
                scheme,
                ..Default::default()
            };
            let tr = OrientationProblem::new(s, ClosureKind::Ibof5, flow, a0)
                .unwrap()
                .solve(&[0.0, 100.0], &opts)
                .unwrap();
            assert_eq!(tr.states[1], a0);
        }
    }
}

/// kappa -> 0 (RSC with almost no strain-driven change and no diffusion): every solve
/// stays physical and finite, and kappa changes the answer.
#[test]
fn kappa_towards_zero() {
    let a0 = SymTensor([1.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    let flow = VelocityGradient::simple_shear(1.0);
    let mut a11_at_5 = vec![];
    for kappa in [1.0, 0.1, 1e-3, 1e-6] {
        let tr = OrientationProblem::new(
            spec(ModelKind::Rsc, 15.0, 0.01, kappa, [0.0; 5]),
            ClosureKind::Ibof5,
            flow,
            a0,
        )
        .unwrap()
        .solve(&[0.0, 5.0, 300.0], &IntegratorOptions::default())
        .unwrap();
        assert!(tr.report.min_eigenvalue > -1e-6);
        a11_at_5.push(tr.states[1].get(0, 0));
    }
    assert!(a11_at_5.iter().all(|x| x.is_finite()));
    assert!((a11_at_5[0] - a11_at_5[3]).abs() > 1e-3, "{a11_at_5:?}");
}

/// Stability at the extremes: aspect ratio x shear rate x C_I x kappa x A0, 300 strain
/// units each, with dopri5. Every solve either stays an orientation tensor within 1e-8
/// (trace, PSD; symmetry holds by storage) or stops with a clear error naming the time;
/// never NaN, never a hang.
#[test]
fn stability_at_the_extremes() {
    let aligned = SymTensor([1.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    let isotropic = SymTensor::isotropic();
    let planar = SymTensor([0.5, 0.0, 0.0, 0.5, 0.0, 0.0]);
    let opts = IntegratorOptions {
        eigen_tol: 1e-8,
        trace_tol: 1e-8,
        max_steps: 2_000_000,
        ..Default::default()
    };
    let mut ok = 0;
    let mut stopped = vec![];
    for r in [1.01, 5.0, 22.0, 100.0, 1000.0] {
        for g in [1e-3, 1.0, 1e3] {
            for ci in [0.0, 1e-4, 0.1] {
                for kappa in [0.01, 1.0] {
                    for a0 in [aligned, isotropic, planar] {
                        let s = spec(ModelKind::Rsc, r, ci, kappa, [0.0; 5]);
                        let p = OrientationProblem::new(
                            s,
                            ClosureKind::Ibof5,
                            VelocityGradient::simple_shear(g),
                            a0,
                        )
                        .unwrap();
                        let t_end = 300.0 / g;
                        match p.solve(&output_grid(t_end, t_end / 30.0), &opts) {
                            Ok(tr) => {
                                for a in &tr.states {
                                    assert!(a.is_finite());
                                    assert!((a.trace() - 1.0).abs() <= 1e-8);
                                    assert!(a.min_eigenvalue() >= -1e-8);
                                }
                                ok += 1;
                            }
                            Err(ProblemError::Solve(e @ SolveError::Unphysical { .. })) => {
                                let msg = e.to_string();
                                assert!(msg.contains("t = ") && msg.contains("A = ["), "{msg}");
                                stopped.push(format!("r {r} G {g} C_I {ci} kappa {kappa}: {msg}"));
                            }
                            Err(e) => panic!("r {r} G {g} C_I {ci} kappa {kappa}: {e}"),
                        }
                    }
                }
            }
        }
    }
    eprintln!("stability: {ok} of 270 solves stayed physical; stopped cleanly:");
    for s in &stopped {
        eprintln!("  {s}");
    }
    // With diffusion (C_I > 0) every case must run through.
    assert!(stopped.iter().all(|s| s.contains("C_I 0 ")), "{stopped:#?}");
}

/// The same extremes for MRD, iARD-RPR and pARD-RPR: aspect ratio {1.01, 5, 22, 100, 1000}
/// x shear rate {1e-3, 1, 1e3} 1/s (300 strain units) x C_I {0, 1e-4, 0.1} x four
/// parameter sets x A0 {aligned, isotropic, planar random}, IBOF5, dopri5. The sets: MRD
/// with the OFJ's D = (1, 0.4796, 0.012); iARD-RPR with C_M = 0.9977, alpha = 0.9;
/// iARD-RPR with C_M = 0.5, alpha = 0.5 and beta = 0.05/G (beta is a time: the same
/// dimensionless beta G at every rate); pARD-RPR with Omega = 0.9, alpha = 0.9. Every solve
/// either stays physical or stops cleanly (the time and the values, or the step limit);
/// none gives NaN or hangs.
///
/// MRD's and pARD's C follow the order of A's eigenvalues, so their rate jumps where two
/// eigenvalues cross. Near-spheres (r = 1.01) in shear rotate with the vorticity, the
/// two in-plane eigenvalues meet and the rate flips back and forth (a sliding mode):
/// dopri5 crawls and the solve stops at the step limit (200,000 steps here), cleanly.
/// Measured: 399 of 540 stay physical, 132 stop cleanly leaving the physical set (87 at
/// C_I = 0, 45 at C_I = 1e-4), 9 reach the step limit (MRD and pARD at r = 1.01, C_I 0.1).
#[test]
fn stability_at_the_extremes_ard_families() {
    let aligned = SymTensor([1.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    let isotropic = SymTensor::isotropic();
    let planar = SymTensor([0.5, 0.0, 0.0, 0.5, 0.0, 0.0]);
    let opts = IntegratorOptions {
        eigen_tol: 1e-8,
        trace_tol: 1e-8,
        max_steps: 200_000,
        ..Default::default()
    };
    let mut ok = 0;
    let mut total = 0;
    let mut unphysical = vec![];
    let mut step_limit = vec![];
    for r in [1.01, 5.0, 22.0, 100.0, 1000.0] {
        for g in [1e-3, 1.0, 1e3] {
            for ci in [0.0, 1e-4, 0.1] {
                let sets = [
                    ModelSpec {
                        ci,
                        d: [1.0, 0.4796, 0.012],
                        ..ModelSpec::new(ModelKind::Mrd, r)
                    },
                    ModelSpec {
                        ci,
                        cm: 0.9977,
                        alpha: 0.9,
                        ..ModelSpec::new(ModelKind::IardRpr, r)
                    },
                    ModelSpec {
                        ci,
                        cm: 0.5,
                        alpha: 0.5,
                        beta: 0.05 / g,
                        ..ModelSpec::new(ModelKind::IardRpr, r)
                    },
                    ModelSpec {
                        ci,
                        omega: 0.9,
                        alpha: 0.9,
                        ..ModelSpec::new(ModelKind::PardRpr, r)
                    },
                ];
                for s in sets {
                    for (a0_name, a0) in [
                        ("aligned", aligned),
                        ("isotropic", isotropic),
                        ("planar", planar),
                    ] {
                        total += 1;
                        let p = OrientationProblem::new(
                            s,
                            ClosureKind::Ibof5,
                            VelocityGradient::simple_shear(g),
                            a0,
                        )
                        .unwrap();
                        let t_end = 300.0 / g;
                        let what = format!(
                            "{} r {r} G {g} A0 {a0_name} {}",
                            s.kind,
                            s.parameter_summary()
                        );
                        match p.solve(&output_grid(t_end, t_end / 30.0), &opts) {
                            Ok(tr) => {
                                for a in &tr.states {
                                    assert!(a.is_finite(), "{what}");
                                    assert!((a.trace() - 1.0).abs() <= 1e-8, "{what}");
                                    assert!(a.min_eigenvalue() >= -1e-8, "{what}");
                                }
                                ok += 1;
                            }
                            Err(ProblemError::Solve(e @ SolveError::Unphysical { .. })) => {
                                let msg = e.to_string();
                                assert!(msg.contains("t = ") && msg.contains("A = ["), "{msg}");
                                unphysical.push((s, r, format!("{what}: {msg}")));
                            }
                            Err(ProblemError::Solve(e @ SolveError::TooManySteps { .. })) => {
                                step_limit.push((s, r, format!("{what}: {e}")));
                            }
                            Err(e) => panic!("{what}: {e}"),
                        }
                    }
                }
            }
        }
    }
    eprintln!(
        "stability (MRD, iARD-RPR, pARD-RPR): {ok} of {total} solves stayed physical; \
         {} left the physical set, {} reached the step limit:",
        unphysical.len(),
        step_limit.len()
    );
    for (_, _, m) in unphysical.iter().chain(step_limit.iter()) {
        eprintln!("  {m}");
    }
    assert_eq!(total, 540);
    // With strong diffusion (C_I = 0.1) no solve leaves the physical set.
    assert!(
        unphysical.iter().all(|(s, _, _)| s.ci < 0.1),
        "{unphysical:#?}"
    );
    // With weak diffusion (C_I = 1e-4) only the models whose diffusion along the smallest
    // axis is a fraction of C_I (MRD: D3 = 0.012; pARD: 1 - Omega = 0.1) and the RPR with
    // beta > 0 leave it: beta's -2 beta ld_j ld_k term is not zero at a zero eigenvalue (at
    // A0 = planar, ld_1 = -ld_2 in shear, so it drives ld_3 by -2 alpha beta ld_1^2 < 0).
    // iARD-RPR with beta = 0 never does.
    assert!(
        unphysical.iter().all(|(s, _, _)| s.ci == 0.0
            || matches!(s.kind, ModelKind::Mrd | ModelKind::PardRpr)
            || s.beta > 0.0),
        "{unphysical:#?}"
    );
    // Only the eigenvector-ordered models (MRD, pARD) slide at equal eigenvalues, and only
    // for near-spheres (r = 1.01), which rotate with the vorticity.
    assert!(
        step_limit
            .iter()
            .all(|(s, r, _)| matches!(s.kind, ModelKind::Mrd | ModelKind::PardRpr) && *r < 1.1),
        "{step_limit:#?}"
    );
}
