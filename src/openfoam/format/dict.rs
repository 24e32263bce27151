//! Writing OpenFOAM dictionaries that look hand-written and that OpenFOAM reads.
//!
//! ```
//! use foamfit::openfoam::format::dict::{Dict, FoamFileWriter, Value};
//! let body = Dict::new()
//!     .entry("dimensions", Value::dimensions([0, 1, -1, 0, 0, 0, 0]))
//!     .entry("internalField", Value::uniform(&[0.0, 0.0, 0.0]))
//!     .blank()
//!     .sub(
//!         "boundaryField",
//!         Dict::new().sub("walls", Dict::new().entry("type", Value::word("noSlip"))),
//!     );
//! let text = FoamFileWriter::new("volVectorField", "U").location("0").body(body).render().unwrap();
//! assert!(text.contains("internalField   uniform (0 0 0);"));
//! ```
//!
//! Layout follows OpenFOAM's own files: the `FoamFile` header (version 2.0, format ascii,
//! class, location, object), a banner comment, keywords padded to column 16 (one space
//! after longer ones), four-space indentation, short lists inline and long ones one item
//! per line, `nonuniform List<T>` fields as OpenFOAM writes them. Numbers are written
//! with the shortest text that reads back to the same double; non-finite numbers are an
//! error. Words that are not valid OpenFOAM words are an error (use [`Value::string`]);
//! keywords that are not words (e.g. `".*"`) are quoted.

use std::path::Path;

use crate::fsutil::write_atomic;
use crate::openfoam::format::error::FoamError;
use crate::openfoam::format::field::{Field, FieldValues, ValueKind};

/// Column at which values start (after the keyword), as in OpenFOAM's files.
const KEY_WIDTH: usize = 16;
/// Lists longer than this (rendered) go one item per line.
const LINE_WIDTH: usize = 80;
/// Fields with at most this many values are written inline, like OpenFOAM does.
const SHORT_LIST: usize = 10;

/// An entry value.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// A bare word (`fixedValue`, `Gauss`, `$internalField`).
    Word(String),
    /// A quoted string.
    Str(String),
    Num(f64),
    Int(i64),
    Bool(bool),
    /// `(a b c)`.
    List(Vec<Value>),
    /// Space-separated values on one entry: `Gauss linear`, `hex (...) (2 3 2) ...`.
    Seq(Vec<Value>),
    /// `[kg m s K mol A cd]` exponents.
    Dimensions([f64; 7]),
    /// `uniform v` (one component: a scalar; several: a `( ... )` tuple).
    Uniform(Vec<f64>),
    /// `nonuniform List<T> N (...)`, flat row-major.
    NonUniform {
        kind: ValueKind,
        data: Vec<f64>,
    },
    /// A `{ ... }` dictionary (as a list item, e.g. blockMesh's boundary list).
    Dict(Dict),
    /// Text written as is.
    Raw(String),
}

impl Value {
    pub fn word(w: impl Into<String>) -> Self {
        Value::Word(w.into())
    }
    pub fn string(s: impl Into<String>) -> Self {
        Value::Str(s.into())
    }
    pub fn list<T: Into<Value>>(items: impl IntoIterator<Item = T>) -> Self {
        Value::List(items.into_iter().map(Into::into).collect())
    }
    pub fn seq<T: Into<Value>>(items: impl IntoIterator<Item = T>) -> Self {
        Value::Seq(items.into_iter().map(Into::into).collect())
    }
    pub fn dimensions(d: [i32; 7]) -> Self {
        Value::Dimensions(d.map(f64::from))
    }
    pub fn uniform(v: &[f64]) -> Self {
        Value::Uniform(v.to_vec())
    }
    /// A non-uniform field; `data.len()` must be a multiple of `kind.n_components()`
    /// (checked when rendering).
    pub fn nonuniform(kind: ValueKind, data: Vec<f64>) -> Self {
        Value::NonUniform { kind, data }
    }
    pub fn nonuniform_scalar(v: &[f64]) -> Self {
        Value::nonuniform(ValueKind::Scalar, v.to_vec())
    }
    pub fn nonuniform_vector(v: &[[f64; 3]]) -> Self {
        Value::nonuniform(ValueKind::Vector, v.concat())
    }
    /// symmTensor rows in OpenFOAM order `xx xy xz yy yz zz`.
    pub fn nonuniform_symm_tensor(v: &[[f64; 6]]) -> Self {
        Value::nonuniform(ValueKind::SymmTensor, v.concat())
    }
    pub fn nonuniform_tensor(v: &[[f64; 9]]) -> Self {
        Value::nonuniform(ValueKind::Tensor, v.concat())
    }
    /// The value of a parsed field (uniform or not) of type `kind`.
    pub fn field(kind: ValueKind, values: &FieldValues) -> Self {
        match values {
            FieldValues::Uniform(v) => Value::Uniform(v.clone()),
            FieldValues::NonUniform { data, .. } => Value::nonuniform(kind, data.clone()),
        }
    }
}

