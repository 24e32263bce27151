//! Plots (PNG and SVG) with an embedded font, so no system font library is needed.
//!
//! Two kinds of figure are provided:
//! * [`plot_panels`]: a grid of line plots ([`Panel`]s), each with [`Series`] (lines or
//!   markers) and shaded min/max [`Band`]s, e.g. `A11, A12, A22, A33` against time in a 2x2
//!   grid, or through-thickness profiles at two cross-sections in a 1x2 grid;
//! * [`bar_chart`]: grouped bars ([`BarGroup`]s over categories), e.g. the MSE of each
//!   model per case.
//!
//! The output format is chosen by the file extension (`.png` or `.svg`, case-insensitive).
//! The figure is rendered in memory and then written atomically with
//! [`crate::fsutil::write_atomic`], so a failed render never leaves a partial file behind
//! (and never clobbers an existing good one). PNG images are 8-bit RGB, encoded here with
//! `flate2` (no `image`/`png` crate needed).
//!
//! # Data handling
//! Nothing here panics on data:
//! * non-finite points (NaN, ±inf) are skipped, and a line is broken at them (a line needs
//!   two consecutive finite points; use [`LineStyle::Markers`] for isolated points);
//! * empty series/bands/panels are drawn as empty axes (range `0..1` when nothing at all is
//!   finite);
//! * a zero-width axis range (constant data, or an explicit `(v, v)`) is widened around `v`;
//! * data outside the axis ranges is clipped at the axes.
//!
//! Structural mistakes are errors ([`PlotError`]): an unsupported extension, no panels,
//! `cols == 0`, mismatched vector lengths, explicit ranges that are non-finite or reversed.
//!
//! # Known limitation
//! In PNG output, plotters 0.3.7's `ab_glyph` text path ignores each glyph's left side
//! bearing, so letter spacing is slightly uneven (readable, but e.g. `FT (fit)` looks tight).
//! SVG output is unaffected (text is stored as text and laid out by the viewer).
//!
//! # Colours
//! [`Color`] follows the colour language of the paper's figures: black for data/CT, grey for
//! the shaded band of the SPH data, and orange, green, purple, blue, red for the models
//! ([`Color::MODELS`]).

use std::io;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::element::{Circle, PathElement, Polygon, Rectangle, Text};
use plotters::prelude::{
    ChartBuilder, DrawingArea, DrawingAreaErrorKind, DrawingBackend, IntoDrawingArea,
};
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::{Color as _, FontStyle, IntoFont, RGBColor, ShapeStyle, TextStyle};

use crate::fsutil::write_atomic;

/// The embedded font (DejaVu Sans, see `assets/fonts/DejaVu-LICENSE.txt`).
static FONT_BYTES: &[u8] = include_bytes!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/assets/fonts/DejaVuSans.ttf"
));
/// The family name every text style here uses (plotters' default family name).
const FONT: &str = "sans-serif";

/// Width of one panel in [`plot_panels`], in pixels.
pub const PANEL_WIDTH: u32 = 600;
/// Height of one panel in [`plot_panels`], in pixels.
pub const PANEL_HEIGHT: u32 = 450;
/// Default size of a [`bar_chart`], in pixels.
pub const BAR_CHART_SIZE: (u32, u32) = (1200, 700);
/// Largest accepted image side, in pixels (guards against absurd allocations).
pub const MAX_SIDE: u32 = 16_384;

/// Errors from plotting.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The path's extension is not `.png` or `.svg`.
    #[error("unsupported plot format for {}: the extension must be .png or .svg", .path.display())]
    UnsupportedFormat {
        /// The offending path.
        path: PathBuf,
    },
    /// [`plot_panels`] was given no panels.
    #[error("no panels to plot")]
    NoPanels,
    /// Bad grid or image size (`cols == 0`, zero or too large image).
    #[error("invalid layout: {0}")]
    InvalidLayout(String),
    /// Two vectors that must have the same length do not.
    #[error("{what} '{label}': expected {expected} values, got {got}")]
    LengthMismatch {
        /// What kind of item ("series", "band", "bar group").
        what: &'static str,
        /// Its label.
        label: String,
        /// The expected length.
        expected: usize,
        /// The actual length.
        got: usize,
    },
    /// An explicit axis range is non-finite or reversed.
    #[error("invalid {axis} range ({lo}, {hi}) in panel '{panel}'")]
    InvalidRange {
        /// The panel title.
        panel: String,
        /// `"x"` or `"y"`.
        axis: &'static str,
        /// Lower bound.
        lo: f64,
        /// Upper bound.
        hi: f64,
    },
    /// The embedded font could not be registered.
    #[error("the embedded font could not be registered")]
    Font,
    /// The plotting backend failed.
    #[error("rendering failed: {0}")]
    Render(String),
    /// PNG encoding failed.
    #[error("PNG encoding failed: {0}")]
    Encode(#[source] io::Error),
    /// Writing the output file failed.
    #[error("cannot write {}: {source}", .path.display())]
    Io {
        /// The output path.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: io::Error,
    },
}

/// Colours, following the paper's colour language.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Color {
    /// Data / CT measurements.
    Black,
    /// Shaded band of the SPH data.
    Grey,
    /// Model colour 1.
    Orange,
    /// Model colour 2.
    Green,
    /// Model colour 3.
    Purple,
    /// Model colour 4.
    Blue,
    /// Model colour 5.
    Red,
    /// Any other colour.
    Rgb(u8, u8, u8),
}

impl Color {
    /// The model colours in order; see [`Color::model`].
    pub const MODELS: [Color; 5] = [
        Color::Orange,
        Color::Green,
        Color::Purple,
        Color::Blue,
        Color::Red,
    ];

    /// The `i`-th model colour, cycling through [`Color::MODELS`].
    pub fn model(i: usize) -> Color {
        Self::MODELS[i % Self::MODELS.len()]
    }

    /// The colour as 8-bit RGB.
    pub fn rgb(self) -> (u8, u8, u8) {
        match self {
            Color::Black => (0, 0, 0),
            Color::Grey => (140, 140, 140),
            Color::Orange => (255, 127, 14),
            Color::Green => (44, 160, 44),
            Color::Purple => (148, 103, 189),
            Color::Blue => (31, 119, 180),
            Color::Red => (214, 39, 40),
            Color::Rgb(r, g, b) => (r, g, b),
        }
    }

    fn plotters(self) -> RGBColor {
        let (r, g, b) = self.rgb();
        RGBColor(r, g, b)
    }
}

/// How a [`Series`] is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LineStyle {
    /// Solid line.
    #[default]
    Solid,
    /// Dashed line.
    Dashed,
    /// Dash-dot line.
    DashDot,
    /// Dotted line.
    Dotted,
    /// Circle markers at the points, no line.
    Markers,
}

