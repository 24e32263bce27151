//! The bad-input corpus of issue 14: one test per family (crashes, inputs accepted
//! silently, unclear messages, order of checks, interrupts). Each runs the `foamfit`
//! binary on a small bad input and asserts the exit code, the message's key words, and
//! that nothing was written. The parser's fuzz test is tests/parser_fuzz.rs.

mod common;

use common::{copy_dir, foamfit, foamfit_cmd, s};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn repo(p: &str) -> PathBuf {
    common::repo().join(p)
}

/// Asserts a failure (exit 1) whose error (the last line on stderr, after any report
/// lines) is one line `error: ...` holding every key word; returns that line.
#[track_caller]
fn fails(o: &Output, keys: &[&str]) -> String {
    let all = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(1), "exit {:?}: {all}", o.status);
    let err = all.trim_end().lines().last().unwrap_or("").to_string();
    assert!(err.starts_with("error: "), "{all}");
    for k in keys {
        assert!(err.contains(k), "'{k}' not in: {all}");
    }
    err
}

#[track_caller]
fn succeeds(o: &Output) -> String {
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(o.status.success(), "{err}");
    err
}

const FT: [&str; 7] = [
    "solve",
    "--model",
    "ft",
    "--ci",
    "0.0038",
    "--aspect-ratio",
    "22.16",
];

/// A CT profile at the slab's eleven cell-centre z's (2 mm, 11 cells), z scaled.
fn slab_ct(scale: f64, last_z: Option<f64>) -> String {
    let mut s = String::from("z,A11,A22\n");
    for k in 0..11 {
        let mut z = (k as f64 + 0.5) * 2.0 / 11.0 * scale;
        if k == 10 {
            z = last_z.unwrap_or(z);
        }
        s.push_str(&format!(
            "{z:.4},{},{}\n",
            0.5 + 0.03 * k as f64,
            0.3 - 0.01 * k as f64
        ));
    }
    s
}

// ---------------------------------------------------------------------------------------
// Crashes: unbounded allocation
// ---------------------------------------------------------------------------------------

#[test]
fn crashes_become_bounded_errors() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o.csv");
    // 1e15 output times: refused before anything is allocated or written.
    let o = foamfit(
        &[
            &FT[..],
            &[
                "--t-end",
                "1e6",
                "--output-interval",
                "1e-9",
                "--out",
                s(&out),
            ],
        ]
        .concat(),
    );
    fails(&o, &["--output-interval", "1e15 output times", "at least"]);
    assert!(!out.exists());
    // The same through a parameters file: named by file and key.
    let p = dir.path().join("p.toml");
    std::fs::write(
        &p,
        "format = 1\n[fiber]\naspect_ratio = 22.16\n[model]\nname = \"ft\"\nci = 0.0038\n\
         [solver]\nt_end = 1e6\noutput_interval = 1e-9\n",
    )
    .unwrap();
    let o = foamfit(&["solve", "--params", s(&p)]);
    fails(&o, &["p.toml", "[solver] output_interval", "output times"]);

    // A compact list of 44739242 tensors in a 1 kB field: refused, not 4 GB.
    let case = dir.path().join("slab");
    copy_dir(&repo("tests/data/compare/slab"), &case);
    let a = case.join("1/A");
    let text = std::fs::read_to_string(&a).unwrap();
    let start = text.find("internalField").unwrap();
    let end = start + text[start..].find("\n)\n;").unwrap() + 4;
    let compact = format!(
        "{}internalField   nonuniform List<symmTensor> 44739242{{(0.7 0 0 0.2 0 0.1)}};{}",
        &text[..start],
        &text[end..]
    );
    std::fs::write(&a, compact).unwrap();
    let o = foamfit(&[
        "profile",
        s(&case),
        "--along-flow",
        "surface",
        "--no-postprocess",
        "--out",
        s(&out),
    ]);
    fails(
        &o,
        &["1/A", "internalField", "compact list 44739242", "mesh"],
    );
    assert!(!out.exists());

    // A scene with flow_path_step = 1e-9: refused, no case written.
    let scene = std::fs::read_to_string(repo("of-cases/scenes/plate.toml")).unwrap();
    let bad = scene.replace("flow_path_step = 1.0", "flow_path_step = 1e-9");
    assert_ne!(bad, scene);
    let sp = dir.path().join("scene.toml");
    std::fs::write(&sp, bad).unwrap();
    let plate = dir.path().join("plate");
    let o = foamfit(&[
        "prepare",
        "plate",
        "--speed",
        "50",
        "--scene",
        s(&sp),
        "--out",
        s(&plate),
    ]);
    fails(
        &o,
        &["scene.toml", "sampling.flow_path_step", "sample points"],
    );
    assert!(!plate.exists());
}

