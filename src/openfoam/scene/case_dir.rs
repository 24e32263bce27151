//! One policy for writing, replacing and cleaning a case directory, for every case writer
//! (`prepare cuboid`, `prepare disk`, `prepare plate`) and for `foamfit run`'s clean-up.
//!
//! * A case is built in a temporary sibling directory and renamed into place, so a failed
//!   write leaves an existing case untouched (never a half-written case over a good one).
//! * Every writer records what it wrote in [`MANIFEST`] (one relative path per line).
//! * An existing directory is replaced only with `force`, only when it carries a manifest
//!   and only when everything in it is either in the manifest or something OpenFOAM or
//!   `foamfit run` produces ([`RunProducts`]); otherwise the replacement is refused and the
//!   error names what is in the way (a user's `notes`, a `Documents/` folder, ...). The old
//!   case is moved aside, the new one renamed into place, and only then the old one
//!   removed.
//! * `foamfit run`'s clean-up removes [`RunProducts`] only: time directories after 0,
//!   `processor*`, `postProcessing/<function object>` for the controlDict's function
//!   objects, `log.<tool>` of the tools foamfit runs, `foamfit-run.toml`, `sanity.toml`;
//!   a user's `log.important` or `postProcessing/mine.csv` stays.

use std::collections::BTreeSet;
use std::fs;
use std::path::{Path, PathBuf};

use crate::openfoam::format::field::read_dict;
use crate::openfoam::format::parse::EntryValue;

/// The list of files a case writer wrote, relative to the case, one per line.
pub const MANIFEST: &str = ".foamfit-manifest";

/// The tools whose logs (`log.<tool>`, `log.<tool>.<n>`) are run products.
const TOOLS: [&str; 9] = [
    "blockMesh",
    "decomposePar",
    "reconstructPar",
    "writeCellCentres",
    "postProcess",
    "pimpleFoam",
    "interFoam",
    "simpleFoam",
    "foamToVTK",
];

/// Files `foamfit run` itself writes into a case.
const RUN_FILES: [&str; 2] = ["foamfit-run.toml", "sanity.toml"];

/// The fields `postProcess -func writeCellCentres` writes into `0/`.
const CELL_CENTRE_FIELDS: [&str; 5] = ["C", "Cx", "Cy", "Cz", "V"];

#[derive(Debug, thiserror::Error)]
pub enum CaseDirError {
    #[error("{}: exists; pass --force to replace it", .0.display())]
    Exists(PathBuf),
    #[error("{}: exists and was not written by foamfit (no {MANIFEST}); refusing to replace it even with --force: remove it yourself or choose another --out", .0.display())]
    NotFoamfit(PathBuf),
    #[error("{}: not replaced even with --force: it holds files that neither foamfit nor OpenFOAM wrote: {}{}", .dir.display(), .foreign.join(", "), if *.more > 0 { format!(" and {} more", .more) } else { String::new() })]
    Foreign {
        dir: PathBuf,
        foreign: Vec<String>,
        more: usize,
    },
    #[error("{}: {message}", .path.display())]
    Name { path: PathBuf, message: String },
    #[error("{}: {source}", .path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
}

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> CaseDirError + '_ {
    move |source| CaseDirError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Writes a case into `dir` through `fill` (which writes into the directory it is given)
