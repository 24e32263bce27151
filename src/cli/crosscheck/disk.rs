//! `foamfit crosscheck` of a disk case: every cell against the streamline reference.

use super::CrosscheckArgs;
use anyhow::{bail, Context, Result};
use foamfit::numerics::tensor::COMPONENT_NAMES;
use foamfit::openfoam::check::disk::{check_disk, CellCheck, DiskCheck, Layer};
use foamfit::results::plot::{plot_panels, Color, LineStyle, Panel, Series};
use std::fmt::Write as _;
use std::path::Path;

/// Default tolerance of a disk check: the coarse target of the plate presets.
pub const DISK_TOL: f64 = 0.03;

pub fn run(args: &CrosscheckArgs) -> Result<()> {
    let tol = args.tol.unwrap_or(DISK_TOL);
    let c = check_disk(&args.dir, args.object.as_deref())
        .with_context(|| format!("crosscheck {}", args.dir.display()))?;
    report(&c);
    let csv = args
        .csv
        .clone()
        .or_else(|| args.plot.as_ref().map(|p| p.with_extension("csv")));
    if let Some(csv) = &csv {
        write_csv(csv, &c).with_context(|| format!("--csv {}", csv.display()))?;
        eprintln!("  wrote {}", csv.display());
    }
    if let Some(plot) = &args.plot {
        plot_disk(plot, &c)?;
        eprintln!("  wrote {}", plot.display());
    }
    let m = c.max_error();
    if m.is_nan() || m > tol {
        bail!("max |dA| = {m:.3e} between OpenFOAM and the streamline reference exceeds --tol {tol:e}");
    }
    eprintln!("  max |dA| = {m:.3e} <= tol {tol:e} (against the streamline reference): OK");
    Ok(())
}

fn report(c: &DiskCheck) {
    let r = &c.record;
    eprintln!(
        "foamfit crosscheck {} (disk, {} x {} cells, div(phi,A) Gauss {}, model {} C_I {} aspect ratio {:.4}{}): time {}",
        c.case.display(),
        r.cells_radial,
        r.cells_gap,
        r.div_scheme,
        c.spec.kind,
        c.spec.ci,
        c.spec.aspect_ratio,
        if r.max_strain_per_substep > 0.0 {
            format!(", maxStrainPerSubstep {}", r.max_strain_per_substep)
        } else {
            String::new()
        },
        c.time
    );
    match (&c.previous_time, c.steady_change) {
        (Some(t), Some(d)) => eprintln!(
            "  steady: max |A({}) - A({t})| = {d:.2e} over all cells",
            c.time
        ),
        _ => eprintln!("  steady: only one write, the change is not known"),
    }
    eprintln!(
        "  reference: dopri5 (rtol 1e-10) along every cell-centre height from r = {} m, {} RHS evaluations",
        r.r_inner, c.rhs_evaluations
    );
    let d = c.has_discrete();
    eprintln!(
        "  {:<26} {:>10} {:>10}{}",
        "max |dA| (any component)",
        "OF - ref",
        "rms",
        if d {
            format!(" {:>12} {:>12}", "gradient", "transport")
        } else {
            String::new()
        }
    );
    let mut rows: Vec<(String, Option<Layer>)> = vec![("all cells".into(), None)];
    rows.extend(Layer::ALL.iter().map(|l| (l.name().to_string(), Some(*l))));
    for (name, l) in rows {
        let e = c.max_of(l, |x| Some(x.error()));
        let rms = if l.is_none() {
            format!("{:>10.3e}", c.rms_error())
        } else {
            format!("{:>10}", "")
        };
        let extra = if d {
            format!(
                " {:>12.3e} {:>12.3e}",
                c.max_of(l, CellCheck::gradient_error),
                c.max_of(l, CellCheck::transport_error)
            )
        } else {
            String::new()
        };
        eprintln!("  {name:<26} {e:>10.3e} {rms}{extra}");
    }
    if d {
        eprintln!(
            "  (gradient: the streamline ODE with the discrete L = T(fvc::grad(U)) against the exact L;\n   transport: OpenFOAM against that discrete-L reference)"
        );
    }
    let by_r = c.error_against_r(|x| Some(x.error()));
    let n = by_r.len();
    let picks: Vec<usize> = [0, n / 8, n / 4, n / 2, n - 1].into_iter().collect();
    let mut line = String::from("  against r (max over heights):");
    for i in picks {
        let _ = write!(line, " r {:.4} m: {:.2e};", by_r[i].0, by_r[i].1);
    }
    eprintln!("{line}");
    let worst = c
        .cells
        .iter()
        .max_by(|a, b| a.error().total_cmp(&b.error()))
        .expect("cells");
    eprintln!(
        "  worst cell {} at r {:.5} m, x3/b {:.4}: OF {:?} ref {:?}",
        worst.cell,
        worst.r,
        worst.zeta(c.half_gap()),
        fmt6(&worst.openfoam.0),
        fmt6(&worst.reference.0)
    );
}

fn fmt6(a: &[f64; 6]) -> String {
    a.iter()
        .map(|x| format!("{x:.4}"))
        .collect::<Vec<_>>()
        .join(" ")
}

