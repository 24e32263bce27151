//! `foamfit micro`: the SPH bead-chain shear box of Meyer et al. (2020) and the paper's
//! Sect. 2.1 / 3.2, a direct simulation of a sheared fiber suspension that makes the
//! orientation time series `foamfit fit` takes.
//!
//! * [`setup`]: the parameters (`micro.toml`), the presets and the derived quantities;
//! * [`domain`]: the Lees-Edwards cube, the cubic-spline kernel, the neighbour list;
//! * [`state`]: the particles and their initial placement;
//! * [`forces`]: one evaluation of the fluid's and the fibers' accelerations;
//! * [`simulation`]: the time step and what it reports;
//! * [`orientation`]: `A = <p p>` over the fibers (and PySPH's example estimator);
//! * [`run`]: one realization from start (or checkpoint) to its `A.csv`.

pub mod domain;
pub mod forces;
pub mod orientation;
pub mod run;
pub mod setup;
pub mod simulation;
pub mod state;

pub use setup::{Derived, InitialOrientation, MicroFile, MicroSetup, Preset};
pub use simulation::Simulation;
