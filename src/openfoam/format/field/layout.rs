//! A case's layout: the mesh's cell count, the time and `processorN` directories.

use std::fs;
use std::path::{Path, PathBuf};

use crate::openfoam::format::error::{FoamError, Loc};
use crate::openfoam::format::field::files::{parsed_path, read_dict};
use crate::openfoam::format::field::read_label_list;
use crate::openfoam::format::parse::TokenKind;

/// Number of cells of the mesh in `case/constant/polyMesh` (from the `owner` file's
/// `note "... nCells:N ..."`, else the largest cell label in `owner`/`neighbour` + 1).
pub fn mesh_n_cells(case: &Path) -> Result<usize, FoamError> {
    let mesh = case.join("constant").join("polyMesh");
    let owner = mesh.join("owner");
    let parsed = read_dict(&owner)?;
    let note_cells = parsed
        .header
        .as_ref()
        .and_then(|h| h.note.as_deref())
        .and_then(|note| note.split("nCells:").nth(1))
        .and_then(|r| r.split(|c: char| !c.is_ascii_digit()).next())
        .and_then(|d| d.parse::<usize>().ok());
    let owner_labels = match parsed.body.get_tokens("") {
        Some([t]) => match &t.kind {
            TokenKind::Labels(l) => Some(l),
            _ => None,
        },
        _ => None,
    };
    if let Some(n) = note_cells {
        // Every cell owns at least one face: a note of more cells than faces is garbage
        // (and would size a uniform field's expansion).
        let faces = owner_labels.map_or(0, |l| l.len());
        if n > faces {
            return Err(FoamError::Invalid {
                path: parsed_path(&owner),
                loc: Loc {
                    line: Some(1),
                    offset: 0,
                },
                entry: "FoamFile/note".into(),
                msg: format!("nCells:{n} but the file has only {faces} faces"),
            });
        }
        return Ok(n);
    }
    let mut max = -1i64;
    if let Some(l) = owner_labels {
        max = l.iter().copied().max().unwrap_or(-1);
    }
    if let Ok(nb) = read_label_list(&mesh.join("neighbour")) {
        max = max.max(nb.into_iter().max().unwrap_or(-1));
    }
    usize::try_from(max + 1).map_err(|_| FoamError::Invalid {
        path: parsed_path(&owner),
        loc: Loc {
            line: Some(1),
            offset: 0,
        },
        entry: "(top level)".into(),
        msg: "no cells".into(),
    })
}

/// The numeric time directories of `case` (`0`, `0.5`, `1e-05`, ...), sorted by time.
/// Non-numeric names (`constant`, `system`, `0.orig`, `processor0`) are skipped.
pub fn time_dirs(case: &Path) -> Result<Vec<(f64, PathBuf)>, FoamError> {
    let mut out = Vec::new();
    let rd = fs::read_dir(case).map_err(|e| FoamError::io(case, e))?;
    for entry in rd {
        let entry = entry.map_err(|e| FoamError::io(case, e))?;
        let name = entry.file_name();
        let Some(name) = name.to_str() else { continue };
        let numeric = name
            .bytes()
            .all(|b| b.is_ascii_digit() || b"+-.eE".contains(&b));
        let Some(t) = numeric
            .then(|| name.parse::<f64>().ok())
            .flatten()
            .filter(|t| t.is_finite())
        else {
            continue;
        };
        if entry.path().is_dir() {
            out.push((t, entry.path()));
        }
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    Ok(out)
}

/// [`time_dirs`] without time 0.
pub fn time_dirs_nonzero(case: &Path) -> Result<Vec<(f64, PathBuf)>, FoamError> {
    Ok(time_dirs(case)?
        .into_iter()
        .filter(|(t, _)| *t != 0.0)
        .collect())
}

/// The write times after 0 in `dir` (what a run wrote; 0 holds the initial fields),
/// ascending, with their directory names.
pub fn times_after_zero(dir: &Path) -> Result<Vec<(f64, String)>, FoamError> {
    Ok(time_dirs(dir)?
        .into_iter()
        .filter(|(t, _)| *t > 0.0)
        .map(|(t, p)| {
            let name = p
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            (t, name)
        })
        .collect())
}

/// The write times after 0 of `case` ([`times_after_zero`]): the case's own, else those
/// of its first processor directory (a decomposed case not reconstructed; every
/// processor writes the same times).
pub fn result_times(case: &Path) -> Result<Vec<(f64, String)>, FoamError> {
    let times = times_after_zero(case)?;
    if !times.is_empty() {
        return Ok(times);
    }
    match processor_dirs(case)?.first() {
        Some(p0) => times_after_zero(p0),
        None => Ok(times),
    }
}

/// The `processorN` directories of a decomposed case, sorted by N.
pub fn processor_dirs(case: &Path) -> Result<Vec<PathBuf>, FoamError> {
    let mut out = Vec::new();
    let rd = fs::read_dir(case).map_err(|e| FoamError::io(case, e))?;
    for entry in rd {
        let entry = entry.map_err(|e| FoamError::io(case, e))?;
        let name = entry.file_name();
        let Some(n) = name
            .to_str()
            .and_then(|s| s.strip_prefix("processor"))
            .and_then(|s| s.parse::<usize>().ok())
        else {
            continue;
        };
        if entry.path().is_dir() {
            out.push((n, entry.path()));
        }
    }
    out.sort_by_key(|(n, _)| *n);
    Ok(out.into_iter().map(|(_, p)| p).collect())
}
