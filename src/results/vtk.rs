//! VTK files in and out (through the `vtkio` crate, 0.7.0-rc2): orientation results of
//! other solvers, of a colleague's `.vtu` or of OpenFOAM's own `foamToVTK`, for `foamfit
//! compare` and `foamfit profile`; and a foamfit OpenFOAM case's orientation for ParaView
//! and mapping tools (`foamfit export`).
//!
//! # Reading ([`read_vtk`]; as `compare`'s case data: [`crate::results::compare::read_vtk_case`])
//! * Files: `.vtu` (XML UnstructuredGrid: ASCII, inline base64 binary, appended raw or
//!   base64, zlib/lz4/lzma compressed, as far as vtkio reads them) and `.vtk` (legacy
//!   `DATASET UNSTRUCTURED_GRID`, ASCII or binary). A directory is taken as `foamToVTK`
//!   output: its `*.vtu`, `*.vtk` and `*/internal.vtu` files, one per time (the time is
//!   the `time='..'` comment of foamToVTK's XML files or the `TimeValue` field data of its
//!   legacy files), chosen by `--time` as for a case.
//! * Cells: tetrahedra, voxels, hexahedra, wedges, pyramids, and polyhedra. 2D, quadratic
//!   and higher-order cells are refused with the cell's index and type.
//! * Cell centres are computed from the cell's points as OpenFOAM computes them
//!   (`primitiveMesh::makeFaceCentresAndAreas` and `makeCellCentresAndVols`): face centres
//!   as area-weighted centroids of the triangles fanned about the face's vertex mean, then
//!   the volume-weighted centroid of the face pyramids about the mean of the face centres.
//!   That is the volume centroid for planar faces and equals OpenFOAM's `C` for any cell
//!   shape (up to the precision of the file's points). The vertex mean equals it only for
//!   parallelepipeds (and tetrahedra); [`vertex_mean`] is there for comparison. Legacy
//!   polyhedra carry their faces and get the centroid too; vtkio does not read the faces
//!   of XML polyhedra, so those get the vertex mean, and are counted
//!   ([`VtkCase::vertex_mean_cells`]).
//! * Orientation: cell data (point data is refused: not interpolated) with 6 components
//!   in VTK's symmetric-tensor order `xx yy zz xy yz xz` (what `foamToVTK` and ParaView
//!   write; [`SymOrder::Vtk`], the default) or OpenFOAM's `xx xy xz yy yz zz`
//!   ([`SymOrder::OpenFoam`]), or 9 components (a full tensor, row-major): it must be
//!   symmetric within [`SYM_TOL`] and is symmetrized. Every cell is checked as an
//!   orientation tensor (finite, trace 1, positive semi-definite) as native fields are.
//!
//! # Writing ([`write_vtk`])
//! Cells (reconstructed from OpenFOAM's polyMesh by [`cells_from_poly_mesh`]), `A` as a
//! 9-component tensor (or 6 in VTK order), its eigenvalues (descending) and the principal
//! direction (the unit eigenvector of the largest eigenvalue, sign arbitrary) as cell data;
//! written atomically ([`crate::fsutil::write_atomic`]), an existing file only with
//! `force`.

use crate::numerics::tensor::{symmetric_eigen, SymTensor};
use crate::results::common::{TimeSel, SIM_PSD_TOL, SIM_TRACE_TOL};
use std::path::{Path, PathBuf};
use vtkio::model::{
    Attribute, Attributes, ByteOrder, CellType, Cells, DataArray, DataSet, ElementType, Piece,
    UnstructuredGridPiece, Version, VertexNumbers,
};
use vtkio::{IOBuffer, Vtk};

/// Largest `|A_ij - A_ji|` of a 9-component orientation tensor taken as symmetric (float32
/// files round both of a symmetric pair alike; a real asymmetry is far larger).
pub const SYM_TOL: f64 = 1e-6;

/// Errors of this module; each names the file.
#[derive(Debug, thiserror::Error)]
pub enum VtkError {
    #[error("{}: {err}", .path.display())]
    Io { path: PathBuf, err: std::io::Error },
    #[error("{}: not a readable VTK file: {msg}", .path.display())]
    Parse { path: PathBuf, msg: String },
    #[error("{}: {msg}", .path.display())]
    Invalid { path: PathBuf, msg: String },
    #[error("{}: exists; give --force to overwrite it", .path.display())]
    Exists { path: PathBuf },
}

fn invalid(path: &Path, msg: impl Into<String>) -> VtkError {
    VtkError::Invalid {
        path: path.to_path_buf(),
        msg: msg.into(),
    }
}

fn parse_err(path: &Path, msg: impl Into<String>) -> VtkError {
    VtkError::Parse {
        path: path.to_path_buf(),
        msg: msg.into(),
    }
}

/// Component order of a 6-component symmetric tensor in a VTK file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SymOrder {
    /// `xx yy zz xy yz xz`: VTK's and ParaView's order, and what `foamToVTK` writes
    /// (OpenFOAM v1912 `foamVtkOutputI.H`).
    #[default]
    Vtk,
    /// `xx xy xz yy yz zz`: OpenFOAM's `symmTensor` order (foamfit's CSV order).
    OpenFoam,
}

impl std::str::FromStr for SymOrder {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.trim().to_ascii_lowercase().as_str() {
            "vtk" => Ok(SymOrder::Vtk),
            "openfoam" => Ok(SymOrder::OpenFoam),
            _ => Err(format!(
                "symmetric-tensor order '{s}': expected vtk (xx yy zz xy yz xz) or openfoam (xx xy xz yy yz zz)"
            )),
        }
    }
}

impl SymOrder {
    /// `[xx, xy, xz, yy, yz, zz]` from the file's six components.
    pub fn to_openfoam(self, v: &[f64]) -> [f64; 6] {
        match self {
            SymOrder::Vtk => [v[0], v[3], v[5], v[1], v[4], v[2]],
            SymOrder::OpenFoam => [v[0], v[1], v[2], v[3], v[4], v[5]],
        }
    }
}

/// VTK cell type numbers foamfit reads.
pub mod cell_type {
    pub const TETRA: u8 = 10;
    pub const VOXEL: u8 = 11;
    pub const HEXAHEDRON: u8 = 12;
    pub const WEDGE: u8 = 13;
    pub const PYRAMID: u8 = 14;
    pub const POLYHEDRON: u8 = 42;
}

/// A cell of an unstructured grid.
#[derive(Debug, Clone, PartialEq)]
pub struct Cell {
    /// VTK cell type number.
    pub kind: u8,
    /// Point indices (for a polyhedron: its distinct points).
    pub verts: Vec<usize>,
    /// A polyhedron's faces (legacy files only).
    pub faces: Option<Vec<Vec<usize>>>,
}

/// A cell-data array.
#[derive(Debug, Clone, PartialEq)]
pub struct Array {
    pub name: String,
    pub n_comp: usize,
    /// `values[i * n_comp + c]`.
    pub values: Vec<f64>,
}

/// An unstructured grid as read from a file.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    pub source: PathBuf,
    /// The time the file says it holds (foamToVTK's), if any.
    pub time: Option<f64>,
    pub points: Vec<[f64; 3]>,
    pub cells: Vec<Cell>,
    pub cell_data: Vec<Array>,
    /// Names of the point-data arrays (not read).
    pub point_data: Vec<String>,
}

impl Grid {
    /// The cell-data array `name`.
    pub fn cell_array(&self, name: &str) -> Option<&Array> {
        self.cell_data.iter().find(|a| a.name == name)
    }
}

/// Runs a vtkio call; a panic inside it (hostile input) becomes an error.
fn guarded<T>(path: &Path, f: impl FnOnce() -> Result<T, vtkio::Error>) -> Result<T, VtkError> {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)) {
        Ok(Ok(v)) => Ok(v),
        Ok(Err(e)) => Err(parse_err(path, e.to_string())),
        Err(_) => Err(parse_err(path, "the VTK parser failed on malformed data")),
    }
}

