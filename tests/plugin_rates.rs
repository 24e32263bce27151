//! Cross-check of the OpenFOAM plugin's numerics against foamfit's Rust implementation.
//!
//! The plugin (`of-plugin/`) carries its own C++ copy of the IBOF5 closure, the Jacobi
//! eigen-decomposition, the orientation models' rates and the Pipes fiber stress; the
//! `fiberOrientation` function object and the `anisotropicViscosity` fvOption run exactly
//! that code. Its test utility `build/of-plugin/bin/foamfitFiberRates` evaluates it at
//! given points; here ~200 random physical orientation states (mixtures of `p p` dyads),
//! the degenerate states `diag(1,0,0)`, `I/3`, planar, and random traceless velocity
//! gradients (plus simple shear, elongation, rotation and no flow) are sent through it:
//! * the closure and the rates, against `foamfit::numerics::closure::Ibof5` and the models
//!   `ModelSpec::build` makes (FT, RSC, ARD-RSC, MRD, iARD-RPR, pARD-RPR; named by
//!   `plugin::model_name`);
//! * with `-stress`, at the same states and gradients (half of them given a trace) and in
//!   every viscosity form, the fvOption's explicit stress `tau(A, D) - 2 nuImplicit dev(D)`
//!   (all six components) and the directional viscosities, against
//!   `plugin::explicit_fiber_stress` and `material::directional_viscosities`.
//!
//! Finding the utility:
//! * with `CI=true` (or `CI=1`) the plugin must already be built (`scripts/build-plugin.sh`
//!   runs before `cargo test`); a missing utility fails the test;
//! * locally, if OpenFOAM v1912 is installed, `scripts/build-plugin.sh` is run first (an
//!   incremental no-op when nothing changed); if OpenFOAM is absent the test is skipped
//!   with a message.
//!
//! `FOAMFIT_PLUGIN_DIR` overrides the plugin folder (default `<repo>/build/of-plugin`).

mod common;

