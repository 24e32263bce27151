//! Reading files: bytes (a `.gz` sibling and gzip content found, inflation bounded),
//! any OpenFOAM file as a parsed tree, field files (with the mesh's size bounding
//! compact lists when the case is known).

use std::fs;
use std::io::Read;
use std::path::{Path, PathBuf};

use crate::openfoam::format::error::FoamError;
use crate::openfoam::format::field::{field_from_parsed, Field};
use crate::openfoam::format::parse::{self, Parsed};

/// Largest decompressed size of a gzip-compressed OpenFOAM file, in bytes: an ASCII
/// symmTensor field of 20 million cells is about 2 GB; a "gzip bomb" (a few kB that
/// inflate to many GB) stops here instead of exhausting memory.
pub const MAX_DECOMPRESSED_BYTES: u64 = 4 << 30;

/// Reads the bytes of `path`, or of `path.gz` when `path` does not exist, decompressing
/// gzip content (recognised by its magic bytes). Returns the path actually read.
pub fn read_bytes(path: &Path) -> Result<(PathBuf, Vec<u8>), FoamError> {
    read_bytes_limited(path, MAX_DECOMPRESSED_BYTES)
}

/// [`read_bytes`] with gzip content refused once it inflates beyond `max_inflated` bytes
/// (memory stays bounded by it).
pub fn read_bytes_limited(path: &Path, max_inflated: u64) -> Result<(PathBuf, Vec<u8>), FoamError> {
    let actual = if !path.exists() {
        let gz = gz_path(path);
        if gz.exists() {
            gz
        } else {
            path.to_path_buf()
        }
    } else {
        path.to_path_buf()
    };
    let raw = fs::read(&actual).map_err(|e| FoamError::io(&actual, e))?;
    if raw.starts_with(&[0x1f, 0x8b]) {
        let mut out = Vec::new();
        flate2::read::MultiGzDecoder::new(raw.as_slice())
            .take(max_inflated.saturating_add(1))
            .read_to_end(&mut out)
            .map_err(|source| FoamError::Gzip {
                path: actual.clone(),
                source,
            })?;
        if out.len() as u64 > max_inflated {
            return Err(FoamError::Gzip {
                path: actual,
                source: std::io::Error::new(
                    std::io::ErrorKind::InvalidData,
                    format!(
                        "inflates to more than {max_inflated} bytes ({} compressed): refused",
                        raw.len()
                    ),
                ),
            });
        }
        Ok((actual, out))
    } else if actual.extension().is_some_and(|e| e == "gz") {
        Err(FoamError::Gzip {
            path: actual,
            source: std::io::Error::new(std::io::ErrorKind::InvalidData, "not gzip data"),
        })
    } else {
        Ok((actual, raw))
    }
}

pub(super) fn gz_path(path: &Path) -> PathBuf {
    let mut s = path.as_os_str().to_os_string();
    s.push(".gz");
    PathBuf::from(s)
}

/// Parses any OpenFOAM file (dictionary, field, label list) into a generic tree.
pub fn read_dict(path: &Path) -> Result<Parsed, FoamError> {
    let (actual, bytes) = read_bytes(path)?;
    parse::parse_bytes(&actual, &bytes)
}

/// Reads a field file (`path`, or `path.gz`).
pub fn read_field(path: &Path) -> Result<Field, FoamError> {
    let (actual, bytes) = read_bytes(path)?;
    field_from_bytes(&actual, &bytes)
}

/// Parses a field from in-memory (decompressed) content; `path` is used in errors.
pub fn field_from_bytes(path: &Path, bytes: &[u8]) -> Result<Field, FoamError> {
    field_from_bytes_capped(path, bytes, None)
}

/// [`field_from_bytes`] with the mesh's size bounding compact lists
/// ([`parse::parse_bytes_capped`]).
pub fn field_from_bytes_capped(
    path: &Path,
    bytes: &[u8],
    mesh_elements: Option<usize>,
) -> Result<Field, FoamError> {
    let parsed = parse::parse_bytes_capped(path, bytes, mesh_elements)?;
    field_from_parsed(path, &parsed)
}

/// [`read_field`] of a field of the mesh in `case` (its size bounds compact lists).
pub(super) fn read_field_of_mesh(path: &Path, case: &Path) -> Result<Field, FoamError> {
    let (actual, bytes) = read_bytes(path)?;
    field_from_bytes_capped(&actual, &bytes, mesh_size_hint(case))
}

/// The largest of `nPoints`, `nCells`, `nFaces` in the `note` of `case`'s
/// `constant/polyMesh/owner` header, read from the file's first 4 kB only, and at most
/// the owner file's size in bytes (it holds one label per face, so a forged note cannot
/// raise the bound beyond the input). `None` when unknown.
pub fn mesh_size_hint(case: &Path) -> Option<usize> {
    let owner = case.join("constant").join("polyMesh").join("owner");
    let file = fs::File::open(&owner).ok()?;
    let len = file.metadata().ok()?.len();
    let mut head = Vec::new();
    file.take(4096).read_to_end(&mut head).ok()?;
    let head = String::from_utf8_lossy(&head);
    let note = head.split("note").nth(1)?.split(';').next()?;
    let mut best: Option<usize> = None;
    for key in ["nPoints:", "nCells:", "nFaces:"] {
        if let Some(v) = note
            .split(key)
            .nth(1)
            .and_then(|r| r.split(|c: char| !c.is_ascii_digit()).next())
            .and_then(|d| d.parse::<usize>().ok())
        {
            best = Some(best.map_or(v, |b| b.max(v)));
        }
    }
    best.map(|b| b.min(usize::try_from(len).unwrap_or(usize::MAX)))
}

pub(super) fn parsed_path(path: &Path) -> PathBuf {
    if path.exists() {
        path.to_path_buf()
    } else {
        gz_path(path)
    }
}
