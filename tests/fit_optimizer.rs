//! The default optimizer (`ga-lm`: a small GA, then Levenberg-Marquardt) against the
//! paper's (`ga-nm`: GA, then Nelder-Mead): it must reach the same or a lower MSE6 on the
//! bundled SPH data, recover known ARD-RSC parameters from data the model itself made, and
//! be deterministic for a seed. Speed is measured by `scripts/bench-fit.sh`, not here.

mod common;

use common::{foamfit_cmd, run_ok};
use foamfit::numerics::closure::ClosureKind;
use foamfit::numerics::fit::{
    default_integrator, fit_ensemble, fit_target_with, Budget, FitOptions, FitSetup, NoProgress,
    Optimizer, Target,
};
use foamfit::numerics::kinematics::VelocityGradient;
use foamfit::numerics::material::Equivalent;
use foamfit::numerics::micro::{read_ensemble, MicroSeries};
use foamfit::numerics::model::ModelKind;
use foamfit::numerics::params::{FiberParams, Params};
use std::path::{Path, PathBuf};

const SPH_ASPECT_RATIO: f64 = 4.431135;

fn files(volfrac: u32) -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/sph/meyer2020");
    (1..=5)
        .map(|i| root.join(format!("volfrac{volfrac}/{i}/A.csv")))
        .collect()
}

fn sph_setup() -> FitSetup {
    FitSetup {
        aspect_ratio: Equivalent::Zhang.apply(SPH_ASPECT_RATIO),
        closure: ClosureKind::Ibof5,
        flow: VelocityGradient::simple_shear(1.0),
        integrator: default_integrator(),
    }
}

/// MSE6 of the ARD-RSC fit (and its nested FT and RSC) of one volume fraction's mean.
fn ard_rsc_mse6(volfrac: u32, optimizer: Optimizer) -> Vec<f64> {
    let ens = read_ensemble(&files(volfrac)).unwrap();
    let target = Target::from_series(&ens.mean_series()).unwrap();
    fit_target_with(
        ModelKind::ArdRsc,
        &sph_setup(),
        &target,
        Budget::Default,
        optimizer,
        1,
        &NoProgress,
    )
    .unwrap()
    .iter()
    .map(|f| f.mse6)
    .collect()
}

/// The ARD-RSC MSE6 of ga-lm is at most ga-nm's (within 1e-4 relative: on volfrac1 the two
/// end 3e-5 apart on a flat valley) on all three volume fractions; the nested RSC within
/// 1e-3 (it gets the quick budget and only seeds ARD-RSC).
#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "heavy in debug; runs in release (cargo test --release --test fit_optimizer)"
)]
fn ga_lm_reaches_ga_nm_mse6_on_the_sph_data() {
    for volfrac in [1, 10, 30] {
        let nm = ard_rsc_mse6(volfrac, Optimizer::GaNm);
        let lm = ard_rsc_mse6(volfrac, Optimizer::GaLm);
        eprintln!("volfrac{volfrac}: ga-nm {nm:?} ga-lm {lm:?}");
        assert!(
            lm[2] <= nm[2] * (1.0 + 1e-4),
            "volfrac{volfrac} ARD-RSC: {lm:?} vs {nm:?}"
        );
        assert!(
            lm[1] <= nm[1] * (1.0 + 1e-3),
            "volfrac{volfrac} RSC: {lm:?} vs {nm:?}"
        );
        // Nesting holds for ga-lm too.
        assert!(lm[2] <= lm[1] && lm[1] <= lm[0], "volfrac{volfrac}: {lm:?}");
    }
}

/// MSE6 of the fit of `kind` (and its nested FT) to volfrac10's mean.
fn family_mse6(kind: ModelKind, optimizer: Optimizer) -> Vec<f64> {
    let ens = read_ensemble(&files(10)).unwrap();
    let target = Target::from_series(&ens.mean_series()).unwrap();
    fit_target_with(
        kind,
        &sph_setup(),
        &target,
        Budget::Default,
        optimizer,
        1,
        &NoProgress,
    )
    .unwrap()
    .iter()
    .map(|f| f.mse6)
    .collect()
}

/// MRD, iARD-RPR and pARD-RPR start from FT, a corner of their box and a local minimum
/// there; ga-lm must leave it as ga-nm does. On volfrac10 MRD with D3 about 0.3 is 10 %
/// below FT (ga-lm stayed at FT with the small GA), and ga-lm's MSE6 is within 3 % of
/// ga-nm's for all three (ga-nm's MRD optimum, 1.580e-3, is partly integrator noise: its
/// rtol 1e-10 re-solve gives 1.605e-3, ga-lm's 1.616e-3 re-solves to itself).
#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "heavy in debug; runs in release (cargo test --release --test fit_optimizer)"
)]
fn ga_lm_leaves_the_ft_corner_for_mrd_and_the_rpr_families() {
    for kind in [ModelKind::Mrd, ModelKind::IardRpr, ModelKind::PardRpr] {
        let nm = family_mse6(kind, Optimizer::GaNm);
        let lm = family_mse6(kind, Optimizer::GaLm);
        eprintln!("{kind}: ga-nm {nm:?} ga-lm {lm:?}");
        assert!(
            lm[1] <= nm[1] * 1.03,
            "{kind}: ga-lm {lm:?} vs ga-nm {nm:?}"
        );
        assert!(lm[1] < 0.95 * lm[0], "{kind} stayed near FT: {lm:?}");
    }
}