impl LineStyle {
    /// On/off lengths in pixels (even length, starting with "on"); `None` for solid/markers.
    fn pattern(self) -> Option<&'static [f64]> {
        match self {
            LineStyle::Solid | LineStyle::Markers => None,
            LineStyle::Dashed => Some(&[12.0, 7.0]),
            LineStyle::DashDot => Some(&[12.0, 5.0, 3.0, 5.0]),
            LineStyle::Dotted => Some(&[3.0, 5.0]),
        }
    }
}

/// A line (or marker) series: `y` against `x`, same lengths.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend label (an empty label leaves the series out of the legend).
    pub label: String,
    /// Abscissae.
    pub x: Vec<f64>,
    /// Ordinates.
    pub y: Vec<f64>,
    /// Colour.
    pub color: Color,
    /// Line style.
    pub style: LineStyle,
}

impl Series {
    /// A solid black series.
    pub fn new(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        Self {
            label: label.into(),
            x,
            y,
            color: Color::Black,
            style: LineStyle::Solid,
        }
    }

    /// Sets the colour.
    pub fn with_color(mut self, color: Color) -> Self {
        self.color = color;
        self
    }

    /// Sets the line style.
    pub fn with_style(mut self, style: LineStyle) -> Self {
        self.style = style;
        self
    }
}

/// A shaded band between `lo` and `hi` over `x` (all three the same length), e.g. the
/// min/max envelope of the SPH data.
#[derive(Debug, Clone, PartialEq)]
pub struct Band {
    /// Legend label (an empty label leaves the band out of the legend).
    pub label: String,
    /// Abscissae.
    pub x: Vec<f64>,
    /// Lower edge.
    pub lo: Vec<f64>,
    /// Upper edge.
    pub hi: Vec<f64>,
    /// Colour (drawn translucent).
    pub color: Color,
}

impl Band {
    /// A grey band.
    pub fn new(label: impl Into<String>, x: Vec<f64>, lo: Vec<f64>, hi: Vec<f64>) -> Self {
        Self {
            label: label.into(),
            x,
            lo,
            hi,
            color: Color::Grey,
        }
    }

    /// Sets the colour.
    pub fn with_color(mut self, color: Color) -> Self {
        self.color = color;
        self
    }
}

/// One panel of a [`plot_panels`] grid.
#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    /// Panel title (may be empty).
    pub title: String,
    /// x-axis label.
    pub x_label: String,
    /// y-axis label.
    pub y_label: String,
    /// Series, drawn in order over the bands.
    pub series: Vec<Series>,
    /// Bands, drawn first.
    pub bands: Vec<Band>,
    /// Explicit x range; `None` fits the data exactly.
    pub x_range: Option<(f64, f64)>,
    /// Explicit y range; `None` fits the data (within the x range) with 5 % padding.
    pub y_range: Option<(f64, f64)>,
    /// Whether to draw a legend (bands first, then series; placed in the corner of the
    /// plot that covers the least data).
    pub legend: bool,
}

impl Default for Panel {
    fn default() -> Self {
        Self {
            title: String::new(),
            x_label: String::new(),
            y_label: String::new(),
            series: Vec::new(),
            bands: Vec::new(),
            x_range: None,
            y_range: None,
            legend: true,
        }
    }
}

impl Panel {
    /// An empty panel with a legend.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            ..Self::default()
        }
    }
}

/// One group of bars in a [`bar_chart`]: one value per category.
#[derive(Debug, Clone, PartialEq)]
pub struct BarGroup {
    /// Legend label.
    pub label: String,
    /// One value per category; non-finite values leave a gap.
    pub values: Vec<f64>,
    /// Bar colour.
    pub color: Color,
}

/// Draws a grid of panels, `cols` per row (row-major), with the overall `title` on top.
/// Each panel is [`PANEL_WIDTH`] x [`PANEL_HEIGHT`] pixels, so a 2x2 grid is 1200x900.
/// The format follows the extension of `path` (`.png` or `.svg`).
pub fn plot_panels(
    path: &Path,
    title: &str,
    panels: &[Panel],
    cols: usize,
) -> Result<(), PlotError> {
    let (cols_u, rows_u) = grid(panels.len(), cols)?;
    let w = (cols_u as u64) * u64::from(PANEL_WIDTH);
    let h = (rows_u as u64) * u64::from(PANEL_HEIGHT);
    let size = (
        u32::try_from(w).unwrap_or(u32::MAX),
        u32::try_from(h).unwrap_or(u32::MAX),
    );
    plot_panels_sized(path, title, panels, cols, size)
}

/// [`plot_panels`] with an explicit image size in pixels.
pub fn plot_panels_sized(
    path: &Path,
    title: &str,
    panels: &[Panel],
    cols: usize,
    size: (u32, u32),
) -> Result<(), PlotError> {
    let format = Format::of(path)?;
    grid(panels.len(), cols)?;
    let prepared = panels
        .iter()
        .map(PreparedPanel::new)
        .collect::<Result<Vec<_>, _>>()?;
    let fig = PanelsFigure {
        title,
        panels: &prepared,
        cols,
    };
    render(path, format, size, &fig)
}

/// Draws a grouped bar chart: for each category, one bar per group, side by side.
/// Each group must have one value per category. The y axis always includes zero.
/// The image is [`BAR_CHART_SIZE`]; the format follows the extension of `path`.
pub fn bar_chart(
    path: &Path,
    title: &str,
    categories: &[String],
    groups: &[BarGroup],
    y_label: &str,
) -> Result<(), PlotError> {
    let format = Format::of(path)?;
    for g in groups {
        if g.values.len() != categories.len() {
            return Err(PlotError::LengthMismatch {
                what: "bar group",
                label: g.label.clone(),
                expected: categories.len(),
                got: g.values.len(),
            });
        }
    }
    let fig = BarFigure {
        title,
        categories,
        groups,
        y_label,
    };
    render(path, format, BAR_CHART_SIZE, &fig)
}

// ---------------------------------------------------------------------------------------
// Rendering plumbing
// ---------------------------------------------------------------------------------------

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Format {
    Png,
    Svg,
}

impl Format {
    fn of(path: &Path) -> Result<Self, PlotError> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("png") => Ok(Format::Png),
            Some("svg") => Ok(Format::Svg),
            _ => Err(PlotError::UnsupportedFormat {
                path: path.to_path_buf(),
            }),
        }
    }
}

/// Registers the embedded font once; later calls return the first result.
fn ensure_font() -> Result<(), PlotError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        // Bold/italic requests fall back to the normal face automatically.
        plotters::style::register_font(FONT, FontStyle::Normal, FONT_BYTES).is_ok()
    });
    if ok {
        Ok(())
    } else {
        Err(PlotError::Font)
    }
}

