//! What every scene's case writer shares, below the writers and [`case_files`]: the
//! parameters file a case is built from ([`ParamsSource`]) and the name of its copy in the
//! case, the writers' error ([`CaseError`]), the plugin library's lookup
//! ([`find_plugin_library`], [`PLUGIN_DIR_ENV`], [`PLUGIN_LIBRARY`]), the model as the
//! plugin takes it (`plugin_model`) and the name of the function object.
//!
//! [`case_files`]: crate::openfoam::scene::case_files

use std::fs;
use std::path::{Path, PathBuf};

use sha2::{Digest, Sha256};

use crate::numerics::closure::ClosureKind;
use crate::numerics::model::ModelSpec;
use crate::numerics::params::Params;
use crate::openfoam::format::error::FoamError;
use crate::openfoam::scene::case_dir::CaseDirError;

/// File name of the plugin library (built by `scripts/build-plugin.sh`).
pub const PLUGIN_LIBRARY: &str = "libfoamfitFiber.so";

/// Environment variable naming the plugin folder (with `lib/libfoamfitFiber.so`).
pub const PLUGIN_DIR_ENV: &str = "FOAMFIT_PLUGIN_DIR";

/// Where the copy of the parameters file goes, relative to the case.
pub const PARAMS_COPY: &str = "foamfitParams.toml";

/// Name of the function object entry in `controlDict`.
pub const FUNCTION_OBJECT: &str = "fiberOrientation";

/// The parameters file a case is built from: its path and its exact text.
#[derive(Debug, Clone)]
pub struct ParamsSource {
    pub path: PathBuf,
    pub text: String,
    pub params: Params,
}

impl ParamsSource {
    /// The header of the case's copy of the parameters file ([`PARAMS_COPY`]): which
    /// foamfit command copied it from where, the original's sha256, and which function
    /// object of the controlDict holds the values OpenFOAM uses. One per case writer.
    pub(crate) fn copy_header(&self, command: &str, function_object: &str) -> String {
        format!(
            "# Copied by foamfit {} {command} from {}\n# sha256 of the original: {}\n# The case's system/controlDict (functions/{function_object}) holds the values OpenFOAM uses",
            env!("CARGO_PKG_VERSION"),
            self.path.display(),
            self.sha256()
        )
    }

    /// Reads and checks a `params.toml`.
    pub fn load(path: &Path) -> Result<Self, CaseError> {
        let text = fs::read_to_string(path).map_err(|source| CaseError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let params = Params::parse(&text, path).map_err(|e| CaseError::Params(e.to_string()))?;
        Ok(ParamsSource {
            path: path.to_path_buf(),
            text,
            params,
        })
    }

    /// SHA-256 of the text, lower-case hex.
    pub fn sha256(&self) -> String {
        hex(&Sha256::digest(self.text.as_bytes()))
    }
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

#[derive(Debug, thiserror::Error)]
pub enum CaseError {
    /// The case directory's policy refused (exists without --force, not foamfit's, a
    /// user's files in it) or failed ([`crate::openfoam::scene::case_dir`]).
    #[error(transparent)]
    Dir(#[from] CaseDirError),
    #[error("the plugin library {} does not exist: build it with scripts/build-plugin.sh (or point {PLUGIN_DIR_ENV} at the folder holding lib/{PLUGIN_LIBRARY})", .0.display())]
    PluginMissing(PathBuf),
    #[error("parameters: {0}")]
    Params(String),
    #[error("case settings: {0}")]
    Settings(String),
    #[error("{}: {source}", .path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error(transparent)]
    Foam(#[from] FoamError),
}

/// The plugin library: `$FOAMFIT_PLUGIN_DIR/lib/libfoamfitFiber.so` (or directly in
/// `$FOAMFIT_PLUGIN_DIR`), else `<repository>/build/of-plugin/lib/libfoamfitFiber.so`
/// (the repository this foamfit was built from). Absolute; an error if it is missing.
pub fn find_plugin_library() -> Result<PathBuf, CaseError> {
    let candidates: Vec<PathBuf> = match std::env::var_os(PLUGIN_DIR_ENV) {
        Some(dir) if !dir.is_empty() => {
            let dir = PathBuf::from(dir);
            vec![
                dir.join("lib").join(PLUGIN_LIBRARY),
                dir.join(PLUGIN_LIBRARY),
            ]
        }
        _ => vec![Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("build/of-plugin/lib")
            .join(PLUGIN_LIBRARY)],
    };
    for c in &candidates {
        if c.is_file() {
            return fs::canonicalize(c).map_err(io_err(c));
        }
    }
    Err(CaseError::PluginMissing(candidates[0].clone()))
}

/// The model as the plugin takes it, checked for what the plugin supports.
pub(crate) fn plugin_model(params: &Params) -> Result<ModelSpec, CaseError> {
    let spec = params
        .model_spec()
        .map_err(|e| CaseError::Params(e.to_string()))?;
    if params.closure.name != ClosureKind::Ibof5 {
        return Err(CaseError::Params(format!(
            "closure '{}': the OpenFOAM plugin implements only ibof5",
            params.closure.name.name()
        )));
    }
    Ok(spec)
}

/// An I/O error on `path` as a [`CaseError`].
pub(crate) fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> CaseError + '_ {
    move |source| CaseError::Io {
        path: path.to_path_buf(),
        source,
    }
}
