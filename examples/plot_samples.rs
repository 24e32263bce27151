//! Writes the plot tests' sample figures (tests/common/plot_panels.rs) for a look at them:
//! the time-history panels as PNG and SVG, a bar chart, the through-thickness profiles and
//! the edge cases.
//!
//! Run: `cargo run --example plot_samples -- DIR` (default `target/plot-samples`).

#[path = "../tests/common/plot_panels.rs"]
mod plot_panels;

use foamfit::results::plot::{bar_chart, plot_panels, BarGroup, Color};
use plot_panels::{edge_panels, orientation_panels, profile_panels};
use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = std::env::args_os()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("target/plot-samples"));
    std::fs::create_dir_all(&dir)?;
    let title = "Orientation in simple shear";
    plot_panels(&dir.join("panels.png"), title, &orientation_panels(), 2)?;
    plot_panels(&dir.join("panels.svg"), title, &orientation_panels(), 2)?;
    let cases: Vec<String> = (1..=4).map(|i| format!("Case {i}")).collect();
    let groups: Vec<BarGroup> = ["Jeffery", "FT", "RSC", "ARD-RSC"]
        .iter()
        .enumerate()
        .map(|(i, m)| BarGroup {
            label: m.to_string(),
            values: (0..4)
                .map(|c| 1e-3 * (4.0 - i as f64) * (1.0 + 0.3 * c as f64))
                .collect(),
            color: Color::model(i),
        })
        .collect();
    bar_chart(
        &dir.join("bars.png"),
        "MSE per case",
        &cases,
        &groups,
        "MSE",
    )?;
    plot_panels(
        &dir.join("profiles.png"),
        "Through-thickness profiles",
        &profile_panels(),
        2,
    )?;
    plot_panels(&dir.join("edge.png"), "Edge cases", &edge_panels(), 2)?;
    println!("wrote {}", dir.display());
    Ok(())
}
