//! A generic parser for OpenFOAM files (dictionaries, fields, label lists): a hand-written
//! cursor over the bytes (`Parser`); nom supplies a few byte-level pieces (the
//! `take_while`/`take_until` scans of words, numbers, comments and list sizes, and the
//! little-endian decoding of binary lists).
//!
//! The file is read into a [`FoamDict`] tree of entries; entry values are token lists.
//! Typed lists (`List<scalar|vector|sphericalTensor|symmTensor|tensor|label> N (...)`),
//! either ASCII, compact (`N{value}`) or binary (`N(` raw little-endian bytes `)`), and
//! `uniform <number|(numbers)>` values are parsed eagerly into numeric tokens, so a
//! field's data never goes through the generic token path.
//!
//! What is not supported: `#include` and other `#` directives are skipped (not expanded),
//! `$macro` references are kept as words (the field reader resolves `$name` against
//! top-level entries), big-endian binary files, `#{ ... #}` verbatim blocks.
//!
//! The parser is split by what it reads: `lexer` (locations, errors and tokens),
//! `entries` (the dictionary tree and the `FoamFile` header) and `lists` (typed
//! lists and `uniform` values).

mod entries;
mod lexer;
mod lists;

use std::path::Path;

use crate::openfoam::format::error::{FoamError, Loc};
use crate::openfoam::format::value::{FieldValues, ValueKind};

/// Deepest nesting of dictionaries accepted (guards the recursion against garbage).
const MAX_DEPTH: usize = 64;
/// Largest number of values a compact `N{value}` list may expand to.
const MAX_COMPACT_VALUES: usize = 1 << 28;
/// Elements a compact `N{value}` list may have when the mesh is not known: this many, or
/// [`COMPACT_PER_BYTE`] per byte of input if that is more. A 1 kB file cannot make the
/// reader allocate gigabytes; with the mesh known the cap is its size
/// ([`parse_bytes_capped`]).
pub const COMPACT_MIN_CAP: usize = 1 << 18;
/// See [`COMPACT_MIN_CAP`].
pub const COMPACT_PER_BYTE: usize = 8;

type NomErr<'a> = nom::error::Error<&'a [u8]>;

/// `format` of a `FoamFile` header.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    Ascii,
    Binary,
}

/// `arch` of a `FoamFile` header, e.g. `"LSB;label=32;scalar=64"` (the default).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Arch {
    /// Bytes per label in binary lists (4 or 8).
    pub label_bytes: usize,
    /// Bytes per scalar in binary lists (4 or 8).
    pub scalar_bytes: usize,
}

impl Default for Arch {
    fn default() -> Self {
        Arch {
            label_bytes: 4,
            scalar_bytes: 8,
        }
    }
}

/// The `FoamFile { ... }` header.
#[derive(Debug, Clone, PartialEq)]
pub struct Header {
    pub version: Option<f64>,
    pub format: Format,
    pub class: Option<String>,
    pub object: Option<String>,
    pub location: Option<String>,
    /// `note`, e.g. `"nPoints:63 nCells:12 ..."` in mesh files.
    pub note: Option<String>,
    pub arch: Arch,
    /// Where the `class` entry is (where the header starts if it has none).
    pub loc: Loc,
}

/// A dictionary: entries in file order.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct FoamDict {
    pub entries: Vec<DictEntry>,
}

/// One `keyword value;` or `keyword { ... }` entry. Top-level content without a keyword
/// (the list of a `labelList` or `polyBoundaryMesh` file) has the empty keyword.
#[derive(Debug, Clone, PartialEq)]
pub struct DictEntry {
    pub key: String,
    pub loc: Loc,
    pub value: EntryValue,
}

/// The value of an entry.
#[derive(Debug, Clone, PartialEq)]
pub enum EntryValue {
    Dict(FoamDict),
    Tokens(Vec<Token>),
}

/// A token of an entry value, with where it starts.
#[derive(Debug, Clone, PartialEq)]
pub struct Token {
    pub kind: TokenKind,
    pub loc: Loc,
}

/// Token kinds. `Uniform` and `List`/`Labels` are the eagerly parsed numeric forms.
#[derive(Debug, Clone, PartialEq)]
pub enum TokenKind {
    Word(String),
    /// A quoted string, unquoted.
    Str(String),
    Int(i64),
    Num(f64),
    Punct(char),
    /// A `{ ... }` dictionary inside a value (e.g. in a list of patches).
    Dict(FoamDict),
    /// `uniform <value>`: the value's components.
    Uniform(Vec<f64>),
    /// `List<T> ...` of a numeric type, flat row-major.
    List {
        kind: ValueKind,
        values: FieldValues,
    },
    /// `List<label> ...` or the body of a `labelList` file.
    Labels(Vec<i64>),
}

