//! Parser tests on fields written by OpenFOAM itself (tests/data/openfoam/, made by
//! scripts/make-parser-fixtures.sh), and dictionary-writer round trips through
//! OpenFOAM's `foamDictionary`.

mod common;

use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

use foamfit::openfoam::format::dict::{Dict, FoamFileWriter, Value};
use foamfit::openfoam::format::field::field_from_bytes;
use foamfit::openfoam::run::openfoam_command;
use foamfit::openfoam::{
    mesh_n_cells, read_case_field, read_cell_centres, read_decomposed_field, read_dict, read_field,
    read_label_list, read_scalar_field, read_symm_tensor_field, read_tensor_field,
    read_vector_field, result_times, time_dirs, time_dirs_nonzero, times_after_zero, FieldClass,
    FieldValues, FoamError, Format,
};

const N: usize = 12; // 2 x 3 x 2 cells

fn data(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/openfoam")
        .join(rel)
}

// The known per-cell values of scripts/make-parser-fixtures.sh.
fn a_known(i: usize) -> [f64; 6] {
    let i = i as f64;
    [
        0.5 + i / 64.0,
        i / 128.0,
        -i / 256.0,
        0.3 - i / 128.0,
        1.0 / 32.0,
        0.2 - i / 128.0,
    ]
}
fn u_known(i: usize) -> [f64; 3] {
    let i = i as f64;
    [i, -i / 2.0, 0.25 * i]
}
fn t_known(i: usize) -> [f64; 9] {
    let i = i as f64;
    [i, 1.0, 2.0, 3.0, -i, 5.0, 6.0, 7.0, i / 8.0]
}
fn p_known(i: usize) -> f64 {
    i as f64 * 0.125 - 1.0
}
/// blockMesh numbers cells x fastest, then y, then z; cells are 1 x 1 x 1.
fn c_known(i: usize) -> [f64; 3] {
    let (x, y, z) = (i % 2, (i / 2) % 3, i / 6);
    [x as f64 + 0.5, y as f64 + 0.5, z as f64 + 0.5]
}

const VARIANTS: [&str; 4] = ["ascii", "binary", "ascii-gz", "binary-gz"];

fn field_path(variant: &str, name: &str) -> PathBuf {
    // Deliberately without ".gz": the reader must find the compressed file itself.
    data(&format!("{variant}/0/{name}"))
}

#[test]
fn ascii_fields_have_the_known_values() {
    let a = read_symm_tensor_field(&field_path("ascii", "A")).unwrap();
    let u = read_vector_field(&field_path("ascii", "U")).unwrap();
    let t = read_tensor_field(&field_path("ascii", "T")).unwrap();
    let p = read_scalar_field(&field_path("ascii", "p")).unwrap();
    let c = read_cell_centres(&field_path("ascii", "C")).unwrap();
    assert_eq!(a.len(), N);
    for i in 0..N {
        assert_eq!(a[i], a_known(i), "A cell {i}");
        assert_eq!(u[i], u_known(i), "U cell {i}");
        assert_eq!(t[i], t_known(i), "T cell {i}");
        assert_eq!(p[i], p_known(i), "p cell {i}");
        for (got, want) in c[i].iter().zip(c_known(i)) {
            assert!((got - want).abs() < 1e-12, "C cell {i}");
        }
    }
}

#[test]
fn all_formats_agree_exactly() {
    for name in ["A", "U", "T", "p", "C"] {
        let reference = read_field(&field_path("ascii", name)).unwrap();
        assert_eq!(reference.format, Format::Ascii);
        for variant in VARIANTS {
            let f = read_field(&field_path(variant, name)).unwrap();
            let binary = variant.starts_with("binary");
            assert_eq!(f.format == Format::Binary, binary, "{variant}/{name}");
            assert_eq!(
                f.source.extension().is_some_and(|e| e == "gz"),
                variant.ends_with("-gz")
            );
            assert_eq!(f.class, reference.class, "{variant}/{name}");
            assert_eq!(f.name, name);
            assert_eq!(f.dimensions, reference.dimensions, "{variant}/{name}");
            assert_eq!(f.internal, reference.internal, "{variant}/{name}");
            assert_eq!(f.boundary, reference.boundary, "{variant}/{name}");
            assert_eq!(f.n_cells(), Some(N));
        }
    }
}

