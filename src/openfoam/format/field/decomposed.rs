//! Decomposed cases: a field reconstructed from the `processor*` directories through
//! their cell and face addressing, like `reconstructPar`, and a case's field read
//! whether the case is serial or decomposed ([`read_case_field`]).

use std::path::{Path, PathBuf};

use crate::openfoam::format::error::FoamError;
use crate::openfoam::format::field::files::{gz_path, read_dict, read_field, read_field_of_mesh};
use crate::openfoam::format::field::layout::processor_dirs;
use crate::openfoam::format::field::{read_label_list, Field, FieldValues, Patch};
use crate::openfoam::format::parse::TokenKind;

/// A mesh file of a processor directory: `time/polyMesh/file` if present (moving
/// meshes), else `constant/polyMesh/file`.
fn proc_mesh_file(proc: &Path, time: &str, file: &str) -> PathBuf {
    let t = proc.join(time).join("polyMesh").join(file);
    if t.exists() || gz_path(&t).exists() {
        t
    } else {
        proc.join("constant").join("polyMesh").join(file)
    }
}

/// Reads field `name` at time directory `time` (e.g. `"0.5"`) of `case`: from
/// `case/time/name` if it exists, else reconstructed from `processor*/time/name`.
pub fn read_case_field(case: &Path, time: &str, name: &str) -> Result<Field, FoamError> {
    let serial = case.join(time).join(name);
    if serial.exists() || gz_path(&serial).exists() {
        return read_field_of_mesh(&serial, case);
    }
    if processor_dirs(case)?.is_empty() {
        return read_field(&serial); // the not-found error of the serial file
    }
    read_decomposed_field(case, time, name)
}

/// Reconstructs field `name` at `time` of a decomposed case from its `processor*`
/// directories, like `reconstructPar`: the internal field through each processor's
/// `cellProcAddressing`; patch values (non-processor patches) through
/// `faceProcAddressing` and the processor `boundary` files when those exist (else the
/// patch values are `None`). Processor patches are dropped.
pub fn read_decomposed_field(case: &Path, time: &str, name: &str) -> Result<Field, FoamError> {
    let procs = processor_dirs(case)?;
    let bad = |msg: String| FoamError::Decomposition {
        path: case.to_path_buf(),
        msg,
    };
    if procs.is_empty() {
        return Err(bad("no processor* directories".into()));
    }
    let mut parts = Vec::with_capacity(procs.len());
    for proc in &procs {
        let field = read_field_of_mesh(&proc.join(time).join(name), proc)?;
        let cells = read_label_list(&proc_mesh_file(proc, time, "cellProcAddressing"))?;
        parts.push((proc, field, cells));
    }
    let first = &parts[0].1;
    let ncomp = first.class.kind.n_components();
    let total: usize = parts.iter().map(|p| p.2.len()).sum();

    // Internal field.
    let all_same_uniform = parts.iter().all(
        |p| matches!(&p.1.internal, FieldValues::Uniform(v) if Some(v) == first.internal_uniform()),
    );
    let internal = if all_same_uniform {
        first.internal.clone()
    } else {
        let mut data = vec![0.0; total * ncomp];
        let mut seen = vec![false; total];
        for (proc, field, cells) in &parts {
            if field.class != first.class {
                return Err(bad(format!(
                    "{}: class {} differs from {}",
                    proc.display(),
                    field.class,
                    first.class
                )));
            }
            let values = field.expand(cells.len())?;
            for (local, &global) in cells.iter().enumerate() {
                let g = usize::try_from(global)
                    .ok()
                    .filter(|&g| g < total && !seen[g])
                    .ok_or_else(|| {
                        bad(format!(
                            "{}: cellProcAddressing entry {local} = {global} is out of range or repeated",
                            proc.display()
                        ))
                    })?;
                seen[g] = true;
                data[g * ncomp..(g + 1) * ncomp]
                    .copy_from_slice(&values[local * ncomp..(local + 1) * ncomp]);
            }
        }
        FieldValues::NonUniform {
            n_components: ncomp,
            data,
        }
    };

    // Boundary: the non-processor patches, in processor 0's order.
    let face_maps: Vec<Option<ProcFaces>> = parts
        .iter()
        .map(|(proc, _, _)| proc_faces(proc, time).ok())
        .collect();
    let mut boundary = Vec::new();
    for patch in &first.boundary {
        if patch.patch_type.starts_with("processor") {
            continue;
        }
        let mut value = None;
        if patch.value.is_some() {
            value = reconstruct_patch(&patch.name, &parts, &face_maps, ncomp);
        }
        boundary.push(Patch {
            name: patch.name.clone(),
            patch_type: patch.patch_type.clone(),
            value,
        });
    }
    Ok(Field {
        class: first.class,
        name: first.name.clone(),
        dimensions: first.dimensions.clone(),
        internal,
        boundary,
        format: first.format,
        source: case.join(time).join(name),
        internal_loc: first.internal_loc,
        class_loc: first.class_loc,
    })
}

