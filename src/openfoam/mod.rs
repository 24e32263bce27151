//! OpenFOAM file I/O (field parser, dictionary writer) and case building.
//!
//! * [`field`]: reading fields (`vol*Field`, ASCII/binary, gzip, uniform/non-uniform,
//!   compact `N{v}`), cell centres, label lists, time directories, decomposed cases;
//! * [`dict`]: writing dictionaries that look hand-written and that OpenFOAM reads;
//! * [`parse`]: the generic nom-based parser under [`field`];
//! * [`value`]: the field value types ([`ValueKind`], [`FieldClass`], [`FieldValues`]) that
//!   [`parse`] and [`field`] share (neither depends on the other's types, no module cycle);
//! * [`plugin`]: the plugin's dictionaries as typed values, its model names and the
//!   implicit-viscosity rule, shared by the case writers ([`case`], [`plate`]) and the
//!   readers ([`crosscheck`], [`run`]);
//! * [`case`], [`disk`], [`plate`], [`slab`]: the case writers (cuboid, centre-gated disk,
//!   injection-moulded plate, the compare demo's slab);
//! * [`case_files`]: what every case writer writes alike (file set and banner, controlDict's
//!   run control, the annotated `fiberOrientation` object, fvSchemes' common entries, the
//!   linear solvers, scalarTransportFoam's dummy scalar, decomposeParDict);
//! * [`case_dir`]: the one policy for writing, replacing (`--force`) and cleaning a case
//!   directory (a manifest of what foamfit wrote; nothing of a user's is removed);
//! * [`error`]: [`FoamError`], which names the file, the line or byte offset and the
//!   entry.

pub mod case;
pub mod case_dir;
pub mod case_files;
pub mod crosscheck;
pub mod dict;
pub mod disk;
pub mod disk_check;
pub mod error;
pub mod field;
pub mod mesh;
pub mod parse;
pub mod plate;
pub mod plugin;
pub mod run;
pub mod run_record;
pub mod slab;
pub mod value;

pub use error::{FoamError, Loc};
pub use field::{
    mesh_n_cells, processor_dirs, read_case_field, read_cell_centres, read_decomposed_field,
    read_dict, read_field, read_label_list, read_scalar_field, read_symm_tensor_field,
    read_tensor_field, read_vector_field, result_times, time_dirs, time_dirs_nonzero,
    times_after_zero, Field, FieldClass, FieldValues, Geometry, Patch, ValueKind,
};
pub use parse::{Arch, Format, Header};