impl From<f64> for Value {
    fn from(x: f64) -> Self {
        Value::Num(x)
    }
}
impl From<i64> for Value {
    fn from(x: i64) -> Self {
        Value::Int(x)
    }
}
impl From<i32> for Value {
    fn from(x: i32) -> Self {
        Value::Int(x.into())
    }
}
impl From<usize> for Value {
    fn from(x: usize) -> Self {
        Value::Int(i64::try_from(x).unwrap_or(i64::MAX))
    }
}
impl From<bool> for Value {
    fn from(x: bool) -> Self {
        Value::Bool(x)
    }
}
/// A `&str` becomes a word; use [`Value::string`] for a quoted string.
impl From<&str> for Value {
    fn from(x: &str) -> Self {
        Value::Word(x.to_string())
    }
}
impl From<String> for Value {
    fn from(x: String) -> Self {
        Value::Word(x)
    }
}
impl From<Dict> for Value {
    fn from(d: Dict) -> Self {
        Value::Dict(d)
    }
}
impl From<[f64; 3]> for Value {
    fn from(v: [f64; 3]) -> Self {
        Value::list(v)
    }
}

#[derive(Debug, Clone, PartialEq)]
enum Item {
    Entry(String, Value),
    Sub(String, Dict),
    Comment(String),
    Blank,
    Raw(String),
}

/// A dictionary body: entries, sub-dictionaries, comments and blank lines, in order.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Dict {
    items: Vec<Item>,
}

impl Dict {
    pub fn new() -> Self {
        Dict::default()
    }
    /// `key value;`
    pub fn entry(mut self, key: impl Into<String>, value: impl Into<Value>) -> Self {
        self.push_entry(key, value);
        self
    }
    /// `key { ... }`
    pub fn sub(mut self, key: impl Into<String>, dict: Dict) -> Self {
        self.push_sub(key, dict);
        self
    }
    /// `// text` (one comment line per line of `text`).
    pub fn comment(mut self, text: impl Into<String>) -> Self {
        self.push_comment(text);
        self
    }
    /// An empty line.
    pub fn blank(mut self) -> Self {
        self.items.push(Item::Blank);
        self
    }
    /// A line written as is (e.g. `#includeEtc "caseDicts/setConstraintTypes"`).
    pub fn raw(mut self, line: impl Into<String>) -> Self {
        self.items.push(Item::Raw(line.into()));
        self
    }
    /// Appends several entries in order.
    pub fn entries<K: Into<String>>(mut self, items: impl IntoIterator<Item = (K, Value)>) -> Self {
        for (k, v) in items {
            self.push_entry(k, v);
        }
        self
    }

    /// Appends the items of `other` in order.
    pub fn append(mut self, other: Dict) -> Self {
        self.items.extend(other.items);
        self
    }

    /// The dictionary without entry or sub-dictionary `key`.
    pub fn without(mut self, key: &str) -> Self {
        self.items
            .retain(|i| !matches!(i, Item::Entry(k, _) | Item::Sub(k, _) if k == key));
        self
    }