#[test]
fn classes_dimensions_and_boundaries() {
    let a = read_field(&field_path("binary", "A")).unwrap();
    assert_eq!(a.class, FieldClass::VOL_SYMM_TENSOR);
    assert_eq!(a.class.name(), "volSymmTensorField");
    assert_eq!(a.dimensions.as_deref(), Some("[0 0 0 0 0 0 0]"));
    assert_eq!(a.cell(1).unwrap(), &a_known(1)[..]);
    assert_eq!(a.cell(N), None);
    // OpenFOAM kept the regex patch name of the input file.
    let names: Vec<_> = a.boundary.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, ["inlet", ".*"]);
    let third = 1.0 / 3.0; // written as 0.33333333333333331
    assert_eq!(
        a.patch("inlet").unwrap().value,
        Some(FieldValues::Uniform(vec![
            third, 0.0, 0.0, third, 0.0, third
        ]))
    );
    assert_eq!(a.patch(".*").unwrap().patch_type, "zeroGradient");

    let u = read_field(&field_path("binary", "U")).unwrap();
    assert_eq!(u.class, FieldClass::VOL_VECTOR);
    assert_eq!(u.dimensions.as_deref(), Some("[0 1 -1 0 0 0 0]"));
    let types: Vec<_> = u
        .boundary
        .iter()
        .map(|p| (p.name.as_str(), p.patch_type.as_str(), p.value.is_some()))
        .collect();
    assert_eq!(
        types,
        [
            ("inlet", "fixedValue", true),
            ("outlet", "inletOutlet", true),
            ("walls", "noSlip", false),
            ("frontAndBack", "slip", false)
        ]
    );
    let inlet = u.patch("inlet").unwrap().value.as_ref().unwrap();
    assert_eq!(inlet.len(), Some(6));
    for k in 0..6 {
        assert_eq!(inlet.cell(k).unwrap(), &[k as f64 + 1.0, 0.0, 0.0][..]);
    }
    assert_eq!(
        u.patch("outlet").unwrap().value,
        Some(FieldValues::Uniform(vec![0.0; 3]))
    );
    assert_eq!(
        read_field(&field_path("ascii", "T")).unwrap().class,
        FieldClass::VOL_TENSOR
    );
    assert_eq!(
        read_field(&field_path("ascii", "p")).unwrap().class,
        FieldClass::VOL_SCALAR
    );
}

#[test]
fn uniform_fields_are_sized_by_the_mesh() {
    let a = read_field(&data("uniform/0/A")).unwrap();
    assert_eq!(
        a.internal,
        FieldValues::Uniform(vec![0.5, 0.0, 0.0, 0.25, 0.0, 0.25])
    );
    assert_eq!(a.n_cells(), None);
    assert_eq!(a.expand(3).unwrap().len(), 18);
    assert_eq!(mesh_n_cells(&data("uniform")).unwrap(), N);
    let rows = read_symm_tensor_field(&data("uniform/0/A")).unwrap();
    assert_eq!(rows, vec![[0.5, 0.0, 0.0, 0.25, 0.0, 0.25]; N]);
    assert_eq!(
        read_scalar_field(&data("uniform/0/p")).unwrap(),
        vec![0.375; N]
    );
    let u = read_field(&data("uniform/0/U")).unwrap();
    assert_eq!(
        u.patch("inlet").unwrap().value,
        Some(FieldValues::Uniform(vec![1.0, 0.0, -0.5]))
    );
    // A non-uniform field cannot be expanded to another size.
    let e = read_field(&field_path("ascii", "A"))
        .unwrap()
        .expand(5)
        .unwrap_err();
    assert!(
        matches!(
            e,
            FoamError::LengthMismatch {
                expected: 5,
                found: 12,
                ..
            }
        ),
        "{e}"
    );
}

