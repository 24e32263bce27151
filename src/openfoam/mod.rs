//! The OpenFOAM edge, in four layers (lower ones never use higher ones):
//!
//! * [`format`](mod@format): OpenFOAM's file format: dictionaries written, fields, meshes and
//!   dictionaries read; it knows nothing of fiber orientation;
//! * [`plugin`]: the contract with the C++ plugin: its dictionaries as typed values, its
//!   model names and the implicit-viscosity rule;
//! * [`scene`]: one case writer per scene (cuboid, centre-gated disk, compare slab,
//!   injection-moulded plate) and what they share;
//! * [`run`]: running a case's tools with a run record and Ctrl-C handling;
//! * [`check`]: checks of finished runs (the Rust ODE against the plugin on the cuboid and
//!   the disk, the plate's physical sanity report).

pub mod check;
pub mod format;
pub mod plugin;
pub mod run;
pub mod scene;

pub use format::error::{FoamError, Loc};
pub use format::field::{
    mesh_n_cells, processor_dirs, read_case_field, read_cell_centres, read_decomposed_field,
    read_dict, read_field, read_label_list, read_scalar_field, read_symm_tensor_field,
    read_tensor_field, read_vector_field, result_times, time_dirs, time_dirs_nonzero,
    times_after_zero, Field, FieldClass, FieldValues, Geometry, Patch, ValueKind,
};
pub use format::parse::{Arch, Format, Header};