fn render_err<E: std::error::Error + Send + Sync>(e: DrawingAreaErrorKind<E>) -> PlotError {
    PlotError::Render(e.to_string())
}

/// Something that draws itself onto any plotters backend.
trait Figure {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), PlotError>;
}

fn render(
    path: &Path,
    format: Format,
    (w, h): (u32, u32),
    fig: &impl Figure,
) -> Result<(), PlotError> {
    if w < 50 || h < 50 || w > MAX_SIDE || h > MAX_SIDE {
        return Err(PlotError::InvalidLayout(format!(
            "image size {w}x{h} outside 50..={MAX_SIDE} pixels per side"
        )));
    }
    ensure_font()?;
    let bytes = match format {
        Format::Png => {
            let mut buf = vec![255u8; w as usize * h as usize * 3];
            {
                let root = plotters::backend::BitMapBackend::with_buffer(&mut buf, (w, h))
                    .into_drawing_area();
                root.fill(&plotters::style::WHITE).map_err(render_err)?;
                fig.draw(&root)?;
                root.present().map_err(render_err)?;
            }
            encode_png(w, h, &buf).map_err(PlotError::Encode)?
        }
        Format::Svg => {
            let mut s = String::new();
            {
                let root =
                    plotters::backend::SVGBackend::with_string(&mut s, (w, h)).into_drawing_area();
                root.fill(&plotters::style::WHITE).map_err(render_err)?;
                fig.draw(&root)?;
                root.present().map_err(render_err)?;
            }
            s.into_bytes()
        }
    };
    write_atomic(path, &bytes).map_err(|source| PlotError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// Encodes 8-bit RGB pixels (row-major, `w * h * 3` bytes) as a PNG.
fn encode_png(w: u32, h: u32, rgb: &[u8]) -> io::Result<Vec<u8>> {
    use std::io::Write;
    let stride = w as usize * 3;
    if rgb.len() != stride * h as usize {
        return Err(io::Error::other(
            "pixel buffer size does not match the image size",
        ));
    }
    let mut z = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::default());
    let mut row = Vec::with_capacity(stride + 1);
    for (i, line) in rgb.chunks_exact(stride).enumerate() {
        // "Up" filter (type 2): plots are mostly flat colour, so this compresses well.
        row.clear();
        row.push(2u8);
        if i == 0 {
            row.extend_from_slice(line);
        } else {
            let prev = &rgb[(i - 1) * stride..i * stride];
            row.extend(line.iter().zip(prev).map(|(a, b)| a.wrapping_sub(*b)));
        }
        z.write_all(&row)?;
    }
    let idat = z.finish()?;

    let mut out = Vec::with_capacity(idat.len() + 64);
    out.extend_from_slice(b"\x89PNG\r\n\x1a\n");
    let mut ihdr = Vec::with_capacity(13);
    ihdr.extend_from_slice(&w.to_be_bytes());
    ihdr.extend_from_slice(&h.to_be_bytes());
    ihdr.extend_from_slice(&[8, 2, 0, 0, 0]); // 8-bit, RGB, deflate, adaptive filter, no interlace
    png_chunk(&mut out, b"IHDR", &ihdr);
    png_chunk(&mut out, b"IDAT", &idat);
    png_chunk(&mut out, b"IEND", &[]);
    Ok(out)
}

fn png_chunk(out: &mut Vec<u8>, kind: &[u8; 4], data: &[u8]) {
    let len = u32::try_from(data.len()).unwrap_or(u32::MAX);
    out.extend_from_slice(&len.to_be_bytes());
    out.extend_from_slice(kind);
    out.extend_from_slice(data);
    let mut crc = flate2::Crc::new();
    crc.update(kind);
    crc.update(data);
    out.extend_from_slice(&crc.sum().to_be_bytes());
}

fn grid(n: usize, cols: usize) -> Result<(usize, usize), PlotError> {
    if n == 0 {
        return Err(PlotError::NoPanels);
    }
    if cols == 0 {
        return Err(PlotError::InvalidLayout("cols must be at least 1".into()));
    }
    let cols = cols.min(n);
    Ok((cols, n.div_ceil(cols)))
}

fn text_style(size: f64) -> TextStyle<'static> {
    TextStyle::from((FONT, size).into_font()).color(&plotters::style::BLACK)
}

// ---------------------------------------------------------------------------------------
// Geometry helpers (pure, unit-tested)
// ---------------------------------------------------------------------------------------

type Pt = (f64, f64);

#[derive(Debug, Clone, Copy, PartialEq)]
struct Rect {
    x0: f64,
    x1: f64,
    y0: f64,
    y1: f64,
}

impl Rect {
    fn contains(&self, (x, y): Pt) -> bool {
        x >= self.x0 && x <= self.x1 && y >= self.y0 && y <= self.y1
    }
}

fn finite(p: Pt) -> bool {
    p.0.is_finite() && p.1.is_finite()
}

/// Splits a sequence of points at non-finite points into runs of finite points.
fn finite_runs(pts: impl Iterator<Item = Pt>) -> Vec<Vec<Pt>> {
    let mut runs = Vec::new();
    let mut cur = Vec::new();
    for p in pts {
        if finite(p) {
            cur.push(p);
        } else if !cur.is_empty() {
            runs.push(std::mem::take(&mut cur));
        }
    }
    if !cur.is_empty() {
        runs.push(cur);
    }
    runs
}

/// Liang-Barsky clipping of segment `a-b` to `r`.
fn clip_segment(a: Pt, b: Pt, r: &Rect) -> Option<(Pt, Pt)> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let mut t0 = 0.0f64;
    let mut t1 = 1.0f64;
    for (p, q) in [
        (-dx, a.0 - r.x0),
        (dx, r.x1 - a.0),
        (-dy, a.1 - r.y0),
        (dy, r.y1 - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                if t > t1 {
                    return None;
                }
                t0 = t0.max(t);
            } else {
                if t < t0 {
                    return None;
                }
                t1 = t1.min(t);
            }
        }
    }
    let at = |t: f64| {
        if t == 0.0 {
            a
        } else if t == 1.0 {
            b
        } else {
            (a.0 + t * dx, a.1 + t * dy)
        }
    };
    Some((at(t0), at(t1)))
}

/// Clips a polyline (finite points) to `r`, returning the visible pieces (each of at least
/// two points).
fn clip_polyline(pts: &[Pt], r: &Rect) -> Vec<Vec<Pt>> {
    let mut out = Vec::new();
    let mut cur: Vec<Pt> = Vec::new();
    let flush = |cur: &mut Vec<Pt>, out: &mut Vec<Vec<Pt>>| {
        if cur.len() >= 2 {
            out.push(std::mem::take(cur));
        } else {
            cur.clear();
        }
    };
    for w in pts.windows(2) {
        match clip_segment(w[0], w[1], r) {
            None => flush(&mut cur, &mut out),
            Some((p, q)) => {
                if cur.last() != Some(&p) {
                    flush(&mut cur, &mut out);
                    cur.push(p);
                }
                cur.push(q);
                if q != w[1] {
                    flush(&mut cur, &mut out);
                }
            }
        }
    }
    flush(&mut cur, &mut out);
    out
}

