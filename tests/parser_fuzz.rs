//! A deterministic fuzz test of the OpenFOAM parser with an allocation cap.
//!
//! The committed fixtures under tests/data/openfoam (written by OpenFOAM itself) are
//! mutated by a seeded generator: byte flips, cuts, duplicated slices, inserted tokens,
//! list counts replaced by huge ones, lists rewritten as compact `N{value}` lists with
//! huge `N`, and deep nesting of `{` and `(`. Every input must parse or fail with an
//! error, never panic, and never make the parser allocate more than a bound set by the
//! input's size: a counting global allocator (this test binary only) records the peak of
//! live heap bytes during each parse, and refuses any single allocation above
//! [`HARD_CAP`] (the process then aborts: a failed test, not a machine out of memory).
//!
//! The VTK readers (src/vtk.rs, through vtkio) get the same treatment on the foamToVTK
//! fixtures of tests/data/vtk (XML and legacy, ASCII and binary), with counts
//! (`NumberOfCells='..'`, `POINTS ..`, `CELLS ..`, FIELD array sizes) replaced by huge ones.
//!
//! This binary holds one test, so no other test allocates while it measures.

use std::alloc::{GlobalAlloc, Layout, System};
use std::fs;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use foamfit::openfoam::format::field::field_from_bytes;
use foamfit::openfoam::format::parse::parse_bytes;
use foamfit::openfoam::{mesh_n_cells, read_field, read_label_list, read_symm_tensor_field};
use rand::{Rng, SeedableRng};

/// No single allocation may exceed this (a huge count taken on trust would).
const HARD_CAP: usize = 256 << 20;

struct Counting;

static CURRENT: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

fn grow(n: usize) {
    let c = CURRENT.fetch_add(n, Ordering::Relaxed) + n;
    PEAK.fetch_max(c, Ordering::Relaxed);
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        if l.size() > HARD_CAP {
            return std::ptr::null_mut();
        }
        let p = System.alloc(l);
        if !p.is_null() {
            grow(l.size());
        }
        p
    }
    unsafe fn alloc_zeroed(&self, l: Layout) -> *mut u8 {
        if l.size() > HARD_CAP {
            return std::ptr::null_mut();
        }
        let p = System.alloc_zeroed(l);
        if !p.is_null() {
            grow(l.size());
        }
        p
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        System.dealloc(p, l);
        CURRENT.fetch_sub(l.size(), Ordering::Relaxed);
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, new: usize) -> *mut u8 {
        if new > HARD_CAP {
            return std::ptr::null_mut();
        }
        let q = System.realloc(p, l, new);
        if !q.is_null() {
            if new > l.size() {
                grow(new - l.size());
            } else {
                CURRENT.fetch_sub(l.size() - new, Ordering::Relaxed);
            }
        }
        q
    }
}

#[global_allocator]
static ALLOC: Counting = Counting;

/// Peak live heap bytes above the level at the start of `f`.
fn peak_during<T>(f: impl FnOnce() -> T) -> (T, usize) {
    let base = CURRENT.load(Ordering::Relaxed);
    PEAK.store(base, Ordering::Relaxed);
    let r = f();
    (r, PEAK.load(Ordering::Relaxed).saturating_sub(base))
}

/// What a parse of `len` input bytes may allocate: the parsed tree is a small multiple
/// of the input (a number of 2 bytes becomes an 8-byte f64 or a token), compact lists
/// up to the parser's cap without a mesh (2^18 elements of at most 9 components).
fn budget(len: usize) -> usize {
    let compact = (1usize << 18).max(8 * len) * 9 * 8;
    (16 << 20) + compact + 64 * len
}

fn data(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/openfoam")
        .join(rel)
}

fn fixture(rel: &str) -> Vec<u8> {
    fs::read(data(rel)).unwrap()
}

fn find(hay: &[u8], needle: &[u8]) -> Option<usize> {
    hay.windows(needle.len()).position(|w| w == needle)
}

const TOKENS: &[&str] = &[
    "List<scalar>",
    "List<symmTensor>",
    "List<label>",
    "List<vector>",
    "nonuniform",
    "uniform",
    "{",
    "}",
    "(",
    ")",
    ";",
    "#include \"x\"",
    "/*",
    "//",
    "\"",
    "nan",
    "1e999",
    "-1",
    "9223372036854775808",
    "18446744073709551616",
    "4294967295",
    "$internalField",
    "\n",
];

const HUGE: &[&str] = &[
    "4294967295",
    "268435456",
    "44739242",
    "99999999999999999999",
    "18446744073709551615",
    "1000000000",
];

