//! The slab case: a small channel with a fixed, asymmetric through-thickness flow, on
//! which `scalarTransportFoam` runs the plugin's `fiberOrientation` function object. It is
//! the demo's compare case (docs/compare.md: the paper's four parameter sets against CT
//! profiles, Sect. 4.3) and the case of the golden output under `tests/data/compare/slab`.
//!
//! [`write_slab`] writes:
//!
//! * `system/blockMeshDict`: one block `x1 0..length`, `x2 -width/2..width/2`,
//!   `x3 0..thickness` (the sprue-side surface at `x3 = 0`), default 6 x 3 x 11 cells over
//!   0.3 x 0.03 x 0.002 m; patches `inlet` (x1 = 0), `outlet`, `sides` (the two x2 faces),
//!   `bottom` (x3 = 0) and `top` (walls);
//! * `0/U`: `u1(s) = 6 Um s (1 - s) + Uw s`, `s = x3/thickness` (plane Poiseuille flow of
//!   mean `Um` plus a top wall moving at `Uw`; default `Um = 4 mm/s`, `Uw = 0.3 Um`) at the
//!   cell centres, fixedValue 0 on `bottom`, `Uw` on `top`, zeroGradient elsewhere. The
//!   shear rate varies over the thickness and is not symmetric, so `A` does too;
//! * `0/A`: `a0` (default `I/3`, isotropic) everywhere and fixedValue at the inlet;
//!   `0/T`: the dummy scalar of `scalarTransportFoam` (zero, zeroGradient);
//! * `system/controlDict`: `scalarTransportFoam` (which never changes `U`; `phi` is
//!   `fvc::flux(U)`), `n_steps` fixed steps of `dt` (default 50 of 0.02 s), written every
//!   `write_every` steps (25: at 0.5 and 1 s), and the `fiberOrientation` function object
//!   with the model of the parameters file ([`FiberOrientation`](crate::openfoam::plugin::FiberOrientation); the effective aspect
//!   ratio of eq. 17 when the file says `equivalent = "zhang"`), projection on;
//! * `system/fvSchemes`, `system/fvSolution` (upwind transport of `A`, PBiCGStab to
//!   1e-14), `system/decomposeParDict` (2 slabs along x2), `constant/transportProperties`
//!   (`DT` of the dummy scalar);
//! * `foamfitParams.toml`: the parameters file as used (a verbatim copy, or with the fiber
//!   replaced by [`FiberOverride`], see there).
//!
//! These are the settings of `tests/data/compare/make-slab.sh`, which made the golden
//! output before this writer existed (tests/slab.rs checks that both write the same case).

use std::path::{Path, PathBuf};

use crate::numerics::material::PHI_MAX_HEXAGONAL;
use crate::numerics::model::ModelSpec;
use crate::numerics::params::Params;
use crate::openfoam::format::dict::{Dict, FoamFileWriter, Value};
use crate::openfoam::scene::case_dir::write_case_dir;
use crate::openfoam::scene::case_files::{
    self, annotated_fiber_orientation, aspect_ratio_rule, decompose_par_dict,
    fiber_orientation_object, one_block_mesh, plugin_library, scalar_transport, Banner, CaseFiles,
    FiberOrientationNotes, RunControl,
};
use crate::openfoam::scene::common::{plugin_model, CaseError, ParamsSource};

/// The application the slab runs.
pub const SLAB_SOLVER: &str = "scalarTransportFoam";

/// The name of the function object in `controlDict`'s `functions`.
pub const SLAB_FUNCTION_OBJECT: &str = crate::openfoam::scene::common::FUNCTION_OBJECT;