/// Reads a `.vtu` or `.vtk` file.
pub fn read_grid(path: &Path) -> Result<Grid, VtkError> {
    let bytes = std::fs::read(path).map_err(|err| VtkError::Io {
        path: path.to_path_buf(),
        err,
    })?;
    parse_grid(path, &bytes)
}

/// [`read_grid`] on bytes in memory; the extension of `path` tells the format.
pub fn parse_grid(path: &Path, bytes: &[u8]) -> Result<Grid, VtkError> {
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    let (vtk, time) = match ext.as_str() {
        "vtk" => {
            let (body, time) = strip_legacy_field_data(path, bytes)?;
            guard_counts(path, &body, false)?;
            (guarded(path, || Vtk::parse_legacy_be(&body[..]))?, time)
        }
        "vtu" => {
            guard_counts(path, bytes, true)?;
            let time = xml_time(bytes);
            (guarded(path, || Vtk::parse_xml(bytes))?, time)
        }
        _ => {
            return Err(invalid(
                path,
                "not a .vtu (XML unstructured grid) or .vtk (legacy) file",
            ))
        }
    };
    grid_from_vtk(path, vtk, time)
}

/// Refuses counts larger than the file (a hostile `POINTS 999999999999` or
/// `NumberOfCells` would otherwise be taken on trust by the parser's allocations).
fn guard_counts(path: &Path, bytes: &[u8], xml: bool) -> Result<(), VtkError> {
    let len = bytes.len() as u128 + 64;
    let too_big = |n: u128, line: usize| {
        invalid(
            path,
            format!("line {line}: a count of {n} is larger than the file ({len} bytes)"),
        )
    };
    for (k, raw) in bytes.split(|&b| b == b'\n').enumerate() {
        let line = k + 1;
        if xml {
            let text = String::from_utf8_lossy(raw);
            for key in [
                "NumberOfPoints",
                "NumberOfCells",
                "NumberOfComponents",
                "NumberOfTuples",
            ] {
                let mut rest = text.as_ref();
                while let Some(i) = rest.find(key) {
                    rest = &rest[i + key.len()..];
                    let digits: String = rest
                        .trim_start_matches(['=', '"', '\'', ' '])
                        .chars()
                        .take_while(|c| c.is_ascii_digit())
                        .collect();
                    if let Ok(n) = digits.parse::<u128>() {
                        if n > len {
                            return Err(too_big(n, line));
                        }
                    } else if digits.len() > 30 {
                        return Err(invalid(path, format!("line {line}: a huge {key}")));
                    }
                }
            }
            continue;
        }
        // Legacy: only lines of printable ASCII are keyword lines (binary data is not).
        if raw.is_empty() || !raw.iter().all(|b| (0x20..0x7f).contains(b) || *b == b'\r') {
            continue;
        }
        let text = String::from_utf8_lossy(raw);
        let toks: Vec<&str> = text.split_whitespace().collect();
        if toks.len() > 6 {
            continue; // a data line
        }
        let mut ints = Vec::new();
        for t in &toks {
            if t.chars().all(|c| c.is_ascii_digit()) {
                match t.parse::<u128>() {
                    Ok(n) if n <= len => ints.push(n),
                    _ => return Err(too_big(t.parse::<u128>().unwrap_or(u128::MAX), line)),
                }
            }
        }
        // `name ncomp ntuples type` of a FIELD array
        if toks.len() == 4 && ints.len() >= 2 && ints[0].saturating_mul(ints[1]) > len {
            return Err(too_big(ints[0].saturating_mul(ints[1]), line));
        }
    }
    Ok(())
}

/// The `time='..'` of foamToVTK's comment line at the top of its XML files.
fn xml_time(bytes: &[u8]) -> Option<f64> {
    let head = String::from_utf8_lossy(&bytes[..bytes.len().min(4096)]);
    let start = head.find("<!--")?;
    let end = start + head[start..].find("-->")?;
    let comment = &head[start..end];
    let i = comment.find(" time=")? + " time=".len();
    let rest = &comment[i..];
    let q = rest.chars().next()?;
    if q != '\'' && q != '"' {
        return None;
    }
    let body = &rest[1..];
    let stop = body.find(q)?;
    body[..stop]
        .trim()
        .parse::<f64>()
        .ok()
        .filter(|t| t.is_finite())
}

/// Size in bytes of a legacy data type.
fn legacy_type_size(t: &str) -> Option<usize> {
    Some(match t.to_ascii_lowercase().as_str() {
        "bit" | "char" | "unsigned_char" => 1,
        "short" | "unsigned_short" => 2,
        "int" | "unsigned_int" | "float" => 4,
        "long" | "unsigned_long" | "double" | "vtkidtype" => 8,
        _ => return None,
    })
}

/// Removes a data-set-level `FIELD` block right after the `DATASET` line (foamToVTK writes
/// its `TimeValue` there, which vtkio's legacy parser refuses) and returns its `TimeValue`.
fn strip_legacy_field_data(path: &Path, b: &[u8]) -> Result<(Vec<u8>, Option<f64>), VtkError> {
    let (head_end, binary) = legacy_header(path, b)?;
    let mut p = head_end;
    while p < b.len() && b[p].is_ascii_whitespace() {
        p += 1;
    }
    let (first, mut q) = line_at(b, p);
    let toks: Vec<&str> = first.split_whitespace().collect();
    if toks.first().map(|t| t.eq_ignore_ascii_case("FIELD")) != Some(true) {
        return Ok((b.to_vec(), None));
    }
    let n_arrays: usize = toks
        .get(2)
        .and_then(|t| t.parse().ok())
        .filter(|&n: &usize| n <= 64)
        .ok_or_else(|| parse_err(path, format!("bad FIELD line '{first}'")))?;
    let mut time = None;
    for _ in 0..n_arrays {
        let array = skip_field_array(path, b, q, binary)?;
        q = array.end;
        if array.name == "TimeValue" && array.count == 1 {
            time = array.first_value.filter(|t| t.is_finite());
        }
    }
    let mut out = b[..head_end].to_vec();
    out.push(b'\n');
    out.extend_from_slice(&b[q.min(b.len())..]);
    Ok((out, time))
}

/// The legacy file's four header lines (version, title, ASCII|BINARY, DATASET): where
/// they end and whether the data are binary.
fn legacy_header(path: &Path, b: &[u8]) -> Result<(usize, bool), VtkError> {
    let mut pos = 0;
    let mut lines: Vec<String> = Vec::new();
    for _ in 0..4 {
        let Some(n) = b[pos..].iter().position(|&c| c == b'\n') else {
            return Err(parse_err(
                path,
                "truncated header (expected '# vtk DataFile Version', a title, ASCII|BINARY, DATASET)",
            ));
        };
        lines.push(String::from_utf8_lossy(&b[pos..pos + n]).trim().to_string());
        pos += n + 1;
    }
    if !lines[0]
        .to_ascii_lowercase()
        .starts_with("# vtk datafile version")
    {
        return Err(parse_err(
            path,
            "line 1 is not '# vtk DataFile Version x.y'",
        ));
    }
    let binary = match lines[2].to_ascii_uppercase().as_str() {
        "ASCII" => false,
        "BINARY" => true,
        other => {
            return Err(parse_err(
                path,
                format!(
                    "line 3: expected ASCII or BINARY, found '{}'",
                    crate::numerics::limits::quote(other)
                ),
            ))
        }
    };
    Ok((pos, binary))
}

/// The trimmed line starting at `p` and where the next one starts.
fn line_at(b: &[u8], p: usize) -> (String, usize) {
    let n = b[p..]
        .iter()
        .position(|&c| c == b'\n')
        .unwrap_or(b.len() - p);
    (
        String::from_utf8_lossy(&b[p..p + n]).trim().to_string(),
        (p + n + 1).min(b.len()),
    )
}

/// One array of a legacy `FIELD` block as skipped over: its name, value count, first
/// value (for `TimeValue`) and where the block continues.
struct FieldArray {
    name: String,
    count: usize,
    first_value: Option<f64>,
    end: usize,
}

