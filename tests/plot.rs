//! Integration tests for `foamfit::results::plot`: render into a tempdir and inspect the files.
//! The sample panels are those `cargo run --example plot_samples -- DIR` writes for a look
//! at them (tests/common/plot_panels.rs).

use std::fs;
use std::io::Read;
use std::path::Path;

#[path = "common/plot_panels.rs"]
mod plot_panels;

use foamfit::results::plot::{bar_chart, plot_panels, Band, BarGroup, Color, Panel, PlotError};
use plot_panels::{edge_panels, orientation_panels, profile_panels};

/// A decoded 8-bit RGB PNG.
struct Image {
    width: u32,
    height: u32,
    rgb: Vec<u8>,
}

impl Image {
    fn pixel(&self, x: u32, y: u32) -> (u8, u8, u8) {
        let i = (y as usize * self.width as usize + x as usize) * 3;
        (self.rgb[i], self.rgb[i + 1], self.rgb[i + 2])
    }

    /// Number of pixels within `tol` of `c` in every channel.
    fn count_near(&self, c: (u8, u8, u8), tol: u8) -> usize {
        self.rgb
            .chunks_exact(3)
            .filter(|p| {
                p[0].abs_diff(c.0) <= tol && p[1].abs_diff(c.1) <= tol && p[2].abs_diff(c.2) <= tol
            })
            .count()
    }
}

/// A minimal PNG decoder (8-bit RGB, non-interlaced) that checks signature, chunk CRCs and
/// the scanline filters; enough to verify what `foamfit::results::plot` writes.
fn decode_png(bytes: &[u8]) -> Image {
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "PNG signature");
    let mut pos = 8;
    let (mut width, mut height) = (0u32, 0u32);
    let mut idat = Vec::new();
    let mut saw_end = false;
    while pos < bytes.len() {
        let len = u32::from_be_bytes(bytes[pos..pos + 4].try_into().unwrap()) as usize;
        let kind = &bytes[pos + 4..pos + 8];
        let data = &bytes[pos + 8..pos + 8 + len];
        let crc = u32::from_be_bytes(bytes[pos + 8 + len..pos + 12 + len].try_into().unwrap());
        let mut c = flate2::Crc::new();
        c.update(kind);
        c.update(data);
        assert_eq!(
            c.sum(),
            crc,
            "CRC of chunk {:?}",
            String::from_utf8_lossy(kind)
        );
        match kind {
            b"IHDR" => {
                width = u32::from_be_bytes(data[0..4].try_into().unwrap());
                height = u32::from_be_bytes(data[4..8].try_into().unwrap());
                assert_eq!(&data[8..13], &[8, 2, 0, 0, 0], "8-bit RGB, no interlace");
            }
            b"IDAT" => idat.extend_from_slice(data),
            b"IEND" => saw_end = true,
            _ => {}
        }
        pos += 12 + len;
    }
    assert!(saw_end, "IEND chunk");
    let mut raw = Vec::new();
    flate2::read::ZlibDecoder::new(&idat[..])
        .read_to_end(&mut raw)
        .unwrap();
    let stride = width as usize * 3;
    assert_eq!(raw.len(), (stride + 1) * height as usize, "IDAT size");
    let mut rgb = vec![0u8; stride * height as usize];
    for y in 0..height as usize {
        let filter = raw[y * (stride + 1)];
        let line = &raw[y * (stride + 1) + 1..(y + 1) * (stride + 1)];
        for x in 0..stride {
            let a = if x >= 3 { rgb[y * stride + x - 3] } else { 0 };
            let b = if y > 0 { rgb[(y - 1) * stride + x] } else { 0 };
            let c = if x >= 3 && y > 0 {
                rgb[(y - 1) * stride + x - 3]
            } else {
                0
            };
            let pred = match filter {
                0 => 0,
                1 => a,
                2 => b,
                3 => ((u16::from(a) + u16::from(b)) / 2) as u8,
                4 => {
                    let p = i16::from(a) + i16::from(b) - i16::from(c);
                    let (pa, pb, pc) = (
                        (p - i16::from(a)).abs(),
                        (p - i16::from(b)).abs(),
                        (p - i16::from(c)).abs(),
                    );
                    if pa <= pb && pa <= pc {
                        a
                    } else if pb <= pc {
                        b
                    } else {
                        c
                    }
                }
                f => panic!("bad PNG filter type {f}"),
            };
            rgb[y * stride + x] = line[x].wrapping_add(pred);
        }
    }
    Image { width, height, rgb }
}

/// The trimmed contents of every `<text>` element of an SVG document.
fn svg_texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter_map(|t| {
            let body = &t[t.find('>')? + 1..];
            Some(body[..body.find("</text>")?].trim().to_string())
        })
        .collect()
}

