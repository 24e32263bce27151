//! The sample panels of the plot tests (tests/plot.rs) and of the example that writes
//! them for a look (`cargo run --example plot_samples -- DIR`): the paper's time-history
//! figures, through-thickness profiles, and edge cases.

use foamfit::results::plot::{Band, Color, LineStyle, Panel, Series};

fn linspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| a + (b - a) * i as f64 / (n - 1) as f64)
        .collect()
}

/// Four panels like the paper's time-history figures: an SPH band, a black data line and
/// five models in the model colours and all line styles.
pub fn orientation_panels() -> Vec<Panel> {
    let t = linspace(0.0, 10.0, 201);
    let comps: [(&str, f64, f64); 4] = [
        ("A11", 0.33, 0.45),
        ("A12", 0.0, 0.12),
        ("A22", 0.33, -0.3),
        ("A33", 0.33, -0.15),
    ];
    let styles = [
        LineStyle::Solid,
        LineStyle::Dashed,
        LineStyle::DashDot,
        LineStyle::Dotted,
        LineStyle::Markers,
    ];
    let models = ["Jeffery", "FT", "RSC", "ARD-RSC", "FT (fit)"];
    comps
        .iter()
        .map(|&(name, a0, da)| {
            let data: Vec<f64> = t
                .iter()
                .map(|&t| a0 + da * (1.0 - (-t / 2.0).exp()))
                .collect();
            let mut p = Panel::new(name, "time t [s]", name);
            p.bands.push(Band::new(
                "SPH min/max",
                t.clone(),
                data.iter().map(|v| v - 0.04).collect(),
                data.iter().map(|v| v + 0.04).collect(),
            ));
            p.series
                .push(Series::new("SPH mean", t.clone(), data.clone()).with_color(Color::Black));
            for (i, m) in models.iter().enumerate() {
                let rate = 1.0 + 0.6 * i as f64;
                let (x, y): (Vec<f64>, Vec<f64>) = if styles[i] == LineStyle::Markers {
                    let tm = linspace(0.0, 10.0, 21);
                    let y = tm
                        .iter()
                        .map(|&t| a0 + da * (1.0 - (-t / rate).exp()))
                        .collect();
                    (tm, y)
                } else {
                    let y = t
                        .iter()
                        .map(|&t| a0 + da * (1.0 - (-t / rate).exp()))
                        .collect();
                    (t.clone(), y)
                };
                p.series.push(
                    Series::new(*m, x, y)
                        .with_color(Color::model(i))
                        .with_style(styles[i]),
                );
            }
            p
        })
        .collect()
}

/// Two through-thickness profiles (CT markers and a model), with explicit ranges that clip
/// part of the model curve.
pub fn profile_panels() -> Vec<Panel> {
    let z = linspace(-1.0, 1.0, 41);
    ["CT1", "CT2"]
        .iter()
        .map(|ct| {
            let mut p = Panel::new(*ct, "A11", "z/h");
            let a11: Vec<f64> = z.iter().map(|z| 0.5 + 0.4 * z * z).collect();
            p.series
                .push(Series::new("CT", a11.clone(), z.clone()).with_style(LineStyle::Markers));
            p.series.push(
                Series::new("ARD-RSC", a11.iter().map(|a| a * 1.1).collect(), z.clone())
                    .with_color(Color::Blue),
            );
            // Data beyond the range is clipped, not drawn over the axes.
            p.x_range = Some((0.0, 1.0));
            p.y_range = Some((-1.0, 1.0));
            p
        })
        .collect()
}

/// Panels with empty, all-NaN, constant and gappy data.
pub fn edge_panels() -> Vec<Panel> {
    let nan = f64::NAN;
    let mut empty = Panel::new("empty", "x", "y");
    empty.series.push(Series::new("nothing", vec![], vec![]));
    empty
        .bands
        .push(Band::new("no band", vec![], vec![], vec![]));
    let mut all_nan = Panel::new("all NaN", "x", "y");
    all_nan
        .series
        .push(Series::new("nan", vec![nan, nan], vec![nan, 1.0]));
    let mut constant = Panel::new("constant", "x", "y");
    constant
        .series
        .push(Series::new("zero", vec![0.0, 1.0, 2.0], vec![0.0; 3]));
    constant
        .series
        .push(Series::new("single point", vec![1.0], vec![0.5]).with_style(LineStyle::Dashed));
    constant.x_range = Some((1.0, 1.0)); // zero-width explicit range is widened
    let mut gaps = Panel::new("gaps", "x", "y");
    gaps.series.push(
        Series::new(
            "gappy",
            vec![0.0, 0.5, 1.0, 2.0, 2.5, 3.0, 3.5, 4.0],
            vec![0.0, 0.5, nan, 2.0, 2.5, f64::INFINITY, 3.5, 4.0],
        )
        .with_color(Color::Green)
        .with_style(LineStyle::DashDot),
    );
    gaps.bands.push(Band::new(
        "gappy band",
        vec![0.0, 1.0, 2.0, 3.0, 4.0],
        vec![-1.0, -1.0, nan, 1.0, 2.0],
        vec![1.0, 1.0, 2.0, 3.0, nan],
    ));
    gaps.legend = false;
    vec![empty, all_nan, constant, gaps]
}