#[test]
fn decomposed_case_reconstructs_like_serial() {
    let case = data("decomposed");
    let a = read_decomposed_field(&case, "0", "A").unwrap();
    let serial = read_field(&field_path("ascii", "A")).unwrap();
    assert_eq!(a.internal, serial.internal);
    assert_eq!(a.class, serial.class);
    // decomposePar expanded the ".*" pattern into the patches it matches.
    let names: Vec<_> = a
        .boundary
        .iter()
        .map(|p| (p.name.as_str(), p.patch_type.as_str()))
        .collect();
    assert_eq!(
        names,
        [
            ("inlet", "fixedValue"),
            ("outlet", "zeroGradient"),
            ("walls", "zeroGradient"),
            ("frontAndBack", "zeroGradient")
        ]
    );
    assert_eq!(a.boundary[0], serial.boundary[0]);
    let u = read_case_field(&case, "0", "U").unwrap();
    let serial_u = read_field(&field_path("ascii", "U")).unwrap();
    assert_eq!(u.internal, serial_u.internal);
    // Patch values are put back in global face order (inlet is split over both
    // processors); processor patches are dropped.
    assert_eq!(u.boundary, serial_u.boundary);
    let p0 =
        read_label_list(&case.join("processor0/constant/polyMesh/cellProcAddressing")).unwrap();
    let p1 =
        read_label_list(&case.join("processor1/constant/polyMesh/cellProcAddressing")).unwrap();
    let mut all: Vec<i64> = p0.iter().chain(&p1).copied().collect();
    all.sort();
    assert_eq!(all, (0..N as i64).collect::<Vec<_>>());
    // The serial file wins when it exists.
    assert_eq!(
        read_case_field(&data("ascii"), "0", "A").unwrap().internal,
        serial.internal
    );
}

#[test]
fn wrong_class_is_an_error() {
    let e = read_symm_tensor_field(&field_path("binary", "U")).unwrap_err();
    match &e {
        FoamError::WrongClass {
            expected,
            found,
            path,
            ..
        } => {
            assert_eq!(expected, "volSymmTensorField");
            assert_eq!(found, "volVectorField");
            assert!(path.ends_with("binary/0/U"));
        }
        other => panic!("{other}"),
    }
    assert!(e.to_string().contains("binary/0/U"), "{e}");
    assert!(matches!(
        read_vector_field(&field_path("ascii-gz", "A")),
        Err(FoamError::WrongClass { .. })
    ));
    assert!(matches!(
        read_label_list(&field_path("ascii", "A")),
        Err(FoamError::WrongClass { .. })
    ));
}

/// A fixture's (decompressed) bytes.
fn fixture_bytes(variant: &str, name: &str) -> Vec<u8> {
    let p = field_path(variant, name);
    let p = if p.exists() {
        p
    } else {
        PathBuf::from(format!("{}.gz", p.display()))
    };
    let raw = fs::read(&p).unwrap();
    if raw.starts_with(&[0x1f, 0x8b]) {
        use std::io::Read;
        let mut out = Vec::new();
        flate2::read::GzDecoder::new(raw.as_slice())
            .read_to_end(&mut out)
            .unwrap();
        out
    } else {
        raw
    }
}

fn write_tmp(dir: &Path, name: &str, bytes: &[u8]) -> PathBuf {
    let p = dir.join(name);
    fs::write(&p, bytes).unwrap();
    p
}

fn replace_once(bytes: &[u8], from: &str, to: &str) -> Vec<u8> {
    let pos = bytes
        .windows(from.len())
        .position(|w| w == from.as_bytes())
        .unwrap_or_else(|| panic!("'{from}' not in fixture"));
    let mut out = bytes[..pos].to_vec();
    out.extend_from_slice(to.as_bytes());
    out.extend_from_slice(&bytes[pos + from.len()..]);
    out
}

