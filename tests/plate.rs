//! The plate scene (paper Sect. 3.3.2): mesh, case and a short real OpenFOAM run.
//!
//! Tests that need OpenFOAM or the plugin skip (with a message) when they are missing,
//! except with `CI=true` (or `1`/`yes`), where a missing OpenFOAM or plugin is a failure.

mod common;

use common::{foamfit_cmd, openfoam, openfoam_ready, plugin_library};
use foamfit::openfoam::run::openfoam_command;
use foamfit::openfoam::scene::plate::{
    write_plate_case, Material, ModelPreset, Part, PlateCase, PlateMesh, Resolution, Scene,
    Symmetry,
};
use std::path::{Path, PathBuf};

/// The plugin library when the OpenFOAM test `test` can run: skipped with a message when
/// OpenFOAM or the plugin is missing, a failure in CI (the rule of `common::openfoam_ready`).
fn plugin_for(test: &str) -> Option<PathBuf> {
    openfoam_ready("OpenFOAM plate", test).then(plugin_library)
}

fn case(res: Resolution, fill_fraction: f64, plugin: Option<PathBuf>) -> PlateCase {
    let material = Material::default_material();
    let thermal = material
        .thermoset(Path::new("phenolic-gf20.toml"))
        .expect("the shipped material has the thermoset data");
    PlateCase {
        scene: Scene::default(),
        resolution: res,
        mesh: res.spec(),
        symmetry: Symmetry::Quarter,
        params: ModelPreset::FtBay.params(&material),
        material,
        params_source: "preset ft-bay".into(),
        speed_cm3_s: 50.0,
        fill_fraction,
        plugin,
        anisotropic: true,
        thermal: Some(thermal),
        passive: Vec::new(),
    }
}

#[test]
fn coarse_mesh_passes_checkmesh() {
    let dir = tempfile::tempdir().unwrap();
    let Some(lib) = plugin_for("coarse_mesh_passes_checkmesh") else {
        return;
    };
    let rec =
        write_plate_case(&case(Resolution::Coarse, 1.0, Some(lib)), dir.path(), false).unwrap();
    let bm = openfoam(dir.path(), &["blockMesh"]);
    assert!(!bm.contains("Warning"), "{bm}");
    let cm = openfoam(dir.path(), &["checkMesh"]);
    assert!(cm.contains("Mesh OK."), "{cm}");
    let cells: usize = cm
        .lines()
        .find_map(|l| l.trim().strip_prefix("cells:"))
        .and_then(|v| v.trim().parse().ok())
        .expect("checkMesh reports the cell count");
    assert_eq!(cells, rec.n_cells);
}

/// A graded thickness (`--thickness-grading 3`, 7 across): blockMesh's multi-grading puts
/// the cell centres where foamfit's mesh model says (the CT sample points and the initial
/// melt fraction rely on it), and checkMesh accepts the mesh.
#[test]
fn graded_thickness_mesh_matches_openfoams_cell_centres() {
    let dir = tempfile::tempdir().unwrap();
    let Some(lib) = plugin_for("graded_thickness_mesh_matches_openfoams_cell_centres") else {
        return;
    };
    let mut c = case(Resolution::Coarse, 1.0, Some(lib));
    c.mesh.n_thickness = 7;
    c.mesh.thickness_grading = 3.0;
    write_plate_case(&c, dir.path(), false).unwrap();
    let bm = openfoam(dir.path(), &["blockMesh"]);
    assert!(!bm.contains("Warning"), "{bm}");
    let cm = openfoam(dir.path(), &["checkMesh"]);
    assert!(cm.contains("Mesh OK."), "{cm}");
    openfoam(dir.path(), &["postProcess", "-func", "writeCellCentres"]);
    let cz = foamfit::openfoam::read_scalar_field(&dir.path().join("0/Cz")).unwrap();
    let mesh = PlateMesh::build(&c.scene, &c.mesh, c.symmetry);
    let model = mesh.cell_heights();
    assert_eq!(cz.len(), model.len());
    // The plate's cells (hexahedra with plane faces: centroid = mid-height; the cone's
    // and the O-grids' centroids are not, and nothing samples them by height)
    let worst = cz
        .iter()
        .zip(&model)
        .zip(mesh.cell_parts())
        .filter(|(_, p)| *p == Part::Plate)
        .map(|((of, z), _)| (of * 1e3 - z).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-6, "plate cell centres off by up to {worst} mm");
    // The plate's centres across the thickness: wall cell 3 x the midplane cell.
    let h = c.mesh.thickness_cells(c.scene.plate.thickness);
    assert!((h[0] / h[3] - 3.0).abs() < 1e-12 && (h[6] / h[3] - 3.0).abs() < 1e-12);
    let mut plate_z: Vec<f64> = model
        .iter()
        .zip(mesh.cell_parts())
        .filter(|(_, p)| *p == Part::Plate)
        .map(|(z, _)| -z)
        .collect();
    plate_z.sort_by(f64::total_cmp);
    plate_z.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
    let centres = c.mesh.thickness_centres(c.scene.plate.thickness);
    assert_eq!(plate_z.len(), 7);
    for (a, b) in plate_z.iter().zip(&centres) {
        assert!((a - b).abs() < 1e-9, "{plate_z:?} vs {centres:?}");
    }
}