/// under the policy of the module documentation; returns whether a case was replaced.
/// `fill`'s error is returned as it is, with the temporary directory removed and `dir`
/// untouched.
pub fn write_case_dir<E: From<CaseDirError>>(
    dir: &Path,
    force: bool,
    fill: impl FnOnce(&Path) -> Result<(), E>,
) -> Result<bool, E> {
    let replaced = check_replaceable(dir, force)?;
    let (parent, name) = split(dir)?;
    fs::create_dir_all(&parent).map_err(io_err(&parent))?;
    let tmp = parent.join(format!(".{name}.foamfit-tmp-{}", std::process::id()));
    if tmp.exists() {
        // Our own leftover (same pid, an earlier failed attempt in this process).
        fs::remove_dir_all(&tmp).map_err(io_err(&tmp))?;
    }
    fs::create_dir_all(&tmp).map_err(io_err(&tmp))?;
    if let Err(e) = fill(&tmp).and_then(|()| write_manifest(&tmp).map_err(E::from)) {
        let _ = fs::remove_dir_all(&tmp);
        return Err(e);
    }
    if replaced {
        let old = parent.join(format!(".{name}.foamfit-old-{}", std::process::id()));
        if let Err(e) = fs::rename(dir, &old) {
            let _ = fs::remove_dir_all(&tmp);
            return Err(io_err(dir)(e).into());
        }
        if let Err(e) = fs::rename(&tmp, dir) {
            // Put the old case back.
            let _ = fs::rename(&old, dir);
            let _ = fs::remove_dir_all(&tmp);
            return Err(io_err(dir)(e).into());
        }
        fs::remove_dir_all(&old).map_err(io_err(&old))?;
    } else {
        if dir.exists() {
            // Empty (checked): rename(2) does not replace a directory on every system.
            fs::remove_dir(dir).map_err(io_err(dir))?;
        }
        if let Err(e) = fs::rename(&tmp, dir) {
            let _ = fs::remove_dir_all(&tmp);
            return Err(io_err(dir)(e).into());
        }
    }
    Ok(replaced)
}

fn split(dir: &Path) -> Result<(PathBuf, String), CaseDirError> {
    let parent = match dir.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = dir
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .ok_or_else(|| CaseDirError::Name {
            path: dir.to_path_buf(),
            message: "not a directory name".into(),
        })?;
    Ok((parent, name))
}

/// Whether `dir` is there to be replaced (`Ok(true)`), absent or empty (`Ok(false)`), or
/// must not be touched (the error says why).
pub fn check_replaceable(dir: &Path, force: bool) -> Result<bool, CaseDirError> {
    if !dir.exists() {
        return Ok(false);
    }
    if !dir.is_dir() {
        return Err(CaseDirError::Name {
            path: dir.to_path_buf(),
            message: "exists and is not a directory".into(),
        });
    }
    let empty = fs::read_dir(dir).map_err(io_err(dir))?.next().is_none();
    if empty {
        return Ok(false);
    }
    if !force {
        return Err(CaseDirError::Exists(dir.to_path_buf()));
    }
    let written = read_manifest(dir)?.ok_or_else(|| CaseDirError::NotFoamfit(dir.to_path_buf()))?;
    let mut foreign = Vec::new();
    let products = RunProducts::of(dir);
    walk(dir, Path::new(""), &mut |rel, is_dir| {
        let s = rel.to_string_lossy().into_owned();
        if is_dir {
            // A directory is foreign only through what is in it; a run product as a whole
            // (a time directory, processor0) is not descended into.
            if products.is_product(rel) {
                return Walk::Skip;
            }
            return Walk::Descend;
        }
        if !(written.contains(&s) || s == MANIFEST || products.is_product(rel)) {
            foreign.push(s);
        }
        Walk::Descend
    })?;
    if !foreign.is_empty() {
        foreign.sort();
        let more = foreign.len().saturating_sub(5);
        foreign.truncate(5);
        return Err(CaseDirError::Foreign {
            dir: dir.to_path_buf(),
            foreign,
            more,
        });
    }
    Ok(true)
}

enum Walk {
    Descend,
    Skip,
}

/// Visits every entry under `root/rel` (files and directories, relative paths); symbolic
/// links are reported as files and not followed.
fn walk(
    root: &Path,
    rel: &Path,
    visit: &mut dyn FnMut(&Path, bool) -> Walk,
) -> Result<(), CaseDirError> {
    let here = root.join(rel);
    for entry in fs::read_dir(&here).map_err(io_err(&here))? {
        let entry = entry.map_err(io_err(&here))?;
        let r = rel.join(entry.file_name());
        let ty = entry.file_type().map_err(io_err(&entry.path()))?;
        if ty.is_dir() {
            if let Walk::Descend = visit(&r, true) {
                walk(root, &r, visit)?;
            }
        } else {
            visit(&r, false);
        }
    }
    Ok(())
}