/// The settings of a slab case.
#[derive(Debug, Clone, PartialEq)]
pub struct SlabSpec {
    /// Cells along x1, x2, x3.
    pub cells: [usize; 3],
    /// Length along x1 (flow), m.
    pub length: f64,
    /// Width along x2 (centred on x2 = 0), m.
    pub width: f64,
    /// Thickness along x3 (from x3 = 0), m.
    pub thickness: f64,
    /// Mean speed of the Poiseuille part `Um`, m/s.
    pub mean_speed: f64,
    /// Speed of the top wall `Uw` (the Couette part), m/s.
    pub wall_speed: f64,
    /// Time step, s.
    pub dt: f64,
    /// Number of time steps.
    pub n_steps: usize,
    /// Write every this many steps.
    pub write_every: usize,
    /// A initially and at the inlet.
    pub a0: [f64; 6],
    pub projection: bool,
    /// Absolute path of `libfoamfitFiber.so`.
    pub plugin_library: PathBuf,
}

impl SlabSpec {
    /// The slab of `tests/data/compare/make-slab.sh`: 6 x 3 x 11 cells over 0.3 x 0.03 x
    /// 0.002 m, `Um = 4 mm/s`, `Uw = 0.3 Um`, 50 steps of 0.02 s written every 25, from
    /// the isotropic state, projection on.
    pub fn standard(plugin_library: PathBuf) -> Self {
        let third = 1.0 / 3.0;
        SlabSpec {
            cells: [6, 3, 11],
            length: 0.3,
            width: 0.03,
            thickness: 0.002,
            mean_speed: 0.004,
            wall_speed: 0.3 * 0.004,
            dt: 0.02,
            n_steps: 50,
            write_every: 25,
            a0: [third, 0.0, 0.0, third, 0.0, third],
            projection: true,
            plugin_library,
        }
    }

    pub fn n_cells(&self) -> usize {
        self.cells.iter().product()
    }

    pub fn end_time(&self) -> f64 {
        self.dt * self.n_steps as f64
    }

    /// The velocity `u1` at height `x3`.
    pub fn u1(&self, x3: f64) -> f64 {
        let s = x3 / self.thickness;
        6.0 * self.mean_speed * s * (1.0 - s) + self.wall_speed * s
    }

    /// Height of the centre of layer `k`.
    pub fn centre_height(&self, k: usize) -> f64 {
        (k as f64 + 0.5) * self.thickness / self.cells[2] as f64
    }

    /// The cell-centre velocities in blockMesh's cell order (x1 fastest, then x2, x3).
    pub fn velocities(&self) -> Vec<[f64; 3]> {
        let [nx, ny, nz] = self.cells;
        let mut v = Vec::with_capacity(self.n_cells());
        for k in 0..nz {
            let u = self.u1(self.centre_height(k));
            v.extend(std::iter::repeat_n([u, 0.0, 0.0], nx * ny));
        }
        v
    }

    fn check(&self) -> Result<(), CaseError> {
        let bad = |m: String| Err(CaseError::Settings(m));
        if self.cells.iter().any(|&n| !(1..=10_000).contains(&n)) || self.n_cells() > 10_000_000 {
            return bad(format!(
                "cells must be 1..10000 per axis and at most 1e7 in all, got {:?}",
                self.cells
            ));
        }
        let pos = |x: f64| x.is_finite() && x > 0.0;
        if !(pos(self.length) && pos(self.width) && pos(self.thickness)) {
            return bad(format!(
                "length, width and thickness must be > 0, got {}, {}, {}",
                self.length, self.width, self.thickness
            ));
        }
        if !(self.mean_speed.is_finite() && self.wall_speed.is_finite()) {
            return bad("speeds must be finite".into());
        }
        if !pos(self.dt) || self.n_steps == 0 || self.write_every == 0 {
            return bad(format!(
                "dt must be > 0 and the step counts at least 1, got dt {}, {} steps, write every {}",
                self.dt, self.n_steps, self.write_every
            ));
        }
        crate::numerics::simulation::check_orientation_tensor(&crate::numerics::tensor::SymTensor(
            self.a0,
        ))
        .map_err(|m| CaseError::Settings(format!("initial orientation: {m}")))?;
        if !self.plugin_library.is_absolute() {
            return bad(format!(
                "plugin library path must be absolute, got {}",
                self.plugin_library.display()
            ));
        }
        Ok(())
    }
}

