//! The simple-shear cuboid (paper Sect. 3.3.1) through OpenFOAM for real:
//! `foamfit prepare cuboid` -> `foamfit run` -> `foamfit crosscheck`.
//!
//! Cases are short (5 s of the paper's 300 s, 200 steps, about a second of pimpleFoam).
//!
//! Needs Debian's OpenFOAM v1912 and the plugin (`scripts/build-plugin.sh`). With `CI=true`
//! (or `1`/`yes`) a missing OpenFOAM or plugin fails the tests; locally those tests are
//! skipped with a message. The tests that only write cases use a stand-in library file
//! and always run. `FOAMFIT_PLUGIN_DIR` overrides the plugin folder (default
//! `<repo>/build/of-plugin`), for the tests as for `foamfit prepare`.

mod common;

use common::{
    copy_dir, foamfit, foamfit_with_plugin, ok, openfoam_ready, plugin_library, repo, s,
    stand_in_plugin, stderr,
};
use foamfit::openfoam::run::openfoam_command;
use foamfit::openfoam::{read_field, read_vector_field};
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Output;
use std::sync::OnceLock;

const PARAMS: &str = "of-cases/params/ard-rsc-table4.toml";

fn params() -> &'static Path {
    static P: OnceLock<PathBuf> = OnceLock::new();
    P.get_or_init(|| repo().join(PARAMS))
}

/// Writes and runs a 5 s cuboid case with extra `prepare` flags.
fn prepared_and_run(dir: &Path, prepare: &[&str], np: usize) {
    let mut a = vec![
        "prepare",
        "cuboid",
        "--params",
        s(params()),
        "--out",
        s(dir),
        "--end-time",
        "5",
    ];
    a.extend_from_slice(prepare);
    ok(foamfit(&a));
    let np = np.to_string();
    ok(foamfit(&["run", s(dir), "--np", &np]));
}

/// The serial reference case (aniso, dt 0.025, 5 s), run once for all tests. It lives in
/// cargo's test scratch folder (statics are never dropped, so a temporary directory would
/// be left behind) and is replaced at each test run.
fn serial_case() -> &'static Path {
    static CASE: OnceLock<PathBuf> = OnceLock::new();
    CASE.get_or_init(|| {
        let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("cuboid-serial");
        if dir.exists() {
            fs::remove_dir_all(&dir).expect("remove the previous serial case");
        }
        prepared_and_run(&dir, &[], 1);
        dir
    })
}

/// A folder with a stand-in plugin library (for tests that only write cases).
fn fake_plugin_dir() -> tempfile::TempDir {
    let d = tempfile::tempdir().unwrap();
    stand_in_plugin(d.path());
    d
}

fn prepare_with_plugin(plugin: &Path, out: &Path, extra: &[&str]) -> Output {
    let mut a = vec![
        "prepare",
        "cuboid",
        "--params",
        s(params()),
        "--out",
        s(out),
    ];
    a.extend_from_slice(extra);
    foamfit_with_plugin(plugin, &a)
}

#[test]
fn prepare_run_crosscheck_passes() {
    if !openfoam_ready("OpenFOAM cuboid", "prepare_run_crosscheck_passes") {
        return;
    }
    let case = serial_case();
    for log in ["log.blockMesh", "log.writeCellCentres", "log.pimpleFoam"] {
        assert!(case.join(log).is_file(), "{log} kept in the case");
    }
    for t in ["1", "2", "3", "4", "5"] {
        assert!(case.join(t).join("A").is_file(), "A written at t = {t}");
    }
    let out = tempfile::tempdir().unwrap();
    let plot = out.path().join("fig8.png");
    let csv = out.path().join("crosscheck.csv");
    // The measured difference is ~1e-15: far inside the 1e-3.
    let e = ok(foamfit(&[
        "crosscheck",
        s(case),
        "--tol",
        "1e-10",
        "--plot",
        s(&plot),
        "--csv",
        s(&csv),
        "--micro",
        s(&repo().join("data/sph/meyer2020/volfrac10/1/A.csv")),
        s(&repo().join("data/sph/meyer2020/volfrac10/2/A.csv")),
    ]));
    assert!(e.contains("max |dA| ="), "{e}");
    assert!(e.contains("controlDict matches foamfitParams.toml"), "{e}");
    assert!(e.contains("projection on"), "{e}");
    let png = fs::read(&plot).unwrap();
    assert!(png.starts_with(b"\x89PNG"));
    let text = fs::read_to_string(&csv).unwrap();
    assert_eq!(
        text.lines().count(),
        1 + 6,
        "header, t = 0 and 5 write times"
    );
    // The flow stayed the exact shear U = (0, x1, 0).
    let u = read_vector_field(&case.join("5/U")).unwrap();
    let u0 = read_vector_field(&case.join("0/U")).unwrap();
    let dev = u
        .iter()
        .zip(&u0)
        .flat_map(|(a, b)| (0..3).map(move |k| (a[k] - b[k]).abs()))
        .fold(0.0f64, f64::max);
    assert!(dev < 1e-10, "U drifted by {dev}");
}

