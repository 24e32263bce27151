//! What every case writer ([`crate::openfoam::scene::cuboid`] cuboid, [`crate::openfoam::scene::disk`], [`crate::openfoam::scene::slab`],
//! [`crate::openfoam::scene::plate`]) writes alike, written once: the case's file set with its banner, the
//! copy of `params.toml`, the plugin library's `libs` entry, controlDict's run control,
//! the annotated `fiberOrientation` function object, fvSchemes' common entries, the linear
//! solver entries, and the scalarTransportFoam scaffolding (dummy scalar `T` and its
//! diffusivity) of the frozen-flow cases.
//!
//! Each writer keeps what is its own (mesh, fields, the scene's physics); what is here is
//! the skeleton OpenFOAM needs in the same shape for every case, so that a change to it
//! (a new controlDict entry, a scheme) reaches all of them.

use std::fs;
use std::path::{Path, PathBuf};

use crate::numerics::material::Equivalent;
use crate::numerics::model::ModelSpec;
use crate::numerics::params::Params;
use crate::openfoam::format::dict::{Dict, FoamFileWriter, Value};
use crate::openfoam::plugin::FiberOrientation;
use crate::openfoam::scene::common::{io_err, CaseError, ParamsSource, PARAMS_COPY};

/// The banner of a writer's files: the scene and the command that regenerates them.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Banner {
    /// e.g. "simple-shear cuboid (paper Sect. 3.3.1)".
    pub scene: &'static str,
    /// e.g. "prepare cuboid".
    pub command: &'static str,
}

impl Banner {
    /// A file of class `class` at `location/object`; the banner says what it holds.
    pub fn file(
        &self,
        class: &str,
        location: &str,
        object: &str,
        what: &str,
        body: Dict,
    ) -> FoamFileWriter {
        FoamFileWriter::new(class, object)
            .location(location)
            .banner(format!(
                "foamfit {}: {}\n{what}\nWritten by `foamfit {}`; regenerate rather than edit.",
                env!("CARGO_PKG_VERSION"),
                self.scene,
                self.command
            ))
            .body(body)
    }

    /// A `dictionary` at `location/object`.
    pub fn dictionary(
        &self,
        location: &str,
        object: &str,
        what: &str,
        body: Dict,
    ) -> FoamFileWriter {
        self.file("dictionary", location, object, what, body)
    }
}

/// The files of one case being written below `root`, in order.
pub(crate) struct CaseFiles<'a> {
    root: &'a Path,
    banner: Banner,
    written: Vec<PathBuf>,
}

impl<'a> CaseFiles<'a> {
    /// Creates `system/`, `constant/` and `0/` below `root`.
    pub fn create(root: &'a Path, banner: Banner) -> Result<Self, CaseError> {
        for sub in ["system", "constant", "0"] {
            let d = root.join(sub);
            fs::create_dir_all(&d).map_err(io_err(&d))?;
        }
        Ok(CaseFiles {
            root,
            banner,
            written: Vec::new(),
        })
    }

    /// Writes `w` at `rel` below the root (atomically, by the writer).
    pub fn put(&mut self, rel: &str, w: FoamFileWriter) -> Result<(), CaseError> {
        let p = self.root.join(rel);
        w.write(&p)?;
        self.written.push(p);
        Ok(())
    }

    /// Writes the copy of the parameters ([`PARAMS_COPY`]): the header naming the original
    /// and its checksum and the function object `function_object` that holds the values
    /// OpenFOAM uses, the end of its last line `header_end`, then `text`.
    pub fn params_copy(
        &mut self,
        source: &ParamsSource,
        function_object: &str,
        header_end: &str,
        text: &str,
    ) -> Result<(), CaseError> {
        let copy = self.root.join(PARAMS_COPY);
        let mut out = source.copy_header(self.banner.command, function_object);
        out.push_str(header_end);
        out.push_str(text);
        crate::fsutil::write_atomic(&copy, out.as_bytes()).map_err(io_err(&copy))?;
        self.written.push(copy);
        Ok(())
    }