/// Fiber values that replace the parameters file's `[fiber]`: a model fitted on one fiber
/// (the SPH fibers, r = 4.43) applied to another (the plate's, r = 22.16), as the paper
/// does with Table 4. The model parameters stay; what depends on the fiber follows it:
/// the effective aspect ratio (eq. 17, when `equivalent = "zhang"`) and a C_I given as a
/// correlation (`ci = "bay"`, eqs. 13-14).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct FiberOverride {
    /// Geometric aspect ratio `l/d`.
    pub aspect_ratio: Option<f64>,
    pub volume_fraction: Option<f64>,
}

impl FiberOverride {
    pub fn is_empty(&self) -> bool {
        self.aspect_ratio.is_none() && self.volume_fraction.is_none()
    }

    /// `params` with the fiber replaced, checked as a parameters file is (the errors name
    /// `--aspect-ratio` and `--volume-fraction`).
    pub fn apply(&self, params: &Params) -> Result<Params, CaseError> {
        let mut p = params.clone();
        if let Some(r) = self.aspect_ratio {
            crate::numerics::limits::aspect_ratio("--aspect-ratio", r)
                .map_err(CaseError::Settings)?;
            p.fiber.aspect_ratio = r;
        }
        if let Some(phi) = self.volume_fraction {
            if !(phi > 0.0 && phi < PHI_MAX_HEXAGONAL) {
                return Err(CaseError::Settings(format!(
                    "--volume-fraction must be in (0, pi/sqrt(12)), got {phi}"
                )));
            }
            p.fiber.volume_fraction = Some(phi);
        }
        p.model_spec().map_err(|e| {
            CaseError::Params(format!(
                "{} (with the fiber of --aspect-ratio/--volume-fraction): {}",
                e.field, e.message
            ))
        })?;
        Ok(p)
    }
}

/// What was written.
#[derive(Debug, Clone, PartialEq)]
pub struct SlabSummary {
    pub dir: PathBuf,
    /// The model as the plugin takes it (effective aspect ratio).
    pub spec: ModelSpec,
    /// The parameters used (the file's, with the fiber override applied).
    pub params: Params,
    pub n_cells: usize,
    pub end_time: f64,
    pub params_sha256: String,
    pub replaced: bool,
}

/// Writes the slab case into `dir` under the case-directory policy
/// ([`crate::openfoam::scene::case_dir`]), with the model of `source` and its fiber replaced by `fiber`.
pub fn write_slab(
    dir: &Path,
    spec: &SlabSpec,
    source: &ParamsSource,
    fiber: &FiberOverride,
    force: bool,
) -> Result<SlabSummary, CaseError> {
    spec.check()?;
    if !spec.plugin_library.is_file() {
        return Err(CaseError::PluginMissing(spec.plugin_library.clone()));
    }
    let params = fiber.apply(&source.params)?;
    let model = plugin_model(&params)?;
    let replaced = write_case_dir(dir, force, |root| {
        write_files(root, spec, source, &params, fiber, &model)
    })?;
    Ok(SlabSummary {
        dir: dir.to_path_buf(),
        spec: model,
        params,
        n_cells: spec.n_cells(),
        end_time: spec.end_time(),
        params_sha256: source.sha256(),
        replaced,
    })
}

/// The banner of the slab's files.
const BANNER: Banner = Banner {
    scene: "slab with a fixed asymmetric channel flow (docs/compare.md)",
    command: "prepare slab",
};