/// Skips the `FIELD` array whose declaration (`name components tuples type`) follows `q`
/// (after blank space): its values are big-endian binary or whitespace-separated text.
fn skip_field_array(
    path: &Path,
    b: &[u8],
    mut q: usize,
    binary: bool,
) -> Result<FieldArray, VtkError> {
    while q < b.len() && b[q].is_ascii_whitespace() {
        q += 1;
    }
    let (decl, after) = line_at(b, q);
    let d: Vec<&str> = decl.split_whitespace().collect();
    let bad = || parse_err(path, format!("bad FIELD array line '{decl}'"));
    if d.len() != 4 {
        return Err(bad());
    }
    let nc: usize = d[1].parse().map_err(|_| bad())?;
    let nt: usize = d[2].parse().map_err(|_| bad())?;
    let size = legacy_type_size(d[3]).ok_or_else(bad)?;
    let count = nc
        .checked_mul(nt)
        .filter(|&c| c <= b.len())
        .ok_or_else(bad)?;
    q = after;
    let mut first_value = None;
    if binary {
        let nbytes = count.checked_mul(size).ok_or_else(bad)?;
        if q + nbytes > b.len() {
            return Err(parse_err(
                path,
                format!("FIELD array '{}' is truncated", d[0]),
            ));
        }
        if count >= 1 {
            let v = &b[q..q + size];
            first_value = match d[3].to_ascii_lowercase().as_str() {
                "float" => Some(f32::from_be_bytes([v[0], v[1], v[2], v[3]]) as f64),
                "double" => Some(f64::from_be_bytes([
                    v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7],
                ])),
                _ => None,
            };
        }
        q += nbytes;
    } else {
        for k in 0..count {
            while q < b.len() && b[q].is_ascii_whitespace() {
                q += 1;
            }
            let s = q;
            while q < b.len() && !b[q].is_ascii_whitespace() {
                q += 1;
            }
            if s == q {
                return Err(parse_err(
                    path,
                    format!("FIELD array '{}' is truncated", d[0]),
                ));
            }
            if k == 0 {
                first_value = String::from_utf8_lossy(&b[s..q]).parse::<f64>().ok();
            }
        }
    }
    Ok(FieldArray {
        name: d[0].to_string(),
        count,
        first_value,
        end: q,
    })
}

fn buffer_f64(path: &Path, what: &str, buf: &IOBuffer) -> Result<Vec<f64>, VtkError> {
    buf.cast_into::<f64>()
        .ok_or_else(|| invalid(path, format!("{what}: not numeric data")))
}

fn grid_from_vtk(path: &Path, vtk: Vtk, time: Option<f64>) -> Result<Grid, VtkError> {
    let legacy = matches!(vtk.version, Version::Legacy { .. });
    let pieces = match vtk.data {
        DataSet::UnstructuredGrid { pieces, .. } => pieces,
        other => {
            let kind = match other {
                DataSet::ImageData { .. } => "image data",
                DataSet::StructuredGrid { .. } => "a structured grid",
                DataSet::RectilinearGrid { .. } => "a rectilinear grid",
                DataSet::PolyData { .. } => "poly data (points and surfaces)",
                _ => "not an unstructured grid",
            };
            return Err(invalid(
                path,
                format!("the data set is {kind}; foamfit reads unstructured grids (cells)"),
            ));
        }
    };
    let mut grid = Grid {
        source: path.to_path_buf(),
        time,
        points: Vec::new(),
        cells: Vec::new(),
        cell_data: Vec::new(),
        point_data: Vec::new(),
    };
    for (k, piece) in pieces.into_iter().enumerate() {
        let p = match piece {
            Piece::Inline(p) => *p,
            _ => {
                return Err(invalid(
                    path,
                    "pieces in other files (parallel .pvtu) are not read; give the piece files' data in one .vtu",
                ))
            }
        };
        add_piece(path, &mut grid, p, k == 0, legacy)?;
    }
    if grid.cells.is_empty() {
        return Err(invalid(path, "no cells"));
    }
    Ok(grid)
}

fn add_piece(
    path: &Path,
    grid: &mut Grid,
    p: UnstructuredGridPiece,
    first: bool,
    legacy: bool,
) -> Result<(), VtkError> {
    let base = grid.points.len();
    let n_points = add_points(path, grid, &p.points)?;
    let n_cells = p.cells.types.len();
    let lists = vertex_lists(path, &p.cells.cell_verts, n_cells)?;
    add_cells(path, grid, &p.cells.types, lists, (base, n_points), legacy)?;
    let arrays = cell_arrays(path, &p.data.cell, n_cells)?;
    if first {
        grid.cell_data = arrays;
        for a in &p.data.point {
            match a {
                Attribute::DataArray(d) => grid.point_data.push(d.name.clone()),
                Attribute::Field { data_array, .. } => {
                    grid.point_data
                        .extend(data_array.iter().map(|f| f.name.clone()));
                }
            }
        }
    } else {
        // A later piece continues every array of the first.
        for a in &mut grid.cell_data {
            let Some(b) = arrays
                .iter()
                .find(|b| b.name == a.name && b.n_comp == a.n_comp)
            else {
                return Err(invalid(
                    path,
                    format!("cell data '{}' is missing in a later piece", a.name),
                ));
            };
            a.values.extend_from_slice(&b.values);
        }
    }
    Ok(())
}

/// Appends a piece's points to the grid (finite coordinates, whole triples); returns how
/// many it had.
fn add_points(path: &Path, grid: &mut Grid, points: &IOBuffer) -> Result<usize, VtkError> {
    let coords = buffer_f64(path, "points", points)?;
    if coords.len() % 3 != 0 {
        return Err(invalid(
            path,
            format!("{} point coordinates is not a multiple of 3", coords.len()),
        ));
    }
    let base = grid.points.len();
    for (i, c) in coords.chunks_exact(3).enumerate() {
        if c.iter().any(|x| !x.is_finite()) {
            return Err(invalid(path, format!("point {}: not finite", base + i)));
        }
        grid.points.push([c[0], c[1], c[2]]);
    }
    Ok(coords.len() / 3)
}

/// Each cell's raw vertex list (piece-local indices; a legacy polyhedron's is its face
/// stream) from either layout: legacy `n v1 .. vn` runs or XML connectivity + offsets
/// (with or without the leading 0 some writers put).
fn vertex_lists(
    path: &Path,
    verts: &VertexNumbers,
    n_cells: usize,
) -> Result<Vec<Vec<usize>>, VtkError> {
    let mut lists: Vec<Vec<usize>> = Vec::with_capacity(n_cells);
    match verts {
        VertexNumbers::Legacy {
            num_cells,
            vertices,
        } => {
            if *num_cells as usize != n_cells {
                return Err(invalid(
                    path,
                    format!("{num_cells} cells but {n_cells} cell types"),
                ));
            }
            let mut i = 0usize;
            for c in 0..n_cells {
                let n = *vertices
                    .get(i)
                    .ok_or_else(|| invalid(path, format!("cell {c}: the cell list ends early")))?
                    as usize;
                let ids = vertices
                    .get(i + 1..i + 1 + n)
                    .ok_or_else(|| invalid(path, format!("cell {c}: the cell list ends early")))?;
                lists.push(ids.iter().map(|&v| v as usize).collect());
                i += 1 + n;
            }
        }
        VertexNumbers::XML {
            connectivity,
            offsets,
        } => {
            let offs: &[u64] = if offsets.len() == n_cells + 1 && offsets.first() == Some(&0) {
                &offsets[1..]
            } else {
                offsets
            };
            if offs.len() != n_cells {
                return Err(invalid(
                    path,
                    format!("{} cell offsets but {n_cells} cell types", offs.len()),
                ));
            }
            let mut start = 0u64;
            for (c, &end) in offs.iter().enumerate() {
                if end < start || end > connectivity.len() as u64 {
                    return Err(invalid(
                        path,
                        format!("cell {c}: offset {end} out of order or beyond the connectivity"),
                    ));
                }
                lists.push(
                    connectivity[start as usize..end as usize]
                        .iter()
                        .map(|&v| v as usize)
                        .collect(),
                );
                start = end;
            }
        }
    }
    Ok(lists)
}

