//! `foamfit profile`: A11 and A22 along the flow path (paper Fig. 12).

use anyhow::{bail, Context, Result};
use clap::Args;
use foamfit::fsutil::write_atomic;
use foamfit::results::compare::{
    along_flow, interp_linear, read_any_case, read_ct_csv, FlowProfile, Layer, MeshUnit, Position,
    SprueSide, TimeSel,
};
use foamfit::results::plot::{plot_panels, Color, LineStyle, Panel, Series};
use foamfit::results::vtk::SymOrder;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

#[derive(Args, Debug)]
#[command(after_long_help = PROFILE_HELP)]
pub struct ProfileArgs {
    /// OpenFOAM case directories (serial or decomposed), or VTK results (.vtu/.vtk file
    /// or foamToVTK output directory), one per model.
    #[arg(required = true)]
    pub cases: Vec<PathBuf>,
    /// Layer of cells: surface (the row right under the sprue-side surface) or midplane.
    #[arg(long)]
    pub along_flow: String,
    /// Label of each case (one per case). [default: the directory name]
    #[arg(long = "label")]
    pub labels: Vec<String>,
    /// Orientation field of each case (one per case, or one for all): A, or a passive
    /// model of a plate case such as A_ftFitted.
    #[arg(long = "field")]
    pub fields: Vec<String>,
    /// Time directory to read: latest or a time value.
    #[arg(long, default_value = "latest")]
    pub time: String,
    /// x2 of the flow path in mm.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub x2: f64,
    /// Start of the path (x1 in mm; 0 is the sprue centre).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub from: f64,
    /// End of the path (x1 in mm). [default: CT2, 216]
    #[arg(long, allow_hyphen_values = true)]
    pub to: Option<f64>,
    /// Which x3 face is the sprue-side surface: min or max. [default: the scene's, else min]
    #[arg(long)]
    pub sprue_side: Option<String>,
    /// x3 of the sprue-side surface in mm (for the reported z).
    #[arg(long, allow_hyphen_values = true)]
    pub surface_x3: Option<f64>,
    /// Unit of the mesh coordinates: m (OpenFOAM) or mm.
    #[arg(long, default_value = "m")]
    pub mesh_unit: String,
    /// Do not run 'postProcess -func writeCellCentres' when a case has no C field.
    #[arg(long)]
    pub no_postprocess: bool,
    /// Order of a 6-component orientation in VTK inputs: vtk (xx yy zz xy yz xz, what
    /// foamToVTK and ParaView write) or openfoam (xx xy xz yy yz zz).
    #[arg(long, default_value = "vtk")]
    pub vtk_order: String,
    /// CT profile to mark on the plot (its value at the layer's z); repeat, with
    /// --ct-position for each.
    #[arg(long = "ct")]
    pub ct: Vec<PathBuf>,
    /// Position of each --ct file: CT1, CT2 or 'x1,x2' (mm).
    #[arg(long = "ct-position", allow_hyphen_values = true)]
    pub ct_positions: Vec<String>,
    /// CSV output (label,x1_mm,x2_mm,x3_mm,z_mm,A11,A22). [default: standard output]
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Plot like Fig. 12 (.png or .svg).
    #[arg(long)]
    pub plot: Option<PathBuf>,
}

const PROFILE_HELP: &str = "\
The row of cells whose x2 is nearest to --x2, split into columns of equal x1; per column
the cell right under the sprue-side surface (surface) or nearest the plate's midplane
(midplane). Columns taller than the plate's (the sprue) are cut to the plate's x3 range.

Example (paper Fig. 12a):
  foamfit profile runs/ft-bay runs/ard-fit --label 'FT Bay' --label 'ARD-RSC fit' \\
      --along-flow surface --plot along-surface.png";