/// Sutherland-Hodgman clipping of a polygon to `r`.
fn clip_polygon(poly: &[Pt], r: &Rect) -> Vec<Pt> {
    #[derive(Clone, Copy)]
    enum Edge {
        Left(f64),
        Right(f64),
        Bottom(f64),
        Top(f64),
    }
    let inside = |e: Edge, p: Pt| match e {
        Edge::Left(v) => p.0 >= v,
        Edge::Right(v) => p.0 <= v,
        Edge::Bottom(v) => p.1 >= v,
        Edge::Top(v) => p.1 <= v,
    };
    let cross = |e: Edge, a: Pt, b: Pt| -> Pt {
        match e {
            Edge::Left(v) | Edge::Right(v) => {
                let t = (v - a.0) / (b.0 - a.0);
                (v, a.1 + t * (b.1 - a.1))
            }
            Edge::Bottom(v) | Edge::Top(v) => {
                let t = (v - a.1) / (b.1 - a.1);
                (a.0 + t * (b.0 - a.0), v)
            }
        }
    };
    let mut out: Vec<Pt> = poly.to_vec();
    for e in [
        Edge::Left(r.x0),
        Edge::Right(r.x1),
        Edge::Bottom(r.y0),
        Edge::Top(r.y1),
    ] {
        let input = std::mem::take(&mut out);
        let n = input.len();
        for i in 0..n {
            let cur = input[i];
            let prev = input[(i + n - 1) % n];
            match (inside(e, prev), inside(e, cur)) {
                (true, true) => out.push(cur),
                (true, false) => out.push(cross(e, prev, cur)),
                (false, true) => {
                    out.push(cross(e, prev, cur));
                    out.push(cur);
                }
                (false, false) => {}
            }
        }
        if out.is_empty() {
            break;
        }
    }
    out
}

/// Splits a pixel-space polyline into the "on" pieces of a dash `pattern` (on/off lengths,
/// even count). The pattern phase carries over the vertices.
fn dash_polyline(pts: &[Pt], pattern: &[f64]) -> Vec<Vec<Pt>> {
    fn push(cur: &mut Vec<Pt>, p: Pt) {
        if cur.last() != Some(&p) {
            cur.push(p);
        }
    }
    let mut out = Vec::new();
    if pts.len() < 2 || pattern.is_empty() || pattern.iter().any(|l| !positive(*l)) {
        return out;
    }
    let mut idx = 0;
    let mut left = pattern[0];
    let mut on = true;
    let mut cur = vec![pts[0]];
    for w in pts.windows(2) {
        let (a, b) = (w[0], w[1]);
        let len = ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
        let mut t = 0.0;
        while len - t > left {
            t += left;
            let f = t / len;
            let p = (a.0 + f * (b.0 - a.0), a.1 + f * (b.1 - a.1));
            if on {
                push(&mut cur, p);
                if cur.len() >= 2 {
                    out.push(std::mem::take(&mut cur));
                } else {
                    cur.clear();
                }
            } else {
                cur = vec![p];
            }
            on = !on;
            idx = (idx + 1) % pattern.len();
            left = pattern[idx];
        }
        left -= len - t;
        if on {
            push(&mut cur, b);
        }
    }
    if on && cur.len() >= 2 {
        out.push(cur);
    }
    out
}

/// `v` is finite and strictly positive.
fn positive(v: f64) -> bool {
    v.is_finite() && v > 0.0
}

/// Even-odd point-in-polygon test.
fn in_polygon(p: Pt, poly: &[Pt]) -> bool {
    let n = poly.len();
    let mut inside = false;
    let mut j = n.wrapping_sub(1);
    for i in 0..n {
        let (a, b) = (poly[i], poly[j]);
        if (a.1 > p.1) != (b.1 > p.1) && p.0 < (b.0 - a.0) * (p.1 - a.1) / (b.1 - a.1) + a.0 {
            inside = !inside;
        }
        j = i;
    }
    inside
}

/// A range that fits `lo..hi` (the finite min/max of the data, if any), padded by `pad`
/// (a fraction of the span) and widened if zero-width.
fn auto_range(minmax: Option<(f64, f64)>, pad: f64) -> (f64, f64) {
    match minmax {
        None => (0.0, 1.0),
        Some((lo, hi)) => {
            let span = hi - lo;
            let scale = lo.abs().max(hi.abs());
            if !positive(span) || span <= 1e-12 * scale {
                widen(lo)
            } else {
                (lo - pad * span, hi + pad * span)
            }
        }
    }
}

/// A non-degenerate range around `v`.
fn widen(v: f64) -> (f64, f64) {
    let d = if v == 0.0 { 1.0 } else { 0.1 * v.abs() };
    (v - d, v + d)
}

/// Validates an explicit range (finite, `lo <= hi`); a zero-width range is widened.
fn explicit_range(
    panel: &str,
    axis: &'static str,
    (lo, hi): (f64, f64),
) -> Result<(f64, f64), PlotError> {
    if !lo.is_finite() || !hi.is_finite() || lo > hi {
        return Err(PlotError::InvalidRange {
            panel: panel.to_string(),
            axis,
            lo,
            hi,
        });
    }
    if hi - lo <= 1e-12 * lo.abs().max(hi.abs()) {
        Ok(widen(0.5 * (lo + hi)))
    } else {
        Ok((lo, hi))
    }
}

fn minmax(vals: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    vals.filter(|v| v.is_finite())
        .fold(None, |acc, v| match acc {
            None => Some((v, v)),
            Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
        })
}

/// The tick step plotters uses for `max_points` labels over `lo..hi` (the smallest step of the
/// form {1, 2, 5} x 10^k that gives at most `max_points` aligned ticks).
fn tick_step(lo: f64, hi: f64, max_points: usize) -> f64 {
    let span = hi - lo;
    if !positive(span) || max_points == 0 {
        return 1.0;
    }
    let count = |step: f64| ((hi / step).floor() - (lo / step).ceil() + 1.0).max(0.0);
    let top = span.log10().ceil() as i32 + 1;
    let mut best = 10f64.powi(top);
    for e in (top - 15..top).rev() {
        for m in [5.0, 2.0, 1.0] {
            let step = m * 10f64.powi(e);
            if count(step) > max_points as f64 {
                return best;
            }
            best = step;
        }
    }
    best
}