// ---------------------------------------------------------------------------------------
// Accepted silently before
// ---------------------------------------------------------------------------------------

#[test]
fn unphysical_fields_are_refused_by_compare_and_profile() {
    let dir = tempfile::tempdir().unwrap();
    let ct = dir.path().join("ct1.csv");
    std::fs::write(&ct, slab_ct(1.0, None)).unwrap();
    let good = std::fs::read_to_string(repo("tests/data/compare/slab/1/A")).unwrap();
    let first = "(0.773553369901 0 0.076706569383 0.15628094813 0 0.0701656819677)";
    assert!(good.contains(first));
    for (bad, key) in [
        ("(nan 0 0.0767 0.1563 0 0.0702)", "not finite"),
        ("(5 0 0 0 0 0)", "trace"),
        ("(-0.5 0 0 1 0 0.5)", "eigenvalue"),
    ] {
        let case = dir.path().join("case");
        let _ = std::fs::remove_dir_all(&case);
        copy_dir(&repo("tests/data/compare/slab"), &case);
        std::fs::write(case.join("1/A"), good.replacen(first, bad, 1)).unwrap();
        let out = dir.path().join("mse.csv");
        let o = foamfit(&[
            "compare",
            s(&ct),
            "--case",
            s(&case),
            "--no-postprocess",
            "--out",
            s(&out),
        ]);
        fails(&o, &["1/A", "cell 0", key, "not an orientation tensor"]);
        assert!(!out.exists());
        let o = foamfit(&[
            "profile",
            s(&case),
            "--along-flow",
            "surface",
            "--no-postprocess",
        ]);
        fails(&o, &["cell 0", key]);
        assert!(o.stdout.is_empty());
    }
}

#[test]
fn ct_z_outside_the_part() {
    let dir = tempfile::tempdir().unwrap();
    let slab = repo("tests/data/compare/slab");
    // All z x10 (20 mm in a 2 mm part), and a single 99 mm: errors.
    for (name, text) in [
        ("ct1-x10.csv", slab_ct(10.0, None)),
        ("ct1-99.csv", slab_ct(1.0, Some(99.0))),
    ] {
        let ct = dir.path().join(name);
        std::fs::write(&ct, text).unwrap();
        let o = foamfit(&["compare", s(&ct), "--case", s(&slab), "--no-postprocess"]);
        fails(&o, &[name, "outside the part", "thick"]);
    }
    // 2.05 mm: within one cell (0.18 mm) of the 2 mm wall: a warning with the count.
    let ct = dir.path().join("ct1-wall.csv");
    std::fs::write(&ct, slab_ct(1.0, Some(2.05))).unwrap();
    let o = foamfit(&["compare", s(&ct), "--case", s(&slab), "--no-postprocess"]);
    let err = succeeds(&o);
    assert!(
        err.contains("warning") && err.contains("1 CT point(s)") && err.contains("beyond the wall"),
        "{err}"
    );
}

