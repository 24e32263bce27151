//! `foamfit solve` end to end: the CSV contract, params files, and bad input.

mod common;

use common::{foamfit, stderr};
use std::path::Path;

const FT: &[&str] = &[
    "solve",
    "--model",
    "ft",
    "--ci",
    "0.0038",
    "--aspect-ratio",
    "22.16",
    "--t-end",
    "10",
    "--output-interval",
    "2.5",
];

#[test]
fn csv_has_the_contract_header_and_rows_including_0_and_t_end() {
    let o = foamfit(FT);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8(o.stdout.clone()).unwrap();
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines[0], "t,A11,A12,A13,A22,A23,A33");
    assert_eq!(lines.len(), 1 + 5);
    assert!(lines[1].starts_with("0,1,0,0,0,0,0"));
    let last: Vec<f64> = lines[5].split(',').map(|x| x.parse().unwrap()).collect();
    assert_eq!(last[0], 10.0);
    // A11(10 s) is about 0.03 in the paper's simple shear (issue 2).
    assert!((last[1] - 0.03).abs() < 0.005, "{last:?}");
    let trace = last[1] + last[4] + last[6];
    assert!((trace - 1.0).abs() < 1e-12);
    // The report names the numerics.
    let e = stderr(&o);
    assert!(
        e.contains("RHS evaluations")
            && e.contains("min eigenvalue")
            && e.contains("max |tr A - 1|")
    );
}

#[test]
fn params_file_and_flag_override() {
    let dir = tempfile::tempdir().unwrap();
    let params = dir.path().join("p.toml");
    std::fs::write(
        &params,
        "format = 1\n[fiber]\naspect_ratio = 22.16\nequivalent = \"zhang\"\nvolume_fraction = 0.1\n\
         [model]\nname = \"ft\"\nci = \"bay\"\n[closure]\nname = \"ibof5\"\n",
    )
    .unwrap();
    let csv = dir.path().join("a.csv");
    let p = params.to_str().unwrap();
    let c = csv.to_str().unwrap();
    let o = foamfit(&["solve", "--params", p, "--t-end", "5", "--out", c]);
    assert!(o.status.success(), "{}", stderr(&o));
    let from_file = std::fs::read_to_string(&csv).unwrap();
    let o = foamfit(&[
        "solve", "--params", p, "--t-end", "5", "--ci", "0.02", "--out", c,
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let overridden = std::fs::read_to_string(&csv).unwrap();
    assert_ne!(from_file, overridden);
    assert!(stderr(&o).contains("C_I 2.0000e-2"), "{}", stderr(&o));
}

#[test]
fn plot_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("a.png");
    let mut args = FT.to_vec();
    args.extend(["--plot", png.to_str().unwrap()]);
    let o = foamfit(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
}

fn assert_fails(args: &[&str], needle: &str) {
    let o = foamfit(args);
    assert!(!o.status.success(), "expected failure for {args:?}");
    let e = stderr(&o);
    assert!(
        e.contains(needle),
        "stderr for {args:?} lacks '{needle}':\n{e}"
    );
    assert!(!e.contains("panicked"), "{e}");
    assert_eq!(e.trim_end().lines().count(), 1, "one line: {e}");
    assert!(o.stdout.is_empty(), "no partial CSV on failure");
}

fn with<'a>(extra: &[&'a str]) -> Vec<&'a str> {
    let mut v = FT.to_vec();
    v.extend_from_slice(extra);
    v
}

