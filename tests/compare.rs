//! CT comparison (paper Sect. 4.3): CT CSV validation, column extraction, sampling, MSE,
//! along-flow profiles, the golden OpenFOAM slab (tests/data/compare/, made by
//! make-slab.sh) and the `compare`/`profile` CLI.

use foamfit::results::compare::{
    along_flow, compare_column, extract_column, interp_linear, mse, parse_ct_csv, read_case,
    read_ct_csv, resolve_time, sample_column, synthetic_ct, CaseScene, CompareError, CtProfile,
    Layer, MeshUnit, Position, Sampling, SprueSide, Surface, TimeSel,
};
mod common;

use common::{copy_dir, foamfit_cmd};
use foamfit::openfoam::run::openfoam_command;
use std::path::{Path, PathBuf};

fn data(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/compare")
        .join(p)
}

const MIN: Surface = Surface {
    side: SprueSide::Min,
    x3_mm: None,
};

// ---------------------------------------------------------------------------------------
// Hand-computed MSE
// ---------------------------------------------------------------------------------------

#[test]
fn mse_by_hand() {
    // (0.1^2 + 0.2^2 + 0^2) / 3 = 0.05 / 3
    let m = mse(&[0.5, 0.7, 0.3], &[0.4, 0.9, 0.3]);
    assert!((m - 0.05 / 3.0).abs() < 1e-15, "{m}");
    assert!(mse(&[], &[]).is_nan());
    assert!(mse(&[1.0], &[1.0, 2.0]).is_nan());
}

/// A 1 x 1 x 4 column (x3 centres 0.25, 0.75, 1.25, 1.75 mm) compared with four CT
/// points at the centres: MSEs computed by hand.
#[test]
fn column_mse_by_hand() {
    let centres: Vec<[f64; 3]> = (0..4).map(|k| [0.0, 0.0, 0.25 + 0.5 * k as f64]).collect();
    let a11 = [0.8, 0.7, 0.5, 0.6];
    let a22 = [0.1, 0.2, 0.3, 0.2];
    let a: Vec<[f64; 6]> = (0..4)
        .map(|k| [a11[k], 0.0, 0.0, a22[k], 0.0, 1.0 - a11[k] - a22[k]])
        .collect();
    let col = extract_column(&centres, &a, [0.0, 0.0], MIN).unwrap();
    assert_eq!(col.z_mm, vec![0.25, 0.75, 1.25, 1.75]);
    assert_eq!(col.surface_x3_mm, 0.0);
    let ct = parse_ct_csv(
        Path::new("hand.csv"),
        "z,A11,A22\n0.25,0.9,0.1\n0.75,0.7,0.1\n1.25,0.3,0.4\n1.75,0.6,0.2\n",
    )
    .unwrap();
    let c = compare_column(col, &ct);
    assert_eq!(c.sampling, Sampling::CellCentres);
    // A11: (0.1^2 + 0 + 0.2^2 + 0) / 4 = 0.0125; A22: (0 + 0.1^2 + 0.1^2 + 0) / 4 = 0.005
    assert!((c.mse_a11 - 0.0125).abs() < 1e-15, "{}", c.mse_a11);
    assert!((c.mse_a22 - 0.005).abs() < 1e-15, "{}", c.mse_a22);
    assert!((c.mse_sum() - 0.0175).abs() < 1e-15);
}

#[test]
fn off_centre_ct_points_are_interpolated_linearly_and_clamped() {
    let centres: Vec<[f64; 3]> = (0..4).map(|k| [0.0, 0.0, 0.25 + 0.5 * k as f64]).collect();
    let a: Vec<[f64; 6]> = (0..4)
        .map(|k| [0.2 * k as f64, 0.0, 0.0, 0.1, 0.0, 0.0])
        .collect();
    let col = extract_column(&centres, &a, [0.0, 0.0], MIN).unwrap();
    // 0.5 is halfway between 0.25 and 0.75 (A11 0 and 0.2); 0.1 and 1.9 beyond the ends
    let (a11, a22, s) = sample_column(&col, &[0.1, 0.5, 1.5, 1.9]);
    assert_eq!(s, Sampling::Interpolated { clamped: 2 });
    let want = [0.0, 0.1, 0.5, 0.6];
    for (g, w) in a11.iter().zip(want) {
        assert!((g - w).abs() < 1e-12, "{a11:?}");
    }
    assert!(a22.iter().all(|v| (v - 0.1).abs() < 1e-15));
    // CT z's rounded to 1e-4 of a centre still count as cell centres
    let (_, _, s) = sample_column(&col, &[0.2501, 1.7499]);
    assert_eq!(s, Sampling::CellCentres);
    let (v, c) = interp_linear(&[0.0, 1.0], &[0.0, 2.0], &[0.25]);
    assert_eq!((v[0], c), (0.5, 0));
}