fn write_files(
    root: &Path,
    spec: &SlabSpec,
    source: &ParamsSource,
    params: &Params,
    fiber: &FiberOverride,
    model: &ModelSpec,
) -> Result<(), CaseError> {
    let mut files = CaseFiles::create(root, BANNER)?;
    files.put("system/blockMeshDict", block_mesh_dict(spec))?;
    files.put(
        "system/controlDict",
        control_dict(spec, source, params, fiber, model)?,
    )?;
    files.put("system/fvSchemes", fv_schemes())?;
    files.put("system/fvSolution", fv_solution())?;
    files.put("system/decomposeParDict", decompose_par_dict(2))?;
    files.put(
        "constant/transportProperties",
        scalar_transport::transport_properties(BANNER, 1e-9),
    )?;
    files.put("0/U", velocity_field(spec))?;
    files.put("0/A", orientation_field(spec))?;
    files.put(
        "0/T",
        scalar_transport::dummy_scalar(
            BANNER,
            Dict::new().sub(".*", Dict::new().entry("type", Value::word("zeroGradient"))),
        ),
    )?;
    if fiber.is_empty() {
        return files.params_copy(source, SLAB_FUNCTION_OBJECT, ".\n", &source.text);
    }
    // The parameters as used: a copy of the original would name another fiber.
    let f = &source.params.fiber;
    let mut text = format!(
        "# [fiber] replaced by --aspect-ratio/--volume-fraction (the original's: aspect_ratio = {}, volume_fraction = {}); the rest as in the original, without its comments.\n",
        f.aspect_ratio,
        f.volume_fraction.map_or("unset".to_string(), |p| p.to_string())
    );
    text.push_str(
        &toml::to_string(params)
            .map_err(|e| CaseError::Params(format!("cannot write the parameters: {e}")))?,
    );
    files.params_copy(source, SLAB_FUNCTION_OBJECT, ".\n", &text)
}

fn block_mesh_dict(spec: &SlabSpec) -> FoamFileWriter {
    let (l, w, h) = (spec.length, 0.5 * spec.width, spec.thickness);
    let vertices: Vec<Value> = [
        [0.0, -w, 0.0],
        [l, -w, 0.0],
        [l, w, 0.0],
        [0.0, w, 0.0],
        [0.0, -w, h],
        [l, -w, h],
        [l, w, h],
        [0.0, w, h],
    ]
    .into_iter()
    .map(Value::from)
    .collect();
    let hex = Value::seq([
        Value::word("hex"),
        Value::list((0..8).map(|i: i64| Value::Int(i))),
        Value::list(spec.cells.map(Value::from)),
        Value::word("simpleGrading"),
        Value::list([1, 1, 1].map(Value::from)),
    ]);
    let mut boundary = Vec::new();
    let patches: [(&str, &str, &[[i64; 4]]); 5] = [
        ("inlet", "patch", &[[0, 4, 7, 3]]),
        ("outlet", "patch", &[[1, 2, 6, 5]]),
        ("sides", "patch", &[[0, 1, 5, 4], [3, 7, 6, 2]]),
        ("bottom", "wall", &[[0, 3, 2, 1]]),
        ("top", "wall", &[[4, 5, 6, 7]]),
    ];
    for (name, kind, faces) in patches {
        boundary.push(Value::word(name));
        boundary.push(
            Dict::new()
                .entry("type", Value::word(kind))
                .entry(
                    "faces",
                    Value::list(faces.iter().map(|f| Value::list(f.map(Value::Int)))),
                )
                .into(),
        );
    }
    let [nx, ny, nz] = spec.cells;
    let about = format!(
        "x1 0..{l} m (flow), x2 -{w}..{w} m, x3 0..{h} m (sprue-side surface at x3 = 0).\n\
             Cells {nx} x {ny} x {nz}, x1 fastest, then x2, then x3 (0/U relies on this order)."
    );
    let body = one_block_mesh(about, vertices, hex, boundary);
    BANNER.dictionary("system", "blockMeshDict", "Mesh: one hex block.", body)
}