#[test]
fn bad_input_gives_one_line_reason_and_non_zero_exit() {
    assert_fails(
        &with(&["--a0", "1,0,0,x,0,0"]),
        "'x' (item 4) is not a number",
    );
    assert_fails(&with(&["--a0", "0.5,0,0,0,0,0"]), "trace");
    assert_fails(
        &with(&["--a0", "1.2,0,0,-0.2,0,0"]),
        "positive semi-definite",
    );
    assert_fails(&with(&["--a0", "1,0,0"]), "expected 6");
    let no_ci: Vec<&str> = FT
        .iter()
        .copied()
        .filter(|a| *a != "--ci" && *a != "0.0038")
        .collect();
    let mut neg = no_ci.clone();
    neg.extend(["--ci", "-0.01"]);
    assert_fails(&neg, "C_I");
    let mut word = no_ci.clone();
    word.extend(["--ci", "plenty"]);
    assert_fails(&word, "--ci");
    assert_fails(&with(&["--closure", "cubic"]), "unknown closure");
    assert_fails(
        &with(&["--velocity-gradient", "0,0,0;1,0,0"]),
        "velocity gradient",
    );
    assert_fails(
        &with(&["--velocity-gradient", "1,0,0;0,0,0;0,0,0"]),
        "not traceless",
    );
    assert_fails(&with(&["--t-end", "-1"]), "t-end");
    assert_fails(&with(&["--scheme", "implicit"]), "unknown scheme");
    assert_fails(&with(&["--plot", "a.pdf"]), ".png or .svg");
    let mut rsc: Vec<&str> = FT.to_vec();
    rsc[2] = "rsc";
    let mut bad_kappa = rsc.clone();
    bad_kappa.extend(["--kappa", "1.5"]);
    assert_fails(&bad_kappa, "kappa");
    let mut zero_kappa = rsc.clone();
    zero_kappa.extend(["--kappa", "0"]);
    assert_fails(&zero_kappa, "kappa");
    assert_fails(&rsc, "needs --kappa");
    let mut unknown = FT.to_vec();
    unknown[2] = "iard";
    assert_fails(&unknown, "unknown model");
    assert_fails(
        &with(&["--params", "/nonexistent/p.toml"]),
        "/nonexistent/p.toml",
    );
}

#[test]
fn compressible_flow_needs_permission() {
    let o = foamfit(&with(&[
        "--velocity-gradient",
        "0.1,0,0;1,0,0;0,0,0",
        "--allow-compressible",
    ]));
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn blow_up_stops_with_a_message_and_keeps_the_old_file() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("good.csv");
    std::fs::write(&csv, "precious").unwrap();
    // Explicit Euler from aligned fibers leaves the PSD set in its first step (-dt^2).
    let o = foamfit(&with(&[
        "--scheme",
        "euler",
        "--dt",
        "0.1",
        "--out",
        csv.to_str().unwrap(),
    ]));
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(e.contains("left the physical set at t = 0.1"), "{e}");
    assert_eq!(std::fs::read_to_string(&csv).unwrap(), "precious");
    assert!(Path::new(&csv).exists());
    // With projection it runs and says how often it projected.
    let o = foamfit(&with(&["--scheme", "euler", "--dt", "0.1", "--project"]));
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("projections"));
}

/// The flags of MRD, iARD-RPR and pARD-RPR, and their errors.
#[test]
fn mrd_iard_rpr_pard_rpr_flags() {
    let base = [
        "solve",
        "--ci",
        "0.0198",
        "--aspect-ratio",
        "22.16",
        "--t-end",
        "10",
        "--output-interval",
        "5",
    ];
    let run = |extra: &[&str]| {
        let mut v = base.to_vec();
        v.extend_from_slice(extra);
        foamfit(&v)
    };
    let o = run(&["--model", "mrd", "--d", "1,0.4796,0.012"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("model mrd") && stderr(&o).contains("D 1 0.4796 0.012"));
    let o = run(&[
        "--model", "iard-rpr", "--cm", "0.5", "--alpha", "0.5", "--beta", "0",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("C_M 0.5, alpha 0.5, beta 0"),
        "{}",
        stderr(&o)
    );
    let o = run(&["--model", "pard-rpr", "--omega", "0.9", "--alpha", "0.5"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("Omega 0.9, alpha 0.5, beta 0"));
    let fails = |extra: &[&str], needle: &str| {
        let mut v = base.to_vec();
        v.extend_from_slice(extra);
        assert_fails(&v, needle);
    };
    fails(&["--model", "mrd"], "--d");
    fails(&["--model", "mrd", "--d", "1,0.5"], "expected 3");
    fails(&["--model", "mrd", "--d", "1,-0.5,0"], "D2");
    fails(&["--model", "iard-rpr"], "--cm");
    fails(&["--model", "iard-rpr", "--cm", "1.5"], "model.cm");
    fails(
        &["--model", "iard-rpr", "--cm", "0.5", "--alpha", "1"],
        "alpha",
    );
    fails(&["--model", "pard-rpr"], "--omega");
    fails(
        &["--model", "pard-rpr", "--omega", "0.9", "--beta", "-1"],
        "beta",
    );
    // C_M near 1 leaves almost no diffusion in the shear plane (C_I (1 - C_M) = 4.6e-5):
    // from A0 = e1e1 the closure's error then wins as without diffusion, A leaves the
    // positive semi-definite set at t = 1.15 s, and the solve stops cleanly.
    fails(
        &["--model", "iard-rpr", "--cm", "0.9977", "--alpha", "0.5"],
        "left the physical set",
    );
}