use common::{openfoam_dir, plugin_utility};
use foamfit::numerics::closure::{Closure, Ibof5};
use foamfit::numerics::kinematics::VelocityGradient;
use foamfit::numerics::material::{directional_viscosities, ViscosityForm};
use foamfit::numerics::model::{ModelKind, ModelSpec};
use foamfit::numerics::tensor::SymTensor;
use foamfit::openfoam::plugin::{
    explicit_fiber_stress, fiber_stress, implicit_viscosity, model_name,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::fmt::Write as _;
use std::path::Path;
use std::process::Command;

/// Relative tolerance, against the largest component of the Rust result.
const REL_TOL: f64 = 1e-10;

/// Number of random orientation states.
const N_RANDOM: usize = 200;

/// The models compared (Jeffery is FT without diffusion), in the order the random
/// parameters are drawn.
const MODELS: [ModelKind; 6] = [
    ModelKind::FolgarTucker,
    ModelKind::Rsc,
    ModelKind::ArdRsc,
    ModelKind::Mrd,
    ModelKind::IardRpr,
    ModelKind::PardRpr,
];

#[derive(Debug, Clone)]
struct Point {
    /// The model and every parameter (also those the model does not use: both sides
    /// ignore them).
    model: ModelSpec,
    a: SymTensor,
    l: [[f64; 3]; 3],
}

impl Point {
    fn input_line(&self) -> String {
        let m = &self.model;
        let mut s = format!(
            "{} {:e} {:e} {:e}",
            model_name(m.kind),
            m.aspect_ratio,
            m.ci,
            m.kappa
        );
        let extra = [m.cm, m.d[0], m.d[1], m.d[2], m.omega, m.alpha, m.beta];
        for v in
            m.b.iter()
                .chain(extra.iter())
                .chain(self.a.0.iter())
                .chain(self.l.iter().flatten())
        {
            write!(s, " {v:e}").unwrap();
        }
        s
    }

    /// foamfit's values: the IBOF5 contraction `A4(A):D` and the model rate.
    fn rust(&self) -> (SymTensor, SymTensor) {
        let flow = VelocityGradient::from_rows(self.l);
        let a4d = Ibof5.a4(&self.a).ddot(flow.d());
        let model = self.model.build().expect("valid random parameters");
        (a4d, model.rate(&self.a, &flow, &Ibof5))
    }
}

/// A mixture of 1 to 4 dyads `p p` with random weights, normalised to unit trace.
fn random_orientation(rng: &mut ChaCha8Rng) -> SymTensor {
    let n = rng.gen_range(1..=4);
    let mut a = SymTensor([0.0; 6]);
    let mut wsum = 0.0;
    for _ in 0..n {
        let p = loop {
            let p: [f64; 3] = [
                rng.gen_range(-1.0..1.0),
                rng.gen_range(-1.0..1.0),
                rng.gen_range(-1.0..1.0),
            ];
            let n2 = p[0] * p[0] + p[1] * p[1] + p[2] * p[2];
            if n2 > 1e-6 && n2 <= 1.0 {
                break p;
            }
        };
        let w: f64 = rng.gen_range(0.01..1.0);
        a = a.add(&SymTensor::aligned(p).scale(w));
        wsum += w;
    }
    a.scale(1.0 / wsum)
}

/// A random traceless velocity gradient with a magnitude between 1e-2 and 1e2.
fn random_gradient(rng: &mut ChaCha8Rng) -> [[f64; 3]; 3] {
    let size = 10f64.powf(rng.gen_range(-2.0..2.0));
    let mut l = [[0.0; 3]; 3];
    for row in l.iter_mut() {
        for v in row.iter_mut() {
            *v = size * rng.gen_range(-1.0..1.0);
        }
    }
    let t = (l[0][0] + l[1][1] + l[2][2]) / 3.0;
    for (i, row) in l.iter_mut().enumerate() {
        row[i] -= t;
    }
    l
}

fn random_parameters(
    rng: &mut ChaCha8Rng,
    kind: ModelKind,
    a: SymTensor,
    l: [[f64; 3]; 3],
) -> Point {
    let kappa = if rng.gen_bool(0.1) {
        1.0
    } else {
        rng.gen_range(0.02..1.0)
    };
    let b = if rng.gen_bool(0.2) {
        // Phelps & Tucker's values (paper, Sect. 4.3)
        [1.924e-4, 5.839e-3, 0.04, 1.168e-5, 0.0]
    } else {
        [
            rng.gen_range(0.0..2e-3),
            rng.gen_range(-1e-2..1e-2),
            rng.gen_range(0.0..0.1),
            rng.gen_range(-1e-4..1e-4),
            rng.gen_range(-1e-3..1e-3),
        ]
    };
    // MRD, iARD-RPR, pARD-RPR parameters (drawn for every point; FT, RSC and ARD-RSC
    // ignore them, on both sides).
    let (cm, d, omega, alpha, beta) = if rng.gen_bool(0.2) {
        // The OFJ's MRD and iARD values, RPR off.
        (0.9977, [1.0, 0.4796, 0.012], 0.9, 0.0, 0.0)
    } else {
        (
            rng.gen_range(0.0..1.0),
            [
                rng.gen_range(0.5..1.5),
                rng.gen_range(0.0..1.0),
                rng.gen_range(0.0..1.0),
            ],
            rng.gen_range(0.5..1.0),
            rng.gen_range(0.0..0.99),
            rng.gen_range(0.0..1.0),
        )
    };
    let model = ModelSpec {
        kind,
        aspect_ratio: rng.gen_range(1.0..60.0),
        ci: rng.gen_range(0.0..0.05),
        kappa,
        b,
        d,
        cm,
        omega,
        alpha,
        beta,
    };
    Point { model, a, l }
}

fn points() -> Vec<Point> {
    let mut rng = ChaCha8Rng::seed_from_u64(20240611);
    let mut pts = Vec::new();
    for _ in 0..N_RANDOM {
        let a = random_orientation(&mut rng);
        for model in MODELS {
            let l = random_gradient(&mut rng);
            pts.push(random_parameters(&mut rng, model, a, l));
        }
    }
    // Degenerate and special states under special flows.
    let states = [
        SymTensor([1.0, 0.0, 0.0, 0.0, 0.0, 0.0]),
        SymTensor::isotropic(),
        SymTensor([0.5, 0.0, 0.0, 0.5, 0.0, 0.0]),
        SymTensor::aligned([1.0, 2.0, 3.0]),
        SymTensor::aligned([0.0, 0.0, 1.0]),
        SymTensor([0.6, 0.1, 0.05, 0.3, -0.02, 0.1]),
    ];
    let flows = [
        [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 0.0]], // simple shear u2 = x1
        [[0.0; 3]; 3],                                       // no flow
        [[1.0, 0.0, 0.0], [0.0, -0.5, 0.0], [0.0, 0.0, -0.5]], // uniaxial elongation
        [[0.0, -2.0, 0.0], [2.0, 0.0, 0.0], [0.0, 0.0, 0.0]], // rigid rotation
        [[0.3, 1.2, -0.4], [0.1, -0.5, 0.8], [0.7, 0.2, 0.2]], // general
    ];
    for a in states {
        for l in flows {
            for model in MODELS {
                pts.push(random_parameters(&mut rng, model, a, l));
            }
        }
    }
    pts
}

