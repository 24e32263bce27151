//! OpenFOAM's file format, independent of what the files hold.
//!
//! * [`field`]: reading fields (`vol*Field`, ASCII/binary, gzip, uniform/non-uniform,
//!   compact `N{v}`), cell centres, label lists, time directories, decomposed cases;
//! * [`dict`]: writing dictionaries that look hand-written and that OpenFOAM reads;
//! * [`parse`]: the generic parser under [`field`];
//! * [`value`]: the field value types ([`value::ValueKind`], [`value::FieldClass`],
//!   [`value::FieldValues`]) that [`parse`] and [`field`] share;
//! * [`mesh`]: the polyMesh reader;
//! * [`error`]: [`error::FoamError`], which names the file, the line or byte offset and
//!   the entry.

pub mod dict;
pub mod error;
pub mod field;
pub mod mesh;
pub mod parse;
pub mod value;
