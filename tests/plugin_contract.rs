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

use common::{openfoam_dir, plugin_utility, repo};
use foamfit::numerics::model::ModelKind;
use foamfit::openfoam::format::dict::{Dict, FoamFileWriter, Value};
use foamfit::openfoam::format::parse::{parse_bytes, EntryValue, FoamDict, TokenKind};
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

// ---------------------------------------------------------------------------------------
// The dictionaries' keys and defaults

/// One row of a header's `\table`: `key | description | required | default`.
#[derive(Debug, Clone)]
struct Row {
    key: String,
    description: String,
    required: String,
    default: String,
}

/// The rows of every `\table` block of `of-plugin/<rel>` (the header row skipped).
fn header_table(rel: &str) -> Vec<Row> {
    let path = repo().join("of-plugin").join(rel);
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{rel}: {e}"));
    let mut rows = Vec::new();
    let mut inside = false;
    for line in text.lines() {
        let t = line.trim();
        if t == "\\table" {
            inside = true;
        } else if t == "\\endtable" {
            inside = false;
        } else if inside && !t.is_empty() {
            let cols: Vec<&str> = t.split('|').map(str::trim).collect();
            assert_eq!(cols.len(), 4, "{rel}: table row '{t}' has not 4 columns");
            if cols[0] == "Property" {
                continue;
            }
            rows.push(Row {
                key: cols[0].to_string(),
                description: cols[1].to_string(),
                required: cols[2].to_string(),
                default: cols[3].to_string(),
            });
        }
    }
    assert!(!rows.is_empty(), "{rel}: no \\table");
    rows
}

/// A value, normalised for comparison: OpenFOAM's switch words as booleans, numbers, a
/// word, a list `(a b)` without blanks; `Other` is prose (never equal).
#[derive(Debug, Clone, PartialEq)]
enum Norm {
    Bool(bool),
    Num(f64),
    Word(String),
    List(String),
    Other(String),
}

fn norm_word(w: &str) -> Norm {
    match w.to_ascii_lowercase().as_str() {
        "on" | "yes" | "true" => return Norm::Bool(true),
        "off" | "no" | "false" => return Norm::Bool(false),
        _ => {}
    }
    match w.parse::<f64>() {
        Ok(x) => Norm::Num(x),
        Err(_) => Norm::Word(w.to_string()),
    }
}

/// A header's default: a list, a word (a remark in parentheses after it dropped, as in
/// `none (all melt)`), or prose.
fn norm_default(text: &str) -> Option<Norm> {
    let t = text.trim();
    if t.is_empty() {
        return None;
    }
    if t.starts_with('(') {
        return Some(Norm::List(t.replace(' ', "")));
    }
    let (first, rest) = t.split_once(' ').unwrap_or((t, ""));
    Some(if rest.is_empty() || rest.trim_start().starts_with('(') {
        norm_word(first)
    } else {
        Norm::Other(t.to_string())
    })
}

/// The value of entry `key` of a parsed dictionary, normalised (None if absent).
fn norm_entry(d: &FoamDict, key: &str) -> Option<Norm> {
    let toks = d.get_tokens(key)?;
    let text = |t: &TokenKind| match t {
        TokenKind::Word(w) | TokenKind::Str(w) => w.clone(),
        TokenKind::Int(i) => i.to_string(),
        TokenKind::Num(x) => x.to_string(),
        TokenKind::Punct(c) => c.to_string(),
        other => format!("{other:?}"),
    };
    Some(match toks {
        [t] => match &t.kind {
            TokenKind::Int(i) => Norm::Num(*i as f64),
            TokenKind::Num(x) => Norm::Num(*x),
            k => norm_word(&text(k)),
        },
        _ => {
            let joined: Vec<String> = toks.iter().map(|t| text(&t.kind)).collect();
            if joined.first().map(String::as_str) == Some("(") {
                Norm::List(joined.join(" ").replace("( ", "(").replace(" )", ")"))
            } else {
                Norm::Other(joined.join(" "))
            }
        }
    })
}

/// A dictionary lookup in the C++: the method, the key literal, a literal default.
#[derive(Debug)]
struct Lookup {
    file: String,
    key: String,
    default: Option<Norm>,
}