/// Runs the utility (with `mode`, e.g. `-stress`, or none) on the input `lines`; returns
/// the `n_out` numbers of each output line, one line per input line.
fn run_lines(exe: &Path, mode: Option<&str>, lines: &[String], n_out: usize) -> Vec<Vec<f64>> {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("points.txt");
    let output = dir.path().join("out.txt");
    let mut text = String::from("# foamfit tests/plugin_rates.rs\n");
    for l in lines {
        text.push_str(l);
        text.push('\n');
    }
    std::fs::write(&input, text).unwrap();

    let out = Command::new(exe)
        .args(mode)
        .arg(&input)
        .arg(&output)
        .env("WM_PROJECT_DIR", openfoam_dir())
        .output()
        .unwrap_or_else(|e| panic!("cannot run {}: {e}", exe.display()));
    assert!(
        out.status.success(),
        "{} failed ({}):\n{}{}",
        exe.display(),
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );

    let result = std::fs::read_to_string(&output).unwrap();
    let rows: Vec<Vec<f64>> = result
        .lines()
        .filter(|l| !l.trim().is_empty() && !l.starts_with('#'))
        .enumerate()
        .map(|(n, line)| {
            let v: Vec<f64> = line
                .split_whitespace()
                .map(|t| {
                    t.parse()
                        .unwrap_or_else(|_| panic!("output line {}: '{t}' is not a number", n + 1))
                })
                .collect();
            assert_eq!(v.len(), n_out, "output line {}: {line}", n + 1);
            v
        })
        .collect();
    assert_eq!(rows.len(), lines.len(), "one output line per point");
    rows
}

/// Runs the utility on the points; returns `(A4:D, rate)` per point.
fn run_utility(exe: &Path, pts: &[Point]) -> Vec<([f64; 6], [f64; 6])> {
    let lines: Vec<String> = pts.iter().map(Point::input_line).collect();
    run_lines(exe, None, &lines, 12)
        .into_iter()
        .map(|v| {
            let mut a4d = [0.0; 6];
            let mut rate = [0.0; 6];
            a4d.copy_from_slice(&v[..6]);
            rate.copy_from_slice(&v[6..]);
            (a4d, rate)
        })
        .collect()
}