#[test]
fn sprue_side_max_and_explicit_surface() {
    let centres: Vec<[f64; 3]> = (0..4).map(|k| [0.0, 0.0, 0.25 + 0.5 * k as f64]).collect();
    let a: Vec<[f64; 6]> = (0..4)
        .map(|k| [k as f64, 0.0, 0.0, 0.0, 0.0, 0.0])
        .collect();
    let side_max = Surface {
        side: SprueSide::Max,
        x3_mm: None,
    };
    let col = extract_column(&centres, &a, [0.0, 0.0], side_max).unwrap();
    assert_eq!(col.surface_x3_mm, 2.0);
    assert_eq!(col.z_mm, vec![0.25, 0.75, 1.25, 1.75]);
    assert_eq!(col.a11(), vec![3.0, 2.0, 1.0, 0.0]);
    let explicit = Surface {
        side: SprueSide::Min,
        x3_mm: Some(-0.25),
    };
    let col = extract_column(&centres, &a, [0.0, 0.0], explicit).unwrap();
    assert_eq!(col.z_mm, vec![0.5, 1.0, 1.5, 2.0]);
}

// ---------------------------------------------------------------------------------------
// CT CSV validation
// ---------------------------------------------------------------------------------------

const GOOD: &str = "\
# synthetic
z,A11,A22,A11_min,A11_max,A22_min,A22_max

0.1,0.8,0.1,0.75,0.85,0.05,0.15
0.3,0.6,0.3,0.6,0.6,0.3,0.3
";

#[test]
fn ct_csv_good() {
    let ct = parse_ct_csv(Path::new("ct.csv"), GOOD).unwrap();
    assert_eq!(ct.z_mm, vec![0.1, 0.3]);
    assert_eq!(ct.a11, vec![0.8, 0.6]);
    assert_eq!(ct.a22, vec![0.1, 0.3]);
    assert_eq!(ct.a11_band, Some((vec![0.75, 0.6], vec![0.85, 0.6])));
    // any order, case-insensitive, no band
    let ct = parse_ct_csv(Path::new("ct.csv"), "a22,Z,a11\n0.2,0.5,0.7\n").unwrap();
    assert_eq!((ct.z_mm[0], ct.a11[0], ct.a22[0]), (0.5, 0.7, 0.2));
    assert!(ct.a11_band.is_none() && ct.a22_band.is_none());
}