impl Field {
    fn internal_uniform(&self) -> Option<&Vec<f64>> {
        match &self.internal {
            FieldValues::Uniform(v) => Some(v),
            _ => None,
        }
    }
}

/// A processor's patches (name, start face, face count) and its faceProcAddressing.
struct ProcFaces {
    patches: Vec<(String, usize, usize)>,
    face_addr: Vec<i64>,
}

fn proc_faces(proc: &Path, time: &str) -> Result<ProcFaces, FoamError> {
    let face_addr = read_label_list(&proc_mesh_file(proc, time, "faceProcAddressing"))?;
    let parsed = read_dict(&proc_mesh_file(proc, time, "boundary"))?;
    let mut patches = Vec::new();
    if let Some(tokens) = parsed.body.get_tokens("") {
        let mut name: Option<&str> = None;
        for t in tokens {
            match &t.kind {
                TokenKind::Word(w) | TokenKind::Str(w) => name = Some(w),
                TokenKind::Dict(d) => {
                    if let (Some(n), Some(start), Some(count)) =
                        (name.take(), d.get_f64("startFace"), d.get_f64("nFaces"))
                    {
                        patches.push((n.to_string(), start as usize, count as usize));
                    }
                }
                _ => {}
            }
        }
    }
    Ok(ProcFaces { patches, face_addr })
}

type Part<'a> = (&'a PathBuf, Field, Vec<i64>);

fn reconstruct_patch(
    name: &str,
    parts: &[Part<'_>],
    face_maps: &[Option<ProcFaces>],
    ncomp: usize,
) -> Option<FieldValues> {
    let mut rows: Vec<(i64, &[f64])> = Vec::new();
    let mut uniform: Option<&[f64]> = None;
    let mut all_uniform = true;
    for ((_, field, _), faces) in parts.iter().zip(face_maps) {
        let faces = faces.as_ref()?;
        let &(_, start, count) = faces.patches.iter().find(|p| p.0 == name)?;
        let value = field.patch(name)?.value.as_ref()?;
        if count == 0 {
            continue;
        }
        match value {
            FieldValues::Uniform(v) => {
                if uniform.is_some_and(|u| u != v.as_slice()) {
                    all_uniform = false;
                }
                uniform = Some(v);
            }
            FieldValues::NonUniform { .. } => all_uniform = false,
        }
        for k in 0..count {
            let global = faces.face_addr.get(start + k)?.abs() - 1;
            rows.push((global, value.cell(k)?));
        }
    }
    if all_uniform {
        if let Some(u) = uniform {
            return Some(FieldValues::Uniform(u.to_vec()));
        }
    }
    rows.sort_by_key(|r| r.0);
    let mut data = Vec::with_capacity(rows.len() * ncomp);
    for (_, r) in rows {
        data.extend_from_slice(r);
    }
    Some(FieldValues::NonUniform {
        n_components: ncomp,
        data,
    })
}
