//! The plate's block structure: one conforming hexahedral blockMesh.
//!
//! Every block is a quadrilateral in the x1-x2 plane extruded along x3 between two
//! levels (the quadrilateral may differ between the levels: cones). In-plane layout:
//!
//! * round parts (sprue, nozzle bore, nozzle head cone, screw chamber): an O-grid, a core
//!   square of half-width 0.4 R with `n_around/4` cells per side and four ring blocks
//!   with `n_ring` radial cells out to the circle of radius R;
//! * plate: the same O-grid at the sprue's plate-end radius, four blocks from the circle
//!   to the footprint square of half-width S, and eight blocks from the square to the
//!   plate rim (a 3 x 3 arrangement without its centre).
//!
//! The blocks are built for the quarter `x1 >= 0, x2 >= 0` (the O-grid's core square and
//! ring blocks split on the axes) and mirrored: [`Symmetry::Quarter`] keeps the quarter
//! with symmetry planes at x1 = 0 and x2 = 0, [`Symmetry::Half`] mirrors it in x1 (the
//! half `x2 >= 0`, symmetry plane x2 = 0), [`Symmetry::Full`] in x1 and x2. The sprue is
//! on the plate's centre and CT1/CT2 lie on x2 = 0 (paper Sect. 3.3.2), so the three
//! describe the same flow.
//!
//! blockMesh numbers cells block by block, i fastest, then j, then k; with uniform
//! spacing along x3 the height of every cell centre is therefore known without running
//! blockMesh ([`PlateMesh::cell_heights`]).

use std::collections::HashMap;

use crate::openfoam::scene::plate::scene::{MeshSpec, Scene};

/// Where a block belongs (the blockMesh cell zone).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Part {
    Plate,
    Sprue,
    Nozzle,
    Head,
    Chamber,
}

impl Part {
    pub fn name(self) -> &'static str {
        match self {
            Part::Plate => "plate",
            Part::Sprue => "sprue",
            Part::Nozzle => "nozzle",
            Part::Head => "nozzleHead",
            Part::Chamber => "chamber",
        }
    }
}

/// A hexahedral block: vertex indices in blockMesh order, cells along its local axes.
#[derive(Debug, Clone)]
pub struct Block {
    pub v: [usize; 8],
    pub n: [usize; 3],
    pub part: Part,
    pub z: (f64, f64),
    /// Cell sizes along x3 (bottom to top) when they are not uniform.
    pub z_cells: Option<Vec<f64>>,
}

/// Boundary patch of a face.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PatchKind {
    Inlet,
    Walls,
    Vents,
    /// Symmetry plane x1 = 0 (quarter model).
    SymmetryX1,
    /// Symmetry plane x2 = 0 (half and quarter models).
    SymmetryX2,
}

impl PatchKind {
    pub fn name(self) -> &'static str {
        match self {
            PatchKind::Inlet => "inlet",
            PatchKind::Walls => "walls",
            PatchKind::Vents => "vents",
            PatchKind::SymmetryX1 => "symmetryX1",
            PatchKind::SymmetryX2 => "symmetryX2",
        }
    }

    /// The OpenFOAM patch type of the blockMeshDict.
    pub fn foam_type(self) -> &'static str {
        match self {
            PatchKind::Walls => "wall",
            PatchKind::SymmetryX1 | PatchKind::SymmetryX2 => "symmetryPlane",
            PatchKind::Inlet | PatchKind::Vents => "patch",
        }
    }
}

/// How much of the plate is meshed; the rest follows by mirror symmetry.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, Default, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "lowercase")]
pub enum Symmetry {
    /// The whole plate.
    #[default]
    Full,
    /// `x2 >= 0`, symmetry plane x2 = 0 (through CT1 and CT2).
    Half,
    /// `x1 >= 0, x2 >= 0`, symmetry planes x1 = 0 and x2 = 0.
    Quarter,
}

