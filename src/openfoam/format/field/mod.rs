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
//!
//! The reader is split by what it reads: `files` (bytes, gzip, dictionaries and field
//! files, the mesh's size bound), `layout` (a case's mesh size, time and processor
//! directories) and `decomposed` (reconstructing a field from the `processor*`
//! directories, a field of a serial or decomposed case); this module holds the
//! field types, the interpretation of a parsed file as a field and the typed readers.

mod decomposed;
mod files;
mod layout;

use std::path::{Path, PathBuf};

use crate::openfoam::format::error::{FoamError, Loc};
use crate::openfoam::format::parse::{
    self, DictEntry, EntryValue, FoamDict, Format, Parsed, TokenKind,
};
pub use crate::openfoam::format::value::{FieldClass, FieldValues, Geometry, ValueKind};
pub use decomposed::{read_case_field, read_decomposed_field};
use files::parsed_path;
pub use files::{
    field_from_bytes, field_from_bytes_capped, mesh_size_hint, read_bytes, read_bytes_limited,
    read_dict, read_field,
};
pub use layout::{
    mesh_n_cells, processor_dirs, result_times, time_dirs, time_dirs_nonzero, times_after_zero,
};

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
        assert!(field_from_bytes(Path::new("g"), seed.as_bytes()).is_ok());
        let (mut parsed, mut refused) = (0, 0);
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
            match field_from_bytes(Path::new("g"), &bytes) {
                Ok(_) => parsed += 1,
                Err(_) => refused += 1,
            }
        }
        // The mutants reach both outcomes (not all stopped at the header).
        assert!(
            parsed > 0 && refused > 0,
            "{parsed} parsed, {refused} refused"
        );
        let mut garbage_parsed = 0;
        for _ in 0..500 {
            let n = rng.gen_range(0..400);
            let bytes: Vec<u8> = (0..n).map(|_| rng.gen()).collect();
            garbage_parsed += field_from_bytes(Path::new("g"), &bytes).is_ok() as usize;
        }
        assert_eq!(garbage_parsed, 0, "random bytes parsed as a field");
    }
}