/// Largest component difference relative to the largest component of the Rust value.
fn rel_diff(cpp: &[f64; 6], rust: &SymTensor) -> f64 {
    let diff = cpp
        .iter()
        .zip(rust.0.iter())
        .map(|(c, r)| (c - r).abs())
        .fold(0.0, f64::max);
    if diff == 0.0 {
        return 0.0;
    }
    let scale = rust.0.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    diff / scale.max(f64::MIN_POSITIVE)
}

#[derive(Default)]
struct Stats {
    n: usize,
    identical: usize,
    max_rel: f64,
    worst: Option<usize>,
}

impl Stats {
    fn add(&mut self, index: usize, cpp: &[f64; 6], rust: &SymTensor) {
        self.add_rel(index, cpp, rust, rel_diff(cpp, rust));
    }

    /// With the relative difference `r` computed by the caller.
    fn add_rel(&mut self, index: usize, cpp: &[f64; 6], rust: &SymTensor, r: f64) {
        self.n += 1;
        if cpp
            .iter()
            .zip(rust.0.iter())
            .all(|(c, r)| c.to_bits() == r.to_bits() || c == r)
        {
            self.identical += 1;
        }
        if r > self.max_rel || self.worst.is_none() {
            self.max_rel = self.max_rel.max(r);
            self.worst = Some(index);
        }
    }
}

#[test]
fn plugin_closure_and_rates_match_rust() {
    let Some(exe) = plugin_utility("plugin cross-check", "foamfitFiberRates") else {
        return;
    };
    let pts = points();
    let rows = run_utility(&exe, &pts);

    let mut closure = Stats::default();
    let mut rates: Vec<Stats> = MODELS.iter().map(|_| Stats::default()).collect();
    let mut failures = Vec::new();
    for (k, (p, (a4d_cpp, rate_cpp))) in pts.iter().zip(rows.iter()).enumerate() {
        let (a4d, rate) = p.rust();
        assert!(rate.is_finite(), "Rust rate not finite at point {k}: {p:?}");
        closure.add(k, a4d_cpp, &a4d);
        let m = MODELS.iter().position(|&m| m == p.model.kind).unwrap();
        rates[m].add(k, rate_cpp, &rate);
        let (ec, er) = (rel_diff(a4d_cpp, &a4d), rel_diff(rate_cpp, &rate));
        if !(ec <= REL_TOL && er <= REL_TOL) {
            failures.push(format!(
                "point {k} ({}): A4:D rel diff {ec:.3e}, rate rel diff {er:.3e}\n  input: {}\n  \
                 A4:D C++ {a4d_cpp:?}\n  A4:D Rust {:?}\n  rate C++ {rate_cpp:?}\n  rate Rust {:?}",
                model_name(p.model.kind),
                p.input_line(),
                a4d.0,
                rate.0
            ));
        }
    }

    println!(
        "plugin_rates: {} points through {}; max relative difference (tolerance {REL_TOL:e}):",
        pts.len(),
        exe.display()
    );
    println!(
        "  IBOF5 A4:D  {:>4} points, max {:.3e}, bit-identical {}",
        closure.n, closure.max_rel, closure.identical
    );
    for (m, s) in MODELS.iter().zip(rates.iter()) {
        println!(
            "  {:<8} rate {:>4} points, max {:.3e}, bit-identical {}",
            model_name(*m),
            s.n,
            s.max_rel,
            s.identical
        );
    }
    assert!(
        failures.is_empty(),
        "{} of {} points differ beyond {REL_TOL:e}:\n{}",
        failures.len(),
        pts.len(),
        failures.join("\n")
    );
}

