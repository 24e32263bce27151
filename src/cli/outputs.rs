//! Output paths checked before a command does its work, so a bad `--plot` or `--out`
//! fails at once and nothing is written (not after a long solve or fit, and not after
//! another output has already replaced a good file).

use anyhow::{bail, Result};
use std::path::Path;

/// What an output may be.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// Any file (CSV, TOML).
    File,
    /// A plot: `.png` or `.svg`.
    Plot,
}

/// Checks that `path` can be written as `flag`: not a directory, its directory exists,
/// and for a plot the extension is `.png` or `.svg`.
pub fn check(flag: &str, path: &Path, kind: Kind) -> Result<()> {
    if kind == Kind::Plot {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        if !matches!(ext.as_deref(), Some("png") | Some("svg")) {
            bail!(
                "{flag} {}: the extension must be .png or .svg",
                path.display()
            );
        }
    }
    if path.is_dir() {
        bail!("{flag} {}: is a directory, not a file", path.display());
    }
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    if !dir.is_dir() {
        bail!(
            "{flag} {}: the directory {} does not exist",
            path.display(),
            dir.display()
        );
    }
    let meta = std::fs::metadata(dir)?;
    if meta.permissions().readonly() {
        bail!(
            "{flag} {}: the directory {} is read-only",
            path.display(),
            dir.display()
        );
    }
    Ok(())
}

/// [`check`] of every `(flag, path, kind)` that is given.
pub fn check_all(outputs: &[(&str, Option<&Path>, Kind)]) -> Result<()> {
    for (flag, path, kind) in outputs {
        if let Some(p) = path {
            check(flag, p, *kind)?;
        }
    }
    Ok(())
}
