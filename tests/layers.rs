//! The crate's layers read top-down: every module uses only its own layer and the ones
//! below it, and no two files import each other in a cycle (lib.rs lists the layers).
//!
//! The source is read as text: every `crate::`, `super::`, `self::` and `foamfit::` path
//! outside comments, strings and `#[cfg(test)]` modules is resolved to the module file it
//! names. Unit tests may use a higher layer's data as a fixture; library code may not.

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::{Path, PathBuf};

/// The layers, lowest first: a module path prefix and its rank. The longest prefix wins.
const LAYERS: &[(&str, usize)] = &[
    ("fsutil", 0),
    ("numerics", 1),
    ("openfoam", 2), // the root's re-exports are the file format's
    ("openfoam::format", 2),
    ("openfoam::plugin", 3),
    ("openfoam::scene", 4),
    ("openfoam::run", 5),
    ("openfoam::check", 6),
    ("results", 7),
    ("cli", 8),
];

fn rank(module: &[String]) -> usize {
    let joined = module.join("::");
    LAYERS
        .iter()
        .filter(|(p, _)| joined == *p || joined.starts_with(&format!("{p}::")))
        .max_by_key(|(p, _)| p.len())
        .map(|&(_, r)| r)
        .unwrap_or_else(|| panic!("module {joined} is in no layer of tests/layers.rs"))
}

/// The source with comments, string and char literals blanked and `#[cfg(test)] mod`
/// blocks removed.
fn code_only(src: &str) -> String {
    let b = src.as_bytes();
    let mut out = String::with_capacity(src.len());
    let mut i = 0;
    while i < b.len() {
        if src[i..].starts_with("//") {
            while i < b.len() && b[i] != b'\n' {
                i += 1;
            }
        } else if src[i..].starts_with("/*") {
            let mut depth = 0;
            while i < b.len() {
                if src[i..].starts_with("/*") {
                    depth += 1;
                    i += 2;
                } else if src[i..].starts_with("*/") {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    i += 1;
                }
            }
        } else if src[i..].starts_with("r#\"") || src[i..].starts_with("r\"") {
            let hashes = src[i + 1..].chars().take_while(|&c| c == '#').count();
            let end = format!("\"{}", "#".repeat(hashes));
            let start = i + 2 + hashes;
            i = src[start..]
                .find(&end)
                .map_or(b.len(), |k| start + k + end.len());
            out.push_str("\"\"");
        } else if b[i] == b'"' {
            i += 1;
            while i < b.len() && b[i] != b'"' {
                i += if b[i] == b'\\' { 2 } else { 1 };
            }
            i += 1;
            out.push_str("\"\"");
        } else if b[i] == b'\'' && i + 2 < b.len() && (b[i + 2] == b'\'' || b[i + 1] == b'\\') {
            // a char literal ('x' or '\n'); lifetimes ('a) are left alone
            let close = src[i + 1..].find('\'').map_or(b.len(), |k| i + 1 + k);
            i = close + 1;
            out.push_str("' '");
        } else {
            let c = src[i..].chars().next().unwrap();
            out.push(c);
            i += c.len_utf8();
        }
    }
    // drop test modules: from `#[cfg(test)]` to the end of the item's braces
    while let Some(at) = out.find("#[cfg(test)]") {
        let Some(open) = out[at..].find('{').map(|k| at + k) else {
            break;
        };
        let semi = out[at..].find(';').map(|k| at + k);
        let end = if semi.is_some_and(|s| s < open) {
            semi.unwrap() + 1
        } else {
            let mut depth = 0;
            let mut end = out.len();
            for (k, c) in out[open..].char_indices() {
                match c {
                    '{' => depth += 1,
                    '}' => {
                        depth -= 1;
                        if depth == 0 {
                            end = open + k + 1;
                            break;
                        }
                    }
                    _ => {}
                }
            }
            end
        };
        out.replace_range(at..end, "");
    }
    out
}

/// Every path the code names, as segment lists starting at `crate`, `super`, `self` or
/// `foamfit`, with `{a, b::c}` groups expanded.
fn paths(code: &str) -> Vec<Vec<String>> {
    let mut found = Vec::new();
    let b = code.as_bytes();
    for start in ["crate::", "super::", "self::", "foamfit::"] {
        let mut from = 0;
        while let Some(k) = code[from..].find(start) {
            let at = from + k;
            from = at + start.len();
            if at > 0
                && (b[at - 1].is_ascii_alphanumeric() || b[at - 1] == b'_' || b[at - 1] == b':')
            {
                continue;
            }
            let mut end = at;
            let mut depth = 0;
            while end < b.len() {
                let c = b[end];
                if c == b'{' {
                    depth += 1;
                } else if c == b'}' {
                    if depth == 0 {
                        break;
                    }
                    depth -= 1;
                } else if !(c.is_ascii_alphanumeric()
                    || c == b'_'
                    || c == b':'
                    || c.is_ascii_whitespace()
                    || c == b','
                    || c == b'*')
                    || (depth == 0 && (c == b',' || c.is_ascii_whitespace()))
                {
                    break;
                }
                end += 1;
            }
            expand(&code[at..end], &mut found);
        }
    }
    found
}

fn expand(path: &str, out: &mut Vec<Vec<String>>) {
    let path: String = path.chars().filter(|c| !c.is_whitespace()).collect();
    match path.find('{') {
        None => out.push(
            path.split("::")
                .filter(|s| !s.is_empty())
                .map(String::from)
                .collect(),
        ),
        Some(open) => {
            let prefix = &path[..open];
            let inner = path[open + 1..]
                .strip_suffix('}')
                .unwrap_or(&path[open + 1..]);
            let (mut depth, mut last) = (0, 0);
            let mut parts = Vec::new();
            for (k, c) in inner.char_indices() {
                match c {
                    '{' => depth += 1,
                    '}' => depth -= 1,
                    ',' if depth == 0 => {
                        parts.push(&inner[last..k]);
                        last = k + 1;
                    }
                    _ => {}
                }
            }
            parts.push(&inner[last..]);
            for part in parts.into_iter().filter(|p| !p.is_empty()) {
                expand(&format!("{prefix}{part}"), out);
            }
        }
    }
}

