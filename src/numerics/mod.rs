//! The orientation core: everything that computes, independent of OpenFOAM and of file
//! formats other than its own TOML and CSV.
//!
//! * [`tensor`]: symmetric second-order and fourth-order tensors, eigen-decomposition;
//! * [`kinematics`]: the velocity gradient convention `L_ij = du_i/dx_j`, `D`, `W`, shear rate;
//! * [`closure`]: closure approximations (IBOF5, linear, quadratic, hybrid, ORW3);
//! * [`model`]: orientation models (Jeffery, Folgar-Tucker, RSC, ARD-RSC, MRD, iARD-RPR, pARD-RPR);
//! * [`material`]: fiber geometry, equivalent aspect ratio, C_I correlations, viscosity;
//! * [`integrate`]: time integrators (Euler, RK4, Dormand-Prince 5(4)) with numerics reports;
//! * [`simulation`]: one orientation solve (model, closure, flow, integrator) as `solve` runs it;
//! * [`micro`]: microscale A_ij(t) data (the SPH realizations) and their mean;
//! * [`fit`]: fitting C_I, kappa and b1..b5 to micro data (global search, then local);
//! * [`thermoset`]: the thermoset's cure kinetics and Castro-Macosko viscosity;
//! * [`hele_shaw`]: the centre-gated disk's exact Hele-Shaw flow and streamline orientation;
//! * [`params`]: the `params.toml` format shared by `solve`, `fit` and the OpenFOAM cases;
//! * [`limits`]: the sane ranges of inputs and their messages;
//! * [`sph`]: the SPH bead-chain shear box (`foamfit micro`) that makes micro data.

pub mod closure;
pub mod fit;
pub mod hele_shaw;
pub mod integrate;
pub mod kinematics;
pub mod limits;
pub mod material;
pub mod micro;
pub mod model;
pub mod params;
pub mod simulation;
pub mod sph;
pub mod tensor;
pub mod thermoset;