pub fn run(args: ProfileArgs) -> Result<()> {
    let layer = args
        .along_flow
        .parse::<Layer>()
        .map_err(|e| anyhow::anyhow!("--along-flow: {e}"))?;
    let time = args
        .time
        .parse::<TimeSel>()
        .map_err(|e| anyhow::anyhow!("--time: {e}"))?;
    let unit = args
        .mesh_unit
        .parse::<MeshUnit>()
        .map_err(|e| anyhow::anyhow!("--mesh-unit: {e}"))?;
    let order = args
        .vtk_order
        .parse::<SymOrder>()
        .map_err(|e| anyhow::anyhow!("--vtk-order: {e}"))?;
    {
        use super::outputs::{check_all, Kind};
        check_all(&[
            ("--out", args.out.as_deref(), Kind::File),
            ("--plot", args.plot.as_deref(), Kind::Plot),
        ])?;
    }
    let side_flag = match &args.sprue_side {
        Some(s) => Some(
            s.parse::<SprueSide>()
                .map_err(|e| anyhow::anyhow!("--sprue-side: {e}"))?,
        ),
        None => None,
    };
    for (name, v) in [
        ("--x2", Some(args.x2)),
        ("--from", Some(args.from)),
        ("--to", args.to),
    ] {
        if v.is_some_and(|v| !v.is_finite()) {
            bail!("{name}: not finite");
        }
    }
    let labels: Vec<String> = if args.labels.is_empty() {
        args.cases
            .iter()
            .map(|c| {
                c.file_name()
                    .map(|n| n.to_string_lossy().into_owned())
                    .unwrap_or_else(|| c.display().to_string())
            })
            .collect()
    } else if args.labels.len() == args.cases.len() {
        args.labels.clone()
    } else {
        bail!(
            "{} --label for {} case(s): give one label per case",
            args.labels.len(),
            args.cases.len()
        );
    };
    if args.ct.len() != args.ct_positions.len() {
        bail!(
            "{} --ct file(s) but {} --ct-position: give one position per CT file",
            args.ct.len(),
            args.ct_positions.len()
        );
    }
    // The CT files and positions are read before any output (a bad one fails first).
    let mut cts = Vec::new();
    for (path, pos) in args.ct.iter().zip(&args.ct_positions) {
        let pos = pos
            .parse::<Position>()
            .map_err(|e| anyhow::anyhow!("--ct-position: {e}"))?;
        cts.push((read_ct_csv(path)?, pos));
    }
    let mut profiles: Vec<FlowProfile> = Vec::new();
    let mut first_scene = None;
    let fields: Vec<String> = match args.fields.len() {
        0 => vec!["A".to_string(); args.cases.len()],
        1 => vec![args.fields[0].clone(); args.cases.len()],
        n if n == args.cases.len() => args.fields.clone(),
        n => bail!(
            "{n} --field for {} case(s): give one field per case or one for all",
            args.cases.len()
        ),
    };
    for (case, field) in args.cases.iter().zip(&fields) {
        let data = read_any_case(case, field, time, unit, !args.no_postprocess, order)
            .with_context(|| format!("case {} field {field}", case.display()))?;
        let to = args
            .to
            .unwrap_or_else(|| Position::Ct2.resolve(&data.scene)[0]);
        if to < args.from {
            bail!("--to {to} is before --from {}", args.from);
        }
        let surface = data.scene.surface(side_flag, args.surface_x3);
        let prof = along_flow(
            &data.centres_mm,
            &data.a,
            args.x2,
            layer,
            surface,
            (args.from, to),
        )
        .with_context(|| format!("case {}", case.display()))?;
        if first_scene.is_none() {
            first_scene = Some(data.scene.clone());
        }
        profiles.push(prof);
    }
    let mut csv = String::from("label,x1_mm,x2_mm,x3_mm,z_mm,A11,A22\n");
    for (p, label) in profiles.iter().zip(&labels) {
        for i in 0..p.x1_mm.len() {
            let _ = writeln!(
                csv,
                "{},{},{},{},{},{},{}",
                label, p.x1_mm[i], p.x2_mm, p.x3_mm[i], p.z_mm[i], p.a11[i], p.a22[i]
            );
        }
    }
    match &args.out {
        Some(out) => {
            write_atomic(out, csv.as_bytes())
                .with_context(|| format!("cannot write {}", out.display()))?;
            eprintln!("  wrote {}", out.display());
        }
        None => print!("{csv}"),
    }
    if let Some(plot) = &args.plot {
        // CT marks: each CT profile's value at the layer's z (of the first case)
        let mut marks: Vec<(f64, f64, f64)> = Vec::new();
        let scene = first_scene.unwrap_or_default();
        for (ct, pos) in &cts {
            let z = layer_z(&profiles[0], &ct.z_mm, layer);
            let (a11, _) = interp_linear(&ct.z_mm, &ct.a11, &[z]);
            let (a22, _) = interp_linear(&ct.z_mm, &ct.a22, &[z]);
            marks.push((pos.resolve(&scene)[0], a11[0], a22[0]));
        }
        plot_flow(plot, &profiles, &labels, layer, &marks)?;
        eprintln!("  wrote {}", plot.display());
    }
    Ok(())
}

/// The z of the layer: the mean z of the profile's cells (surface), or the middle of the
/// CT range (midplane).
fn layer_z(p: &FlowProfile, ct_z: &[f64], layer: Layer) -> f64 {
    match layer {
        Layer::Surface if !p.z_mm.is_empty() => {
            p.z_mm
                .iter()
                .copied()
                .filter(|z| z.is_finite())
                .sum::<f64>()
                / p.z_mm.len() as f64
        }
        _ => match (ct_z.first(), ct_z.last()) {
            (Some(a), Some(b)) => 0.5 * (a + b),
            _ => f64::NAN,
        },
    }
}

fn plot_flow(
    path: &Path,
    profiles: &[FlowProfile],
    labels: &[String],
    layer: Layer,
    marks: &[(f64, f64, f64)],
) -> Result<()> {
    let title = match layer {
        Layer::Surface => "Under the sprue-side surface",
        Layer::Midplane => "Midplane",
    };
    let mut p = Panel::new(
        format!("{title} (A11 solid, A22 dashed)"),
        "x1 from the sprue centre [mm]",
        "A11, A22",
    );
    p.y_range = Some((0.0, 1.0));
    for (k, (prof, label)) in profiles.iter().zip(labels).enumerate() {
        let c = Color::model(k);
        p.series
            .push(Series::new(label.clone(), prof.x1_mm.clone(), prof.a11.clone()).with_color(c));
        p.series.push(
            Series::new("", prof.x1_mm.clone(), prof.a22.clone())
                .with_color(c)
                .with_style(LineStyle::Dashed),
        );
    }
    if !marks.is_empty() {
        let x: Vec<f64> = marks.iter().map(|m| m.0).collect();
        p.series.push(
            Series::new(
                "CT A11, A22",
                x.clone(),
                marks.iter().map(|m| m.1).collect(),
            )
            .with_style(LineStyle::Markers),
        );
        p.series.push(
            Series::new("", x, marks.iter().map(|m| m.2).collect()).with_style(LineStyle::Markers),
        );
    }
    plot_panels(path, "Orientation along the flow path", &[p], 1)
        .with_context(|| format!("plot {}", path.display()))
}