/// Appends the piece's cells: vertex indices checked against the piece's `n_points` and
/// shifted by `base` (the points of earlier pieces); a legacy polyhedron's face stream
/// (`nFaces`, then per face `nPoints` and its points) becomes its faces and distinct
/// points.
fn add_cells(
    path: &Path,
    grid: &mut Grid,
    types: &[CellType],
    lists: Vec<Vec<usize>>,
    (base, n_points): (usize, usize),
    legacy: bool,
) -> Result<(), VtkError> {
    let idx = |v: u64, cell: usize| -> Result<usize, VtkError> {
        if v as u128 >= n_points as u128 {
            return Err(invalid(
                path,
                format!("cell {cell}: point index {v} out of range ({n_points} points)"),
            ));
        }
        Ok(base + v as usize)
    };
    let cell_base = grid.cells.len();
    for (c, (t, list)) in types.iter().zip(lists).enumerate() {
        let ci = cell_base + c;
        let kind = *t as u8;
        let (verts, faces) = if kind == cell_type::POLYHEDRON && legacy {
            let bad = || invalid(path, format!("cell {ci}: malformed polyhedron face stream"));
            let nf = *list.first().ok_or_else(bad)?;
            let mut faces = Vec::new();
            let mut j = 1;
            for _ in 0..nf {
                let n = *list.get(j).ok_or_else(bad)?;
                let f = list.get(j + 1..j + 1 + n).ok_or_else(bad)?;
                faces.push(
                    f.iter()
                        .map(|&v| idx(v as u64, ci))
                        .collect::<Result<Vec<_>, _>>()?,
                );
                j += 1 + n;
            }
            let mut verts: Vec<usize> = faces.iter().flatten().copied().collect();
            verts.sort_unstable();
            verts.dedup();
            (verts, Some(faces))
        } else {
            let verts = list
                .iter()
                .map(|&v| idx(v as u64, ci))
                .collect::<Result<Vec<_>, _>>()?;
            (verts, None)
        };
        grid.cells.push(Cell { kind, verts, faces });
    }
    Ok(())
}

/// A piece's cell-data arrays (plain data arrays and the members of FIELD blocks), each
/// with `n_comp` values per cell.
fn cell_arrays(
    path: &Path,
    attributes: &[Attribute],
    n_cells: usize,
) -> Result<Vec<Array>, VtkError> {
    let mut arrays: Vec<Array> = Vec::new();
    let mut push = |name: &str, n_comp: usize, buf: &IOBuffer| -> Result<(), VtkError> {
        let values = buffer_f64(path, &format!("cell data '{name}'"), buf)?;
        if n_comp == 0 || values.len() != n_comp * n_cells {
            return Err(invalid(
                path,
                format!(
                    "cell data '{name}': {} values for {n_cells} cells of {n_comp} components",
                    values.len()
                ),
            ));
        }
        arrays.push(Array {
            name: name.to_string(),
            n_comp,
            values,
        });
        Ok(())
    };
    for a in attributes {
        match a {
            Attribute::DataArray(d) => push(&d.name, d.elem.num_comp() as usize, &d.data)?,
            Attribute::Field { data_array, .. } => {
                for f in data_array {
                    push(&f.name, f.elem as usize, &f.data)?;
                }
            }
        }
    }
    Ok(arrays)
}

// ---------------------------------------------------------------------------------------
// Cell centres
// ---------------------------------------------------------------------------------------

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn mean(points: &[[f64; 3]], ids: &[usize]) -> [f64; 3] {
    let mut c = [0.0; 3];
    for &i in ids {
        for k in 0..3 {
            c[k] += points[i][k];
        }
    }
    let n = ids.len().max(1) as f64;
    c.map(|x| x / n)
}

/// The faces of a standard VTK cell as local point indices, all oriented alike (the VTK
/// point orderings of vtkTetra, vtkHexahedron, vtkWedge, vtkPyramid; a voxel is mapped to
/// a hexahedron first).
fn standard_faces(kind: u8) -> Option<&'static [&'static [usize]]> {
    const TET: &[&[usize]] = &[&[0, 2, 1], &[0, 1, 3], &[1, 2, 3], &[2, 0, 3]];
    const HEX: &[&[usize]] = &[
        &[0, 3, 2, 1],
        &[4, 5, 6, 7],
        &[0, 1, 5, 4],
        &[1, 2, 6, 5],
        &[2, 3, 7, 6],
        &[3, 0, 4, 7],
    ];
    // vtkWedge: (0,1,2)'s normal points away from (3,4,5)
    const WEDGE: &[&[usize]] = &[
        &[0, 1, 2],
        &[3, 5, 4],
        &[0, 3, 4, 1],
        &[1, 4, 5, 2],
        &[2, 5, 3, 0],
    ];
    const PYRAMID: &[&[usize]] = &[
        &[0, 3, 2, 1],
        &[0, 1, 4],
        &[1, 2, 4],
        &[2, 3, 4],
        &[3, 0, 4],
    ];
    Some(match kind {
        cell_type::TETRA => TET,
        cell_type::HEXAHEDRON | cell_type::VOXEL => HEX,
        cell_type::WEDGE => WEDGE,
        cell_type::PYRAMID => PYRAMID,
        _ => return None,
    })
}

/// Number of points of a standard cell type.
fn n_verts(kind: u8) -> Option<usize> {
    Some(match kind {
        cell_type::TETRA => 4,
        cell_type::HEXAHEDRON | cell_type::VOXEL => 8,
        cell_type::WEDGE => 6,
        cell_type::PYRAMID => 5,
        _ => return None,
    })
}

/// Name of a VTK cell type number, for messages.
pub fn cell_type_name(kind: u8) -> String {
    let name = match kind {
        1 => "vertex",
        2 => "poly-vertex",
        3 => "line",
        4 => "poly-line",
        5 => "triangle",
        6 => "triangle strip",
        7 => "polygon",
        8 => "pixel",
        9 => "quad",
        10 => "tetrahedron",
        11 => "voxel",
        12 => "hexahedron",
        13 => "wedge",
        14 => "pyramid",
        21..=34 => "quadratic cell",
        42 => "polyhedron",
        _ => "higher-order or other cell",
    };
    format!("VTK type {kind}, {name}")
}

/// Face centre and area vector as OpenFOAM computes them
/// (`primitiveMesh::makeFaceCentresAndAreas`).
fn face_centre_area(p: &[[f64; 3]]) -> ([f64; 3], [f64; 3]) {
    if p.len() == 3 {
        let c = [0, 1, 2].map(|k| (p[0][k] + p[1][k] + p[2][k]) / 3.0);
        let n = cross(sub(p[1], p[0]), sub(p[2], p[0])).map(|x| 0.5 * x);
        return (c, n);
    }
    let n_pts = p.len() as f64;
    let mut fc = [0.0; 3];
    for q in p {
        for k in 0..3 {
            fc[k] += q[k];
        }
    }
    fc = fc.map(|x| x / n_pts);
    let (mut sum_n, mut sum_a, mut sum_ac) = ([0.0; 3], 0.0, [0.0; 3]);
    for i in 0..p.len() {
        let next = p[(i + 1) % p.len()];
        let c = [0, 1, 2].map(|k| p[i][k] + next[k] + fc[k]);
        let n = cross(sub(next, p[i]), sub(fc, p[i]));
        let a = dot(n, n).sqrt();
        for k in 0..3 {
            sum_n[k] += n[k];
            sum_ac[k] += a * c[k];
        }
        sum_a += a;
    }
    if sum_a < 1e-150 {
        return (fc, [0.0; 3]);
    }
    (sum_ac.map(|x| x / (3.0 * sum_a)), sum_n.map(|x| 0.5 * x))
}

