//! One case writer per scene, and what they share.
//!
//! * [`cuboid`], [`disk`], [`slab`], [`plate`]: the case writers (the paper's cuboid,
//!   the centre-gated disk, the compare demo's slab, the injection-moulded plate);
//! * [`common`]: what every writer shares below the file skeleton: the parameters file
//!   ([`common::ParamsSource`]), the writers' error ([`common::CaseError`]), the plugin
//!   library's lookup ([`common::find_plugin_library`]) and the model the plugin takes;
//! * [`case_files`]: what every case writer writes alike (file set and banner,
//!   controlDict's run control, the annotated `fiberOrientation` object, fvSchemes' common
//!   entries, the linear solvers, scalarTransportFoam's dummy scalar, decomposeParDict);
//! * [`case_dir`]: the one policy for writing, replacing (`--force`) and cleaning a case
//!   directory (a manifest of what foamfit wrote; nothing of a user's is removed).

pub mod case_dir;
pub mod case_files;
pub mod common;
pub mod cuboid;
pub mod disk;
pub mod plate;
pub mod slab;
