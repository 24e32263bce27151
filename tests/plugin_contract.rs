//! The contract between foamfit and its OpenFOAM plugin, checked from both sides
//! (`src/openfoam/plugin.rs` against `of-plugin/`):
//!
//! * model names: the C++ name table (`foamfitFiberRates -models`) is plugin.rs's, every
//!   spelling of it (in three casings) selects its model through a `fiberOrientation`
//!   dictionary read by the C++ (`foamfitFiberRates -model`) and comes back as the name
//!   foamfit writes, and near misses are refused by both;
//! * the dictionaries' keys and defaults: the `\table` blocks of the plugin's headers (the
//!   OpenFOAM-style usage tables) against the keys plugin.rs writes and the defaults its
//!   readers take, and against the keys the C++ looks up (`get`, `lookupOrDefault`,
//!   `readIfPresent`, `found`, `subDict`) with their literal defaults.
//!
//! The model-name test runs the C++ (OpenFOAM and the plugin found as in
//! `tests/plugin_rates.rs`); the table test reads the sources only.

mod common;

use common::{openfoam_dir, plugin_utility};
use foamfit::numerics::model::ModelKind;
use foamfit::openfoam::plugin::{model_from_name, model_name, model_spellings};
use std::path::Path;
use std::process::{Command, Output};

fn run(exe: &Path, args: &[&str]) -> Output {
    Command::new(exe)
        .args(args)
        .env("WM_PROJECT_DIR", openfoam_dir())
        .output()
        .unwrap_or_else(|e| panic!("cannot run {}: {e}", exe.display()))
}

fn stdout_lines(exe: &Path, args: &[&str]) -> Vec<String> {
    let out = run(exe, args);
    assert!(
        out.status.success(),
        "foamfitFiberRates {args:?} failed ({}):\n{}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(str::to_string)
        .collect()
}

/// `word` with its letters alternately upper and lower case (`aRd-RsC`).
fn mixed_case(word: &str) -> String {
    word.chars()
        .enumerate()
        .map(|(i, c)| {
            if i % 2 == 1 {
                c.to_ascii_uppercase()
            } else {
                c.to_ascii_lowercase()
            }
        })
        .collect()
}

#[test]
fn cpp_accepts_exactly_the_model_names_rust_writes() {
    let Some(exe) = plugin_utility("plugin contract", "foamfitFiberRates") else {
        return;
    };
    // The two tables: the name foamfit writes, then every accepted spelling
    let mut cpp: Vec<Vec<String>> = stdout_lines(&exe, &["-models"])
        .iter()
        .map(|l| l.split_whitespace().map(str::to_string).collect())
        .collect();
    let mut rust: Vec<Vec<String>> = ModelKind::ALL
        .iter()
        .map(|&k| {
            std::iter::once(model_name(k))
                .chain(model_spellings(k).iter().copied())
                .map(str::to_string)
                .collect()
        })
        .collect();
    cpp.sort();
    rust.sort();
    assert_eq!(cpp, rust, "foamfitFiberRates -models against plugin.rs");

    // Every spelling, as the table has it, in upper case and in mixed case, read by the
    // C++ from a fiberOrientation dictionary: the model by its written name
    let mut words = Vec::new();
    let mut expected = Vec::new();
    for kind in ModelKind::ALL {
        for s in std::iter::once(model_name(kind)).chain(model_spellings(kind).iter().copied()) {
            for w in [s.to_string(), s.to_ascii_uppercase(), mixed_case(s)] {
                assert_eq!(model_from_name(&w), Some(kind), "Rust reads '{w}'");
                words.push(w);
                expected.push(model_name(kind).to_string());
            }
        }
    }
    let mut args = vec!["-model"];
    args.extend(words.iter().map(String::as_str));
    assert_eq!(stdout_lines(&exe, &args), expected, "names for {words:?}");
    println!(
        "model names: {} spellings of {} models accepted by the C++ and printed back",
        words.len(),
        ModelKind::ALL.len()
    );

    // Near misses: refused by both
    for w in [
        "ARD",
        "iARD",
        "pARD",
        "RPR",
        "Folgar_Tucker",
        "ard--rsc",
        "FT-RSC",
        "Jefferys",
    ] {
        assert_eq!(model_from_name(w), None, "Rust must refuse '{w}'");
        let out = run(&exe, &["-model", w]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            !out.status.success()
                && err.contains(&format!("Unknown fiber orientation model '{w}'")),
            "the C++ must refuse '{w}' ({}): {err}",
            out.status
        );
    }
}
