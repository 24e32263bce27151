//! `foamfit compare`: CT profiles against OpenFOAM cases (paper Figs. 9 to 11).

use anyhow::{bail, Context, Result};
use clap::Args;
use foamfit::fsutil::write_atomic;
use foamfit::results::compare::{
    compare_column, extract_column, read_any_case, read_ct_csv, synthetic_ct, write_ct_csv,
    CaseData, Comparison, CtProfile, MeshUnit, Position, SprueSide, Surface, TimeSel,
};
use foamfit::results::plot::{
    bar_chart, plot_panels, Band, BarGroup, Color, LineStyle, Panel, Series,
};
use foamfit::results::vtk::SymOrder;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

#[derive(Args, Debug)]
#[command(after_long_help = COMPARE_HELP)]
pub struct CompareArgs {
    /// CT profile CSV(s): z (mm from the sprue-side surface), A11, A22 and optionally
    /// A11_min, A11_max, A22_min, A22_max. One file per CT position.
    #[arg(required_unless_present_any = ["synthetic_ct", "reference_case"])]
    pub ct: Vec<PathBuf>,
    /// Compare against a (finer) run instead of CT files: the reference profile at each
    /// --position (default CT1 and CT2) is this case's column, at its cell centres. For
    /// mesh and time-step convergence (the plate presets' speed/accuracy table).
    #[arg(long, conflicts_with = "ct")]
    pub reference_case: Option<PathBuf>,
    /// Orientation field of --reference-case. [default: the cases' field]
    #[arg(long, requires = "reference_case")]
    pub reference_field: Option<String>,
    /// Time directory of --reference-case: latest or a time value. [default: --time]
    #[arg(long, requires = "reference_case")]
    pub reference_time: Option<String>,
    /// OpenFOAM case directory (serial or decomposed), or a VTK result: a .vtu or .vtk
    /// file (unstructured grid, A as cell data) or a foamToVTK output directory; repeat
    /// for several models.
    #[arg(long = "case", required = true)]
    pub cases: Vec<PathBuf>,
    /// Orientation field of each case (one per --case, or one for all): A, or a
    /// passive model of a plate case such as A_ftFitted (prepare plate --also-preset).
    #[arg(long = "field")]
    pub fields: Vec<String>,
    /// Label of each case in the table and plots (one per --case). [default: the
    /// directory name, with the field when it is not A]
    #[arg(long = "label")]
    pub labels: Vec<String>,
    /// Position of each CT file: CT1, CT2 or 'x1,x2' in mm (one per CT file).
    /// [default: from the file name (ct1/ct2 in it)]
    #[arg(long = "position", allow_hyphen_values = true)]
    pub positions: Vec<String>,
    /// Time directory to read: latest or a time value.
    #[arg(long, default_value = "latest")]
    pub time: String,
    /// Which x3 face is the sprue-side surface (z = 0): min or max. [default: the case's
    /// scene (scene.toml of a plate case: max; constant/foamfitScene.toml), else min]
    #[arg(long)]
    pub sprue_side: Option<String>,
    /// x3 of the sprue-side surface in mm. [default: the scene's, else half a cell beyond
    /// the outermost cell centre]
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
    /// Profile plot like Figs. 9/10 (.png or .svg); the MSE bar chart (Fig. 11) is written
    /// beside it as <stem>-mse.<ext> unless --bar-plot is given.
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// MSE bar chart like Fig. 11 (.png or .svg).
    #[arg(long)]
    pub bar_plot: Option<PathBuf>,
    /// CSV of the MSE table.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// CSV of the profiles at the CT z's (position, label, z, simulated and CT values).
    #[arg(long)]
    pub profiles_out: Option<PathBuf>,
    /// VTK poly data (.vtp or .vtk) for ParaView, in mesh units: the CT points (series 0,
    /// A11, A22 of the CT file; A is NaN) and every case's column cells (series k for the
    /// k-th --case, A as a 9-component tensor), with z_mm and the position index.
    #[arg(long)]
    pub vtk_out: Option<PathBuf>,
    /// Generator of the synthetic example: write a CT profile made from the (single)
    /// case's column at the (single) position plus seeded noise, then stop.
    #[arg(long, hide = true)]
    pub synthetic_ct: Option<PathBuf>,
    /// Seed of --synthetic-ct.
    #[arg(long, hide = true, default_value_t = 1)]
    pub seed: u64,
    /// Noise standard deviation of --synthetic-ct.
    #[arg(long, hide = true, default_value_t = 0.02)]
    pub noise: f64,
    /// Number of synthetic scans of --synthetic-ct.
    #[arg(long, hide = true, default_value_t = 3)]
    pub scans: usize,
}