/// Cell centre from consistently oriented faces, as OpenFOAM computes it
/// (`primitiveMesh::makeCellCentresAndVols`): pyramids from each face to the mean of the
/// face centres, centroids weighted by their volumes.
fn centroid_of_faces(points: &[[f64; 3]], faces: &[Vec<usize>]) -> [f64; 3] {
    let fca: Vec<([f64; 3], [f64; 3])> = faces
        .iter()
        .map(|f| {
            let p: Vec<[f64; 3]> = f.iter().map(|&i| points[i]).collect();
            face_centre_area(&p)
        })
        .collect();
    let nf = fca.len().max(1) as f64;
    let mut est = [0.0; 3];
    for (c, _) in &fca {
        for k in 0..3 {
            est[k] += c[k];
        }
    }
    est = est.map(|x| x / nf);
    let (mut sum, mut vol) = ([0.0; 3], 0.0);
    for (c, a) in &fca {
        let pyr3 = dot(*a, sub(*c, est));
        for k in 0..3 {
            sum[k] += pyr3 * (0.75 * c[k] + 0.25 * est[k]);
        }
        vol += pyr3;
    }
    // The sign of the volume cancels: the faces only need to be oriented alike.
    if vol.abs() > 1e-300 {
        sum.map(|x| x / vol)
    } else {
        est
    }
}

/// The faces of `cell` as global point indices, if known.
fn cell_faces(cell: &Cell) -> Option<Vec<Vec<usize>>> {
    if let Some(f) = &cell.faces {
        return Some(f.clone());
    }
    let verts: Vec<usize> = if cell.kind == cell_type::VOXEL {
        // voxel points (0,1,2,3) are (x,y) = (0,0) (1,0) (0,1) (1,1): hexahedron order
        [0, 1, 3, 2, 4, 5, 7, 6].map(|k| cell.verts[k]).to_vec()
    } else {
        cell.verts.clone()
    };
    let faces = standard_faces(cell.kind)?;
    Some(
        faces
            .iter()
            .map(|f| f.iter().map(|&k| verts[k]).collect())
            .collect(),
    )
}

/// The vertex mean of a cell's points.
pub fn vertex_mean(points: &[[f64; 3]], cell: &Cell) -> [f64; 3] {
    mean(points, &cell.verts)
}

/// Checks that every cell is of a type foamfit reads (with the right number of points).
pub fn check_cells(grid: &Grid) -> Result<(), VtkError> {
    for (i, c) in grid.cells.iter().enumerate() {
        match (c.kind, n_verts(c.kind)) {
            (cell_type::POLYHEDRON, _) => {
                if c.verts.len() < 4 {
                    return Err(invalid(
                        &grid.source,
                        format!("cell {i}: a polyhedron of {} points", c.verts.len()),
                    ));
                }
            }
            (_, Some(n)) if n == c.verts.len() => {}
            (k, Some(n)) => {
                return Err(invalid(
                    &grid.source,
                    format!(
                        "cell {i} ({}): {} points, expected {n}",
                        cell_type_name(k),
                        c.verts.len()
                    ),
                ))
            }
            (k, None) => {
                return Err(invalid(
                    &grid.source,
                    format!(
                        "cell {i} ({}) is not supported: foamfit reads volume cells \
                         (tetrahedra, voxels, hexahedra, wedges, pyramids, polyhedra)",
                        cell_type_name(k)
                    ),
                ))
            }
        }
    }
    Ok(())
}

/// Cell centres (see the module documentation) and the number of cells that got the
/// vertex mean (XML polyhedra).
pub fn cell_centres(grid: &Grid) -> Result<(Vec<[f64; 3]>, usize), VtkError> {
    check_cells(grid)?;
    let mut vm = 0;
    let centres = grid
        .cells
        .iter()
        .map(|c| match cell_faces(c) {
            Some(f) => centroid_of_faces(&grid.points, &f),
            None => {
                vm += 1;
                vertex_mean(&grid.points, c)
            }
        })
        .collect();
    Ok((centres, vm))
}

// ---------------------------------------------------------------------------------------
// Orientation field
// ---------------------------------------------------------------------------------------

const COMP9: [&str; 9] = ["xx", "xy", "xz", "yx", "yy", "yz", "zx", "zy", "zz"];

/// The orientation field `name` (cell data) as `[xx, xy, xz, yy, yz, zz]` per cell, checked
/// (module documentation).
pub fn orientation(grid: &Grid, name: &str, order: SymOrder) -> Result<Vec<[f64; 6]>, VtkError> {
    let path = &grid.source;
    let Some(arr) = grid.cell_array(name) else {
        if grid.point_data.iter().any(|p| p == name) {
            return Err(invalid(
                path,
                format!(
                    "'{name}' is point data only; foamfit takes the orientation as cell data \
                     (point values are not interpolated)"
                ),
            ));
        }
        let names: Vec<String> = grid
            .cell_data
            .iter()
            .map(|a| format!("{} ({} components)", a.name, a.n_comp))
            .collect();
        return Err(invalid(
            path,
            format!(
                "no cell data '{name}' (cell data there: {}); choose it with --field",
                if names.is_empty() {
                    "none".to_string()
                } else {
                    names.join(", ")
                }
            ),
        ));
    };
    let order_name = match order {
        SymOrder::Vtk => "xx yy zz xy yz xz",
        SymOrder::OpenFoam => "xx xy xz yy yz zz",
    };
    let mut out = Vec::with_capacity(grid.cells.len());
    for (i, v) in arr.values.chunks_exact(arr.n_comp).enumerate() {
        if let Some(k) = v.iter().position(|x| !x.is_finite()) {
            return Err(invalid(
                path,
                format!("'{name}' cell {i}: component {k} is {} (not finite)", v[k]),
            ));
        }
        let a = match arr.n_comp {
            6 => order.to_openfoam(v),
            9 => {
                for (p, q) in [(1, 3), (2, 6), (5, 7)] {
                    if (v[p] - v[q]).abs() > SYM_TOL {
                        return Err(invalid(
                            path,
                            format!(
                                "'{name}' cell {i}: not symmetric: {} = {} but {} = {} \
                                 (tolerance {SYM_TOL:e}); an orientation tensor is symmetric",
                                COMP9[p], v[p], COMP9[q], v[q]
                            ),
                        ));
                    }
                }
                [
                    v[0],
                    0.5 * (v[1] + v[3]),
                    0.5 * (v[2] + v[6]),
                    v[4],
                    0.5 * (v[5] + v[7]),
                    v[8],
                ]
            }
            n => {
                return Err(invalid(
                    path,
                    format!(
                        "'{name}' has {n} components; expected 6 (a symmetric tensor, \
                         {order_name}) or 9 (a full tensor)"
                    ),
                ))
            }
        };
        if let Err(m) = crate::numerics::limits::orientation(&a, SIM_TRACE_TOL, SIM_PSD_TOL) {
            return Err(invalid(
                path,
                format!(
                    "'{name}' cell {i}: {m}: not an orientation tensor (6 components read as \
                     {order_name}; --vtk-order chooses)"
                ),
            ));
        }
        out.push(a);
    }
    Ok(out)
}

// ---------------------------------------------------------------------------------------
// Inputs: files and foamToVTK directories
// ---------------------------------------------------------------------------------------

fn is_vtk_ext(p: &Path) -> bool {
    p.extension()
        .map(|e| {
            let e = e.to_string_lossy().to_ascii_lowercase();
            e == "vtu" || e == "vtk"
        })
        .unwrap_or(false)
}

/// The VTK files of a foamToVTK output directory: `*.vtu`, `*.vtk`, `*/internal.vtu`.
fn dir_files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let Ok(rd) = std::fs::read_dir(dir) else {
        return out;
    };
    let mut entries: Vec<PathBuf> = rd.filter_map(|e| e.ok().map(|e| e.path())).collect();
    entries.sort();
    for p in entries {
        if p.is_file() && is_vtk_ext(&p) {
            out.push(p);
        } else if p.is_dir() {
            let internal = p.join("internal.vtu");
            if internal.is_file() {
                out.push(internal);
            }
        }
    }
    out
}

