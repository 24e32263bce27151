//! `foamfit prepare slab`: the case it writes is the one of the fixture generator
//! `tests/data/compare/make-slab.sh` (entry by entry, against the committed golden case
//! `tests/data/compare/slab`), its fiber override, its bad input, and (with OpenFOAM) a
//! real `prepare slab` + `foamfit run` whose mesh and A match the golden output.
//!
//! The OpenFOAM test needs Debian's OpenFOAM v1912 and the plugin; with `CI=true` their
//! absence fails it, locally it is skipped. The others use a stand-in plugin file (the
//! writer only checks that the library exists).

mod common;

use common::{foamfit, foamfit_with_plugin, ok, openfoam_ready, repo, s, stand_in_plugin};
use foamfit::numerics::params::Params;
use foamfit::openfoam::format::parse::{EntryValue, FoamDict, Token, TokenKind};
use foamfit::openfoam::plugin::{read_fiber_objects, FiberOrientation};
use foamfit::openfoam::scene::common::ParamsSource;
use foamfit::openfoam::scene::slab::{write_slab, FiberOverride, SlabSpec};
use foamfit::openfoam::{read_dict, read_symm_tensor_field, FieldValues};
use std::path::{Path, PathBuf};

fn golden() -> PathBuf {
    repo().join("tests/data/compare/slab")
}

/// The fixture's parameters: FT, C_I = 0.01, r = 22.16 with eq. 17.
fn ft_params() -> PathBuf {
    repo().join("of-cases/params/ft-ci0.01.toml")
}

// ---------------------------------------------------------------------------------------
// Comparing parsed dictionaries: same keys in the same order, same words, numbers equal to
// a relative tolerance (the fixture writes its inputs with 12 significant digits).
// ---------------------------------------------------------------------------------------

fn close(a: f64, b: f64, rel: f64) -> bool {
    a == b || (a - b).abs() <= rel * a.abs().max(b.abs())
}

fn numbers_of(values: &FieldValues) -> Vec<f64> {
    match values {
        FieldValues::Uniform(v) => v.clone(),
        FieldValues::NonUniform { data, .. } => data.clone(),
    }
}

fn same_numbers(a: &[f64], b: &[f64], rel: f64, path: &str) -> Result<(), String> {
    if a.len() != b.len() {
        return Err(format!("{path}: {} vs {} numbers", a.len(), b.len()));
    }
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        if !close(*x, *y, rel) {
            return Err(format!("{path}[{i}]: {x} vs {y}"));
        }
    }
    Ok(())
}

fn same_tokens(a: &[Token], b: &[Token], rel: f64, path: &str) -> Result<(), String> {
    if a.len() != b.len() {
        return Err(format!("{path}: {} vs {} tokens", a.len(), b.len()));
    }
    for (x, y) in a.iter().zip(b) {
        let num = |k: &TokenKind| match k {
            TokenKind::Num(v) => Some(*v),
            TokenKind::Int(i) => Some(*i as f64),
            _ => None,
        };
        match (&x.kind, &y.kind) {
            (p, q) if num(p).is_some() && num(q).is_some() => {
                same_numbers(&[num(p).unwrap()], &[num(q).unwrap()], rel, path)?
            }
            (TokenKind::Dict(p), TokenKind::Dict(q)) => same_dict(p, q, rel, path, &[])?,
            (TokenKind::Uniform(p), TokenKind::Uniform(q)) => same_numbers(p, q, rel, path)?,
            (
                TokenKind::List {
                    kind: k1,
                    values: v1,
                },
                TokenKind::List {
                    kind: k2,
                    values: v2,
                },
            ) => {
                if k1 != k2 {
                    return Err(format!("{path}: list of {k1:?} vs {k2:?}"));
                }
                same_numbers(&numbers_of(v1), &numbers_of(v2), rel, path)?
            }
            (p, q) if p == q => {}
            (p, q) => return Err(format!("{path}: {p:?} vs {q:?}")),
        }
    }
    Ok(())
}