#[test]
fn truncated_files_are_errors_never_panics() {
    let dir = tempfile::tempdir().unwrap();
    for variant in ["ascii", "binary"] {
        for name in ["A", "U"] {
            let bytes = fixture_bytes(variant, name);
            // Everything up to the closing brace of boundaryField is required.
            let end = bytes.iter().rposition(|&c| c == b'}').unwrap();
            for cut in 0..=end {
                let r = field_from_bytes(Path::new("cut"), &bytes[..cut]);
                assert!(r.is_err(), "{variant}/{name} cut at {cut} parsed");
            }
            let p = write_tmp(dir.path(), "whole", &bytes[..=end]);
            assert!(read_field(&p).is_ok());
        }
    }
    // Cut in the middle of the ASCII internal list: Truncated, with the line.
    let bytes = fixture_bytes("ascii", "A");
    let at = String::from_utf8_lossy(&bytes).find("(0.609375").unwrap();
    let p = write_tmp(dir.path(), "A", &bytes[..at]);
    match read_field(&p).unwrap_err() {
        FoamError::Truncated {
            loc, entry, path, ..
        } => {
            assert_eq!(entry, "internalField");
            assert!(loc.line.is_some());
            assert_eq!(path, p);
        }
        other => panic!("{other}"),
    }
    // Cut in the middle of a binary block: Truncated, located by byte offset.
    let bytes = fixture_bytes("binary", "A");
    let open = bytes.windows(3).position(|w| w == b"\n(\0").unwrap() + 1;
    let p = write_tmp(dir.path(), "A", &bytes[..open + 100]);
    let e = read_field(&p).unwrap_err();
    match &e {
        FoamError::Truncated { loc, entry, .. } => {
            assert_eq!(entry, "internalField");
            assert_eq!(loc.offset, open);
        }
        other => panic!("{other}"),
    }
    assert!(e.to_string().contains(&format!("(byte {open})")), "{e}");
    // A truncated gzip stream.
    let gz = fs::read(data("ascii-gz/0/A.gz")).unwrap();
    let p = write_tmp(dir.path(), "A.gz", &gz[..gz.len() / 2]);
    assert!(matches!(read_field(&p), Err(FoamError::Gzip { .. })));
}

#[test]
fn bad_numbers_name_the_line_and_entry() {
    let dir = tempfile::tempdir().unwrap();
    let bytes = fixture_bytes("ascii", "A");
    let text = String::from_utf8_lossy(&bytes).into_owned();
    let line = 1 + text[..text.find("0.515625").unwrap()].matches('\n').count();
    let p = write_tmp(
        dir.path(),
        "A",
        &replace_once(&bytes, "0.515625", "0.51x625"),
    );
    let e = read_field(&p).unwrap_err();
    match &e {
        FoamError::BadNumber {
            loc, entry, text, ..
        } => {
            assert_eq!(loc.line, Some(line));
            assert_eq!(entry, "internalField");
            assert_eq!(text, "0.51x625");
        }
        other => panic!("{other}"),
    }
    let msg = e.to_string();
    assert!(
        msg.contains(&format!("line {line}")) && msg.contains("internalField"),
        "{msg}"
    );

    // In a patch value.
    let bytes = fixture_bytes("ascii", "U");
    let p = write_tmp(
        dir.path(),
        "U",
        &replace_once(&bytes, "(4 0 0)", "(4 0 zero)"),
    );
    match read_field(&p).unwrap_err() {
        FoamError::BadNumber { entry, .. } => assert_eq!(entry, "boundaryField/inlet/value"),
        other => panic!("{other}"),
    }
}

#[test]
fn list_length_mismatch() {
    let dir = tempfile::tempdir().unwrap();
    let bytes = fixture_bytes("ascii", "A");
    let p = write_tmp(dir.path(), "A", &replace_once(&bytes, "\n12\n(", "\n13\n("));
    match read_field(&p).unwrap_err() {
        FoamError::LengthMismatch {
            expected,
            found,
            entry,
            loc,
            ..
        } => {
            assert_eq!((expected, found), (13, 12));
            assert_eq!(entry, "internalField");
            assert!(loc.line.is_some());
        }
        other => panic!("{other}"),
    }
    // A wrong size in a binary file cannot land on the closing ')'.
    let bytes = fixture_bytes("binary", "A");
    for wrong in ["\n11\n(", "\n13\n("] {
        let p = write_tmp(dir.path(), "A", &replace_once(&bytes, "\n12\n(", wrong));
        let e = read_field(&p).unwrap_err();
        assert!(
            matches!(e, FoamError::Syntax { .. } | FoamError::Truncated { .. }),
            "{e}"
        );
        assert!(e.loc().is_some_and(|l| l.line.is_none()), "{e}");
    }
    // A symmTensor with five components.
    let bytes = fixture_bytes("ascii", "A");
    let p = write_tmp(
        dir.path(),
        "A",
        &replace_once(&bytes, "(0.515625 0.0078125 ", "(0.515625 "),
    );
    assert!(matches!(
        read_field(&p).unwrap_err(),
        FoamError::LengthMismatch {
            expected: 6,
            found: 5,
            ..
        }
    ));
}

