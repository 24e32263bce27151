//! VTK in and out (src/vtk.rs): foamToVTK output of the committed OpenFOAM slab read by
//! `compare` gives the native result to float32 roundoff; cell centres are OpenFOAM's on a
//! skewed mesh where the vertex mean is not; `export` writes what reads back; bad input
//! gives one clear error.
//!
//! The fixtures under tests/data/vtk/ were written by OpenFOAM v1912's foamToVTK
//! (tests/data/vtk/make-vtk.sh); the OpenFOAM tests below also run foamToVTK afresh.

mod common;

use common::{copy_dir, foamfit, ok, openfoam, openfoam_tool_ready, s};
use foamfit::openfoam::{read_cell_centres, read_symm_tensor_field};
use foamfit::results::compare::{
    compare_column, extract_column, read_case, read_vtk_case, synthetic_ct, write_ct_csv, MeshUnit,
    SprueSide, Surface, TimeSel,
};
use foamfit::results::vtk::{cell_centres, read_grid, read_vtk, vertex_mean, SymOrder, VtkError};
use std::path::{Path, PathBuf};

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn data(p: &str) -> PathBuf {
    repo().join("tests/data").join(p)
}

const FIXTURES: [&str; 4] = [
    "vtk/slab-xml-binary.vtu",
    "vtk/slab-xml-ascii.vtu",
    "vtk/slab-legacy-binary.vtk",
    "vtk/slab-legacy-ascii.vtk",
];

/// float32's unit roundoff: what foamToVTK's single-precision values may differ by.
const F32_EPS: f64 = 5.97e-8;
/// foamToVTK's ASCII files print 6 significant digits: half a unit of the 6th digit of a
/// value below 1.
const ASCII6: f64 = 5e-7;

/// What A of a foamToVTK file may differ by: binary float32 or 6-digit ASCII.
fn a_tol(name: &str) -> f64 {
    if name.contains("ascii") || name.ends_with("xa") || name.ends_with("la") {
        ASCII6
    } else {
        F32_EPS
    }
}

/// The MSE sum moves by at most `2 sum_c sqrt(MSE_c) dA <= 3 sqrt(MSE_sum) dA` (+ dA^2)
/// when every A moves by at most dA.
fn mse_tol(mse_sum: f64, da: f64) -> f64 {
    3.0 * mse_sum.sqrt() * da + 2.0 * da * da
}

fn max_diff<const N: usize>(a: &[[f64; N]], b: &[[f64; N]]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .flat_map(|(x, y)| x.iter().zip(y).map(|(p, q)| (p - q).abs()))
        .fold(0.0, f64::max)
}

/// Positions (mm) of columns of the slab (x1 cells of 50 mm, x2 cells of 10 mm).
const POSITIONS: [[f64; 2]; 3] = [[125.0, 0.0], [25.0, -10.0], [275.0, 10.0]];

/// The committed foamToVTK files hold the native A and centres to float32 roundoff, and
/// the column, sampling and MSE of `compare` agree to that roundoff.
#[test]
fn foamtovtk_fixtures_give_the_native_comparison() {
    let native = read_case(
        &data("compare/slab"),
        "A",
        TimeSel::Latest,
        MeshUnit::M,
        false,
    )
    .unwrap();
    for rel in FIXTURES {
        let v = read_vtk_case(&data(rel), "A", TimeSel::Latest, MeshUnit::M, SymOrder::Vtk)
            .unwrap_or_else(|e| panic!("{rel}: {e}"));
        assert_eq!(v.time, "1", "{rel}: foamToVTK's time");
        let da = max_diff(&v.a, &native.a);
        let dc = max_diff(&v.centres_mm, &native.centres_mm);
        eprintln!("{rel}: max |A_vtk - A_native| = {da:.2e}, max |C_vtk - C_native| = {dc:.2e} mm");
        assert!(da <= a_tol(rel), "{rel}: A differs by {da}");
        // points of |x| <= 300 mm in float32, the centroid of them: a few float32 ulps
        assert!(
            dc <= 4.0 * 300.0 * F32_EPS,
            "{rel}: centres differ by {dc} mm"
        );
        for at in POSITIONS {
            let surface = Surface {
                side: SprueSide::Min,
                x3_mm: None,
            };
            let cn = extract_column(&native.centres_mm, &native.a, at, surface).unwrap();
            let cv = extract_column(&v.centres_mm, &v.a, at, surface).unwrap();
            assert_eq!(cn.cells, cv.cells, "{rel} at {at:?}: the same cells");
            let ct = synthetic_ct(&cn, 7, 0.02, 3);
            let (mn, mv) = (compare_column(cn, &ct), compare_column(cv, &ct));
            assert_eq!(mn.sampling, mv.sampling);
            let d = (mn.mse_sum() - mv.mse_sum()).abs();
            assert!(
                d <= mse_tol(mn.mse_sum(), a_tol(rel)),
                "{rel} at {at:?}: MSE {} vs {}",
                mn.mse_sum(),
                mv.mse_sum()
            );
        }
    }
}