impl Symmetry {
    pub fn name(self) -> &'static str {
        match self {
            Symmetry::Full => "full",
            Symmetry::Half => "half",
            Symmetry::Quarter => "quarter",
        }
    }

    /// Meshed fraction of the whole part (flow rates and volumes scale with it).
    pub fn fraction(self) -> f64 {
        match self {
            Symmetry::Full => 1.0,
            Symmetry::Half => 0.5,
            Symmetry::Quarter => 0.25,
        }
    }

    pub const ALL: [Symmetry; 3] = [Symmetry::Full, Symmetry::Half, Symmetry::Quarter];

    /// The mirror images of the quarter `x1 >= 0, x2 >= 0` that make up the meshed part:
    /// signs of (x1, x2).
    fn images(self) -> &'static [(f64, f64)] {
        match self {
            Symmetry::Full => &[(1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0), (1.0, -1.0)],
            Symmetry::Half => &[(1.0, 1.0), (-1.0, 1.0)],
            Symmetry::Quarter => &[(1.0, 1.0)],
        }
    }
}

impl std::str::FromStr for Symmetry {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Symmetry::ALL
            .into_iter()
            .find(|m| m.name() == s)
            .ok_or_else(|| format!("'{s}': expected full, half or quarter"))
    }
}

/// The whole block structure.
#[derive(Debug, Clone)]
pub struct PlateMesh {
    pub vertices: Vec<[f64; 3]>,
    pub blocks: Vec<Block>,
    /// `arc v0 v1 (mid)`.
    pub arcs: Vec<(usize, usize, [f64; 3])>,
    /// Boundary faces (vertex indices, outward order) per patch.
    pub patches: Vec<(PatchKind, Vec<[usize; 4]>)>,
    /// x3 of the inlet (top of the chamber).
    pub z_top: f64,
    /// x3 where the sprue meets the nozzle bore (melt above it at t = 0).
    pub z_nozzle: f64,
    /// The meshed part of the plate.
    pub symmetry: Symmetry,
}

#[derive(Default)]
struct Pool {
    pts: Vec<[f64; 3]>,
    index: HashMap<[i64; 3], usize>,
}

impl Pool {
    fn get(&mut self, p: [f64; 3]) -> usize {
        let key = p.map(|c| (c * 1e6).round() as i64);
        if let Some(&i) = self.index.get(&key) {
            return i;
        }
        self.pts.push(p);
        self.index.insert(key, self.pts.len() - 1);
        self.pts.len() - 1
    }

    fn find(&self, p: [f64; 3]) -> Option<usize> {
        self.index
            .get(&p.map(|c| (c * 1e6).round() as i64))
            .copied()
    }
}

type P2 = [f64; 2];

/// One planar quadrilateral with its cell counts along edges 0-1 and 0-3.
#[derive(Debug, Clone, Copy)]
struct Quad {
    p: [P2; 4],
    n01: usize,
    n03: usize,
}

fn signed_area(p: &[P2; 4]) -> f64 {
    let mut a = 0.0;
    for i in 0..4 {
        let (x0, y0) = (p[i][0], p[i][1]);
        let (x1, y1) = (p[(i + 1) % 4][0], p[(i + 1) % 4][1]);
        a += x0 * y1 - x1 * y0;
    }
    a / 2.0
}

/// Point of the circle of radius `r` at `deg` degrees.
fn circle_at(r: f64, deg: f64) -> P2 {
    let t = deg.to_radians();
    [r * t.cos(), r * t.sin()]
}

impl Quad {
    /// The mirror image with the signs `(sx, sy)` of (x1, x2).
    fn mirrored(&self, (sx, sy): (f64, f64)) -> Quad {
        Quad {
            p: self.p.map(|[x, y]| [sx * x, sy * y]),
            ..*self
        }
    }
}