/// The quick preset (quarter model with symmetry planes) fills the cavity for real
/// (interFoam + plugin, non-isothermal, anisotropic, FT with Bay's C_I) and the result is
/// physical (issue 5's sanity list). About 2 minutes on 2 cores.
#[test]
fn quick_plate_fills_and_stays_physical() {
    use foamfit::openfoam::check::plate as sanity;
    use foamfit::openfoam::run::{run_case, RunOptions};
    let Some(lib) = plugin_for("quick_plate_fills_and_stays_physical") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let c = case(Resolution::Quick, 1.0, Some(lib));
    let th = c.thermal.expect("thermal case");
    let rec = write_plate_case(&c, dir.path(), false).unwrap();
    let np = std::thread::available_parallelism()
        .map(|n| n.get().min(2))
        .unwrap_or(1);
    let run = run_case(dir.path(), &RunOptions { np, clean: true }, |_| {})
        .unwrap_or_else(|e| panic!("the quick plate run failed: {e}"));
    assert!(run.steps > 100, "only {} steps", run.steps);
    let s = sanity::check(dir.path()).unwrap();
    eprintln!("{}", s.summary());

    // The cavity fills: both CT columns are melt at the end of filling.
    assert_eq!(s.fill_ct.len(), 2);
    for (name, f) in &s.fill_ct {
        assert!(*f >= sanity::FILLED, "{name} not filled: {f}");
    }
    assert!(s.fill_cavity > 0.97, "cavity fill {}", s.fill_cavity);
    // Injected volume conserved within 2 % at every write time before the vents.
    assert!(s.volume.len() >= 3, "{:?}", s.volume);
    assert!(
        s.max_volume_error() < 0.02,
        "melt volume vs injected: {:?}",
        s.volume
    );
    // A: trace 1 and positive semi-definite in every cell (symmetric by storage:
    // volSymmTensorField).
    assert!(s.trace_error < 1e-6, "max |tr A - 1| = {}", s.trace_error);
    assert!(
        s.min_eigenvalue > -1e-8,
        "min eigenvalue {}",
        s.min_eigenvalue
    );
    // Degree of cure in [0, 1].
    let (c_lo, c_hi) = s.cure.expect("cure field written");
    assert!(c_lo >= 0.0 && c_hi <= 1.0, "cure in {c_lo} .. {c_hi}");
    // Temperature: not below the inlet melt, not above the mould plus the most the
    // flow can heat the melt: all pressure work dissipated into it (p_max / (rho cp))
    // plus the exotherm of the cure reached (heat_of_reaction cure_max / cp).
    let (t_lo, t_hi) = s.temperature.expect("T field written");
    let p_max = s.max_pressure.expect("p written");
    let margin = p_max / (rec.density * th.specific_heat)
        + th.cure.heat_of_reaction * c_hi / th.specific_heat;
    assert!(
        t_lo >= th.temperature_inlet - 1e-6,
        "T below the inlet melt: {t_lo}"
    );
    assert!(
        t_hi <= th.temperature_wall + margin + 1e-6,
        "T {t_hi} above mould + margin {margin} K"
    );
}