#[test]
fn unsupported_format_and_arch() {
    let dir = tempfile::tempdir().unwrap();
    let bytes = fixture_bytes("ascii", "A");
    let p = write_tmp(
        dir.path(),
        "A",
        &replace_once(&bytes, "format      ascii", "format      hdf5"),
    );
    assert!(matches!(
        read_field(&p).unwrap_err(),
        FoamError::Unsupported { .. }
    ));
    let bytes = fixture_bytes("binary", "A");
    let p = write_tmp(dir.path(), "A", &replace_once(&bytes, "LSB", "MSB"));
    assert!(matches!(
        read_field(&p).unwrap_err(),
        FoamError::Unsupported { .. }
    ));
    let p = write_tmp(
        dir.path(),
        "A",
        &replace_once(&bytes, "scalar=64", "scalar=128"),
    );
    assert!(matches!(
        read_field(&p).unwrap_err(),
        FoamError::Unsupported { .. }
    ));
    // A binary file read with the wrong scalar size fails cleanly.
    let p = write_tmp(
        dir.path(),
        "A",
        &replace_once(&bytes, "scalar=64", "scalar=32"),
    );
    assert!(read_field(&p).is_err());
    let p = write_tmp(dir.path(), "A", b"not an OpenFOAM file at all\n");
    assert!(read_field(&p).is_err());
    assert!(matches!(
        read_field(&dir.path().join("missing")),
        Err(FoamError::Io { .. })
    ));
}

// The mutation (fuzz) test is tests/parser_fuzz.rs, with an allocation cap.

#[test]
fn time_directories_sorted_numerically() {
    let dir = tempfile::tempdir().unwrap();
    for d in [
        "0",
        "0.5",
        "1e-05",
        "10",
        "2",
        "constant",
        "system",
        "0.orig",
        "processor0",
    ] {
        fs::create_dir(dir.path().join(d)).unwrap();
    }
    fs::write(dir.path().join("5"), "a file, not a time").unwrap();
    let times = time_dirs(dir.path()).unwrap();
    let t: Vec<f64> = times.iter().map(|(t, _)| *t).collect();
    assert_eq!(t, [0.0, 1e-5, 0.5, 2.0, 10.0]);
    assert!(times[1].1.ends_with("1e-05"));
    let t: Vec<f64> = time_dirs_nonzero(dir.path())
        .unwrap()
        .iter()
        .map(|x| x.0)
        .collect();
    assert_eq!(t, [1e-5, 0.5, 2.0, 10.0]);
    assert!(time_dirs(&dir.path().join("nope")).is_err());
    assert_eq!(time_dirs(&data("ascii")).unwrap().len(), 1);
}

#[test]
fn result_times_are_after_zero_and_fall_back_to_processor0() {
    let dir = tempfile::tempdir().unwrap();
    for d in [
        "0",
        "-1",
        "0.5",
        "2",
        "processor0/0",
        "processor0/3",
        "processor1/3",
    ] {
        fs::create_dir_all(dir.path().join(d)).unwrap();
    }
    // A serial case: its own times after 0, not processor0's.
    let own = vec![(0.5, "0.5".to_string()), (2.0, "2".to_string())];
    assert_eq!(times_after_zero(dir.path()).unwrap(), own);
    assert_eq!(result_times(dir.path()).unwrap(), own);
    // Decomposed, not reconstructed: processor0's.
    fs::remove_dir(dir.path().join("0.5")).unwrap();
    fs::remove_dir(dir.path().join("2")).unwrap();
    assert!(times_after_zero(dir.path()).unwrap().is_empty());
    assert_eq!(
        result_times(dir.path()).unwrap(),
        vec![(3.0, "3".to_string())]
    );
    // Neither: empty, not an error.
    let bare = tempfile::tempdir().unwrap();
    fs::create_dir(bare.path().join("0")).unwrap();
    assert!(result_times(bare.path()).unwrap().is_empty());
}