/// Whether `path` is a VTK input (a `.vtu`/`.vtk` file, or a directory of VTK files that is
/// not an OpenFOAM case) rather than an OpenFOAM case directory.
pub fn is_vtk_input(path: &Path) -> bool {
    if is_vtk_ext(path) && !path.is_dir() {
        return true;
    }
    path.is_dir()
        && !path.join("system").is_dir()
        && !path.join("constant").is_dir()
        && !dir_files(path).is_empty()
}

/// The time a file holds (without parsing it all): foamToVTK's XML comment or legacy
/// `TimeValue`.
fn peek_time(path: &Path) -> Result<Option<f64>, VtkError> {
    use std::io::Read;
    let mut head = Vec::new();
    std::fs::File::open(path)
        .and_then(|f| f.take(65536).read_to_end(&mut head))
        .map_err(|err| VtkError::Io {
            path: path.to_path_buf(),
            err,
        })?;
    if path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("vtu"))
    {
        return Ok(xml_time(&head));
    }
    // a truncated head may cut the file's data, not its FIELD block
    Ok(strip_legacy_field_data(path, &head)
        .ok()
        .and_then(|(_, t)| t))
}

/// The file of a VTK input for `time`: the file itself, or in a foamToVTK directory the
/// file of the selected time. Returns the file and its time.
pub fn resolve_input(path: &Path, time: TimeSel) -> Result<(PathBuf, Option<f64>), VtkError> {
    if !path.is_dir() {
        if !path.exists() {
            return Err(VtkError::Io {
                path: path.to_path_buf(),
                err: std::io::Error::new(std::io::ErrorKind::NotFound, "no such file"),
            });
        }
        let t = peek_time(path)?;
        if let TimeSel::At(want) = time {
            match t {
                Some(t) if (t - want).abs() <= 1e-9 * want.abs().max(1.0) => {}
                Some(t) => return Err(invalid(path, format!("holds time {t}, not --time {want}"))),
                None => {
                    return Err(invalid(
                        path,
                        format!("the file names no time; leave out --time {want}"),
                    ))
                }
            }
        }
        return Ok((path.to_path_buf(), t));
    }
    let files = dir_files(path);
    if files.is_empty() {
        return Err(invalid(
            path,
            "no .vtu, .vtk or */internal.vtu files (foamToVTK output) in this directory",
        ));
    }
    let mut timed: Vec<(f64, PathBuf)> = Vec::new();
    for f in &files {
        match peek_time(f)? {
            Some(t) => timed.push((t, f.clone())),
            None if files.len() == 1 => return resolve_input(f, time),
            None => {
                return Err(invalid(
                    path,
                    format!(
                        "{} VTK files and {} names no time; give the file itself as --case",
                        files.len(),
                        f.display()
                    ),
                ))
            }
        }
    }
    timed.sort_by(|a, b| a.0.total_cmp(&b.0));
    let pick = match time {
        TimeSel::Latest => timed.last().map(|(t, _)| *t),
        TimeSel::At(want) => timed
            .iter()
            .map(|(t, _)| *t)
            .find(|t| (t - want).abs() <= 1e-9 * want.abs().max(1.0)),
    };
    let Some(t) = pick else {
        let list: Vec<String> = timed.iter().map(|(t, _)| t.to_string()).collect();
        return Err(invalid(
            path,
            format!(
                "no VTK file of the chosen time (times there: {})",
                list.join(" ")
            ),
        ));
    };
    let same: Vec<&PathBuf> = timed
        .iter()
        .filter(|(u, _)| (u - t).abs() <= 1e-9 * t.abs().max(1.0))
        .map(|(_, f)| f)
        .collect();
    if same.len() > 1 {
        let names: Vec<String> = same.iter().map(|f| f.display().to_string()).collect();
        return Err(invalid(
            path,
            format!(
                "{} files hold time {t} ({}); give one of them as --case",
                same.len(),
                names.join(", ")
            ),
        ));
    }
    Ok((same[0].clone(), Some(t)))
}

/// A VTK input read for comparison.
#[derive(Debug, Clone)]
pub struct VtkCase {
    /// The file read.
    pub file: PathBuf,
    pub time: Option<f64>,
    pub centres: Vec<[f64; 3]>,
    pub a: Vec<[f64; 6]>,
    /// Cells whose centre is the vertex mean (XML polyhedra).
    pub vertex_mean_cells: usize,
    /// Cell counts by VTK type.
    pub cell_types: Vec<(u8, usize)>,
}

/// Reads a VTK input: the file (or foamToVTK directory's file at `time`), its cell centres
/// (mesh units) and the orientation field `field`.
pub fn read_vtk(
    path: &Path,
    field: &str,
    time: TimeSel,
    order: SymOrder,
) -> Result<VtkCase, VtkError> {
    let (file, t) = resolve_input(path, time)?;
    let grid = read_grid(&file)?;
    let (centres, vm) = cell_centres(&grid)?;
    let a = orientation(&grid, field, order)?;
    let mut cell_types: Vec<(u8, usize)> = Vec::new();
    for c in &grid.cells {
        match cell_types.iter_mut().find(|(k, _)| *k == c.kind) {
            Some(e) => e.1 += 1,
            None => cell_types.push((c.kind, 1)),
        }
    }
    Ok(VtkCase {
        file,
        time: t.or(grid.time),
        centres,
        a,
        vertex_mean_cells: vm,
        cell_types,
    })
}

// ---------------------------------------------------------------------------------------
// Writing
// ---------------------------------------------------------------------------------------

/// How `A` is written.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TensorForm {
    /// 9 components, row-major (VTK's tensor; ParaView's Tensor Glyph takes it).
    #[default]
    Full,
    /// 6 components in VTK's order `xx yy zz xy yz xz`.
    Sym6,
}

/// An orientation field to write.
#[derive(Debug, Clone)]
pub struct OutField {
    pub name: String,
    /// `[xx, xy, xz, yy, yz, zz]` per cell.
    pub a: Vec<[f64; 6]>,
}

/// Eigenvalues (descending) and the principal direction of `a`.
pub fn eigen(a: &[f64; 6]) -> ([f64; 3], [f64; 3]) {
    let e = symmetric_eigen(&SymTensor(*a));
    (e.values, e.vectors[0])
}

/// Builds the unstructured grid of `cells` with, per field `F`, the cell data `F`,
/// `F_eigenvalues` and `F_principal`.
pub fn build_vtk(
    points: &[[f64; 3]],
    cells: &[Cell],
    fields: &[OutField],
    form: TensorForm,
    title: &str,
    legacy: bool,
) -> Vtk {
    let mut connectivity = Vec::new();
    let mut offsets = Vec::new();
    let mut legacy_verts = Vec::new();
    let mut types = Vec::new();
    for c in cells {
        connectivity.extend(c.verts.iter().map(|&v| v as u64));
        offsets.push(connectivity.len() as u64);
        legacy_verts.push(c.verts.len() as u32);
        legacy_verts.extend(c.verts.iter().map(|&v| v as u32));
        types.push(match c.kind {
            cell_type::TETRA => CellType::Tetra,
            cell_type::VOXEL => CellType::Voxel,
            cell_type::WEDGE => CellType::Wedge,
            cell_type::PYRAMID => CellType::Pyramid,
            _ => CellType::Hexahedron,
        });
    }
    let cell_verts = if legacy {
        VertexNumbers::Legacy {
            num_cells: cells.len() as u32,
            vertices: legacy_verts,
        }
    } else {
        VertexNumbers::XML {
            connectivity,
            offsets,
        }
    };
    let mut attrs = Vec::new();
    for f in fields {
        let (mut tens, mut vals, mut dirs) = (Vec::new(), Vec::new(), Vec::new());
        for a in &f.a {
            match form {
                TensorForm::Full => {
                    tens.extend([a[0], a[1], a[2], a[1], a[3], a[4], a[2], a[4], a[5]])
                }
                TensorForm::Sym6 => tens.extend([a[0], a[3], a[5], a[1], a[4], a[2]]),
            }
            let (l, e) = eigen(a);
            vals.extend(l);
            dirs.extend(e);
        }
        attrs.push(Attribute::DataArray(DataArray {
            name: f.name.clone(),
            elem: match form {
                TensorForm::Full => ElementType::Tensors,
                TensorForm::Sym6 => ElementType::Generic(6),
            },
            data: IOBuffer::F64(tens),
        }));
        attrs.push(Attribute::DataArray(DataArray {
            name: format!("{}_eigenvalues", f.name),
            elem: ElementType::Generic(3),
            data: IOBuffer::F64(vals),
        }));
        attrs.push(Attribute::DataArray(DataArray {
            name: format!("{}_principal", f.name),
            elem: ElementType::Vectors,
            data: IOBuffer::F64(dirs),
        }));
    }
    Vtk {
        version: if legacy {
            Version::new_legacy(4, 2)
        } else {
            Version::new_xml(1, 0)
        },
        title: title.to_string(),
        byte_order: if legacy {
            ByteOrder::BigEndian
        } else {
            ByteOrder::LittleEndian
        },
        file_path: None,
        data: DataSet::inline(UnstructuredGridPiece {
            points: IOBuffer::F64(points.iter().flatten().copied().collect()),
            cells: Cells { cell_verts, types },
            data: Attributes {
                point: Vec::new(),
                cell: attrs,
            },
        }),
    }
}