fn write_csv(path: &Path, c: &DiskCheck) -> Result<()> {
    let mut s = String::from("cell,r,x3,x3_over_b");
    for p in ["of", "ref", "ref_discrete_L"] {
        for n in COMPONENT_NAMES {
            let _ = write!(s, ",{n}_{p}");
        }
    }
    s.push_str(",err,err_gradient,err_transport\n");
    let b = c.half_gap();
    for x in &c.cells {
        let _ = write!(s, "{},{:.9e},{:.9e},{:.6}", x.cell, x.r, x.x3, x.zeta(b));
        for a in [Some(x.openfoam), Some(x.reference), x.discrete] {
            for k in 0..6 {
                match a {
                    Some(a) => {
                        let _ = write!(s, ",{:.10}", a.0[k]);
                    }
                    None => s.push(','),
                }
            }
        }
        let opt = |v: Option<f64>| v.map(|v| format!("{v:.4e}")).unwrap_or_default();
        let _ = writeln!(
            s,
            ",{:.4e},{},{}",
            x.error(),
            opt(x.gradient_error()),
            opt(x.transport_error())
        );
    }
    foamfit::fsutil::write_atomic(path, s.as_bytes())?;
    Ok(())
}

/// Bay & Tucker's figures: A11, A22, A13 across the gap at a few radii, A11 and A22
/// along r at a few heights, and the error against r by layer.
fn plot_disk(path: &Path, c: &DiskCheck) -> Result<()> {
    let b = c.half_gap();
    let nr = c.record.cells_radial;
    let nz = c.record.cells_gap;
    let cell = |i: usize, k: usize| &c.cells[i + nr * k];
    // Radial columns nearest to these radii (m).
    let radii = [0.02, 0.04, 0.08, 0.12];
    let cols: Vec<usize> = radii
        .iter()
        .map(|&r| {
            (0..nr)
                .min_by(|&i, &j| {
                    (cell(i, 0).r - r)
                        .abs()
                        .total_cmp(&(cell(j, 0).r - r).abs())
                })
                .unwrap_or(0)
        })
        .collect();
    let mut panels = Vec::new();
    for (k_comp, name) in [(0usize, "A11 (radial)"), (3, "A22 (hoop)"), (2, "A13")] {
        let mut p = Panel::new(name, "x3/b", name);
        for (n, &i) in cols.iter().enumerate() {
            let z: Vec<f64> = (0..nz).map(|k| cell(i, k).zeta(b)).collect();
            let col = Color::model(n);
            p.series.push(
                Series::new(
                    format!("r = {:.0} mm ref", cell(i, 0).r * 1e3),
                    z.clone(),
                    (0..nz).map(|k| cell(i, k).reference.0[k_comp]).collect(),
                )
                .with_color(col),
            );
            p.series.push(
                Series::new(
                    if n == 0 { "OpenFOAM (cells)" } else { "" },
                    z,
                    (0..nz).map(|k| cell(i, k).openfoam.0[k_comp]).collect(),
                )
                .with_color(col)
                .with_style(LineStyle::Markers),
            );
        }
        p.legend = k_comp == 0;
        panels.push(p);
    }
    // Layers nearest to these heights.
    let heights = [0.0, 0.5, 0.9];
    let layers: Vec<usize> = heights
        .iter()
        .map(|&h| {
            (0..nz)
                .min_by(|&k, &l| {
                    (cell(0, k).zeta(b) - h)
                        .abs()
                        .total_cmp(&(cell(0, l).zeta(b) - h).abs())
                })
                .unwrap_or(0)
        })
        .collect();
    for (k_comp, name) in [(0usize, "A11 (radial)"), (3, "A22 (hoop)")] {
        let mut p = Panel::new(format!("{name} along r"), "r [mm]", name);
        for (n, &k) in layers.iter().enumerate() {
            let r: Vec<f64> = (0..nr).map(|i| cell(i, k).r * 1e3).collect();
            let col = Color::model(n);
            p.series.push(
                Series::new(
                    format!("x3/b = {:.2} ref", cell(0, k).zeta(b)),
                    r.clone(),
                    (0..nr).map(|i| cell(i, k).reference.0[k_comp]).collect(),
                )
                .with_color(col),
            );
            p.series.push(
                Series::new(
                    if n == 0 { "OpenFOAM" } else { "" },
                    r,
                    (0..nr).map(|i| cell(i, k).openfoam.0[k_comp]).collect(),
                )
                .with_color(col)
                .with_style(LineStyle::Dashed),
            );
        }
        p.legend = k_comp == 0;
        panels.push(p);
    }
    let mut p = Panel::new("max |dA| against r", "r [mm]", "max |A_OF - A_ref|");
    for (n, l) in Layer::ALL.iter().enumerate() {
        let e = error_by_r(c, *l);
        p.series.push(
            Series::new(
                l.name(),
                e.iter().map(|x| x.0 * 1e3).collect(),
                e.iter().map(|x| x.1).collect(),
            )
            .with_color(Color::model(n)),
        );
    }
    panels.push(p);
    plot_panels(
        path,
        &format!(
            "Centre-gated disk, {} C_I {}, {} x {} cells, Gauss {}: max |dA| = {:.1e}",
            c.spec.kind.name().to_ascii_uppercase(),
            c.spec.ci,
            nr,
            nz,
            c.record.div_scheme,
            c.max_error()
        ),
        &panels,
        2,
    )
    .with_context(|| format!("--plot {}", path.display()))?;
    Ok(())
}

fn error_by_r(c: &DiskCheck, layer: Layer) -> Vec<(f64, f64)> {
    let b = c.half_gap();
    c.error_against_r(|x| (Layer::of(x.zeta(b)) == layer).then(|| x.error()))
}