const COMPARE_HELP: &str = "\
Per case and CT position: the column of cells nearest to the vertical line at (x1, x2),
z measured from the sprue-side surface, simulation taken at the cell centres when the CT
z's are cell-centre z's, else linearly interpolated in z; MSE of A11, of A22 and their
sum over the CT points. Positions: CT1 = (138, 0) mm, CT2 = (216, 0) mm, or the case's
scene metadata (a plate case's scene.toml [sampling] ct1/ct2, or constant/foamfitScene.toml
ct1_mm/ct2_mm). The mesh is read in metres (--mesh-unit).

Example (paper Figs. 9 and 11):
  foamfit compare data/ct/ct1-synthetic.csv data/ct/ct2-synthetic.csv \\
      --position CT1 --position CT2 \\
      --case runs/ft-bay --label 'FT Bay' --case runs/ard-fit --label 'ARD-RSC fit' \\
      --out mse.csv --plot profiles.png

Mesh convergence (a coarse run against a finer one, same field, both at their latest time):
  foamfit compare --reference-case runs/medium --case runs/coarse --field A_ardRscFitted \\
      --out conv.csv --profiles-out conv-profiles.csv --plot conv.png";

/// A `--position` value.
fn parse_position(s: &str) -> Result<Position> {
    s.parse::<Position>()
        .map_err(|e| anyhow::anyhow!("--position: {e}"))
}