/// The dictionary lookups with a literal key in `of-plugin/<rel>`: `get`,
/// `lookupOrDefault`, `readIfPresent`, `found`, `subDict`, `optionalSubDict` (of any
/// dictionary the file reads), with `lookupOrDefault`'s last argument as the default when
/// it is a literal (a string, a number, true/false, an enumerator `X::y`).
fn cpp_lookups(rel: &str) -> Vec<Lookup> {
    let text = std::fs::read_to_string(repo().join("of-plugin").join(rel)).unwrap();
    let b = text.as_bytes();
    let mut out = Vec::new();
    for method in [
        "get",
        "lookupOrDefault",
        "readIfPresent",
        "found",
        "subDict",
        "optionalSubDict",
    ] {
        for (at, _) in text.match_indices(method) {
            let before = if at == 0 { b' ' } else { b[at - 1] };
            let mut i = at + method.len();
            if before.is_ascii_alphanumeric() || before == b'_' || i >= b.len() {
                continue;
            }
            // The template arguments, if any
            if b[i] == b'<' {
                let mut depth = 0;
                while i < b.len() {
                    match b[i] {
                        b'<' => depth += 1,
                        b'>' => depth -= 1,
                        _ => {}
                    }
                    i += 1;
                    if depth == 0 {
                        break;
                    }
                }
            }
            while i < b.len() && b[i].is_ascii_whitespace() {
                i += 1;
            }
            if i >= b.len() || b[i] != b'(' {
                continue;
            }
            // The top-level arguments
            let (mut depth, mut args, mut cur) = (0, Vec::new(), String::new());
            for &c in &b[i..] {
                match c {
                    b'(' => {
                        depth += 1;
                        if depth == 1 {
                            continue;
                        }
                    }
                    b')' => {
                        depth -= 1;
                        if depth == 0 {
                            break;
                        }
                    }
                    b',' if depth == 1 => {
                        args.push(cur.trim().to_string());
                        cur.clear();
                        continue;
                    }
                    _ => {}
                }
                cur.push(c as char);
            }
            args.push(cur.trim().to_string());
            let Some(key) = args[0]
                .strip_prefix('"')
                .and_then(|k| k.strip_suffix('"'))
                .filter(|k| !k.contains('"'))
            else {
                continue;
            };
            let default = (method == "lookupOrDefault" && args.len() >= 2)
                .then(|| args.last().unwrap().clone())
                .and_then(|d| {
                    if let Some(s) = d.strip_prefix('"').and_then(|s| s.strip_suffix('"')) {
                        Some(Norm::Word(s.to_string()))
                    } else if d == "true" || d == "false" || d.parse::<f64>().is_ok() {
                        Some(norm_word(&d))
                    } else if let Some((_, e)) = d.rsplit_once("::") {
                        e.chars()
                            .all(|c| c.is_ascii_alphanumeric())
                            .then(|| Norm::Word(e.to_string()))
                    } else {
                        None
                    }
                });
            out.push(Lookup {
                file: rel.to_string(),
                key: key.to_string(),
                default,
            });
        }
    }
    out
}

/// Parses a dictionary as the plugin would read it.
fn parsed(d: Dict) -> FoamDict {
    let text = FoamFileWriter::new("dictionary", "test")
        .body(Dict::new().sub("x", d))
        .render()
        .unwrap();
    parse_bytes(Path::new("test"), text.as_bytes())
        .unwrap()
        .body
        .get_dict("x")
        .unwrap()
        .clone()
}

fn without(d: &FoamDict, key: &str) -> FoamDict {
    let mut d = d.clone();
    d.entries.retain(|e| e.key != key);
    d
}

/// foamfit's reader and writer of a dictionary: it as foamfit reads and writes it back.
type Reread = Box<dyn Fn(&FoamDict) -> Result<FoamDict, String>>;

/// One of the plugin's dictionaries: its header tables and C++ sources, and foamfit's side.
struct Contract {
    name: &'static str,
    headers: &'static [&'static str],
    sources: &'static [&'static str],
    /// Keys of the OpenFOAM base class (function object, fvOption), not in the table.
    base: &'static [&'static str],
    /// Table keys foamfit never writes, and why.
    unwritten: &'static [(&'static str, &'static str)],
    /// Optional keys foamfit's reader does not default as the plugin does, and why.
    reader_exceptions: &'static [(&'static str, &'static str)],
    /// foamfit's dictionaries, together covering every key it can write.
    written: Vec<FoamDict>,
    /// foamfit's reader and writer: the dictionary as foamfit reads and writes it back.
    reread: Reread,
}