// ---- dictionary writer ---------------------------------------------------------------

fn sample_file() -> FoamFileWriter {
    let patch = Dict::new()
        .entry("type", Value::word("fixedValue"))
        .entry("value", Value::uniform(&[1.0, 0.0, -0.5]));
    let body = Dict::new()
        .comment("Velocity for the foamfit round-trip test")
        .entry("dimensions", Value::dimensions([0, 1, -1, 0, 0, 0, 0]))
        .blank()
        .entry(
            "internalField",
            Value::nonuniform_vector(&[[1.0, 2.0, 3.0], [4.0, 5.0, 6.0], [1e-20, -7.5, 1e20]]),
        )
        .blank()
        .sub(
            "boundaryField",
            Dict::new().sub("inlet", patch).sub(
                "outlet",
                Dict::new().entry("type", Value::word("zeroGradient")),
            ),
        )
        .entry("aLongKeywordThatIsLongerThanTheColumn", Value::from(0.25))
        .entry("name", Value::string("two words"))
        .entry(
            "scheme",
            Value::seq([Value::word("Gauss"), Value::word("linear")]),
        )
        .entry("n", Value::from(3i64))
        .entry("flag", Value::from(true))
        .entry(
            "vertices",
            Value::list(
                (0..12).map(|i| Value::list([Value::from(i as f64), 0.0.into(), 1.5.into()])),
            ),
        );
    FoamFileWriter::new("volVectorField", "U")
        .location("0")
        .body(body)
}

#[test]
fn written_dictionary_parses_back() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("U");
    sample_file().write(&path).unwrap();
    let text = fs::read_to_string(&path).unwrap();
    assert!(text.contains("    class       volVectorField;\n"), "{text}");
    assert!(
        text.contains("\ndimensions      [0 1 -1 0 0 0 0];\n"),
        "{text}"
    );
    assert!(
        text.contains("        type            fixedValue;\n"),
        "{text}"
    );
    let f = read_field(&path).unwrap();
    assert_eq!(f.class, FieldClass::VOL_VECTOR);
    assert_eq!(
        f.internal,
        FieldValues::NonUniform {
            n_components: 3,
            data: vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 1e-20, -7.5, 1e20]
        }
    );
    assert_eq!(
        f.patch("inlet").unwrap().value,
        Some(FieldValues::Uniform(vec![1.0, 0.0, -0.5]))
    );
    let d = read_dict(&path).unwrap();
    assert_eq!(d.body.get_word("name"), Some("two words"));
    assert_eq!(
        d.body.get_f64("aLongKeywordThatIsLongerThanTheColumn"),
        Some(0.25)
    );
    // Non-finite numbers are refused, and nothing is written.
    let bad =
        FoamFileWriter::new("dictionary", "x").body(Dict::new().entry("a", Value::from(f64::NAN)));
    let p = dir.path().join("bad");
    assert!(matches!(bad.write(&p), Err(FoamError::Write { .. })));
    assert!(!p.exists());
}

/// `foamDictionary`, or `None` when OpenFOAM is missing: skipped locally, a failure in CI
/// (`common::openfoam_tool_ready`).
fn foam_dictionary() -> Option<Command> {
    common::openfoam_tool_ready("OpenFOAM parser", "foamDictionary", "foamDictionary")
        .then(|| openfoam_command("foamDictionary"))
}