#[test]
fn fit_data_of_different_ranges_and_negative_times() {
    let dir = tempfile::tempdir().unwrap();
    let row = |t: f64, a11: f64| format!("{t},{a11},0,0,0,{},0,0,0,0\n", 1.0 - a11);
    let a = dir.path().join("a.csv");
    let b = dir.path().join("b.csv");
    std::fs::write(&a, [row(0.0, 1.0), row(1.0, 0.9), row(2.0, 0.8)].concat()).unwrap();
    std::fs::write(&b, [row(0.0, 1.0), row(1.0, 0.9)].concat()).unwrap();
    let out = dir.path().join("o.toml");
    let fit = |files: &[&Path], extra: &[&str]| {
        let mut args: Vec<String> = ["fit", "--model", "ft", "--aspect-ratio", "4.4"]
            .iter()
            .map(|x| x.to_string())
            .collect();
        args.extend(files.iter().map(|p| s(p).to_string()));
        args.extend(["--out".to_string(), s(&out).to_string()]);
        args.extend(extra.iter().map(|x| x.to_string()));
        foamfit(&args)
    };
    let o = fit(&[&a, &b], &[]);
    fails(
        &o,
        &["different time ranges", "b.csv: 0 to 1 s", "--common-range"],
    );
    assert!(!out.exists());
    let n = dir.path().join("n.csv");
    std::fs::write(&n, [row(-5.0, 1.0), row(1.0, 0.9)].concat()).unwrap();
    let o = fit(&[&n], &[]);
    fails(&o, &["n.csv:1:", "first time is -5"]);
    assert!(!out.exists());
}

#[test]
fn plate_speed_needs_a_sane_range() {
    let dir = tempfile::tempdir().unwrap();
    for v in ["1e300", "0", "-50", "nan"] {
        let out = dir.path().join("plate");
        let o = foamfit(&["prepare", "plate", "--speed", v, "--out", s(&out)]);
        fails(&o, &["--speed", "sane range", "cm^3/s"]);
        assert!(!out.exists());
    }
}

#[test]
fn partial_runs_are_recognised() {
    use foamfit::openfoam::run::record::{partial, RunRecord, RunStatus, RUN_RECORD};
    let dir = tempfile::tempdir().unwrap();
    let case = dir.path().join("slab");
    copy_dir(&repo("tests/data/compare/slab"), &case);
    // The slab ran to its endTime 1.
    assert_eq!(partial(&case), None);
    // A run stopped before its first write after 0 (writes every 0.5 s of endTime 1):
    // partial, with or without the record.
    std::fs::remove_dir_all(case.join("1")).unwrap();
    std::fs::remove_dir_all(case.join("0.5")).unwrap();
    let why = partial(&case).expect("partial");
    assert!(
        why.contains("t = 0 s") && why.contains("endTime is 1"),
        "{why}"
    );
    copy_dir(&repo("tests/data/compare/slab/1"), &case.join("1"));
    copy_dir(&repo("tests/data/compare/slab/0.5"), &case.join("0.5"));
    let rec = RunRecord {
        status: RunStatus::Interrupted,
        solver: "pimpleFoam".into(),
        np: 1,
        end_time: 1.0,
        last_time: Some(0.6),
        message: Some("interrupted at t = 0.6 s during pimpleFoam (endTime 1 s)".into()),
    };
    rec.write(&case).unwrap();
    assert_eq!(RunRecord::read(&case), Some(rec));
    assert!(partial(&case).unwrap().contains("interrupted at t = 0.6"));
    // compare says so.
    let ct = dir.path().join("ct1.csv");
    std::fs::write(&ct, slab_ct(1.0, None)).unwrap();
    let o = foamfit(&["compare", s(&ct), "--case", s(&case), "--no-postprocess"]);
    let err = succeeds(&o);
    assert!(
        err.contains("partial run") && err.contains(RUN_RECORD),
        "{err}"
    );
}

// ---------------------------------------------------------------------------------------
// Unclear messages
// ---------------------------------------------------------------------------------------