/// The position of the `k`-th CT file.
fn position_of(args: &CompareArgs, k: usize, path: &Path) -> Result<Position> {
    let given = match args.positions.len() {
        0 => None,
        n if n == args.ct.len() || (args.ct.is_empty() && n == 1) => {
            Some(args.positions[k].as_str())
        }
        n => bail!(
            "{n} --position for {} CT file(s): give one per CT file",
            args.ct.len()
        ),
    };
    if let Some(s) = given {
        return parse_position(s);
    }
    let stem = path
        .file_name()
        .map(|n| n.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    match (stem.contains("ct1"), stem.contains("ct2")) {
        (true, false) => Ok(Position::Ct1),
        (false, true) => Ok(Position::Ct2),
        _ => bail!(
            "{}: cannot tell the CT position from the file name; give --position CT1|CT2|x1,x2",
            path.display()
        ),
    }
}

/// The reference profiles of `--reference-case`: its column at each `--position`
/// (default CT1, CT2), of `--reference-field` or the cases' common field.
fn reference_profiles(
    args: &CompareArgs,
    reference: &Path,
    time: TimeSel,
    unit: MeshUnit,
) -> Result<Vec<(CtProfile, Position)>> {
    let field = match &args.reference_field {
        Some(f) => f.clone(),
        None => {
            let fields = fields(args)?;
            match fields.split_first() {
                Some((first, rest)) if rest.iter().all(|f| f == first) => first.clone(),
                _ => bail!(
                    "--reference-case with cases of different --field: give --reference-field, \
                     or compare one field at a time"
                ),
            }
        }
    };
    let time = match &args.reference_time {
        Some(t) => t
            .parse::<TimeSel>()
            .map_err(|e| anyhow::anyhow!("--reference-time: {e}"))?,
        None => time,
    };
    let positions: Vec<Position> = if args.positions.is_empty() {
        vec![Position::Ct1, Position::Ct2]
    } else {
        args.positions
            .iter()
            .map(|s| parse_position(s))
            .collect::<Result<_>>()?
    };
    let data = read_any_case(
        reference,
        &field,
        time,
        unit,
        !args.no_postprocess,
        order(args)?,
    )
    .with_context(|| format!("reference case {} field {field}", reference.display()))?;
    let mut out = Vec::new();
    for pos in positions {
        let at = pos.resolve(&data.scene);
        let col = extract_column(&data.centres_mm, &data.a, at, surface_for(args, &data)?)
            .with_context(|| format!("reference case {}", reference.display()))?;
        warn_unfilled(&data, &col, &pos.name());
        out.push((CtProfile::from_column(&col, data.case.clone()), pos));
    }
    Ok(out)
}

fn order(args: &CompareArgs) -> Result<SymOrder> {
    args.vtk_order
        .parse::<SymOrder>()
        .map_err(|e| anyhow::anyhow!("--vtk-order: {e}"))
}

fn surface_for(args: &CompareArgs, case: &CaseData) -> Result<Surface> {
    let side = args
        .sprue_side
        .as_deref()
        .map(str::parse::<SprueSide>)
        .transpose()
        .map_err(|e| anyhow::anyhow!("--sprue-side: {e}"))?;
    Ok(case.scene.surface(side, args.surface_x3))
}

/// The orientation field of each case: `--field` once per case, once for all, or A.
fn fields(args: &CompareArgs) -> Result<Vec<String>> {
    match args.fields.len() {
        0 => Ok(vec!["A".to_string(); args.cases.len()]),
        1 => Ok(vec![args.fields[0].clone(); args.cases.len()]),
        n if n == args.cases.len() => Ok(args.fields.clone()),
        n => bail!(
            "{n} --field for {} --case: give one field per case or one for all",
            args.cases.len()
        ),
    }
}

fn labels(args: &CompareArgs) -> Result<Vec<String>> {
    if args.labels.is_empty() {
        return Ok(args
            .cases
            .iter()
            .zip(fields(args)?)
            .map(|(c, f)| {
                let dir = c
                    .file_name()
                    .map(|n| n.to_string_lossy().into_owned())
                    .unwrap_or_else(|| c.display().to_string());
                if f == "A" {
                    dir
                } else {
                    format!("{dir}:{f}")
                }
            })
            .collect());
    }
    if args.labels.len() != args.cases.len() {
        bail!(
            "{} --label for {} --case: give one label per case",
            args.labels.len(),
            args.cases.len()
        );
    }
    Ok(args.labels.clone())
}

struct Row {
    position: String,
    at_mm: [f64; 2],
    label: String,
    case: PathBuf,
    time: String,
    cmp: Comparison,
}

pub fn run(args: CompareArgs) -> Result<()> {
    let time = args
        .time
        .parse::<TimeSel>()
        .map_err(|e| anyhow::anyhow!("--time: {e}"))?;
    let unit = args
        .mesh_unit
        .parse::<MeshUnit>()
        .map_err(|e| anyhow::anyhow!("--mesh-unit: {e}"))?;
    if let Some(s) = &args.sprue_side {
        s.parse::<SprueSide>()
            .map_err(|e| anyhow::anyhow!("--sprue-side: {e}"))?;
    }
    if let Some(z) = args.surface_x3 {
        if !z.is_finite() {
            bail!("--surface-x3: not finite");
        }
    }
    order(&args)?;
    let labels = labels(&args)?;
    {
        use super::outputs::{check_all, Kind};
        check_all(&[
            ("--out", args.out.as_deref(), Kind::File),
            ("--profiles-out", args.profiles_out.as_deref(), Kind::File),
            ("--vtk-out", args.vtk_out.as_deref(), Kind::File),
            ("--plot", args.plot.as_deref(), Kind::Plot),
            ("--bar-plot", args.bar_plot.as_deref(), Kind::Plot),
            ("--synthetic-ct", args.synthetic_ct.as_deref(), Kind::File),
        ])?;
    }
    if let Some(out) = &args.synthetic_ct {
        return make_synthetic(&args, out, time, unit);
    }
    let cts = match &args.reference_case {
        Some(reference) => reference_profiles(&args, reference, time, unit)?,
        None => {
            let mut cts: Vec<(CtProfile, Position)> = Vec::new();
            for (k, p) in args.ct.iter().enumerate() {
                let pos = position_of(&args, k, p)?;
                let ct = read_ct_csv(p)?;
                cts.push((ct, pos));
            }
            cts
        }
    };
    let mut cases = Vec::new();
    for (c, field) in args.cases.iter().zip(fields(&args)?) {
        let data = read_any_case(c, &field, time, unit, !args.no_postprocess, order(&args)?)
            .with_context(|| format!("case {} field {field}", c.display()))?;
        if let Some(why) = foamfit::openfoam::run::record::partial(c) {
            eprintln!(
                "warning: case {}: partial run: {why}; compared at t = {}",
                c.display(),
                data.time
            );
        }
        cases.push(data);
    }
    let mut rows = Vec::new();
    // Several fields of one case (--field A_ftFitted ...) share its columns: warn once.
    let mut warned = std::collections::HashSet::new();
    for (ct, pos) in &cts {
        for (data, label) in cases.iter().zip(&labels) {
            let at = pos.resolve(&data.scene);
            let col = extract_column(&data.centres_mm, &data.a, at, surface_for(&args, data)?)
                .with_context(|| format!("case {}", data.case.display()))?;
            if warned.insert((data.case.clone(), data.time.clone(), pos.name())) {
                warn_unfilled(data, &col, &pos.name());
            }
            let outside = foamfit::results::compare::check_ct_thickness(&col, ct)
                .with_context(|| format!("case {} at {}", data.case.display(), pos.name()))?;
            if outside > 0 {
                eprintln!(
                    "warning: {} at {}: {outside} CT point(s) of {} lie beyond the wall \
                     (within one cell); they take the outermost cell's value",
                    data.case.display(),
                    pos.name(),
                    ct.source.display()
                );
            }
            rows.push(Row {
                position: pos.name(),
                at_mm: at,
                label: label.clone(),
                case: data.case.clone(),
                time: data.time.clone(),
                cmp: compare_column(col, ct),
            });
        }
    }
    print!("{}", table(&rows));
    if let Some(out) = &args.out {
        write_atomic(out, mse_csv(&rows).as_bytes())
            .with_context(|| format!("cannot write {}", out.display()))?;
        eprintln!("  wrote {}", out.display());
    }
    if let Some(out) = &args.profiles_out {
        write_atomic(
            out,
            profiles_csv(&rows, &cts, args.reference_case.is_some()).as_bytes(),
        )
        .with_context(|| format!("cannot write {}", out.display()))?;
        eprintln!("  wrote {}", out.display());
    }
    if let Some(out) = &args.vtk_out {
        foamfit::results::vtk::write_points(out, &vtk_points(&rows, &cts, &labels, unit))?;
        eprintln!("  wrote {}", out.display());
    }
    let bar = args.bar_plot.clone().or_else(|| {
        args.plot.as_ref().map(|p| {
            let stem = p
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "compare".into());
            let ext = p
                .extension()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "png".into());
            p.with_file_name(format!("{stem}-mse.{ext}"))
        })
    });
    let reference = match &args.reference_case {
        Some(r) => format!("reference {}", r.display()),
        None => "CT".to_string(),
    };
    if let Some(plot) = &args.plot {
        plot_profiles(plot, &rows, &cts, &labels, &reference)?;
        eprintln!("  wrote {}", plot.display());
    }
    if let Some(bar) = &bar {
        plot_bars(bar, &rows, &cts, &labels, &reference)?;
        eprintln!("  wrote {}", bar.display());
    }
    Ok(())
}

