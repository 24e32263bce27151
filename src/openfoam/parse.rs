//! A generic parser for OpenFOAM files (dictionaries, fields, label lists), built on nom.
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

use std::path::{Path, PathBuf};

use nom::bytes::complete::{take_until, take_while, take_while1};
use nom::number::complete::{le_f32, le_f64, le_i32, le_i64};
use nom::IResult;

use super::error::{FoamError, Loc};
use super::value::{FieldValues, ValueKind};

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

fn is_word_byte(c: u8) -> bool {
    !c.is_ascii_whitespace() && !b"\"';{}[]/".contains(&c)
}

fn is_number_start(c: u8) -> bool {
    c.is_ascii_digit() || c == b'-' || c == b'+' || c == b'.'
}

fn ws(i: &[u8]) -> IResult<&[u8], &[u8], NomErr<'_>> {
    take_while(|c: u8| c.is_ascii_whitespace())(i)
}

/// A word: word bytes, with `(`/`)` allowed inside when balanced (`div(phi,U)`).
fn word(i: &[u8]) -> IResult<&[u8], &[u8], NomErr<'_>> {
    let mut depth = 0usize;
    let mut n = 0;
    for &c in i {
        if !is_word_byte(c) {
            break;
        }
        if c == b'(' {
            depth += 1;
        } else if c == b')' {
            if depth == 0 {
                break;
            }
            depth -= 1;
        }
        n += 1;
    }
    if n == 0 {
        return Err(nom::Err::Error(nom::error::Error::new(
            i,
            nom::error::ErrorKind::TakeWhile1,
        )));
    }
    Ok((&i[n..], &i[..n]))
}

/// The characters of a number in a numeric context (also `nan`, `inf`).
fn number_text(i: &[u8]) -> IResult<&[u8], &[u8], NomErr<'_>> {
    take_while1(|c: u8| c.is_ascii_alphanumeric() || c == b'+' || c == b'-' || c == b'.')(i)
}

/// What a typed list holds.
#[derive(Debug, Clone, Copy)]
enum ListElem {
    Values(ValueKind),
    Label,
}

impl ListElem {
    fn from_list_word(w: &str) -> Option<Self> {
        let inner = w.strip_prefix("List<")?.strip_suffix('>')?;
        if inner == "label" {
            return Some(ListElem::Label);
        }
        ValueKind::from_type_name(inner).map(ListElem::Values)
    }

    fn n_components(self) -> usize {
        match self {
            ListElem::Values(k) => k.n_components(),
            ListElem::Label => 1,
        }
    }