/// Same entries (except `skip`) in the same order.
fn same_dict(
    a: &FoamDict,
    b: &FoamDict,
    rel: f64,
    path: &str,
    skip: &[&str],
) -> Result<(), String> {
    let keep = |d: &FoamDict| -> Vec<_> {
        d.entries
            .iter()
            .filter(|e| !skip.contains(&e.key.as_str()))
            .cloned()
            .collect()
    };
    let (ea, eb) = (keep(a), keep(b));
    let keys = |e: &[foamfit::openfoam::format::parse::DictEntry]| -> Vec<String> {
        e.iter().map(|e| e.key.clone()).collect()
    };
    if keys(&ea) != keys(&eb) {
        return Err(format!("{path}: keys {:?} vs {:?}", keys(&ea), keys(&eb)));
    }
    for (x, y) in ea.iter().zip(&eb) {
        let p = format!("{path}/{}", x.key);
        match (&x.value, &y.value) {
            (EntryValue::Dict(p1), EntryValue::Dict(p2)) => same_dict(p1, p2, rel, &p, &[])?,
            (EntryValue::Tokens(t1), EntryValue::Tokens(t2)) => same_tokens(t1, t2, rel, &p)?,
            _ => return Err(format!("{p}: a dictionary on one side only")),
        }
    }
    Ok(())
}