fn write_manifest(dir: &Path) -> Result<(), CaseDirError> {
    let mut files = Vec::new();
    walk(dir, Path::new(""), &mut |rel, is_dir| {
        if !is_dir {
            files.push(rel.to_string_lossy().into_owned());
        }
        Walk::Descend
    })?;
    files.sort();
    let mut text = String::from(
        "# Files written by `foamfit prepare` (relative to the case): `--force` replaces the\n\
         # case only if everything else in it was made by OpenFOAM or `foamfit run`.\n",
    );
    for f in files {
        text.push_str(&f);
        text.push('\n');
    }
    let path = dir.join(MANIFEST);
    fs::write(&path, text).map_err(io_err(&path))
}

/// The manifest's paths, None if the case has none.
pub fn read_manifest(dir: &Path) -> Result<Option<BTreeSet<String>>, CaseDirError> {
    let path = dir.join(MANIFEST);
    if !path.is_file() {
        return Ok(None);
    }
    let text = fs::read_to_string(&path).map_err(io_err(&path))?;
    Ok(Some(
        text.lines()
            .map(str::trim)
            .filter(|l| !l.is_empty() && !l.starts_with('#'))
            .map(str::to_string)
            .collect(),
    ))
}

/// What OpenFOAM and `foamfit run` write into a case (relative paths).
pub struct RunProducts {
    /// The function objects of `system/controlDict` (their `postProcessing/<name>`).
    function_objects: BTreeSet<String>,
    /// The controlDict's `application`, whose log is a run product too.
    application: Option<String>,
}

impl RunProducts {
    /// The products of the case `dir` (its controlDict read if it parses; otherwise no
    /// function-object output counts as a product).
    pub fn of(dir: &Path) -> RunProducts {
        let mut function_objects = BTreeSet::new();
        let mut application = None;
        if let Ok(d) = read_dict(&dir.join("system").join("controlDict")) {
            application = d.body.get_word("application").map(str::to_string);
            if let Some(f) = d.body.get_dict("functions") {
                for e in &f.entries {
                    if let EntryValue::Dict(_) = &e.value {
                        function_objects.insert(e.key.clone());
                    }
                }
            }
        }
        RunProducts {
            function_objects,
            application,
        }
    }

    /// Whether `rel` (a path relative to the case) is something a run produces.
    pub fn is_product(&self, rel: &Path) -> bool {
        let parts: Vec<String> = rel
            .components()
            .map(|c| c.as_os_str().to_string_lossy().into_owned())
            .collect();
        match parts.as_slice() {
            [] => false,
            [top, rest @ ..] => {
                if let Some(t) = time_name(top) {
                    // Time 0 is the writer's; writeCellCentres adds its fields there.
                    return t > 0.0
                        || matches!(rest, [f] if CELL_CENTRE_FIELDS.contains(&f.as_str()));
                }
                if is_processor_dir(top) {
                    return true;
                }
                match (top.as_str(), rest) {
                    ("postProcessing", [fo, ..]) => self.function_objects.contains(fo),
                    ("constant", [poly, ..]) => poly == "polyMesh",
                    ("dynamicCode", _) => true,
                    (name, []) => self.is_log(name) || RUN_FILES.contains(&name),
                    _ => false,
                }
            }
        }
    }

    fn is_log(&self, name: &str) -> bool {
        let Some(rest) = name.strip_prefix("log.") else {
            return false;
        };
        // `log.<tool>` or `log.<tool>.<n>` (restarted runs).
        let tool = match rest.rsplit_once('.') {
            Some((t, n)) if n.chars().all(|c| c.is_ascii_digit()) && !n.is_empty() => t,
            _ => rest,
        };
        TOOLS.contains(&tool) || self.application.as_deref() == Some(tool)
    }
}

/// A time directory's time (OpenFOAM's names: numbers), None for other names.
fn time_name(name: &str) -> Option<f64> {
    if !name.starts_with(|c: char| c.is_ascii_digit()) {
        return None;
    }
    name.parse::<f64>().ok().filter(|t| t.is_finite())
}

fn is_processor_dir(name: &str) -> bool {
    name.strip_prefix("processor")
        .is_some_and(|n| !n.is_empty() && n.chars().all(|c| c.is_ascii_digit()))
}