/// Data made by ARD-RSC itself (kappa 0.5, b = 3e-3, -1e-3, 2e-3, -1e-3, 5e-4; aspect
/// ratio 10, 0 to 60 s, solved at rtol 1e-10) are fitted back by `--optimizer ga-lm`.
/// From `A0 = e1e1` in simple shear `A` stays near rank one in the shear plane, where
/// `b2 A` and `b3 A.A` are nearly the same tensor: only a combination of b2 and b3 is
/// determined, and the test does not ask for them. kappa, b1 and b4 are determined
/// (docs/fit.md) and must come back within 1 %, b5 within 20 %, and the fit must explain
/// the data (MSE6 below 1e-7, against 2.6e-3 for FT and 1.3e-4 for RSC).
#[test]
fn ga_lm_recovers_ard_rsc_parameters_from_its_own_data() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("ard.csv");
    run_ok(
        foamfit_cmd()
            .args(["solve", "--aspect-ratio", "10", "--shear-rate", "1"])
            .args(["--model", "ard-rsc", "--kappa", "0.5"])
            .args(["--b", "3e-3,-1e-3,2e-3,-1e-3,5e-4"])
            .args(["--t-end", "60", "--output-interval", "0.5"])
            .args(["--rtol", "1e-10", "--atol", "1e-12"])
            .arg("--out")
            .arg(&csv),
    );
    let out = dir.path().join("ard.toml");
    run_ok(
        foamfit_cmd()
            .args(["fit", "--model", "ard-rsc", "--aspect-ratio", "10"])
            .args(["--optimizer", "ga-lm", "--seed", "3", "--no-realizations"])
            .arg(&csv)
            .arg("--out")
            .arg(&out),
    );
    let p = Params::load(&out).unwrap();
    let mse6 = p.fit.as_ref().unwrap().mse6;
    assert!(mse6 < 1e-7, "MSE6 {mse6}");
    let kappa = p.model.kappa.unwrap();
    let b = p.model.b.unwrap();
    assert!((kappa / 0.5 - 1.0).abs() < 0.01, "kappa {kappa}");
    assert!((b[0] / 3e-3 - 1.0).abs() < 0.01, "b1 {}", b[0]);
    assert!((b[3] / -1e-3 - 1.0).abs() < 0.01, "b4 {}", b[3]);
    assert!((b[4] / 5e-4 - 1.0).abs() < 0.2, "b5 {}", b[4]);
}

fn truncated(series: &MicroSeries, t_max: f64) -> MicroSeries {
    let n = series.times.iter().take_while(|&&t| t <= t_max).count();
    MicroSeries {
        times: series.times[..n].to_vec(),
        states: series.states[..n].to_vec(),
        ..series.clone()
    }
}

/// Two ga-lm fits with the same seed (GA, parallel LM starts and Jacobians, parallel
/// per-realization fits) give identical results, bit for bit.
#[test]
fn ga_lm_is_deterministic_for_a_seed() {
    let ens = read_ensemble(&files(30)).unwrap();
    let mut members: Vec<MicroSeries> = ens.members.iter().map(|m| truncated(m, 30.0)).collect();
    members.truncate(3);
    let ens = foamfit::numerics::micro::average(members).unwrap();
    let opts = FitOptions {
        kind: ModelKind::Rsc,
        setup: sph_setup(),
        budget: Budget::Quick,
        optimizer: Optimizer::GaLm,
        seed: 11,
        realizations: true,
    };
    let a = fit_ensemble(&ens, &opts, &NoProgress).unwrap();
    let b = fit_ensemble(&ens, &opts, &NoProgress).unwrap();
    assert_eq!(a.best.spec, b.best.spec);
    assert_eq!(a.best.mse6, b.best.mse6);
    assert_eq!(a.evaluations, b.evaluations);
    for (x, y) in a.params.iter().zip(&b.params) {
        assert_eq!(x.per_realization, y.per_realization);
        assert_eq!(x.per_realization.len(), 3);
    }
    // A library user gets the params.toml `foamfit fit` writes (Params::from_fit): the
    // same for the same seed but for the measured wall time, and it reads back as written.
    let fiber = FiberParams {
        aspect_ratio: SPH_ASPECT_RATIO,
        equivalent: Equivalent::Zhang,
        volume_fraction: None,
        viscosity_form: Default::default(),
    };
    let mut pa = Params::from_fit(&a, &ens, &opts, fiber.clone());
    let pb = Params::from_fit(&b, &ens, &opts, fiber);
    let (ra, rb) = (pa.fit.as_mut().unwrap(), pb.fit.as_ref().unwrap());
    assert_eq!((ra.mse6, ra.seed, ra.data.len()), (a.best.mse6, 11, 3));
    assert_eq!(ra.parameters["kappa"].per_realization.len(), 3);
    assert_eq!(ra.realization_mse6.len(), 3);
    ra.wall_time_s = rb.wall_time_s;
    assert_eq!(pa, pb);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("rsc.toml");
    pa.save(&path, "written by a test").unwrap();
    assert_eq!(Params::load(&path).unwrap(), pa);
}
