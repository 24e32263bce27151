//! The shear box's parameters (`micro.toml`), its presets and the quantities derived from
//! them (density, sound speed, background pressure, stiffnesses, time-step limits).
//!
//! Units are SI throughout (m, s, kg, Pa). The presets:
//! * `meyer2020`: the set-up of the bundled SPH data (PySPH's `examples/fiber/rve.py`
//!   with `--rot 10`): dx = 0.1 mm, 5-particle fibers (r = 4.43), box of 15 dx, mu = 1 Pa s,
//!   dimensionless stiffness S = 100, Re = 0.5, G = 1/s, 10 half Jeffery periods;
//! * `paper`: the paper's Table 2: dx = 15.07 um, 25-particle fibers (r = 22.16), box of
//!   30 dx (1.2 fiber lengths), E = 8462.84 kPa, eta = 1000 Pa s, rho = 10 kg/mm^3,
//!   G = 1/s, 10 vol-%, 300 s.

use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use std::path::Path;

/// Format version of `micro.toml`.
pub const FORMAT: u32 = 1;

/// How the fibers start.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum InitialOrientation {
    /// Along x1 (the gradient direction), on lattice lines, as in both papers.
    AlignedX1,
    /// Uniformly random directions (isotropic start).
    Random,
}

/// The fiber's stiffness: a Young's modulus, or PySPH's dimensionless stiffness
/// `S = pi E / (4 mu G r)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Stiffness {
    YoungsModulus(f64),
    Dimensionless(f64),
}

/// The fluid's density: given, or from a Reynolds number `Re = rho (G C / 2) C / mu`
/// (PySPH's example).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Density {
    Value(f64),
    Reynolds(f64),
}

/// Every parameter of one shear-box study (all realizations).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MicroSetup {
    /// Particle spacing dx (m); the fiber diameter is `2 dx / sqrt(pi)` (paper eq. 19).
    pub dx: f64,
    /// Particles per fiber (fiber length `particles * dx`).
    pub fiber_particles: usize,
    /// Fiber volume fraction; the fiber count is `round(phi C^3 / (l dx^2))`.
    pub volume_fraction: f64,
    /// Box edge in particle spacings.
    pub box_edge: usize,
    /// Matrix viscosity (Pa s).
    pub viscosity: f64,
    pub density: Density,
    pub stiffness: Stiffness,
    /// Shear rate G (1/s): `u2 = G x1`, foamfit's `L21 = G`.
    pub shear_rate: f64,
    /// Simulated time (s).
    pub end_time: f64,
    /// Time between output rows (s).
    pub output_interval: f64,
    pub initial: InitialOrientation,
    /// Aligned start only: keep the fibers out of contact at the start (no two fibers on
    /// face-neighbouring lattice lines, a free site between fibers on one line). PySPH's
    /// example (and `meyer2020`) places them on any free line, overlapping by 0.113 d
    /// where lines are neighbours; with the paper's stiff fibers that initial contact
    /// pressure exceeds the fluid's and the box blows up within ten steps.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub separated: bool,
    /// Coulomb friction coefficient of the fiber contacts (0: frictionless, as the data).
    pub contact_friction: f64,
    /// Realizations (independent fiber placements).
    pub realizations: usize,
    /// Seed of realization 1; realization k uses `seed + k - 1`.
    pub seed: u64,
    /// Output rows between checkpoints.
    pub checkpoint_every: usize,
}

/// A named set-up.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Preset {
    Meyer2020,
    Paper,
}

impl Preset {
    pub const ALL: [Preset; 2] = [Preset::Meyer2020, Preset::Paper];

    pub fn name(self) -> &'static str {
        match self {
            Preset::Meyer2020 => "meyer2020",
            Preset::Paper => "paper",
        }
    }

    pub fn from_name(s: &str) -> Option<Preset> {
        Preset::ALL.into_iter().find(|p| p.name() == s)
    }

    pub fn setup(self) -> MicroSetup {
        match self {
            Preset::Meyer2020 => {
                // rve.py: lf = 5, C = 15, S = 100, Re = 0.5, rot = 10 half periods with the
                // geometric aspect ratio; 100 output intervals per half period.
                let r = 5.0 * PI.sqrt() / 2.0;
                let end_time = 10.0 * PI * (r + 1.0 / r);
                MicroSetup {
                    dx: 1e-4,
                    fiber_particles: 5,
                    volume_fraction: 0.1,
                    box_edge: 15,
                    viscosity: 1.0,
                    density: Density::Reynolds(0.5),
                    stiffness: Stiffness::Dimensionless(100.0),
                    shear_rate: 1.0,
                    end_time,
                    output_interval: end_time / 1000.0,
                    initial: InitialOrientation::AlignedX1,
                    separated: false,
                    contact_friction: 0.0,
                    realizations: 5,
                    seed: 1,
                    checkpoint_every: 50,
                }
            }
            Preset::Paper => MicroSetup {
                dx: 15.07e-6,
                fiber_particles: 25,
                volume_fraction: 0.1,
                box_edge: 30,
                viscosity: 1000.0,
                density: Density::Value(10.0 * 1e9), // 10 kg/mm^3, scaled up (Table 2)
                stiffness: Stiffness::YoungsModulus(8462.84e3),
                shear_rate: 1.0,
                end_time: 300.0,
                output_interval: 0.5,
                initial: InitialOrientation::AlignedX1,
                separated: true,
                contact_friction: 0.0,
                realizations: 5,
                seed: 1,
                checkpoint_every: 20,
            },
        }
    }
}