/// The quarter (`x1, x2 >= 0`) of the O-grid of a circle of radius `r`: a quarter of the
/// core square (half-width 0.4 r, `nqh` cells per side) and two half ring blocks with
/// `nr` radial cells (0..45 and 45..90 degrees).
fn o_grid_quarter(r: f64, nqh: usize, nr: usize) -> Vec<Quad> {
    let a = 0.4 * r;
    let c45 = circle_at(r, 45.0);
    vec![
        Quad {
            p: [[0.0, 0.0], [a, 0.0], [a, a], [0.0, a]],
            n01: nqh,
            n03: nqh,
        },
        Quad {
            p: [[a, 0.0], [r, 0.0], c45, [a, a]],
            n01: nr,
            n03: nqh,
        },
        Quad {
            p: [[a, a], c45, [0.0, r], [0.0, a]],
            n01: nr,
            n03: nqh,
        },
    ]
}

/// Per-level geometry of the round parts: (x3, radius).
/// Levels `(x3, radius)` and, between consecutive levels, `(cells along, part)`.
type Stack = (Vec<(f64, f64)>, Vec<(usize, Part)>);

fn stack_levels(s: &Scene, spec: &MeshSpec) -> Stack {
    let z1 = s.sprue.length;
    let z2 = z1 + s.nozzle.length;
    let z3 = z2 + s.nozzle.head_length;
    let z4 = z3 + s.chamber.length;
    let along = spec.n_along_sprue_nozzle.max(2) as f64;
    let n_sprue =
        ((along * s.sprue.length / (s.sprue.length + s.nozzle.length)).round() as usize).max(1);
    let n_nozzle =
        (spec.n_along_sprue_nozzle.max(2) - n_sprue.min(spec.n_along_sprue_nozzle - 1)).max(1);
    let n_head = ((s.nozzle.head_length / spec.dz_chamber).round() as usize).max(1);
    let n_chamber = ((s.chamber.length / spec.dz_chamber).round() as usize).max(1);
    (
        vec![
            (0.0, s.sprue.diameter_plate / 2.0),
            (z1, s.sprue.diameter_nozzle / 2.0),
            (z2, s.nozzle.diameter / 2.0),
            (z3, s.chamber.diameter / 2.0),
            (z4, s.chamber.diameter / 2.0),
        ],
        vec![
            (n_sprue, Part::Sprue),
            (n_nozzle, Part::Nozzle),
            (n_head, Part::Head),
            (n_chamber, Part::Chamber),
        ],
    )
}

/// The quarter (`x1, x2 >= 0`) of the plate's in-plane quads: the O-grid at the sprue
/// foot, the footprint ring out to the square of half-width S, the rim blocks.
fn plate_quads_quarter(s: &Scene, spec: &MeshSpec) -> Vec<Quad> {
    let nqh = spec.n_around / 8;
    let r = s.sprue.diameter_plate / 2.0;
    let sq = s.plate.footprint;
    let (l1, l2) = (s.plate.length / 2.0, s.plate.width / 2.0);
    let mut q = o_grid_quarter(r, nqh, spec.n_ring);
    // Circle to footprint square: radial cells close to the in-plane size.
    let n_foot = (((sq - r) / spec.dx.min(spec.dy)).round() as usize).max(1);
    let c45 = circle_at(r, 45.0);
    q.push(Quad {
        p: [[r, 0.0], [sq, 0.0], [sq, sq], c45],
        n01: n_foot,
        n03: nqh,
    });
    q.push(Quad {
        p: [c45, [sq, sq], [0.0, sq], [0.0, r]],
        n01: n_foot,
        n03: nqh,
    });
    let n1 = (((l1 - sq) / spec.dx).round() as usize).max(1);
    let n2 = (((l2 - sq) / spec.dy).round() as usize).max(1);
    let xs = [0.0, sq, l1];
    let ys = [0.0, sq, l2];
    let nx = [nqh, n1];
    let ny = [nqh, n2];
    for j in 0..2 {
        for i in 0..2 {
            if i == 0 && j == 0 {
                continue;
            }
            q.push(Quad {
                p: [
                    [xs[i], ys[j]],
                    [xs[i + 1], ys[j]],
                    [xs[i + 1], ys[j + 1]],
                    [xs[i], ys[j + 1]],
                ],
                n01: nx[i],
                n03: ny[j],
            });
        }
    }
    q
}