fn contracts() -> Vec<Contract> {
    use foamfit::numerics::material::ViscosityForm;
    use foamfit::numerics::model::ModelSpec;
    use foamfit::numerics::thermoset::{CastroMacosko, KamalSourour};
    use foamfit::openfoam::plugin::{
        AnisotropicViscosity, CastroMacoskoDict, FiberOrientation, MatrixViscosity, PhaseThermal,
        ThermosetEnergy,
    };

    let fiber: Vec<FoamDict> = ModelKind::ALL
        .iter()
        .map(|&kind| {
            let mut fo = FiberOrientation::new(
                vec!["libfoamfitFiber.so".into()],
                "A",
                ModelSpec {
                    ci: 0.01,
                    kappa: 0.5,
                    b: [1e-4, 1e-3, 0.01, 1e-5, 0.0],
                    d: [1.0, 0.5, 0.01],
                    cm: 0.9,
                    omega: 0.8,
                    alpha: 0.5,
                    beta: 0.1,
                    ..ModelSpec::new(kind, 15.0)
                },
            );
            fo.projection = true;
            fo.max_strain_per_substep = Some(0.05);
            fo.max_courant = Some(2.0);
            parsed(fo.to_dict())
        })
        .collect();

    let coeffs = "anisotropicViscosityCoeffs";
    let option = |matrix, phase: Option<&str>, form| AnisotropicViscosity {
        fields: vec!["U".into()],
        a: "A".into(),
        volume_fraction: 0.1,
        aspect_ratio: 22.16,
        phase: phase.map(str::to_string),
        matrix,
        viscosity_form: form,
    };
    let options: Vec<FoamDict> = [
        option(
            MatrixViscosity::Constant {
                nu: 0.8,
                nu_implicit: Some(4.0),
            },
            Some("alpha.melt"),
            ViscosityForm::Consistent,
        ),
        option(
            MatrixViscosity::Field {
                nu_field: "nuMatrix",
                implicit_factor: Some(5.0),
            },
            None,
            ViscosityForm::DinhArmstrong,
        ),
    ]
    .into_iter()
    .map(|o| parsed(o.to_dict()).get_dict(coeffs).unwrap().clone())
    .collect();
    let outer = move |c: &FoamDict| {
        let mut d = parsed(
            Dict::new()
                .entry("type", Value::word("anisotropicViscosity"))
                .entry("active", Value::word("yes"))
                .sub(coeffs, Dict::new().entry("placeholder", 0.0)),
        );
        for e in d.entries.iter_mut().filter(|e| e.key == coeffs) {
            e.value = EntryValue::Dict(c.clone());
        }
        d
    };

    let viscosity = CastroMacosko {
        b: 1e-6,
        tb: 8000.0,
        n: 0.3,
        tau_star: 5e4,
        alpha_gel: 0.3,
        c1: 1.5,
        c2: 1.0,
        eta_max: 1e7,
    };
    let castro = CastroMacoskoDict {
        model: viscosity,
        rho: 1270.0,
        implicit_factor: 5.0,
        t_default: 393.15,
    };
    let phase = |rho| PhaseThermal {
        rho,
        cp: 1500.0,
        lambda: 0.5,
    };
    let energy = ThermosetEnergy {
        libs: vec!["libfoamfitFiber.so".into()],
        phase: Some("alpha.melt".into()),
        implicit_factor: Some(5.0),
        viscous_heating: false,
        melt: phase(1270.0),
        air: Some(phase(1.0)),
        cure: KamalSourour {
            a1: 1e5,
            e1: 8e4,
            a2: 1e6,
            e2: 7.5e4,
            m: 1.0,
            n: 1.5,
            heat_of_reaction: 1e5,
        },
    };

    vec![
        Contract {
            name: "fiberOrientation",
            headers: &[
                "functionObjects/fiberOrientation/fiberOrientation.H",
                "core/fiberOrientationModel.H",
            ],
            sources: &[
                "functionObjects/fiberOrientation/fiberOrientation.C",
                "core/fiberOrientationModel.C",
            ],
            base: &["type", "libs"],
            unwritten: &[
                (
                    "rho",
                    "a mass flux only; foamfit's cases have a volumetric phi",
                ),
                (
                    "schemesField",
                    "foamfit's cases give A's schemes under its name",
                ),
                ("xi", "foamfit writes aspectRatio (and reads xi)"),
            ],
            reader_exceptions: &[],
            written: fiber,
            reread: Box::new(|d| {
                FiberOrientation::from_dict(d)
                    .map(|f| parsed(f.to_dict()))
                    .map_err(|e| e.to_string())
            }),
        },
        Contract {
            name: "anisotropicViscosity",
            headers: &["fvOptions/anisotropicViscosity/anisotropicViscosity.H"],
            sources: &[
                "fvOptions/anisotropicViscosity/anisotropicViscosity.C",
                "core/fiberStress.C",
            ],
            base: &[],
            unwritten: &[
                (
                    "mu",
                    "foamfit writes the kinematic nu (and reads mu with rho)",
                ),
                ("rho", "only with mu"),
                (
                    "tauName",
                    "the default tauFiber is the name thermosetEnergy reads",
                ),
            ],
            reader_exceptions: &[],
            written: options,
            reread: Box::new(move |c| {
                AnisotropicViscosity::from_dict(&outer(c))
                    .map(|o| parsed(o.to_dict()).get_dict(coeffs).unwrap().clone())
                    .map_err(|e| e.to_string())
            }),
        },
        Contract {
            name: "castroMacosko",
            headers: &["viscosityModels/castroMacosko/castroMacosko.H"],
            sources: &["viscosityModels/castroMacosko/castroMacosko.C"],
            base: &[],
            unwritten: &[],
            reader_exceptions: &[(
                "rho",
                "foamfit always writes rho into castroMacoskoCoeffs, and its reader sees \
                 that dictionary only (not interFoam's phase dictionary)",
            )],
            written: vec![parsed(castro.to_dict())],
            reread: Box::new(|d| {
                CastroMacoskoDict::from_dict(d)
                    .map(|c| parsed(c.to_dict()))
                    .map_err(|e| e.to_string())
            }),
        },
        Contract {
            name: "thermosetEnergy",
            headers: &["functionObjects/thermosetEnergy/thermosetEnergy.H"],
            sources: &["functionObjects/thermosetEnergy/thermosetEnergy.C"],
            base: &["type", "libs"],
            unwritten: &[(
                "nu",
                "foamfit's curing cases have castroMacosko's nuMatrix (its reader refuses nu)",
            )],
            reader_exceptions: &[],
            written: vec![parsed(energy.to_dict())],
            reread: Box::new(|d| {
                ThermosetEnergy::from_dict(d)
                    .map(|t| parsed(t.to_dict()))
                    .map_err(|e| e.to_string())
            }),
        },
    ]
}

