//! What people look at: comparison with CT data, VTK files in and out, plots.
//!
//! * [`compare`]: through-thickness profiles at the CT positions, MSE against CT data; it
//!   reads an OpenFOAM case or, through [`vtk`], a VTK file;
//! * [`vtk`]: VTK files in (other solvers' results, foamToVTK output) and out (`export`);
//! * [`common`]: what both readers share (the time selection, the orientation tolerances
//!   of a cell read);
//! * [`plot`]: PNG/SVG plots with an embedded font.

pub mod common;
pub mod compare;
pub mod plot;
pub mod vtk;