    fn name(self) -> &'static str {
        match self {
            ListElem::Values(k) => k.type_name(),
            ListElem::Label => "label",
        }
    }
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

    // ---- locations and errors -------------------------------------------------------

    fn rest(&self) -> &'a [u8] {
        self.src.get(self.pos..).unwrap_or(&[])
    }

    fn advance_to(&mut self, rest: &'a [u8]) {
        self.pos = self.src.len() - rest.len();
    }

    fn peek(&self) -> Option<u8> {
        self.src.get(self.pos).copied()
    }

    pub(crate) fn loc_at(&self, offset: usize) -> Loc {
        let line_ok = match self.first_raw {
            Some(r) => offset < r,
            None => true,
        };
        let line = line_ok.then(|| {
            let offset = offset.min(self.src.len());
            let (from, line) = match self.line_cache.get() {
                (o, l) if o <= offset => (o, l),
                _ => (0, 1),
            };
            let line = line
                + self.src[from..offset]
                    .iter()
                    .filter(|&&c| c == b'\n')
                    .count();
            self.line_cache.set((offset, line));
            line
        });
        Loc { line, offset }
    }

    fn entry_name(&self) -> String {
        let name = self
            .stack
            .iter()
            .filter(|s| !s.is_empty())
            .cloned()
            .collect::<Vec<_>>()
            .join("/");
        if name.is_empty() {
            "(top level)".to_string()
        } else {
            name
        }
    }

    fn path_buf(&self) -> PathBuf {
        self.path.to_path_buf()
    }

    fn syntax(&self, offset: usize, msg: impl Into<String>) -> FoamError {
        FoamError::Syntax {
            path: self.path_buf(),
            loc: self.loc_at(offset),
            entry: self.entry_name(),
            msg: msg.into(),
        }
    }

    fn truncated(&self, offset: usize, msg: impl Into<String>) -> FoamError {
        FoamError::Truncated {
            path: self.path_buf(),
            loc: self.loc_at(offset),
            entry: self.entry_name(),
            msg: msg.into(),
        }
    }

    fn bad_number(&self, offset: usize, text: &[u8]) -> FoamError {
        let text: Vec<u8> = text.iter().copied().take(40).collect();
        FoamError::BadNumber {
            path: self.path_buf(),
            loc: self.loc_at(offset),
            entry: self.entry_name(),
            text: String::from_utf8_lossy(&text).into_owned(),
        }
    }

    fn unsupported(&self, offset: usize, what: impl Into<String>) -> FoamError {
        FoamError::Unsupported {
            path: self.path_buf(),
            loc: self.loc_at(offset),
            entry: self.entry_name(),
            what: what.into(),
        }
    }

    fn mismatch(&self, offset: usize, what: String, expected: usize, found: usize) -> FoamError {
        FoamError::LengthMismatch {
            path: self.path_buf(),
            loc: self.loc_at(offset),
            entry: self.entry_name(),
            what,
            expected,
            found,
        }
    }

    /// A short, printable view of what is at `offset`, for messages.
    fn found_at(&self, offset: usize) -> String {
        let bytes: Vec<u8> = self
            .src
            .get(offset..)
            .unwrap_or(&[])
            .iter()
            .copied()
            .take_while(|c| !c.is_ascii_whitespace())
            .take(20)
            .collect();
        if bytes.is_empty() {
            "end of file".to_string()
        } else {
            format!("'{}'", String::from_utf8_lossy(&bytes).escape_debug())
        }
    }

    // ---- lexing ----------------------------------------------------------------------

    /// Skips whitespace, `//` and `/* */` comments.
    fn skip_ws(&mut self) -> Result<(), FoamError> {
        loop {
            if let Ok((rest, _)) = ws(self.rest()) {
                self.advance_to(rest);
            }
            let r = self.rest();
            if r.starts_with(b"//") {
                let n = r.iter().position(|&c| c == b'\n').unwrap_or(r.len());
                self.pos += n;
            } else if r.starts_with(b"/*") {
                let start = self.pos;
                match take_until::<_, _, NomErr<'_>>(&b"*/"[..])(&r[2..]) {
                    Ok((rest, _)) => self.advance_to(&rest[2..]),
                    Err(_) => return Err(self.truncated(start, "unterminated /* comment")),
                }
            } else {
                return Ok(());
            }
        }
    }

    fn at_keyword(&self, kw: &[u8]) -> bool {
        let r = self.rest();
        r.starts_with(kw) && r.get(kw.len()).is_none_or(|&c| !is_word_byte(c))
    }

    /// Reads one token (after whitespace has been skipped). `None` at the end of input.
    fn lex_token(&mut self) -> Result<Option<Token>, FoamError> {
        let start = self.pos;
        let loc = self.loc_at(start);
        let Some(c) = self.peek() else {
            return Ok(None);
        };
        let kind = match c {
            b'(' | b')' | b'[' | b']' | b'{' | b'}' | b';' | b'\'' | b'/' => {
                self.pos += 1;
                TokenKind::Punct(c as char)
            }
            b'"' => TokenKind::Str(self.lex_string()?),
            c if is_number_start(c) => {
                let r = self.rest();
                let n = r
                    .iter()
                    .take_while(|&&c| c.is_ascii_digit() || b"+-.eE".contains(&c))
                    .count();
                let text = &r[..n];
                self.pos += n;
                if n == 1 && !c.is_ascii_digit() {
                    TokenKind::Punct(c as char)
                } else {
                    let s = std::str::from_utf8(text).map_err(|_| self.bad_number(start, text))?;
                    if s.bytes()
                        .all(|b| b.is_ascii_digit() || b == b'-' || b == b'+')
                    {
                        match s.parse::<i64>() {
                            Ok(i) => TokenKind::Int(i),
                            Err(_) => TokenKind::Num(
                                s.parse::<f64>().map_err(|_| self.bad_number(start, text))?,
                            ),
                        }
                    } else {
                        TokenKind::Num(s.parse::<f64>().map_err(|_| self.bad_number(start, text))?)
                    }
                }
            }
            _ => match word(self.rest()) {
                Ok((rest, w)) => {
                    self.advance_to(rest);
                    TokenKind::Word(String::from_utf8_lossy(w).into_owned())
                }
                Err(_) => {
                    // Not reachable for valid bytes; be safe with garbage.
                    self.pos += 1;
                    TokenKind::Punct(c as char)
                }
            },
        };
        Ok(Some(Token { kind, loc }))
    }

    /// A `"..."` string; `\"` is an escaped quote.
    fn lex_string(&mut self) -> Result<String, FoamError> {
        let start = self.pos;
        let r = self.rest();
        let mut out = Vec::new();
        let mut i = 1;
        loop {
            match r.get(i) {
                None => return Err(self.truncated(start, "unterminated string")),
                Some(b'"') => break,
                Some(b'\\') if r.get(i + 1) == Some(&b'"') => {
                    out.push(b'"');
                    i += 2;
                }
                Some(&c) => {
                    out.push(c);
                    i += 1;
                }
            }
        }
        self.pos += i + 1;
        Ok(String::from_utf8_lossy(&out).into_owned())
    }

    /// A number in a numeric context.
    fn number(&mut self) -> Result<f64, FoamError> {
        self.skip_ws()?;
        let start = self.pos;
        match number_text(self.rest()) {
            Ok((rest, text)) => {
                let v = std::str::from_utf8(text)
                    .ok()
                    .and_then(|s| s.parse::<f64>().ok())
                    .ok_or_else(|| self.bad_number(start, text))?;
                self.advance_to(rest);
                Ok(v)
            }
            Err(_) if self.pos >= self.src.len() => Err(self.truncated(start, "expected a number")),
            Err(_) => {
                let r = self.rest();
                let n = r
                    .iter()
                    .take_while(|c| !c.is_ascii_whitespace())
                    .count()
                    .max(1);
                Err(self.bad_number(start, &r[..n]))
            }
        }
    }

    /// An integer label in a numeric context.
    fn label(&mut self) -> Result<i64, FoamError> {
        self.skip_ws()?;
        let start = self.pos;
        match number_text(self.rest()) {
            Ok((rest, text)) => {
                let v = std::str::from_utf8(text)
                    .ok()
                    .and_then(|s| s.parse::<i64>().ok())
                    .ok_or_else(|| self.bad_number(start, text))?;
                self.advance_to(rest);
                Ok(v)
            }
            Err(_) if self.pos >= self.src.len() => {
                Err(self.truncated(start, "expected an integer"))
            }
            Err(_) => Err(self.bad_number(start, &self.rest()[..1])),
        }
    }

    // ---- entries ---------------------------------------------------------------------

    fn enter(&mut self, offset: usize) -> Result<(), FoamError> {
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            return Err(self.syntax(offset, "dictionaries nested too deep"));
        }
        Ok(())
    }

    /// Entries up to the end of input (`top`) or the closing `}` (consumed).
    fn parse_entries(&mut self, top: bool) -> Result<FoamDict, FoamError> {
        let mut dict = FoamDict::default();
        let open = self.pos;
        loop {
            self.skip_ws()?;
            match self.peek() {
                None if top => break,
                None => {
                    return Err(self.truncated(
                        self.pos,
                        format!(
                            "dictionary opened at {} has no closing '}}'",
                            self.loc_at(open.saturating_sub(1))
                        ),
                    ))
                }
                Some(b'}') if top => return Err(self.syntax(self.pos, "unexpected '}'")),
                Some(b'}') => {
                    self.pos += 1;
                    break;
                }
                Some(b';') => self.pos += 1,
                Some(c) if top && (c.is_ascii_digit() || c == b'(') => {
                    // Keyword-less content (e.g. the patch list of a boundary file).
                    let loc = self.loc_at(self.pos);
                    self.stack.push(String::new());
                    let tokens = self.parse_value_tokens(true)?;
                    self.stack.pop();
                    dict.entries.push(DictEntry {
                        key: String::new(),
                        loc,
                        value: EntryValue::Tokens(tokens),
                    });
                }
                Some(_) => {
                    if let Some(e) = self.parse_entry()? {
                        dict.entries.push(e);
                    }
                }
            }
        }
        Ok(dict)
    }

    /// One entry, whitespace already skipped. `None` for a skipped `#` directive.
    fn parse_entry(&mut self) -> Result<Option<DictEntry>, FoamError> {
        let start = self.pos;
        let loc = self.loc_at(start);
        let key = match self.lex_token()? {
            Some(Token {
                kind: TokenKind::Word(w),
                ..
            }) => w,
            Some(Token {
                kind: TokenKind::Str(s),
                ..
            }) => s,
            Some(_) => {
                return Err(self.syntax(
                    start,
                    format!("expected a keyword, found {}", self.found_at(start)),
                ))
            }
            None => return Err(self.truncated(start, "expected a keyword")),
        };
        if key.starts_with('#') {
            self.skip_directive(&key)?;
            return Ok(None);
        }
        self.stack.push(key.clone());
        self.skip_ws()?;
        let value = if self.peek() == Some(b'{') {
            let open = self.pos;
            self.pos += 1;
            self.enter(open)?;
            let d = self.parse_entries(false)?;
            self.depth -= 1;
            EntryValue::Dict(d)
        } else {
            EntryValue::Tokens(self.parse_value_tokens(false)?)
        };
        self.stack.pop();
        Ok(Some(DictEntry { key, loc, value }))
    }

    /// Skips a `#include "file"`-like directive: its one argument (a dictionary for
    /// `#codeStream`-like directives).
    fn skip_directive(&mut self, key: &str) -> Result<(), FoamError> {
        self.stack.push(key.to_string());
        self.skip_ws()?;
        if self.peek() == Some(b'{') {
            let open = self.pos;
            self.pos += 1;
            self.enter(open)?;
            self.parse_entries(false)?;
            self.depth -= 1;
        } else if !matches!(self.peek(), Some(b'}') | None) {
            self.lex_token()?;
        }
        self.stack.pop();
        Ok(())
    }

    /// Tokens up to `;` at bracket depth 0 (consumed), or to the end of input.
    fn parse_value_tokens(&mut self, until_eof: bool) -> Result<Vec<Token>, FoamError> {
        let mut tokens: Vec<Token> = Vec::new();
        // Open brackets: b'(' , b'[' or b'{' (a compact `N{...}` list).
        let mut open: Vec<u8> = Vec::new();
        loop {
            self.skip_ws()?;
            let start = self.pos;
            let Some(c) = self.peek() else {
                if until_eof && open.is_empty() {
                    return Ok(tokens);
                }
                return Err(self.truncated(
                    start,
                    if open.is_empty() {
                        "missing ';'".to_string()
                    } else {
                        format!(
                            "missing closing bracket for '{}'",
                            open[open.len() - 1] as char
                        )
                    },
                ));
            };
            let loc = self.loc_at(start);
            match c {
                b';' if open.is_empty() => {
                    self.pos += 1;
                    if until_eof {
                        continue;
                    }
                    return Ok(tokens);
                }
                b'(' | b'[' => {
                    self.pos += 1;
                    open.push(c);
                    tokens.push(Token {
                        kind: TokenKind::Punct(c as char),
                        loc,
                    });
                }
                b'{' if matches!(tokens.last().map(|t| &t.kind), Some(TokenKind::Int(_))) => {
                    self.pos += 1;
                    open.push(c);
                    tokens.push(Token {
                        kind: TokenKind::Punct('{'),
                        loc,
                    });
                }
                b'{' => {
                    self.pos += 1;
                    self.enter(start)?;
                    let d = self.parse_entries(false)?;
                    self.depth -= 1;
                    tokens.push(Token {
                        kind: TokenKind::Dict(d),
                        loc,
                    });
                }
                b')' | b']' | b'}' => {
                    let want = match c {
                        b')' => b'(',
                        b']' => b'[',
                        _ => b'{',
                    };
                    if open.last() != Some(&want) {
                        return Err(self.syntax(
                            start,
                            if c == b'}' && open.is_empty() {
                                "unexpected '}' (missing ';'?)".to_string()
                            } else {
                                format!("unbalanced '{}'", c as char)
                            },
                        ));
                    }
                    open.pop();
                    self.pos += 1;
                    tokens.push(Token {
                        kind: TokenKind::Punct(c as char),
                        loc,
                    });
                }
                _ => {
                    let Some(tok) = self.lex_token()? else {
                        continue;
                    };
                    match &tok.kind {
                        TokenKind::Word(w) if w == "uniform" => {
                            if let Some(v) = self.try_uniform()? {
                                tokens.push(Token {
                                    kind: TokenKind::Uniform(v),
                                    loc,
                                });
                                continue;
                            }
                            tokens.push(tok);
                        }
                        TokenKind::Word(w) if w.starts_with("List<") => {
                            match ListElem::from_list_word(w) {
                                Some(elem) => {
                                    tokens.push(tok);
                                    let l = self.typed_list(Some(elem))?;
                                    tokens.push(Token { kind: l, loc });
                                }
                                None if self.binary => {
                                    return Err(self.unsupported(
                                        start,
                                        format!("list type '{w}' in a binary file"),
                                    ))
                                }
                                None => tokens.push(tok),
                            }
                        }
                        _ => tokens.push(tok),
                    }
                }
            }
        }
    }

    /// After `uniform`: a number or `(numbers)`. `None` (nothing consumed) for anything
    /// else, e.g. `uniform $internalField`.
    fn try_uniform(&mut self) -> Result<Option<Vec<f64>>, FoamError> {
        self.skip_ws()?;
        match self.peek() {
            Some(b'(') => {
                self.pos += 1;
                let mut v = Vec::new();
                loop {
                    self.skip_ws()?;
                    match self.peek() {
                        Some(b')') => {
                            self.pos += 1;
                            return Ok(Some(v));
                        }
                        None => return Err(self.truncated(self.pos, "uniform value ends early")),
                        _ => v.push(self.number()?),
                    }
                }
            }
            Some(c) if is_number_start(c) || c.is_ascii_alphabetic() && self.at_nan_inf() => {
                Ok(Some(vec![self.number()?]))
            }
            _ => Ok(None),
        }
    }

    fn at_nan_inf(&self) -> bool {
        let r = self.rest();
        let n = r.iter().take_while(|c| c.is_ascii_alphabetic()).count();
        matches!(
            r[..n].to_ascii_lowercase().as_slice(),
            b"nan" | b"inf" | b"infinity"
        )
    }

    /// A typed list after its `List<T>` word (`elem`), or the body of a labelList file
    /// (`elem == None`): `N (...)`, `N{value}`, `(...)`, or binary `N(raw)`.
    fn typed_list(&mut self, elem: Option<ListElem>) -> Result<TokenKind, FoamError> {
        let elem = elem.unwrap_or(ListElem::Label);
        let ncomp = elem.n_components();
        self.skip_ws()?;
        let start = self.pos;
        let declared = match self.peek() {
            Some(c) if c.is_ascii_digit() => {
                let (rest, digits) =
                    take_while1::<_, _, NomErr<'_>>(|c: u8| c.is_ascii_digit())(self.rest())
                        .map_err(|_| self.syntax(start, "expected a list size"))?;
                let n = std::str::from_utf8(digits)
                    .ok()
                    .and_then(|s| s.parse::<usize>().ok())
                    .ok_or_else(|| self.bad_number(start, digits))?;
                self.advance_to(rest);
                Some(n)
            }
            _ => None,
        };
        self.skip_ws()?;
        let open = self.pos;
        match (self.peek(), declared) {
            (Some(b'('), Some(n)) if self.binary => self.binary_list(elem, n),
            (Some(b'('), _) => {
                self.pos += 1;
                self.ascii_list(elem, declared, open)
            }
            (Some(b'{'), Some(n)) => {
                self.pos += 1;
                let one = self.element(elem, 0)?;
                self.skip_ws()?;
                if self.peek() != Some(b'}') {
                    return Err(if self.pos >= self.src.len() {
                        self.truncated(self.pos, "compact list: missing '}'")
                    } else {
                        self.syntax(
                            self.pos,
                            format!(
                                "compact list: expected '}}', found {}",
                                self.found_at(self.pos)
                            ),
                        )
                    });
                }
                self.pos += 1;
                // Checked before anything is allocated for it.
                let (cap, what) = self.compact_cap;
                if n > cap || n.saturating_mul(ncomp) > MAX_COMPACT_VALUES {
                    return Err(FoamError::Invalid {
                        path: self.path_buf(),
                        loc: self.loc_at(start),
                        entry: self.entry_name(),
                        msg: format!(
                            "compact list {n}{{...}} has more elements than {what} ({})",
                            cap.min(MAX_COMPACT_VALUES / ncomp)
                        ),
                    });
                }
                Ok(match elem {
                    ListElem::Label => TokenKind::Labels(vec![one[0] as i64; n]),
                    ListElem::Values(kind) => TokenKind::List {
                        kind,
                        values: FieldValues::NonUniform {
                            n_components: ncomp,
                            data: one.repeat(n),
                        },
                    },
                })
            }
            (None, _) => Err(self.truncated(self.pos, "list ends early")),
            (Some(_), Some(0)) if self.binary => Ok(finish(elem, Vec::new(), Vec::new())),
            (Some(_), _) => Err(self.syntax(
                self.pos,
                format!(
                    "expected '(' or '{{' to start a List<{}>, found {}",
                    elem.name(),
                    self.found_at(self.pos)
                ),
            )),
        }
    }

    /// One list element: a number (or label), or `(c1 ... cn)`.
    fn element(&mut self, elem: ListElem, index: usize) -> Result<Vec<f64>, FoamError> {
        let ncomp = elem.n_components();
        if ncomp == 1 {
            return Ok(vec![match elem {
                ListElem::Label => self.label()? as f64,
                ListElem::Values(_) => self.number()?,
            }]);
        }
        self.skip_ws()?;
        let start = self.pos;
        match self.peek() {
            Some(b'(') => self.pos += 1,
            None => return Err(self.truncated(start, "list ends early")),
            Some(_) => {
                return Err(self.syntax(
                    start,
                    format!(
                        "expected '(' to start element {index} ({}), found {}",
                        elem.name(),
                        self.found_at(start)
                    ),
                ))
            }
        }
        let mut v = Vec::with_capacity(ncomp);
        loop {
            self.skip_ws()?;
            match self.peek() {
                Some(b')') => {
                    self.pos += 1;
                    break;
                }
                None => return Err(self.truncated(self.pos, "list element ends early")),
                _ => v.push(self.number()?),
            }
        }
        if v.len() != ncomp {
            return Err(self.mismatch(
                start,
                format!("components of element {index} ({})", elem.name()),
                ncomp,
                v.len(),
            ));
        }
        Ok(v)
    }

    fn ascii_list(
        &mut self,
        elem: ListElem,
        declared: Option<usize>,
        open: usize,
    ) -> Result<TokenKind, FoamError> {
        let ncomp = elem.n_components();
        let cap = declared
            .unwrap_or(0)
            .saturating_mul(ncomp)
            .min(self.src.len() - self.pos);
        let mut data: Vec<f64> = Vec::with_capacity(cap);
        let mut labels: Vec<i64> = Vec::new();
        let mut count = 0usize;
        loop {
            self.skip_ws()?;
            match self.peek() {
                Some(b')') => {
                    self.pos += 1;
                    break;
                }
                None => {
                    let msg = match declared {
                        Some(n) => format!("list ends after {count} of {n} elements"),
                        None => format!("list ends after {count} elements"),
                    };
                    return Err(self.truncated(self.pos, msg));
                }
                _ => {
                    if let ListElem::Label = elem {
                        labels.push(self.label()?);
                    } else {
                        data.extend(self.element(elem, count)?);
                    }
                    count += 1;
                }
            }
        }
        if let Some(n) = declared {
            if n != count {
                return Err(self.mismatch(
                    open,
                    format!("elements of List<{}>", elem.name()),
                    n,
                    count,
                ));
            }
        }
        Ok(finish(elem, data, labels))
    }

    /// `(` raw bytes `)` of `n` elements, the position at the `(`.
    fn binary_list(&mut self, elem: ListElem, n: usize) -> Result<TokenKind, FoamError> {
        let open = self.pos;
        let data_start = open + 1;
        let width = match elem {
            ListElem::Label => self.arch.label_bytes,
            ListElem::Values(_) => self.arch.scalar_bytes,
        };
        let ncomp = elem.n_components();
        let avail = self.src.len() - data_start;
        let need = n
            .checked_mul(ncomp)
            .and_then(|v| v.checked_mul(width))
            .filter(|&b| b < avail)
            .ok_or_else(|| {
                self.truncated(
                    open,
                    format!(
                        "binary List<{}> of {n} elements needs {} bytes, {avail} left",
                        elem.name(),
                        n.saturating_mul(ncomp)
                            .saturating_mul(width)
                            .saturating_add(1)
                    ),
                )
            })?;
        if self.first_raw.is_none() {
            self.first_raw = Some(data_start);
        }
        let raw = &self.src[data_start..data_start + need];
        let count = n * ncomp;
        let result = match (elem, width) {
            (ListElem::Label, 4) => nom::multi::count(le_i32::<_, NomErr<'_>>, count)(raw)
                .map(|(_, v)| finish(elem, Vec::new(), v.into_iter().map(i64::from).collect())),
            (ListElem::Label, _) => nom::multi::count(le_i64::<_, NomErr<'_>>, count)(raw)
                .map(|(_, v)| finish(elem, Vec::new(), v)),
            (_, 4) => nom::multi::count(le_f32::<_, NomErr<'_>>, count)(raw)
                .map(|(_, v)| finish(elem, v.into_iter().map(f64::from).collect(), Vec::new())),
            _ => nom::multi::count(le_f64::<_, NomErr<'_>>, count)(raw)
                .map(|(_, v)| finish(elem, v, Vec::new())),
        };
        let tok = result.map_err(|_| self.truncated(data_start, "binary list ends early"))?;
        let close = data_start + need;
        if self.src.get(close) != Some(&b')') {
            return Err(self.syntax(
                close,
                format!(
                    "binary List<{}>: no ')' after {n} elements ({need} bytes): wrong size or arch?",
                    elem.name()
                ),
            ));
        }
        self.pos = close + 1;
        Ok(tok)
    }

    // ---- header ----------------------------------------------------------------------

    fn interpret_header(&self, entry: &DictEntry, start: usize) -> Result<Header, FoamError> {
        let EntryValue::Dict(d) = &entry.value else {
            return Err(self.syntax(start, "FoamFile must be a dictionary"));
        };
        let at = |key: &str| d.get(key).map(|e| e.loc.offset).unwrap_or(start);
        let unsupported = |key: &str, what: String| FoamError::Unsupported {
            path: self.path_buf(),
            loc: self.loc_at(at(key)),
            entry: format!("FoamFile/{key}"),
            what,
        };
        let format = match d.get_word("format") {
            None | Some("ascii") => Format::Ascii,
            Some("binary") => Format::Binary,
            Some(other) => return Err(unsupported("format", format!("format '{other}'"))),
        };
        let mut arch = Arch::default();
        if let Some(a) = d.get_word("arch") {
            for part in a.split(';').map(str::trim).filter(|s| !s.is_empty()) {
                match part.split_once('=') {
                    None if part == "LSB" => {}
                    None if part == "MSB" => {
                        if format == Format::Binary {
                            return Err(unsupported("arch", "big-endian (MSB) binary".into()));
                        }
                    }
                    Some(("label", v)) => {
                        arch.label_bytes = match v {
                            "32" => 4,
                            "64" => 8,
                            _ => return Err(unsupported("arch", format!("label size {v}"))),
                        }
                    }
                    Some(("scalar", v)) => {
                        arch.scalar_bytes = match v {
                            "32" => 4,
                            "64" => 8,
                            _ => return Err(unsupported("arch", format!("scalar size {v}"))),
                        }
                    }
                    _ => return Err(unsupported("arch", format!("arch '{a}'"))),
                }
            }
        }
        Ok(Header {
            version: d.get_f64("version"),
            format,
            class: d.get_word("class").map(str::to_string),
            object: d.get_word("object").map(str::to_string),
            location: d.get_word("location").map(str::to_string),
            note: d.get_word("note").map(str::to_string),
            arch,
            loc: self.loc_at(at("class")),
        })
    }
}

fn finish(elem: ListElem, data: Vec<f64>, labels: Vec<i64>) -> TokenKind {
    match elem {
        ListElem::Label => TokenKind::Labels(labels),
        ListElem::Values(kind) => TokenKind::List {
            kind,
            values: FieldValues::NonUniform {
                n_components: kind.n_components(),
                data,
            },
        },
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