/// Every key foamfit writes is in the plugin's table (a sub-dictionary's keys named in its
/// row), every table key foamfit does not write is listed with a reason, and every
/// optional key left out reads back (foamfit's reader, then writer) as the table's
/// default or stays out.
#[test]
fn rust_keys_and_defaults_are_the_header_tables() {
    let mut report = Vec::new();
    for c in contracts() {
        let rows: Vec<Row> = c.headers.iter().flat_map(|h| header_table(h)).collect();
        let row = |k: &str| rows.iter().find(|r| r.key == k);
        let mut written = std::collections::BTreeSet::new();
        let mut used_exceptions = std::collections::BTreeSet::new();
        let mut n_defaults = 0;
        for d in &c.written {
            for e in &d.entries {
                let key = e.key.as_str();
                written.insert(key.to_string());
                if c.base.contains(&key) {
                    continue;
                }
                let r = row(key).unwrap_or_else(|| {
                    panic!(
                        "{}: foamfit writes '{key}', which the plugin's table does not have",
                        c.name
                    )
                });
                if let EntryValue::Dict(sub) = &e.value {
                    for inner in &sub.entries {
                        assert!(
                            r.description
                                .split(|ch: char| !ch.is_ascii_alphanumeric())
                                .any(|w| w == inner.key),
                            "{}: foamfit writes '{key}/{}', which the table's '{key}' row does not name",
                            c.name,
                            inner.key
                        );
                    }
                    continue;
                }
                if !r.required.starts_with("no") {
                    continue;
                }
                // The optional key left out: foamfit's reader must take the plugin's default
                match (c.reread)(&without(d, key)) {
                    Err(e) => {
                        assert!(
                            c.reader_exceptions.iter().any(|(k, _)| *k == key),
                            "{}: without the optional '{key}' foamfit's reader fails ({e}); \
                             the plugin takes '{}'",
                            c.name,
                            r.default
                        );
                        used_exceptions.insert(key.to_string());
                    }
                    Ok(back) => {
                        n_defaults += 1;
                        if let Some(v) = norm_entry(&back, key) {
                            assert_eq!(
                                Some(v.clone()),
                                norm_default(&r.default),
                                "{}: without '{key}' foamfit reads {v:?}, the plugin's default \
                                 is '{}'",
                                c.name,
                                r.default
                            );
                        }
                    }
                }
            }
        }
        let table: std::collections::BTreeSet<String> =
            rows.iter().map(|r| r.key.clone()).collect();
        let unwritten: std::collections::BTreeSet<String> =
            table.difference(&written).cloned().collect();
        let listed: std::collections::BTreeSet<String> =
            c.unwritten.iter().map(|(k, _)| k.to_string()).collect();
        assert_eq!(
            unwritten, listed,
            "{}: the table keys foamfit does not write",
            c.name
        );
        let exceptions: std::collections::BTreeSet<String> = c
            .reader_exceptions
            .iter()
            .map(|(k, _)| k.to_string())
            .collect();
        assert_eq!(used_exceptions, exceptions, "{}: reader exceptions", c.name);
        report.push(format!(
            "{} ({} table keys, {} written, {} optional defaults read back)",
            c.name,
            table.len(),
            written.len(),
            n_defaults
        ));
    }
    println!("header tables against plugin.rs: {}", report.join("; "));
}