fn foam_value(path: &Path, entry: &str) -> String {
    let Some(mut cmd) = foam_dictionary() else {
        return String::new();
    };
    let out = cmd
        .args(["-entry", entry, "-value"])
        .arg(path)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "foamDictionary -entry {entry} failed:\n{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).trim().to_string()
}

#[test]
fn foam_dictionary_reads_written_dictionary() {
    if foam_dictionary().is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("U");
    sample_file().write(&path).unwrap();
    // foamDictionary re-spaces what it prints: compare without whitespace.
    let squash = |s: String| s.split_whitespace().collect::<String>();
    assert_eq!(foam_value(&path, "boundaryField/inlet/type"), "fixedValue");
    assert_eq!(
        squash(foam_value(&path, "boundaryField/inlet/value")),
        "uniform(10-0.5)"
    );
    assert_eq!(
        foam_value(&path, "aLongKeywordThatIsLongerThanTheColumn"),
        "0.25"
    );
    assert_eq!(foam_value(&path, "name"), "\"two words\"");
    assert_eq!(foam_value(&path, "scheme"), "Gauss linear");
    assert_eq!(foam_value(&path, "n"), "3");
    assert_eq!(foam_value(&path, "flag"), "true");
    assert_eq!(squash(foam_value(&path, "dimensions")), "[01-10000]");
    let internal = squash(foam_value(&path, "internalField"));
    assert!(
        internal == "nonuniformList<vector>3((123)(456)(1e-20-7.51e+20))",
        "{internal}"
    );
    let vertices = squash(foam_value(&path, "vertices"));
    assert!(vertices.starts_with("((001.5)(101.5)(201.5)"), "{vertices}");
    assert!(vertices.ends_with("(1101.5))"), "{vertices}");
    // And OpenFOAM's own re-write of the file parses to the same field.
    let mut cmd = foam_dictionary().unwrap();
    let out = cmd.arg(&path).output().unwrap();
    assert!(out.status.success());
    let rewritten = dir.path().join("U2");
    fs::write(&rewritten, &out.stdout).unwrap();
    assert_eq!(
        read_field(&rewritten).unwrap().internal,
        read_field(&path).unwrap().internal
    );
}

#[test]
fn parsed_fields_write_back_identically() {
    let dir = tempfile::tempdir().unwrap();
    for name in ["A", "U", "T", "p", "C"] {
        let f = read_field(&field_path("binary", name)).unwrap();
        let out = dir.path().join(name);
        foamfit::openfoam::format::dict::field_writer(&f)
            .write(&out)
            .unwrap();
        let back = read_field(&out).unwrap();
        assert_eq!(back.internal, f.internal, "{name}");
        assert_eq!(back.boundary, f.boundary, "{name}");
        assert_eq!(back.dimensions, f.dimensions, "{name}");
        assert_eq!(back.class, f.class, "{name}");
    }
    // OpenFOAM reads the written A and gets the same values.
    if let Some(mut cmd) = foam_dictionary() {
        let out = cmd
            .args(["-entry", "internalField", "-value"])
            .arg(dir.path().join("A"))
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let text = String::from_utf8_lossy(&out.stdout);
        let nums: Vec<f64> = text
            .replace(['(', ')'], " ")
            .split_whitespace()
            .filter_map(|t| t.parse().ok())
            .collect();
        // "12" then 12 x 6 components.
        assert_eq!(nums.len(), 1 + N * 6, "{text}");
        // foamDictionary prints with OpenFOAM's default 6 significant digits.
        for i in 0..N {
            for (got, want) in nums[1 + 6 * i..7 + 6 * i].iter().zip(a_known(i)) {
                assert!((got - want).abs() < 1e-6, "cell {i}: {got} vs {want}");
            }
        }
    }
}