    /// The files written so far, in order.
    pub fn into_written(self) -> Vec<PathBuf> {
        self.written
    }
}

/// The plugin library's path as `libs` wants it (a string: OpenFOAM's dictionaries are
/// text, so a path that is not UTF-8 cannot be written).
pub(crate) fn plugin_library(path: &Path) -> Result<String, CaseError> {
    path.to_str().map(str::to_string).ok_or_else(|| {
        CaseError::Settings(format!(
            "plugin library path {} is not UTF-8",
            path.display()
        ))
    })
}

/// How the model's effective aspect ratio follows from the fiber's, for the comment
/// beside `aspectRatio`; `from` names where the geometric one came from (empty: the
/// parameters file).
pub(crate) fn aspect_ratio_rule(params: &Params, from: &str) -> String {
    let r = params.fiber.aspect_ratio;
    match params.fiber.equivalent {
        Equivalent::Zhang => format!(
            "Zhang et al. 2011 (paper eq. 17),\n\
             r_e = 0.000035 r^3 - 0.00467 r^2 + 0.764 r + 0.404, of the geometric r = {r}{from}"
        ),
        Equivalent::None => {
            format!("the geometric aspect ratio r = {r}{from} as it is (equivalent = \"none\")")
        }
    }
}

/// What the comments of a frozen-flow case's `fiberOrientation` dictionary say.
pub(crate) struct FiberOrientationNotes<'a> {
    /// Where the model's parameters came from.
    pub source: &'a ParamsSource,
    /// Appended to the parameters' comment (e.g. a fiber overridden on the command line).
    pub model_note: &'a str,
    /// [`aspect_ratio_rule`].
    pub aspect_rule: String,
    /// Why `projection` is set as it is (None: a blank line only).
    pub projection: Option<&'a str>,
    /// Why the source is sub-stepped (only written when it is).
    pub substeps: &'a str,
}

/// `object`'s dictionary with the provenance of its parameters and the notes in place.
pub(crate) fn annotated_fiber_orientation(
    object: &FiberOrientation,
    notes: &FiberOrientationNotes<'_>,
) -> Dict {
    let projection = match notes.projection {
        Some(why) => Dict::new().blank().comment(why),
        None => Dict::new().blank(),
    };
    let fo = object
        .to_dict()
        .before("field", Dict::new().blank())
        .before(
            "model",
            Dict::new().blank().comment(format!(
                "Model parameters from {}\n(sha256 {}, copied to {PARAMS_COPY}).{}",
                notes.source.path.display(),
                notes.source.sha256(),
                notes.model_note
            )),
        )
        .before(
            "aspectRatio",
            Dict::new().comment(format!(
                "Effective aspect ratio (what the model uses): {}",
                notes.aspect_rule
            )),
        )
        .before("projection", projection);
    if object.substeps() {
        fo.before("maxStrainPerSubstep", Dict::new().comment(notes.substeps))
    } else {
        fo
    }
}

/// controlDict's `startFrom` .. `runTimeModifiable`: when the run starts and ends, its
/// step, and how its fields are written.
pub(crate) struct RunControl {
    /// `startFrom latestTime` (a stopped run continues) rather than `startTime`.
    pub continue_from_latest: bool,
    pub end_time: f64,
    /// Said before `endTime` (e.g. how many steps).
    pub end_note: Option<String>,
    pub delta_t: f64,
    /// Said before `deltaT` (how the step was chosen).
    pub delta_t_note: Option<String>,
    /// `writeControl`: `timeStep` or `adjustableRunTime`.
    pub write_control: &'static str,
    pub write_interval: Value,
    pub purge_write: usize,
    /// `writeFormat`: `ascii` or `binary`.
    pub write_format: &'static str,
    pub write_precision: usize,
    pub compress: bool,
    pub time_precision: usize,
}