/// Every key the C++ looks up is in its table, every table key is looked up, and the
/// literal defaults of `lookupOrDefault` are the table's.
#[test]
fn cpp_lookups_are_the_header_tables() {
    let mut report = Vec::new();
    for c in contracts() {
        let rows: Vec<Row> = c.headers.iter().flat_map(|h| header_table(h)).collect();
        // Keys of sub-dictionaries: the words of the rows of the table's dictionaries
        let sub_words: Vec<String> = c
            .written
            .iter()
            .flat_map(|d| d.entries.iter())
            .filter(|e| matches!(e.value, EntryValue::Dict(_)))
            .filter_map(|e| rows.iter().find(|r| r.key == e.key))
            .flat_map(|r| {
                r.description
                    .split(|ch: char| !ch.is_ascii_alphanumeric())
                    .map(str::to_string)
                    .collect::<Vec<_>>()
            })
            .collect();
        let lookups: Vec<Lookup> = c.sources.iter().flat_map(|s| cpp_lookups(s)).collect();
        let sources: String = c
            .sources
            .iter()
            .map(|s| std::fs::read_to_string(repo().join("of-plugin").join(s)).unwrap())
            .collect();
        let mut n_defaults = 0;
        for l in &lookups {
            let row = rows.iter().find(|r| r.key == l.key);
            assert!(
                row.is_some() || c.base.contains(&l.key.as_str()) || sub_words.contains(&l.key),
                "{}: {} looks up '{}', which the table does not have",
                c.name,
                l.file,
                l.key
            );
            if let (Some(r), Some(d)) = (row, &l.default) {
                if let Some(h) = norm_default(&r.default) {
                    n_defaults += 1;
                    assert_eq!(
                        Some(d),
                        Some(&h),
                        "{}: {} defaults '{}' to {d:?}, the table to '{}'",
                        c.name,
                        l.file,
                        l.key,
                        r.default
                    );
                }
            }
        }
        for r in rows.iter().filter(|r| r.key != "type") {
            assert!(
                sources.contains(&format!("\"{}\"", r.key)),
                "{}: the table's '{}' is not read by {:?}",
                c.name,
                r.key,
                c.sources
            );
        }
        report.push(format!(
            "{} ({} lookups, {} literal defaults)",
            c.name,
            lookups.len(),
            n_defaults
        ));
    }
    println!(
        "C++ lookups against the header tables: {}",
        report.join("; ")
    );
}