fn ct_err(text: &str) -> String {
    match parse_ct_csv(Path::new("dir/ct.csv"), text) {
        Ok(_) => panic!("accepted: {text}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn ct_csv_errors_name_file_and_line() {
    let cases: &[(&str, &str)] = &[
        ("", "dir/ct.csv: no header"),
        ("# only a comment\n", "dir/ct.csv: no header"),
        ("z,A11\n0,1\n", "dir/ct.csv:1: missing column 'A22'"),
        ("z,A11,A22,foo\n", "dir/ct.csv:1: unknown column 'foo'"),
        ("0.1,0.8,0.1\n", "dir/ct.csv:1: expected a header"),
        ("z,A11,A22,z\n", "dir/ct.csv:1: column 'z' given twice"),
        ("z,A11,A22,A11_min\n", "dir/ct.csv:1: A11_min and A11_max"),
        ("z,A11,A22\n", "dir/ct.csv:1: no data rows"),
        (
            "z,A11,A22\n0.1,0.8\n",
            "dir/ct.csv:2: 2 columns, the header has 3",
        ),
        (
            "z,A11,A22\n0.1,x,0.1\n",
            "dir/ct.csv:2: A11: 'x' is not a number",
        ),
        ("z,A11,A22\n0.1,NaN,0.1\n", "dir/ct.csv:2: A11: not finite"),
        (
            "z,A11,A22\n-0.1,0.8,0.1\n",
            "dir/ct.csv:2: z = -0.1 mm is negative",
        ),
        (
            "z,A11,A22\n0.1,0.8,0.1\n\n0.1,0.8,0.1\n",
            "dir/ct.csv:4: z = 0.1 mm does not increase",
        ),
        (
            "z,A11,A22\n0.1,1.2,0.1\n",
            "dir/ct.csv:2: A11 = 1.2 is outside [0, 1]",
        ),
        ("z,A11,A22\n0.1,0.8,0.3\n", "dir/ct.csv:2: A11 + A22 = 1.1"),
        (
            "z,A11,A22,A22_min,A22_max\n0.1,0.8,0.1,0.15,0.2\n",
            "dir/ct.csv:2: A22 = 0.1 is not within A22_min = 0.15",
        ),
    ];
    for (text, want) in cases {
        let got = ct_err(text);
        assert!(
            got.starts_with(want),
            "{text:?}:\n got  {got}\n want {want}..."
        );
    }
    let missing = read_ct_csv(Path::new("/nonexistent/ct.csv")).unwrap_err();
    assert!(matches!(missing, CompareError::Io { .. }));
    assert!(missing.to_string().starts_with("/nonexistent/ct.csv: "));
}

#[test]
fn positions_parse() {
    assert_eq!("ct1".parse::<Position>().unwrap(), Position::Ct1);
    assert_eq!(" CT2 ".parse::<Position>().unwrap(), Position::Ct2);
    assert_eq!(
        "100,-5.5".parse::<Position>().unwrap(),
        Position::At([100.0, -5.5])
    );
    assert!("100".parse::<Position>().is_err());
    assert!("a,b".parse::<Position>().is_err());
    assert!("inf,0".parse::<Position>().is_err());
    let scene = CaseScene {
        ct1_mm: Some([140.0, 1.0]),
        ..CaseScene::default()
    };
    assert_eq!(Position::Ct1.resolve(&scene), [140.0, 1.0]);
    assert_eq!(Position::Ct2.resolve(&scene), [216.0, 0.0]);
    assert!("later".parse::<TimeSel>().is_err());
    assert_eq!("0.5".parse::<TimeSel>().unwrap(), TimeSel::At(0.5));
}

// ---------------------------------------------------------------------------------------
// Golden: the OpenFOAM slab (6 x 3 x 11 cells, x1 0..0.3 m, x2 -0.015..0.015 m,
// x3 0..0.002 m; A written by the plugin's fiberOrientation under scalarTransportFoam)
// ---------------------------------------------------------------------------------------

/// The rows of a non-uniform internalField, parsed here by plain string handling
/// (independent of foamfit's nom parser).
fn rows_by_hand(path: &Path, n: usize) -> Vec<Vec<f64>> {
    let text = std::fs::read_to_string(path).unwrap();
    let start = text.find("internalField").unwrap();
    let body = &text[start..];
    let open = body.find("\n(").unwrap() + 2;
    body[open..]
        .lines()
        .map(str::trim)
        .filter(|l| l.starts_with('('))
        .take(n)
        .map(|l| {
            l.trim_matches(|c| c == '(' || c == ')')
                .split_whitespace()
                .map(|x| x.parse::<f64>().unwrap())
                .collect()
        })
        .collect()
}

/// blockMesh's cell index of cell (i, j, k) in the 6 x 3 x 11 block.
fn cell(i: usize, j: usize, k: usize) -> usize {
    i + 6 * (j + 3 * k)
}

/// A CT profile at the eleven cell-centre z's (rounded to 1e-4 mm, as CT files are),
/// with hand-chosen values.
fn golden_ct() -> (String, Vec<f64>, Vec<f64>) {
    let a11: Vec<f64> = (0..11).map(|k| 0.5 + 0.03 * k as f64).collect();
    let a22: Vec<f64> = (0..11).map(|k| 0.3 - 0.01 * k as f64).collect();
    let mut s = String::from("z,A11,A22\n");
    for k in 0..11 {
        let z = (k as f64 + 0.5) * 2.0 / 11.0;
        s.push_str(&format!("{z:.4},{},{}\n", a11[k], a22[k]));
    }
    (s, a11, a22)
}

#[test]
fn golden_slab_column_and_mse() {
    let case = data("slab");
    let d = read_case(&case, "A", TimeSel::Latest, MeshUnit::M, false).unwrap();
    assert_eq!(d.time, "1");
    assert_eq!(d.centres_mm.len(), 198);
    let a_hand = rows_by_hand(&case.join("1/A"), 198);
    let c_hand = rows_by_hand(&case.join("1/C"), 198);
    assert_eq!(a_hand.len(), 198);

    // CT1 = (138, 0) mm lies in the cells i = 2 (x1 100..150 mm), j = 1 (x2 = 0)
    let col = extract_column(&d.centres_mm, &d.a, Position::Ct1.resolve(&d.scene), MIN).unwrap();
    assert_eq!(
        col.cells,
        (0..11).map(|k| cell(2, 1, k)).collect::<Vec<_>>()
    );
    assert!((col.centre_mm[0] - 125.0).abs() < 1e-9 && col.centre_mm[1].abs() < 1e-9);
    assert!((col.cell_size_mm[0] - 50.0).abs() < 1e-9);
    assert!((col.cell_size_mm[1] - 10.0).abs() < 1e-9);
    assert!(col.surface_x3_mm.abs() < 1e-9);
    for k in 0..11 {
        let z = (k as f64 + 0.5) * 2.0 / 11.0;
        assert!((col.z_mm[k] - z).abs() < 1e-9, "z {k}: {}", col.z_mm[k]);
        assert!((col.x3_mm[k] - 1000.0 * c_hand[cell(2, 1, k)][2]).abs() < 1e-9);
        assert_eq!(col.a[k][0], a_hand[cell(2, 1, k)][0]);
        assert_eq!(col.a[k][3], a_hand[cell(2, 1, k)][3]);
    }
    // a real skin-core profile: A11 high at both surfaces, low in the core
    assert!(col.a[0][0] > 0.7 && col.a[10][0] > 0.7 && col.a[5][0] < 0.45);

    let (text, ct11, ct22) = golden_ct();
    let ct = parse_ct_csv(Path::new("golden.csv"), &text).unwrap();
    let cmp = compare_column(col, &ct);
    assert_eq!(cmp.sampling, Sampling::CellCentres);
    let want11 = (0..11)
        .map(|k| (a_hand[cell(2, 1, k)][0] - ct11[k]).powi(2))
        .sum::<f64>()
        / 11.0;
    let want22 = (0..11)
        .map(|k| (a_hand[cell(2, 1, k)][3] - ct22[k]).powi(2))
        .sum::<f64>()
        / 11.0;
    assert!(
        (cmp.mse_a11 - want11).abs() < 1e-15,
        "{} {want11}",
        cmp.mse_a11
    );
    assert!(
        (cmp.mse_a22 - want22).abs() < 1e-15,
        "{} {want22}",
        cmp.mse_a22
    );

    // CT2 = (216, 0) mm: i = 4 (x1 200..250 mm); x2 = 10 mm: j = 2
    let col2 = extract_column(&d.centres_mm, &d.a, Position::Ct2.resolve(&d.scene), MIN).unwrap();
    assert_eq!(col2.cells[0], cell(4, 1, 0));
    let col3 = extract_column(&d.centres_mm, &d.a, [138.0, 8.0], MIN).unwrap();
    assert_eq!(col3.cells[3], cell(2, 2, 3));
    // off the mesh, or a mesh in the wrong unit
    let e = extract_column(&d.centres_mm, &d.a, [500.0, 0.0], MIN).unwrap_err();
    assert!(e.to_string().contains("not on the mesh"), "{e}");
    let dmm = read_case(&case, "A", TimeSel::Latest, MeshUnit::Mm, false).unwrap();
    assert!(extract_column(&dmm.centres_mm, &dmm.a, [138.0, 0.0], MIN).is_err());
}

#[test]
fn golden_decomposed_equals_serial() {
    let s = read_case(&data("slab"), "A", TimeSel::Latest, MeshUnit::M, false).unwrap();
    let d = read_case(
        &data("slab-decomposed"),
        "A",
        TimeSel::Latest,
        MeshUnit::M,
        false,
    )
    .unwrap();
    assert_eq!(d.time, "1");
    for pos in [Position::Ct1, Position::Ct2] {
        let cs = extract_column(&s.centres_mm, &s.a, pos.resolve(&s.scene), MIN).unwrap();
        let cd = extract_column(&d.centres_mm, &d.a, pos.resolve(&d.scene), MIN).unwrap();
        assert_eq!(cs.cells, cd.cells);
        assert_eq!(cs.a, cd.a);
        assert_eq!(cs.z_mm, cd.z_mm);
    }
}

#[test]
fn golden_time_selection() {
    let case = data("slab");
    assert_eq!(resolve_time(&case, TimeSel::At(0.5), "A").unwrap(), "0.5");
    let e = resolve_time(&case, TimeSel::At(2.0), "A").unwrap_err();
    assert!(e.to_string().contains("times with it: 0 0.5 1"), "{e}");
    // time 0: uniform isotropic A, cell centres taken from time 1 (static mesh)
    let d = read_case(&case, "A", TimeSel::At(0.0), MeshUnit::M, false).unwrap();
    assert_eq!(d.time, "0");
    assert!(d.a.iter().all(|a| (a[0] - 0.333333333333).abs() < 1e-12));
    // 0.5 differs from 1
    let half = read_case(&case, "A", TimeSel::At(0.5), MeshUnit::M, false).unwrap();
    let last = read_case(&case, "A", TimeSel::Latest, MeshUnit::M, false).unwrap();
    assert_ne!(half.a, last.a);
}

#[test]
fn golden_along_flow() {
    let d = read_case(&data("slab"), "A", TimeSel::Latest, MeshUnit::M, false).unwrap();
    let a_hand = rows_by_hand(&data("slab/1/A"), 198);
    let s = along_flow(&d.centres_mm, &d.a, 0.0, Layer::Surface, MIN, (0.0, 216.0)).unwrap();
    assert_eq!(s.x1_mm, vec![25.0, 75.0, 125.0, 175.0]);
    assert_eq!(s.cells, (0..4).map(|i| cell(i, 1, 0)).collect::<Vec<_>>());
    assert!(s.z_mm.iter().all(|z| (z - 1.0 / 11.0).abs() < 1e-9));
    assert_eq!(s.a11[1], a_hand[cell(1, 1, 0)][0]);
    let m = along_flow(&d.centres_mm, &d.a, 0.0, Layer::Midplane, MIN, (0.0, 300.0)).unwrap();
    assert_eq!(m.cells, (0..6).map(|i| cell(i, 1, 5)).collect::<Vec<_>>());
    assert!(m.z_mm.iter().all(|z| (z - 1.0).abs() < 1e-9));
    let side_max = Surface {
        side: SprueSide::Max,
        x3_mm: None,
    };
    let t = along_flow(
        &d.centres_mm,
        &d.a,
        0.0,
        Layer::Surface,
        side_max,
        (0.0, 216.0),
    )
    .unwrap();
    assert_eq!(t.cells[0], cell(0, 1, 10));
}

/// A plate of 3 layers with a taller column (a sprue above x1 = 0): the along-flow
/// profile stays in the plate.
#[test]
fn along_flow_cuts_the_sprue() {
    let mut centres = Vec::new();
    for i in 0..4 {
        let n = if i == 0 { 6 } else { 3 };
        for k in 0..n {
            centres.push([i as f64 * 2.0, 0.0, 0.5 + k as f64]);
        }
    }
    let a: Vec<[f64; 6]> = centres
        .iter()
        .map(|c| [c[2] / 10.0, 0.0, 0.0, 0.0, 0.0, 0.0])
        .collect();
    let side_max = Surface {
        side: SprueSide::Max,
        x3_mm: None,
    };
    let p = along_flow(&centres, &a, 0.0, Layer::Surface, side_max, (0.0, 10.0)).unwrap();
    assert_eq!(p.x3_mm, vec![2.5; 4]);
    let m = along_flow(&centres, &a, 0.0, Layer::Midplane, side_max, (0.0, 10.0)).unwrap();
    assert_eq!(m.x3_mm, vec![1.5; 4]);
}

#[test]
fn synthetic_ct_is_seeded_and_valid() {
    let d = read_case(&data("slab"), "A", TimeSel::Latest, MeshUnit::M, false).unwrap();
    let col = extract_column(&d.centres_mm, &d.a, [138.0, 0.0], MIN).unwrap();
    let a = synthetic_ct(&col, 7, 0.02, 3);
    let b = synthetic_ct(&col, 7, 0.02, 3);
    let c = synthetic_ct(&col, 8, 0.02, 3);
    assert_eq!(a, b);
    assert_ne!(a, c);
    let text = foamfit::results::compare::ct_csv_string(&a, "SYNTHETIC");
    assert!(text.starts_with("# SYNTHETIC\nz,A11,A22,A11_min,A11_max,A22_min,A22_max\n"));
    let back: CtProfile = parse_ct_csv(Path::new("synthetic.csv"), &text).unwrap();
    assert_eq!(back.len(), 11);
    let cmp = compare_column(col, &back);
    assert_eq!(cmp.sampling, Sampling::CellCentres);
    // noise sd 0.02 averaged over 3 scans: MSE about 0.02^2 / 3
    assert!(cmp.mse_a11 < 5e-4 && cmp.mse_a11 > 1e-6, "{}", cmp.mse_a11);
}

#[test]
fn missing_centres_without_postprocess_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let case = dir.path().join("slab");
    copy_dir(&data("slab"), &case);
    std::fs::remove_file(case.join("1/C")).unwrap();
    let e = read_case(&case, "A", TimeSel::Latest, MeshUnit::M, false).unwrap_err();
    assert!(e.to_string().contains("no cell centres"), "{e}");
    // With OpenFOAM installed, postProcess -func writeCellCentres writes them.
    if openfoam_command("postProcess")
        .arg("-help")
        .output()
        .is_ok()
    {
        let d = read_case(&case, "A", TimeSel::Latest, MeshUnit::M, true).unwrap();
        assert!(case.join("1/C").exists());
        let s = read_case(&data("slab"), "A", TimeSel::Latest, MeshUnit::M, false).unwrap();
        for (p, q) in d.centres_mm.iter().zip(&s.centres_mm) {
            for k in 0..3 {
                assert!((p[k] - q[k]).abs() < 1e-9);
            }
        }
        // A failing postProcess (here: no case there) is an error with its last lines.
        let e =
            foamfit::openfoam::run::post_process(&dir.path().join("none"), "writeCellCentres", "1")
                .unwrap_err()
                .to_string();
        assert!(
            e.starts_with("postProcess -func writeCellCentres failed: ")
                && e.contains("cannot open case directory"),
            "{e}"
        );
    }
}

// ---------------------------------------------------------------------------------------
// CLI
// ---------------------------------------------------------------------------------------

#[test]
fn cli_compare_table_csv_and_plots() {
    let dir = tempfile::tempdir().unwrap();
    let ct = dir.path().join("golden-ct1.csv");
    let (text, _, _) = golden_ct();
    std::fs::write(&ct, text).unwrap();
    let out = dir.path().join("mse.csv");
    let plot = dir.path().join("cmp.svg");
    let prof = dir.path().join("prof.csv");
    let o = foamfit_cmd()
        .arg("compare")
        .arg(&ct)
        .arg("--case")
        .arg(data("slab"))
        .arg("--case")
        .arg(data("slab-decomposed"))
        .args(["--label", "serial", "--label", "decomposed"])
        .arg("--out")
        .arg(&out)
        .arg("--plot")
        .arg(&plot)
        .arg("--profiles-out")
        .arg(&prof)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.starts_with("position"), "{stdout}");
    assert_eq!(stdout.lines().count(), 3, "{stdout}");
    assert!(stdout.contains("cell-centres"));
    let csv = std::fs::read_to_string(&out).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 3);
    assert!(lines[0].starts_with("position,x1_mm,x2_mm,label,case,time,n_points"));
    // serial and decomposed: the same MSEs (last three columns)
    let tail = |l: &str| {
        l.rsplitn(4, ',')
            .take(3)
            .map(String::from)
            .collect::<Vec<_>>()
    };
    assert_eq!(tail(lines[1]), tail(lines[2]));
    assert!(lines[1].starts_with("CT1,138,0,serial,"));
    assert!(plot.exists());
    assert!(dir.path().join("cmp-mse.svg").exists());
    assert_eq!(
        std::fs::read_to_string(&prof).unwrap().lines().count(),
        1 + 2 * 11
    );
}