/// One mutation of `b` (a fixture's bytes).
fn mutate(rng: &mut rand_chacha::ChaCha8Rng, b: &[u8]) -> Vec<u8> {
    let mut v = b.to_vec();
    match rng.gen_range(0..8) {
        0 => {
            for _ in 0..rng.gen_range(1..6) {
                let i = rng.gen_range(0..v.len());
                v[i] = rng.gen();
            }
        }
        1 => v.truncate(rng.gen_range(0..v.len())),
        2 => {
            let i = rng.gen_range(0..v.len());
            let j = (i + rng.gen_range(1..200)).min(v.len());
            let slice = v[i..j].to_vec();
            let at = rng.gen_range(0..v.len());
            v.splice(at..at, slice);
        }
        3 => {
            for _ in 0..rng.gen_range(1..4) {
                let t = TOKENS[rng.gen_range(0..TOKENS.len())];
                let at = rng.gen_range(0..v.len());
                v.splice(at..at, format!(" {t} ").into_bytes());
            }
        }
        4 => {
            // A list count replaced by a huge one (ASCII and binary lists: "\n12\n(").
            let n = HUGE[rng.gen_range(0..HUGE.len())];
            if let Some(p) = find(&v, b"\n12\n(") {
                v.splice(p + 1..p + 3, n.bytes());
            }
        }
        5 => {
            // The internal list as a compact list of a huge count.
            let n = HUGE[rng.gen_range(0..HUGE.len())];
            if let Some(p) = find(&v, b"\n12\n(") {
                let end = v.len().min(p + 4000);
                let close = v[p..end]
                    .windows(3)
                    .position(|w| w == b")\n;" || w == b")\n)")
                    .map(|q| p + q + 1);
                let one = if find(&v, b"symmTensor").is_some() {
                    "(0.5 0 0 0.3 0 0.2)"
                } else if find(&v, b"volVectorField").is_some() {
                    "(1 0 0)"
                } else {
                    "1.0"
                };
                if let Some(c) = close {
                    v.splice(p + 1..c, format!("{n}{{{one}}}").into_bytes());
                }
            }
        }
        6 => {
            let depth = rng.gen_range(60..20_000);
            let c = if rng.gen() { "{ a " } else { "(" };
            let at = rng.gen_range(0..v.len());
            v.splice(at..at, c.repeat(depth).into_bytes());
        }
        _ => {
            // Random bytes.
            let n = rng.gen_range(0..2000);
            v = (0..n).map(|_| rng.gen()).collect();
        }
    }
    v
}

/// A count of a VTK file replaced by a huge one.
fn vtk_count(rng: &mut rand_chacha::ChaCha8Rng, b: &[u8]) -> Vec<u8> {
    let keys: [&[u8]; 7] = [
        b"NumberOfCells='",
        b"NumberOfPoints='",
        b"NumberOfComponents='",
        b"POINTS ",
        b"CELLS ",
        b"CELL_DATA ",
        b"A 6 ",
    ];
    let key = keys[rng.gen_range(0..keys.len())];
    let mut v = b.to_vec();
    if let Some(p) = find(&v, key) {
        let at = p + key.len();
        let end = at + v[at..].iter().take_while(|c| c.is_ascii_digit()).count();
        let n = HUGE[rng.gen_range(0..HUGE.len())];
        v.splice(at..end, n.bytes());
    }
    v
}

