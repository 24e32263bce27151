//! What the integration tests share: the `foamfit` binary and its output, copying a
//! folder, a stand-in plugin, running OpenFOAM tools, and whether OpenFOAM and the plugin
//! are there (with the skip-or-fail rule).
//!
//! Where OpenFOAM, the plugin library and the plugin's programs are is the library's
//! lookup, the one `foamfit prepare` and `foamfit run` use: `WM_PROJECT_DIR`
//! ([`foamfit::openfoam::run::wm_project_dir`], tools started by
//! [`foamfit::openfoam::run::openfoam_command`]), `FOAMFIT_PLUGIN_DIR` (default
//! `<repo>/build/of-plugin`; [`find_plugin_library`], [`plugin_executable`]).
//!
//! The rule: with `CI=true` (or `1`/`yes`) a missing OpenFOAM or plugin fails the test;
//! locally the test is skipped with a message. When OpenFOAM is installed but the plugin
//! is not built (or out of date), `scripts/build-plugin.sh` builds it first (incremental:
//! 0.3 s when nothing changed).
//!
//! Each test crate uses a part of this module.
#![allow(dead_code)]

use foamfit::openfoam::run::{check_openfoam, openfoam_command, plugin_executable, wm_project_dir};
use foamfit::openfoam::scene::common::{find_plugin_library, PLUGIN_DIR_ENV, PLUGIN_LIBRARY};
use std::ffi::OsStr;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

pub fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

pub fn in_ci() -> bool {
    std::env::var("CI")
        .map(|v| matches!(v.to_ascii_lowercase().as_str(), "true" | "1" | "yes"))
        .unwrap_or(false)
}

// ---------------------------------------------------------------------------------------
// The foamfit binary

/// The `foamfit` binary of this build, to be given arguments (and environment).
pub fn foamfit_cmd() -> Command {
    Command::new(env!("CARGO_BIN_EXE_foamfit"))
}

/// Runs the `foamfit` binary of this build with `args`.
pub fn foamfit<S: AsRef<OsStr>>(args: &[S]) -> Output {
    foamfit_cmd().args(args).output().expect("foamfit runs")
}

/// Runs `foamfit` with `args` and the plugin looked up in `plugin_dir`.
pub fn foamfit_with_plugin<S: AsRef<OsStr>>(plugin_dir: &Path, args: &[S]) -> Output {
    foamfit_cmd()
        .args(args)
        .env(PLUGIN_DIR_ENV, plugin_dir)
        .output()
        .expect("foamfit runs")
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The stderr of a successful run; panics with it otherwise.
#[track_caller]
pub fn ok(o: Output) -> String {
    let e = stderr(&o);
    assert!(o.status.success(), "foamfit failed: {e}");
    e
}

/// Runs `cmd`; the stdout of a successful run, else a panic with the command and stderr.
#[track_caller]
pub fn run_ok(cmd: &mut Command) -> String {
    let o = cmd.output().unwrap();
    assert!(o.status.success(), "{cmd:?} failed: {}", stderr(&o));
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// A path as a command-line argument.
pub fn s(p: &Path) -> &str {
    p.to_str().expect("UTF-8 path")
}

// ---------------------------------------------------------------------------------------
// Files

/// Copies the folder `from` (recursively) to `to`.
pub fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let target = to.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &target);
        } else {
            std::fs::copy(e.path(), target).unwrap();
        }
    }
}

/// A stand-in plugin folder in `dir` (`lib/libfoamfitFiber.so`, a file that is never
/// loaded) for tests that only write cases: the writers only check that the library
/// exists. Returns the library's path.
pub fn stand_in_plugin(dir: &Path) -> PathBuf {
    let lib = dir.join("lib").join(PLUGIN_LIBRARY);
    std::fs::create_dir_all(lib.parent().unwrap()).unwrap();
    std::fs::write(&lib, b"not a library").unwrap();
    lib
}

// ---------------------------------------------------------------------------------------
// OpenFOAM and the plugin

/// Runs the OpenFOAM tool `args[0]` (with the rest of `args`) on `case` (`-case`), in the
/// environment foamfit gives OpenFOAM tools; panics with its output when it fails.
/// Returns its stdout.
#[track_caller]
pub fn openfoam(case: &Path, args: &[&str]) -> String {
    let out = openfoam_command(args[0])
        .args(&args[1..])
        .arg("-case")
        .arg(case)
        .output()
        .unwrap_or_else(|e| panic!("cannot run {}: {e}", args[0]));
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "{args:?} failed:\n{text}\n{}",
        stderr(&out)
    );
    text
}

/// `WM_PROJECT_DIR` as foamfit sets it for OpenFOAM tools.
pub fn openfoam_dir() -> PathBuf {
    wm_project_dir()
}

/// The plugin library as foamfit finds it; panics when it is missing (ask
/// [`openfoam_ready`] first).
pub fn plugin_library() -> PathBuf {
    find_plugin_library().unwrap_or_else(|e| panic!("{e} (scripts/build-plugin.sh)"))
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
        stderr(&out)
    );
}

/// Whether OpenFOAM is installed (its libraries, `$WM_PROJECT_DIR/etc/controlDict`) and
/// the tool `tool` starts.
fn check_openfoam_tool(tool: &str) -> Result<(), String> {
    if !Path::new("/usr/lib/libOpenFOAM.so").exists() {
        return Err(
            "OpenFOAM v1912 is not installed (no /usr/lib/libOpenFOAM.so; \
                    scripts/install-openfoam.sh and scripts/build-plugin.sh enable these tests)"
                .into(),
        );
    }
    check_openfoam().map_err(|e| e.to_string())?;
    let starts = openfoam_command(tool)
        .arg("-help")
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false);
    if !starts {
        return Err(format!("{tool} is not on PATH or does not start"));
    }
    Ok(())
}

/// Whether OpenFOAM starts and the plugin is built (building it locally if needed).
fn check_openfoam_and_plugin() -> Result<(), String> {
    check_openfoam_tool("pimpleFoam")?;
    if !in_ci() {
        build_plugin();
    }
    find_plugin_library()
        .map(|_| ())
        .map_err(|e| format!("{e} (scripts/build-plugin.sh)"))
}

/// The skip-or-fail rule on a readiness check: panics in CI when it failed, prints why
/// and returns false locally.
fn ready(check: &Result<(), String>, suite: &str, test: &str) -> bool {
    match check {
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

/// Whether the OpenFOAM test `test` of `suite` can run (OpenFOAM and the plugin): panics
/// in CI when OpenFOAM or the plugin is missing, prints why and returns false locally.
pub fn openfoam_ready(suite: &str, test: &str) -> bool {
    static READY: OnceLock<Result<(), String>> = OnceLock::new();
    ready(READY.get_or_init(check_openfoam_and_plugin), suite, test)
}

/// Whether the test `test` of `suite`, which needs the OpenFOAM tool `tool` but not the
/// plugin, can run; the rule of [`openfoam_ready`].
pub fn openfoam_tool_ready(suite: &str, test: &str, tool: &str) -> bool {
    ready(&check_openfoam_tool(tool), suite, test)
}

/// The plugin program `bin/<name>`, or `None` (with a printed reason) when the test is to
/// be skipped; same rule as [`openfoam_ready`].
pub fn plugin_utility(suite: &str, name: &str) -> Option<PathBuf> {
    openfoam_ready(suite, name).then(|| {
        let exe = plugin_executable(name);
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