fn control_dict(
    spec: &SlabSpec,
    source: &ParamsSource,
    params: &Params,
    fiber: &FiberOverride,
    model: &ModelSpec,
) -> Result<FoamFileWriter, CaseError> {
    let lib = plugin_library(&spec.plugin_library)?;
    let from = if fiber.aspect_ratio.is_some() {
        " (--aspect-ratio)"
    } else {
        ""
    };
    let object = fiber_orientation_object(&lib, model, spec.projection, 0.0);
    let overridden = if fiber.is_empty() {
        String::new()
    } else {
        format!(
            "\nFiber from --aspect-ratio/--volume-fraction: r = {}, phi = {}.",
            params.fiber.aspect_ratio,
            params
                .fiber
                .volume_fraction
                .map_or("unset".to_string(), |p| p.to_string())
        )
    };
    let fo = annotated_fiber_orientation(
        &object,
        &FiberOrientationNotes {
            source,
            model_note: &overridden,
            aspect_rule: aspect_ratio_rule(params, from),
            projection: None,
            substeps: "",
        },
    );
    let run = RunControl {
        continue_from_latest: false,
        end_time: spec.end_time(),
        end_note: Some(format!("{} steps of {} s", spec.n_steps, spec.dt)),
        delta_t: spec.dt,
        delta_t_note: None,
        write_control: "timeStep",
        write_interval: Value::from(spec.write_every),
        purge_write: 0,
        write_format: "ascii",
        write_precision: 12,
        compress: false,
        time_precision: 6,
    };
    let body = Dict::new()
        .comment(
            "scalarTransportFoam never changes U (phi = flux of U); its dummy scalar T is zero.\n\
             The orientation is the fiberOrientation function object.",
        )
        .entry("application", Value::word(SLAB_SOLVER))
        .blank()
        .entry("libs", Value::list([Value::string(lib)]))
        .blank();
    let body = run
        .append_to(body)
        .blank()
        .sub("functions", Dict::new().sub(SLAB_FUNCTION_OBJECT, fo));
    Ok(BANNER.dictionary(
        "system",
        "controlDict",
        &format!(
            "scalarTransportFoam with a frozen U; orientation ({}) by the fiberOrientation function object.",
            model.kind.name()
        ),
        body,
    ))
}

fn fv_schemes() -> FoamFileWriter {
    let div = Dict::new()
        .entry("default", Value::word("none"))
        .entry("div(phi,T)", Value::seq(["Gauss", "upwind"]))
        .entry("div(phi,A)", Value::seq(["Gauss", "upwind"]));
    let body = case_files::fv_schemes(
        None,
        Some("Also the velocity gradient the plugin uses (fvc::grad(U))"),
        div,
    );
    BANNER.dictionary("system", "fvSchemes", "Schemes.", body)
}

fn fv_solution() -> FoamFileWriter {
    let body = Dict::new()
        .sub("solvers", scalar_transport::solvers())
        .blank()
        .sub("SIMPLE", Dict::new().entry("nNonOrthogonalCorrectors", 0));
    BANNER.dictionary("system", "fvSolution", "Solvers.", body)
}

fn velocity_field(spec: &SlabSpec) -> FoamFileWriter {
    let fixed = |u: f64| {
        Dict::new()
            .entry("type", Value::word("fixedValue"))
            .entry("value", Value::uniform(&[u, 0.0, 0.0]))
    };
    let body = Dict::new()
        .comment(format!(
            "u1 = 6 Um s (1 - s) + Uw s, s = x3/{} m, Um = {} m/s, Uw = {} m/s, at the cell\n\
             centres; frozen (scalarTransportFoam does not solve it).",
            spec.thickness, spec.mean_speed, spec.wall_speed
        ))
        .entry("dimensions", Value::dimensions([0, 1, -1, 0, 0, 0, 0]))
        .blank()
        .entry(
            "internalField",
            Value::nonuniform_vector(&spec.velocities()),
        )
        .blank()
        .sub(
            "boundaryField",
            Dict::new()
                .sub("bottom", fixed(spec.u1(0.0)))
                .sub("top", fixed(spec.u1(spec.thickness)))
                .sub(".*", Dict::new().entry("type", Value::word("zeroGradient"))),
        );
    BANNER.file("volVectorField", "0", "U", "Velocity (prescribed).", body)
}