#[test]
fn cli_compare_bad_input_is_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let ct = dir.path().join("ct1.csv");
    std::fs::write(&ct, "z,A11,A22\n0.1,0.8,0.1\n0.05,0.8,0.1\n").unwrap();
    let run = |extra: &[&str], ct: &Path| {
        let o = foamfit_cmd()
            .arg("compare")
            .arg(ct)
            .arg("--case")
            .arg(data("slab"))
            .args(extra)
            .output()
            .unwrap();
        assert!(!o.status.success());
        let e = String::from_utf8_lossy(&o.stderr).to_string();
        assert_eq!(e.trim_end().lines().count(), 1, "{e}");
        e
    };
    let e = run(&[], &ct);
    assert!(
        e.contains("ct1.csv:3: z = 0.05 mm does not increase"),
        "{e}"
    );
    let (text, _, _) = golden_ct();
    std::fs::write(&ct, text).unwrap();
    let e = run(&["--label", "a", "--label", "b"], &ct);
    assert!(e.contains("2 --label for 1 --case"), "{e}");
    let e = run(&["--position", "CT3"], &ct);
    assert!(e.contains("--position"), "{e}");
    let e = run(&["--time", "7"], &ct);
    assert!(e.contains("no time 7"), "{e}");
    let e = run(&["--position", "900,0"], &ct);
    assert!(e.contains("not on the mesh"), "{e}");
    let e = run(&["--sprue-side", "top"], &ct);
    assert!(e.contains("--sprue-side"), "{e}");
    let other = dir.path().join("profile.csv");
    std::fs::copy(&ct, &other).unwrap();
    let e = run(&[], &other);
    assert!(e.contains("cannot tell the CT position"), "{e}");
}