/// Read in OpenFOAM's component order, foamToVTK's A is no orientation tensor: the error
/// says so and names the flag.
#[test]
fn wrong_component_order_is_caught() {
    let e = read_vtk(&data(FIXTURES[0]), "A", TimeSel::Latest, SymOrder::OpenFoam)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("slab-xml-binary.vtu") && e.contains("--vtk-order"),
        "{e}"
    );
}

// ---------------------------------------------------------------------------------------
// OpenFOAM: foamToVTK afresh, a skewed mesh
// ---------------------------------------------------------------------------------------

/// foamToVTK run now on the slab, every format, all times: `foamfit compare` on the
/// output directories (time chosen as for a case) prints the native MSE to roundoff.
#[test]
fn cli_compare_on_foamtovtk_directories_matches_native() {
    if !openfoam_tool_ready(
        "VTK",
        "cli_compare_on_foamtovtk_directories_matches_native",
        "foamToVTK",
    ) {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let case = dir.path().join("slab");
    copy_dir(&data("compare/slab"), &case);
    let variants: [(&str, &[&str]); 4] = [
        ("xb", &[]),
        ("xa", &["-ascii"]),
        ("lb", &["-legacy"]),
        ("la", &["-legacy", "-ascii"]),
    ];
    for (name, extra) in variants {
        let mut args = vec!["foamToVTK", "-fields", "(A)", "-no-boundary", "-name", name];
        args.extend_from_slice(extra);
        openfoam(&case, &args);
    }
    let native = read_case(&case, "A", TimeSel::Latest, MeshUnit::M, false).unwrap();
    let col = extract_column(
        &native.centres_mm,
        &native.a,
        POSITIONS[0],
        Surface {
            side: SprueSide::Min,
            x3_mm: None,
        },
    )
    .unwrap();
    let ct = dir.path().join("ct.csv");
    write_ct_csv(&ct, &synthetic_ct(&col, 3, 0.02, 3), "test").unwrap();
    for time in ["latest", "0.5"] {
        let mse = dir.path().join(format!("mse-{time}.csv"));
        let mut args = vec![
            "compare".to_string(),
            s(&ct).to_string(),
            "--position".into(),
            "125,0".into(),
            "--time".into(),
            time.into(),
            "--out".into(),
            s(&mse).into(),
            "--case".into(),
            s(&case).into(),
        ];
        for (name, _) in variants {
            args.push("--case".into());
            args.push(s(&case.join(name)).into());
        }
        let vtp = dir.path().join(format!("cols-{time}.vtp"));
        args.push("--vtk-out".into());
        args.push(s(&vtp).into());
        let argv: Vec<&str> = args.iter().map(String::as_str).collect();
        let err = ok(foamfit(&argv));
        check_vtk_out(&vtp, &ct, 5);
        assert!(!err.contains("warning"), "{err}");
        let text = std::fs::read_to_string(&mse).unwrap();
        // the first field is quoted ("x1=125,x2=0"), the others hold no comma
        let rows: Vec<Vec<String>> = text
            .lines()
            .skip(1)
            .map(|l| {
                let rest = l.strip_prefix('"').expect("a quoted position");
                let (first, rest) = rest.split_once("\",").expect("closing quote");
                std::iter::once(first.to_string())
                    .chain(rest.split(',').map(String::from))
                    .collect()
            })
            .collect();
        assert_eq!(rows.len(), 5, "{text}");
        let sum = |r: &Vec<String>| r[12].parse::<f64>().unwrap();
        let want_time = if time == "latest" { "1" } else { "0.5" };
        for r in &rows {
            assert_eq!(r[5], want_time, "{text}");
        }
        let native_mse = sum(&rows[0]);
        assert!(native_mse > 1e-6, "a non-trivial MSE: {native_mse}");
        for r in &rows[1..] {
            let d = (sum(r) - native_mse).abs();
            eprintln!(
                "time {time}: {}: MSE_sum {} (native {native_mse}, diff {d:.1e})",
                r[4],
                sum(r)
            );
            assert!(d <= mse_tol(native_mse, a_tol(&r[4])), "{text}");
        }
    }
}

/// `--vtk-out`: the CT points (series 0) and each case's column (series 1..) read back.
fn check_vtk_out(vtp: &Path, ct: &Path, n_cases: usize) {
    use vtkio::model::{Attribute, DataSet, Piece};
    let ct = foamfit::results::compare::read_ct_csv(ct).unwrap();
    let vtk = vtkio::Vtk::import(vtp).unwrap();
    let DataSet::PolyData { pieces, .. } = vtk.data else {
        panic!("not poly data")
    };
    let Piece::Inline(p) = &pieces[0] else {
        panic!("not inline")
    };
    let get = |name: &str| -> Vec<f64> {
        p.data
            .point
            .iter()
            .find_map(|at| match at {
                Attribute::DataArray(d) if d.name == name => d.data.cast_into::<f64>(),
                _ => None,
            })
            .unwrap_or_else(|| panic!("no {name}"))
    };
    let (series, a11, a) = (get("series"), get("A11"), get("A"));
    let pts = p.points.cast_into::<f64>().unwrap();
    assert_eq!(series.len(), ct.len() + 11 * n_cases);
    assert_eq!(pts.len(), 3 * series.len());
    let ct_a11: Vec<f64> = (0..series.len())
        .filter(|&i| series[i] == 0.0)
        .map(|i| a11[i])
        .collect();
    assert_eq!(ct_a11, ct.a11);
    for i in 0..series.len() {
        if series[i] > 0.0 {
            assert_eq!(a[9 * i], a11[i]);
            // the column at x1 = 125 mm, in metres
            assert!((pts[3 * i] - 0.125).abs() < 1e-6, "{}", pts[3 * i]);
        }
    }
}

/// A skewed blockMesh (no face is a parallelogram): the centres computed from
/// foamToVTK's cells are OpenFOAM's C to float32 roundoff, the vertex means are not.
#[test]
fn centres_on_a_skewed_mesh_are_openfoams() {
    if !openfoam_tool_ready("VTK", "centres_on_a_skewed_mesh_are_openfoams", "foamToVTK") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let case = dir.path().join("skew");
    std::fs::create_dir_all(case.join("system")).unwrap();
    std::fs::create_dir_all(case.join("constant")).unwrap();
    let header = |class: &str, object: &str| {
        format!(
            "FoamFile\n{{\n    version 2.0;\n    format ascii;\n    class {class};\n    object {object};\n}}\n"
        )
    };
    std::fs::write(
        case.join("system/controlDict"),
        header("dictionary", "controlDict")
            + "application blockMesh;\nstartFrom startTime;\nstartTime 0;\nstopAt endTime;\n\
               endTime 1;\ndeltaT 1;\nwriteControl timeStep;\nwriteInterval 1;\n\
               writeFormat ascii;\nwritePrecision 16;\ntimeFormat general;\n",
    )
    .unwrap();
    // a twisted, tapered block (mm-sized, in m) with grading: non-parallelepiped hexahedra
    std::fs::write(
        case.join("system/blockMeshDict"),
        header("dictionary", "blockMeshDict")
            + "convertToMeters 0.001;\nvertices\n(\n (0 0 0) (10 1 0) (12 9 1) (-1 7 0)\n \
               (1 -1 3) (9 0 4) (10 8 5) (0 6 3.5)\n);\n\
               blocks ( hex (0 1 2 3 4 5 6 7) (4 3 3) simpleGrading (2 0.5 3) );\n\
               boundary ( walls { type wall; faces ((0 3 2 1) (4 5 6 7) (0 1 5 4) (1 2 6 5) (2 3 7 6) (3 0 4 7)); } );\n",
    )
    .unwrap();
    std::fs::write(
        case.join("system/fvSchemes"),
        header("dictionary", "fvSchemes")
            + "ddtSchemes { default Euler; }\ngradSchemes { default Gauss linear; }\n\
               divSchemes { default none; }\nlaplacianSchemes { default Gauss linear corrected; }\n\
               interpolationSchemes { default linear; }\nsnGradSchemes { default corrected; }\n",
    )
    .unwrap();
    std::fs::write(
        case.join("system/fvSolution"),
        header("dictionary", "fvSolution"),
    )
    .unwrap();
    std::fs::create_dir_all(case.join("0")).unwrap();
    openfoam(&case, &["blockMesh"]);
    openfoam(
        &case,
        &["postProcess", "-func", "writeCellCentres", "-time", "0"],
    );
    openfoam(
        &case,
        &["foamToVTK", "-time", "0", "-no-boundary", "-name", "VTK"],
    );
    let c = read_cell_centres(&case.join("0/C")).unwrap();
    let vtu = case.join("VTK/skew_0/internal.vtu");
    let grid = read_grid(&vtu).unwrap();
    let (centroids, vm) = cell_centres(&grid).unwrap();
    assert_eq!((centroids.len(), vm), (36, 0));
    let means: Vec<[f64; 3]> = grid
        .cells
        .iter()
        .map(|cell| vertex_mean(&grid.points, cell))
        .collect();
    let to_mm =
        |v: &[[f64; 3]]| -> Vec<[f64; 3]> { v.iter().map(|p| p.map(|x| x * 1e3)).collect() };
    let (c, centroids, means) = (to_mm(&c), to_mm(&centroids), to_mm(&means));
    let d_centroid = max_diff(&centroids, &c);
    let d_mean = max_diff(&means, &c);
    eprintln!(
        "skewed mesh (36 cells of a 12 x 10 x 5 mm block): max |centroid - C| = {d_centroid:.2e} mm, \
         max |vertex mean - C| = {d_mean:.2e} mm"
    );
    // float32 points of |x| <= 12 mm
    assert!(d_centroid <= 4.0 * 12.0 * F32_EPS, "{d_centroid}");
    assert!(d_mean > 1000.0 * d_centroid && d_mean > 1e-3, "{d_mean}");
}

// ---------------------------------------------------------------------------------------
// Export
// ---------------------------------------------------------------------------------------

/// `foamfit export` of the slab: the file reads back (vtkio itself) with A equal to the
/// OpenFOAM field, eigenvalues summing to tr A, unit principal directions that are
/// eigenvectors, and cells whose centres are OpenFOAM's C; refuses to overwrite without
/// --force; 6 components read back through foamfit's reader.
#[test]
fn export_reads_back() {
    use vtkio::model::{Attribute, DataSet, Piece};
    let dir = tempfile::tempdir().unwrap();
    let slab = data("compare/slab");
    let out = dir.path().join("slab.vtu");
    let err = ok(foamfit(&["export", s(&slab), "--vtk", s(&out)]));
    assert!(
        err.contains("198 cells") && err.contains("hexahedron"),
        "{err}"
    );
    let a = read_symm_tensor_field(&slab.join("1/A")).unwrap();
    let c = read_cell_centres(&slab.join("1/C")).unwrap();
    let vtk = vtkio::Vtk::import(&out).unwrap();
    let DataSet::UnstructuredGrid { pieces, .. } = vtk.data else {
        panic!("not an unstructured grid")
    };
    let Piece::Inline(p) = &pieces[0] else {
        panic!("not inline")
    };
    let get = |name: &str| -> (usize, Vec<f64>) {
        p.data
            .cell
            .iter()
            .find_map(|at| match at {
                Attribute::DataArray(d) if d.name == name => Some((
                    d.elem.num_comp() as usize,
                    d.data.cast_into::<f64>().unwrap(),
                )),
                _ => None,
            })
            .unwrap_or_else(|| panic!("no {name}"))
    };
    let (n9, t9) = get("A");
    let (_, lam) = get("A_eigenvalues");
    let (_, e1) = get("A_principal");
    assert_eq!(n9, 9);
    let mut worst = [0.0f64; 4];
    for (i, ai) in a.iter().enumerate() {
        let t = &t9[9 * i..9 * i + 9];
        let full = [
            ai[0], ai[1], ai[2], ai[1], ai[3], ai[4], ai[2], ai[4], ai[5],
        ];
        for k in 0..9 {
            assert_eq!(t[k], full[k], "cell {i} component {k}");
        }
        let l = &lam[3 * i..3 * i + 3];
        let e = &e1[3 * i..3 * i + 3];
        assert!(l[0] >= l[1] && l[1] >= l[2]);
        worst[0] = worst[0].max((l[0] + l[1] + l[2] - (ai[0] + ai[3] + ai[5])).abs());
        worst[1] = worst[1].max(((e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt() - 1.0).abs());
        for r in 0..3 {
            let ae = t[3 * r] * e[0] + t[3 * r + 1] * e[1] + t[3 * r + 2] * e[2];
            worst[2] = worst[2].max((ae - l[0] * e[r]).abs());
        }
    }
    eprintln!(
        "export: |sum eigenvalues - tr A| <= {:.1e}, ||e1| - 1| <= {:.1e}, |A e1 - l1 e1| <= {:.1e}",
        worst[0], worst[1], worst[2]
    );
    assert!(
        worst[0] < 1e-14 && worst[1] < 1e-14 && worst[2] < 1e-14,
        "{worst:?}"
    );
    // the cells: their centres are OpenFOAM's (double-precision points)
    let g = read_grid(&out).unwrap();
    let (centres, _) = cell_centres(&g).unwrap();
    let dc = max_diff(&centres, &c);
    eprintln!("export: max |centre of the exported cell - C| = {dc:.1e} m");
    assert!(dc < 1e-12, "{dc}");
    // no overwrite without --force, the file untouched
    let before = std::fs::read(&out).unwrap();
    let o = foamfit(&["export", s(&slab), "--vtk", s(&out), "--components", "6"]);
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("exists") && e.contains("--force"), "{e}");
    assert_eq!(std::fs::read(&out).unwrap(), before);
    // --force, 6 components (VTK order), and legacy .vtk: foamfit's reader gets A back
    ok(foamfit(&[
        "export",
        s(&slab),
        "--vtk",
        s(&out),
        "--components",
        "6",
        "--force",
    ]));
    let legacy = dir.path().join("slab.vtk");
    ok(foamfit(&[
        "export",
        s(&slab),
        "--vtk",
        s(&legacy),
        "--time",
        "0.5",
    ]));
    let a_half = read_symm_tensor_field(&slab.join("0.5/A")).unwrap();
    for (f, want) in [(&out, &a), (&legacy, &a_half)] {
        let v = read_vtk(f, "A", TimeSel::Latest, SymOrder::Vtk).unwrap();
        assert_eq!(&v.a, want, "{}", f.display());
        assert!(max_diff(&v.centres, &c) < 1e-12);
    }
}

// ---------------------------------------------------------------------------------------
// Bad input
// ---------------------------------------------------------------------------------------

/// A legacy ASCII file of one unit hexahedron with the cell data `body`.
fn one_hex(cell_type: u32, body: &str) -> String {
    format!(
        "# vtk DataFile Version 3.0\nt\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 8 float\n\
         0 0 0 1 0 0 1 1 0 0 1 0 0 0 1 1 0 1 1 1 1 0 1 1\nCELLS 1 9\n8 0 1 2 3 4 5 6 7\n\
         CELL_TYPES 1\n{cell_type}\nCELL_DATA 1\n{body}"
    )
}

fn vtk_err(text: &str, field: &str) -> String {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("bad.vtk");
    std::fs::write(&p, text).unwrap();
    let e: VtkError = read_vtk(&p, field, TimeSel::Latest, SymOrder::Vtk).unwrap_err();
    let e = e.to_string();
    assert!(e.contains("bad.vtk"), "names the file: {e}");
    e
}

#[test]
fn bad_vtk_inputs_give_clear_errors() {
    let good = "FIELD f 1\nA 6 1 double\n0.5 0.3 0.2 0 0 0\n";
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("good.vtk");
    std::fs::write(&p, one_hex(12, good)).unwrap();
    let v = read_vtk(&p, "A", TimeSel::Latest, SymOrder::Vtk).unwrap();
    assert_eq!(v.a, vec![[0.5, 0.0, 0.0, 0.3, 0.0, 0.2]]);
    assert_eq!(v.centres, vec![[0.5, 0.5, 0.5]]);
    // unsupported cell type (a 2D quad with 8 points is still a quad)
    let e = vtk_err(&one_hex(9, good), "A");
    assert!(
        e.contains("cell 0") && e.contains("quad") && e.contains("not supported"),
        "{e}"
    );
    // missing field, with the list of what is there
    let e = vtk_err(&one_hex(12, good), "B");
    assert!(
        e.contains("no cell data 'B'") && e.contains("A (6 components)"),
        "{e}"
    );
    // wrong component count
    let e = vtk_err(&one_hex(12, "FIELD f 1\nA 3 1 double\n1 0 0\n"), "A");
    assert!(
        e.contains("3 components") && e.contains("expected 6"),
        "{e}"
    );
    // NaN: a binary legacy file (vtkio's ASCII parser refuses 'nan' itself)
    let mut b =
        b"# vtk DataFile Version 3.0\nt\nBINARY\nDATASET UNSTRUCTURED_GRID\nPOINTS 8 double\n"
            .to_vec();
    for k in 0..8u32 {
        for x in [k & 1, (k >> 1) & 1, k >> 2] {
            b.extend((x as f64).to_be_bytes());
        }
    }
    b.extend(b"\nCELLS 1 9\n");
    for v in [8i32, 0, 1, 3, 2, 4, 5, 7, 6] {
        b.extend(v.to_be_bytes());
    }
    b.extend(b"\nCELL_TYPES 1\n");
    b.extend(12i32.to_be_bytes());
    b.extend(b"\nCELL_DATA 1\nFIELD f 1\nA 6 1 double\n");
    for x in [0.5, f64::NAN, 0.2, 0.0, 0.0, 0.0] {
        b.extend(x.to_be_bytes());
    }
    b.push(b'\n');
    let bin = dir.path().join("nan.vtk");
    std::fs::write(&bin, &b).unwrap();
    let e = read_vtk(&bin, "A", TimeSel::Latest, SymOrder::Vtk)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("nan.vtk") && e.contains("cell 0") && e.contains("not finite"),
        "{e}"
    );
    // the same file with a finite A is read (binary legacy, a voxel-ordered hexahedron)
    let n = b.len();
    b[n - 41..n - 33].copy_from_slice(&0.3f64.to_be_bytes());
    std::fs::write(&bin, &b).unwrap();
    let v = read_vtk(&bin, "A", TimeSel::Latest, SymOrder::Vtk).unwrap();
    assert_eq!(v.a, vec![[0.5, 0.0, 0.0, 0.3, 0.0, 0.2]]);
    assert_eq!(v.centres, vec![[0.5, 0.5, 0.5]]);
    // a 9-component tensor: symmetric is taken, asymmetric refused
    let sym = "TENSORS A double\n0.5 0.1 0 0.1 0.3 0 0 0 0.2\n";
    std::fs::write(&p, one_hex(12, sym)).unwrap();
    let v = read_vtk(&p, "A", TimeSel::Latest, SymOrder::Vtk).unwrap();
    assert_eq!(v.a, vec![[0.5, 0.1, 0.0, 0.3, 0.0, 0.2]]);
    let e = vtk_err(
        &one_hex(12, "TENSORS A double\n0.5 0.1 0 0.2 0.3 0 0 0 0.2\n"),
        "A",
    );
    assert!(e.contains("not symmetric") && e.contains("xy = 0.1"), "{e}");
    // not an orientation tensor (trace 2)
    let e = vtk_err(
        &one_hex(12, "FIELD f 1\nA 6 1 double\n1 0.5 0.5 0 0 0\n"),
        "A",
    );
    assert!(e.contains("trace"), "{e}");
    // sizes that do not match: two tuples for one cell
    let e = vtk_err(
        &one_hex(
            12,
            "FIELD f 1\nA 6 2 double\n0.5 0.3 0.2 0 0 0 0.5 0.3 0.2 0 0 0\n",
        ),
        "A",
    );
    assert!(e.contains("for 1 cells"), "{e}");
    // a point index beyond the points
    let e = vtk_err(
        &one_hex(12, good).replace("8 0 1 2 3 4 5 6 7", "8 0 1 2 3 4 5 6 99"),
        "A",
    );
    assert!(e.contains("point index 99"), "{e}");
    // point data only
    let pd = one_hex(12, "").replace(
        "CELL_DATA 1\n",
        "POINT_DATA 8\nFIELD f 1\nA 1 8 float\n1 1 1 1 1 1 1 1\n",
    );
    let e = vtk_err(&pd, "A");
    assert!(e.contains("point data only"), "{e}");
    // a huge count
    let e = vtk_err(
        &one_hex(12, good).replace("POINTS 8", "POINTS 99999999999"),
        "A",
    );
    assert!(e.contains("larger than the file"), "{e}");
    // truncated: every prefix fails cleanly
    let full = one_hex(12, good);
    for n in (0..full.len()).step_by(7) {
        let _ = std::fs::write(&p, &full[..n]);
        assert!(
            read_vtk(&p, "A", TimeSel::Latest, SymOrder::Vtk).is_err(),
            "prefix {n}"
        );
    }
}