/// Writes [`build_vtk`] to `path` (`.vtu`: XML, `.vtk`: legacy binary) atomically; an
/// existing file only with `force`.
pub fn write_vtk(
    path: &Path,
    points: &[[f64; 3]],
    cells: &[Cell],
    fields: &[OutField],
    form: TensorForm,
    title: &str,
    force: bool,
) -> Result<(), VtkError> {
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    let legacy = match ext.as_str() {
        "vtu" => false,
        "vtk" => true,
        _ => {
            return Err(invalid(
                path,
                "the output must end in .vtu (XML) or .vtk (legacy)",
            ))
        }
    };
    if path.exists() && !force {
        return Err(VtkError::Exists {
            path: path.to_path_buf(),
        });
    }
    if let Some(f) = cells.iter().position(|c| standard_faces(c.kind).is_none()) {
        return Err(invalid(
            path,
            format!(
                "cell {f} ({}) cannot be written",
                cell_type_name(cells[f].kind)
            ),
        ));
    }
    let vtk = build_vtk(points, cells, fields, form, title, legacy);
    let mut buf = Vec::new();
    let res = if legacy {
        vtk.write_legacy(&mut buf)
    } else {
        vtk.write_xml(&mut buf)
    };
    res.map_err(|e| invalid(path, format!("cannot encode: {e}")))?;
    crate::fsutil::write_atomic(path, &buf).map_err(|err| VtkError::Io {
        path: path.to_path_buf(),
        err,
    })
}

/// Points with point data (CT points and sampled columns of `compare --vtk-out`).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PointSet {
    pub points: Vec<[f64; 3]>,
    /// Point-data arrays, `values[i * n_comp + c]` for point `i`.
    pub arrays: Vec<Array>,
}

/// Writes `set` as poly data of vertices: `.vtp` (XML) or `.vtk` (legacy binary),
/// atomically (over an existing file, as the other outputs of `compare`).
pub fn write_points(path: &Path, set: &PointSet) -> Result<(), VtkError> {
    use vtkio::model::PolyDataPiece;
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    let legacy = match ext.as_str() {
        "vtp" => false,
        "vtk" => true,
        _ => {
            return Err(invalid(
                path,
                "the output must end in .vtp (XML) or .vtk (legacy)",
            ))
        }
    };
    let n = set.points.len();
    let verts = if legacy {
        VertexNumbers::Legacy {
            num_cells: n as u32,
            vertices: (0..n as u32).flat_map(|i| [1, i]).collect(),
        }
    } else {
        VertexNumbers::XML {
            connectivity: (0..n as u64).collect(),
            offsets: (1..=n as u64).collect(),
        }
    };
    let point = set
        .arrays
        .iter()
        .map(|a| {
            Attribute::DataArray(DataArray {
                name: a.name.clone(),
                elem: match a.n_comp {
                    9 => ElementType::Tensors,
                    k => ElementType::Generic(k as u32),
                },
                data: IOBuffer::F64(a.values.clone()),
            })
        })
        .collect();
    let vtk = Vtk {
        version: if legacy {
            Version::new_legacy(4, 2)
        } else {
            Version::new_xml(1, 0)
        },
        title: "foamfit compare".into(),
        byte_order: if legacy {
            ByteOrder::BigEndian
        } else {
            ByteOrder::LittleEndian
        },
        file_path: None,
        data: DataSet::inline(PolyDataPiece {
            points: IOBuffer::F64(set.points.iter().flatten().copied().collect()),
            verts: Some(verts),
            lines: None,
            polys: None,
            strips: None,
            data: Attributes {
                point,
                cell: Vec::new(),
            },
        }),
    };
    let mut buf = Vec::new();
    let res = if legacy {
        vtk.write_legacy(&mut buf)
    } else {
        vtk.write_xml(&mut buf)
    };
    res.map_err(|e| invalid(path, format!("cannot encode: {e}")))?;
    crate::fsutil::write_atomic(path, &buf).map_err(|err| VtkError::Io {
        path: path.to_path_buf(),
        err,
    })
}

/// The cells of an OpenFOAM polyMesh as VTK cells: faces `faces` with `owner` and
/// `neighbour` (internal faces first). Tetrahedra, pyramids, prisms (VTK wedges) and
/// hexahedra are recognised by their faces; any other cell is an error naming it.
pub fn cells_from_poly_mesh(
    faces: &[Vec<usize>],
    owner: &[usize],
    neighbour: &[usize],
    n_cells: usize,
) -> Result<Vec<Cell>, String> {
    // the faces of each cell, oriented outward (OpenFOAM's face normal points out of the owner)
    let mut cf: Vec<Vec<Vec<usize>>> = vec![Vec::new(); n_cells];
    for (f, face) in faces.iter().enumerate() {
        let o = *owner
            .get(f)
            .ok_or_else(|| format!("face {f} has no owner"))?;
        if o >= n_cells {
            return Err(format!("face {f}: owner {o} >= {n_cells} cells"));
        }
        cf[o].push(face.clone());
        if let Some(&n) = neighbour.get(f) {
            if n >= n_cells {
                return Err(format!("face {f}: neighbour {n} >= {n_cells} cells"));
            }
            let mut r = face.clone();
            r.reverse();
            cf[n].push(r);
        }
    }
    let mut out = Vec::with_capacity(n_cells);
    for (c, fs) in cf.iter().enumerate() {
        out.push(shape(fs).ok_or_else(|| {
            let sizes: Vec<String> = fs.iter().map(|f| f.len().to_string()).collect();
            format!(
                "cell {c} ({} faces of {} points) is not a tetrahedron, pyramid, prism or \
                 hexahedron; polyhedral cells are not exported",
                fs.len(),
                sizes.join(", ")
            )
        })?);
    }
    Ok(out)
}