fn no_temp_files(dir: &Path) {
    for e in fs::read_dir(dir).unwrap() {
        let name = e.unwrap().file_name().to_string_lossy().into_owned();
        assert!(
            !name.contains(".tmp-"),
            "temporary file left behind: {name}"
        );
    }
}

#[test]
fn panels_png_has_requested_size_and_content() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("fig7.png");
    plot_panels(
        &path,
        "Orientation in simple shear",
        &orientation_panels(),
        2,
    )
    .unwrap();
    let img = decode_png(&fs::read(&path).unwrap());
    assert_eq!((img.width, img.height), (1200, 900));
    // Background is white, models and data are drawn, the band is visible.
    assert_eq!(img.pixel(0, 0), (255, 255, 255));
    assert!(
        img.count_near(Color::Orange.rgb(), 10) > 500,
        "orange model"
    );
    assert!(img.count_near(Color::Red.rgb(), 10) > 100, "red markers");
    assert!(img.count_near((0, 0, 0), 30) > 2000, "black data and text");
    // Grey at 35 % over white.
    assert!(img.count_near((215, 215, 215), 2) > 10_000, "grey band");
    no_temp_files(dir.path());
}

#[test]
fn profile_panels_1x2_and_explicit_ranges() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("fig9.PNG");
    let panels = profile_panels();
    plot_panels(&path, "Through-thickness profiles", &panels, 2).unwrap();
    let img = decode_png(&fs::read(&path).unwrap());
    assert_eq!((img.width, img.height), (1200, 450));
    assert!(img.count_near(Color::Blue.rgb(), 10) > 200);
}