impl RunControl {
    /// `dict` with the run control's entries appended.
    pub fn append_to(&self, mut dict: Dict) -> Dict {
        if self.continue_from_latest {
            dict = dict
                .comment("A stopped run continues from its latest written time.")
                .entry("startFrom", Value::word("latestTime"));
        } else {
            dict = dict.entry("startFrom", Value::word("startTime"));
        }
        dict = dict
            .entry("startTime", 0)
            .entry("stopAt", Value::word("endTime"));
        if let Some(note) = &self.end_note {
            dict = dict.comment(note.clone());
        }
        dict = dict.entry("endTime", self.end_time);
        if let Some(note) = &self.delta_t_note {
            dict = dict.comment(note.clone());
        }
        dict.entry("deltaT", self.delta_t)
            .blank()
            .entry("writeControl", Value::word(self.write_control))
            .entry("writeInterval", self.write_interval.clone())
            .entry("purgeWrite", self.purge_write)
            .entry("writeFormat", Value::word(self.write_format))
            .entry("writePrecision", self.write_precision)
            .entry(
                "writeCompression",
                Value::word(if self.compress { "on" } else { "off" }),
            )
            .entry("timeFormat", Value::word("general"))
            .entry("timePrecision", self.time_precision)
            .entry("runTimeModifiable", Value::word("false"))
    }
}

/// fvSchemes' body: Euler in time (`ddt_note` says why), Gauss linear gradients
/// (`grad_note`), the scene's `div` schemes, and the entries every case shares
/// (corrected Laplacians and surface-normal gradients, linear interpolation).
pub(crate) fn fv_schemes(ddt_note: Option<&str>, grad_note: Option<&str>, div: Dict) -> Dict {
    let noted = |note: Option<&str>| match note {
        Some(n) => Dict::new().comment(n),
        None => Dict::new(),
    };
    Dict::new()
        .sub(
            "ddtSchemes",
            noted(ddt_note).entry("default", Value::word("Euler")),
        )
        .blank()
        .sub(
            "gradSchemes",
            noted(grad_note).entry("default", Value::seq(["Gauss", "linear"])),
        )
        .blank()
        .sub("divSchemes", div)
        .blank()
        .sub(
            "laplacianSchemes",
            Dict::new().entry("default", Value::seq(["Gauss", "linear", "corrected"])),
        )
        .blank()
        .sub(
            "interpolationSchemes",
            Dict::new().entry("default", Value::word("linear")),
        )
        .blank()
        .sub(
            "snGradSchemes",
            Dict::new().entry("default", Value::word("corrected")),
        )
}

/// A linear solver's entries: `solver`, its smoother or preconditioner (OpenFOAM's key
/// follows from the solver: smooth solvers and GAMG take a `smoother`), `tolerance`,
/// `relTol`.
pub(crate) fn linear_solver(
    solver: &str,
    smoother_or_preconditioner: &str,
    tolerance: f64,
    rel_tol: f64,
) -> Dict {
    let key = if matches!(solver, "smoothSolver" | "GAMG") {
        "smoother"
    } else {
        "preconditioner"
    };
    Dict::new()
        .entry("solver", Value::word(solver))
        .entry(key, Value::word(smoother_or_preconditioner))
        .entry("tolerance", tolerance)
        .entry("relTol", rel_tol)
}

/// The frozen-flow cases' solver: scalarTransportFoam transports a dummy scalar `T`
/// (zero everywhere, so its solve is trivial) and never changes `U` or `phi`; the
/// orientation is the fiberOrientation function object.
pub(crate) mod scalar_transport {
    use crate::openfoam::format::dict::{Dict, FoamFileWriter, Value};
    use crate::openfoam::scene::case_files::{linear_solver, Banner};

