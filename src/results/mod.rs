//! What people look at: comparison with CT data, VTK files in and out, plots.
//!
//! * [`compare`]: through-thickness profiles at the CT positions, MSE against CT data;
//! * [`vtk`]: VTK files in (other solvers' results, foamToVTK output) and out (`export`);
//! * [`plot`]: PNG/SVG plots with an embedded font.

pub mod compare;
pub mod plot;
pub mod vtk;