/// A VOF case (`alpha.melt` at the time read) whose column is not all melt: its A is
/// partly that of the gas ahead of the front. Warns on stderr; silent otherwise.
fn warn_unfilled(data: &CaseData, col: &foamfit::results::compare::Column, position: &str) {
    let Ok(f) = foamfit::openfoam::read_case_field(&data.case, &data.time, "alpha.melt") else {
        return;
    };
    let Ok(alpha) = f.rows::<1>(Some(data.a.len())) else {
        return;
    };
    let min = col
        .cells
        .iter()
        .map(|&i| alpha[i][0])
        .fold(f64::INFINITY, f64::min);
    if min < foamfit::openfoam::check::plate::FILLED {
        eprintln!(
            "warning: {} at {position}, time {}: the column is not filled (min alpha.melt {min:.3}); its A is partly the gas's",
            data.case.display(),
            data.time
        );
    }
}

/// The points of `--vtk-out` (see its help), coordinates in mesh units.
fn vtk_points(
    rows: &[Row],
    cts: &[(CtProfile, Position)],
    labels: &[String],
    unit: MeshUnit,
) -> foamfit::results::vtk::PointSet {
    let to_mesh = 1.0 / unit.to_mm();
    let (mut pts, mut series, mut pos, mut z, mut a11, mut a22, mut a) =
        (vec![], vec![], vec![], vec![], vec![], vec![], vec![]);
    for (p, (ct, position)) in cts.iter().enumerate() {
        // the CT points on the first case's column (its x1, x2 and surface)
        let Some(r) = rows.iter().find(|r| r.position == position.name()) else {
            continue;
        };
        let col = &r.cmp.column;
        let up = col.x3_mm.first().is_none_or(|&x| x >= col.surface_x3_mm);
        for k in 0..ct.len() {
            let x3 = col.surface_x3_mm + if up { ct.z_mm[k] } else { -ct.z_mm[k] };
            pts.push([col.centre_mm[0], col.centre_mm[1], x3].map(|x| x * to_mesh));
            series.push(0.0);
            pos.push(p as f64);
            z.push(ct.z_mm[k]);
            a11.push(ct.a11[k]);
            a22.push(ct.a22[k]);
            a.extend([f64::NAN; 9]);
        }
        for r in rows.iter().filter(|r| r.position == position.name()) {
            let k = labels.iter().position(|l| *l == r.label).unwrap_or(0) + 1;
            let col = &r.cmp.column;
            for (i, t) in col.a.iter().enumerate() {
                pts.push([col.centre_mm[0], col.centre_mm[1], col.x3_mm[i]].map(|x| x * to_mesh));
                series.push(k as f64);
                pos.push(p as f64);
                z.push(col.z_mm[i]);
                a11.push(t[0]);
                a22.push(t[3]);
                a.extend([t[0], t[1], t[2], t[1], t[3], t[4], t[2], t[4], t[5]]);
            }
        }
    }
    let arr = |name: &str, n_comp: usize, values: Vec<f64>| foamfit::results::vtk::Array {
        name: name.into(),
        n_comp,
        values,
    };
    foamfit::results::vtk::PointSet {
        points: pts,
        arrays: vec![
            arr("series", 1, series),
            arr("position", 1, pos),
            arr("z_mm", 1, z),
            arr("A11", 1, a11),
            arr("A22", 1, a22),
            arr("A", 9, a),
        ],
    }
}