#[test]
fn newtonian_and_binary_cross_check() {
    if !openfoam_ready("OpenFOAM cuboid", "newtonian_and_binary_cross_check") {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("bin");
    prepared_and_run(
        &dir,
        &[
            "--viscosity",
            "newtonian",
            "--format",
            "binary",
            "--write-interval",
            "1",
        ],
        1,
    );
    assert!(!dir.join("constant/fvOptions").exists());
    let f = read_field(&dir.join("5/A")).unwrap();
    assert_eq!(f.format, foamfit::openfoam::Format::Binary);
    let e = ok(foamfit(&["crosscheck", s(&dir), "--tol", "1e-10"]));
    assert!(e.contains("viscosity newtonian"), "{e}");
    assert!(e.contains("5 write times"), "{e}");
    // No fiber stress: the orientation is the same as with it (uniform A, no force).
    let e = ok(foamfit(&[
        "crosscheck",
        s(&dir),
        "--against",
        s(serial_case()),
        "--against-tol",
        "1e-10",
    ]));
    assert!(e.contains("at 5 common times"), "{e}");
}

#[test]
fn parallel_equals_serial() {
    if !openfoam_ready("OpenFOAM cuboid", "parallel_equals_serial") {
        return;
    }
    let serial = serial_case();
    let tmp = tempfile::tempdir().unwrap();
    let par = tmp.path().join("np2");
    // Compressed ASCII output (v1912 does not compress binary files), reconstructed.
    prepared_and_run(&par, &["--compress"], 2);
    assert!(par.join("processor1").is_dir());
    assert!(par.join("5/A.gz").is_file(), "compressed A");
    assert!(par.join("log.decomposePar").is_file() && par.join("log.reconstructPar").is_file());
    // Cell by cell, every write time, A and U.
    let mut worst = 0.0f64;
    for t in ["1", "2", "3", "4", "5"] {
        for f in ["A", "U"] {
            let a = read_field(&serial.join(t).join(f)).unwrap();
            let b = read_field(&par.join(t).join(f)).unwrap();
            let va = a.expand(800).unwrap();
            let vb = b.expand(800).unwrap();
            assert_eq!(va.len(), vb.len());
            for (x, y) in va.iter().zip(&vb) {
                worst = worst.max((x - y).abs());
            }
        }
    }
    assert!(worst <= 1e-8, "parallel differs from serial by {worst}");
    // The same through the CLI, which also cross-checks the parallel run itself.
    let e = ok(foamfit(&[
        "crosscheck",
        s(&par),
        "--tol",
        "1e-10",
        "--against",
        s(serial),
    ]));
    assert!(e.contains("at 5 common times"), "{e}");
}

#[test]
fn crosscheck_fails_on_a_perturbed_parameter() {
    if !openfoam_ready(
        "OpenFOAM cuboid",
        "crosscheck_fails_on_a_perturbed_parameter",
    ) {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("perturbed");
    copy_dir(serial_case(), &dir);
    // The case claims a different kappa than the one it ran with.
    let cd = dir.join("system/controlDict");
    let text = fs::read_to_string(&cd).unwrap();
    assert!(text.contains("kappa           0.5275;"));
    fs::write(
        &cd,
        text.replace("kappa           0.5275;", "kappa           0.1;"),
    )
    .unwrap();
    let o = foamfit(&["crosscheck", s(&dir)]);
    let e = stderr(&o);
    assert!(!o.status.success(), "crosscheck must fail: {e}");
    assert!(e.contains("exceeds --tol"), "{e}");
    assert!(e.contains("differs from foamfitParams.toml: kappa"), "{e}");
    assert_eq!(
        e.lines().filter(|l| l.starts_with("error:")).count(),
        1,
        "{e}"
    );
}

#[test]
fn run_fails_when_the_plugin_does_not_load() {
    if !openfoam_ready("OpenFOAM cuboid", "run_fails_when_the_plugin_does_not_load") {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("noplugin");
    // Newtonian: without the fvOption, a missing library is only a warning to OpenFOAM.
    ok(foamfit(&[
        "prepare",
        "cuboid",
        "--params",
        s(params()),
        "--out",
        s(&dir),
        "--end-time",
        "0.1",
        "--viscosity",
        "newtonian",
    ]));
    let cd = dir.join("system/controlDict");
    let text = fs::read_to_string(&cd).unwrap();
    let lib = plugin_library();
    let bogus = text.replace(s(&lib), "/nonexistent/libfoamfitFiber.so");
    assert_ne!(bogus, text);
    fs::write(&cd, bogus).unwrap();
    let o = foamfit(&["run", s(&dir)]);
    let e = stderr(&o);
    assert!(!o.status.success(), "run must fail: {e}");
    assert!(e.contains("did not load"), "{e}");
    assert!(e.contains("/nonexistent/libfoamfitFiber.so"), "{e}");
    assert!(dir.join("log.pimpleFoam").is_file());

    // A case whose function object never runs (type unknown): fails as well.
    fs::write(
        &cd,
        text.replace(
            "type            fiberOrientation;",
            "type            fiberOrientationX;",
        ),
    )
    .unwrap();
    let o = foamfit(&["run", s(&dir)]);
    let e = stderr(&o);
    assert!(
        !o.status.success() && e.contains("Unknown function type"),
        "{e}"
    );
}

#[test]
fn dictionaries_are_read_by_foam_dictionary() {
    if !openfoam_ready(
        "OpenFOAM cuboid",
        "dictionaries_are_read_by_foam_dictionary",
    ) {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("dicts");
    ok(foamfit(&[
        "prepare",
        "cuboid",
        "--params",
        s(params()),
        "--out",
        s(&dir),
    ]));
    let value = |file: &str, entry: &str| -> String {
        let o = openfoam_command("foamDictionary")
            .args(["-entry", entry, "-value", file])
            .current_dir(&dir)
            .env("PWD", &dir)
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "foamDictionary {file} {entry}: {}",
            stderr(&o)
        );
        String::from_utf8_lossy(&o.stdout).trim().to_string()
    };
    for f in [
        "system/controlDict",
        "system/fvSchemes",
        "system/fvSolution",
        "system/blockMeshDict",
        "system/decomposeParDict",
        "constant/transportProperties",
        "constant/turbulenceProperties",
        "constant/fvOptions",
        "0/U",
        "0/p",
        "0/A",
    ] {
        let o = openfoam_command("foamDictionary")
            .arg(f)
            .current_dir(&dir)
            .env("PWD", &dir)
            .output()
            .unwrap();
        assert!(o.status.success(), "foamDictionary {f}: {}", stderr(&o));
    }
    // Effective aspect ratio (eq. 17 of 22.16) for the model, geometric for the viscosity.
    let r = value(
        "system/controlDict",
        "functions/fiberOrientation/aspectRatio",
    );
    let r: f64 = r
        .parse()
        .unwrap_or_else(|e| panic!("aspectRatio '{r}': {e}"));
    // (foamDictionary prints 6 significant digits)
    assert!((r - foamfit::numerics::material::zhang_equivalent_aspect_ratio(22.16)).abs() < 1e-4);
    assert_eq!(
        value(
            "constant/fvOptions",
            "fiberViscosity/anisotropicViscosityCoeffs/aspectRatio"
        ),
        "22.16"
    );
    assert_eq!(value("system/controlDict", "deltaT"), "0.025");
    assert_eq!(value("system/controlDict", "endTime"), "300");
    assert_eq!(value("system/controlDict", "application"), "pimpleFoam");
    assert_eq!(value("0/A", "internalField"), "uniform ( 1 0 0 0 0 0 )");
}

#[test]
fn prepare_refuses_an_existing_dir_without_force() {
    let plugin = fake_plugin_dir();
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("case");
    let o = prepare_with_plugin(plugin.path(), &dir, &["--end-time", "1"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let cd = fs::read_to_string(dir.join("system/controlDict")).unwrap();
    assert!(cd.contains(&format!(
        "libs            (\"{}\");",
        fs::canonicalize(plugin.path().join("lib/libfoamfitFiber.so"))
            .unwrap()
            .display()
    )));
    fs::write(dir.join("marker"), "old").unwrap();
    let o = prepare_with_plugin(plugin.path(), &dir, &["--end-time", "2"]);
    let e = stderr(&o);
    assert!(!o.status.success(), "{e}");
    assert!(e.contains("exists; pass --force"), "{e}");
    assert!(dir.join("marker").exists(), "nothing touched");
    assert!(fs::read_to_string(dir.join("system/controlDict"))
        .unwrap()
        .contains("endTime         1;"));
    // The user's file is in the way even with --force: refused, and named.
    let o = prepare_with_plugin(plugin.path(), &dir, &["--end-time", "2", "--force"]);
    let e = stderr(&o);
    assert!(!o.status.success(), "{e}");
    assert!(
        e.contains("neither foamfit nor OpenFOAM wrote: marker"),
        "{e}"
    );
    assert!(dir.join("marker").exists(), "nothing touched");
    // What a run leaves (a time directory, logs) does not stand in the way.
    fs::remove_file(dir.join("marker")).unwrap();
    fs::create_dir_all(dir.join("0.5")).unwrap();
    fs::write(dir.join("0.5/A"), "x").unwrap();
    fs::write(dir.join("log.pimpleFoam"), "x").unwrap();
    let o = prepare_with_plugin(plugin.path(), &dir, &["--end-time", "2", "--force"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!dir.join("0.5").exists(), "replaced");
    assert!(fs::read_to_string(dir.join("system/controlDict"))
        .unwrap()
        .contains("endTime         2;"));
    // A directory foamfit did not write is not replaced even with --force, even when it
    // looks like an OpenFOAM case.
    let other = tmp.path().join("notes");
    fs::create_dir_all(other.join("system")).unwrap();
    fs::write(other.join("system/controlDict"), "x").unwrap();
    fs::write(other.join("keep.txt"), "x").unwrap();
    let o = prepare_with_plugin(plugin.path(), &other, &["--force"]);
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("was not written by foamfit"),
        "{}",
        stderr(&o)
    );
    assert!(other.join("keep.txt").exists());
}

#[test]
fn prepare_bad_input() {
    let plugin = fake_plugin_dir();
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("case");
    let cases: &[(&[&str], &str)] = &[
        (&["--cells", "8,10"], "--cells"),
        (&["--cells", "8,x,10"], "--cells"),
        (&["--cells", "0,10,10"], "--cells: item 1 is 0"),
        (&["--dt", "0"], "--dt"),
        (&["--end-time", "1.01"], "whole number of steps"),
        (&["--write-interval", "0.03"], "whole number of steps"),
        (&["--viscosity", "sticky"], "viscosity"),
        (&["--size", "1,1,-1"], "edge lengths"),
    ];
    for (extra, want) in cases {
        let o = prepare_with_plugin(plugin.path(), &dir, extra);
        let e = stderr(&o);
        assert!(!o.status.success(), "{extra:?}: {e}");
        assert!(e.contains(want), "{extra:?}: {e}");
        assert_eq!(e.lines().count(), 1, "one line: {e}");
        assert!(!dir.exists(), "{extra:?} wrote something");
    }
    // The plugin missing: told how to build it.
    let o = prepare_with_plugin(&tmp.path().join("nowhere"), &dir, &[]);
    let e = stderr(&o);
    assert!(
        !o.status.success() && e.contains("scripts/build-plugin.sh"),
        "{e}"
    );
    // A closure the plugin does not have.
    let p = tmp.path().join("hybrid.toml");
    fs::write(
        &p,
        fs::read_to_string(params())
            .unwrap()
            .replace("name = \"ibof5\"", "name = \"hybrid\""),
    )
    .unwrap();
    let o = foamfit_with_plugin(
        plugin.path(),
        &["prepare", "cuboid", "--params", s(&p), "--out", s(&dir)],
    );
    assert!(
        !o.status.success() && stderr(&o).contains("ibof5"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn run_and_crosscheck_bad_input() {
    let tmp = tempfile::tempdir().unwrap();
    let o = foamfit(&["run", s(tmp.path())]);
    assert!(!o.status.success() && stderr(&o).contains("not an OpenFOAM case"));
    let o = foamfit(&["crosscheck", s(tmp.path())]);
    assert!(
        !o.status.success() && stderr(&o).contains("controlDict"),
        "{}",
        stderr(&o)
    );
    // A prepared but not yet run case.
    let plugin = fake_plugin_dir();
    let dir = tmp.path().join("case");
    let o = prepare_with_plugin(plugin.path(), &dir, &[]);
    assert!(o.status.success());
    let o = foamfit(&["crosscheck", s(&dir)]);
    let e = stderr(&o);
    assert!(!o.status.success() && e.contains("foamfit run"), "{e}");
    let o = foamfit(&["run", s(&dir), "--np", "0"]);
    assert!(!o.status.success() && stderr(&o).contains("--np"));
}