#[test]
fn svg_contains_legend_labels_as_text() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("fig8.svg");
    let mut panels = orientation_panels();
    panels[0].series[1].label = "Jeffery <IBOF5> & co".into();
    plot_panels(&path, "Orientation", &panels, 2).unwrap();
    let svg = fs::read_to_string(&path).unwrap();
    assert!(svg.starts_with("<svg"), "{}", &svg[..60.min(svg.len())]);
    assert!(svg.contains(r#"width="1200""#) && svg.contains(r#"height="900""#));
    let texts = svg_texts(&svg);
    for label in [
        "SPH min/max",
        "SPH mean",
        "FT",
        "RSC",
        "ARD-RSC",
        "FT (fit)",
        "A33",
        "time t [s]",
        "Orientation",
    ] {
        assert!(texts.iter().any(|t| t == label), "missing label {label}");
    }
    // Every panel has its own legend.
    assert_eq!(texts.iter().filter(|t| *t == "SPH mean").count(), 4);
    assert!(
        texts.iter().any(|t| t == "Jeffery &lt;IBOF5&gt; &amp; co"),
        "labels are XML-escaped"
    );
    assert!(svg.trim_end().ends_with("</svg>"));
}

#[test]
fn bar_chart_png_and_svg() {
    let dir = tempfile::tempdir().unwrap();
    let cats: Vec<String> = ["Case 1", "Case 2", "Case 3", "Case 4"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let groups: Vec<BarGroup> = ["FT", "RSC", "ARD-RSC"]
        .iter()
        .enumerate()
        .map(|(i, m)| BarGroup {
            label: m.to_string(),
            values: (0..4)
                .map(|c| 1e-3 * (3.0 - i as f64) * (1.0 + c as f64))
                .collect(),
            color: Color::model(i),
        })
        .collect();
    let png = dir.path().join("fig11.png");
    bar_chart(&png, "MSE per case", &cats, &groups, "MSE").unwrap();
    let img = decode_png(&fs::read(&png).unwrap());
    assert_eq!((img.width, img.height), (1200, 700));
    for i in 0..3 {
        assert!(img.count_near(Color::model(i).rgb(), 4) > 2000, "bars {i}");
    }

    let svg = dir.path().join("fig11.svg");
    bar_chart(&svg, "MSE per case", &cats, &groups, "MSE").unwrap();
    let texts = svg_texts(&fs::read_to_string(&svg).unwrap());
    for label in [
        "Case 1",
        "Case 4",
        "FT",
        "RSC",
        "ARD-RSC",
        "MSE per case",
        "MSE",
    ] {
        assert!(texts.iter().any(|t| t == label), "missing {label}");
    }
}

#[test]
fn bar_chart_edge_cases_render() {
    let dir = tempfile::tempdir().unwrap();
    let cats = vec!["a".to_string(), "b".to_string()];
    let path = dir.path().join("bars.png");
    // NaN, zero, negative values and an empty chart are all drawn.
    let g = BarGroup {
        label: "m".into(),
        values: vec![f64::NAN, -2.0],
        color: Color::Red,
    };
    bar_chart(&path, "", &cats, &[g], "").unwrap();
    let zeros = BarGroup {
        label: "z".into(),
        values: vec![0.0, 0.0],
        color: Color::Blue,
    };
    bar_chart(&path, "zeros", &cats, &[zeros], "y").unwrap();
    bar_chart(&path, "empty", &[], &[], "y").unwrap();
    decode_png(&fs::read(&path).unwrap());

    let bad = BarGroup {
        label: "short".into(),
        values: vec![1.0],
        color: Color::Red,
    };
    let e = bar_chart(&path, "", &cats, &[bad], "").unwrap_err();
    assert!(matches!(e, PlotError::LengthMismatch { .. }), "{e}");
    assert!(e.to_string().contains("short"));
}

#[test]
fn unknown_extension_is_an_error_naming_the_path() {
    let dir = tempfile::tempdir().unwrap();
    for name in ["fig.pdf", "fig"] {
        let path = dir.path().join(name);
        let e = plot_panels(&path, "t", &orientation_panels(), 2).unwrap_err();
        assert!(matches!(e, PlotError::UnsupportedFormat { .. }), "{e}");
        assert!(e.to_string().contains(&path.display().to_string()), "{e}");
        let e = bar_chart(&path, "t", &[], &[], "").unwrap_err();
        assert!(matches!(e, PlotError::UnsupportedFormat { .. }), "{e}");
        assert!(!path.exists());
    }
    assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 0);
}

#[test]
fn empty_nan_and_constant_data_render_gracefully() {
    let dir = tempfile::tempdir().unwrap();
    let panels = edge_panels();
    for name in ["edge.png", "edge.svg"] {
        let path = dir.path().join(name);
        plot_panels(&path, "", &panels, 3).unwrap();
        assert!(fs::metadata(&path).unwrap().len() > 0);
    }
    let img = decode_png(&fs::read(dir.path().join("edge.png")).unwrap());
    assert_eq!((img.width, img.height), (1800, 900));
}

#[test]
fn invalid_input_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("x.png");
    assert!(matches!(
        plot_panels(&path, "t", &[], 2),
        Err(PlotError::NoPanels)
    ));
    assert!(matches!(
        plot_panels(&path, "t", &orientation_panels(), 0),
        Err(PlotError::InvalidLayout(_))
    ));
    let mut p = Panel::new("bad range", "x", "y");
    p.y_range = Some((1.0, 0.0));
    let e = plot_panels(&path, "t", &[p.clone()], 1).unwrap_err();
    assert!(
        matches!(e, PlotError::InvalidRange { axis: "y", .. }),
        "{e}"
    );
    assert!(e.to_string().contains("bad range"));
    p.y_range = None;
    p.x_range = Some((0.0, f64::NAN));
    assert!(matches!(
        plot_panels(&path, "t", &[p], 1),
        Err(PlotError::InvalidRange { axis: "x", .. })
    ));
    let mut p = Panel::new("p", "x", "y");
    p.bands.push(Band::new(
        "short band",
        vec![0.0, 1.0],
        vec![0.0],
        vec![1.0, 2.0],
    ));
    let e = plot_panels(&path, "t", &[p], 1).unwrap_err();
    assert!(e.to_string().contains("short band"), "{e}");
    assert!(!path.exists());
}

#[test]
fn failed_render_leaves_no_partial_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("fig.png");
    fs::write(&path, b"previous good figure").unwrap();
    let mut panels = orientation_panels();
    panels[3].series[2].y.pop();
    let e = plot_panels(&path, "t", &panels, 2).unwrap_err();
    assert!(
        matches!(e, PlotError::LengthMismatch { what: "series", .. }),
        "{e}"
    );
    assert_eq!(fs::read(&path).unwrap(), b"previous good figure");
    assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 1);

    // An unwritable target (missing directory) is an I/O error and creates nothing.
    let missing = dir.path().join("no/such/dir/fig.svg");
    let e = plot_panels(&missing, "t", &orientation_panels(), 2).unwrap_err();
    assert!(matches!(e, PlotError::Io { .. }), "{e}");
    assert!(e.to_string().contains("fig.svg"));
    assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 1);
    no_temp_files(dir.path());
}

#[test]
fn palette_is_the_papers() {
    assert_eq!(Color::Black.rgb(), (0, 0, 0));
    assert_eq!(
        Color::MODELS,
        [
            Color::Orange,
            Color::Green,
            Color::Purple,
            Color::Blue,
            Color::Red
        ]
    );
    assert_eq!(Color::model(5), Color::Orange);
    assert_eq!(Color::Rgb(1, 2, 3).rgb(), (1, 2, 3));
}