fn table(rows: &[Row]) -> String {
    let lw = rows.iter().map(|r| r.label.len()).max().unwrap_or(5).max(5);
    let pw = rows
        .iter()
        .map(|r| r.position.len())
        .max()
        .unwrap_or(8)
        .max(8);
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{:<pw$}  {:<lw$}  {:>8}  {:>3}  {:<14}  {:>11}  {:>11}  {:>11}",
        "position", "label", "time", "n", "sampling", "MSE_A11", "MSE_A22", "MSE_sum"
    );
    for r in rows {
        let _ = writeln!(
            s,
            "{:<pw$}  {:<lw$}  {:>8}  {:>3}  {:<14}  {:>11.4e}  {:>11.4e}  {:>11.4e}",
            r.position,
            r.label,
            r.time,
            r.cmp.a11_at_ct.len(),
            r.cmp.sampling.to_string(),
            r.cmp.mse_a11,
            r.cmp.mse_a22,
            r.cmp.mse_sum()
        );
    }
    s
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

fn mse_csv(rows: &[Row]) -> String {
    let mut s = String::from(
        "position,x1_mm,x2_mm,label,case,time,n_points,sampling,column_x1_mm,column_x2_mm,mse_A11,mse_A22,mse_sum\n",
    );
    for r in rows {
        let c = &r.cmp;
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{},{},{:e},{:e},{:e}",
            csv_field(&r.position),
            r.at_mm[0],
            r.at_mm[1],
            csv_field(&r.label),
            csv_field(&r.case.display().to_string()),
            r.time,
            c.a11_at_ct.len(),
            c.sampling,
            c.column.centre_mm[0],
            c.column.centre_mm[1],
            c.mse_a11,
            c.mse_a22,
            c.mse_sum()
        );
    }
    s
}