fn body(path: &Path) -> FoamDict {
    read_dict(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .body
}

#[track_caller]
fn assert_same_file(mine: &Path, golden: &Path, rel: f64, skip: &[&str]) {
    if let Err(e) = same_dict(
        &body(mine),
        &body(golden),
        rel,
        &mine.display().to_string(),
        skip,
    ) {
        panic!("{} differs from {}: {e}", mine.display(), golden.display());
    }
}

/// Relative tolerance for the fixture's numbers: it writes U with "%.12g" and A0 as
/// 0.333333333333 (12 significant digits); the writer writes the shortest exact text.
const FIXTURE_DIGITS: f64 = 5e-12;

// ---------------------------------------------------------------------------------------
// The written case against the fixture's
// ---------------------------------------------------------------------------------------

#[test]
fn prepare_slab_writes_the_fixture_case() {
    let tmp = tempfile::tempdir().unwrap();
    let lib = stand_in_plugin(tmp.path());
    let case = tmp.path().join("slab");
    let source = ParamsSource::load(&ft_params()).unwrap();
    let spec = SlabSpec::standard(lib.clone());
    let summary = write_slab(&case, &spec, &source, &FiberOverride::default(), false).unwrap();
    assert_eq!(summary.n_cells, 198);
    assert!(!summary.replaced);
    let g = golden();

    // Mesh: the same vertices, block and patches (the fixture says convertToMeters, the
    // writer scale: both 1).
    let mine = body(&case.join("system/blockMeshDict"));
    assert_eq!(mine.get_f64("scale"), Some(1.0));
    assert_eq!(
        body(&g.join("system/blockMeshDict")).get_f64("convertToMeters"),
        Some(1.0)
    );
    assert_same_file(
        &case.join("system/blockMeshDict"),
        &g.join("system/blockMeshDict"),
        0.0,
        &["scale", "convertToMeters"],
    );
    // Schemes and solvers: identical.
    for f in ["system/fvSchemes", "system/fvSolution"] {
        assert_same_file(&case.join(f), &g.join(f), 0.0, &[]);
    }
    // The flow and the initial orientation, to the fixture's 12 digits.
    for f in ["0/U", "0/A"] {
        assert_same_file(&case.join(f), &g.join(f), FIXTURE_DIGITS, &[]);
    }

    // controlDict: the same run settings; the plugin is loaded from its absolute path
    // (the fixture relies on LD_LIBRARY_PATH).
    let (cm, cg) = (
        body(&case.join("system/controlDict")),
        body(&g.join("system/controlDict")),
    );
    same_dict(&cm, &cg, 0.0, "controlDict", &["libs", "functions"]).unwrap();
    let libs = |d: &FoamDict| match d.get_tokens("libs").unwrap() {
        [open, t, close]
            if open.kind == TokenKind::Punct('(') && close.kind == TokenKind::Punct(')') =>
        {
            match &t.kind {
                TokenKind::Str(s) => PathBuf::from(s),
                k => panic!("libs: {k:?}"),
            }
        }
        t => panic!("libs: {t:?}"),
    };
    assert_eq!(libs(&cm), lib);
    assert_eq!(libs(&cg).file_name(), lib.file_name());
    // The function object: the same entries for the same model, read as the plugin
    // reads them.
    let (fm, fg) = (
        read_fiber_objects(&case).unwrap(),
        read_fiber_objects(&g).unwrap(),
    );
    assert_eq!((fm.len(), fg.len()), (1, 1));
    let (om, og): (FiberOrientation, FiberOrientation) =
        (fm[0].config.clone().unwrap(), fg[0].config.clone().unwrap());
    assert_eq!(om.libs, vec![lib.display().to_string()]);
    assert_eq!(
        FiberOrientation {
            libs: og.libs.clone(),
            ..om.clone()
        },
        og
    );
    assert!(om.projection);
    let functions = |d: &FoamDict| -> FoamDict {
        match &d.get_dict("functions").unwrap().entries[..] {
            [e] => match &e.value {
                EntryValue::Dict(f) => f.clone(),
                _ => panic!("function object is not a dictionary"),
            },
            e => panic!("{} function objects", e.len()),
        }
    };
    same_dict(
        &functions(&cm),
        &functions(&cg),
        0.0,
        "functions",
        &["libs"],
    )
    .unwrap();

    // The parameters file is copied verbatim (no override).
    let copy = std::fs::read_to_string(case.join("foamfitParams.toml")).unwrap();
    assert!(copy.ends_with(&source.text));
}

#[test]
fn prepare_slab_fiber_override() {
    let tmp = tempfile::tempdir().unwrap();
    stand_in_plugin(tmp.path());
    // The ARD-RSC of Table 4 as `foamfit fit` writes it: the SPH fibers (r = 4.43).
    let table4 = repo().join("data/params/ard-rsc-fitted.toml");
    let text = std::fs::read_to_string(&table4).unwrap();
    let sph = tmp.path().join("ard-rsc-sph.toml");
    let replaced = text.replace("aspect_ratio = 22.16", "aspect_ratio = 4.431135");
    assert_ne!(replaced, text);
    std::fs::write(&sph, replaced).unwrap();

    let plate = tmp.path().join("plate-fiber");
    let o = foamfit_with_plugin(
        tmp.path(),
        &[
            "prepare",
            "slab",
            "--params",
            s(&sph),
            "--aspect-ratio",
            "22.16",
            "--volume-fraction",
            "0.1",
            "--out",
            s(&plate),
        ],
    );
    let err = ok(o);
    assert!(err.contains("from the command line"), "{err}");
    let direct = tmp.path().join("direct");
    ok(foamfit_with_plugin(
        tmp.path(),
        &[
            "prepare",
            "slab",
            "--params",
            s(&table4),
            "--out",
            s(&direct),
        ],
    ));
    // With the plate's fiber the function object is the one of the file at r = 22.16.
    let a = read_fiber_objects(&plate).unwrap()[0]
        .config
        .clone()
        .unwrap();
    let b = read_fiber_objects(&direct).unwrap()[0]
        .config
        .clone()
        .unwrap();
    assert_eq!(a, b);
    assert!((a.model.aspect_ratio - 15.42183412736).abs() < 1e-11);
    // The copy in the case holds the parameters as used.
    let used = Params::load(&plate.join("foamfitParams.toml")).unwrap();
    assert_eq!(used.fiber.aspect_ratio, 22.16);
    assert_eq!(used.fiber.volume_fraction, Some(0.1));
    assert_eq!(used.model.kappa, Some(0.5275));
    // Without the override the file's own fiber: eq. 17 of 4.431135.
    let sph_case = tmp.path().join("sph-fiber");
    ok(foamfit_with_plugin(
        tmp.path(),
        &[
            "prepare",
            "slab",
            "--params",
            s(&sph),
            "--out",
            s(&sph_case),
        ],
    ));
    let c = read_fiber_objects(&sph_case).unwrap()[0]
        .config
        .clone()
        .unwrap();
    let r = 4.431135f64;
    let zhang = 0.000035 * r * r * r - 0.00467 * r * r + 0.764 * r + 0.404;
    assert!((c.model.aspect_ratio - zhang).abs() < 1e-12);
}

#[test]
fn prepare_slab_bad_input() {
    let tmp = tempfile::tempdir().unwrap();
    stand_in_plugin(tmp.path());
    let out = tmp.path().join("case");
    let run = |extra: &[&str]| {
        let mut args = vec![
            "prepare",
            "slab",
            "--params",
            s(&ft_params()).to_owned().leak(),
        ];
        args.extend_from_slice(extra);
        foamfit_with_plugin(tmp.path(), &args)
    };
    let fails = |o: std::process::Output, want: &str| {
        let e = String::from_utf8_lossy(&o.stderr).into_owned();
        assert!(!o.status.success(), "succeeded: {e}");
        assert!(e.contains(want), "'{want}' not in: {e}");
        assert!(!e.contains("panicked"), "{e}");
    };
    fails(
        run(&["--out", s(&out), "--aspect-ratio", "0.5"]),
        "--aspect-ratio",
    );
    fails(
        run(&["--out", s(&out), "--volume-fraction", "1.2"]),
        "--volume-fraction",
    );
    fails(
        run(&["--out", s(&out), "--aspect-ratio", "nan"]),
        "--aspect-ratio",
    );
    assert!(!out.exists(), "a refused case was written");
    let missing = tmp.path().join("nope.toml");
    fails(
        foamfit_with_plugin(
            tmp.path(),
            &["prepare", "slab", "--params", s(&missing), "--out", s(&out)],
        ),
        "nope.toml",
    );
    // Written once; again only with --force, and a user's file stops even --force.
    ok(run(&["--out", s(&out)]));
    fails(run(&["--out", s(&out)]), "--force");
    ok(run(&["--out", s(&out), "--force"]));
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    fails(run(&["--out", s(&out), "--force"]), "notes.txt");
    assert_eq!(
        std::fs::read_to_string(out.join("notes.txt")).unwrap(),
        "mine"
    );
    // No plugin: an error naming build-plugin.sh.
    let empty = tempfile::tempdir().unwrap();
    let o = foamfit_with_plugin(
        empty.path(),
        &[
            "prepare",
            "slab",
            "--params",
            s(&ft_params()),
            "--out",
            s(&tmp.path().join("x")),
        ],
    );
    fails(o, "build-plugin.sh");
}

// ---------------------------------------------------------------------------------------
// With OpenFOAM: prepare slab + foamfit run against the golden output
// ---------------------------------------------------------------------------------------

fn max_abs_diff(a: &[[f64; 6]], b: &[[f64; 6]]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .flat_map(|(x, y)| x.iter().zip(y).map(|(p, q)| (p - q).abs()))
        .fold(0.0, f64::max)
}

/// |A - A_golden| at t = 0.5 and 1 of `prepare slab` + `foamfit run`: measured 2.0e-12
/// (all of it from the fixture's inputs rounded to 12 digits, see below). The bound is
/// five times that.
const TOL_A: f64 = 1e-11;

#[test]
fn prepare_slab_run_matches_the_golden_output() {
    if !openfoam_ready(
        "OpenFOAM slab",
        "prepare_slab_run_matches_the_golden_output",
    ) {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let case = tmp.path().join("slab");
    ok(foamfit(&[
        "prepare",
        "slab",
        "--params",
        s(&ft_params()),
        "--out",
        s(&case),
    ]));
    let err = ok(foamfit(&["run", s(&case)]));
    assert!(err.contains("executed 50 times"), "{err}");
    let g = golden();

    // The same mesh, as blockMesh wrote it, and the same cell centres.
    for f in ["points", "faces", "owner", "neighbour", "boundary"] {
        let p = format!("constant/polyMesh/{f}");
        assert_same_file(&case.join(&p), &g.join(&p), 0.0, &[]);
    }
    let c = foamfit::openfoam::read_cell_centres(&case.join("0/C")).unwrap();
    let cg = foamfit::openfoam::read_cell_centres(&g.join("1/C")).unwrap();
    assert_eq!(c, cg);

    // A at both write times.
    for t in ["0.5", "1"] {
        let a = read_symm_tensor_field(&case.join(t).join("A")).unwrap();
        let ag = read_symm_tensor_field(&g.join(t).join("A")).unwrap();
        let d = max_abs_diff(&a, &ag);
        eprintln!("t = {t}: max |A - A_golden| = {d:.3e}");
        assert!(d < TOL_A, "t = {t}: max |A - A_golden| = {d:e}");
        // A varies over the thickness (the check is not of a uniform field).
        assert!((a[0][0] - a[18 * 5][0]).abs() > 0.01);
    }

    // The difference is the fixture's inputs: with its 0/U ("%.12g") and 0/A
    // (0.333333333333) in the case, the run is bit-equal to the golden output.
    for f in ["0/U", "0/A"] {
        std::fs::copy(g.join(f), case.join(f)).unwrap();
    }
    ok(foamfit(&["run", s(&case)]));
    for t in ["0.5", "1"] {
        let a = read_symm_tensor_field(&case.join(t).join("A")).unwrap();
        let ag = read_symm_tensor_field(&g.join(t).join("A")).unwrap();
        assert_eq!(max_abs_diff(&a, &ag), 0.0, "t = {t}");
    }
}