#[test]
fn missing_arguments_are_named_with_the_usage() {
    for (args, keys) in [
        (
            vec!["compare"],
            vec!["required", "--case", "<CT>", "usage: foamfit compare"],
        ),
        (
            vec!["fit", "--model", "ard-rsc"],
            vec!["--out", "<DATA.csv>", "usage: foamfit fit"],
        ),
        (
            // data that foamfit micro did not write carry no fiber: the flag is needed
            vec![
                "fit",
                "--model",
                "ft",
                "--out",
                "never-written.toml",
                "data/sph/meyer2020/volfrac10/1/A.csv",
            ],
            vec!["--aspect-ratio is needed", "micro.toml", "4.431135"],
        ),
        (
            vec!["prepare", "plate"],
            vec!["--speed", "--out", "usage: foamfit prepare plate"],
        ),
        (
            vec!["solve", "--model", "nonsense"],
            vec!["invalid value 'nonsense'", "--model"],
        ),
        (
            vec!["solve", "--bogus"],
            vec![
                "unexpected argument '--bogus'",
                "tip:",
                "usage: foamfit solve",
            ],
        ),
    ] {
        let o = foamfit(&args);
        fails(&o, &keys);
    }
}

#[test]
fn absurd_values_are_named_with_a_sane_range() {
    for (flag, value, key) in [
        ("--aspect-ratio", "1e308", "[1, 10000]"),
        ("--ci", "1e300", "[0, 1]"),
        ("--shear-rate", "1e300", "1/s"),
    ] {
        let mut args: Vec<&str> = FT.to_vec();
        // the flag given last wins (args_override_self)
        args.extend([flag, value, "--t-end", "1"]);
        let o = foamfit(&args);
        fails(&o, &[flag, value, "sane range", key]);
    }
    let o = foamfit(&[
        "solve",
        "--model",
        "ard-rsc",
        "--kappa",
        "0.5",
        "--b",
        "1e300,0,0,0,0",
        "--aspect-ratio",
        "22.16",
        "--t-end",
        "1",
    ]);
    fails(&o, &["--b b1 = 1e300", "sane range"]);
    // In a parameters file: the file and the field.
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("p.toml");
    std::fs::write(
        &p,
        "format = 1\n[fiber]\naspect_ratio = 1e308\n[model]\nname = \"ft\"\nci = 0.0038\n",
    )
    .unwrap();
    let o = foamfit(&["solve", "--params", s(&p), "--t-end", "1"]);
    fails(&o, &["p.toml", "fiber.aspect_ratio", "sane range"]);
    // [solver] t_end = 0: the file and key, not a flag that was not given.
    std::fs::write(
        &p,
        "format = 1\n[fiber]\naspect_ratio = 22.16\n[model]\nname = \"ft\"\nci = 0.0038\n\
         [solver]\nt_end = 0\n",
    )
    .unwrap();
    let o = foamfit(&["solve", "--params", s(&p)]);
    let err = fails(&o, &["p.toml: [solver] t_end must be > 0"]);
    assert!(!err.contains("--t-end"), "{err}");
}

#[test]
fn negative_numbers_are_values_then_validated() {
    let o = foamfit(&["compare", "x.csv", "--case", "c", "--time", "-1"]);
    let err = fails(&o, &["--time", "-1", ">= 0"]);
    assert!(!err.contains("unexpected argument"), "{err}");
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("cub");
    let o = foamfit(&[
        "prepare",
        "cuboid",
        "--params",
        s(&repo("of-cases/params/ard-rsc-table4.toml")),
        "--out",
        s(&out),
        "--cells",
        "-1,10,10",
    ]);
    fails(&o, &["--cells", "item 1 is -1", "1..="]);
    assert!(!out.exists());
}