/// `foamDictionary -entry <entry> -value <file>` (OpenFOAM's own reader), or None when
/// the entry is not there.
fn foam_entry(file: &Path, entry: &str) -> Option<String> {
    let out = openfoam_command("foamDictionary")
        .args(["-entry", entry, "-value"])
        .arg(file)
        .output()
        .expect("run foamDictionary");
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

fn foam_number(file: &Path, entry: &str) -> f64 {
    let v = foam_entry(file, entry).unwrap_or_else(|| panic!("{}: no {entry}", file.display()));
    v.parse()
        .unwrap_or_else(|_| panic!("{}: {entry} = {v:?} is not a number", file.display()))
}

/// foamDictionary -value prints 6 significant digits.
const FOAM_DIGITS: f64 = 1e-5;

/// The four physics switches (--isothermal, --newtonian and their combinations) write
/// the dictionaries they promise, as OpenFOAM's foamDictionary reads them.
#[test]
fn physics_switches_write_matching_dictionaries() {
    let Some(lib) = plugin_for("physics_switches_write_matching_dictionaries") else {
        return;
    };
    for (anisotropic, thermal) in [(true, true), (false, true), (true, false), (false, false)] {
        let what = format!("anisotropic {anisotropic}, thermal {thermal}");
        let dir = tempfile::tempdir().unwrap();
        let mut c = case(Resolution::Coarse, 1.0, Some(lib.clone()));
        c.anisotropic = anisotropic;
        if !thermal {
            c.thermal = None;
        }
        let rec = write_plate_case(&c, dir.path(), false).unwrap();
        assert_eq!(rec.thermal, thermal, "{what}");
        assert_eq!(rec.anisotropic, anisotropic, "{what}");
        let k = rec.implicit_factor;
        if anisotropic {
            assert!(k > 1.0 && k.is_finite(), "{what}: implicit factor {k}");
        } else {
            assert_eq!(k, 1.0, "{what}");
        }
        assert!((rec.nu_implicit - k * rec.nu_matrix).abs() <= 1e-12 * rec.nu_implicit);

        let tp = dir.path().join("constant/transportProperties");
        let fv = dir.path().join("constant/fvOptions");
        let cd = dir.path().join("system/controlDict");
        let model = foam_entry(&tp, "melt/transportModel").unwrap();
        assert!(
            foam_entry(&cd, "functions/fiberOrientation1/type").as_deref()
                == Some("fiberOrientation"),
            "{what}"
        );
        let energy = foam_entry(&cd, "functions/thermosetEnergy1/type");
        let fiber_visc = foam_entry(&fv, "fiberViscosity/type");
        assert_eq!(
            fiber_visc.as_deref(),
            anisotropic.then_some("anisotropicViscosity"),
            "{what}"
        );
        assert_eq!(dir.path().join("0/T").is_file(), thermal, "{what}");
        assert_eq!(dir.path().join("0/cure").is_file(), thermal, "{what}");
        let coeffs = "fiberViscosity/anisotropicViscosityCoeffs";
        if thermal {
            assert_eq!(model, "castroMacosko", "{what}");
            assert_eq!(energy.as_deref(), Some("thermosetEnergy"), "{what}");
            // The implicit factor in one place, castroMacosko's: the fvOption and
            // thermosetEnergy read it from there (matrixImplicitFactor)
            let cm = foam_number(&tp, "melt/castroMacoskoCoeffs/implicitFactor");
            assert!((cm - k).abs() <= FOAM_DIGITS * k, "{what}");
            assert_eq!(
                foam_entry(&cd, "functions/thermosetEnergy1/implicitFactor"),
                None,
                "{what}"
            );
            if anisotropic {
                assert_eq!(
                    foam_entry(&fv, &format!("{coeffs}/nuField")).as_deref(),
                    Some("nuMatrix")
                );
                assert_eq!(
                    foam_entry(&fv, &format!("{coeffs}/implicitFactor")),
                    None,
                    "{what}"
                );
            }
        } else {
            assert_eq!(model, "Newtonian", "{what}");
            assert_eq!(energy, None, "{what}");
            let nu = foam_number(&tp, "melt/nu");
            assert!(
                (nu - rec.nu_implicit).abs() <= FOAM_DIGITS * nu,
                "{what}: nu {nu}"
            );
            if anisotropic {
                let nm = foam_number(&fv, &format!("{coeffs}/nu"));
                let ni = foam_number(&fv, &format!("{coeffs}/nuImplicit"));
                assert!((nm - rec.nu_matrix).abs() <= FOAM_DIGITS * nm, "{what}");
                assert!((ni - rec.nu_implicit).abs() <= FOAM_DIGITS * ni, "{what}");
            }
        }
    }
}

/// `[fiber] viscosity_form` (`--viscosity-form`) reaches the fvOption as the plugin's
/// word, and the solver's implicit viscosity follows the form's largest directional
/// viscosity (the consistent and Dinh-Armstrong forms are stiffer along the fibers).
#[test]
fn viscosity_form_reaches_the_fv_option() {
    use foamfit::numerics::material::ViscosityForm;
    use foamfit::openfoam::plugin::implicit_viscosity;
    let Some(lib) = plugin_for("viscosity_form_reaches_the_fv_option") else {
        return;
    };
    let mut factors = Vec::new();
    for form in ViscosityForm::ALL {
        let dir = tempfile::tempdir().unwrap();
        let mut c = case(Resolution::Coarse, 1.0, Some(lib.clone()));
        c.params.fiber.viscosity_form = form;
        let rec = write_plate_case(&c, dir.path(), false).unwrap();
        let fv = dir.path().join("constant/fvOptions");
        let coeffs = "fiberViscosity/anisotropicViscosityCoeffs";
        assert_eq!(
            foam_entry(&fv, &format!("{coeffs}/viscosityForm")).as_deref(),
            Some(form.foam_name()),
            "{form}"
        );
        let phi = c.params.fiber.volume_fraction.unwrap();
        let r = c.params.fiber.aspect_ratio;
        let expected = implicit_viscosity(form, 1.0, phi, r);
        assert!(
            (rec.implicit_factor - expected).abs() <= 1e-12 * expected,
            "{form}: implicit factor {} vs {expected}",
            rec.implicit_factor
        );
        let tp = dir.path().join("constant/transportProperties");
        let fk = foam_number(&tp, "melt/castroMacoskoCoeffs/implicitFactor");
        assert!((fk - expected).abs() <= FOAM_DIGITS * expected, "{form}");
        factors.push(rec.implicit_factor);
    }
    assert!(
        factors[0] < factors[1],
        "consistent adds 3 eta_M along the fibers: {factors:?}"
    );
}

/// `--also-params`: a params.toml's model (here the output format of `foamfit fit`) goes
/// into its own passive fiberOrientation object with its numbers; the preset files of
/// data/params give the same object as the preset of the same name; a field name taken
/// twice is refused and nothing is written.
#[test]
fn also_params_transport_a_params_files_model() {
    let tmp = tempfile::tempdir().unwrap();
    let fitted = tmp.path().join("my-fit.toml");
    std::fs::write(
        &fitted,
        "format = 1\n[fiber]\naspect_ratio = 22.16\nequivalent = \"zhang\"\nvolume_fraction = 0.1\n\
         [model]\nname = \"ard-rsc\"\nkappa = 0.4321\nb = [1e-3, 2e-4, 0.011, 3e-6, 4e-7]\n\
         [closure]\nname = \"ibof5\"\n",
    )
    .unwrap();
    let case = tmp.path().join("p");
    let o = foamfit_cmd()
        .args(["prepare", "plate", "--speed", "50", "--resolution", "quick"])
        .args(["--also-preset", "ft-fitted", "--also-params"])
        .arg(&fitted)
        .arg("--out")
        .arg(&case)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let control = std::fs::read_to_string(case.join("system/controlDict")).unwrap();
    let block = control
        .split("fiberOrientation_A_myFit")
        .nth(1)
        .expect("a function object for A_myFit");
    let block = &block[..block.find('}').unwrap()];
    let words: Vec<Vec<&str>> = block
        .lines()
        .map(|l| l.trim().trim_end_matches(';').split_whitespace().collect())
        .collect();
    assert!(words.contains(&vec!["field", "A_myFit"]), "{block}");
    assert!(words.contains(&vec!["model", "ARD-RSC"]), "{block}");
    assert!(words.contains(&vec!["kappa", "0.4321"]), "{block}");
    assert!(
        words.contains(&vec!["b", "(0.001", "0.0002", "0.011", "3e-6", "4e-7)"]),
        "{block}"
    );
    assert!(case.join("0/A_myFit").is_file());
    // The preset's file through --also-params: the same object as --also-preset's.
    let case2 = tmp.path().join("p2");
    let o = foamfit_cmd()
        .args(["prepare", "plate", "--speed", "50", "--resolution", "quick"])
        .args(["--also-params", "data/params/ft-fitted.toml", "--out"])
        .arg(&case2)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let object = |text: &str| {
        let b = text
            .split("fiberOrientation_A_ftFitted")
            .nth(1)
            .unwrap()
            .to_string();
        b[..b.find('}').unwrap()].to_string()
    };
    let control2 = std::fs::read_to_string(case2.join("system/controlDict")).unwrap();
    assert_eq!(object(&control), object(&control2));
    // Taken twice: refused, nothing written.
    let case3 = tmp.path().join("p3");
    let o = foamfit_cmd()
        .args(["prepare", "plate", "--speed", "50", "--resolution", "quick"])
        .args([
            "--also-preset",
            "ft-fitted",
            "--also-params",
            "data/params/ft-fitted.toml",
        ])
        .arg("--out")
        .arg(&case3)
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && e.contains("A_ftFitted is already taken"),
        "{e}"
    );
    assert!(!case3.exists());
}

/// The library refuses what the CLI refuses: a volume flow outside the sane range (1e300
/// gave a fill time of 0.000 s), and writes nothing.
#[test]
fn write_plate_case_checks_the_speed_range() {
    let tmp = tempfile::tempdir().unwrap();
    for q in [1e300, 0.0, -50.0, f64::NAN, 1e-9] {
        let mut c = case(Resolution::Quick, 1.0, None);
        c.speed_cm3_s = q;
        let out = tmp.path().join("p");
        let e = write_plate_case(&c, &out, false).unwrap_err().to_string();
        assert!(e.contains("speed") && e.contains("cm^3/s"), "{q}: {e}");
        assert!(!out.exists(), "{q}: wrote something");
    }
}
