//! Reading an OpenFOAM `constant/polyMesh` (points, faces, owner, neighbour) for export.
//!
//! `points` (`vectorField`) and `faces` (`faceList`, or `faceCompactList`) are read in
//! ASCII only (what blockMesh writes with `writeFormat ascii`, as foamfit's cases do); a
//! binary file is refused with the hint to convert it (`foamFormatConvert -ascii`).
//! `owner` and `neighbour` go through [`crate::openfoam::format::field::read_label_list`] (ASCII or binary).

use crate::openfoam::format::error::{FoamError, Loc};
use std::path::Path;

/// A polyMesh: faces are point indices, internal faces first (`neighbour` is shorter).
#[derive(Debug, Clone, PartialEq)]
pub struct PolyMesh {
    pub points: Vec<[f64; 3]>,
    pub faces: Vec<Vec<usize>>,
    pub owner: Vec<usize>,
    pub neighbour: Vec<usize>,
    pub n_cells: usize,
}

fn invalid(path: &Path, msg: impl Into<String>) -> FoamError {
    FoamError::Invalid {
        path: path.to_path_buf(),
        loc: Loc {
            line: None,
            offset: 0,
        },
        entry: "mesh".into(),
        msg: msg.into(),
    }
}

/// The text after the `FoamFile { ... }` header and comments, and whether the header says
/// `format binary`.
fn body(path: &Path) -> Result<(String, Option<String>), FoamError> {
    let (_, bytes) = crate::openfoam::format::field::read_bytes(path)?;
    let text = String::from_utf8_lossy(&bytes).into_owned();
    // drop comments
    let mut clean = String::with_capacity(text.len());
    let mut it = text.chars().peekable();
    while let Some(c) = it.next() {
        if c == '/' && it.peek() == Some(&'/') {
            for d in it.by_ref() {
                if d == '\n' {
                    clean.push('\n');
                    break;
                }
            }
        } else if c == '/' && it.peek() == Some(&'*') {
            it.next();
            let mut prev = ' ';
            for d in it.by_ref() {
                if prev == '*' && d == '/' {
                    break;
                }
                prev = d;
            }
            clean.push(' ');
        } else {
            clean.push(c);
        }
    }
    let Some(h) = clean.find("FoamFile") else {
        return Ok((clean, None));
    };
    let close = clean[h..]
        .find('}')
        .map(|i| h + i)
        .ok_or_else(|| invalid(path, "unterminated FoamFile header"))?;
    let header = &clean[h..close];
    let class = header
        .split(';')
        .find_map(|e| e.trim().strip_prefix("class").map(|v| v.trim().to_string()));
    if header
        .split(';')
        .any(|e| e.split_whitespace().collect::<Vec<_>>() == ["format", "binary"])
    {
        return Err(invalid(
            path,
            "binary mesh file: export reads ASCII points/faces (run 'foamFormatConvert -ascii' \
             or set writeFormat ascii)",
        ));
    }
    Ok((clean[close + 1..].to_string(), class))
}

/// Tokens: numbers and the parentheses.
fn tokens(s: &str) -> Vec<&str> {
    let mut out = Vec::new();
    let b = s.as_bytes();
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        if c == b'(' || c == b')' {
            out.push(&s[i..i + 1]);
            i += 1;
        } else if c.is_ascii_whitespace() {
            i += 1;
        } else {
            let st = i;
            while i < b.len() && !b[i].is_ascii_whitespace() && b[i] != b'(' && b[i] != b')' {
                i += 1;
            }
            out.push(&s[st..i]);
        }
    }
    out
}

struct Cursor<'a> {
    toks: Vec<&'a str>,
    i: usize,
}

impl<'a> Cursor<'a> {
    fn next(&mut self) -> Option<&'a str> {
        let t = self.toks.get(self.i).copied();
        self.i += 1;
        t
    }
    fn expect(&mut self, want: &str) -> Option<()> {
        (self.next()? == want).then_some(())
    }
    fn count(&mut self, cap: usize) -> Option<usize> {
        self.next()?.parse::<usize>().ok().filter(|&n| n <= cap)
    }
}