    /// `constant/transportProperties`: the dummy scalar's diffusivity `DT` (m^2/s).
    pub fn transport_properties(banner: Banner, dt: f64) -> FoamFileWriter {
        banner.dictionary(
            "constant",
            "transportProperties",
            "Diffusivity of the dummy scalar T (scalarTransportFoam needs one).",
            Dict::new().entry(
                "DT",
                Value::Seq(vec![
                    Value::word("DT"),
                    Value::dimensions([0, 2, -1, 0, 0, 0, 0]),
                    Value::from(dt),
                ]),
            ),
        )
    }

    /// `0/T`: the dummy scalar, zero, with `boundary` as its boundaryField.
    pub fn dummy_scalar(banner: Banner, boundary: Dict) -> FoamFileWriter {
        let body = Dict::new()
            .comment("Dummy scalar of scalarTransportFoam: zero everywhere.")
            .entry("dimensions", Value::dimensions([0, 0, 0, 1, 0, 0, 0]))
            .blank()
            .entry("internalField", Value::uniform(&[0.0]))
            .blank()
            .sub("boundaryField", boundary);
        banner.file("volScalarField", "0", "T", "Dummy scalar.", body)
    }

    /// fvSolution's `solvers`: the dummy `T` and the orientation `A` (tight, so that a
    /// uniform `A` is updated exactly by the explicit source).
    pub fn solvers() -> Dict {
        Dict::new()
            .sub("T", linear_solver("PBiCGStab", "DILU", 1e-12, 0.0))
            .sub("A", linear_solver("PBiCGStab", "DILU", 1e-14, 0.0))
    }
}

/// `system/decomposeParDict` for `n` subdomains: `simple`, `n` slabs along x2 (Debian's
/// scotch, metis and kahip decomposition libraries are stubs that only print an error).
/// Every case gets this one; `foamfit run --np N` rewrites it for another `N`.
pub fn decompose_par_dict(n: usize) -> FoamFileWriter {
    let body = Dict::new()
        .comment(
            "`foamfit run --np N` rewrites this file when numberOfSubdomains differs from N.\n\
             Debian's scotch, metis and kahip libraries are stubs: simple slabs along x2.",
        )
        .entry("numberOfSubdomains", n)
        .entry("method", Value::word("simple"))
        .blank()
        .sub(
            "simpleCoeffs",
            Dict::new()
                .entry(
                    "n",
                    Value::list([1, n.min(i32::MAX as usize) as i32, 1].map(Value::from)),
                )
                .entry("delta", 0.001),
        );
    FoamFileWriter::new("dictionary", "decomposeParDict")
        .location("system")
        .banner(format!(
            "foamfit {}: decomposition for parallel runs\nWritten by `foamfit prepare` or `foamfit run --np N`.",
            env!("CARGO_PKG_VERSION")
        ))
        .body(body)
}

/// A frozen-flow or cuboid case's `fiberOrientation` object on `A`: `projection` as
/// given, RK4 sub-steps of at most `max_strain_per_substep` (0: the paper's one Euler step
/// per time step).
pub(crate) fn fiber_orientation_object(
    lib: &str,
    model: &ModelSpec,
    projection: bool,
    max_strain_per_substep: f64,
) -> FiberOrientation {
    let mut object = FiberOrientation::new(vec![lib.to_string()], "A", *model);
    object.projection = projection;
    if max_strain_per_substep > 0.0 {
        object.max_strain_per_substep = Some(max_strain_per_substep);
    }
    object
}

/// blockMeshDict's body for a mesh of one block: `about` (what the mesh is and its cell
/// order, which the fields written beside it rely on), the vertices, the block and the
/// boundary (name, dictionary pairs), in metres.
pub(crate) fn one_block_mesh(
    about: String,
    vertices: Vec<Value>,
    block: Value,
    boundary: Vec<Value>,
) -> Dict {
    Dict::new()
        .comment(about)
        .entry("scale", 1)
        .blank()
        .entry("vertices", Value::list(vertices))
        .blank()
        .entry("blocks", Value::list([block]))
        .blank()
        .entry("boundary", Value::List(boundary))
}