    pub fn push_entry(&mut self, key: impl Into<String>, value: impl Into<Value>) {
        self.items.push(Item::Entry(key.into(), value.into()));
    }
    pub fn push_sub(&mut self, key: impl Into<String>, dict: Dict) {
        self.items.push(Item::Sub(key.into(), dict));
    }
    pub fn push_comment(&mut self, text: impl Into<String>) {
        self.items.push(Item::Comment(text.into()));
    }
    /// Inserts the items of `prefix` (typically comments and blank lines) before the entry
    /// or sub-dictionary `key` (appends them if there is none): a writer's commentary on
    /// a dictionary built elsewhere (e.g. by [`crate::openfoam::plugin`]).
    pub fn before(mut self, key: &str, prefix: Dict) -> Self {
        let at = self
            .items
            .iter()
            .position(|i| matches!(i, Item::Entry(k, _) | Item::Sub(k, _) if k == key))
            .unwrap_or(self.items.len());
        self.items.splice(at..at, prefix.items);
        self
    }
    /// The sub-dictionary `key`, to annotate or extend it.
    pub fn sub_mut(&mut self, key: &str) -> Option<&mut Dict> {
        self.items.iter_mut().find_map(|i| match i {
            Item::Sub(k, d) if k == key => Some(d),
            _ => None,
        })
    }
    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }
}

/// A whole file: `FoamFile` header, banner, body.
#[derive(Debug, Clone, PartialEq)]
pub struct FoamFileWriter {
    class: String,
    object: String,
    location: Option<String>,
    note: Option<String>,
    banner: Vec<String>,
    body: Dict,
}

impl FoamFileWriter {
    /// A file of `class` (`dictionary`, `volVectorField`, ...) for `object` (its name).
    pub fn new(class: impl Into<String>, object: impl Into<String>) -> Self {
        FoamFileWriter {
            class: class.into(),
            object: object.into(),
            location: None,
            note: None,
            banner: vec![format!(
                "Written by foamfit {}; regenerate rather than edit.",
                env!("CARGO_PKG_VERSION")
            )],
            body: Dict::new(),
        }
    }
    /// The header's `location` (e.g. `"system"`, `"0"`).
    pub fn location(mut self, loc: impl Into<String>) -> Self {
        self.location = Some(loc.into());
        self
    }
    /// The header's `note`.
    pub fn note(mut self, note: impl Into<String>) -> Self {
        self.note = Some(note.into());
        self
    }
    /// Replaces the banner comment's text (one line per line).
    pub fn banner(mut self, text: impl AsRef<str>) -> Self {
        self.banner = text.as_ref().lines().map(str::to_string).collect();
        self
    }
    pub fn body(mut self, body: Dict) -> Self {
        self.body = body;
        self
    }

    /// The file's text.
    pub fn render(&self) -> Result<String, FoamError> {
        self.render_inner()
            .map_err(|(entry, msg)| FoamError::Write {
                path: self.object.clone().into(),
                entry,
                msg,
            })
    }

    /// Renders and writes atomically to `path`; on error nothing is written.
    pub fn write(&self, path: &Path) -> Result<(), FoamError> {
        let text = self
            .render_inner()
            .map_err(|(entry, msg)| FoamError::Write {
                path: path.to_path_buf(),
                entry,
                msg,
            })?;
        write_atomic(path, text.as_bytes()).map_err(|e| FoamError::io(path, e))
    }

    fn render_inner(&self) -> Result<String, (String, String)> {
        let mut out = String::new();
        out.push_str(
            "/*--------------------------------*- C++ -*----------------------------------*\\\n",
        );
        for line in &self.banner {
            out.push_str("  ");
            out.push_str(&line.replace("*/", "* /"));
            out.push('\n');
        }
        out.push_str(
            "\\*---------------------------------------------------------------------------*/\n",
        );
        let mut header = Dict::new()
            .entry("version", Value::Raw("2.0".into()))
            .entry("format", Value::word("ascii"))
            .entry("class", Value::word(self.class.clone()));
        if let Some(note) = &self.note {
            header.push_entry("note", Value::string(note.clone()));
        }
        if let Some(loc) = &self.location {
            header.push_entry("location", Value::string(loc.clone()));
        }
        header.push_entry("object", Value::word(self.object.clone()));
        out.push_str("FoamFile\n{\n");
        render_dict(&header, 1, 12, "FoamFile", &mut out)?;
        out.push_str("}\n");
        out.push_str(
            "// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //\n\n",
        );
        render_dict(&self.body, 0, KEY_WIDTH, "", &mut out)?;
        out.push_str(
            "\n\n// ************************************************************************* //\n",
        );
        Ok(out)
    }
}

