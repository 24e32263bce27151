//! The error type of the OpenFOAM readers and writers.

use std::fmt;
use std::io;
use std::path::PathBuf;

/// Where in a file something went wrong.
///
/// `offset` is the byte offset from the start of the file's (decompressed) content. `line`
/// (1-based) is given for ASCII files, and for binary files only before their first raw
/// data block (raw bytes make line numbers meaningless after it).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Loc {
    /// 1-based line number, when meaningful.
    pub line: Option<usize>,
    /// Byte offset from the start of the (decompressed) content.
    pub offset: usize,
}

impl fmt::Display for Loc {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line {
            Some(line) => write!(f, "line {line} (byte {})", self.offset),
            None => write!(f, "byte offset {}", self.offset),
        }
    }
}

/// Errors of the OpenFOAM readers and writers. Every variant names the file; those found
/// while parsing also give the location ([`Loc`]) and the entry (a `/`-separated keyword
/// path such as `boundaryField/inlet/value`).
#[derive(Debug, thiserror::Error)]
pub enum FoamError {
    /// The file (or directory) could not be read or written.
    #[error("{}: {source}", .path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: io::Error,
    },
    /// The content looked gzip-compressed but could not be decompressed.
    #[error("{}: bad gzip data: {source}", .path.display())]
    Gzip {
        path: PathBuf,
        #[source]
        source: io::Error,
    },
    /// The file ends before the entry (list, dictionary, comment, ...) is complete.
    #[error("{}: {loc}: {entry}: file ends early: {msg}", .path.display())]
    Truncated {
        path: PathBuf,
        loc: Loc,
        entry: String,
        msg: String,
    },
    /// A syntax error: an unexpected token or character.
    #[error("{}: {loc}: {entry}: {msg}", .path.display())]
    Syntax {
        path: PathBuf,
        loc: Loc,
        entry: String,
        msg: String,
    },
    /// A number was expected but the text is not one.
    #[error("{}: {loc}: {entry}: bad number '{text}'", .path.display())]
    BadNumber {
        path: PathBuf,
        loc: Loc,
        entry: String,
        text: String,
    },
    /// A list (or a tuple) does not have the declared or required number of elements.
    #[error("{}: {loc}: {entry}: {what}: {expected} expected, {found} found", .path.display())]
    LengthMismatch {
        path: PathBuf,
        loc: Loc,
        entry: String,
        /// What was counted ("list elements", "components of element 3", ...).
        what: String,
        expected: usize,
        found: usize,
    },
    /// Valid OpenFOAM that this reader does not support (format, arch, element type, ...).
    #[error("{}: {loc}: {entry}: unsupported {what}", .path.display())]
    Unsupported {
        path: PathBuf,
        loc: Loc,
        entry: String,
        what: String,
    },
    /// The file's `FoamFile` class is not the one asked for.
    #[error("{}: {loc}: wrong class: expected {expected}, found {found}", .path.display())]
    WrongClass {
        path: PathBuf,
        loc: Loc,
        expected: String,
        found: String,
    },
    /// A required entry is missing.
    #[error("{}: missing entry '{entry}'", .path.display())]
    MissingEntry { path: PathBuf, entry: String },
    /// An entry is present and well-formed but its value is not acceptable here.
    #[error("{}: {loc}: {entry}: {msg}", .path.display())]
    Invalid {
        path: PathBuf,
        loc: Loc,
        entry: String,
        msg: String,
    },
    /// A decomposed case whose processor directories do not fit together.
    #[error("{}: decomposed case: {msg}", .path.display())]
    Decomposition { path: PathBuf, msg: String },
    /// A dictionary could not be written (e.g. a non-finite number).
    #[error("{}: cannot write entry '{entry}': {msg}", .path.display())]
    Write {
        path: PathBuf,
        entry: String,
        msg: String,
    },
}

impl FoamError {
    /// The file the error is about.
    pub fn path(&self) -> &std::path::Path {
        match self {
            FoamError::Io { path, .. }
            | FoamError::Gzip { path, .. }
            | FoamError::Truncated { path, .. }
            | FoamError::Syntax { path, .. }
            | FoamError::BadNumber { path, .. }
            | FoamError::LengthMismatch { path, .. }
            | FoamError::Unsupported { path, .. }
            | FoamError::WrongClass { path, .. }
            | FoamError::MissingEntry { path, .. }
            | FoamError::Invalid { path, .. }
            | FoamError::Decomposition { path, .. }
            | FoamError::Write { path, .. } => path,
        }
    }

    /// The location in the file, for errors found while parsing.
    pub fn loc(&self) -> Option<Loc> {
        match self {
            FoamError::Truncated { loc, .. }
            | FoamError::Syntax { loc, .. }
            | FoamError::BadNumber { loc, .. }
            | FoamError::LengthMismatch { loc, .. }
            | FoamError::Unsupported { loc, .. }
            | FoamError::WrongClass { loc, .. }
            | FoamError::Invalid { loc, .. } => Some(*loc),
            _ => None,
        }
    }

    pub(crate) fn io(path: impl Into<PathBuf>, source: io::Error) -> Self {
        FoamError::Io {
            path: path.into(),
            source,
        }
    }
}