#[test]
fn mutated_fixtures_parse_within_the_allocation_cap() {
    let fixtures = [
        "ascii/0/A",
        "ascii/0/U",
        "ascii/0/p",
        "ascii/0/C",
        "ascii/0/T",
        "binary/0/A",
        "binary/0/U",
        "binary/0/p",
        "uniform/0/A",
        "uniform/constant/polyMesh/owner",
        "decomposed/processor0/constant/polyMesh/cellProcAddressing",
        "decomposed/processor0/constant/polyMesh/boundary",
    ];
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(14);
    let mut n_inputs = 0;
    let mut n_ok = 0;
    let mut worst = (0usize, 0usize, String::new());
    for rel in fixtures {
        let bytes = fixture(rel);
        assert!(parse_bytes(Path::new(rel), &bytes).is_ok(), "{rel} itself");
        for k in 0..260 {
            let b = mutate(&mut rng, &bytes);
            let (r, peak) = peak_during(|| {
                let p = parse_bytes(Path::new("m"), &b).is_ok();
                let f = field_from_bytes(Path::new("m"), &b).is_ok();
                p && f
            });
            n_inputs += 1;
            n_ok += usize::from(r);
            assert!(
                peak <= budget(b.len()),
                "{rel} mutation {k}: {peak} bytes allocated for {} input bytes (budget {})",
                b.len(),
                budget(b.len())
            );
            if peak > worst.0 {
                worst = (peak, b.len(), format!("{rel} #{k}"));
            }
        }
    }
    // The issue's two one-line crashers, exactly.
    for text in [
        "FoamFile { format ascii; class volSymmTensorField; }\ndimensions [0 0 0 0 0 0 0];\n\
         internalField nonuniform List<symmTensor> 44739242{(0.7 0 0 0.2 0 0.1)};\n\
         boundaryField {}\n",
        "FoamFile { class volScalarField; }\ninternalField nonuniform List<scalar> 268435456{1.0};\n",
    ] {
        let (r, peak) = peak_during(|| field_from_bytes(Path::new("crash"), text.as_bytes()));
        let e = r.expect_err("a huge compact list without a mesh is refused");
        assert!(e.to_string().contains("compact list"), "{e}");
        assert!(peak < 1 << 20, "{peak} bytes for a refused list");
        n_inputs += 1;
    }
    // Through the file readers, with a mesh that is forged too.
    let dir = tempfile::tempdir().unwrap();
    let case = dir.path();
    fs::create_dir_all(case.join("0")).unwrap();
    fs::create_dir_all(case.join("constant/polyMesh")).unwrap();
    let owner = String::from_utf8(fixture("uniform/constant/polyMesh/owner")).unwrap();
    let forged = owner.replace("nCells:12", "nCells:1000000000000");
    assert_ne!(forged, owner);
    fs::write(case.join("constant/polyMesh/owner"), &forged).unwrap();
    fs::write(case.join("0/A"), fixture("uniform/0/A")).unwrap();
    let (r, peak) = peak_during(|| read_symm_tensor_field(&case.join("0/A")));
    let e = r.expect_err("a note of more cells than faces is refused");
    assert!(e.to_string().contains("nCells"), "{e}");
    assert!(peak < 1 << 20, "{peak}");
    let e = mesh_n_cells(case).unwrap_err();
    assert!(e.to_string().contains("faces"), "{e}");
    for k in 0..60 {
        let b = mutate(&mut rng, owner.as_bytes());
        fs::write(case.join("constant/polyMesh/owner"), &b).unwrap();
        let (_, peak) = peak_during(|| {
            let _ = read_label_list(&case.join("constant/polyMesh/owner"));
            let _ = read_field(&case.join("0/A"));
            let _ = read_symm_tensor_field(&case.join("0/A"));
        });
        assert!(peak <= budget(b.len() + 2048), "owner mutation {k}: {peak}");
        n_inputs += 1;
    }
    // Random gzip-looking files through the file readers (gzip detection, label lists).
    for _ in 0..20 {
        let mut b = vec![0x1f, 0x8b];
        b.extend((0..rng.gen_range(0..200)).map(|_| rng.gen::<u8>()));
        let p = case.join("r");
        fs::write(&p, &b).unwrap();
        let (r, peak) = peak_during(|| (read_field(&p).is_err(), read_label_list(&p).is_err()));
        assert_eq!(r, (true, true));
        assert!(peak <= budget(b.len()), "{peak}");
        n_inputs += 1;
    }
    // VTK: the foamToVTK fixtures, mutated, through the whole reading path.
    let vtk_dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/vtk");
    let mut vtk_ok = 0;
    for name in [
        "slab-xml-binary.vtu",
        "slab-xml-ascii.vtu",
        "slab-legacy-binary.vtk",
        "slab-legacy-ascii.vtk",
    ] {
        let bytes = fs::read(vtk_dir.join(name)).unwrap();
        let path = Path::new(name);
        let read = |b: &[u8]| -> bool {
            match foamfit::results::vtk::parse_grid(path, b) {
                Ok(g) => {
                    let c = foamfit::results::vtk::cell_centres(&g);
                    let a = foamfit::results::vtk::orientation(
                        &g,
                        "A",
                        foamfit::results::vtk::SymOrder::Vtk,
                    );
                    c.is_ok() && a.is_ok()
                }
                Err(_) => false,
            }
        };
        assert!(read(&bytes), "{name} itself");
        for k in 0..150 {
            let b = if k % 3 == 0 {
                vtk_count(&mut rng, &bytes)
            } else {
                mutate(&mut rng, &bytes)
            };
            let (r, peak) = peak_during(|| read(&b));
            n_inputs += 1;
            vtk_ok += usize::from(r);
            assert!(
                peak <= budget(b.len()),
                "{name} mutation {k}: {peak} bytes allocated for {} input bytes (budget {})",
                b.len(),
                budget(b.len())
            );
        }
    }
    eprintln!("VTK: 600 mutated inputs, {vtk_ok} still read");
    assert!(n_inputs >= 3000, "{n_inputs} inputs");
    // Some mutations keep a valid file (e.g. a flipped byte in a comment).
    assert!(n_ok > 0);
    eprintln!(
        "{n_inputs} inputs, {n_ok} parsed; largest peak {} bytes ({} input bytes, {})",
        worst.0, worst.1, worst.2
    );
}