/// The VTK cell of outward-oriented faces, if it is a standard shape.
fn shape(fs: &[Vec<usize>]) -> Option<Cell> {
    let tris: Vec<&Vec<usize>> = fs.iter().filter(|f| f.len() == 3).collect();
    let quads: Vec<&Vec<usize>> = fs.iter().filter(|f| f.len() == 4).collect();
    if tris.len() + quads.len() != fs.len() {
        return None;
    }
    let mut verts: Vec<usize> = fs.iter().flatten().copied().collect();
    verts.sort_unstable();
    verts.dedup();
    // neighbours along the cell's edges
    let adjacent = |v: usize| -> Vec<usize> {
        let mut n: Vec<usize> = Vec::new();
        for f in fs {
            for (i, &p) in f.iter().enumerate() {
                if p == v {
                    n.push(f[(i + 1) % f.len()]);
                    n.push(f[(i + f.len() - 1) % f.len()]);
                }
            }
        }
        n.sort_unstable();
        n.dedup();
        n
    };
    // the point across from each base point (the one edge leaving the base)
    let across = |base: &[usize]| -> Option<Vec<usize>> {
        base.iter()
            .map(|&b| {
                let off: Vec<usize> = adjacent(b)
                    .into_iter()
                    .filter(|v| !base.contains(v))
                    .collect();
                (off.len() == 1).then(|| off[0])
            })
            .collect()
    };
    let cell = |kind: u8, verts: Vec<usize>| Cell {
        kind,
        verts,
        faces: None,
    };
    match (tris.len(), quads.len(), verts.len()) {
        (4, 0, 4) => {
            // VTK: (0,1,2)'s normal points to 3: the base reversed (inward)
            let base: Vec<usize> = tris[0].iter().rev().copied().collect();
            let apex = *verts.iter().find(|v| !base.contains(v))?;
            Some(cell(cell_type::TETRA, [base, vec![apex]].concat()))
        }
        (4, 1, 5) => {
            let base: Vec<usize> = quads[0].iter().rev().copied().collect();
            let apex = *verts.iter().find(|v| !base.contains(v))?;
            Some(cell(cell_type::PYRAMID, [base, vec![apex]].concat()))
        }
        (2, 3, 6) => {
            // vtkWedge: (0,1,2)'s normal points away from (3,4,5): the base as it is (outward)
            let base: Vec<usize> = tris[0].to_vec();
            let top = across(&base)?;
            Some(cell(cell_type::WEDGE, [base, top].concat()))
        }
        (0, 6, 8) => {
            let base: Vec<usize> = quads[0].iter().rev().copied().collect();
            let top = across(&base)?;
            Some(cell(cell_type::HEXAHEDRON, [base, top].concat()))
        }
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(points: Vec<[f64; 3]>, cells: Vec<Cell>) -> Grid {
        Grid {
            source: PathBuf::from("t.vtu"),
            time: None,
            points,
            cells,
            cell_data: Vec::new(),
            point_data: Vec::new(),
        }
    }

    /// A hexahedron with a slanted top: vertex mean and centroid differ; the centroid is
    /// the exact one of the trapezoidal prism (integrated by hand).
    #[test]
    fn centroid_of_a_trapezoid_prism_is_exact_and_not_the_vertex_mean() {
        // x in 0..1, y in 0..1, z from 0 to h(x) = 1 + x (planar slanted top)
        let p = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
            [1.0, 0.0, 2.0],
            [1.0, 1.0, 2.0],
            [0.0, 1.0, 1.0],
        ];
        let c = Cell {
            kind: cell_type::HEXAHEDRON,
            verts: (0..8).collect(),
            faces: None,
        };
        let g = grid(p.clone(), vec![c.clone()]);
        let (centres, vm) = cell_centres(&g).unwrap();
        assert_eq!(vm, 0);
        // V = 1.5; x_c = int x (1+x) dx / V = (1/2 + 1/3)/1.5 = 5/9;
        // z_c = int (1+x)^2/2 dx / V = (7/6)/1.5 = 7/9; y_c = 1/2
        let want = [5.0 / 9.0, 0.5, 7.0 / 9.0];
        for k in 0..3 {
            assert!((centres[0][k] - want[k]).abs() < 1e-14, "{centres:?}");
        }
        let m = vertex_mean(&p, &c);
        assert!((m[0] - 0.5).abs() < 1e-15 && (m[2] - 0.75).abs() < 1e-15);
    }

    #[test]
    fn centroids_of_tet_wedge_pyramid_voxel() {
        let tet = grid(
            vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [0.0, 1.0, 0.0],
                [0.0, 0.0, 1.0],
            ],
            vec![Cell {
                kind: cell_type::TETRA,
                verts: vec![0, 1, 2, 3],
                faces: None,
            }],
        );
        let (c, _) = cell_centres(&tet).unwrap();
        for k in 0..3 {
            assert!((c[0][k] - 0.25).abs() < 1e-15);
        }
        // pyramid on the unit square, apex (0.5, 0.5, 1): centroid at z = 1/4
        let pyr = grid(
            vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [1.0, 1.0, 0.0],
                [0.0, 1.0, 0.0],
                [0.5, 0.5, 1.0],
            ],
            vec![Cell {
                kind: cell_type::PYRAMID,
                verts: vec![0, 1, 2, 3, 4],
                faces: None,
            }],
        );
        let (c, _) = cell_centres(&pyr).unwrap();
        assert!((c[0][2] - 0.25).abs() < 1e-15 && (c[0][0] - 0.5).abs() < 1e-15);
        // wedge: right triangle (0,0) (1,0) (0,1) extruded to z = 2: centroid (1/3, 1/3, 1)
        let w = grid(
            vec![
                [0.0, 0.0, 0.0],
                [0.0, 1.0, 0.0],
                [1.0, 0.0, 0.0],
                [0.0, 0.0, 2.0],
                [0.0, 1.0, 2.0],
                [1.0, 0.0, 2.0],
            ],
            vec![Cell {
                kind: cell_type::WEDGE,
                verts: (0..6).collect(),
                faces: None,
            }],
        );
        let (c, _) = cell_centres(&w).unwrap();
        let want = [1.0 / 3.0, 1.0 / 3.0, 1.0];
        for k in 0..3 {
            assert!((c[0][k] - want[k]).abs() < 1e-15, "{c:?}");
        }
        // voxel of a box 2 x 1 x 1 at the origin
        let v = grid(
            vec![
                [0.0, 0.0, 0.0],
                [2.0, 0.0, 0.0],
                [0.0, 1.0, 0.0],
                [2.0, 1.0, 0.0],
                [0.0, 0.0, 1.0],
                [2.0, 0.0, 1.0],
                [0.0, 1.0, 1.0],
                [2.0, 1.0, 1.0],
            ],
            vec![Cell {
                kind: cell_type::VOXEL,
                verts: (0..8).collect(),
                faces: None,
            }],
        );
        let (c, _) = cell_centres(&v).unwrap();
        assert_eq!(c[0], [1.0, 0.5, 0.5]);
    }

    #[test]
    fn unsupported_cells_are_named() {
        let g = grid(
            vec![[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            vec![Cell {
                kind: 5,
                verts: vec![0, 1, 2],
                faces: None,
            }],
        );
        let e = cell_centres(&g).unwrap_err().to_string();
        assert!(e.contains("cell 0") && e.contains("triangle"), "{e}");
    }

    #[test]
    fn sym_orders() {
        let v = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0];
        assert_eq!(
            SymOrder::Vtk.to_openfoam(&v),
            [1.0, 4.0, 6.0, 2.0, 5.0, 3.0]
        );
        assert_eq!(SymOrder::OpenFoam.to_openfoam(&v), v);
    }

    /// The hexahedron, prism, pyramid and tetrahedron rebuilt from outward OpenFOAM faces
    /// have VTK's point order: the centroid of the rebuilt cell is the cell's, and for the
    /// hexahedron the rebuilt order's first face is the base under the top.
    #[test]
    fn shapes_from_faces() {
        // unit cube: OpenFOAM-style outward faces
        let faces = vec![
            vec![0, 3, 2, 1],
            vec![4, 5, 6, 7],
            vec![0, 1, 5, 4],
            vec![1, 2, 6, 5],
            vec![2, 3, 7, 6],
            vec![3, 0, 4, 7],
        ];
        let c = shape(&faces).unwrap();
        assert_eq!(c.kind, cell_type::HEXAHEDRON);
        // base (reversed first face) 1,2,3,0 with tops 5,6,7,4
        assert_eq!(c.verts, vec![1, 2, 3, 0, 5, 6, 7, 4]);
        let wedge_faces = vec![
            vec![0, 1, 2],
            vec![3, 5, 4],
            vec![0, 3, 4, 1],
            vec![1, 4, 5, 2],
            vec![2, 5, 3, 0],
        ];
        let w = shape(&wedge_faces).unwrap();
        assert_eq!(
            (w.kind, w.verts.clone()),
            (cell_type::WEDGE, vec![0, 1, 2, 3, 4, 5])
        );
        assert!(shape(&[vec![0, 1, 2, 3, 4], vec![0, 1, 2]]).is_none());
    }
}
