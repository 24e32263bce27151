//! Cross-check of the OpenFOAM plugin's numerics against foamfit's Rust implementation.
//!
//! The plugin (`of-plugin/`) carries its own C++ copy of the IBOF5 closure, the Jacobi
//! eigen-decomposition and the FT / RSC / ARD-RSC rates; the `fiberOrientation` function
//! object runs exactly that code. Its test utility `build/of-plugin/bin/foamfitFiberRates`
//! evaluates it at given points; here ~200 random physical orientation states (mixtures of
//! `p p` dyads), the degenerate states `diag(1,0,0)`, `I/3`, planar, and random traceless
//! velocity gradients (plus simple shear, elongation, rotation and no flow) are sent through
//! it and compared with `foamfit::numerics::closure::Ibof5` and `foamfit::numerics::model::{FolgarTucker, Rsc,
//! ArdRsc, Mrd, IardRpr, PardRpr}`.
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
use foamfit::numerics::model::{
    shape_factor, ArdRsc, FolgarTucker, IardRpr, Mrd, OrientationModel, PardRpr, Rsc,
};
use foamfit::numerics::tensor::SymTensor;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::fmt::Write as _;
use std::path::Path;
use std::process::Command;

/// Relative tolerance, against the largest component of the Rust result.
const REL_TOL: f64 = 1e-10;

/// Number of random orientation states.
const N_RANDOM: usize = 200;

#[derive(Debug, Clone, Copy, PartialEq)]
enum Model {
    Ft,
    Rsc,
    ArdRsc,
    Mrd,
    IardRpr,
    PardRpr,
}

impl Model {
    const ALL: [Model; 6] = [
        Model::Ft,
        Model::Rsc,
        Model::ArdRsc,
        Model::Mrd,
        Model::IardRpr,
        Model::PardRpr,
    ];

    fn name(self) -> &'static str {
        match self {
            Model::Ft => "FT",
            Model::Rsc => "RSC",
            Model::ArdRsc => "ARD-RSC",
            Model::Mrd => "MRD",
            Model::IardRpr => "iARD-RPR",
            Model::PardRpr => "pARD-RPR",
        }
    }
}

#[derive(Debug, Clone)]
struct Point {
    model: Model,
    aspect_ratio: f64,
    ci: f64,
    kappa: f64,
    b: [f64; 5],
    cm: f64,
    d: [f64; 3],
    omega: f64,
    alpha: f64,
    beta: f64,
    a: SymTensor,
    l: [[f64; 3]; 3],
}

impl Point {
    fn input_line(&self) -> String {
        let mut s = format!(
            "{} {:e} {:e} {:e}",
            self.model.name(),
            self.aspect_ratio,
            self.ci,
            self.kappa
        );
        let extra = [
            self.cm, self.d[0], self.d[1], self.d[2], self.omega, self.alpha, self.beta,
        ];
        for v in self
            .b
            .iter()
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
        let xi = shape_factor(self.aspect_ratio);
        let model: Box<dyn OrientationModel> = match self.model {
            Model::Ft => Box::new(FolgarTucker { xi, ci: self.ci }),
            Model::Rsc => Box::new(Rsc {
                xi,
                ci: self.ci,
                kappa: self.kappa,
            }),
            Model::ArdRsc => Box::new(ArdRsc {
                xi,
                kappa: self.kappa,
                b: self.b,
            }),
            Model::Mrd => Box::new(Mrd {
                xi,
                ci: self.ci,
                d: self.d,
            }),
            Model::IardRpr => Box::new(IardRpr {
                xi,
                ci: self.ci,
                cm: self.cm,
                alpha: self.alpha,
                beta: self.beta,
            }),
            Model::PardRpr => Box::new(PardRpr {
                xi,
                ci: self.ci,
                omega: self.omega,
                alpha: self.alpha,
                beta: self.beta,
            }),
        };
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

fn random_parameters(rng: &mut ChaCha8Rng, model: Model, a: SymTensor, l: [[f64; 3]; 3]) -> Point {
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
    Point {
        model,
        aspect_ratio: rng.gen_range(1.0..60.0),
        ci: rng.gen_range(0.0..0.05),
        kappa,
        b,
        cm,
        d,
        omega,
        alpha,
        beta,
        a,
        l,
    }
}

fn points() -> Vec<Point> {
    let mut rng = ChaCha8Rng::seed_from_u64(20240611);
    let mut pts = Vec::new();
    for _ in 0..N_RANDOM {
        let a = random_orientation(&mut rng);
        for model in Model::ALL {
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
            for model in Model::ALL {
                pts.push(random_parameters(&mut rng, model, a, l));
            }
        }
    }
    pts
}

/// Runs the utility on the points; returns `(A4:D, rate)` per point.
fn run_utility(exe: &Path, pts: &[Point]) -> Vec<([f64; 6], [f64; 6])> {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("points.txt");
    let output = dir.path().join("rates.txt");
    let mut text = String::from(
        "# model aspectRatio CI kappa b1..b5 CM D1 D2 D3 Omega alpha beta Axx Axy Axz Ayy Ayz Azz L11 L12 L13 L21 L22 L23 L31 L32 L33\n",
    );
    for p in pts {
        text.push_str(&p.input_line());
        text.push('\n');
    }
    std::fs::write(&input, text).unwrap();

    let out = Command::new(exe)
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
    let rows: Vec<([f64; 6], [f64; 6])> = result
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
            assert_eq!(v.len(), 12, "output line {}: {line}", n + 1);
            let mut a4d = [0.0; 6];
            let mut rate = [0.0; 6];
            a4d.copy_from_slice(&v[..6]);
            rate.copy_from_slice(&v[6..]);
            (a4d, rate)
        })
        .collect();
    assert_eq!(rows.len(), pts.len(), "one output line per point");
    rows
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
        let r = rel_diff(cpp, rust);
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
    let mut rates: Vec<Stats> = Model::ALL.iter().map(|_| Stats::default()).collect();
    let mut failures = Vec::new();
    for (k, (p, (a4d_cpp, rate_cpp))) in pts.iter().zip(rows.iter()).enumerate() {
        let (a4d, rate) = p.rust();
        assert!(rate.is_finite(), "Rust rate not finite at point {k}: {p:?}");
        closure.add(k, a4d_cpp, &a4d);
        let m = Model::ALL.iter().position(|&m| m == p.model).unwrap();
        rates[m].add(k, rate_cpp, &rate);
        let (ec, er) = (rel_diff(a4d_cpp, &a4d), rel_diff(rate_cpp, &rate));
        if !(ec <= REL_TOL && er <= REL_TOL) {
            failures.push(format!(
                "point {k} ({}): A4:D rel diff {ec:.3e}, rate rel diff {er:.3e}\n  input: {}\n  \
                 A4:D C++ {a4d_cpp:?}\n  A4:D Rust {:?}\n  rate C++ {rate_cpp:?}\n  rate Rust {:?}",
                p.model.name(),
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
    for (m, s) in Model::ALL.iter().zip(rates.iter()) {
        println!(
            "  {:<8} rate {:>4} points, max {:.3e}, bit-identical {}",
            m.name(),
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
    for (name, line) in [
        ("short", "FT 10 0.01 1 0 0 0 0 0 1 0 0 0 0 0"),
        (
            "nan-word",
            "FT 10 0.01 1 0 0 0 0 0 1 0 0 0 0 x 0 0 0 1 0 0 0 0 0",
        ),
    ] {
        let input = dir.path().join(format!("{name}.txt"));
        std::fs::write(&input, format!("{line}\n")).unwrap();
        let out = Command::new(&exe)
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
