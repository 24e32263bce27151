//! Checks of finished runs.
//!
//! * [`crosscheck`]: the Rust ODE along the cuboid's flow against the plugin's A;
//! * [`disk`]: the centre-gated disk's steady orientation against the ODE on every
//!   streamline;
//! * [`plate`]: the plate's physical sanity report (fill, mass, temperature, A).

pub mod crosscheck;
pub mod disk;
pub mod plate;