fn orientation_field(spec: &SlabSpec) -> FoamFileWriter {
    let body = Dict::new()
        .comment("Orientation tensor (xx xy xz yy yz zz): the inlet value everywhere at first.")
        .entry("dimensions", Value::dimensions([0; 7]))
        .blank()
        .entry("internalField", Value::uniform(&spec.a0))
        .blank()
        .sub(
            "boundaryField",
            Dict::new()
                .sub(
                    "inlet",
                    Dict::new()
                        .entry("type", Value::word("fixedValue"))
                        .entry("value", Value::uniform(&spec.a0)),
                )
                .sub(".*", Dict::new().entry("type", Value::word("zeroGradient"))),
        );
    BANNER.file("volSymmTensorField", "0", "A", "Fiber orientation.", body)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn velocity_is_the_channel_profile_in_block_mesh_order() {
        let spec = SlabSpec::standard(PathBuf::from("/x.so"));
        let v = spec.velocities();
        assert_eq!(v.len(), 198);
        // No slip at the bottom, the moving wall at the top, the Poiseuille part's mean
        // over the thickness is Um: mean of u1 = Um + Uw/2 (exact for the quadratic by
        // Simpson's rule).
        assert_eq!(spec.u1(0.0), 0.0);
        assert!((spec.u1(spec.thickness) - 1.2e-3).abs() < 1e-18);
        let h = spec.thickness;
        let simpson = (spec.u1(0.0) + 4.0 * spec.u1(0.5 * h) + spec.u1(h)) / 6.0;
        assert!((simpson - (spec.mean_speed + 0.5 * spec.wall_speed)).abs() < 1e-18);
        // 18 cells per layer with the layer's speed; layer 0 at s = 1/22.
        let s = 1.0 / 22.0;
        let u0 = 0.004 * (6.0 * s * (1.0 - s) + 0.3 * s);
        assert!(v[..18]
            .iter()
            .all(|c| (c[0] - u0).abs() < 1e-18 && c[1] == 0.0));
        assert!(v[18][0] > v[0][0]);
    }

    #[test]
    fn fiber_override_replaces_the_fiber_and_follows_it() {
        let text = "format = 1\n[fiber]\naspect_ratio = 4.431135\nequivalent = \"zhang\"\nvolume_fraction = 0.1\n[model]\nname = \"ft\"\nci = \"bay\"\n";
        let p = Params::parse(text, Path::new("t.toml")).unwrap();
        let o = FiberOverride {
            aspect_ratio: Some(22.16),
            volume_fraction: Some(0.1),
        };
        let q = o.apply(&p).unwrap();
        let spec = q.model_spec().unwrap();
        assert!((spec.aspect_ratio - 15.42183412736).abs() < 1e-10);
        // Bay's C_I (eq. 14) of the new fiber, 0.0038 as in the paper's Table 3, not the
        // file's fiber's 0.0134.
        assert!((spec.ci - 0.0184 * (-0.7148f64 * 0.1 * 22.16).exp()).abs() < 1e-15);
        assert!((spec.ci - 0.0038).abs() < 5e-5, "{}", spec.ci);
        assert!(FiberOverride::default().apply(&p).unwrap() == p);
        let e = FiberOverride {
            aspect_ratio: Some(0.5),
            volume_fraction: None,
        }
        .apply(&p)
        .unwrap_err()
        .to_string();
        assert!(e.contains("--aspect-ratio"), "{e}");
        let e = FiberOverride {
            aspect_ratio: None,
            volume_fraction: Some(1.5),
        }
        .apply(&p)
        .unwrap_err()
        .to_string();
        assert!(e.contains("--volume-fraction"), "{e}");
    }
}
