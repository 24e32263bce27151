//! What the OpenFOAM-backed integration tests share: where the repository, OpenFOAM and
//! the plugin are, whether this is CI, and the skip-or-fail rule.
//!
//! The rule: with `CI=true` (or `1`/`yes`) a missing OpenFOAM or plugin fails the test;
//! locally the test is skipped with a message. When OpenFOAM is installed but the plugin
//! is not built (or out of date), `scripts/build-plugin.sh` builds it first (incremental:
//! 0.3 s when nothing changed). `FOAMFIT_PLUGIN_DIR` overrides the plugin folder (default
//! `<repo>/build/of-plugin`), for the tests as for `foamfit prepare`.
//!
//! Each test crate uses a part of this module.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

/// Debian's OpenFOAM v1912 (`WM_PROJECT_DIR`).
pub const OPENFOAM_DIR: &str = "/usr/share/openfoam";

pub fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

pub fn in_ci() -> bool {
    std::env::var("CI")
        .map(|v| matches!(v.to_ascii_lowercase().as_str(), "true" | "1" | "yes"))
        .unwrap_or(false)
}

pub fn openfoam_dir() -> PathBuf {
    std::env::var_os("WM_PROJECT_DIR")
        .filter(|v| !v.is_empty())
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(OPENFOAM_DIR))
}

/// The OpenFOAM libraries and its `etc/controlDict` are there.
pub fn openfoam_installed() -> bool {
    Path::new("/usr/lib/libOpenFOAM.so").exists()
        && openfoam_dir().join("etc/controlDict").is_file()
}

pub fn plugin_dir() -> PathBuf {
    std::env::var_os("FOAMFIT_PLUGIN_DIR")
        .filter(|v| !v.is_empty())
        .map(PathBuf::from)
        .unwrap_or_else(|| repo().join("build/of-plugin"))
}

/// The plugin library `libfoamfitFiber.so` (not necessarily built), absolute when it is.
pub fn plugin_library() -> PathBuf {
    let lib = plugin_dir().join("lib/libfoamfitFiber.so");
    std::fs::canonicalize(&lib).unwrap_or(lib)
}

/// Runs `scripts/build-plugin.sh` (outside CI, where CI has built the plugin before
/// `cargo test`); panics with its output when it fails.
fn build_plugin() {
    let script = repo().join("scripts/build-plugin.sh");
    let out = Command::new("bash")
        .arg(&script)
        .output()
        .unwrap_or_else(|e| panic!("cannot run {}: {e}", script.display()));
    assert!(
        out.status.success(),
        "scripts/build-plugin.sh failed ({}):\n{}{}",
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Whether OpenFOAM starts and the plugin is built (building it locally if needed).
fn check_openfoam_and_plugin() -> Result<(), String> {
    if !openfoam_installed() {
        return Err(format!(
            "OpenFOAM v1912 is not installed (no /usr/lib/libOpenFOAM.so or {}/etc/controlDict; \
             scripts/install-openfoam.sh and scripts/build-plugin.sh enable these tests)",
            openfoam_dir().display()
        ));
    }
    let starts = Command::new("pimpleFoam")
        .arg("-help")
        .env("WM_PROJECT_DIR", openfoam_dir())
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false);
    if !starts {
        return Err("pimpleFoam is not on PATH or does not start".into());
    }
    let lib = plugin_library();
    if !in_ci() {
        build_plugin();
    }
    if !lib.is_file() {
        return Err(format!(
            "the plugin {} is missing (scripts/build-plugin.sh)",
            lib.display()
        ));
    }
    Ok(())
}

/// Whether the OpenFOAM test `test` of `suite` can run: panics in CI when OpenFOAM or the
/// plugin is missing, prints why and returns false locally.
pub fn openfoam_ready(suite: &str, test: &str) -> bool {
    static READY: OnceLock<Result<(), String>> = OnceLock::new();
    match READY.get_or_init(check_openfoam_and_plugin) {
        Ok(()) => true,
        Err(why) => {
            assert!(
                !in_ci(),
                "CI: {why}; the {suite} tests must not be skipped in CI"
            );
            eprintln!("skipping {test}: {why}");
            false
        }
    }
}

/// The plugin utility `bin/<name>`, or `None` (with a printed reason) when the test is to
/// be skipped; same rule as [`openfoam_ready`].
pub fn plugin_utility(suite: &str, name: &str) -> Option<PathBuf> {
    openfoam_ready(suite, name).then(|| {
        let exe = plugin_dir().join("bin").join(name);
        assert!(
            exe.is_file(),
            "{} missing after build-plugin.sh",
            exe.display()
        );
        exe
    })
}

/// Writes the small uniform simple-shear cuboid of the plugin's numerics tests into `dir`
/// (4 x 4 x 4 cells of 1.75 mm, G = 1/s, Table 4 ARD-RSC from `diag(1,0,0)`, Newtonian,
/// projection on, written at every step), with `extra` added to its `fiberOrientation`
/// entry after `projection` (e.g. `maxStrainPerSubstep 0.05;`).
pub fn write_shear_cuboid(dir: &Path, dt: f64, end_time: f64, extra: &str) {
    use foamfit::openfoam::scene::common::ParamsSource;
    use foamfit::openfoam::scene::cuboid::{write_cuboid, CuboidSpec, Viscosity};
    let source = ParamsSource::load(&repo().join("of-cases/params/ard-rsc-table4.toml"))
        .expect("params file");
    let mut spec = CuboidSpec::paper(plugin_library());
    spec.cells = [4, 4, 4];
    spec.size = spec.cells.map(|n| n as f64 * 1.75e-3);
    spec.end_time = end_time;
    spec.dt = dt;
    spec.write_every = 1;
    spec.viscosity = Viscosity::Newtonian;
    write_cuboid(dir, &spec, &source, false).expect("write the case");
    if !extra.is_empty() {
        let cd = dir.join("system/controlDict");
        let text = std::fs::read_to_string(&cd).unwrap();
        let anchor = "        projection      on;\n";
        assert!(text.contains(anchor), "controlDict has no '{anchor}'");
        std::fs::write(
            &cd,
            text.replace(anchor, &format!("{anchor}        {extra}\n")),
        )
        .unwrap();
    }
}

/// Runs the `foamfit` binary of this build with `args`.
pub fn foamfit(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_foamfit"))
        .args(args)
        .output()
        .expect("foamfit runs")
}

/// The stderr of a successful run; panics with it otherwise.
#[track_caller]
pub fn ok(o: std::process::Output) -> String {
    let e = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(o.status.success(), "foamfit failed: {e}");
    e
}

/// A path as a command-line argument.
pub fn s(p: &Path) -> &str {
    p.to_str().expect("UTF-8 path")
}