fn profiles_csv(rows: &[Row], cts: &[(CtProfile, Position)], reference: bool) -> String {
    let mut s = String::from(if reference {
        "position,label,z_mm,A11_sim,A22_sim,A11_ref,A22_ref\n"
    } else {
        "position,label,z_mm,A11_sim,A22_sim,A11_ct,A22_ct\n"
    });
    for r in rows {
        let Some((ct, _)) = cts.iter().find(|(_, p)| p.name() == r.position) else {
            continue;
        };
        for i in 0..ct.len() {
            let _ = writeln!(
                s,
                "{},{},{},{},{},{},{}",
                csv_field(&r.position),
                csv_field(&r.label),
                ct.z_mm[i],
                r.cmp.a11_at_ct[i],
                r.cmp.a22_at_ct[i],
                ct.a11[i],
                ct.a22[i]
            );
        }
    }
    s
}

fn plot_profiles(
    path: &Path,
    rows: &[Row],
    cts: &[(CtProfile, Position)],
    labels: &[String],
    reference: &str,
) -> Result<()> {
    let mut panels = Vec::new();
    for (ct, pos) in cts {
        let mut p = Panel::new(
            format!("{} (A11 solid, A22 dashed)", pos.name()),
            "z from the sprue-side surface [mm]",
            "A11, A22",
        );
        p.y_range = Some((0.0, 1.0));
        // 0 .. the thickness (last centre + half a cell), or the CT's last z
        let mut z_end = ct.z_mm.last().copied().unwrap_or(0.0);
        for r in rows.iter().filter(|r| r.position == pos.name()) {
            let z = &r.cmp.column.z_mm;
            if let (Some(a), Some(b)) = (z.first(), z.last()) {
                z_end = z_end.max(a + b);
            }
        }
        if z_end > 0.0 && z_end.is_finite() {
            p.x_range = Some((0.0, z_end));
        }
        if let Some((lo, hi)) = &ct.a11_band {
            p.bands.push(Band::new(
                "CT min/max",
                ct.z_mm.clone(),
                lo.clone(),
                hi.clone(),
            ));
        }
        if let Some((lo, hi)) = &ct.a22_band {
            p.bands
                .push(Band::new("", ct.z_mm.clone(), lo.clone(), hi.clone()));
        }
        for (k, label) in labels.iter().enumerate() {
            let Some(r) = rows
                .iter()
                .find(|r| &r.label == label && r.position == pos.name())
            else {
                continue;
            };
            let col = &r.cmp.column;
            let c = Color::model(k);
            p.series
                .push(Series::new(label.clone(), col.z_mm.clone(), col.a11()).with_color(c));
            p.series.push(
                Series::new("", col.z_mm.clone(), col.a22())
                    .with_color(c)
                    .with_style(LineStyle::Dashed),
            );
        }
        p.series.push(
            Series::new(
                format!("{reference} A11, A22"),
                ct.z_mm.clone(),
                ct.a11.clone(),
            )
            .with_style(LineStyle::Markers),
        );
        p.series
            .push(Series::new("", ct.z_mm.clone(), ct.a22.clone()).with_style(LineStyle::Markers));
        panels.push(p);
    }
    let cols = panels.len().clamp(1, 2);
    plot_panels(
        path,
        "Through-thickness orientation at the CT positions",
        &panels,
        cols,
    )
    .with_context(|| format!("plot {}", path.display()))
}