#[test]
fn plugin_utility_rejects_malformed_input() {
    let Some(exe) = plugin_utility("plugin cross-check", "foamfitFiberRates") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let stress_ok = "printed 0.1 20 1 0 1 0 0 0 0 0 0 0 0 1 0 0 0 0 0";
    for (name, mode, line) in [
        ("short", None, "FT 10 0.01 1 0 0 0 0 0 1 0 0 0 0 0"),
        (
            "nan-word",
            None,
            "FT 10 0.01 1 0 0 0 0 0 1 0 0 0 0 x 0 0 0 1 0 0 0 0 0",
        ),
        (
            "stress-short",
            Some("-stress"),
            "printed 0.1 20 1 0 1 0 0 0 0 0",
        ),
        (
            "stress-form",
            Some("-stress"),
            &stress_ok.replace("printed", "pipes"),
        ),
        (
            "stress-word",
            Some("-stress"),
            &stress_ok.replace(" 20 ", " twenty "),
        ),
    ] {
        let input = dir.path().join(format!("{name}.txt"));
        std::fs::write(&input, format!("{line}\n")).unwrap();
        let out = Command::new(&exe)
            .args(mode)
            .arg(&input)
            .env("WM_PROJECT_DIR", openfoam_dir())
            .output()
            .unwrap();
        assert!(!out.status.success(), "{name}: accepted a malformed line");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains("line 1"),
            "{name}: error should name the line: {err}"
        );
    }
}

/// An `anisotropicViscosity` input at one of the rate comparison's states: the form,
/// volume fraction, geometric aspect ratio, matrix and implicit viscosities, `A` and `L`.
#[derive(Debug, Clone)]
struct StressPoint {
    form: ViscosityForm,
    phi: f64,
    r: f64,
    nu: f64,
    nu_implicit: f64,
    a: SymTensor,
    l: [[f64; 3]; 3],
}

impl StressPoint {
    fn input_line(&self) -> String {
        let mut s = format!(
            "{} {:e} {:e} {:e} {:e}",
            self.form.foam_name(),
            self.phi,
            self.r,
            self.nu,
            self.nu_implicit
        );
        for v in self.a.0.iter().chain(self.l.iter().flatten()) {
            write!(s, " {v:e}").unwrap();
        }
        s
    }

    /// foamfit's values: `eta11, eta12, eta23` and the explicit stress, with the whole
    /// fiber stress (for the scale of the comparison).
    fn rust(&self) -> ([f64; 3], SymTensor, SymTensor) {
        let eta = directional_viscosities(self.form, self.nu, self.phi, self.r);
        let d = *VelocityGradient::from_rows(self.l).d();
        let a4 = Ibof5.a4(&self.a);
        (
            [eta.eta11, eta.eta12, eta.eta23],
            explicit_fiber_stress(&eta, &self.a, &a4, &d, self.nu_implicit),
            fiber_stress(&eta, &self.a, &a4, &d),
        )
    }
}

/// Every state and velocity gradient of [`points`], in every viscosity form, with a random
/// suspension; half of the gradients get a trace (for the `tr(D)` terms of eq. 10).
fn stress_points() -> Vec<StressPoint> {
    let mut rng = ChaCha8Rng::seed_from_u64(20240612);
    let mut out = Vec::new();
    for p in points() {
        for form in ViscosityForm::ALL {
            let phi = if rng.gen_bool(0.05) {
                0.0
            } else {
                rng.gen_range(0.0..0.6)
            };
            let r = rng.gen_range(1.0..60.0);
            let nu = 10f64.powf(rng.gen_range(-3.0..3.0));
            let nu_implicit = if rng.gen_bool(0.2) {
                0.0
            } else {
                implicit_viscosity(form, nu, phi, r) * rng.gen_range(0.5..1.5)
            };
            let mut l = p.l;
            if rng.gen_bool(0.5) {
                let size = l.iter().flatten().map(|x| x * x).sum::<f64>().sqrt();
                let t = size * rng.gen_range(-1.0..1.0);
                (0..3).for_each(|i| l[i][i] += t);
            }
            out.push(StressPoint {
                form,
                phi,
                r,
                nu,
                nu_implicit,
                a: p.a,
                l,
            });
        }
    }
    out
}