/// A parsed file.
#[derive(Debug, Clone, PartialEq)]
pub struct Parsed {
    pub header: Option<Header>,
    pub body: FoamDict,
}

impl FoamDict {
    /// The first entry with keyword `key`.
    pub fn get(&self, key: &str) -> Option<&DictEntry> {
        self.entries.iter().find(|e| e.key == key)
    }

    /// The sub-dictionary `key`, if the entry exists and is a dictionary.
    pub fn get_dict(&self, key: &str) -> Option<&FoamDict> {
        match self.get(key).map(|e| &e.value) {
            Some(EntryValue::Dict(d)) => Some(d),
            _ => None,
        }
    }

    /// The tokens of entry `key`, if it exists and is not a dictionary.
    pub fn get_tokens(&self, key: &str) -> Option<&[Token]> {
        match self.get(key).map(|e| &e.value) {
            Some(EntryValue::Tokens(t)) => Some(t),
            _ => None,
        }
    }

    /// The value of `key` when it is a single word or string.
    pub fn get_word(&self, key: &str) -> Option<&str> {
        match self.get_tokens(key) {
            Some([t]) => match &t.kind {
                TokenKind::Word(w) | TokenKind::Str(w) => Some(w),
                _ => None,
            },
            _ => None,
        }
    }

    /// The value of `key` when it is a single number.
    pub fn get_f64(&self, key: &str) -> Option<f64> {
        match self.get_tokens(key) {
            Some([t]) => match t.kind {
                TokenKind::Num(x) => Some(x),
                TokenKind::Int(i) => Some(i as f64),
                _ => None,
            },
            _ => None,
        }
    }
}

/// Parses a whole file's (decompressed) content. `path` is only used in errors.
pub fn parse_bytes(path: &Path, src: &[u8]) -> Result<Parsed, FoamError> {
    parse_bytes_capped(path, src, None)
}

/// [`parse_bytes`] with the number of elements a compact `N{value}` list may have:
/// `mesh_elements` (the mesh's cells, faces or points, whichever is largest) when the
/// mesh is known, else [`COMPACT_MIN_CAP`] or [`COMPACT_PER_BYTE`] per input byte.
/// Every other list's size is checked against the input it has to come from.
pub fn parse_bytes_capped(
    path: &Path,
    src: &[u8],
    mesh_elements: Option<usize>,
) -> Result<Parsed, FoamError> {
    let mut p = Parser::new(path, src);
    let by_input = COMPACT_MIN_CAP.max(src.len().saturating_mul(COMPACT_PER_BYTE));
    p.compact_cap = match mesh_elements {
        Some(m) => (m, "the mesh's size"),
        None => (
            by_input,
            "the limit for a file of this size without its mesh",
        ),
    };
    p.skip_ws()?;
    let mut header = None;
    if p.at_keyword(b"FoamFile") {
        let start = p.pos;
        let entry = p.parse_entry()?;
        if let Some(entry) = entry {
            let h = p.interpret_header(&entry, start)?;
            p.binary = h.format == Format::Binary;
            p.arch = h.arch;
            header = Some(h);
        }
    }
    let is_label_list = header
        .as_ref()
        .and_then(|h| h.class.as_deref())
        .is_some_and(|c| c == "labelList");
    let body = if is_label_list {
        p.skip_ws()?;
        let loc = p.loc_at(p.pos);
        p.stack.push(String::new());
        let labels = p.typed_list(None)?;
        p.stack.pop();
        p.skip_ws()?;
        if p.pos < src.len() {
            return Err(p.syntax(p.pos, "unexpected content after the list"));
        }
        FoamDict {
            entries: vec![DictEntry {
                key: String::new(),
                loc,
                value: EntryValue::Tokens(vec![Token { kind: labels, loc }]),
            }],
        }
    } else {
        p.parse_entries(true)?
    };
    Ok(Parsed { header, body })
}

pub(crate) struct Parser<'a> {
    path: &'a Path,
    src: &'a [u8],
    pos: usize,
    binary: bool,
    arch: Arch,
    /// Offset of the first raw binary block; line numbers are not given after it.
    first_raw: Option<usize>,
    /// Keyword path of the entry being parsed.
    stack: Vec<String>,
    depth: usize,
    /// (offset, line at offset): line counting resumes from here (parsing is forward).
    line_cache: std::cell::Cell<(usize, usize)>,
    /// Most elements of a compact `N{value}` list, and what that bound is.
    compact_cap: (usize, &'static str),
}