/// Hex faces in OpenFOAM's outward order.
const HEX_FACES: [[usize; 4]; 6] = [
    [0, 4, 7, 3],
    [1, 2, 6, 5],
    [0, 1, 5, 4],
    [3, 7, 6, 2],
    [0, 3, 2, 1],
    [4, 5, 6, 7],
];

impl PlateMesh {
    /// The block structure of `scene` at resolution `spec`.
    pub fn build(scene: &Scene, spec: &MeshSpec, symmetry: Symmetry) -> PlateMesh {
        let mut pool = Pool::default();
        let mut blocks = Vec::new();
        let mut arcs: Vec<(usize, usize, [f64; 3])> = Vec::new();
        let mut arc_seen = std::collections::HashSet::new();
        let nqh = spec.n_around / 8;
        let images = symmetry.images();

        let mut add_block =
            |pool: &mut Pool, lo: &Quad, hi: &Quad, z: (f64, f64), nz: usize, part: Part| {
                let (mut plo, mut phi, mut n01, mut n03) = (lo.p, hi.p, lo.n01, lo.n03);
                if signed_area(&plo) < 0.0 {
                    plo = [plo[0], plo[3], plo[2], plo[1]];
                    phi = [phi[0], phi[3], phi[2], phi[1]];
                    std::mem::swap(&mut n01, &mut n03);
                }
                let mut v = [0usize; 8];
                for i in 0..4 {
                    v[i] = pool.get([plo[i][0], plo[i][1], z.0]);
                    v[i + 4] = pool.get([phi[i][0], phi[i][1], z.1]);
                }
                let z_cells = (part == Part::Plate && spec.thickness_grading != 1.0)
                    .then(|| spec.thickness_cells(z.1 - z.0));
                blocks.push(Block {
                    v,
                    n: [n01, n03, nz],
                    part,
                    z,
                    z_cells,
                });
            };

        let r_plate = scene.sprue.diameter_plate / 2.0;
        let h = scene.plate.thickness;
        // Plate: one layer of blocks through the thickness.
        for &m in images {
            for q in plate_quads_quarter(scene, spec) {
                let q = q.mirrored(m);
                add_block(&mut pool, &q, &q, (-h, 0.0), spec.n_thickness, Part::Plate);
            }
        }
        // Round parts, level by level.
        let (levels, layers) = stack_levels(scene, spec);
        for (i, &(n, part)) in layers.iter().enumerate() {
            let (z0, r0) = levels[i];
            let (z1, r1) = levels[i + 1];
            let lo = o_grid_quarter(r0, nqh, spec.n_ring);
            let hi = o_grid_quarter(r1, nqh, spec.n_ring);
            for &m in images {
                for (a, b) in lo.iter().zip(hi.iter()) {
                    add_block(&mut pool, &a.mirrored(m), &b.mirrored(m), (z0, z1), n, part);
                }
            }
        }
        // Arcs on every circle: plate bottom and top, and every stack level.
        let mut circles = vec![(-h, r_plate)];
        circles.extend(levels.iter().copied());
        // Block edges on a circle join its points at multiples of 45 degrees; an arc for
        // every such pair that the meshed part has.
        for (z, r) in circles {
            for k in 0..8 {
                let (d0, d1) = (45.0 * k as f64, 45.0 * (k + 1) as f64);
                let (a, b) = (circle_at(r, d0), circle_at(r, d1));
                let (Some(ia), Some(ib)) = (pool.find([a[0], a[1], z]), pool.find([b[0], b[1], z]))
                else {
                    continue;
                };
                let m = circle_at(r, d0 + 22.5);
                if arc_seen.insert((ia.min(ib), ia.max(ib))) {
                    arcs.push((ia, ib, [m[0], m[1], z]));
                }
            }
        }

        let z_top = levels.last().map(|l| l.0).unwrap_or(0.0);
        let z_nozzle = scene.sprue.length;
        // Boundary faces: block faces that occur once.
        let mut count: HashMap<[usize; 4], (usize, [usize; 4])> = HashMap::new();
        for b in &blocks {
            for f in HEX_FACES {
                let face = f.map(|i| b.v[i]);
                let mut key = face;
                key.sort_unstable();
                count.entry(key).or_insert((0, face)).0 += 1;
            }
        }
        let l1 = scene.plate.length / 2.0;
        let pts = &pool.pts;
        let mut faces: Vec<[usize; 4]> = count
            .into_values()
            .filter(|(c, _)| *c == 1)
            .map(|(_, f)| f)
            .collect();
        faces.sort_unstable();
        let mut inlet = Vec::new();
        let mut walls = Vec::new();
        let mut vents = Vec::new();
        let mut sym_x1 = Vec::new();
        let mut sym_x2 = Vec::new();
        let eps = 1e-9;
        for f in faces {
            let all = |pred: &dyn Fn(&[f64; 3]) -> bool| f.iter().all(|&i| pred(&pts[i]));
            if all(&|p| (p[2] - z_top).abs() < eps) {
                inlet.push(f);
            } else if all(&|p| p[0].abs() < eps) {
                sym_x1.push(f);
            } else if all(&|p| p[1].abs() < eps) {
                sym_x2.push(f);
            } else if all(&|p| (p[0].abs() - l1).abs() < eps) {
                // Vents only at the ends of the flow path (x1 = +-L/2), where the cavity
                // fills last. Vents on the long sides let the melt out once the front
                // reaches them (at 0.55 s at 50 cm^3/s), and that run blew up there.
                vents.push(f);
            } else {
                walls.push(f);
            }
        }
        PlateMesh {
            vertices: pool.pts,
            blocks,
            arcs,
            patches: [
                (PatchKind::Inlet, inlet),
                (PatchKind::Walls, walls),
                (PatchKind::Vents, vents),
                (PatchKind::SymmetryX1, sym_x1),
                (PatchKind::SymmetryX2, sym_x2),
            ]
            .into_iter()
            .filter(|(k, f)| {
                !f.is_empty() || matches!(k, PatchKind::Inlet | PatchKind::Walls | PatchKind::Vents)
            })
            .collect(),
            symmetry,
            z_top,
            z_nozzle,
        }
    }