#[test]
fn cli_profile_and_synthetic_generator() {
    let dir = tempfile::tempdir().unwrap();
    let ct = dir.path().join("ct1.csv");
    let o = foamfit_cmd()
        .arg("compare")
        .arg("--synthetic-ct")
        .arg(&ct)
        .arg("--case")
        .arg(data("slab"))
        .args(["--position", "CT1", "--seed", "3"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&ct).unwrap();
    assert!(text.starts_with("# SYNTHETIC"), "{text}");
    read_ct_csv(&ct).unwrap();

    let plot = dir.path().join("flow.png");
    let o = foamfit_cmd()
        .arg("profile")
        .arg(data("slab"))
        .args(["--along-flow", "surface", "--ct"])
        .arg(&ct)
        .args(["--ct-position", "CT1", "--plot"])
        .arg(&plot)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(lines[0], "label,x1_mm,x2_mm,x3_mm,z_mm,A11,A22");
    assert_eq!(lines.len(), 5, "{stdout}");
    assert!(lines[1].starts_with("slab,25,0,"));
    assert!(plot.exists());

    let o = foamfit_cmd()
        .arg("profile")
        .arg(data("slab"))
        .args(["--along-flow", "core"])
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--along-flow"));
}

#[test]
fn scene_metadata_generic_and_plate() {
    use foamfit::results::compare::read_scene;
    let dir = tempfile::tempdir().unwrap();
    assert_eq!(read_scene(dir.path()).unwrap(), CaseScene::default());
    // the plate scene of `foamfit prepare plate` (a whole openfoam::plate::Scene): [sampling]
    // ct1/ct2, sprue side x3 = 0 (max)
    let mut plate = foamfit::openfoam::scene::plate::Scene::default();
    plate.sampling.ct1 = [140.0, 0.0];
    plate.sampling.ct2 = [210.0, 5.0];
    let plate_toml = dir.path().join("scene.toml");
    std::fs::write(&plate_toml, toml::to_string_pretty(&plate).unwrap()).unwrap();
    let s = read_scene(dir.path()).unwrap();
    assert_eq!(s.ct1_mm, Some([140.0, 0.0]));
    assert_eq!(s.ct2_mm, Some([210.0, 5.0]));
    assert_eq!(s.sprue_side, Some(SprueSide::Max));
    assert_eq!(s.sprue_surface_x3_mm, Some(0.0));
    // a plate scene is validated as one: a CT outside the plate, or a missing table, is an
    // error naming the file and the entry
    plate.sampling.ct2 = [300.0, 0.0];
    std::fs::write(&plate_toml, toml::to_string_pretty(&plate).unwrap()).unwrap();
    let e = read_scene(dir.path()).unwrap_err().to_string();
    assert!(
        e.contains("scene.toml") && e.contains("sampling.ct2"),
        "{e}"
    );
    std::fs::write(&plate_toml, "format = 1\n[sampling]\nct1 = [140.0, 0.0]\n").unwrap();
    let e = read_scene(dir.path()).unwrap_err().to_string();
    assert!(
        e.contains("scene.toml") && e.contains("missing field"),
        "{e}"
    );
    // without scene metadata CT1/CT2 are the shipped plate scene's
    assert_eq!(
        foamfit::results::compare::default_ct(),
        [
            foamfit::openfoam::scene::plate::Scene::default()
                .sampling
                .ct1,
            foamfit::openfoam::scene::plate::Scene::default()
                .sampling
                .ct2
        ]
    );
    plate.sampling.ct2 = [210.0, 5.0];
    std::fs::write(&plate_toml, toml::to_string_pretty(&plate).unwrap()).unwrap();
    // constant/foamfitScene.toml takes precedence
    std::fs::create_dir(dir.path().join("constant")).unwrap();
    let f = dir.path().join("constant/foamfitScene.toml");
    std::fs::write(&f, "[ct]\nct1_mm = [1, 2]\nsprue_side = \"min\"\n").unwrap();
    let s = read_scene(dir.path()).unwrap();
    assert_eq!(s.ct1_mm, Some([1.0, 2.0]));
    assert_eq!(s.ct2_mm, None);
    assert_eq!(s.sprue_side, Some(SprueSide::Min));
    std::fs::write(&f, "sprue_side = \"top\"\n").unwrap();
    let e = read_scene(dir.path()).unwrap_err().to_string();
    assert!(e.contains("foamfitScene.toml") && e.contains("top"), "{e}");
    std::fs::write(&f, "ct2_mm = [1]\n").unwrap();
    assert!(read_scene(dir.path()).is_err());
}

/// A multi-block mesh (the plate's): a cell of another block whose x2 lies 0.008 mm from
/// the nearest column's must not set the column's cell size (it did, and every plate CT
/// position was "not on the mesh").
#[test]
fn column_cell_size_comes_from_its_own_row() {
    let mut centres = Vec::new();
    // 4 x 4 columns of 8 x 6 mm cells, 3 layers, centres at x1 = 4, 12, .., x2 = -9, -3, 3, 9.
    for k in 0..3 {
        for j in 0..4 {
            for i in 0..4 {
                centres.push([
                    4.0 + 8.0 * i as f64,
                    -9.0 + 6.0 * j as f64,
                    -0.2 - 0.4 * k as f64,
                ]);
            }
        }
    }
    // An unrelated cell far above (a sprue block) with x2 = -2.992.
    centres.push([30.0, -2.992, 40.0]);
    let a = vec![[1.0 / 3.0, 0.0, 0.0, 1.0 / 3.0, 0.0, 1.0 / 3.0]; centres.len()];
    let col = extract_column(&centres, &a, [13.0, 0.0], MIN).unwrap();
    assert_eq!(col.centre_mm, [12.0, -3.0]);
    assert_eq!(col.cell_size_mm, [8.0, 6.0]);
    assert_eq!(col.cells.len(), 3);
}

/// `--reference-case`: a run against a (finer) run; the slab at t = 0.5 against itself at
/// t = 1 by hand from the OpenFOAM files, and the decomposed copy (time 1 only) against
/// the serial: 0.
#[test]
fn cli_compare_against_a_reference_case() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("conv.csv");
    let prof = dir.path().join("conv-profiles.csv");
    let o = foamfit_cmd()
        .arg("compare")
        .arg("--reference-case")
        .arg(data("slab"))
        .args([
            "--reference-time",
            "1",
            "--time",
            "0.5",
            "--position",
            "CT1",
        ])
        .arg("--case")
        .arg(data("slab"))
        .arg("--out")
        .arg(&out)
        .arg("--profiles-out")
        .arg(&prof)
        .arg("--plot")
        .arg(dir.path().join("conv.svg"))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    let a_half = rows_by_hand(&data("slab").join("0.5/A"), 198);
    let a_one = rows_by_hand(&data("slab").join("1/A"), 198);
    let want = |c: usize| {
        (0..11)
            .map(|k| (a_half[cell(2, 1, k)][c] - a_one[cell(2, 1, k)][c]).powi(2))
            .sum::<f64>()
            / 11.0
    };
    let (w11, w22) = (want(0), want(3));
    assert!(w11 > 1e-4, "t = 0.5 and t = 1 must differ: {w11}");
    let csv = std::fs::read_to_string(&out).unwrap();
    let rows: Vec<Vec<&str>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(rows.len(), 1, "{csv}");
    for r in &rows {
        let n = r.len();
        let (m11, m22): (f64, f64) = (r[n - 3].parse().unwrap(), r[n - 2].parse().unwrap());
        assert!((m11 - w11).abs() <= 1e-12 * w11, "{m11} vs {w11}");
        assert!(
            (m22 - w22).abs() <= 1e-12 * w22.max(1e-30),
            "{m22} vs {w22}"
        );
        assert_eq!(r[7], "cell-centres");
    }
    let p = std::fs::read_to_string(&prof).unwrap();
    assert!(p.starts_with("position,label,z_mm,A11_sim,A22_sim,A11_ref,A22_ref\n"));
    assert!(dir.path().join("conv-mse.svg").exists());

    // same time: the decomposed copy reproduces the serial reference exactly
    let o = foamfit_cmd()
        .arg("compare")
        .arg("--reference-case")
        .arg(data("slab"))
        .args(["--position", "CT1", "--case"])
        .arg(data("slab-decomposed"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    let last = stdout.lines().nth(1).unwrap();
    let mses: Vec<f64> = last
        .split_whitespace()
        .rev()
        .take(3)
        .map(|v| v.parse().unwrap())
        .collect();
    assert_eq!(mses, [0.0; 3], "{stdout}");

    // CT files and a reference case together: refused
    let o = foamfit_cmd()
        .arg("compare")
        .arg(dir.path().join("ct1.csv"))
        .arg("--reference-case")
        .arg(data("slab"))
        .arg("--case")
        .arg(data("slab"))
        .output()
        .unwrap();
    assert!(!o.status.success());
}
