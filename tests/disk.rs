//! The centre-gated disk through OpenFOAM for real: `foamfit prepare disk` -> `foamfit
//! run` -> `foamfit crosscheck` against the Rust ODE along the streamlines.
//!
//! A 40 x 10 disk (FT, C_I 0.01, upwind), about 1500 pseudo-time steps of 400 cells (two
//! seconds of scalarTransportFoam on one core). Needs Debian's OpenFOAM v1912 and the
//! plugin; with `CI=true` their absence fails the test, locally it is skipped.

mod common;

use common::{
    foamfit, foamfit_with_plugin, ok, openfoam_ready, plugin_library, repo, s, stand_in_plugin,
};
use foamfit::openfoam::check::disk::{check_disk, CellCheck, Layer};
use foamfit::openfoam::scene::disk::{face_fluxes, DiskSpec};
use foamfit::openfoam::{read_cell_centres, read_label_list};

/// Largest |A_OF - A_ref| of the 40 x 10 upwind disk, from the convergence study
/// (docs/disk.md: 8.17e-2 measured, at the first radial cells next to the gate) plus 10 %.
const TOL_40X10_UPWIND: f64 = 0.09;
/// The same run beyond r = 2 r_inner, away from the gate (measured 3.50e-2, the first
/// cells past 20 mm), plus 10 %.
const TOL_BEYOND_2RI: f64 = 0.0385;