/// Case files written with the writer drive OpenFOAM itself: blockMesh reads the
/// controlDict and a blockMeshDict (lists of dictionaries, sequences, nested lists).
#[test]
fn written_case_files_drive_block_mesh() {
    if foam_dictionary().is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let case = dir.path();
    fs::create_dir_all(case.join("system")).unwrap();
    let control = Dict::new()
        .entry("application", "pimpleFoam")
        .entry("startFrom", "startTime")
        .entry("startTime", 0)
        .entry("stopAt", "endTime")
        .entry("endTime", 1.0)
        .entry("deltaT", 0.001)
        .entry("writeControl", "timeStep")
        .entry("writeInterval", 100)
        .entry("writeFormat", "binary")
        .entry("writePrecision", 17)
        .entry("runTimeModifiable", false);
    FoamFileWriter::new("dictionary", "controlDict")
        .location("system")
        .body(control)
        .write(&case.join("system/controlDict"))
        .unwrap();
    let v = |x: f64, y: f64, z: f64| Value::list([x, y, z]);
    let face = |ids: [i64; 4]| Value::list(ids);
    let patch = |name: &str, ty: &str, faces: Vec<Value>| {
        [
            Value::word(name),
            Dict::new()
                .entry("type", Value::word(ty))
                .entry("faces", Value::List(faces))
                .into(),
        ]
    };
    let mut boundary = Vec::new();
    boundary.extend(patch("inlet", "patch", vec![face([0, 4, 7, 3])]));
    boundary.extend(patch("outlet", "patch", vec![face([1, 2, 6, 5])]));
    boundary.extend(patch(
        "walls",
        "wall",
        vec![
            face([0, 1, 5, 4]),
            face([3, 7, 6, 2]),
            face([0, 3, 2, 1]),
            face([4, 5, 6, 7]),
        ],
    ));
    let mesh = Dict::new()
        .entry("scale", 0.001)
        .entry(
            "vertices",
            Value::list([
                v(0., 0., 0.),
                v(2., 0., 0.),
                v(2., 3., 0.),
                v(0., 3., 0.),
                v(0., 0., 2.),
                v(2., 0., 2.),
                v(2., 3., 2.),
                v(0., 3., 2.),
            ]),
        )
        .entry(
            "blocks",
            Value::list([Value::seq([
                Value::word("hex"),
                Value::list(0..8i64),
                Value::list([2i64, 3, 2]),
                Value::word("simpleGrading"),
                Value::list([1i64, 1, 1]),
            ])]),
        )
        .entry("boundary", Value::List(boundary));
    FoamFileWriter::new("dictionary", "blockMeshDict")
        .location("system")
        .body(mesh)
        .write(&case.join("system/blockMeshDict"))
        .unwrap();
    common::openfoam(case, &["blockMesh"]);
    // The mesh OpenFOAM wrote (binary, per the controlDict) reads back.
    assert_eq!(mesh_n_cells(case).unwrap(), N);
    let owner = read_label_list(&case.join("constant/polyMesh/owner")).unwrap();
    assert_eq!(owner.iter().copied().max(), Some(N as i64 - 1));
    let b = read_dict(&case.join("constant/polyMesh/boundary")).unwrap();
    assert_eq!(b.header.unwrap().format, Format::Binary);

    // The compact form N{value}, which OpenFOAM reads but does not write for fields:
    // OpenFOAM's binary rewrite of a compact list must parse to the same values.
    fs::create_dir_all(case.join("0")).unwrap();
    let compact = "FoamFile { version 2.0; format ascii; class volVectorField; object U; }\n\
        dimensions [0 1 -1 0 0 0 0];\n\
        internalField nonuniform List<vector> 12{(1 0 -0.5)};\n\
        boundaryField { inlet { type fixedValue; value nonuniform List<vector> 1{(2 0 0)}; }\n\
        \".*\" { type zeroGradient; } }\n";
    let input = write_tmp(&case.join("0"), "U", compact.as_bytes());
    let ours = read_field(&input).unwrap();
    assert_eq!(ours.n_cells(), Some(N));
    common::openfoam(case, &["foamFormatConvert", "-noConstant"]);
    let theirs = read_field(&case.join("0/U")).unwrap();
    assert_eq!(theirs.format, Format::Binary);
    // foamFormatConvert rewrites the list as a (binary) nonuniform list of 12.
    assert_eq!(theirs.internal, ours.internal);
    assert_eq!(theirs.n_cells(), Some(N));
    assert_eq!(theirs.boundary, ours.boundary);
}