/// Tick label formatter for an axis spanning `lo..hi` with at most `max_points` labels: as
/// many decimals as the tick step needs, scientific notation for very small/large values.
fn tick_formatter(lo: f64, hi: f64, max_points: usize) -> impl Fn(&f64) -> String {
    let span = (hi - lo).abs();
    let step = tick_step(lo, hi, max_points);
    let step_exp = step.log10().floor() as i32;
    let mag = lo.abs().max(hi.abs());
    let sci = mag >= 1e5 || (mag > 0.0 && mag < 1e-3);
    let decimals = (-step_exp).clamp(0, 12) as usize;
    let sci_decimals = (mag.log10().floor() as i32 - step_exp).clamp(0, 12) as usize;
    move |v: &f64| {
        let v = if v.abs() < span * 1e-9 { 0.0 } else { *v };
        if sci {
            if v == 0.0 {
                "0".to_string()
            } else {
                format!("{:.*e}", sci_decimals, v)
            }
        } else {
            format!("{:.*}", decimals, v + 0.0)
        }
    }
}

// ---------------------------------------------------------------------------------------
// Legend
// ---------------------------------------------------------------------------------------

#[derive(Debug, Clone)]
enum Swatch {
    Line(Color, LineStyle),
    Fill(Color, f64),
}

#[derive(Debug, Clone)]
struct LegendEntry {
    label: String,
    swatch: Swatch,
}

/// Pixel-space things a legend should not cover.
#[derive(Debug, Default)]
struct Occupied {
    points: Vec<Pt>,
    polygons: Vec<Vec<Pt>>,
}

impl Occupied {
    fn add_polyline(&mut self, pts: &[Pt]) {
        if let Some(&first) = pts.first() {
            self.points.push(first);
        }
        for w in pts.windows(2) {
            let (a, b) = (w[0], w[1]);
            let len = ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
            let n = (len / 3.0).ceil().clamp(1.0, 10_000.0) as usize;
            for k in 1..=n {
                let f = k as f64 / n as f64;
                self.points
                    .push((a.0 + f * (b.0 - a.0), a.1 + f * (b.1 - a.1)));
            }
        }
    }

    /// How much of this is inside the rectangle.
    fn score(&self, r: &Rect) -> f64 {
        let pts = self.points.iter().filter(|p| r.contains(**p)).count() as f64;
        let mut cells = 0usize;
        if !self.polygons.is_empty() {
            let step = 6.0;
            let mut y = r.y0;
            while y <= r.y1 {
                let mut x = r.x0;
                while x <= r.x1 {
                    if self.polygons.iter().any(|poly| in_polygon((x, y), poly)) {
                        cells += 1;
                    }
                    x += step;
                }
                y += step;
            }
        }
        pts + cells as f64
    }
}

const LEGEND_FONT: f64 = 15.0;
const LEGEND_ROW: f64 = 21.0;
const LEGEND_SWATCH: f64 = 34.0;
const LEGEND_PAD: f64 = 8.0;

/// Picks the candidate position (inside the pixel rectangle `area`) where a legend of size
/// `(w, h)` covers the least of `occ`; ties go to the earlier candidate.
fn best_legend_rect(area: &Rect, (w, h): Pt, occ: &Occupied) -> Rect {
    let m = 10.0;
    let xl = area.x0 + m;
    let xr = area.x1 - m - w;
    let xc = 0.5 * (area.x0 + area.x1 - w);
    let yt = area.y0 + m;
    let yb = area.y1 - m - h;
    let yc = 0.5 * (area.y0 + area.y1 - h);
    let candidates = [
        (xr, yt),
        (xl, yt),
        (xr, yb),
        (xl, yb),
        (xc, yt),
        (xc, yb),
        (xr, yc),
        (xl, yc),
    ];
    let mut best: Option<(f64, Rect)> = None;
    for (x, y) in candidates {
        let r = Rect {
            x0: x.max(area.x0),
            x1: x.max(area.x0) + w,
            y0: y.max(area.y0),
            y1: y.max(area.y0) + h,
        };
        // Pad a little: a line just touching the frame reads as covered.
        let probe = Rect {
            x0: r.x0 - 3.0,
            x1: r.x1 + 3.0,
            y0: r.y0 - 3.0,
            y1: r.y1 + 3.0,
        };
        let s = occ.score(&probe);
        if best.as_ref().is_none_or(|(bs, _)| s < *bs) {
            best = Some((s, r));
        }
    }
    best.map(|(_, r)| r).unwrap_or(Rect {
        x0: xl,
        x1: xl + w,
        y0: yt,
        y1: yt + h,
    })
}

fn px(p: Pt) -> (i32, i32) {
    (p.0.round() as i32, p.1.round() as i32)
}

fn line_style(color: Color, width: u32) -> ShapeStyle {
    color.plotters().stroke_width(width)
}

/// Draws a polyline in pixel space with the given style.
fn draw_styled_line<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    pts: &[Pt],
    color: Color,
    style: LineStyle,
) -> Result<(), PlotError> {
    let shape = line_style(color, LINE_WIDTH);
    match style.pattern() {
        None => {
            root.draw(&PathElement::new(
                pts.iter().map(|p| px(*p)).collect::<Vec<_>>(),
                shape,
            ))
            .map_err(render_err)?;
        }
        Some(pattern) => {
            for piece in dash_polyline(pts, pattern) {
                root.draw(&PathElement::new(
                    piece.iter().map(|p| px(*p)).collect::<Vec<_>>(),
                    shape,
                ))
                .map_err(render_err)?;
            }
        }
    }
    Ok(())
}

const LINE_WIDTH: u32 = 2;
const PANEL_TICKS: usize = 8;
const BAR_TICKS: usize = 10;
const MARKER_RADIUS: i32 = 3;