/// The fiber stress of the `anisotropicViscosity` fvOption (`fiberStress::extraStress`,
/// eqs. 9-11, all six components, with its trace terms) against foamfit's
/// `plugin::explicit_fiber_stress`, in every viscosity form.
#[test]
fn plugin_fiber_stress_matches_rust() {
    let Some(exe) = plugin_utility("plugin cross-check", "foamfitFiberRates") else {
        return;
    };
    let pts = stress_points();
    let lines: Vec<String> = pts.iter().map(StressPoint::input_line).collect();
    let rows = run_lines(&exe, Some("-stress"), &lines, 9);

    let mut stats: Vec<Stats> = ViscosityForm::ALL
        .iter()
        .map(|_| Stats::default())
        .collect();
    let (mut max_eta, mut with_trace, mut off_d) = (0.0f64, 0, 0);
    let mut failures = Vec::new();
    for (k, (p, row)) in pts.iter().zip(rows.iter()).enumerate() {
        let (eta, tau, full) = p.rust();
        let cpp: [f64; 6] = row[3..].try_into().unwrap();
        // Relative to the size of the terms, (eta11 + eta12 + eta23 + nuImplicit) max |D_ij|:
        // the stress may nearly vanish by cancellation (it does for an isotropic
        // expansion D = t I, the bulk stress of eq. 10 being zero)
        let d = *VelocityGradient::from_rows(p.l).d();
        let scale = (eta.iter().map(|x| x.abs()).sum::<f64>() + p.nu_implicit)
            * d.0.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let diff = cpp
            .iter()
            .zip(tau.0.iter())
            .map(|(c, r)| (c - r).abs())
            .fold(0.0, f64::max);
        let rel = if diff == 0.0 {
            0.0
        } else {
            diff / scale.max(f64::MIN_POSITIVE)
        };
        let e = eta
            .iter()
            .zip(&row[..3])
            .map(|(r, c)| if r == c { 0.0 } else { (r - c).abs() / r.abs() })
            .fold(0.0, f64::max);
        max_eta = max_eta.max(e);
        let f = ViscosityForm::ALL
            .iter()
            .position(|&f| f == p.form)
            .unwrap();
        stats[f].add_rel(k, &cpp, &tau, rel);
        if d.trace().abs() > 1e-3 * d.0.iter().fold(0.0f64, |m, x| m.max(x.abs())) {
            with_trace += 1;
        }
        // The stress is not along D (what tau:D in simple shear cannot see)
        let along = if d.ddot(&d) > 0.0 {
            d.scale(full.ddot(&d) / d.ddot(&d))
        } else {
            SymTensor::default()
        };
        if full.max_abs_diff(&along) > 1e-3 * full.0.iter().fold(0.0f64, |m, x| m.max(x.abs())) {
            off_d += 1;
        }
        if !(rel <= REL_TOL && e <= 1e-13) {
            failures.push(format!(
                "point {k}: tau rel diff {rel:.3e}, eta rel diff {e:.3e}\n  input: {}\n  \
                 C++ {row:?}\n  Rust eta {eta:?} tau {:?}",
                p.input_line(),
                tau.0
            ));
        }
    }
    println!(
        "plugin_rates: {} stress points through {} -stress ({with_trace} with a trace, \
         {off_d} with stress off D); eta max rel diff {max_eta:.3e}; explicit stress, max \
         relative difference (tolerance {REL_TOL:e}):",
        pts.len(),
        exe.display()
    );
    for (form, s) in ViscosityForm::ALL.iter().zip(stats.iter()) {
        println!(
            "  {:<13} {:>4} points, max {:.3e}, bit-identical {}",
            form.foam_name(),
            s.n,
            s.max_rel,
            s.identical
        );
    }
    assert!(
        with_trace > pts.len() / 3 && off_d > pts.len() / 2,
        "the points must exercise the trace terms and the components off D"
    );
    assert!(
        failures.is_empty(),
        "{} of {} stress points differ:\n{}",
        failures.len(),
        pts.len(),
        failures.join("\n")
    );
}