    /// Number of cells blockMesh will make.
    pub fn n_cells(&self) -> usize {
        self.blocks.iter().map(|b| b.n[0] * b.n[1] * b.n[2]).sum()
    }

    /// Cells per part.
    pub fn cells_per_part(&self) -> Vec<(Part, usize)> {
        let mut out: Vec<(Part, usize)> = Vec::new();
        for b in &self.blocks {
            let n = b.n[0] * b.n[1] * b.n[2];
            match out.iter_mut().find(|(p, _)| *p == b.part) {
                Some(e) => e.1 += n,
                None => out.push((b.part, n)),
            }
        }
        out
    }

    /// x3 of every cell centre, in blockMesh's cell order.
    pub fn cell_heights(&self) -> Vec<f64> {
        let mut z = Vec::with_capacity(self.n_cells());
        for b in &self.blocks {
            let uniform = (b.z.1 - b.z.0) / b.n[2] as f64;
            let mut z0 = b.z.0;
            for k in 0..b.n[2] {
                let dz = b.z_cells.as_ref().map_or(uniform, |h| h[k]);
                z.extend(std::iter::repeat_n(z0 + 0.5 * dz, b.n[0] * b.n[1]));
                z0 += dz;
            }
        }
        z
    }

    /// The part of every cell, in blockMesh's cell order.
    pub fn cell_parts(&self) -> Vec<Part> {
        let mut out = Vec::with_capacity(self.n_cells());
        for b in &self.blocks {
            out.extend(std::iter::repeat_n(b.part, b.n[0] * b.n[1] * b.n[2]));
        }
        out
    }