fn draw_legend<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    plot_area: &Rect,
    entries: &[LegendEntry],
    occ: &Occupied,
) -> Result<(), PlotError> {
    if entries.is_empty() {
        return Ok(());
    }
    let style = text_style(LEGEND_FONT);
    let mut text_w = 0.0f64;
    for e in entries {
        let (tw, _) = root
            .estimate_text_size(&e.label, &style)
            .map_err(render_err)?;
        text_w = text_w.max(f64::from(tw));
    }
    let w = LEGEND_PAD * 3.0 + LEGEND_SWATCH + text_w;
    let h = LEGEND_PAD * 2.0 + LEGEND_ROW * entries.len() as f64;
    let r = best_legend_rect(plot_area, (w, h), occ);
    root.draw(&Rectangle::new(
        [px((r.x0, r.y0)), px((r.x1, r.y1))],
        plotters::style::WHITE.mix(0.88).filled(),
    ))
    .map_err(render_err)?;
    root.draw(&Rectangle::new(
        [px((r.x0, r.y0)), px((r.x1, r.y1))],
        RGBColor(170, 170, 170).stroke_width(1),
    ))
    .map_err(render_err)?;
    for (i, e) in entries.iter().enumerate() {
        let yc = r.y0 + LEGEND_PAD + LEGEND_ROW * (i as f64 + 0.5);
        let xs0 = r.x0 + LEGEND_PAD;
        let xs1 = xs0 + LEGEND_SWATCH;
        match &e.swatch {
            Swatch::Fill(c, alpha) => {
                root.draw(&Rectangle::new(
                    [px((xs0, yc - 6.0)), px((xs1, yc + 6.0))],
                    c.plotters().mix(*alpha).filled(),
                ))
                .map_err(render_err)?;
            }
            Swatch::Line(c, LineStyle::Markers) => {
                for x in [xs0 + 6.0, 0.5 * (xs0 + xs1), xs1 - 6.0] {
                    root.draw(&Circle::new(
                        px((x, yc)),
                        MARKER_RADIUS,
                        c.plotters().filled(),
                    ))
                    .map_err(render_err)?;
                }
            }
            Swatch::Line(c, s) => {
                draw_styled_line(root, &[(xs0, yc), (xs1, yc)], *c, *s)?;
            }
        }
        root.draw(&Text::new(
            e.label.clone(),
            px((xs1 + LEGEND_PAD, yc)),
            style.pos(Pos::new(HPos::Left, VPos::Center)),
        ))
        .map_err(render_err)?;
    }
    Ok(())
}

const BAND_ALPHA: f64 = 0.35;

// ---------------------------------------------------------------------------------------
// Panels
// ---------------------------------------------------------------------------------------

/// A validated panel with resolved axis ranges.
struct PreparedPanel<'a> {
    panel: &'a Panel,
    x: (f64, f64),
    y: (f64, f64),
}

impl<'a> PreparedPanel<'a> {
    fn new(panel: &'a Panel) -> Result<Self, PlotError> {
        for s in &panel.series {
            if s.x.len() != s.y.len() {
                return Err(PlotError::LengthMismatch {
                    what: "series",
                    label: s.label.clone(),
                    expected: s.x.len(),
                    got: s.y.len(),
                });
            }
        }
        for b in &panel.bands {
            for v in [&b.lo, &b.hi] {
                if v.len() != b.x.len() {
                    return Err(PlotError::LengthMismatch {
                        what: "band",
                        label: b.label.clone(),
                        expected: b.x.len(),
                        got: v.len(),
                    });
                }
            }
        }
        let points = || {
            let s = panel
                .series
                .iter()
                .flat_map(|s| s.x.iter().copied().zip(s.y.iter().copied()));
            let b = panel.bands.iter().flat_map(|b| {
                b.x.iter()
                    .zip(b.lo.iter().zip(&b.hi))
                    .flat_map(|(&x, (&lo, &hi))| [(x, lo), (x, hi)])
            });
            s.chain(b).filter(|p| finite(*p))
        };
        let x = match panel.x_range {
            Some(r) => explicit_range(&panel.title, "x", r)?,
            None => auto_range(minmax(points().map(|p| p.0)), 0.0),
        };
        let y = match panel.y_range {
            Some(r) => explicit_range(&panel.title, "y", r)?,
            None => {
                let within = points().filter(|p| p.0 >= x.0 && p.0 <= x.1).map(|p| p.1);
                auto_range(minmax(within), 0.05)
            }
        };
        Ok(Self { panel, x, y })
    }

    fn legend_entries(&self) -> Vec<LegendEntry> {
        let bands = self.panel.bands.iter().map(|b| LegendEntry {
            label: b.label.clone(),
            swatch: Swatch::Fill(b.color, BAND_ALPHA),
        });
        let series = self.panel.series.iter().map(|s| LegendEntry {
            label: s.label.clone(),
            swatch: Swatch::Line(s.color, s.style),
        });
        bands
            .chain(series)
            .filter(|e| !e.label.is_empty())
            .collect()
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        area: &DrawingArea<DB, Shift>,
    ) -> Result<(), PlotError> {
        let p = self.panel;
        let mut builder = ChartBuilder::on(area);
        builder
            .margin(12)
            .margin_right(22)
            .x_label_area_size(48)
            .y_label_area_size(70);
        if !p.title.is_empty() {
            builder.caption(&p.title, text_style(20.0));
        }
        let mut chart = builder
            .build_cartesian_2d(self.x.0..self.x.1, self.y.0..self.y.1)
            .map_err(render_err)?;
        let xf = tick_formatter(self.x.0, self.x.1, PANEL_TICKS);
        let yf = tick_formatter(self.y.0, self.y.1, PANEL_TICKS);
        chart
            .configure_mesh()
            .x_desc(p.x_label.as_str())
            .y_desc(p.y_label.as_str())
            .label_style(text_style(14.0))
            .axis_desc_style(text_style(16.0))
            .x_labels(PANEL_TICKS)
            .y_labels(PANEL_TICKS)
            .max_light_lines(1)
            .x_label_formatter(&xf)
            .y_label_formatter(&yf)
            .bold_line_style(RGBColor(215, 215, 215).stroke_width(1))
            .light_line_style(RGBColor(240, 240, 240).stroke_width(1))
            .axis_style(RGBColor(60, 60, 60).stroke_width(1))
            .draw()
            .map_err(render_err)?;

        let plot = chart.plotting_area();
        let rect = Rect {
            x0: self.x.0,
            x1: self.x.1,
            y0: self.y.0,
            y1: self.y.1,
        };
        let to_px = |q: Pt| -> Pt {
            let (x, y) = plot.map_coordinate(&q);
            (f64::from(x), f64::from(y))
        };
        let mut occ = Occupied::default();

        for b in &p.bands {
            let mut runs: Vec<Vec<(f64, f64, f64)>> = Vec::new();
            let mut cur = Vec::new();
            for (&x, (&lo, &hi)) in b.x.iter().zip(b.lo.iter().zip(&b.hi)) {
                if x.is_finite() && lo.is_finite() && hi.is_finite() {
                    cur.push((x, lo, hi));
                } else if !cur.is_empty() {
                    runs.push(std::mem::take(&mut cur));
                }
            }
            runs.push(cur);
            for seg in runs {
                if seg.len() < 2 {
                    continue;
                }
                let mut poly: Vec<Pt> = seg.iter().map(|&(x, lo, _)| (x, lo)).collect();
                poly.extend(seg.iter().rev().map(|&(x, _, hi)| (x, hi)));
                let clipped = clip_polygon(&poly, &rect);
                if clipped.len() < 3 {
                    continue;
                }
                let pix: Vec<Pt> = clipped.into_iter().map(to_px).collect();
                root.draw(&Polygon::new(
                    pix.iter().map(|q| px(*q)).collect::<Vec<_>>(),
                    b.color.plotters().mix(BAND_ALPHA).filled(),
                ))
                .map_err(render_err)?;
                occ.polygons.push(pix);
            }
        }

        for s in &p.series {
            let runs = finite_runs(s.x.iter().copied().zip(s.y.iter().copied()));
            if s.style == LineStyle::Markers {
                for q in runs.iter().flatten().filter(|q| rect.contains(**q)) {
                    let c = to_px(*q);
                    root.draw(&Circle::new(
                        px(c),
                        MARKER_RADIUS,
                        s.color.plotters().filled(),
                    ))
                    .map_err(render_err)?;
                    occ.points.push(c);
                }
                continue;
            }
            for run in runs {
                for piece in clip_polyline(&run, &rect) {
                    let pix: Vec<Pt> = piece.into_iter().map(to_px).collect();
                    draw_styled_line(root, &pix, s.color, s.style)?;
                    occ.add_polyline(&pix);
                }
            }
        }

        if p.legend {
            let (xr, yr) = plot.get_pixel_range();
            let area_px = Rect {
                x0: f64::from(xr.start),
                x1: f64::from(xr.end),
                y0: f64::from(yr.start),
                y1: f64::from(yr.end),
            };
            draw_legend(root, &area_px, &self.legend_entries(), &occ)?;
        }
        Ok(())
    }
}