/// A writer for `field` as an ASCII field file (class, dimensions, internalField,
/// boundaryField with each patch's `type` and `value`). [`Field`] keeps only those, so
/// other patch entries of a parsed file (e.g. `inletValue`) are not written. `location`
/// is the name of the directory the field came from (e.g. `0`).
pub fn field_writer(field: &Field) -> FoamFileWriter {
    let kind = field.class.kind;
    let mut boundary = Dict::new();
    for patch in &field.boundary {
        let mut d = Dict::new().entry("type", Value::word(patch.patch_type.clone()));
        if let Some(v) = &patch.value {
            d.push_entry("value", Value::field(kind, v));
        }
        boundary.push_sub(patch.name.clone(), d);
    }
    let body = Dict::new()
        .entry(
            "dimensions",
            Value::Raw(
                field
                    .dimensions
                    .clone()
                    .unwrap_or_else(|| "[0 0 0 0 0 0 0]".into()),
            ),
        )
        .blank()
        .entry("internalField", Value::field(kind, &field.internal))
        .blank()
        .sub("boundaryField", boundary);
    let mut w = FoamFileWriter::new(field.class.name(), field.name.clone()).body(body);
    if let Some(dir) = field
        .source
        .parent()
        .and_then(|p| p.file_name())
        .and_then(|n| n.to_str())
    {
        w = w.location(dir);
    }
    w
}

type RenderResult<T> = Result<T, (String, String)>;

fn indent_str(level: usize) -> String {
    "    ".repeat(level)
}

fn join_path(parent: &str, key: &str) -> String {
    if parent.is_empty() {
        key.to_string()
    } else {
        format!("{parent}/{key}")
    }
}

/// Whether `w` is an OpenFOAM word (no whitespace, quotes, `;{}`, `/`, balanced parens).
fn is_word(w: &str) -> bool {
    let mut depth = 0i32;
    !w.is_empty()
        && w.bytes().all(|c| {
            if c == b'(' {
                depth += 1;
            } else if c == b')' {
                depth -= 1;
            }
            depth >= 0 && !c.is_ascii_whitespace() && !b"\"';{}[]/".contains(&c)
        })
        && depth == 0
        && !w.starts_with(|c: char| c.is_ascii_digit() || "()+-.".contains(c))
}

fn quote(s: &str) -> String {
    format!("\"{}\"", s.replace('"', "\\\""))
}

/// Keywords are quoted when not words or when they look like regular expressions.
fn keyword(k: &str) -> String {
    if is_word(k) && !k.contains(|c: char| "*|?^+\\".contains(c)) {
        k.to_string()
    } else {
        quote(k)
    }
}

fn render_dict(
    d: &Dict,
    level: usize,
    width: usize,
    path: &str,
    out: &mut String,
) -> RenderResult<()> {
    let ind = indent_str(level);
    for item in &d.items {
        match item {
            Item::Blank => out.push('\n'),
            Item::Comment(text) => {
                for line in text.lines() {
                    out.push_str(&ind);
                    out.push_str("// ");
                    out.push_str(line);
                    out.push('\n');
                }
            }
            Item::Raw(text) => {
                out.push_str(&ind);
                out.push_str(text);
                out.push('\n');
            }
            Item::Sub(key, sub) => render_sub(key, sub, level, path, out)?,
            Item::Entry(key, Value::Dict(sub)) => render_sub(key, sub, level, path, out)?,
            Item::Entry(key, value) => {
                let epath = join_path(path, key);
                let key = keyword(key);
                out.push_str(&ind);
                out.push_str(&key);
                let pad = width.saturating_sub(key.len()).max(1);
                let inline = inline_value(value, &epath)?;
                match (value, inline) {
                    (_, Some(s)) if ind.len() + width + s.len() < LINE_WIDTH || !is_list(value) => {
                        out.push_str(&" ".repeat(pad));
                        out.push_str(&s);
                        out.push_str(";\n");
                    }
                    (Value::NonUniform { kind, data }, _) => {
                        out.push_str(&" ".repeat(pad));
                        render_long_field(*kind, data, &epath, out)?;
                        out.push_str(";\n");
                    }
                    _ => {
                        out.push('\n');
                        render_block(value, level, &epath, out)?;
                        out.push_str(";\n");
                    }
                }
            }
        }
    }
    Ok(())
}