fn plot_bars(
    path: &Path,
    rows: &[Row],
    cts: &[(CtProfile, Position)],
    labels: &[String],
    reference: &str,
) -> Result<()> {
    let mut categories = Vec::new();
    for (_, pos) in cts {
        for comp in ["A11", "A22", "sum"] {
            categories.push(format!("{comp} {}", pos.name()));
        }
    }
    let groups: Vec<BarGroup> = labels
        .iter()
        .enumerate()
        .map(|(k, label)| {
            let mut values = Vec::new();
            for (_, pos) in cts {
                match rows
                    .iter()
                    .find(|r| &r.label == label && r.position == pos.name())
                {
                    Some(r) => values.extend([r.cmp.mse_a11, r.cmp.mse_a22, r.cmp.mse_sum()]),
                    None => values.extend([f64::NAN; 3]),
                }
            }
            BarGroup {
                label: label.clone(),
                values,
                color: Color::model(k),
            }
        })
        .collect();
    bar_chart(
        path,
        &format!("Mean squared error against {reference}"),
        &categories,
        &groups,
        "MSE",
    )
    .with_context(|| format!("plot {}", path.display()))
}

fn make_synthetic(args: &CompareArgs, out: &Path, time: TimeSel, unit: MeshUnit) -> Result<()> {
    if args.cases.len() != 1 || args.positions.len() > 1 {
        bail!("--synthetic-ct takes one --case and at most one --position");
    }
    if !(args.noise.is_finite() && args.noise >= 0.0) {
        bail!("--noise: must be finite and >= 0");
    }
    let pos = match args.positions.first() {
        Some(s) => parse_position(s)?,
        None => Position::Ct1,
    };
    let case = &args.cases[0];
    let field = fields(args)?
        .into_iter()
        .next()
        .unwrap_or_else(|| "A".into());
    let data = read_any_case(case, &field, time, unit, !args.no_postprocess, order(args)?)
        .with_context(|| format!("case {}", case.display()))?;
    let at = pos.resolve(&data.scene);
    let col = extract_column(&data.centres_mm, &data.a, at, surface_for(args, &data)?)?;
    let ct = synthetic_ct(&col, args.seed, args.noise, args.scans);
    let comment = format!(
        "SYNTHETIC example CT profile -- NOT measured data.\n\
         Made by: foamfit compare --synthetic-ct {} --case {} --position {} --time {} \
         --seed {} --noise {} --scans {}\n\
         = the simulated column at ({}, {}) mm (cells at x1 = {:.3}, x2 = {:.3} mm, time {}) \
         plus Gaussian noise (sd {}) in {} synthetic scans; A11/A22 = scan mean, _min/_max \
         = scan range. z in mm from the sprue-side surface.",
        out.display(),
        case.display(),
        pos.name(),
        args.time,
        args.seed,
        args.noise,
        args.scans,
        at[0],
        at[1],
        col.centre_mm[0],
        col.centre_mm[1],
        data.time,
        args.noise,
        args.scans
    );
    write_ct_csv(out, &ct, &comment)?;
    eprintln!("  wrote {} (synthetic)", out.display());
    Ok(())
}