struct PanelsFigure<'a> {
    title: &'a str,
    panels: &'a [PreparedPanel<'a>],
    cols: usize,
}

impl Figure for PanelsFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), PlotError> {
        let body = if self.title.is_empty() {
            root.clone()
        } else {
            root.titled(self.title, text_style(24.0))
                .map_err(render_err)?
        };
        let (cols, rows) = grid(self.panels.len(), self.cols)?;
        let cells = body.split_evenly((rows, cols));
        for (panel, cell) in self.panels.iter().zip(&cells) {
            panel.draw(root, cell)?;
        }
        Ok(())
    }
}

// ---------------------------------------------------------------------------------------
// Bar chart
// ---------------------------------------------------------------------------------------

struct BarFigure<'a> {
    title: &'a str,
    categories: &'a [String],
    groups: &'a [BarGroup],
    y_label: &'a str,
}

impl Figure for BarFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), PlotError> {
        let n = self.categories.len();
        let values = self.groups.iter().flat_map(|g| g.values.iter().copied());
        let (lo, hi) = match minmax(values) {
            None => (0.0, 1.0),
            Some((lo, hi)) => {
                let (lo, hi) = (lo.min(0.0), hi.max(0.0));
                if hi - lo <= 0.0 {
                    (0.0, 1.0)
                } else {
                    let pad = 0.06 * (hi - lo);
                    (
                        if lo < 0.0 { lo - pad } else { 0.0 },
                        if hi > 0.0 { hi + pad } else { 0.0 },
                    )
                }
            }
        };
        let x_hi = n.max(1) as f64;

        let mut builder = ChartBuilder::on(root);
        builder
            .margin(16)
            .margin_right(26)
            .x_label_area_size(44)
            .y_label_area_size(80);
        if !self.title.is_empty() {
            builder.caption(self.title, text_style(24.0));
        }
        let mut chart = builder
            .build_cartesian_2d(0.0..x_hi, lo..hi)
            .map_err(render_err)?;
        let yf = tick_formatter(lo, hi, BAR_TICKS);
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(0)
            .y_desc(self.y_label)
            .label_style(text_style(14.0))
            .axis_desc_style(text_style(16.0))
            .y_labels(BAR_TICKS)
            .max_light_lines(1)
            .y_label_formatter(&yf)
            .bold_line_style(RGBColor(215, 215, 215).stroke_width(1))
            .light_line_style(RGBColor(240, 240, 240).stroke_width(1))
            .axis_style(RGBColor(60, 60, 60).stroke_width(1))
            .draw()
            .map_err(render_err)?;

        let plot = chart.plotting_area();
        let to_px = |q: Pt| -> Pt {
            let (x, y) = plot.map_coordinate(&q);
            (f64::from(x), f64::from(y))
        };
        let mut occ = Occupied::default();
        let ng = self.groups.len().max(1) as f64;
        let width = 0.8 / ng;
        for (gi, g) in self.groups.iter().enumerate() {
            for (ci, &v) in g.values.iter().enumerate() {
                if !v.is_finite() {
                    continue;
                }
                let x0 = ci as f64 + 0.1 + gi as f64 * width;
                let a = to_px((x0, 0.0));
                let b = to_px((x0 + width, v.clamp(lo, hi)));
                let (a, b) = ((a.0 + 1.0, a.1), (b.0 - 1.0, b.1));
                root.draw(&Rectangle::new([px(a), px(b)], g.color.plotters().filled()))
                    .map_err(render_err)?;
                root.draw(&Rectangle::new(
                    [px(a), px(b)],
                    RGBColor(40, 40, 40).stroke_width(1),
                ))
                .map_err(render_err)?;
                occ.polygons
                    .push(vec![(a.0, a.1), (b.0, a.1), (b.0, b.1), (a.0, b.1)]);
            }
        }

        // Category labels, centred under each group of bars; shrink the font if crowded.
        let (xr, yr) = plot.get_pixel_range();
        let cat_w = f64::from(xr.end - xr.start) / x_hi;
        let mut size = 15.0;
        while size > 9.0 {
            let st = text_style(size);
            let mut widest = 0u32;
            for c in self.categories {
                widest = widest.max(root.estimate_text_size(c, &st).map_err(render_err)?.0);
            }
            if f64::from(widest) <= 0.95 * cat_w {
                break;
            }
            size -= 1.0;
        }
        let st = text_style(size).pos(Pos::new(HPos::Center, VPos::Top));
        for (ci, c) in self.categories.iter().enumerate() {
            let x = to_px((ci as f64 + 0.5, lo)).0;
            root.draw(&Text::new(
                c.clone(),
                px((x, f64::from(yr.end) + 8.0)),
                st.clone(),
            ))
            .map_err(render_err)?;
        }

        let entries: Vec<LegendEntry> = self
            .groups
            .iter()
            .filter(|g| !g.label.is_empty())
            .map(|g| LegendEntry {
                label: g.label.clone(),
                swatch: Swatch::Fill(g.color, 1.0),
            })
            .collect();
        let area_px = Rect {
            x0: f64::from(xr.start),
            x1: f64::from(xr.end),
            y0: f64::from(yr.start),
            y1: f64::from(yr.end),
        };
        draw_legend(root, &area_px, &entries, &occ)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const R: Rect = Rect {
        x0: 0.0,
        x1: 1.0,
        y0: 0.0,
        y1: 1.0,
    };

    #[test]
    fn format_by_extension() {
        assert_eq!(Format::of(Path::new("a/b.PNG")).unwrap(), Format::Png);
        assert_eq!(Format::of(Path::new("b.svg")).unwrap(), Format::Svg);
        let e = Format::of(Path::new("out/fig.pdf")).unwrap_err();
        assert!(e.to_string().contains("out/fig.pdf"), "{e}");
        assert!(Format::of(Path::new("noext")).is_err());
    }

