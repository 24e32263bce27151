//! The `fiberOrientation` function object's optional RK4 sub-stepping of the orientation
//! source (`maxStrainPerSubstep s;`), through OpenFOAM for real.
//!
//! A small uniform simple-shear cuboid (4 x 4 x 4 cells, G = 1/s, Table 4 ARD-RSC from
//! `diag(1,0,0)`, Newtonian, projection on, 10 s) at the large time steps G dt = 0.5 and
//! 1.0, written with foamfit's own case writer and run with its runner, once without the
//! entry and once with `maxStrainPerSubstep 0.05` (10 and 20 RK4 sub-steps per step):
//!
//! * without the entry the plugin is the paper's explicit Euler: equal to foamfit's Euler
//!   at the same dt to 1e-10 (as `tests/cuboid.rs` requires; measured ~1e-15, the linear
//!   solver's tolerance), and `maxStrainPerSubstep 0` writes byte-identical fields;
//! * with it, the centre cell is within 1e-4 of foamfit's Dormand-Prince solution
//!   (rtol 1e-10) and at least 100 times closer than without, it equals foamfit's RK4 at
//!   dt/n (the same stage sums), no cell needs projecting and A stays uniform;
//! * a negative `maxStrainPerSubstep` stops the run with a message.
//!
//! Each case is 10 to 20 steps (well under a second of pimpleFoam). Needs Debian's
//! OpenFOAM v1912 and the plugin (`scripts/build-plugin.sh`); with `CI=true` (or
//! `1`/`yes`) a missing OpenFOAM or plugin fails the tests, locally they are skipped with
//! a message. `FOAMFIT_PLUGIN_DIR` overrides the plugin folder (default
//! `<repo>/build/of-plugin`).

mod common;

use common::{openfoam_ready, write_shear_cuboid};
use foamfit::numerics::closure::ClosureKind;
use foamfit::numerics::integrate::{IntegratorOptions, Scheme};
use foamfit::numerics::simulation::OrientationProblem;
use foamfit::openfoam::check::crosscheck::{crosscheck, largest, max_diff, Crosscheck};
use foamfit::openfoam::run::{run_case, RunOptions};
use std::fs;
use std::path::Path;

/// The sub-step strain of the test.
const STRAIN: f64 = 0.05;

/// End time of the cases, s.
const END_TIME: f64 = 10.0;

/// Writes the cuboid at `dt` into `dir`, with `extra` lines added to the
/// `fiberOrientation` entry of `controlDict` (after `projection`).
fn write_case(dir: &Path, dt: f64, extra: &str) {
    write_shear_cuboid(dir, dt, END_TIME, extra);
}

/// Writes and runs a case; returns foamfit's cross-check of it and the solver log.
fn run(dir: &Path, dt: f64, extra: &str) -> (Crosscheck, String) {
    write_case(dir, dt, extra);
    let summary = run_case(dir, &RunOptions::default(), |_| {})
        .unwrap_or_else(|e| panic!("{}: run failed: {e}", dir.display()));
    assert_eq!(summary.steps, (END_TIME / dt).round() as usize);
    let cc = crosscheck(dir, None).expect("crosscheck");
    let log = fs::read_to_string(dir.join("log.pimpleFoam")).unwrap();
    (cc, log)
}

/// The function object's execute lines.
fn execute_lines(log: &str) -> Vec<&str> {
    log.lines()
        .filter(|l| l.starts_with("fiberOrientation fiberOrientation execute: "))
        .collect()
}