struct Source {
    /// module path of each file (`numerics::fit::ga`), and the files by module path
    files: BTreeMap<Vec<String>, PathBuf>,
}

impl Source {
    fn read(src: &Path) -> Source {
        let mut files = BTreeMap::new();
        let mut stack = vec![src.to_path_buf()];
        while let Some(dir) = stack.pop() {
            for entry in fs::read_dir(&dir).unwrap() {
                let p = entry.unwrap().path();
                if p.is_dir() {
                    stack.push(p);
                } else if p.extension().is_some_and(|e| e == "rs") {
                    let rel = p.strip_prefix(src).unwrap().with_extension("");
                    let mut module: Vec<String> = rel
                        .iter()
                        .map(|s| s.to_string_lossy().into_owned())
                        .collect();
                    if matches!(
                        module.last().map(String::as_str),
                        Some("mod" | "lib" | "main")
                    ) {
                        module.pop();
                    }
                    files.insert(module, p);
                }
            }
        }
        Source { files }
    }

    /// The module a path names: resolved against `here`, cut to the longest prefix that
    /// is a file of the crate.
    fn target(&self, here: &[String], path: &[String]) -> Option<Vec<String>> {
        let (mut base, rest): (Vec<String>, &[String]) = match path.first()?.as_str() {
            "crate" | "foamfit" => (vec![], &path[1..]),
            "self" => (here.to_vec(), &path[1..]),
            "super" => {
                let ups = path.iter().take_while(|s| *s == "super").count();
                (
                    here[..here.len().saturating_sub(ups)].to_vec(),
                    &path[ups..],
                )
            }
            _ => return None,
        };
        // binary modules (src/cli) name the library as `foamfit::`
        if path[0] == "crate" && here.first().map(String::as_str) == Some("cli") {
            base = vec![];
        }
        let mut full = base;
        full.extend(rest.iter().cloned());
        (0..=full.len())
            .rev()
            .map(|n| full[..n].to_vec())
            .find(|m| self.files.contains_key(m) && !m.is_empty())
    }

    /// Edges between files: (from, to), self-edges and edges to a file's ancestors and
    /// descendants (a module's own `mod.rs` re-exports) left out.
    fn edges(&self) -> BTreeSet<(Vec<String>, Vec<String>)> {
        let mut edges = BTreeSet::new();
        for (module, file) in &self.files {
            let code = code_only(&fs::read_to_string(file).unwrap());
            for path in paths(&code) {
                if let Some(to) = self.target(module, &path) {
                    let related = to.starts_with(module) || module.starts_with(&to);
                    if !related {
                        edges.insert((module.clone(), to));
                    }
                }
            }
        }
        edges
    }
}

fn src_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

#[test]
fn every_module_uses_only_its_layer_and_those_below() {
    let source = Source::read(&src_dir());
    let edges = source.edges();
    assert!(
        edges.len() > 100,
        "the scan found only {} edges: is it reading the source?",
        edges.len()
    );
    let upward: Vec<String> = edges
        .iter()
        .filter(|(from, to)| rank(to) > rank(from))
        .map(|(from, to)| {
            format!(
                "{} (layer {}) uses {} (layer {})",
                from.join("::"),
                rank(from),
                to.join("::"),
                rank(to)
            )
        })
        .collect();
    assert!(
        upward.is_empty(),
        "uses against the layers:\n{}",
        upward.join("\n")
    );
}

#[test]
fn no_import_cycle_between_files() {
    let source = Source::read(&src_dir());
    let edges = source.edges();
    let mut next: BTreeMap<&Vec<String>, Vec<&Vec<String>>> = BTreeMap::new();
    for (from, to) in &edges {
        next.entry(from).or_default().push(to);
    }
    // a cycle exists iff some edge's target reaches its source
    let mut cycles = Vec::new();
    for (from, to) in &edges {
        let mut seen = BTreeSet::new();
        let mut stack = vec![to];
        let mut back = false;
        while let Some(m) = stack.pop() {
            if m == from {
                back = true;
                break;
            }
            if seen.insert(m) {
                stack.extend(next.get(m).into_iter().flatten());
            }
        }
        if back {
            cycles.push(format!("{} -> {}", from.join("::"), to.join("::")));
        }
    }
    assert!(
        cycles.is_empty(),
        "edges on an import cycle:\n{}",
        cycles.join("\n")
    );
}

#[test]
fn the_scan_sees_a_known_edge_and_ignores_comments() {
    let code = code_only("use crate::numerics::tensor::SymTensor; // crate::results::plot\n/* crate::cli */ let s = \"crate::openfoam\";\n#[cfg(test)]\nmod tests { use crate::results::vtk; }\n");
    let found = paths(&code);
    assert_eq!(
        found,
        vec![vec![
            "crate".to_string(),
            "numerics".into(),
            "tensor".into(),
            "SymTensor".into()
        ]]
    );
    let mut grouped = Vec::new();
    expand(
        "crate::openfoam::{format::dict::Dict, plugin}",
        &mut grouped,
    );
    assert_eq!(grouped.len(), 2);
    assert_eq!(grouped[1], vec!["crate", "openfoam", "plugin"]);
    assert_eq!(
        rank(&["openfoam".into(), "scene".into(), "plate".into()]),
        4
    );
}