    /// The blockMeshDict body (lengths in mm, `scale 0.001`).
    pub fn block_mesh_dict(&self) -> String {
        use std::fmt::Write;
        let mut s = String::new();
        let _ = writeln!(s, "scale   0.001;  // lengths below in mm\n");
        let _ = writeln!(s, "vertices\n(");
        for (i, p) in self.vertices.iter().enumerate() {
            let _ = writeln!(s, "    ({} {} {})  // {i}", fmt(p[0]), fmt(p[1]), fmt(p[2]));
        }
        let _ = writeln!(s, ");\n\nblocks\n(");
        for b in &self.blocks {
            let v: Vec<String> = b.v.iter().map(|i| i.to_string()).collect();
            let _ = writeln!(
                s,
                "    hex ({}) {} ({} {} {}) simpleGrading (1 1 {})",
                v.join(" "),
                b.part.name(),
                b.n[0],
                b.n[1],
                b.n[2],
                b.z_cells.as_deref().map_or("1".to_string(), multi_grading)
            );
        }
        let _ = writeln!(s, ");\n\nedges\n(");
        for (a, b, m) in &self.arcs {
            let _ = writeln!(
                s,
                "    arc {a} {b} ({} {} {})",
                fmt(m[0]),
                fmt(m[1]),
                fmt(m[2])
            );
        }
        let _ = writeln!(s, ");\n\nboundary\n(");
        for (kind, faces) in &self.patches {
            let ty = kind.foam_type();
            let _ = writeln!(
                s,
                "    {}\n    {{\n        type {ty};\n        faces\n        (",
                kind.name()
            );
            for f in faces {
                let _ = writeln!(s, "            ({} {} {} {})", f[0], f[1], f[2], f[3]);
            }
            let _ = writeln!(s, "        );\n    }}");
        }
        let _ = writeln!(s, ");\n\nmergePatchPairs\n(\n);");
        s
    }
}

/// blockMesh's multi-grading of symmetric cell sizes `h` (odd count, a geometric
/// progression from each end to the middle cell): `((L m e) (L_mid 1 1) (L m 1/e))` with
/// region lengths `L`, cell counts `m` and `e` the last over the first cell of a region.
fn multi_grading(h: &[f64]) -> String {
    let m = h.len() / 2;
    let side: f64 = h[..m].iter().sum();
    let e = if m > 1 { h[m - 1] / h[0] } else { 1.0 };
    format!(
        "(({} {m} {}) ({} 1 1) ({} {m} {}))",
        fmt(side),
        fmt(e),
        fmt(h[m]),
        fmt(side),
        fmt(1.0 / e)
    )
}

/// Shortest text that reads back to the same double, `-0` as `0`.
fn fmt(x: f64) -> String {
    if x == 0.0 {
        "0".into()
    } else {
        format!("{x}")
    }
}

#[cfg(test)]
mod tests {
    use super::super::scene::Resolution;
    use super::*;

    #[test]
    fn blocks_are_right_handed_and_faces_match() {
        let scene = Scene::default();
        for res in [
            Resolution::Coarse,
            Resolution::Fine,
            Resolution::Medium,
            Resolution::Paper,
        ] {
            let m = PlateMesh::build(&scene, &res.spec(), Symmetry::Full);
            // Positive volume: bottom quad counter-clockwise seen from +x3, top above.
            for b in &m.blocks {
                let p: Vec<[f64; 3]> = b.v.iter().map(|&i| m.vertices[i]).collect();
                let q = [
                    [p[0][0], p[0][1]],
                    [p[1][0], p[1][1]],
                    [p[2][0], p[2][1]],
                    [p[3][0], p[3][1]],
                ];
                assert!(signed_area(&q) > 0.0);
                assert!(p[4][2] > p[0][2]);
            }
            let n_faces: usize = m.patches.iter().map(|(_, f)| f.len()).sum();
            let inlet = &m.patches[0].1;
            assert_eq!(inlet.len(), 12); // 4 core quarters + 8 half rings
            assert!(n_faces > 5);
            assert_eq!(m.cell_heights().len(), m.n_cells());
        }
    }

