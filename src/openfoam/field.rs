//! Reading OpenFOAM geometric fields (`vol*Field`, also `surface*Field`/`point*Field`),
//! cell centres, label lists and time directories, serial or decomposed.
//!
//! Formats: ASCII and binary (`arch "LSB;label=32|64;scalar=32|64"`), optionally gzip
//! compressed (detected by the gzip magic bytes; `read_field("0/A")` also finds `0/A.gz`).
//! Values: `uniform v`, `nonuniform List<T> N (...)`, the compact `N{v}`, binary
//! `N(raw)`. The boundaryField gives each patch's name, `type` and `value` if present.
//!
//! Component order is OpenFOAM's: vector `x y z`, symmTensor `xx xy xz yy yz zz`, tensor
//! `xx xy xz yx yy yz zx zy zz`, sphericalTensor `ii`.

use std::fs;
use std::io::Read;
use std::path::{Path, PathBuf};

use super::error::{FoamError, Loc};
use super::parse::{self, DictEntry, EntryValue, FoamDict, Format, Parsed, TokenKind};
pub use super::value::{FieldClass, FieldValues, Geometry, ValueKind};

/// One entry of a field's `boundaryField`. `name` may be a pattern such as `".*"`
/// (quotes removed) when the file has one.
#[derive(Debug, Clone, PartialEq)]
pub struct Patch {
    pub name: String,
    /// The `type` entry (`fixedValue`, `zeroGradient`, `processor`, ...).
    pub patch_type: String,
    /// The `value` entry, when there is one.
    pub value: Option<FieldValues>,
}

/// A field file.
#[derive(Debug, Clone, PartialEq)]
pub struct Field {
    pub class: FieldClass,
    /// The header's `object` (the field name), or the file name without `.gz`.
    pub name: String,
    /// `dimensions` as written, normalised to `[a b c d e f g]`.
    pub dimensions: Option<String>,
    pub internal: FieldValues,
    pub boundary: Vec<Patch>,
    /// The file's format.
    pub format: Format,
    /// The file read.
    pub source: PathBuf,
    /// Where `internalField` is in the file.
    pub internal_loc: Loc,
    /// Where the header's `class` is in the file.
    pub class_loc: Loc,
}

impl Field {
    /// Number of cells of a non-uniform internal field; `None` if uniform.
    pub fn n_cells(&self) -> Option<usize> {
        self.internal.len()
    }

    /// The internal value of cell `i`; `None` out of range.
    pub fn cell(&self, i: usize) -> Option<&[f64]> {
        self.internal.cell(i)
    }

    /// The internal field for `n_cells` cells, flat row-major; an error when a
    /// non-uniform internal field has another size.
    pub fn expand(&self, n_cells: usize) -> Result<Vec<f64>, FoamError> {
        self.internal
            .expand(n_cells)
            .ok_or_else(|| FoamError::LengthMismatch {
                path: self.source.clone(),
                loc: self.internal_loc,
                entry: "internalField".into(),
                what: "cells".into(),
                expected: n_cells,
                found: self.n_cells().unwrap_or(0),
            })
    }

    /// The patch called `name` (exact name, not pattern matching).
    pub fn patch(&self, name: &str) -> Option<&Patch> {
        self.boundary.iter().find(|p| p.name == name)
    }

    /// The internal field as fixed-size rows; `n_cells` sizes a uniform field (an error
    /// if it is `None` then).
    pub fn rows<const N: usize>(&self, n_cells: Option<usize>) -> Result<Vec<[f64; N]>, FoamError> {
        let invalid = |msg: String| FoamError::Invalid {
            path: self.source.clone(),
            loc: self.internal_loc,
            entry: "internalField".into(),
            msg,
        };
        if self.internal.n_components() != N {
            return Err(invalid(format!(
                "values have {} components, {N} wanted",
                self.internal.n_components()
            )));
        }
        let n = match (self.n_cells(), n_cells) {
            (Some(n), _) => n,
            (None, Some(n)) => n,
            (None, None) => {
                return Err(invalid(
                    "uniform internalField and the mesh size is unknown".into(),
                ))
            }
        };
        let flat = self.expand(n)?;
        Ok(flat
            .chunks_exact(N)
            .map(|c| {
                let mut a = [0.0; N];
                a.copy_from_slice(c);
                a
            })
            .collect())
    }
}

