//! `foamfit export`: a foamfit OpenFOAM case's orientation as a VTK file for ParaView and
//! mapping tools.

use anyhow::{bail, Context, Result};
use clap::Args;
use foamfit::openfoam::format::mesh::read_poly_mesh;
use foamfit::results::compare::{read_orientation, resolve_time, TimeSel};
use foamfit::results::vtk::{
    cell_type_name, cells_from_poly_mesh, write_vtk, OutField, TensorForm,
};
use std::path::PathBuf;

#[derive(Args, Debug)]
#[command(after_long_help = EXPORT_HELP)]
pub struct ExportArgs {
    /// OpenFOAM case directory (serial, with constant/polyMesh in ASCII).
    pub case: PathBuf,
    /// Output file: .vtu (XML) or .vtk (legacy binary).
    #[arg(long)]
    pub vtk: PathBuf,
    /// Time directory to read: latest or a time value.
    #[arg(long, default_value = "latest")]
    pub time: String,
    /// Orientation field(s) to write (volSymmTensorField); repeat. [default: A]
    #[arg(long = "field")]
    pub fields: Vec<String>,
    /// Components of A in the file: 9 (full tensor, row-major) or 6 (VTK's symmetric
    /// order xx yy zz xy yz xz).
    #[arg(long, default_value_t = 9)]
    pub components: usize,
    /// Overwrite an existing output file.
    #[arg(long)]
    pub force: bool,
}

const EXPORT_HELP: &str = "\
Writes the case's cells (hexahedra, prisms as VTK wedges, pyramids, tetrahedra; the
mesh's points in double precision) with, per field F, the cell data F (the tensor),
F_eigenvalues (descending) and F_principal (the unit eigenvector of the largest
eigenvalue; its sign is arbitrary). In ParaView: Tensor Glyph on F, or Glyph oriented by
F_principal and scaled by F_eigenvalues.

Example:
  foamfit export runs/plate --vtk plate.vtu --field A --field A_ftFitted";

pub fn run(args: ExportArgs) -> Result<()> {
    let time = args
        .time
        .parse::<TimeSel>()
        .map_err(|e| anyhow::anyhow!("--time: {e}"))?;
    let form = match args.components {
        9 => TensorForm::Full,
        6 => TensorForm::Sym6,
        n => bail!("--components {n}: expected 9 or 6"),
    };
    if args.vtk.exists() && !args.force {
        bail!(
            "{} exists; give --force to overwrite it",
            args.vtk.display()
        );
    }
    let fields = if args.fields.is_empty() {
        vec!["A".to_string()]
    } else {
        args.fields.clone()
    };
    let case = &args.case;
    let t = resolve_time(case, time, &fields[0])?;
    let mesh = read_poly_mesh(case).with_context(|| format!("case {}", case.display()))?;
    let cells = cells_from_poly_mesh(&mesh.faces, &mesh.owner, &mesh.neighbour, mesh.n_cells)
        .map_err(|m| anyhow::anyhow!("case {}: {m}", case.display()))?;
    let mut out = Vec::new();
    for f in &fields {
        let a = read_orientation(case, &t, f, mesh.n_cells)
            .with_context(|| format!("case {} field {f} at time {t}", case.display()))?;
        out.push(OutField { name: f.clone(), a });
    }
    let title = format!("foamfit export of {} at time {t}", case.display());
    write_vtk(
        &args.vtk,
        &mesh.points,
        &cells,
        &out,
        form,
        &title,
        args.force,
    )?;
    let mut counts: Vec<(u8, usize)> = Vec::new();
    for c in &cells {
        match counts.iter_mut().find(|(k, _)| *k == c.kind) {
            Some(e) => e.1 += 1,
            None => counts.push((c.kind, 1)),
        }
    }
    let kinds: Vec<String> = counts
        .iter()
        .map(|(k, n)| format!("{n} x {}", cell_type_name(*k)))
        .collect();
    eprintln!(
        "foamfit export: {} at time {t}: {} cells ({}), fields {} ({} components, with _eigenvalues and _principal)",
        case.display(),
        cells.len(),
        kinds.join(", "),
        fields.join(", "),
        args.components
    );
    eprintln!("  wrote {}", args.vtk.display());
    Ok(())
}