/// The CLI: one line naming the file, non-zero exit; `--time` a VTK file does not hold.
#[test]
fn cli_bad_vtk_input_is_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("tri.vtk");
    std::fs::write(&bad, one_hex(5, "")).unwrap();
    let ct = data("../../data/ct/ct1-synthetic.csv");
    for (case, args, want) in [
        (bad.clone(), vec![], "tri.vtk"),
        (
            data(FIXTURES[0]),
            vec!["--time", "0.5"],
            "holds time 1, not --time 0.5",
        ),
        (data(FIXTURES[0]), vec!["--vtk-order", "xyz"], "--vtk-order"),
    ] {
        let mut argv = vec!["compare", s(&ct), "--position", "125,0", "--case", s(&case)];
        argv.extend(args);
        let o = foamfit(&argv);
        assert!(!o.status.success());
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(e.contains(want), "{e}");
        assert_eq!(e.trim().lines().count(), 1, "{e}");
    }
}

/// `profile` along the slab's surface from the VTK file equals the native profile.
#[test]
fn cli_profile_reads_vtk() {
    let run = |case: &Path| -> String {
        let o = foamfit(&["profile", s(case), "--along-flow", "surface", "--to", "300"]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8_lossy(&o.stdout).into_owned()
    };
    let native = run(&data("compare/slab"));
    let vtk = run(&data(FIXTURES[2]));
    let nums = |t: &str| -> Vec<Vec<f64>> {
        t.lines()
            .skip(1)
            .map(|l| l.split(',').skip(1).map(|x| x.parse().unwrap()).collect())
            .collect()
    };
    let (n, v) = (nums(&native), nums(&vtk));
    assert_eq!(n.len(), 6, "{native}");
    assert_eq!(n.len(), v.len());
    for (a, b) in n.iter().zip(&v) {
        for (x, y) in a.iter().zip(b) {
            assert!((x - y).abs() <= 300.0 * 4.0 * F32_EPS, "{native}\n{vtk}");
        }
    }
}