fn render_sub(
    key: &str,
    sub: &Dict,
    level: usize,
    path: &str,
    out: &mut String,
) -> RenderResult<()> {
    let ind = indent_str(level);
    out.push_str(&ind);
    out.push_str(&keyword(key));
    out.push('\n');
    out.push_str(&ind);
    out.push_str("{\n");
    render_dict(sub, level + 1, KEY_WIDTH, &join_path(path, key), out)?;
    out.push_str(&ind);
    out.push_str("}\n");
    Ok(())
}

fn is_list(v: &Value) -> bool {
    matches!(v, Value::List(_) | Value::NonUniform { .. })
}

fn num(x: f64, path: &str) -> RenderResult<String> {
    if !x.is_finite() {
        return Err((path.to_string(), format!("non-finite number {x}")));
    }
    let a = x.abs();
    Ok(if a == 0.0 || (1e-5..1e15).contains(&a) {
        format!("{x}")
    } else {
        format!("{x:e}")
    })
}

fn tuple(v: &[f64], path: &str) -> RenderResult<String> {
    if v.len() == 1 {
        return num(v[0], path);
    }
    let parts = v
        .iter()
        .map(|&x| num(x, path))
        .collect::<RenderResult<Vec<_>>>()?;
    Ok(format!("({})", parts.join(" ")))
}

fn check_field(kind: ValueKind, data: &[f64], path: &str) -> RenderResult<usize> {
    let n = kind.n_components();
    if !data.len().is_multiple_of(n) {
        return Err((
            path.to_string(),
            format!(
                "{} values is not a whole number of {}s",
                data.len(),
                kind.type_name()
            ),
        ));
    }
    Ok(data.len() / n)
}

/// The one-line form of `v`, or `None` when it must span lines.
fn inline_value(v: &Value, path: &str) -> RenderResult<Option<String>> {
    Ok(Some(match v {
        Value::Word(w) => {
            if !is_word(w) {
                return Err((
                    path.to_string(),
                    format!("'{w}' is not an OpenFOAM word (use a string)"),
                ));
            }
            w.clone()
        }
        Value::Str(s) => quote(s),
        Value::Num(x) => num(*x, path)?,
        Value::Int(i) => i.to_string(),
        Value::Bool(b) => b.to_string(),
        Value::Raw(s) => s.clone(),
        Value::Dimensions(d) => {
            let parts = d
                .iter()
                .map(|&x| num(x, path))
                .collect::<RenderResult<Vec<_>>>()?;
            format!("[{}]", parts.join(" "))
        }
        Value::Uniform(v) => {
            if v.is_empty() {
                return Err((path.to_string(), "uniform value without components".into()));
            }
            format!("uniform {}", tuple(v, path)?)
        }
        Value::NonUniform { kind, data } => {
            let n = check_field(*kind, data, path)?;
            if n > SHORT_LIST {
                return Ok(None);
            }
            let rows = data
                .chunks(kind.n_components())
                .map(|c| tuple(c, path))
                .collect::<RenderResult<Vec<_>>>()?;
            format!(
                "nonuniform List<{}> {n}({})",
                kind.type_name(),
                rows.join(" ")
            )
        }
        Value::List(items) | Value::Seq(items) => {
            let mut parts = Vec::with_capacity(items.len());
            for it in items {
                match inline_value(it, path)? {
                    Some(s) => parts.push(s),
                    None => return Ok(None),
                }
            }
            let s = parts.join(" ");
            if let Value::List(_) = v {
                format!("({s})")
            } else {
                s
            }
        }
        Value::Dict(_) => return Ok(None),
    }))
}

/// A multi-line value starting on a new line at `level`, without the final newline.
fn render_block(v: &Value, level: usize, path: &str, out: &mut String) -> RenderResult<()> {
    let ind = indent_str(level);
    match v {
        Value::List(items) => {
            out.push_str(&ind);
            out.push_str("(\n");
            for it in items {
                match inline_value(it, path)? {
                    Some(s) if indent_str(level + 1).len() + s.len() < LINE_WIDTH => {
                        out.push_str(&indent_str(level + 1));
                        out.push_str(&s);
                        out.push('\n');
                    }
                    _ => {
                        render_block(it, level + 1, path, out)?;
                        out.push('\n');
                    }
                }
            }
            out.push_str(&ind);
            out.push(')');
        }
        Value::Dict(d) => {
            out.push_str(&ind);
            out.push_str("{\n");
            render_dict(d, level + 1, KEY_WIDTH, path, out)?;
            out.push_str(&ind);
            out.push('}');
        }
        Value::NonUniform { kind, data } => {
            out.push_str(&ind);
            render_long_field(*kind, data, path, out)?;
        }
        Value::Seq(items) => {
            out.push_str(&ind);
            for (k, it) in items.iter().enumerate() {
                if k > 0 {
                    out.push(' ');
                }
                match inline_value(it, path)? {
                    Some(s) => out.push_str(&s),
                    None => {
                        out.push('\n');
                        render_block(it, level, path, out)?;
                    }
                }
            }
        }
        other => {
            out.push_str(&ind);
            out.push_str(&inline_value(other, path)?.unwrap_or_default());
        }
    }
    Ok(())
}

