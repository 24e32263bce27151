//! `foamfit fit` on bad input: each case gives a clear error naming the file (and line)
//! and a non-zero exit, and writes no parameters file.

mod common;

use common::foamfit_cmd;
use std::path::{Path, PathBuf};

const GOOD_ROW0: &str = "0,1,0,0,0,0,0,0,0,0";
const GOOD_ROW1: &str = "0.5,0.9,0.2,0,0.2,0.1,0,0,0,0";
const GOOD_ROW2: &str = "1,0.7,0.3,0,0.3,0.3,0,0,0,0";

/// Runs `foamfit fit --model ft` on one file with `content`; returns (exit ok, stderr, out
/// path existed afterwards).
fn fit_on(dir: &Path, name: &str, content: &str) -> (bool, String, bool) {
    let data = dir.join(name);
    std::fs::write(&data, content).unwrap();
    let out = dir.join(format!("{name}.toml"));
    let o = foamfit_cmd()
        .args([
            "fit",
            "--model",
            "ft",
            "--aspect-ratio",
            "4.431135",
            "--budget",
            "quick",
        ])
        .arg(&data)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    (
        o.status.success(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
        out.exists(),
    )
}

fn assert_fails(content: &str, name: &str, expect: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let (ok, err, wrote) = fit_on(dir.path(), name, content);
    assert!(!ok, "{name}: expected failure, stderr: {err}");
    assert!(!wrote, "{name}: a parameters file was written");
    assert!(err.starts_with("error: "), "{name}: {err}");
    assert!(
        err.contains(name),
        "{name}: error does not name the file: {err}"
    );
    for e in expect {
        assert!(err.contains(e), "{name}: expected '{e}' in: {err}");
    }
}

#[test]
fn empty_file() {
    assert_fails("", "empty.csv", &["no data rows"]);
    assert_fails("\n\n", "blank.csv", &["no data rows"]);
}

#[test]
fn text_in_a_number_column() {
    let c = format!("{GOOD_ROW0}\n0.5,0.9,abc,0,0.2,0.1,0,0,0,0\n{GOOD_ROW2}\n");
    assert_fails(
        &c,
        "text.csv",
        &["text.csv:2:", "column 3", "'abc' is not a number"],
    );
}

#[test]
fn nan_value() {
    let c = format!("{GOOD_ROW0}\n{GOOD_ROW1}\n1,NaN,0.3,0,0.3,0.3,0,0,0,0\n");
    assert_fails(&c, "nan.csv", &["nan.csv:3:", "not finite"]);
}

#[test]
fn a_column_short() {
    let c = format!("{GOOD_ROW0}\n0.5,0.9,0.2,0,0.2,0.1,0,0,0\n{GOOD_ROW2}\n");
    assert_fails(
        &c,
        "short.csv",
        &["short.csv:2:", "expected 10 columns", "found 9"],
    );
    let c = "t,A11,A12,A13,A22,A23,A33\n0,1,0,0,0,0,0\n1,0.5,0.1,0,0.5,0\n";
    assert_fails(
        c,
        "short7.csv",
        &["short7.csv:3:", "expected 7 columns", "found 6"],
    );
}

#[test]
fn decreasing_time() {
    let c = format!("{GOOD_ROW0}\n{GOOD_ROW2}\n{GOOD_ROW1}\n");
    assert_fails(&c, "time.csv", &["time.csv:3:", "does not increase"]);
}

#[test]
fn trace_1_3() {
    let c = format!("{GOOD_ROW0}\n0.5,1.2,0.2,0,0.2,0.1,0,0,0,0\n{GOOD_ROW2}\n");
    assert_fails(&c, "trace.csv", &["trace.csv:2:", "trace", "1.3"]);
}

#[test]
fn asymmetric_and_indefinite_rows() {
    let c = format!("{GOOD_ROW0}\n0.5,0.9,0.2,0,0.25,0.1,0,0,0,0\n");
    assert_fails(
        &c,
        "asym.csv",
        &["asym.csv:2:", "not symmetric", "A12", "A21"],
    );
    let c = format!("{GOOD_ROW0}\n0.5,0.5,0.6,0,0.6,0.5,0,0,0,0\n");
    assert_fails(&c, "psd.csv", &["psd.csv:2:", "positive semi-definite"]);
}

#[test]
fn missing_file_and_unknown_header() {
    let dir = tempfile::tempdir().unwrap();
    let missing: PathBuf = dir.path().join("nope.csv");
    let o = foamfit_cmd()
        .args(["fit", "--model", "ft", "--aspect-ratio", "4.4"])
        .arg(&missing)
        .arg("--out")
        .arg(dir.path().join("o.toml"))
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("nope.csv") && err.contains("cannot read"),
        "{err}"
    );
    assert_fails(
        "time,a,b\n0,1,0\n",
        "header.csv",
        &["header.csv:1:", "unknown header"],
    );
}

#[test]
fn realizations_that_do_not_overlap() {
    let dir = tempfile::tempdir().unwrap();
    let a = dir.path().join("a.csv");
    let b = dir.path().join("b.csv");
    std::fs::write(&a, format!("{GOOD_ROW0}\n{GOOD_ROW1}\n")).unwrap();
    std::fs::write(&b, "5,1,0,0,0,0,0,0,0,0\n6,0.9,0.2,0,0.2,0.1,0,0,0,0\n").unwrap();
    let out = dir.path().join("o.toml");
    let o = foamfit_cmd()
        .args([
            "fit",
            "--model",
            "ft",
            "--aspect-ratio",
            "4.4",
            "--common-range",
        ])
        .arg(&a)
        .arg(&b)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("do not overlap"), "{err}");
    assert!(!out.exists());
}

#[test]
fn bad_flags() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("d.csv");
    std::fs::write(&data, format!("{GOOD_ROW0}\n{GOOD_ROW1}\n{GOOD_ROW2}\n")).unwrap();
    for (flags, expect) in [
        (
            vec!["--model", "jeffery", "--aspect-ratio", "4"],
            "nothing to fit",
        ),
        (
            vec!["--model", "ft", "--aspect-ratio", "0.5"],
            "--aspect-ratio",
        ),
        (
            vec!["--model", "ft", "--aspect-ratio", "4", "--budget", "huge"],
            "unknown budget",
        ),
        (
            vec!["--model", "ft", "--aspect-ratio", "4", "--shear-rate", "0"],
            "--shear-rate",
        ),
    ] {
        let o = foamfit_cmd()
            .arg("fit")
            .args(&flags)
            .arg(&data)
            .arg("--out")
            .arg(dir.path().join("o.toml"))
            .output()
            .unwrap();
        assert!(!o.status.success(), "{flags:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(expect), "{flags:?}: {err}");
    }
}