#[test]
fn csv_files_with_a_byte_order_mark_are_read() {
    let ct = format!("\u{feff}{}", slab_ct(1.0, None));
    let p = foamfit::results::compare::parse_ct_csv(Path::new("bom.csv"), &ct).unwrap();
    assert_eq!(p.len(), 11);
    let micro = "\u{feff}t,A11,A12,A13,A22,A23,A33\n0,1,0,0,0,0,0\n1,0.9,0,0,0.1,0,0\n";
    let m = foamfit::numerics::micro::parse_series(micro, Path::new("bom.csv")).unwrap();
    assert_eq!(m.times, vec![0.0, 1.0]);
    // Through the CLI: a BOM CT file compares.
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("ct1.csv");
    std::fs::write(&f, ct).unwrap();
    let slab = repo("tests/data/compare/slab");
    succeeds(&foamfit(&[
        "compare",
        s(&f),
        "--case",
        s(&slab),
        "--no-postprocess",
    ]));
}

#[test]
fn long_values_are_cut_and_the_right_row_is_blamed() {
    let dir = tempfile::tempdir().unwrap();
    // A 5 MB field in a micro data file: the message stays short.
    let p = dir.path().join("big.csv");
    let big = "9".repeat(5_000_000) + "x";
    std::fs::write(
        &p,
        format!("0,1,0,0,0,0,0,0,0,0\n1,{big},0,0,0,0,0,0,0,0\n"),
    )
    .unwrap();
    let out = dir.path().join("o.toml");
    let o = foamfit(&[
        "fit",
        "--model",
        "ft",
        "--aspect-ratio",
        "4.4",
        s(&p),
        "--out",
        s(&out),
    ]);
    let err = fails(&o, &["big.csv:2:", "is not a number", "characters"]);
    assert!(err.len() < 600, "{} bytes", err.len());
    // A CT z that jumps to 99 mm: that row is blamed, not the next.
    let ct = "z,A11,A22\n0.1,0.5,0.3\n0.3,0.5,0.3\n99,0.5,0.3\n0.7,0.5,0.3\n";
    let e = foamfit::results::compare::parse_ct_csv(Path::new("jump.csv"), ct)
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("jump.csv:4:") && e.contains("z = 99"), "{e}");
    // The OS error once, not twice.
    let o = foamfit(&["solve", "--params", "/nonexistent/p.toml"]);
    let err = fails(&o, &["/nonexistent/p.toml", "os error 2"]);
    assert_eq!(err.matches("os error 2").count(), 1, "{err}");
    let o = foamfit(&[
        "compare",
        "/nonexistent/ct1.csv",
        "--case",
        "/nonexistent/case",
    ]);
    let err = fails(&o, &["os error 2"]);
    assert_eq!(err.matches("os error 2").count(), 1, "{err}");
}

// ---------------------------------------------------------------------------------------
// Order of checks: outputs before the work, nothing written on failure
// ---------------------------------------------------------------------------------------

#[test]
fn outputs_are_checked_before_the_work() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("ft.csv");
    std::fs::write(&out, "the good old result\n").unwrap();
    // solve: a bad --plot does not let --out be replaced.
    for plot in ["/nonexistent/p.png", "p.jpg"] {
        let o = foamfit(
            &[
                &FT[..],
                &["--t-end", "10", "--out", s(&out), "--plot", plot],
            ]
            .concat(),
        );
        fails(&o, &["--plot", plot]);
        assert_eq!(
            std::fs::read_to_string(&out).unwrap(),
            "the good old result\n"
        );
    }
    let o = foamfit(&[&FT[..], &["--t-end", "10", "--out", "/nonexistent/o.csv"]].concat());
    fails(&o, &["--out", "does not exist"]);
    // fit: --out is checked before the data is read and fitted.
    let o = foamfit(&[
        "fit",
        "--model",
        "ft",
        "--aspect-ratio",
        "4.4",
        "/nonexistent/data.csv",
        "--out",
        "/nonexistent/dir/p.toml",
    ]);
    fails(&o, &["--out", "/nonexistent/dir"]);
    // profile: a .jpg plot is refused before the CSV goes to stdout.
    let slab = repo("tests/data/compare/slab");
    let o = foamfit(&[
        "profile",
        s(&slab),
        "--along-flow",
        "surface",
        "--no-postprocess",
        "--plot",
        "p.jpg",
    ]);
    fails(&o, &["--plot", ".png or .svg"]);
    assert!(o.stdout.is_empty());
    // compare: the MSE table is not written when the plot cannot be.
    let ct = dir.path().join("ct1.csv");
    std::fs::write(&ct, slab_ct(1.0, None)).unwrap();
    let mse = dir.path().join("mse.csv");
    let o = foamfit(&[
        "compare",
        s(&ct),
        "--case",
        s(&slab),
        "--no-postprocess",
        "--out",
        s(&mse),
        "--plot",
        "/nonexistent/c.svg",
    ]);
    fails(&o, &["--plot", "/nonexistent"]);
    assert!(!mse.exists());
    assert!(o.stdout.is_empty());
}

