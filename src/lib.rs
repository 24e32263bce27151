//! foamfit: fiber orientation models (Folgar-Tucker, RSC, ARD-RSC and more) for short-fiber
//! composites, fitted to microscale data and coupled to OpenFOAM.
//!
//! The crate is in layers; a module uses only its own layer and the ones below it
//! (`tests/layers.rs` checks this):
//! 1. [`fsutil`]: atomic file writes (temporary file, then rename);
//! 2. [`numerics`]: the orientation core (tensors, closures, models, integrators, the fit,
//!    micro data, materials, thermoset kinetics, the Hele-Shaw disk); no file format but
//!    its own TOML and CSV;
//! 3. [`openfoam`]: the OpenFOAM edge: the file format ([`openfoam::format`], which knows
//!    nothing of fiber orientation), the plugin contract ([`openfoam::plugin`]), one writer
//!    per scene ([`openfoam::scene`]), running ([`openfoam::run`]) and checks
//!    ([`openfoam::check`]);
//! 4. [`results`]: comparison with CT data, VTK in and out, plots.
//!
//! The command line (`src/cli/`, a binary) sits on top of all four.

// Index loops mirror the index notation of the equations (A_ijkl D_kl); iterator chains
// would hide it.
#![allow(clippy::needless_range_loop)]

pub mod fsutil;
pub mod numerics;
pub mod openfoam;
pub mod results;