/// `nonuniform List<T>\nN\n(\nrow\n...\n)\n` as OpenFOAM writes long fields (the `;`
/// then goes on a line of its own, as in OpenFOAM's files).
fn render_long_field(
    kind: ValueKind,
    data: &[f64],
    path: &str,
    out: &mut String,
) -> RenderResult<()> {
    let n = check_field(kind, data, path)?;
    out.push_str(&format!("nonuniform List<{}>\n{n}\n(\n", kind.type_name()));
    for row in data.chunks(kind.n_components()) {
        out.push_str(&tuple(row, path)?);
        out.push('\n');
    }
    out.push_str(")\n");
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layout_looks_hand_written() {
        let body = Dict::new()
            .comment("Solver settings")
            .entry("application", "pimpleFoam")
            .entry("deltaT", 1e-3)
            .entry("endTime", 2.5e-7)
            .entry("writeInterval", 100)
            .blank()
            .sub(
                "divSchemes",
                Dict::new().entry("default", "none").entry(
                    "div(phi,U)",
                    Value::seq(["Gauss", "linearUpwind", "grad(U)"]),
                ),
            )
            .entry(
                "boundary",
                Value::list([
                    Value::word("inlet"),
                    Dict::new()
                        .entry("type", "patch")
                        .entry(
                            "faces",
                            Value::list([Value::list([0, 4, 7, 3].map(Value::from))]),
                        )
                        .into(),
                ]),
            )
            .sub(".*", Dict::new().entry("type", "zeroGradient"));
        let text = FoamFileWriter::new("dictionary", "controlDict")
            .location("system")
            .body(body)
            .render()
            .unwrap();
        let expected = "\
// Solver settings
application     pimpleFoam;
deltaT          0.001;
endTime         2.5e-7;
writeInterval   100;

divSchemes
{
    default         none;
    div(phi,U)      Gauss linearUpwind grad(U);
}
boundary
(
    inlet
    {
        type            patch;
        faces           ((0 4 7 3));
    }
);
\".*\"
{
    type            zeroGradient;
}
";
        assert!(text.contains(expected), "{text}");
        assert!(text.contains("boundary\n(\n    inlet\n    {\n        type            patch;\n        faces           ((0 4 7 3));\n    }\n);\n"), "{text}");
        assert!(
            text.contains("\".*\"\n{\n    type            zeroGradient;\n}\n"),
            "{text}"
        );
        assert!(
            text.contains("    location    \"system\";\n    object      controlDict;\n"),
            "{text}"
        );
    }

    #[test]
    fn long_fields_and_errors() {
        let data: Vec<[f64; 6]> = (0..11).map(|i| [i as f64, 0., 0., 1., 0., 1.]).collect();
        let text = FoamFileWriter::new("volSymmTensorField", "A")
            .body(Dict::new().entry("internalField", Value::nonuniform_symm_tensor(&data)))
            .render()
            .unwrap();
        assert!(
            text.contains("internalField   nonuniform List<symmTensor>\n11\n(\n(0 0 0 1 0 1)\n"),
            "{text}"
        );
        let bad = FoamFileWriter::new("dictionary", "x")
            .body(Dict::new().sub("a", Dict::new().entry("b", Value::word("two words"))));
        match bad.render().unwrap_err() {
            FoamError::Write { entry, .. } => assert_eq!(entry, "a/b"),
            e => panic!("{e}"),
        }
        let bad = FoamFileWriter::new("dictionary", "x")
            .body(Dict::new().entry("f", Value::nonuniform(ValueKind::Vector, vec![1.0; 4])));
        assert!(bad.render().is_err());
    }
}
