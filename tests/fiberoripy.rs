//! Independent cross-check: foamfit's FT, RSC and ARD-RSC rates with IBOF5 against
//! fiberoripy's (a separate Python implementation, MIT), at 120 random orientation states
//! and traceless velocity gradients. The data were written by `scripts/fiberoripy-rates.py`
//! (fiberoripy 1.4.0); Python is not needed to run this test.

use foamfit::numerics::closure::Ibof5;
use foamfit::numerics::kinematics::VelocityGradient;
use foamfit::numerics::model::{shape_factor, ArdRsc, FolgarTucker, OrientationModel, Rsc};
use foamfit::numerics::tensor::SymTensor;

#[test]
fn rates_match_fiberoripy() {
    let text = include_str!("data/fiberoripy/rates.csv");
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let header = lines.next().expect("header");
    assert!(header.starts_with("model,r,ci,kappa"));
    let mut n = 0;
    let mut worst: f64 = 0.0;
    for line in lines {
        let f: Vec<&str> = line.split(',').collect();
        let v: Vec<f64> = f[1..].iter().map(|x| x.parse().expect("number")).collect();
        let (r, ci, kappa) = (v[0], v[1], v[2]);
        let b = [v[3], v[4], v[5], v[6], v[7]];
        let a = SymTensor([v[8], v[9], v[10], v[11], v[12], v[13]]);
        let l = [
            [v[14], v[15], v[16]],
            [v[17], v[18], v[19]],
            [v[20], v[21], v[22]],
        ];
        let want = SymTensor([v[23], v[24], v[25], v[26], v[27], v[28]]);
        let flow = VelocityGradient::from_rows(l);
        let xi = shape_factor(r);
        let model: Box<dyn OrientationModel> = match f[0] {
            "ft" => Box::new(FolgarTucker { xi, ci }),
            "rsc" => Box::new(Rsc { xi, ci, kappa }),
            "ard-rsc" => Box::new(ArdRsc { xi, kappa, b }),
            other => panic!("unknown model {other}"),
        };
        let got = model.rate(&a, &flow, &Ibof5);
        let scale = want.0.iter().fold(1.0f64, |m, x| m.max(x.abs()));
        let err = got.max_abs_diff(&want) / scale;
        assert!(
            err < 1e-10,
            "{}: rel. error {err:e}\n got {got:?}\nwant {want:?}",
            f[0]
        );
        worst = worst.max(err);
        n += 1;
    }
    assert_eq!(n, 360);
    eprintln!("fiberoripy cross-check: {n} rates, max relative difference {worst:e}");
}

/// MRD, iARD-RPR and pARD-RPR with each of the five closures both codes have (IBOF5,
/// ORW3, hybrid, quadratic, linear) at 40 random states, flows and parameter sets
/// (`tests/data/fiberoripy/rates-ard-families.csv`, fiberoripy 1.4.0). fiberoripy's
/// pARD-RPR has no `beta`, so those rows are at `beta = 0`; iARD-RPR's carry a random
/// `beta` (the RPR code is shared).
#[test]
fn ard_families_match_fiberoripy_with_every_closure() {
    use foamfit::numerics::closure::ClosureKind;
    use foamfit::numerics::model::{IardRpr, Mrd, PardRpr};
    let text = include_str!("data/fiberoripy/rates-ard-families.csv");
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let header = lines.next().expect("header");
    assert!(header.starts_with("model,closure,r,ci,d1,d2,d3,cm,omega,alpha,beta,A11"));
    let mut n = 0;
    let mut worst: std::collections::BTreeMap<(String, String), f64> = Default::default();
    for line in lines {
        let f: Vec<&str> = line.split(',').collect();
        let closure: ClosureKind = f[1].parse().expect("closure");
        let v: Vec<f64> = f[2..].iter().map(|x| x.parse().expect("number")).collect();
        let (r, ci) = (v[0], v[1]);
        let d = [v[2], v[3], v[4]];
        let (cm, omega, alpha, beta) = (v[5], v[6], v[7], v[8]);
        let a = SymTensor([v[9], v[10], v[11], v[12], v[13], v[14]]);
        let l = [
            [v[15], v[16], v[17]],
            [v[18], v[19], v[20]],
            [v[21], v[22], v[23]],
        ];
        let want = SymTensor([v[24], v[25], v[26], v[27], v[28], v[29]]);
        let flow = VelocityGradient::from_rows(l);
        let xi = shape_factor(r);
        let model: Box<dyn OrientationModel> = match f[0] {
            "mrd" => Box::new(Mrd { xi, ci, d }),
            "iard-rpr" => Box::new(IardRpr {
                xi,
                ci,
                cm,
                alpha,
                beta,
            }),
            "pard-rpr" => Box::new(PardRpr {
                xi,
                ci,
                omega,
                alpha,
                beta,
            }),
            other => panic!("unknown model {other}"),
        };
        let c = closure.build();
        let got = model.rate(&a, &flow, c.as_ref());
        let scale = want.0.iter().fold(1.0f64, |m, x| m.max(x.abs()));
        let err = got.max_abs_diff(&want) / scale;
        assert!(
            err < 1e-10,
            "{} / {}: rel. error {err:e}\n got {got:?}\nwant {want:?}",
            f[0],
            f[1]
        );
        let w = worst.entry((f[0].into(), f[1].into())).or_default();
        *w = w.max(err);
        n += 1;
    }
    assert_eq!(n, 600);
    for ((m, c), w) in &worst {
        eprintln!("fiberoripy cross-check: {m:<9} {c:<10} max relative difference {w:.1e}");
    }
    // At least one row per model and closure, and a beta != 0 among iARD-RPR's.
    assert_eq!(worst.len(), 15);
    assert!(text
        .lines()
        .any(|l| l.starts_with("iard-rpr") && !l.contains(",0.0,0.0,")));
}