/// Reads `constant/polyMesh/points`.
pub fn read_points(path: &Path) -> Result<Vec<[f64; 3]>, FoamError> {
    let (text, _) = body(path)?;
    let cap = text.len();
    let mut c = Cursor {
        toks: tokens(&text),
        i: 0,
    };
    let bad = || invalid(path, "expected 'N ( (x y z) ... )'");
    let n = c.count(cap).ok_or_else(bad)?;
    c.expect("(").ok_or_else(bad)?;
    let mut pts = Vec::with_capacity(n);
    for k in 0..n {
        let mut p = [0.0; 3];
        c.expect("(").ok_or_else(bad)?;
        for x in &mut p {
            *x = c
                .next()
                .and_then(|t| t.parse::<f64>().ok())
                .filter(|x| x.is_finite())
                .ok_or_else(|| invalid(path, format!("point {k}: not a finite (x y z)")))?;
        }
        c.expect(")").ok_or_else(bad)?;
        pts.push(p);
    }
    c.expect(")").ok_or_else(bad)?;
    Ok(pts)
}

/// Reads `constant/polyMesh/faces` (`faceList` or `faceCompactList`, ASCII).
pub fn read_faces(path: &Path) -> Result<Vec<Vec<usize>>, FoamError> {
    let (text, class) = body(path)?;
    let cap = text.len();
    let mut c = Cursor {
        toks: tokens(&text),
        i: 0,
    };
    let bad = || invalid(path, "expected 'N ( n(i j k ...) ... )'");
    let labels = |c: &mut Cursor| -> Result<Vec<usize>, FoamError> {
        let n = c.count(cap).ok_or_else(bad)?;
        c.expect("(").ok_or_else(bad)?;
        let mut v = Vec::with_capacity(n);
        for _ in 0..n {
            v.push(
                c.next()
                    .and_then(|t| t.parse::<usize>().ok())
                    .ok_or_else(bad)?,
            );
        }
        c.expect(")").ok_or_else(bad)?;
        Ok(v)
    };
    if class.as_deref() == Some("faceCompactList") {
        let offsets = labels(&mut c)?;
        let all = labels(&mut c)?;
        let mut faces = Vec::new();
        for w in offsets.windows(2) {
            if w[1] < w[0] || w[1] > all.len() {
                return Err(invalid(path, "faceCompactList offsets out of order"));
            }
            faces.push(all[w[0]..w[1]].to_vec());
        }
        return Ok(faces);
    }
    let n = c.count(cap).ok_or_else(bad)?;
    c.expect("(").ok_or_else(bad)?;
    let mut faces = Vec::with_capacity(n);
    for _ in 0..n {
        faces.push(labels(&mut c)?);
    }
    c.expect(")").ok_or_else(bad)?;
    Ok(faces)
}

/// Reads the polyMesh of `case` and checks its indices.
pub fn read_poly_mesh(case: &Path) -> Result<PolyMesh, FoamError> {
    let dir = case.join("constant").join("polyMesh");
    let points = read_points(&dir.join("points"))?;
    let faces = read_faces(&dir.join("faces"))?;
    let to_usize = |p: &Path, v: Vec<i64>| -> Result<Vec<usize>, FoamError> {
        v.into_iter()
            .map(|x| usize::try_from(x).map_err(|_| invalid(p, format!("negative label {x}"))))
            .collect()
    };
    let owner_path = dir.join("owner");
    let neighbour_path = dir.join("neighbour");
    let owner = to_usize(
        &owner_path,
        crate::openfoam::format::field::read_label_list(&owner_path)?,
    )?;
    let neighbour = to_usize(
        &neighbour_path,
        crate::openfoam::format::field::read_label_list(&neighbour_path)?,
    )?;
    if owner.len() != faces.len() || neighbour.len() > faces.len() {
        return Err(invalid(
            &dir,
            format!(
                "{} faces, {} owners, {} neighbours",
                faces.len(),
                owner.len(),
                neighbour.len()
            ),
        ));
    }
    if let Some(f) = faces
        .iter()
        .position(|f| f.iter().any(|&p| p >= points.len()) || f.len() < 3)
    {
        return Err(invalid(
            &dir.join("faces"),
            format!(
                "face {f}: fewer than 3 points or a point index >= {}",
                points.len()
            ),
        ));
    }
    let n_cells = owner
        .iter()
        .chain(&neighbour)
        .max()
        .map(|m| m + 1)
        .unwrap_or(0);
    Ok(PolyMesh {
        points,
        faces,
        owner,
        neighbour,
        n_cells,
    })
}