/// A set-up that cannot run, naming the parameter.
#[derive(Debug, thiserror::Error)]
pub enum SetupError {
    #[error("{file}: {message}")]
    File { file: String, message: String },
    #[error("{field} = {value}: {message}")]
    Value {
        field: &'static str,
        value: String,
        message: String,
    },
}

fn bad(field: &'static str, value: impl std::fmt::Display, message: &str) -> SetupError {
    SetupError::Value {
        field,
        value: value.to_string(),
        message: message.to_string(),
    }
}

/// The file `micro.toml`: the set-up and, once run, what the run recorded.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MicroFile {
    pub format: u32,
    pub setup: MicroSetup,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub derived: Option<Derived>,
}

impl MicroSetup {
    /// Reads the `[setup]` of a `micro.toml`.
    pub fn read(path: &Path) -> Result<MicroSetup, SetupError> {
        let file = |message: String| SetupError::File {
            file: path.display().to_string(),
            message,
        };
        let text = std::fs::read_to_string(path).map_err(|e| file(format!("cannot read: {e}")))?;
        let parsed: MicroFile = toml::from_str(&text).map_err(|e| file(e.to_string()))?;
        if parsed.format != FORMAT {
            return Err(file(format!(
                "format = {} (this foamfit reads format {FORMAT})",
                parsed.format
            )));
        }
        parsed.setup.check()?;
        Ok(parsed.setup)
    }

    /// Refuses values the simulation cannot run with, naming the parameter.
    pub fn check(&self) -> Result<(), SetupError> {
        let positive = |field, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(bad(field, v, "must be a positive number"))
            }
        };
        positive("dx", self.dx)?;
        positive("viscosity", self.viscosity)?;
        positive("shear_rate", self.shear_rate)?;
        positive("end_time", self.end_time)?;
        positive("output_interval", self.output_interval)?;
        match self.density {
            Density::Value(v) => positive("density.value", v)?,
            Density::Reynolds(v) => positive("density.reynolds", v)?,
        }
        match self.stiffness {
            Stiffness::YoungsModulus(v) => positive("stiffness.youngs_modulus", v)?,
            Stiffness::Dimensionless(v) => positive("stiffness.dimensionless", v)?,
        }
        if !(2..=1000).contains(&self.fiber_particles) {
            return Err(bad(
                "fiber_particles",
                self.fiber_particles,
                "must be 2..=1000",
            ));
        }
        if self.box_edge < 4 || self.box_edge > 400 {
            return Err(bad(
                "box_edge",
                self.box_edge,
                "must be 4..=400 particle spacings",
            ));
        }
        if self.fiber_particles > self.box_edge {
            return Err(bad(
                "fiber_particles",
                self.fiber_particles,
                "a fiber longer than the box edge overlaps its own periodic image",
            ));
        }
        if !(0.0..0.6).contains(&self.volume_fraction) {
            return Err(bad(
                "volume_fraction",
                self.volume_fraction,
                "must be in [0, 0.6)",
            ));
        }
        if !(0.0..=10.0).contains(&self.contact_friction) {
            return Err(bad(
                "contact_friction",
                self.contact_friction,
                "must be in [0, 10]",
            ));
        }
        if self.realizations == 0 || self.realizations > 10_000 {
            return Err(bad("realizations", self.realizations, "must be 1..=10000"));
        }
        if self.checkpoint_every == 0 {
            return Err(bad("checkpoint_every", 0, "must be at least 1"));
        }
        if self.output_interval > self.end_time {
            return Err(bad(
                "output_interval",
                self.output_interval,
                "is longer than end_time: the series would have one row",
            ));
        }
        Ok(())
    }

    /// Number of fibers: `round(phi C^3 / (l dx^2))`, computed as PySPH's example does
    /// (in metres, ties to even: 7 / 68 / 202 fibers at 1 / 10 / 30 vol-% in its box).
    pub fn n_fibers(&self) -> usize {
        let c = self.box_edge as f64 * self.dx;
        let l = self.fiber_particles as f64 * self.dx;
        (self.volume_fraction * c.powi(3) / (l * self.dx.powi(2))).round_ties_even() as usize
    }

    /// Geometric aspect ratio `l / d = n dx / (2 dx / sqrt(pi))`.
    pub fn aspect_ratio(&self) -> f64 {
        self.fiber_particles as f64 * PI.sqrt() / 2.0
    }

    /// The quantities the simulation uses, derived from the set-up.
    pub fn derived(&self) -> Derived {
        let dx = self.dx;
        let c = self.box_edge as f64 * dx;
        let r = self.aspect_ratio();
        let mu = self.viscosity;
        let g = self.shear_rate;
        let vmax = g * c / 2.0;
        let rho0 = match self.density {
            Density::Value(v) => v,
            Density::Reynolds(re) => mu * re / (vmax * c),
        };
        let nu = mu / rho0;
        let young = match self.stiffness {
            Stiffness::YoungsModulus(e) => e,
            Stiffness::Dimensionless(s) => 4.0 / PI * s * mu * g * r,
        };
        let radius = dx / PI.sqrt();
        let area = PI * radius * radius; // = dx^2
        let second_moment = PI * radius.powi(4) / 4.0;
        let c0 = 10.0 * vmax;
        let p0 = c0 * c0 * rho0;
        let h = dx;
        let segment_mass = 3.0 * rho0 * dx * area;
        let inertia =
            segment_mass * radius * radius / 4.0 + segment_mass * (3.0 * dx).powi(2) / 12.0;
        let dt_cfl = 0.4 * h / (1.1 * c0);
        let dt_viscous = 0.125 * h * h / nu;
        let dt_tension = 0.5 * dx * (rho0 / young).sqrt();
        let dt_bending = 0.5 * dx * dx * (rho0 * area / (2.0 * young * second_moment)).sqrt();
        let dt = dt_cfl.min(dt_viscous).min(dt_tension).min(dt_bending);
        Derived {
            box_length: c,
            n_fibers: self.n_fibers(),
            n_lattice: self.box_edge.pow(3),
            aspect_ratio: r,
            rho0,
            nu,
            youngs_modulus: young,
            dimensionless_stiffness: PI * young / (4.0 * mu * g * r),
            reynolds: rho0 * vmax * c / mu,
            fiber_diameter: 2.0 * radius,
            ea: young * area,
            ei: young * second_moment,
            inertia,
            mass: rho0 * dx * dx * dx,
            c0,
            p0,
            background_pressure: p0,
            h,
            dt_cfl,
            dt_viscous,
            dt_tension,
            dt_bending,
            dt,
        }
    }
}