/// Without and with sub-stepping at `dt`, against foamfit's Euler, Dormand-Prince and RK4.
fn check_dt(dt: f64, n_expected: usize) {
    let tmp = tempfile::tempdir().unwrap();
    let (plain, plain_log) = run(&tmp.path().join("plain"), dt, "");
    let (sub, sub_log) = run(
        &tmp.path().join("substep"),
        dt,
        &format!("maxStrainPerSubstep {STRAIN};"),
    );
    let n_cells = plain.n_cells;

    // Without the entry: the paper's explicit Euler, and the log line as before.
    let euler_diff = plain.max_abs_diff();
    assert!(
        euler_diff <= 1e-10,
        "dt {dt}: without maxStrainPerSubstep, OpenFOAM differs from foamfit's Euler by {euler_diff}"
    );
    let lines = execute_lines(&plain_log);
    assert_eq!(lines.len(), plain.times.len() - 1, "{plain_log}");
    for l in &lines {
        assert!(l.contains(", projected cells = "), "{l}");
        assert!(!l.contains("substep"), "{l}");
    }
    assert!(!plain_log.contains("maxStrainPerSubstep"), "{plain_log}");

    // With it: the log reports n and the number of sub-stepped cells; RK4 stays physical.
    let want =
        format!(", projected cells = 0, max substeps = {n_expected}, substepped cells = {n_cells}");
    let lines = execute_lines(&sub_log);
    assert_eq!(lines.len(), sub.times.len() - 1, "{sub_log}");
    for l in &lines {
        assert!(
            l.ends_with(&want),
            "dt {dt}: '{l}' does not end with '{want}'"
        );
    }
    assert!(
        sub_log.contains(&format!(
            "RK4 sub-steps of the source with maxStrainPerSubstep {STRAIN}"
        )),
        "{sub_log}"
    );
    // A uniform flow keeps A uniform (every cell takes the same n).
    let spread = sub.spread.iter().cloned().fold(0.0, f64::max);
    assert!(spread <= 1e-12, "dt {dt}: spread over cells {spread}");

    // Both against the converged ODE solution.
    let err_plain = largest(&plain.reference_diff().0);
    let err_sub = largest(&sub.reference_diff().0);
    eprintln!(
        "G dt = {dt}: |OpenFOAM - dopri5 1e-10| = {err_plain:.3e} (Euler), {err_sub:.3e} \
         (maxStrainPerSubstep {STRAIN}, {n_expected} RK4 sub-steps), ratio {:.0}; \
         |OpenFOAM - foamfit Euler| = {euler_diff:.1e} without the entry",
        err_plain / err_sub
    );
    assert!(err_sub < 1e-4, "dt {dt}: sub-stepped error {err_sub}");
    // What `foamfit crosscheck` holds each case to: Euler without, dopri5 with the entry.
    assert!(!plain.object.substeps() && sub.object.substeps());
    assert_eq!(
        plain.checked_diff(),
        (euler_diff, "foamfit Euler at deltaT")
    );
    assert_eq!(sub.checked_diff(), (err_sub, "dopri5 reference"));
    assert!(
        err_sub * 100.0 <= err_plain,
        "dt {dt}: sub-stepped error {err_sub} not 100 x below the Euler error {err_plain}"
    );

    // The local ODE is foamfit's RK4 at dt/n, stage for stage.
    let problem = OrientationProblem::new(sub.spec, ClosureKind::Ibof5, sub.flow, sub.a0).unwrap();
    let rk4 = problem
        .solve(
            &sub.times,
            &IntegratorOptions {
                scheme: Scheme::Rk4,
                dt: dt / n_expected as f64,
                ..IntegratorOptions::default()
            },
        )
        .unwrap();
    let rk4_diff = largest(&max_diff(&sub.times, &sub.openfoam, &rk4.states));
    eprintln!(
        "G dt = {dt}: |OpenFOAM sub-stepped - foamfit RK4 at dt/{n_expected}| = {rk4_diff:.1e}"
    );
    assert!(
        rk4_diff <= 1e-12,
        "dt {dt}: differs from foamfit's RK4 by {rk4_diff}"
    );
}

#[test]
fn substepping_at_g_dt_half() {
    if !openfoam_ready("OpenFOAM sub-stepping", "substepping_at_g_dt_half") {
        return;
    }
    check_dt(0.5, 10);
}

#[test]
fn substepping_at_g_dt_one() {
    if !openfoam_ready("OpenFOAM sub-stepping", "substepping_at_g_dt_one") {
        return;
    }
    check_dt(1.0, 20);
}

#[test]
fn zero_is_off_and_negative_is_refused() {
    if !openfoam_ready(
        "OpenFOAM sub-stepping",
        "zero_is_off_and_negative_is_refused",
    ) {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let dt = 1.0;
    // 0 is the same as no entry, byte for byte.
    let absent = tmp.path().join("absent");
    let zero = tmp.path().join("zero");
    run(&absent, dt, "");
    run(&zero, dt, "maxStrainPerSubstep 0;");
    for n in 1..=(END_TIME / dt).round() as usize {
        let t = n.to_string();
        let a = fs::read(absent.join(&t).join("A")).unwrap();
        let b = fs::read(zero.join(&t).join("A")).unwrap();
        assert!(a == b, "A at t = {t} differs between no entry and 0");
    }
    // A negative value stops the run and says why.
    let bad = tmp.path().join("negative");
    write_case(&bad, dt, "maxStrainPerSubstep -0.05;");
    let e = run_case(&bad, &RunOptions::default(), |_| {})
        .expect_err("a negative maxStrainPerSubstep must fail");
    let log = fs::read_to_string(bad.join("log.pimpleFoam")).unwrap();
    assert!(
        log.contains("maxStrainPerSubstep must be finite and >= 0"),
        "{e}\n{log}"
    );
}