// ---------------------------------------------------------------------------------------
// OpenFOAM: a missing application, Ctrl-C during `foamfit run`
// ---------------------------------------------------------------------------------------

#[test]
fn run_names_a_missing_application_and_records_an_interrupt() {
    if !common::openfoam_ready("bad-input corpus", "run_interrupt") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let case = dir.path().join("cub");
    let params = repo("of-cases/params/ard-rsc-table4.toml");
    succeeds(&foamfit(&[
        "prepare",
        "cuboid",
        "--params",
        s(&params),
        "--out",
        s(&case),
        "--end-time",
        "60",
    ]));
    let control = case.join("system/controlDict");
    let good = std::fs::read_to_string(&control).unwrap();
    let app = good
        .lines()
        .find(|l| l.trim_start().starts_with("application"))
        .expect("an application entry")
        .to_string();
    let bad = good.replacen(&app, "application     nonexistentFoam;", 1);
    assert_ne!(bad, good);
    std::fs::write(&control, bad).unwrap();
    let o = foamfit(&["run", s(&case)]);
    let err = fails(
        &o,
        &["controlDict", "application 'nonexistentFoam'", "PATH"],
    );
    assert!(!err.contains("OpenFOAM not found"), "{err}");
    std::fs::write(&control, good).unwrap();

    // Ctrl-C once the solver is under way (results written at t = 1 and 2): foamfit and
    // the solver stop, the record says where, crosscheck says the run is partial.
    let child = foamfit_cmd()
        .args(["run", s(&case)])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let log = case.join("log.pimpleFoam");
    let t0 = std::time::Instant::now();
    while !std::fs::read_to_string(&log).is_ok_and(|l| l.contains("Time = 2.5")) {
        assert!(
            t0.elapsed().as_secs() < 300,
            "the solver did not reach t = 2.5"
        );
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    let pid = child.id().to_string();
    assert!(Command::new("kill")
        .args(["-INT", &pid])
        .status()
        .unwrap()
        .success());
    let o = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(130), "{err}");
    assert!(err.contains("interrupted at t = "), "{err}");
    assert!(err.contains("partial run"), "{err}");
    // The solver is gone too: its log does not grow any more.
    let len = std::fs::metadata(&log).unwrap().len();
    std::thread::sleep(std::time::Duration::from_millis(700));
    assert_eq!(std::fs::metadata(&log).unwrap().len(), len);
    let rec = foamfit::openfoam::run::record::RunRecord::read(&case).expect("run record");
    assert_eq!(
        rec.status,
        foamfit::openfoam::run::record::RunStatus::Interrupted
    );
    let t = rec.last_time.expect("last time");
    assert!((2.5..60.0).contains(&t), "{t}");
    let o = foamfit(&["crosscheck", s(&case)]);
    fails(&o, &["partial run", "interrupted at t = ", "not OK"]);
}