    #[test]
    fn segment_clipping() {
        assert_eq!(
            clip_segment((0.2, 0.2), (0.8, 0.8), &R),
            Some(((0.2, 0.2), (0.8, 0.8)))
        );
        let (p, q) = clip_segment((-1.0, 0.5), (2.0, 0.5), &R).unwrap();
        assert_eq!((p, q), ((0.0, 0.5), (1.0, 0.5)));
        assert_eq!(clip_segment((2.0, 2.0), (3.0, 3.0), &R), None);
        assert_eq!(
            clip_segment((0.5, 0.5), (0.5, 0.5), &R),
            Some(((0.5, 0.5), (0.5, 0.5)))
        );
    }

    #[test]
    fn polyline_clipping_splits_at_exits() {
        let pts = [(0.1, 0.5), (0.5, 2.0), (0.9, 0.5)];
        let pieces = clip_polyline(&pts, &R);
        assert_eq!(pieces.len(), 2);
        assert_eq!(pieces[0][0], (0.1, 0.5));
        assert_eq!(pieces[1].last(), Some(&(0.9, 0.5)));
        let inside = [(0.1, 0.1), (0.2, 0.2), (0.3, 0.3)];
        assert_eq!(clip_polyline(&inside, &R), vec![inside.to_vec()]);
    }

    #[test]
    fn polygon_clipping() {
        let sq = [(-1.0, -1.0), (2.0, -1.0), (2.0, 2.0), (-1.0, 2.0)];
        let c = clip_polygon(&sq, &R);
        assert_eq!(c.len(), 4);
        assert!(c.iter().all(|p| R.contains(*p)));
        assert!(clip_polygon(&[(5.0, 5.0), (6.0, 5.0), (6.0, 6.0)], &R).is_empty());
    }

    #[test]
    fn dashes_follow_the_pattern() {
        let d = dash_polyline(&[(0.0, 0.0), (10.0, 0.0), (10.0, 10.0)], &[4.0, 2.0]);
        // 20 px of path: on 0-4, 6-10, 12-16, 18-20.
        assert_eq!(d.len(), 4);
        assert_eq!(d[1], vec![(6.0, 0.0), (10.0, 0.0)]);
        assert_eq!(d[2], vec![(10.0, 2.0), (10.0, 6.0)]);
        assert!(dash_polyline(&[(0.0, 0.0)], &[4.0, 2.0]).is_empty());
        assert!(dash_polyline(&[(0.0, 0.0), (1.0, 1.0)], &[0.0, 2.0]).is_empty());
    }

    #[test]
    fn runs_break_at_nan() {
        let r = finite_runs([(0.0, 0.0), (1.0, f64::NAN), (2.0, 2.0), (3.0, 3.0)].into_iter());
        assert_eq!(r, vec![vec![(0.0, 0.0)], vec![(2.0, 2.0), (3.0, 3.0)]]);
        assert!(finite_runs(std::iter::empty()).is_empty());
    }

    #[test]
    fn ranges() {
        assert_eq!(auto_range(None, 0.05), (0.0, 1.0));
        assert_eq!(auto_range(Some((0.0, 0.0)), 0.05), (-1.0, 1.0));
        let (lo, hi) = auto_range(Some((0.5, 0.5)), 0.05);
        assert!(lo < 0.5 && hi > 0.5);
        assert_eq!(auto_range(Some((0.0, 1.0)), 0.0), (0.0, 1.0));
        assert!(explicit_range("p", "x", (1.0, 0.0)).is_err());
        assert!(explicit_range("p", "y", (f64::NAN, 1.0)).is_err());
        let (lo, hi) = explicit_range("p", "y", (0.3, 0.3)).unwrap();
        assert!(lo < 0.3 && hi > 0.3);
        assert_eq!(
            minmax([f64::NAN, 2.0, -1.0, f64::INFINITY].into_iter()),
            Some((-1.0, 2.0))
        );
    }

    #[test]
    fn tick_labels() {
        assert_eq!(tick_step(0.0, 1.0, 8), 0.2);
        assert_eq!(tick_step(0.0, 1.0, 11), 0.1);
        assert_eq!(tick_step(0.0, 0.0081, 10), 0.001);
        assert_eq!(tick_step(0.3, 0.8, 8), 0.1);
        assert_eq!(tick_step(0.0, 0.0, 8), 1.0);
        let f = tick_formatter(0.0, 1.0, 8);
        assert_eq!(f(&0.2), "0.2");
        assert_eq!(f(&-0.0), "0.0");
        let f = tick_formatter(-0.04, 0.16, 8);
        assert_eq!(f(&0.05), "0.05");
        let f = tick_formatter(0.0, 2e-4, 8);
        assert_eq!(f(&1e-4), "1.0e-4");
        let f = tick_formatter(0.0, 200.0, 8);
        assert_eq!(f(&50.0), "50");
        let f = tick_formatter(1e6, 1.2e6, 8);
        assert_eq!(f(&1.05e6), "1.05e6");
    }

    #[test]
    fn legend_avoids_data() {
        let area = Rect {
            x0: 0.0,
            x1: 400.0,
            y0: 0.0,
            y1: 300.0,
        };
        // Data along the top edge: the legend goes to the bottom.
        let mut occ = Occupied::default();
        occ.add_polyline(&[(0.0, 20.0), (400.0, 20.0)]);
        let r = best_legend_rect(&area, (100.0, 50.0), &occ);
        assert!(r.y0 > 150.0, "{r:?}");
        // Nothing to avoid: upper right.
        let r = best_legend_rect(&area, (100.0, 50.0), &Occupied::default());
        assert!(r.x0 > 200.0 && r.y0 < 50.0, "{r:?}");
    }

    #[test]
    fn point_in_polygon() {
        let sq = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)];
        assert!(in_polygon((0.5, 0.5), &sq));
        assert!(!in_polygon((1.5, 0.5), &sq));
        assert!(!in_polygon((0.5, 0.5), &[]));
    }

    #[test]
    fn png_encoding_is_well_formed() {
        let png = encode_png(2, 1, &[255, 0, 0, 0, 0, 255]).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
        assert_eq!(&png[12..16], b"IHDR");
        assert_eq!(u32::from_be_bytes(png[16..20].try_into().unwrap()), 2);
        assert_eq!(u32::from_be_bytes(png[20..24].try_into().unwrap()), 1);
        assert!(png.ends_with(&[0, 0, 0, 0, b'I', b'E', b'N', b'D', 0xAE, 0x42, 0x60, 0x82]));
        assert!(encode_png(2, 2, &[0; 3]).is_err());
    }
}