#[test]
fn disk_40x10_against_the_streamline_reference() {
    if !openfoam_ready(
        "OpenFOAM disk",
        "disk_40x10_against_the_streamline_reference",
    ) {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let case = tmp.path().join("disk");
    let params = repo().join("of-cases/params/ft-ci0.01.toml");
    ok(foamfit(&[
        "prepare",
        "disk",
        "--params",
        s(&params),
        "--cells-radial",
        "40",
        "--cells-gap",
        "10",
        "--out",
        s(&case),
    ]));
    ok(foamfit(&["run", s(&case)]));

    // The steady state stopped the run (runTimeControl), well before the 20000 steps.
    let log = std::fs::read_to_string(case.join("log.scalarTransportFoam")).unwrap();
    let steps = log.lines().filter(|l| l.starts_with("Time = ")).count();
    assert!(steps > 100 && steps < 20_000, "{steps} steps");
    assert!(
        log.contains("satisfied using threshold value"),
        "no steady stop"
    );

    // The mesh is what the writer assumed: cell centres, and the face order of 0/phi.
    let spec = DiskSpec::bay_tucker(40, 10, plugin_library());
    let c = read_cell_centres(&case.join("0/C")).unwrap();
    for k in 0..10 {
        for i in 0..40 {
            let p = c[spec.cell_index(i, k)];
            assert!((p[0] - spec.centre_radius(i)).abs() < 1e-12, "{p:?}");
            assert!(p[1].abs() < 1e-15 && (p[2] - spec.centre_height(k)).abs() < 1e-15);
        }
    }
    let owner = read_label_list(&case.join("constant/polyMesh/owner")).unwrap();
    let neighbour = read_label_list(&case.join("constant/polyMesh/neighbour")).unwrap();
    let (internal, inlet, outlet) = face_fluxes(&spec);
    assert_eq!(neighbour.len(), internal.len());
    let mut div = vec![0.0f64; 400];
    let mut f = 0;
    for k in 0..10 {
        for i in 0..40 {
            let cell = spec.cell_index(i, k) as i64;
            if i + 1 < 40 {
                assert_eq!((owner[f], neighbour[f]), (cell, cell + 1), "face {f}");
                f += 1;
            }
            if k + 1 < 10 {
                assert_eq!((owner[f], neighbour[f]), (cell, cell + 40), "face {f}");
                f += 1;
            }
        }
    }
    for (f, q) in internal.iter().enumerate() {
        div[owner[f] as usize] += q;
        div[neighbour[f] as usize] -= q;
    }
    let nf = internal.len();
    for k in 0..10 {
        assert_eq!(
            owner[nf + k],
            spec.cell_index(0, k) as i64,
            "inlet face {k}"
        );
        assert_eq!(
            owner[nf + 10 + k],
            spec.cell_index(39, k) as i64,
            "outlet face {k}"
        );
        div[spec.cell_index(0, k)] += inlet[k];
        div[spec.cell_index(39, k)] += outlet[k];
    }
    let walls = nf + 20 + 2 * 400;
    for i in 0..40 {
        assert_eq!(
            owner[walls + i],
            spec.cell_index(i, 0) as i64,
            "bottom face {i}"
        );
        assert_eq!(
            owner[walls + 40 + i],
            spec.cell_index(i, 9) as i64,
            "top face {i}"
        );
    }
    let dmax = div.iter().fold(0.0f64, |m, d| m.max(d.abs()));
    assert!(dmax < 1e-20, "net flux of a cell {dmax:e} m3/s");

    // Against the streamline reference.
    let chk = check_disk(&case, None).unwrap();
    assert_eq!(chk.cells.len(), 400);
    let err = chk.max_error();
    assert!(err < TOL_40X10_UPWIND, "max |dA| {err}");
    let far = chk
        .cells
        .iter()
        .filter(|c| c.r >= 2.0 * 0.01)
        .map(CellCheck::error)
        .fold(0.0, f64::max);
    assert!(far < TOL_BEYOND_2RI, "beyond 2 r_inner: {far}");
    // grad(U) was written and read: the discrete-L reference exists, and near the walls
    // the error it explains is part of, and smaller than, the whole.
    assert!(chk.has_discrete());
    let g = chk.max_of(Some(Layer::NearWall), CellCheck::gradient_error);
    assert!(g > 0.0 && g < err, "gradient part {g}");
    // The shell-core structure (Bay & Tucker): near the walls the fibers lie radially by
    // r = 120 mm; the layers next to the midplane (x3/b = 0.1) are far less radial and
    // much more along the hoop (measured A11 0.49, A22 0.45 against 0.76, 0.16).
    let outer: Vec<&CellCheck> = chk.cells.iter().filter(|c| c.r > 0.115).collect();
    let wall = outer.iter().find(|c| c.zeta(1.5e-3) > 0.85).unwrap();
    let mid = outer.iter().find(|c| c.zeta(1.5e-3).abs() < 0.15).unwrap();
    assert!(wall.openfoam.0[0] > 0.7, "{:?}", wall.openfoam);
    assert!(
        mid.openfoam.0[0] < wall.openfoam.0[0] - 0.2
            && mid.openfoam.0[3] > 2.0 * wall.openfoam.0[3],
        "{:?} vs {:?}",
        mid.openfoam,
        wall.openfoam
    );

    // The CLI: plot and CSV; a tolerance below the error fails with a message.
    let plot = tmp.path().join("disk.png");
    let e = ok(foamfit(&[
        "crosscheck",
        s(&case),
        "--plot",
        s(&plot),
        "--tol",
        "0.09",
    ]));
    assert!(e.contains("near-wall"), "{e}");
    assert!(std::fs::read(&plot).unwrap().starts_with(b"\x89PNG"));
    assert!(tmp.path().join("disk.csv").is_file());
    let o = foamfit(&["crosscheck", s(&case), "--tolerance", "1e-3"]);
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("exceeds --tol"), "{e}");
}

#[test]
fn prepare_disk_bad_input() {
    let tmp = tempfile::tempdir().unwrap();
    let params = repo().join("of-cases/params/ft-ci0.01.toml");
    let out = tmp.path().join("d");
    // A stand-in plugin library: these cases are refused before anything runs.
    let plugin = tmp.path().join("plugin");
    stand_in_plugin(&plugin);
    for (flags, msg) in [
        (vec!["--r-inner", "0.2"], "r-inner < r-outer"),
        (vec!["--cells-gap", "0"], "cells must be"),
        (vec!["--a-inlet", "1,0,0,1,0,0"], "inlet orientation"),
        (vec!["--div-scheme", "bounded Gauss upwind"], "bounded"),
    ] {
        let mut a = vec!["prepare", "disk", "--params", s(&params), "--out", s(&out)];
        a.extend(flags);
        let o = foamfit_with_plugin(&plugin, &a);
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && e.contains(msg), "{e}");
        assert!(!out.exists());
    }
}
