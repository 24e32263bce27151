//! The `fiberOrientation` function object's orientation sub-cycles (`maxCourant c;`),
//! through OpenFOAM for real.
//!
//! A small uniform simple-shear cuboid (4 x 4 x 4 cells, G = 1/s, Table 4 ARD-RSC from
//! `diag(1,0,0)`, Newtonian, projection on) at G dt = 0.5, written with foamfit's own case
//! writer and run with its runner:
//!
//! * every step takes `n = ceil(Co / c)` cycles, `Co` the largest Courant number of the
//!   step as pimpleFoam reports it (the flow is steady, so its Co is the function object's);
//! * in this uniform flow the transport of a uniform A is zero, so n cycles are n explicit
//!   Euler steps of dt/n: the result equals foamfit's Euler at dt/n (to the linear
//!   solver's tolerance) and is closer to the converged ODE solution than one Euler step
//!   of dt;
//! * `maxCourant 0` writes byte-identical fields to no entry; a negative value stops the
//!   run with a message.
//!
//! Needs Debian's OpenFOAM v1912 and the plugin (`scripts/build-plugin.sh`); with
//! `CI=true` a missing OpenFOAM or plugin fails the tests, locally they are skipped.

mod common;

use common::{openfoam_ready, write_shear_cuboid};
use foamfit::numerics::closure::ClosureKind;
use foamfit::numerics::integrate::{IntegratorOptions, Scheme};
use foamfit::numerics::simulation::OrientationProblem;
use foamfit::openfoam::check::crosscheck::{crosscheck, largest, max_diff};
use foamfit::openfoam::run::{run_case, RunOptions};
use std::fs;
use std::path::Path;

const END_TIME: f64 = 10.0;
const DT: f64 = 0.5;

/// Writes the cuboid into `dir` with `extra` added to the `fiberOrientation` entry.
fn write_case(dir: &Path, extra: &str) {
    write_shear_cuboid(dir, DT, END_TIME, extra);
}

fn run(dir: &Path, extra: &str) -> String {
    write_case(dir, extra);
    run_case(dir, &RunOptions::default(), |_| {})
        .unwrap_or_else(|e| panic!("{}: run failed: {e}", dir.display()));
    fs::read_to_string(dir.join("log.pimpleFoam")).unwrap()
}

/// The largest Courant number pimpleFoam reports per step, and the function object's
/// cycles per step, in order.
fn courant_and_cycles(log: &str) -> (Vec<f64>, Vec<usize>) {
    let co = log
        .lines()
        .filter_map(|l| l.strip_prefix("Courant Number mean: "))
        .map(|rest| {
            let max = rest.split("max: ").nth(1).expect("max Courant number");
            max.trim().parse::<f64>().expect("a number")
        })
        .collect();
    let cycles = log
        .lines()
        .filter(|l| l.starts_with("fiberOrientation fiberOrientation execute: "))
        .map(|l| {
            let n = l
                .rsplit("cycles = ")
                .next()
                .expect("cycles in the log line");
            n.trim().parse::<usize>().expect("a count")
        })
        .collect();
    (co, cycles)
}

#[test]
fn cycles_follow_the_courant_number_and_equal_euler_at_dt_over_n() {
    if !openfoam_ready(
        "OpenFOAM orientation cycles",
        "cycles_follow_the_courant_number",
    ) {
        return;
    }
    let c = 0.5;
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("cycles");
    let log = run(&dir, &format!("maxCourant {c};"));
    assert!(
        log.contains(&format!("orientation cycles of at most Courant number {c}")),
        "{log}"
    );
    let (co, cycles) = courant_and_cycles(&log);
    assert_eq!(cycles.len(), (END_TIME / DT).round() as usize, "{log}");
    assert!(co.len() >= cycles.len());
    let co_max = co.iter().cloned().fold(0.0, f64::max);
    let n = cycles[0];
    assert!(
        n >= 2,
        "the test needs several cycles: Co {co_max}, maxCourant {c}"
    );
    for (k, &m) in cycles.iter().enumerate() {
        // pimpleFoam prints its Co with 10 digits; the function object's own is the same
        // number (steady flow), so n is ceil(Co / c) unless Co / c is a whole number.
        let want = (co[k] / c).ceil() as usize;
        assert_eq!(m, want, "step {k}: Co {} / maxCourant {c}", co[k]);
    }
    // A uniform A in a uniform flow: n explicit Euler steps of dt/n.
    let cc = crosscheck(&dir, None).expect("crosscheck");
    let problem = OrientationProblem::new(cc.spec, ClosureKind::Ibof5, cc.flow, cc.a0).unwrap();
    let euler = problem
        .solve(
            &cc.times,
            &IntegratorOptions {
                scheme: Scheme::Euler,
                dt: DT / n as f64,
                project: true,
                ..IntegratorOptions::default()
            },
        )
        .unwrap();
    let diff = largest(&max_diff(&cc.times, &cc.openfoam, &euler.states));
    let err_cycles = largest(&cc.reference_diff().0);
    eprintln!(
        "{n} cycles per step (Co {co_max:.3}, maxCourant {c}): |OpenFOAM - foamfit Euler at \
         dt/{n}| = {diff:.1e}, |OpenFOAM - dopri5| = {err_cycles:.3e}"
    );
    assert!(
        diff <= 1e-10,
        "differs from foamfit's Euler at dt/{n} by {diff}"
    );

    // One Euler step of dt per step is further from the converged solution.
    let plain = tmp.path().join("plain");
    run(&plain, "");
    let cc_plain = crosscheck(&plain, None).expect("crosscheck");
    let err_plain = largest(&cc_plain.reference_diff().0);
    assert!(
        err_cycles * 1.5 < err_plain,
        "cycles {err_cycles} not clearly closer than one step {err_plain}"
    );
}

#[test]
fn zero_is_off_and_negative_is_refused() {
    if !openfoam_ready(
        "OpenFOAM orientation cycles",
        "zero_is_off_and_negative_is_refused",
    ) {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let absent = tmp.path().join("absent");
    let zero = tmp.path().join("zero");
    run(&absent, "");
    let log = run(&zero, "maxCourant 0;");
    assert!(!log.contains("cycles"), "{log}");
    for k in 1..=(END_TIME / DT).round() as usize {
        let t = format!("{}", k as f64 * DT);
        let a = fs::read(absent.join(&t).join("A")).unwrap();
        let b = fs::read(zero.join(&t).join("A")).unwrap();
        assert!(a == b, "A at t = {t} differs between no entry and 0");
    }
    let bad = tmp.path().join("negative");
    write_case(&bad, "maxCourant -1;");
    let e = run_case(&bad, &RunOptions::default(), |_| {})
        .expect_err("a negative maxCourant must fail");
    let log = fs::read_to_string(bad.join("log.pimpleFoam")).unwrap();
    assert!(
        log.contains("maxCourant must be finite and >= 0"),
        "{e}\n{log}"
    );
}
