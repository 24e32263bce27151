//! MRD and iARD(-RPR) against the simple-shear reference curves of the OpenFOAM Journal
//! fiber-orientation code (Ramoa et al. 2025; numbers in `tests/data/ofj/`, see its
//! README): u1 = x2, xi = 1, A0 = I/3, 0..70 s, IBOF and hybrid closures. Their curves
//! are scipy RK45 solutions at rtol = atol = 1e-12; foamfit's dopri5 at the same
//! tolerances must reproduce them to 1e-10 (the fit of the two codes' roundoff and
//! tolerance, measured: 3e-13).

use foamfit::numerics::closure::ClosureKind;
use foamfit::numerics::integrate::IntegratorOptions;
use foamfit::numerics::kinematics::VelocityGradient;
use foamfit::numerics::model::{ModelKind, ModelSpec};
use foamfit::numerics::simulation::OrientationProblem;
use foamfit::numerics::tensor::SymTensor;

/// An aspect ratio whose shape factor is exactly 1 in double precision.
const XI_ONE: f64 = 1e9;

fn curve(text: &str) -> (Vec<f64>, Vec<SymTensor>) {
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("time,A2_0,A2_1,A2_2,A2_3,A2_4,A2_5"));
    let mut t = Vec::new();
    let mut a = Vec::new();
    for line in lines {
        let v: Vec<f64> = line
            .split(',')
            .map(|x| x.parse().expect("number"))
            .collect();
        assert_eq!(v.len(), 7);
        t.push(v[0]);
        a.push(SymTensor([v[1], v[2], v[3], v[4], v[5], v[6]]));
    }
    (t, a)
}

fn max_difference(spec: ModelSpec, closure: ClosureKind, text: &str) -> f64 {
    assert_eq!(spec.xi(), 1.0);
    let (times, want) = curve(text);
    assert_eq!(times.len(), 71);
    let flow = VelocityGradient::from_rows([[0.0, 1.0, 0.0], [0.0; 3], [0.0; 3]]);
    let problem = OrientationProblem::new(spec, closure, flow, SymTensor::isotropic()).unwrap();
    let opts = IntegratorOptions {
        rtol: 1e-12,
        atol: 1e-14,
        ..IntegratorOptions::default()
    };
    let got = problem.solve(&times, &opts).unwrap().states;
    got.iter()
        .zip(&want)
        .map(|(g, w)| g.max_abs_diff(w))
        .fold(0.0, f64::max)
}

#[test]
fn mrd_matches_the_ofj_curves() {
    let spec = ModelSpec {
        ci: 0.0198,
        d: [1.0, 0.4796, 0.0120],
        ..ModelSpec::new(ModelKind::Mrd, XI_ONE)
    };
    for (closure, text) in [
        (ClosureKind::Ibof5, include_str!("data/ofj/IBOF_MRD.csv")),
        (ClosureKind::Hybrid, include_str!("data/ofj/hybrid_MRD.csv")),
    ] {
        let d = max_difference(spec, closure, text);
        eprintln!("MRD, {}: max |dA| = {d:.2e}", closure.name());
        assert!(d < 1e-10, "MRD, {}: max |dA| = {d:e}", closure.name());
    }
}

#[test]
fn iard_rpr_matches_the_ofj_curves() {
    let spec = ModelSpec {
        ci: 0.0562,
        cm: 0.9977,
        ..ModelSpec::new(ModelKind::IardRpr, XI_ONE)
    };
    for (closure, text) in [
        (ClosureKind::Ibof5, include_str!("data/ofj/IBOF_iARD.csv")),
        (
            ClosureKind::Hybrid,
            include_str!("data/ofj/hybrid_iARD.csv"),
        ),
    ] {
        let d = max_difference(spec, closure, text);
        eprintln!("iARD-RPR, {}: max |dA| = {d:.2e}", closure.name());
        assert!(d < 1e-10, "iARD-RPR, {}: max |dA| = {d:e}", closure.name());
    }
}
