//! MRD, iARD-RPR and pARD-RPR through OpenFOAM for real: `foamfit prepare cuboid` writes
//! the model from a params.toml into the `fiberOrientation` function object, pimpleFoam
//! runs 5 s of the paper's simple-shear cuboid, and `foamfit crosscheck` compares the
//! plugin's A with foamfit's Euler at the same dt (and checks that the controlDict's model
//! is the params file's). Needs OpenFOAM v1912 and the plugin (see tests/cuboid.rs).

mod common;

use common::{foamfit, ok, openfoam_ready, s};
use foamfit::numerics::model::ModelKind;
use foamfit::openfoam::plugin::model_name;

#[test]
fn new_models_run_in_openfoam_and_match_the_rust() {
    if !openfoam_ready(
        "OpenFOAM cuboid",
        "new_models_run_in_openfoam_and_match_the_rust",
    ) {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    for (name, model, entries) in [
        ("mrd", "mrd", "ci = 0.0198\nd = [1.0, 0.4796, 0.012]"),
        (
            "iard-rpr",
            "iard-rpr",
            "ci = 0.0562\ncm = 0.9977\nalpha = 0.6\nbeta = 0.05",
        ),
        (
            "pard-rpr",
            "pard-rpr",
            "ci = 0.02\nomega = 0.9\nalpha = 0.6",
        ),
    ] {
        let params = tmp.path().join(format!("{name}.toml"));
        std::fs::write(
            &params,
            format!(
                "format = 1\n[fiber]\naspect_ratio = 22.16\nequivalent = \"zhang\"\n\
                 volume_fraction = 0.1\n[model]\nname = \"{model}\"\n{entries}\n\
                 [closure]\nname = \"ibof5\"\n"
            ),
        )
        .unwrap();
        let case = tmp.path().join(name);
        ok(foamfit(&[
            "prepare",
            "cuboid",
            "--params",
            s(&params),
            "--out",
            s(&case),
            "--end-time",
            "5",
            "--viscosity",
            "newtonian",
        ]));
        let control = std::fs::read_to_string(case.join("system/controlDict")).unwrap();
        let plugin_name = model_name(model.parse::<ModelKind>().expect("a model name"));
        assert!(
            control.lines().any(|l| {
                let t: Vec<&str> = l.split_whitespace().collect();
                t == ["model".to_string(), format!("{plugin_name};")]
            }),
            "{control}"
        );
        ok(foamfit(&["run", s(&case)]));
        let log = std::fs::read_to_string(case.join("log.pimpleFoam")).unwrap();
        assert!(
            log.contains(&format!("model {plugin_name}")),
            "{name}: plugin summary"
        );
        let e = ok(foamfit(&["crosscheck", s(&case), "--tol", "1e-10"]));
        assert!(
            e.contains("controlDict matches foamfitParams.toml"),
            "{name}: {e}"
        );
        assert!(e.contains("max |dA| ="), "{name}: {e}");
        eprintln!(
            "{name}: {}",
            e.lines()
                .filter(|l| l.contains("max |dA|"))
                .collect::<Vec<_>>()
                .join(" | ")
        );
    }
}