impl<'a> Parser<'a> {
    fn new(path: &'a Path, src: &'a [u8]) -> Self {
        Parser {
            path,
            src,
            pos: 0,
            binary: false,
            arch: Arch::default(),
            first_raw: None,
            stack: Vec::new(),
            depth: 0,
            line_cache: std::cell::Cell::new((0, 1)),
            compact_cap: (COMPACT_MIN_CAP, "the default limit"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(s: &str) -> Result<Parsed, FoamError> {
        parse_bytes(Path::new("test"), s.as_bytes())
    }

    #[test]
    fn entries_comments_and_subdicts() {
        let p = parse(
            "/* banner */ FoamFile { version 2.0; format ascii; class dictionary; object x; }\n\
             // line comment\n a 1; b \"quoted str\"; c { d (1 2 3); e div(phi,U); }\n",
        )
        .unwrap();
        let h = p.header.unwrap();
        assert_eq!(h.class.as_deref(), Some("dictionary"));
        assert_eq!(h.version, Some(2.0));
        assert_eq!(p.body.get_f64("a"), Some(1.0));
        assert_eq!(p.body.get_word("b"), Some("quoted str"));
        let c = p.body.get_dict("c").unwrap();
        assert_eq!(c.get_word("e"), Some("div(phi,U)"));
        assert_eq!(c.get_tokens("d").unwrap().len(), 5);
    }

    #[test]
    fn typed_lists() {
        let p = parse("a nonuniform List<vector> 2((1 2 3) (4 5 6)); b List<scalar> 3{0.5}; c uniform (1 2); d List<label> 2(3 4);").unwrap();
        let vals = |k: &str| match &p.body.get_tokens(k).unwrap().last().unwrap().kind {
            TokenKind::List { values, .. } => values.clone(),
            other => panic!("{other:?}"),
        };
        assert_eq!(
            vals("a"),
            FieldValues::NonUniform {
                n_components: 3,
                data: vec![1., 2., 3., 4., 5., 6.]
            }
        );
        assert_eq!(
            vals("b"),
            FieldValues::NonUniform {
                n_components: 1,
                data: vec![0.5; 3]
            }
        );
        assert_eq!(
            p.body.get_tokens("c").unwrap()[0].kind,
            TokenKind::Uniform(vec![1., 2.])
        );
        assert_eq!(
            p.body.get_tokens("d").unwrap()[1].kind,
            TokenKind::Labels(vec![3, 4])
        );
    }

    #[test]
    fn errors_have_lines() {
        let e = parse("a 1;\nb List<scalar> 3(1 2\n x);").unwrap_err();
        match e {
            FoamError::BadNumber {
                loc, entry, text, ..
            } => {
                assert_eq!(loc.line, Some(3));
                assert_eq!(entry, "b");
                assert_eq!(text, "x");
            }
            other => panic!("{other}"),
        }
        let e = parse("a List<scalar> 3(1 2);").unwrap_err();
        assert!(matches!(
            e,
            FoamError::LengthMismatch {
                expected: 3,
                found: 2,
                ..
            }
        ));
        assert!(matches!(
            parse("a { b 1; ").unwrap_err(),
            FoamError::Truncated { .. }
        ));
        assert!(matches!(
            parse("a 1").unwrap_err(),
            FoamError::Truncated { .. }
        ));
        assert!(matches!(
            parse("/* a 1;").unwrap_err(),
            FoamError::Truncated { .. }
        ));
    }

    #[test]
    fn binary_arch_sizes() {
        let mut b =
            b"FoamFile { format binary; class labelList; arch \"LSB;label=64;scalar=32\"; }\n3\n("
                .to_vec();
        for x in [7i64, -1, 1 << 40] {
            b.extend_from_slice(&x.to_le_bytes());
        }
        b.extend_from_slice(b")\n// end\n");
        let p = parse_bytes(Path::new("t"), &b).unwrap();
        assert_eq!(
            p.body.get_tokens("").unwrap()[0].kind,
            TokenKind::Labels(vec![7, -1, 1 << 40])
        );
        let mut b = b"FoamFile { format binary; class x; arch \"LSB;label=32;scalar=32\"; }\na List<vector> 1\n(".to_vec();
        for x in [1.5f32, -2.0, 0.25] {
            b.extend_from_slice(&x.to_le_bytes());
        }
        b.extend_from_slice(b");\nb List<scalar> 0();\n");
        let p = parse_bytes(Path::new("t"), &b).unwrap();
        assert_eq!(
            p.body.get_tokens("a").unwrap()[1].kind,
            TokenKind::List {
                kind: ValueKind::Vector,
                values: FieldValues::NonUniform {
                    n_components: 3,
                    data: vec![1.5, -2.0, 0.25]
                }
            }
        );
        assert!(matches!(
            &p.body.get_tokens("b").unwrap()[1].kind,
            TokenKind::List { values, .. } if values.is_empty()
        ));
    }

    #[test]
    fn deep_nesting_is_an_error_not_a_crash() {
        let s = "a { ".repeat(10_000);
        assert!(parse(&s).is_err());
        let s = format!("a {};", "(".repeat(100_000));
        assert!(parse(&s).is_err());
    }
}