    #[test]
    fn cell_counts_per_preset() {
        let scene = Scene::default();
        let counts: Vec<usize> = [Resolution::Coarse, Resolution::Medium, Resolution::Paper]
            .iter()
            .map(|r| {
                let m = PlateMesh::build(&scene, &r.spec(), Symmetry::Full);
                eprintln!(
                    "{}: {} cells {:?}",
                    r.name(),
                    m.n_cells(),
                    m.cells_per_part()
                );
                m.n_cells()
            })
            .collect();
        assert!(counts[0] < counts[1] && counts[1] < counts[2]);
    }

    /// Volume of a block from its 8 vertices (bilinear faces; arcs ignored: the same
    /// blocks in every image, so the ratio test below is exact for the straight parts).
    fn straight_volume(m: &PlateMesh) -> f64 {
        m.blocks
            .iter()
            .map(|b| {
                let p: Vec<[f64; 3]> = b.v.iter().map(|&i| m.vertices[i]).collect();
                let q = |o: usize| {
                    [
                        [p[o][0], p[o][1]],
                        [p[o + 1][0], p[o + 1][1]],
                        [p[o + 2][0], p[o + 2][1]],
                        [p[o + 3][0], p[o + 3][1]],
                    ]
                };
                let (a0, a1) = (signed_area(&q(0)), signed_area(&q(4)));
                // Prismatoid between two similar quads (the cones scale about the axis).
                (p[4][2] - p[0][2]) * (a0 + a1 + (a0 * a1).sqrt()) / 3.0
            })
            .sum()
    }

    #[test]
    fn symmetric_parts_are_fractions_of_the_full_mesh() {
        let scene = Scene::default();
        for res in [
            Resolution::Coarse,
            Resolution::Fine,
            Resolution::Medium,
            Resolution::Paper,
        ] {
            let full = PlateMesh::build(&scene, &res.spec(), Symmetry::Full);
            let v_full = straight_volume(&full);
            for sym in [Symmetry::Half, Symmetry::Quarter] {
                let m = PlateMesh::build(&scene, &res.spec(), sym);
                assert_eq!(m.n_cells() as f64, full.n_cells() as f64 * sym.fraction());
                let v = straight_volume(&m);
                assert!((v / v_full - sym.fraction()).abs() < 1e-12, "{v} {v_full}");
                // Every vertex in the meshed part; symmetry faces exactly on their plane.
                for p in &m.vertices {
                    assert!(p[1] >= 0.0);
                    if sym == Symmetry::Quarter {
                        assert!(p[0] >= 0.0);
                    }
                }
                let names: Vec<&str> = m.patches.iter().map(|(k, _)| k.name()).collect();
                let want: &[&str] = if sym == Symmetry::Half {
                    &["inlet", "walls", "vents", "symmetryX2"]
                } else {
                    &["inlet", "walls", "vents", "symmetryX1", "symmetryX2"]
                };
                assert_eq!(names, want);
                for (k, faces) in &m.patches {
                    let axis = match k {
                        PatchKind::SymmetryX1 => 0,
                        PatchKind::SymmetryX2 => 1,
                        _ => continue,
                    };
                    for f in faces {
                        assert!(f.iter().all(|&i| m.vertices[i][axis] == 0.0));
                    }
                }
                // Arcs: the same number per circle fraction.
                assert_eq!(m.arcs.len() as f64, full.arcs.len() as f64 * sym.fraction());
            }
            let names: Vec<&str> = full.patches.iter().map(|(k, _)| k.name()).collect();
            assert_eq!(names, ["inlet", "walls", "vents"]);
        }
    }
}
