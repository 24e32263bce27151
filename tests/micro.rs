//! The SPH shear box (`foamfit micro`): a single fiber's Jeffery half-period against the
//! bundled 1 vol-% data, and a short multi-fiber run against invariants.

use foamfit::numerics::sph::orientation::orientation_tensor;
use foamfit::numerics::sph::run::{run_realization, Schedule, Status};
use foamfit::numerics::sph::{MicroSetup, Preset, Simulation};
use std::sync::atomic::AtomicBool;

fn single_fiber() -> MicroSetup {
    let mut s = Preset::Meyer2020.setup();
    s.volume_fraction = 1.0 / 675.0; // one 5-particle fiber in the 15 dx box
    s
}

/// A11 of one fiber over strain `gamma_end`, sampled every `every` steps.
fn a11_history(s: &MicroSetup, gamma_end: f64, every: u64) -> Vec<(f64, f64)> {
    let d = s.derived();
    let mut sim = Simulation::new(s, &d, 1, d.dt).unwrap();
    assert_eq!(sim.state.n_fibers, 1);
    let steps = (gamma_end / s.shear_rate / d.dt).ceil() as u64;
    let mut out = Vec::new();
    for k in 0..steps {
        sim.step().unwrap();
        if k % every == 0 {
            let a = orientation_tensor(&sim.state, &sim.bx());
            out.push((sim.state.time * s.shear_rate, a[0][0]));
        }
    }
    out
}

#[test]
fn a_single_fiber_flips_back_within_the_jeffery_range() {
    // A free 5-particle chain starting along x1 (the gradient direction) turns into the
    // flow and flips back after half a Jeffery period, pi (r_e + 1/r_e) / G: between a
    // sphere's 2 pi and the geometric ratio's 14.63 strain units (Zhang's equivalent
    // ratio 3.70: 12.47). The first flip, from the affine start, takes 10.0 here
    // (docs/micro.md); the bundled 1 vol-% runs (7 fibers) flip at 11-12.9.
    let s = single_fiber();
    let h = a11_history(&s, 12.5, 20);
    let aligned = h
        .iter()
        .position(|p| p.1 < 0.05)
        .expect("the fiber turns into the flow direction");
    let &(g_max, a_max) = h[aligned..]
        .iter()
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap();
    // the orbit closes: back to (nearly) along x1
    assert!(a_max > 0.9, "A11 returns to {a_max} only (at {g_max})");
    assert!(
        (9.0..14.63).contains(&g_max),
        "half period {g_max} strain units (measured 10.0; Zhang 12.47, geometric 14.63)"
    );
}

#[test]
fn a_short_multi_fiber_run_keeps_its_invariants() {
    let mut s = Preset::Meyer2020.setup();
    s.box_edge = 10;
    s.volume_fraction = 0.1;
    s.end_time = 1.0;
    s.output_interval = 0.1;
    let d = s.derived();
    let schedule = Schedule::new(&s, &d, 1.0);
    let dir = tempfile::tempdir().unwrap();
    let rec = run_realization(
        dir.path(),
        &s,
        &schedule,
        1,
        false,
        &AtomicBool::new(false),
        &|_| {},
    )
    .unwrap();
    assert_eq!(rec.status, Status::Finished);
    assert_eq!(rec.rows, 11);
    assert_eq!(rec.fibers, 20);
    // the orientation tensor: trace 1, positive semi-definite
    assert!(rec.max_trace_drift < 1e-12, "{}", rec.max_trace_drift);
    assert!(rec.min_eigenvalue > -1e-12, "{}", rec.min_eigenvalue);
    // momentum: every force is pairwise antisymmetric but the friction moment's forces on
    // a bent chain; the crossings of the x1 faces are accounted
    assert!(
        rec.momentum_drift < 1e-3,
        "momentum drift {} (per particle, over G C)",
        rec.momentum_drift
    );
    // no fiber passes through another: the contact overlap stays below the force's cap
    assert!(
        rec.max_contact_overlap < 0.5,
        "overlap {} d",
        rec.max_contact_overlap
    );
    assert!(
        rec.max_density_variation < 0.3 && rec.max_link_strain < 0.1,
        "{rec:?}"
    );
    // the series reads back as micro data, in the bundled data's ten-column layout
    let series = foamfit::numerics::micro::read_series(&dir.path().join("1/A.csv")).unwrap();
    assert_eq!(series.layout, foamfit::numerics::micro::Layout::Full9);
    assert_eq!(series.times.len(), 11);
    assert!(series.states[10].get(0, 0) < 0.9, "the fibers turn");
}

#[test]
fn the_result_does_not_depend_on_the_number_of_threads() {
    let mut s = Preset::Meyer2020.setup();
    s.box_edge = 8;
    s.volume_fraction = 0.1;
    let d = s.derived();
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut sim = Simulation::new(&s, &d, 3, d.dt).unwrap();
            for _ in 0..200 {
                sim.step().unwrap();
            }
            sim.state
        })
    };
    assert_eq!(
        run(1),
        run(2),
        "the gather loops give the same numbers on any thread count"
    );
}
