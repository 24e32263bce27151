//! Time stepping: the predictor-corrector of the transport-velocity formulation (evaluate,
//! half-kick, drift with the transport velocity, evaluate, half-kick), fluid and fibers
//! together at the smallest of the time-step limits, and what a step reports.

use super::domain::{LeesEdwardsBox, NeighbourList};
use super::forces::{evaluate, Constants, EvalStats, Scratch};
use super::setup::{Derived, MicroSetup};
use super::state::{PlacementError, State};

/// Skin of the neighbour list, in particle spacings: the list holds pairs within
/// `2 h + skin` and is rebuilt once a pair may have closed the skin.
pub const SKIN: f64 = 0.1;

/// Largest density deviation of a fluid particle before the run counts as blown up. The
/// meyer2020 box at 10 vol-% keeps 10-14 % next to fibers (c0 is only 10 x the largest
/// velocity, as in PySPH's example); beyond 30 % the equation of state no longer holds
/// the fluid together.
pub const MAX_DENSITY_VARIATION: f64 = 0.3;

/// A run that went unphysical.
#[derive(Debug, thiserror::Error)]
#[error("the shear box blew up at step {step} (t = {time:.6e} s): {what}; a smaller time step (--dt-factor) or a stiffer fluid (higher c0) may help")]
pub struct BlowUp {
    pub step: u64,
    pub time: f64,
    pub what: String,
}

/// The extremes of a run so far (what `micro.toml` records).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Extremes {
    pub max_density_variation: f64,
    pub max_link_strain: f64,
    pub max_overlap: f64,
    pub max_contacts: usize,
    pub list_builds: u64,
    pub broken_links: usize,
}

impl Extremes {
    fn absorb(&mut self, e: &EvalStats) {
        self.max_density_variation = self.max_density_variation.max(e.max_density_variation);
        self.max_link_strain = self.max_link_strain.max(e.max_link_strain);
        self.max_overlap = self.max_overlap.max(e.max_overlap);
        self.max_contacts = self.max_contacts.max(e.contacts);
    }
}

/// One realization being integrated.
pub struct Simulation {
    pub constants: Constants,
    pub state: State,
    pub dt: f64,
    pub extremes: Extremes,
    list: NeighbourList,
    /// Displacement of every particle apart from the mean shear flow since the list was
    /// built.
    drift: Vec<[f64; 3]>,
    scratch: Scratch,
    vstar: Vec<[f64; 3]>,
    /// Wall time in neighbour-list builds and in whole steps (s).
    list_time: f64,
    step_time: f64,
}

/// Where the wall time of a run went (s), this session.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Cost {
    pub pair_geometry_s: f64,
    pub density_and_walls_s: f64,
    pub momentum_s: f64,
    pub fiber_forces_and_contacts_s: f64,
    pub neighbour_list_s: f64,
    pub integration_s: f64,
}

impl Simulation {
    /// A fresh realization placed with `seed`; `dt` no larger than the set-up's limit.
    pub fn new(
        setup: &MicroSetup,
        derived: &Derived,
        seed: u64,
        dt: f64,
    ) -> Result<Simulation, PlacementError> {
        Ok(Simulation::from_state(
            setup,
            derived,
            State::initial(setup, seed)?,
            dt,
        ))
    }

    /// Continues from a state (a checkpoint).
    pub fn from_state(setup: &MicroSetup, derived: &Derived, state: State, dt: f64) -> Simulation {
        let constants = Constants::new(
            derived,
            setup.dx,
            setup.viscosity,
            setup.shear_rate,
            setup.contact_friction,
        );
        let n = state.len();
        let mut sim = Simulation {
            constants,
            state,
            dt,
            extremes: Extremes::default(),
            list: NeighbourList::default(),
            drift: vec![[0.0; 3]; n],
            scratch: Scratch::default(),
            vstar: Vec::new(),
            list_time: 0.0,
            step_time: 0.0,
        };
        sim.rebuild();
        sim
    }

    pub fn bx(&self) -> LeesEdwardsBox {
        self.constants.bx
    }

    fn rebuild(&mut self) {
        let started = std::time::Instant::now();
        let radius = self.constants.kernel.support() + SKIN * self.constants.dx;
        self.list =
            NeighbourList::build(&self.constants.bx, &self.state.x, self.state.time, radius);
        self.drift.iter_mut().for_each(|d| *d = [0.0; 3]);
        self.extremes.list_builds += 1;
        self.list_time += started.elapsed().as_secs_f64();
    }

    /// Where the wall time went so far.
    pub fn cost(&self) -> Cost {
        let [g, d, m, f] = self.scratch.times;
        Cost {
            pair_geometry_s: g,
            density_and_walls_s: d,
            momentum_s: m,
            fiber_forces_and_contacts_s: f,
            neighbour_list_s: self.list_time,
            integration_s: (self.step_time - g - d - m - f - self.list_time).max(0.0),
        }
    }