/// Removes what an earlier run left in `dir` ([`RunProducts`]: time directories after 0,
/// `processor*`, the function objects' `postProcessing/<name>`, the tools' logs, foamfit's
/// run record and sanity report); everything else stays. Returns the removed paths.
/// `constant/polyMesh` and `0/C` stay (blockMesh and writeCellCentres rewrite them).
pub fn clean_run_products(dir: &Path) -> Result<Vec<PathBuf>, CaseDirError> {
    let products = RunProducts::of(dir);
    let mut removed = Vec::new();
    for entry in fs::read_dir(dir).map_err(io_err(dir))? {
        let entry = entry.map_err(io_err(dir))?;
        let name = entry.file_name().to_string_lossy().into_owned();
        let path = entry.path();
        let ty = entry.file_type().map_err(io_err(&path))?;
        if ty.is_dir() {
            let whole = time_name(&name).is_some_and(|t| t > 0.0) || is_processor_dir(&name);
            if whole {
                fs::remove_dir_all(&path).map_err(io_err(&path))?;
                removed.push(path);
            } else if name == "postProcessing" {
                for fo in fs::read_dir(&path).map_err(io_err(&path))? {
                    let fo = fo.map_err(io_err(&path))?;
                    let fo_name = fo.file_name().to_string_lossy().into_owned();
                    if products.function_objects.contains(&fo_name) {
                        let p = fo.path();
                        if p.is_dir() {
                            fs::remove_dir_all(&p).map_err(io_err(&p))?;
                        } else {
                            fs::remove_file(&p).map_err(io_err(&p))?;
                        }
                        removed.push(p);
                    }
                }
                // Left in place when a user's file is in it.
                if fs::read_dir(&path).map_err(io_err(&path))?.next().is_none() {
                    fs::remove_dir(&path).map_err(io_err(&path))?;
                }
            }
        } else if products.is_log(&name) || RUN_FILES.contains(&name.as_str()) {
            fs::remove_file(&path).map_err(io_err(&path))?;
            removed.push(path);
        }
    }
    removed.sort();
    Ok(removed)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug)]
    enum TestError {
        Dir(CaseDirError),
        Fill,
    }

    impl From<CaseDirError> for TestError {
        fn from(e: CaseDirError) -> Self {
            TestError::Dir(e)
        }
    }

    const CONTROL: &str = "FoamFile { version 2.0; format ascii; class dictionary; object controlDict; }\n\
                           application interFoam;\n\
                           functions { samples { type sets; } fiberOrientation1 { type fiberOrientation; } }\n";

    fn fill(root: &Path) -> Result<(), TestError> {
        fs::create_dir_all(root.join("system")).unwrap();
        fs::create_dir_all(root.join("0")).unwrap();
        fs::write(root.join("system/controlDict"), CONTROL).unwrap();
        fs::write(root.join("0/U"), "u").unwrap();
        Ok(())
    }

    fn simulate_run(dir: &Path) {
        for d in [
            "0.5",
            "processor0/0.5",
            "postProcessing/samples/0.5",
            "constant/polyMesh",
        ] {
            fs::create_dir_all(dir.join(d)).unwrap();
        }
        for f in [
            "0.5/A",
            "processor0/0.5/A",
            "postProcessing/samples/0.5/line.xy",
            "constant/polyMesh/points",
            "0/C",
            "log.blockMesh",
            "log.interFoam",
            "log.interFoam.1",
            "foamfit-run.toml",
            "sanity.toml",
        ] {
            fs::write(dir.join(f), "x").unwrap();
        }
    }

    #[test]
    fn writes_a_manifest_and_replaces_a_run_case_with_force_only() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("case");
        assert!(!write_case_dir(&dir, false, fill).unwrap());
        let manifest = read_manifest(&dir).unwrap().unwrap();
        assert!(manifest.contains("system/controlDict") && manifest.contains("0/U"));
        simulate_run(&dir);
        // Without force: refused, nothing touched.
        let e = write_case_dir(&dir, false, fill).unwrap_err();
        assert!(
            matches!(e, TestError::Dir(CaseDirError::Exists(_))),
            "{e:?}"
        );
        assert!(dir.join("0.5/A").is_file());
        // With force: replaced, the run's products gone with the old case.
        assert!(write_case_dir(&dir, true, fill).unwrap());
        assert!(dir.join("0/U").is_file() && !dir.join("0.5").exists());
        assert!(!dir.join("log.interFoam").exists());
        // No temporary or old directories left beside it.
        let left: Vec<_> = fs::read_dir(tmp.path()).unwrap().collect();
        assert_eq!(left.len(), 1);
    }

    #[test]
    fn refuses_to_replace_what_foamfit_did_not_write() {
        let tmp = tempfile::tempdir().unwrap();
        // A directory with a controlDict but no manifest (a user's case, or Documents).
        let user = tmp.path().join("user");
        fill(&user).unwrap();
        fs::write(user.join("2025.pdf"), "x").unwrap();
        let e = write_case_dir(&user, true, fill).unwrap_err();
        assert!(
            matches!(e, TestError::Dir(CaseDirError::NotFoamfit(_))),
            "{e:?}"
        );
        assert!(user.join("2025.pdf").is_file());
        // A foamfit case with a user's files in it: refused, and the error names them.
        let dir = tmp.path().join("case");
        write_case_dir(&dir, false, fill).unwrap();
        simulate_run(&dir);
        fs::write(dir.join("notes"), "mine").unwrap();
        fs::write(dir.join("log.important"), "mine").unwrap();
        fs::write(dir.join("postProcessing/mine.csv"), "mine").unwrap();
        fs::create_dir_all(dir.join("0.5/extra")).unwrap();
        let e = write_case_dir(&dir, true, fill).unwrap_err();
        let TestError::Dir(CaseDirError::Foreign { foreign, more, .. }) = &e else {
            panic!("{e:?}");
        };
        assert_eq!(
            foreign,
            &["log.important", "notes", "postProcessing/mine.csv"],
            "{e:?}"
        );
        assert_eq!(*more, 0);
        assert!(dir.join("notes").is_file() && dir.join("0.5/A").is_file());
    }

    #[test]
    fn a_failed_write_leaves_the_old_case_untouched() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("case");
        write_case_dir(&dir, false, fill).unwrap();
        simulate_run(&dir);
        let e = write_case_dir(&dir, true, |root: &Path| {
            fs::write(root.join("half"), "x").unwrap();
            Err::<(), _>(TestError::Fill)
        })
        .unwrap_err();
        assert!(matches!(e, TestError::Fill));
        assert!(dir.join("0.5/A").is_file() && dir.join("system/controlDict").is_file());
        assert!(!dir.join("half").exists());
        assert_eq!(fs::read_dir(tmp.path()).unwrap().count(), 1);
    }

    #[test]
    fn clean_removes_run_products_only() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("case");
        write_case_dir(&dir, false, fill).unwrap();
        simulate_run(&dir);
        fs::write(dir.join("notes"), "mine").unwrap();
        fs::write(dir.join("log.important"), "mine").unwrap();
        fs::write(dir.join("postProcessing/mine.csv"), "mine").unwrap();
        let removed = clean_run_products(&dir).unwrap();
        let names: Vec<String> = removed
            .iter()
            .map(|p| p.strip_prefix(&dir).unwrap().to_string_lossy().into_owned())
            .collect();
        assert_eq!(
            names,
            [
                "0.5",
                "foamfit-run.toml",
                "log.blockMesh",
                "log.interFoam",
                "log.interFoam.1",
                "postProcessing/samples",
                "processor0",
                "sanity.toml"
            ]
        );
        for kept in [
            "notes",
            "log.important",
            "postProcessing/mine.csv",
            "0/U",
            "0/C",
        ] {
            assert!(dir.join(kept).exists(), "{kept}");
        }
    }

    #[test]
    fn time_and_processor_names() {
        assert_eq!(time_name("0.60642722"), Some(0.60642722));
        assert_eq!(time_name("1e-05"), Some(1e-5));
        assert_eq!(time_name("constant"), None);
        assert_eq!(time_name("inf"), None);
        assert!(is_processor_dir("processor12") && !is_processor_dir("processors"));
        assert!(!is_processor_dir("processor"));
    }
}