/// What the simulation computes from the set-up (recorded in `micro.toml`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Derived {
    /// Box edge (m).
    pub box_length: f64,
    pub n_fibers: usize,
    /// Lattice sites of the box (fluid + fiber particles).
    pub n_lattice: usize,
    /// Geometric aspect ratio l/d.
    pub aspect_ratio: f64,
    /// Reference density (kg/m^3) and kinematic viscosity (m^2/s).
    pub rho0: f64,
    pub nu: f64,
    pub youngs_modulus: f64,
    pub dimensionless_stiffness: f64,
    pub reynolds: f64,
    pub fiber_diameter: f64,
    /// Tension stiffness E A (N) and bending stiffness E I (N m^2).
    pub ea: f64,
    pub ei: f64,
    /// Moment of inertia of a 3-particle segment about a diameter (kg m^2), for the
    /// friction moment.
    pub inertia: f64,
    /// Mass of every particle (kg).
    pub mass: f64,
    /// Sound speed (10 x the largest velocity), reference and background pressure.
    pub c0: f64,
    pub p0: f64,
    pub background_pressure: f64,
    /// Smoothing length (= dx; cubic spline, support 2h).
    pub h: f64,
    pub dt_cfl: f64,
    pub dt_viscous: f64,
    pub dt_tension: f64,
    pub dt_bending: f64,
    /// The time step: the smallest limit.
    pub dt: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn meyer2020_derives_the_example_values() {
        let s = Preset::Meyer2020.setup();
        let d = s.derived();
        // rve.py's defaults (the notes and the example's printed values)
        assert!((d.rho0 - 444_444.444).abs() < 1e-2);
        assert!((d.youngs_modulus - 564.190).abs() < 1e-3);
        assert!((d.dt - 5.5556e-4).abs() < 1e-7);
        assert!((d.dt_tension - 1.4034e-3).abs() < 1e-6);
        assert!((d.dt_bending - 3.5177e-3).abs() < 1e-6);
        assert!((d.p0 - 25.0).abs() < 1e-9);
        assert_eq!(d.n_fibers, 68);
        let mut one = s.clone();
        one.volume_fraction = 0.01;
        assert_eq!(one.n_fibers(), 7);
        one.volume_fraction = 0.3;
        assert_eq!(one.n_fibers(), 202);
        assert!((s.end_time - 146.298015).abs() < 1e-5);
    }

    #[test]
    fn bad_values_name_the_parameter() {
        let mut s = Preset::Meyer2020.setup();
        s.fiber_particles = 20;
        let e = s.check().unwrap_err().to_string();
        assert!(e.contains("fiber_particles"), "{e}");
        let mut s = Preset::Paper.setup();
        s.dx = -1.0;
        assert!(s.check().unwrap_err().to_string().starts_with("dx = -1"));
    }

    #[test]
    fn micro_toml_round_trips() {
        let s = Preset::Paper.setup();
        let f = MicroFile {
            format: FORMAT,
            setup: s.clone(),
            derived: Some(s.derived()),
        };
        let text = toml::to_string(&f).unwrap();
        let back: MicroFile = toml::from_str(&text).unwrap();
        assert_eq!(back.setup, s);
    }
}
