//! Fits on the bundled SPH data (`data/sph/meyer2020`).
//!
//! The light tests run in debug builds on the first 40 s of the volfrac10 data. The full
//! fits on volfrac1, volfrac10 and volfrac30 (about 11 s in release) run in release builds
//! only (`cargo test --release --test fit_sph`); in debug they are ignored.

mod common;

use common::foamfit_cmd;
use foamfit::numerics::closure::ClosureKind;
use foamfit::numerics::fit::{
    default_integrator, fit_ensemble, fit_target, Budget, FitOptions, FitSetup, NoProgress, Target,
};
use foamfit::numerics::kinematics::VelocityGradient;
use foamfit::numerics::material::Equivalent;
use foamfit::numerics::micro::{read_ensemble, Ensemble, MicroSeries};
use foamfit::numerics::model::ModelKind;
use foamfit::numerics::params::Params;
use std::path::{Path, PathBuf};

const SPH_ASPECT_RATIO: f64 = 4.431135;

fn files(volfrac: u32) -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/sph/meyer2020");
    (1..=5)
        .map(|i| root.join(format!("volfrac{volfrac}/{i}/A.csv")))
        .collect()
}

fn setup() -> FitSetup {
    FitSetup {
        aspect_ratio: Equivalent::Zhang.apply(SPH_ASPECT_RATIO),
        closure: ClosureKind::Ibof5,
        flow: VelocityGradient::simple_shear(1.0),
        integrator: default_integrator(),
    }
}

fn truncated(series: &MicroSeries, t_max: f64) -> MicroSeries {
    let n = series.times.iter().take_while(|&&t| t <= t_max).count();
    MicroSeries {
        times: series.times[..n].to_vec(),
        states: series.states[..n].to_vec(),
        ..series.clone()
    }
}

#[test]
fn bundled_data_reads_and_averages() {
    let ens: Ensemble = read_ensemble(&files(10)).unwrap();
    assert_eq!(ens.members.len(), 5);
    assert!(!ens.interpolated);
    assert_eq!(ens.times.len(), 1003);
    assert!((ens.times[1002] - 146.298).abs() < 1e-3);
    // A(0) = e1 e1 and the band contains the mean.
    assert!((ens.mean[0].0[0] - 1.0).abs() < 1e-12);
    for k in 0..ens.times.len() {
        for c in 0..6 {
            assert!(ens.min[k].0[c] <= ens.mean[k].0[c] + 1e-15);
            assert!(ens.mean[k].0[c] <= ens.max[k].0[c] + 1e-15);
        }
    }
    for m in &ens.members {
        assert_eq!(m.sha256.len(), 64);
    }
}

#[test]
fn nested_models_are_never_worse_on_sph_data() {
    let ens = read_ensemble(&files(10)).unwrap();
    let mean = truncated(&ens.mean_series(), 40.0);
    let target = Target::from_series(&mean).unwrap();
    let fits = fit_target(
        ModelKind::ArdRsc,
        &setup(),
        &target,
        Budget::Quick,
        5,
        &NoProgress,
    )
    .unwrap();
    let kinds: Vec<ModelKind> = fits.iter().map(|f| f.spec.kind).collect();
    assert_eq!(
        kinds,
        vec![ModelKind::FolgarTucker, ModelKind::Rsc, ModelKind::ArdRsc]
    );
    let (ft, rsc, ard) = (fits[0].mse6, fits[1].mse6, fits[2].mse6);
    assert!(rsc <= ft, "RSC {rsc} worse than FT {ft}");
    assert!(ard <= rsc, "ARD-RSC {ard} worse than RSC {rsc}");
    // Physically valid parameters.
    assert!(fits[0].spec.ci >= 0.0);
    assert!(fits[1].spec.kappa > 0.0 && fits[1].spec.kappa <= 1.0);
    assert!(fits[2].spec.b[0] >= 0.0);
}

#[test]
fn fits_are_deterministic_for_a_seed() {
    let ens = read_ensemble(&files(30)).unwrap();
    let mut members: Vec<MicroSeries> = ens.members.iter().map(|m| truncated(m, 30.0)).collect();
    members.truncate(2);
    let ens = foamfit::numerics::micro::average(members).unwrap();
    let opts = FitOptions {
        kind: ModelKind::FolgarTucker,
        setup: setup(),
        budget: Budget::Quick,
        optimizer: Default::default(),
        seed: 11,
        realizations: true,
    };
    let a = fit_ensemble(&ens, &opts, &NoProgress).unwrap();
    let b = fit_ensemble(&ens, &opts, &NoProgress).unwrap();
    assert_eq!(a.best.spec, b.best.spec);
    assert_eq!(a.best.mse6, b.best.mse6);
    assert_eq!(a.params[0].per_realization, b.params[0].per_realization);
    assert_eq!(a.params[0].per_realization.len(), 2);
}

/// The CLI on the full data of one volume fraction, all three models; returns MSE6s.
fn cli_fits(volfrac: u32, budget: &str) -> Vec<f64> {
    let dir = tempfile::tempdir().unwrap();
    let mut out = vec![];
    for model in ["ft", "rsc", "ard-rsc"] {
        let toml = dir.path().join(format!("{model}.toml"));
        let o = foamfit_cmd()
            .args(["fit", "--model", model, "--aspect-ratio", "4.431135"])
            .args(["--budget", budget])
            .args(files(volfrac))
            .arg("--out")
            .arg(&toml)
            .arg("--plot")
            .arg(dir.path().join(format!("{model}.png")))
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let p = Params::load(&toml).unwrap();
        assert!(dir.path().join(format!("{model}.png")).exists());
        out.push(p.fit.unwrap().mse6);
    }
    out
}

#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "heavy in debug; runs in release (cargo test --release --test fit_sph)"
)]
fn full_fits_order_ft_rsc_ard_rsc_on_all_volume_fractions() {
    for volfrac in [1, 10, 30] {
        let m = cli_fits(volfrac, "default");
        eprintln!(
            "volfrac{volfrac}: ft {:.4e} rsc {:.4e} ard-rsc {:.4e}",
            m[0], m[1], m[2]
        );
        assert!(m[1] <= m[0] * (1.0 + 1e-9), "volfrac{volfrac}: {m:?}");
        assert!(m[2] <= m[1] * (1.0 + 1e-9), "volfrac{volfrac}: {m:?}");
    }
}