    fn ensure_list(&mut self) {
        let max_drift = self
            .drift
            .iter()
            .map(|d| d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
            .fold(0.0, f64::max)
            .sqrt();
        let support = self.constants.kernel.support();
        if !self.list.valid(
            self.constants.bx.shear_rate,
            max_drift,
            self.state.time,
            support,
        ) {
            self.rebuild();
        }
    }

    /// Neighbour pairs in the current list (a cost measure).
    pub fn pairs(&self) -> usize {
        self.list.index.len() / 2
    }

    /// One time step.
    pub fn step(&mut self) -> Result<EvalStats, BlowUp> {
        let started = std::time::Instant::now();
        let result = self.advance();
        self.step_time += started.elapsed().as_secs_f64();
        result
    }

    fn advance(&mut self) -> Result<EvalStats, BlowUp> {
        let dt = self.dt;
        let nf = self.state.n_fluid;
        self.ensure_list();
        let v = std::mem::take(&mut self.state.v);
        let first = evaluate(
            &self.constants,
            &self.state,
            &v,
            &self.list,
            self.state.time,
            &mut self.scratch,
        );
        self.state.v = v;
        self.check(&first)?;
        self.state
            .fiber_accel
            .copy_from_slice(&self.scratch.a[nf..]);
        self.break_links();
        // half kick, transport velocity, drift
        let bx = self.constants.bx;
        let g = bx.shear_rate;
        let half_l = 0.5 * bx.length;
        let (a, ahat) = (&self.scratch.a, &self.scratch.ahat);
        self.vstar.resize(self.state.len(), [0.0; 3]);
        // the time from the step count, so that output times land exactly
        let t_next = (self.state.step + 1) as f64 * dt;
        let offset_next = bx.offset(t_next);
        let mut wrap = 0.0;
        for i in 0..self.state.len() {
            let st = &mut self.state;
            let mut vs = [0.0; 3];
            let mut vh = [0.0; 3];
            for k in 0..3 {
                vs[k] = st.v[i][k] + 0.5 * dt * a[i][k];
                vh[k] = vs[k] + 0.5 * dt * ahat[i][k];
            }
            let affine = g * (st.x[i][0] - half_l);
            for k in 0..3 {
                st.x[i][k] += dt * vh[k];
            }
            self.drift[i][0] += dt * vh[0];
            self.drift[i][1] += dt * (vh[1] - affine);
            self.drift[i][2] += dt * vh[2];
            wrap += bx.wrap(&mut st.x[i], &mut vs, &mut vh, offset_next);
            self.vstar[i] = vs;
            st.vhat[i] = vh;
        }
        self.state.wrap_momentum += wrap;
        self.state.time = t_next;
        self.ensure_list();
        let second = evaluate(
            &self.constants,
            &self.state,
            &self.vstar,
            &self.list,
            self.state.time,
            &mut self.scratch,
        );
        self.check(&second)?;
        self.state
            .fiber_accel
            .copy_from_slice(&self.scratch.a[nf..]);
        self.break_links();
        for i in 0..self.state.len() {
            for k in 0..3 {
                self.state.v[i][k] = self.vstar[i][k] + 0.5 * dt * self.scratch.a[i][k];
            }
        }
        self.state.step += 1;
        Ok(second)
    }

    fn break_links(&mut self) {
        for &f in &self.scratch.newly_broken {
            if !self.state.broken[f] {
                self.state.broken[f] = true;
                self.extremes.broken_links += 1;
            }
        }
    }

    fn check(&mut self, e: &EvalStats) -> Result<(), BlowUp> {
        self.extremes.absorb(e);
        let blow = |what: String| BlowUp {
            step: self.state.step,
            time: self.state.time,
            what,
        };
        if !self.scratch.a.iter().flatten().all(|v| v.is_finite()) {
            return Err(blow("an acceleration is not finite".into()));
        }
        if e.max_density_variation > MAX_DENSITY_VARIATION {
            return Err(blow(format!(
                "the fluid density deviates by {:.1} % from rho0 (weak compressibility breaks down)",
                100.0 * e.max_density_variation
            )));
        }
        if e.max_link_strain > 0.5 {
            return Err(blow(format!(
                "a fiber link is strained by {:.0} %",
                100.0 * e.max_link_strain
            )));
        }
        Ok(())
    }

    /// Total momentum per particle mass along x2, less what crossings of the x1 faces
    /// added (conserved by the pairwise forces).
    pub fn momentum_balance(&self) -> [f64; 3] {
        let mut p = [0.0; 3];
        for v in &self.state.v {
            for k in 0..3 {
                p[k] += v[k];
            }
        }
        p[1] -= self.state.wrap_momentum;
        p
    }

    /// Kinetic energy of the velocity apart from the mean shear flow (J).
    pub fn peculiar_kinetic_energy(&self) -> f64 {
        let g = self.constants.bx.shear_rate;
        let half_l = 0.5 * self.constants.bx.length;
        let m = self.constants.mass;
        self.state
            .x
            .iter()
            .zip(&self.state.v)
            .map(|(x, v)| {
                let vy = v[1] - g * (x[0] - half_l);
                0.5 * m * (v[0] * v[0] + vy * vy + v[2] * v[2])
            })
            .sum()
    }
}