/// Reads the bytes of `path`, or of `path.gz` when `path` does not exist, decompressing
/// gzip content (recognised by its magic bytes). Returns the path actually read.
pub fn read_bytes(path: &Path) -> Result<(PathBuf, Vec<u8>), FoamError> {
    read_bytes_limited(path, crate::limits::MAX_DECOMPRESSED_BYTES)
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

fn gz_path(path: &Path) -> PathBuf {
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
fn read_field_of_mesh(path: &Path, case: &Path) -> Result<Field, FoamError> {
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

fn field_from_parsed(path: &Path, parsed: &Parsed) -> Result<Field, FoamError> {
    let header = parsed
        .header
        .as_ref()
        .ok_or_else(|| FoamError::MissingEntry {
            path: path.to_path_buf(),
            entry: "FoamFile".into(),
        })?;
    let class_name = header
        .class
        .as_deref()
        .ok_or_else(|| FoamError::MissingEntry {
            path: path.to_path_buf(),
            entry: "FoamFile/class".into(),
        })?;
    let class = FieldClass::from_name(class_name).ok_or_else(|| FoamError::WrongClass {
        path: path.to_path_buf(),
        loc: header.loc,
        expected: "a vol/surface/point field class".into(),
        found: class_name.into(),
    })?;
    let body = &parsed.body;
    let name = header.object.clone().unwrap_or_else(|| {
        let f = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        f.strip_suffix(".gz").map(str::to_string).unwrap_or(f)
    });
    let dimensions = body.get_tokens("dimensions").map(dimension_string);
    let internal_entry = body
        .get("internalField")
        .ok_or_else(|| FoamError::MissingEntry {
            path: path.to_path_buf(),
            entry: "internalField".into(),
        })?;
    let internal = values_of(path, body, internal_entry, "internalField", class.kind)?;
    let bf = body
        .get("boundaryField")
        .ok_or_else(|| FoamError::MissingEntry {
            path: path.to_path_buf(),
            entry: "boundaryField".into(),
        })?;
    let EntryValue::Dict(bf_dict) = &bf.value else {
        return Err(FoamError::Invalid {
            path: path.to_path_buf(),
            loc: bf.loc,
            entry: "boundaryField".into(),
            msg: "must be a dictionary".into(),
        });
    };
    let mut boundary = Vec::new();
    for e in &bf_dict.entries {
        let entry_name = format!("boundaryField/{}", e.key);
        let EntryValue::Dict(pd) = &e.value else {
            // e.g. `$default;` macros: not a patch.
            continue;
        };
        let patch_type = pd
            .get_word("type")
            .ok_or_else(|| FoamError::MissingEntry {
                path: path.to_path_buf(),
                entry: format!("{entry_name}/type"),
            })?
            .to_string();
        let value = match pd.get("value") {
            Some(v) => Some(values_of(
                path,
                body,
                v,
                &format!("{entry_name}/value"),
                class.kind,
            )?),
            None => None,
        };
        boundary.push(Patch {
            name: e.key.clone(),
            patch_type,
            value,
        });
    }
    Ok(Field {
        class,
        name,
        dimensions,
        internal,
        boundary,
        format: header.format,
        source: path.to_path_buf(),
        internal_loc: internal_entry.loc,
        class_loc: header.loc,
    })
}

fn dimension_string(tokens: &[parse::Token]) -> String {
    let mut s = String::new();
    for t in tokens {
        let piece = match &t.kind {
            TokenKind::Punct(c) => c.to_string(),
            TokenKind::Int(i) => i.to_string(),
            TokenKind::Num(x) => x.to_string(),
            TokenKind::Word(w) | TokenKind::Str(w) => w.clone(),
            _ => continue,
        };
        let glue = !(s.is_empty() || s.ends_with('[') || piece == "]");
        if glue {
            s.push(' ');
        }
        s.push_str(&piece);
    }
    s
}

/// Interprets an entry as `uniform v` / `nonuniform List<T> ...` / `$macro` of `kind`.
fn values_of(
    path: &Path,
    top: &FoamDict,
    entry: &DictEntry,
    name: &str,
    kind: ValueKind,
) -> Result<FieldValues, FoamError> {
    let invalid = |loc: Loc, msg: String| FoamError::Invalid {
        path: path.to_path_buf(),
        loc,
        entry: name.to_string(),
        msg,
    };
    let EntryValue::Tokens(tokens) = &entry.value else {
        return Err(invalid(
            entry.loc,
            "expected a value, found a dictionary".into(),
        ));
    };
    match tokens.as_slice() {
        [t] => match &t.kind {
            TokenKind::Uniform(v) => {
                if v.len() != kind.n_components() {
                    return Err(FoamError::LengthMismatch {
                        path: path.to_path_buf(),
                        loc: t.loc,
                        entry: name.to_string(),
                        what: format!("components of a uniform {}", kind.type_name()),
                        expected: kind.n_components(),
                        found: v.len(),
                    });
                }
                Ok(FieldValues::Uniform(v.clone()))
            }
            TokenKind::Word(w) if w.starts_with('$') => {
                let target = w.trim_start_matches('$').trim_start_matches(':');
                match top.get(target) {
                    Some(e) if e.key != name && !matches!(e.value, EntryValue::Dict(_)) => {
                        values_of(path, top, e, name, kind)
                    }
                    _ => Err(invalid(t.loc, format!("cannot resolve '{w}'"))),
                }
            }
            _ => Err(invalid(t.loc, "expected 'uniform' or 'nonuniform'".into())),
        },
        [n, l, list] if matches!(&n.kind, TokenKind::Word(w) if w == "nonuniform") => {
            match (&l.kind, &list.kind) {
                (TokenKind::Word(_), TokenKind::List { kind: k, values }) => {
                    if *k != kind {
                        return Err(invalid(
                            l.loc,
                            format!(
                                "List<{}> where the class needs List<{}>",
                                k.type_name(),
                                kind.type_name()
                            ),
                        ));
                    }
                    Ok(values.clone())
                }
                (TokenKind::Word(w), _) => Err(FoamError::Unsupported {
                    path: path.to_path_buf(),
                    loc: l.loc,
                    entry: name.to_string(),
                    what: format!("list type '{w}'"),
                }),
                _ => Err(invalid(
                    l.loc,
                    "expected 'List<T>' after 'nonuniform'".into(),
                )),
            }
        }
        // `nonuniform 0()`: what decomposePar writes for a patch with no faces on a
        // processor (no `List<T>` word, so no element type: take the field's).
        [n, z, open, close]
            if matches!(&n.kind, TokenKind::Word(w) if w == "nonuniform")
                && matches!(z.kind, TokenKind::Int(0))
                && matches!(open.kind, TokenKind::Punct('('))
                && matches!(close.kind, TokenKind::Punct(')')) =>
        {
            Ok(FieldValues::NonUniform {
                n_components: kind.n_components(),
                data: Vec::new(),
            })
        }
        [] => Err(invalid(entry.loc, "empty value".into())),
        [t, ..] => Err(invalid(
            t.loc,
            "expected 'uniform <value>' or 'nonuniform List<T> N (...)'".into(),
        )),
    }
}

fn expect_kind(field: &Field, kind: ValueKind) -> Result<(), FoamError> {
    if field.class.kind != kind || field.class.geometry != Geometry::Vol {
        return Err(FoamError::WrongClass {
            path: field.source.clone(),
            loc: field.class_loc,
            expected: FieldClass::vol(kind).name(),
            found: field.class.name(),
        });
    }
    Ok(())
}

/// Reads a vol field of `kind` as rows; a uniform internal field is sized by the mesh
/// (`<time>/../constant/polyMesh/owner` relative to the file).
fn read_rows<const N: usize>(path: &Path, kind: ValueKind) -> Result<Vec<[f64; N]>, FoamError> {
    let f = read_field(path)?;
    expect_kind(&f, kind)?;
    let n = if f.n_cells().is_none() {
        let case = path
            .parent()
            .and_then(Path::parent)
            .ok_or_else(|| FoamError::Invalid {
                path: f.source.clone(),
                loc: f.internal_loc,
                entry: "internalField".into(),
                msg: "uniform internalField and no case directory to size it".into(),
            })?;
        Some(mesh_n_cells(case)?)
    } else {
        None
    };
    f.rows::<N>(n)
}

/// Reads a `volSymmTensorField` (e.g. the orientation tensor `A`) as
/// `[xx, xy, xz, yy, yz, zz]` per cell. Errors on any other class.
pub fn read_symm_tensor_field(path: &Path) -> Result<Vec<[f64; 6]>, FoamError> {
    read_rows::<6>(path, ValueKind::SymmTensor)
}

/// Reads a `volVectorField` as `[x, y, z]` per cell.
pub fn read_vector_field(path: &Path) -> Result<Vec<[f64; 3]>, FoamError> {
    read_rows::<3>(path, ValueKind::Vector)
}

/// Reads a `volScalarField`, one value per cell.
pub fn read_scalar_field(path: &Path) -> Result<Vec<f64>, FoamError> {
    Ok(read_rows::<1>(path, ValueKind::Scalar)?
        .into_iter()
        .map(|[x]| x)
        .collect())
}

/// Reads a `volTensorField` as `[xx, xy, xz, yx, yy, yz, zx, zy, zz]` per cell.
pub fn read_tensor_field(path: &Path) -> Result<Vec<[f64; 9]>, FoamError> {
    read_rows::<9>(path, ValueKind::Tensor)
}

/// Reads the cell centres written by `postProcess -func writeCellCentres` (the `C`
/// volVectorField): `path` is the `C` file, e.g. `case/0/C`.
pub fn read_cell_centres(path: &Path) -> Result<Vec<[f64; 3]>, FoamError> {
    read_vector_field(path)
}

/// Reads a `labelList` file (e.g. `cellProcAddressing`, `owner`), ASCII or binary.
pub fn read_label_list(path: &Path) -> Result<Vec<i64>, FoamError> {
    let parsed = read_dict(path)?;
    let actual = parsed_path(path);
    let class = parsed.header.as_ref().and_then(|h| h.class.clone());
    if class.as_deref() != Some("labelList") {
        return Err(FoamError::WrongClass {
            path: actual,
            loc: parsed.header.as_ref().map(|h| h.loc).unwrap_or(Loc {
                line: Some(1),
                offset: 0,
            }),
            expected: "labelList".into(),
            found: class.unwrap_or_else(|| "(no FoamFile header)".into()),
        });
    }
    match parsed.body.get_tokens("") {
        Some([t]) => match &t.kind {
            TokenKind::Labels(l) => Ok(l.clone()),
            _ => Err(FoamError::MissingEntry {
                path: actual,
                entry: "label list".into(),
            }),
        },
        _ => Err(FoamError::MissingEntry {
            path: actual,
            entry: "label list".into(),
        }),
    }
}

fn parsed_path(path: &Path) -> PathBuf {
    if path.exists() {
        path.to_path_buf()
    } else {
        gz_path(path)
    }
}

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

/// Reads field `name` at time directory `time` (e.g. `"0.5"`) of `case`: from
/// `case/time/name` if it exists, else reconstructed from `processor*/time/name`.
pub fn read_case_field(case: &Path, time: &str, name: &str) -> Result<Field, FoamError> {
    let serial = case.join(time).join(name);
    if serial.exists() || gz_path(&serial).exists() {
        return read_field_of_mesh(&serial, case);
    }
    if processor_dirs(case)?.is_empty() {
        return read_field(&serial); // the not-found error of the serial file
    }
    read_decomposed_field(case, time, name)
}

/// A mesh file of a processor directory: `time/polyMesh/file` if present (moving
/// meshes), else `constant/polyMesh/file`.
fn proc_mesh_file(proc: &Path, time: &str, file: &str) -> PathBuf {
    let t = proc.join(time).join("polyMesh").join(file);
    if t.exists() || gz_path(&t).exists() {
        t
    } else {
        proc.join("constant").join("polyMesh").join(file)
    }
}

/// Reconstructs field `name` at `time` of a decomposed case from its `processor*`
/// directories, like `reconstructPar`: the internal field through each processor's
/// `cellProcAddressing`; patch values (non-processor patches) through
/// `faceProcAddressing` and the processor `boundary` files when those exist (else the
/// patch values are `None`). Processor patches are dropped.
pub fn read_decomposed_field(case: &Path, time: &str, name: &str) -> Result<Field, FoamError> {
    let procs = processor_dirs(case)?;
    let bad = |msg: String| FoamError::Decomposition {
        path: case.to_path_buf(),
        msg,
    };
    if procs.is_empty() {
        return Err(bad("no processor* directories".into()));
    }
    let mut parts = Vec::with_capacity(procs.len());
    for proc in &procs {
        let field = read_field_of_mesh(&proc.join(time).join(name), proc)?;
        let cells = read_label_list(&proc_mesh_file(proc, time, "cellProcAddressing"))?;
        parts.push((proc, field, cells));
    }
    let first = &parts[0].1;
    let ncomp = first.class.kind.n_components();
    let total: usize = parts.iter().map(|p| p.2.len()).sum();

    // Internal field.
    let all_same_uniform = parts.iter().all(
        |p| matches!(&p.1.internal, FieldValues::Uniform(v) if Some(v) == first.internal_uniform()),
    );
    let internal = if all_same_uniform {
        first.internal.clone()
    } else {
        let mut data = vec![0.0; total * ncomp];
        let mut seen = vec![false; total];
        for (proc, field, cells) in &parts {
            if field.class != first.class {
                return Err(bad(format!(
                    "{}: class {} differs from {}",
                    proc.display(),
                    field.class,
                    first.class
                )));
            }
            let values = field.expand(cells.len())?;
            for (local, &global) in cells.iter().enumerate() {
                let g = usize::try_from(global)
                    .ok()
                    .filter(|&g| g < total && !seen[g])
                    .ok_or_else(|| {
                        bad(format!(
                            "{}: cellProcAddressing entry {local} = {global} is out of range or repeated",
                            proc.display()
                        ))
                    })?;
                seen[g] = true;
                data[g * ncomp..(g + 1) * ncomp]
                    .copy_from_slice(&values[local * ncomp..(local + 1) * ncomp]);
            }
        }
        FieldValues::NonUniform {
            n_components: ncomp,
            data,
        }
    };

    // Boundary: the non-processor patches, in processor 0's order.
    let face_maps: Vec<Option<ProcFaces>> = parts
        .iter()
        .map(|(proc, _, _)| proc_faces(proc, time).ok())
        .collect();
    let mut boundary = Vec::new();
    for patch in &first.boundary {
        if patch.patch_type.starts_with("processor") {
            continue;
        }
        let mut value = None;
        if patch.value.is_some() {
            value = reconstruct_patch(&patch.name, &parts, &face_maps, ncomp);
        }
        boundary.push(Patch {
            name: patch.name.clone(),
            patch_type: patch.patch_type.clone(),
            value,
        });
    }
    Ok(Field {
        class: first.class,
        name: first.name.clone(),
        dimensions: first.dimensions.clone(),
        internal,
        boundary,
        format: first.format,
        source: case.join(time).join(name),
        internal_loc: first.internal_loc,
        class_loc: first.class_loc,
    })
}

impl Field {
    fn internal_uniform(&self) -> Option<&Vec<f64>> {
        match &self.internal {
            FieldValues::Uniform(v) => Some(v),
            _ => None,
        }
    }
}

/// A processor's patches (name, start face, face count) and its faceProcAddressing.
struct ProcFaces {
    patches: Vec<(String, usize, usize)>,
    face_addr: Vec<i64>,
}

fn proc_faces(proc: &Path, time: &str) -> Result<ProcFaces, FoamError> {
    let face_addr = read_label_list(&proc_mesh_file(proc, time, "faceProcAddressing"))?;
    let parsed = read_dict(&proc_mesh_file(proc, time, "boundary"))?;
    let mut patches = Vec::new();
    if let Some(tokens) = parsed.body.get_tokens("") {
        let mut name: Option<&str> = None;
        for t in tokens {
            match &t.kind {
                TokenKind::Word(w) | TokenKind::Str(w) => name = Some(w),
                TokenKind::Dict(d) => {
                    if let (Some(n), Some(start), Some(count)) =
                        (name.take(), d.get_f64("startFace"), d.get_f64("nFaces"))
                    {
                        patches.push((n.to_string(), start as usize, count as usize));
                    }
                }
                _ => {}
            }
        }
    }
    Ok(ProcFaces { patches, face_addr })
}

type Part<'a> = (&'a PathBuf, Field, Vec<i64>);

fn reconstruct_patch(
    name: &str,
    parts: &[Part<'_>],
    face_maps: &[Option<ProcFaces>],
    ncomp: usize,
) -> Option<FieldValues> {
    let mut rows: Vec<(i64, &[f64])> = Vec::new();
    let mut uniform: Option<&[f64]> = None;
    let mut all_uniform = true;
    for ((_, field, _), faces) in parts.iter().zip(face_maps) {
        let faces = faces.as_ref()?;
        let &(_, start, count) = faces.patches.iter().find(|p| p.0 == name)?;
        let value = field.patch(name)?.value.as_ref()?;
        if count == 0 {
            continue;
        }
        match value {
            FieldValues::Uniform(v) => {
                if uniform.is_some_and(|u| u != v.as_slice()) {
                    all_uniform = false;
                }
                uniform = Some(v);
            }
            FieldValues::NonUniform { .. } => all_uniform = false,
        }
        for k in 0..count {
            let global = faces.face_addr.get(start + k)?.abs() - 1;
            rows.push((global, value.cell(k)?));
        }
    }
    if all_uniform {
        if let Some(u) = uniform {
            return Some(FieldValues::Uniform(u.to_vec()));
        }
    }
    rows.sort_by_key(|r| r.0);
    let mut data = Vec::with_capacity(rows.len() * ncomp);
    for (_, r) in rows {
        data.extend_from_slice(r);
    }
    Some(FieldValues::NonUniform {
        n_components: ncomp,
        data,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn field(s: &str) -> Result<Field, FoamError> {
        field_from_bytes(Path::new("mem/A"), s.as_bytes())
    }

    const HEAD: &str =
        "FoamFile { version 2.0; format ascii; class volSymmTensorField; object A; }\n";

    #[test]
    fn gzip_inflation_is_bounded() {
        use std::io::Write;
        let dir = tempfile::tempdir().unwrap();
        // 1 MB of zeros compresses to about 1 kB: a small "bomb".
        let mut z = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::best());
        z.write_all(&vec![0u8; 1 << 20]).unwrap();
        let gz = z.finish().unwrap();
        assert!(gz.len() < 4096, "{}", gz.len());
        let path = dir.path().join("A.gz");
        std::fs::write(&path, &gz).unwrap();
        let e = read_bytes_limited(&path, 1 << 16).unwrap_err().to_string();
        assert!(
            e.contains("A.gz") && e.contains("inflates to more than 65536 bytes"),
            "{e}"
        );
        // At the limit exactly: read.
        let (_, bytes) = read_bytes_limited(&path, 1 << 20).unwrap();
        assert_eq!(bytes.len(), 1 << 20);
        // The default limit is far above real fields.
        assert!(read_bytes(&path).is_ok());
    }

    #[test]
    fn empty_nonuniform_patch_value() {
        // decomposePar writes this for a patch that has no faces on a processor.
        let text = format!(
            "{HEAD}internalField uniform (1 0 0 1 0 1);\n\
             boundaryField {{ inlet {{ type fixedValue; value nonuniform 0(); }} }}"
        );
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("A");
        std::fs::write(&path, text).unwrap();
        let f = read_field(&path).unwrap();
        let v = f.patch("inlet").and_then(|p| p.value.as_ref()).unwrap();
        assert_eq!(v.len(), Some(0));
    }

    #[test]
    fn uniform_and_compact() {
        let f = field(&format!(
            "{HEAD}dimensions [0 0 0 0 0 0 0];\ninternalField uniform (1 0 0 0 0 0);\n\
             boundaryField {{ w {{ type fixedValue; value nonuniform List<symmTensor> 2{{(0.5 0 0 0.5 0 0)}}; }} \
             x {{ type calculated; value $internalField; }} }}"
        ))
        .unwrap();
        assert_eq!(f.class, FieldClass::VOL_SYMM_TENSOR);
        assert_eq!(f.dimensions.as_deref(), Some("[0 0 0 0 0 0 0]"));
        assert_eq!(f.n_cells(), None);
        assert_eq!(f.cell(7), Some(&[1.0, 0., 0., 0., 0., 0.][..]));
        assert_eq!(f.expand(2).unwrap().len(), 12);
        let w = f.patch("w").unwrap().value.as_ref().unwrap();
        assert_eq!(w.len(), Some(2));
        assert_eq!(w.cell(1).unwrap()[3], 0.5);
        assert_eq!(
            f.patch("x").unwrap().value,
            Some(FieldValues::Uniform(vec![1.0, 0., 0., 0., 0., 0.]))
        );
    }

    #[test]
    fn wrong_list_type_and_component_count() {
        let e = field(&format!(
            "{HEAD}internalField nonuniform List<vector> 1((1 2 3));\nboundaryField {{}}"
        ))
        .unwrap_err();
        assert!(matches!(e, FoamError::Invalid { .. }), "{e}");
        let e = field(&format!(
            "{HEAD}internalField uniform (1 2 3);\nboundaryField {{}}"
        ))
        .unwrap_err();
        assert!(
            matches!(
                e,
                FoamError::LengthMismatch {
                    expected: 6,
                    found: 3,
                    ..
                }
            ),
            "{e}"
        );
        let e = field(&format!(
            "{HEAD}internalField nonuniform List<symmTensor> 1((1 2 3 4 5));\nboundaryField {{}}"
        ))
        .unwrap_err();
        assert!(
            matches!(
                e,
                FoamError::LengthMismatch {
                    expected: 6,
                    found: 5,
                    ..
                }
            ),
            "{e}"
        );
    }

    #[test]
    fn garbage_never_panics() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let seed = format!(
            "{HEAD}internalField nonuniform List<symmTensor> 2((1 0 0 1 0 1)(1 0 0 1 0 1));\n\
             boundaryField {{ a {{ type fixedValue; value uniform (1 0 0 1 0 1); }} }}\n"
        );
        let alphabet = b"(){}[];\"/*\n 0123456789.-eE{}List<>uniformnonuniformFoamFile";
        for _ in 0..3000 {
            let mut bytes = seed.as_bytes().to_vec();
            for _ in 0..rng.gen_range(1..8) {
                let i = rng.gen_range(0..bytes.len());
                match rng.gen_range(0..3) {
                    0 => bytes[i] = alphabet[rng.gen_range(0..alphabet.len())],
                    1 => bytes.truncate(i),
                    _ => bytes.insert(i, rng.gen()),
                }
                if bytes.is_empty() {
                    break;
                }
            }
            let _ = field_from_bytes(Path::new("g"), &bytes);
        }
        for _ in 0..500 {
            let n = rng.gen_range(0..400);
            let bytes: Vec<u8> = (0..n).map(|_| rng.gen()).collect();
            let _ = field_from_bytes(Path::new("g"), &bytes);
        }
    }
}
