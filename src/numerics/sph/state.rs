//! The particles of one realization and their initial placement.
//!
//! Fluid and fiber particles share one set of arrays: fluid particles first, then the
//! fibers' particles, fiber `k` holding `fiber_start + k n .. fiber_start + (k + 1) n`
//! in chain order.

use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::domain::LeesEdwardsBox;
use super::setup::{InitialOrientation, MicroSetup};

/// Positions, velocities and what an evaluation needs to keep between steps.
#[derive(Debug, Clone, PartialEq)]
pub struct State {
    pub time: f64,
    pub step: u64,
    pub x: Vec<[f64; 3]>,
    pub v: Vec<[f64; 3]>,
    /// Transport velocity (fluid; fibers move with `v`).
    pub vhat: Vec<[f64; 3]>,
    /// The fibers' accelerations of the last evaluation (their wall pressure uses it).
    pub fiber_accel: Vec<[f64; 3]>,
    /// Per fiber particle: the link to the next particle is broken (bending beyond the
    /// fracture angle).
    pub broken: Vec<bool>,
    pub n_fluid: usize,
    pub n_fibers: usize,
    pub fiber_particles: usize,
    /// Momentum per unit mass added along x2 by particles crossing the x1 faces.
    pub wrap_momentum: f64,
}

/// Placement that cannot be done.
#[derive(Debug, thiserror::Error)]
pub enum PlacementError {
    #[error("only {placed} of {wanted} fibers fit into the box of {edge}^3 lattice sites without sharing sites (volume fraction too high for this box)")]
    TooDense {
        placed: usize,
        wanted: usize,
        edge: usize,
    },
}

impl State {
    pub fn fiber_start(&self) -> usize {
        self.n_fluid
    }

    pub fn len(&self) -> usize {
        self.x.len()
    }

    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Global index of particle `m` of fiber `k`.
    pub fn fiber_particle(&self, k: usize, m: usize) -> usize {
        self.n_fluid + k * self.fiber_particles + m
    }

    /// The initial state of realization `seed`: fluid particles on the cubic lattice
    /// `(i + 1/2) dx`, fibers on lattice lines along x1 (or random directions), the
    /// lattice sites they occupy taken from the fluid, velocity `u2 = G (x1 - C/2)`.
    pub fn initial(setup: &MicroSetup, seed: u64) -> Result<State, PlacementError> {
        let n = setup.box_edge;
        let dx = setup.dx;
        let lf = setup.fiber_particles;
        let wanted = setup.n_fibers();
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let site = |i: usize, j: usize, k: usize| (i * n + j) * n + k;
        let mut taken = vec![false; n * n * n];
        let mut fibers: Vec<Vec<[f64; 3]>> = Vec::with_capacity(wanted);
        match setup.initial {
            InitialOrientation::AlignedX1 => {
                let mut sites: Vec<usize> = (0..n * n * n).collect();
                sites.shuffle(&mut rng);
                while fibers.len() < wanted {
                    let Some(s) = sites.pop() else {
                        return Err(PlacementError::TooDense {
                            placed: fibers.len(),
                            wanted,
                            edge: n,
                        });
                    };
                    let (i, j, k) = (s / (n * n), (s / n) % n, s % n);
                    // the lf sites along x1 centred on (i, j, k), wrapped
                    let first = i as i64 - (lf as i64 - 1) / 2;
                    let cells: Vec<usize> = (0..lf as i64)
                        .map(|m| site((first + m).rem_euclid(n as i64) as usize, j, k))
                        .collect();
                    if cells.iter().any(|&c| taken[c]) {
                        continue;
                    }
                    if setup.separated {
                        // the face-neighbouring lines and the sites beyond both tips free
                        let w = |v: i64| v.rem_euclid(n as i64) as usize;
                        let (jj, kk) = (j as i64, k as i64);
                        let beside = (0..lf as i64).any(|m| {
                            let x = w(first + m);
                            [(jj - 1, kk), (jj + 1, kk), (jj, kk - 1), (jj, kk + 1)]
                                .iter()
                                .any(|&(a, b)| taken[site(x, w(a), w(b))])
                        });
                        let ends = taken[site(w(first - 1), j, k)]
                            || taken[site(w(first + lf as i64), j, k)];
                        if beside || ends {
                            continue;
                        }
                    }
                    for &c in &cells {
                        taken[c] = true;
                    }
                    fibers.push(
                        (0..lf as i64)
                            .map(|m| {
                                [
                                    ((first + m) as f64 + 0.5) * dx,
                                    (j as f64 + 0.5) * dx,
                                    (k as f64 + 0.5) * dx,
                                ]
                            })
                            .collect(),
                    );
                }
            }
            InitialOrientation::Random => {
                let mut tries = 0usize;
                while fibers.len() < wanted {
                    tries += 1;
                    if tries > 1000 * wanted.max(1) {
                        return Err(PlacementError::TooDense {
                            placed: fibers.len(),
                            wanted,
                            edge: n,
                        });
                    }
                    let centre: [f64; 3] = [0, 1, 2].map(|_| rng.gen::<f64>() * n as f64 * dx);
                    let p = random_unit(&mut rng);
                    let points: Vec<[f64; 3]> = (0..lf)
                        .map(|m| {
                            let s = (m as f64 - (lf as f64 - 1.0) / 2.0) * dx;
                            [0, 1, 2].map(|a| centre[a] + s * p[a])
                        })
                        .collect();
                    // each fiber particle replaces the fluid site it is closest to
                    let cells: Vec<usize> = points
                        .iter()
                        .map(|q| {
                            let c =
                                q.map(|v| ((v / dx).floor() as i64).rem_euclid(n as i64) as usize);
                            site(c[0], c[1], c[2])
                        })
                        .collect();
                    let mut unique = cells.clone();
                    unique.sort_unstable();
                    unique.dedup();
                    if unique.len() != lf || cells.iter().any(|&c| taken[c]) {
                        continue;
                    }
                    for &c in &cells {
                        taken[c] = true;
                    }
                    fibers.push(points);
                }
            }
        }
        let l = n as f64 * dx;
        let g = setup.shear_rate;
        let mut x = Vec::with_capacity(n * n * n);
        for i in 0..n {
            for j in 0..n {
                for k in 0..n {
                    if !taken[site(i, j, k)] {
                        x.push([
                            (i as f64 + 0.5) * dx,
                            (j as f64 + 0.5) * dx,
                            (k as f64 + 0.5) * dx,
                        ]);
                    }
                }
            }
        }
        let n_fluid = x.len();
        for f in &fibers {
            x.extend_from_slice(f);
        }
        // affine start from the unwrapped positions, then wrap (the wrap keeps the flow
        // field continuous across the x1 faces)
        let mut v: Vec<[f64; 3]> = x.iter().map(|p| [0.0, g * (p[0] - 0.5 * l), 0.0]).collect();
        let mut vhat = v.clone();
        let bx = LeesEdwardsBox {
            length: l,
            shear_rate: g,
        };
        for i in 0..x.len() {
            bx.wrap(&mut x[i], &mut v[i], &mut vhat[i], 0.0);
        }
        let n_fiber_particles = wanted * lf;
        Ok(State {
            time: 0.0,
            step: 0,
            x,
            v,
            vhat,
            fiber_accel: vec![[0.0; 3]; n_fiber_particles],
            broken: vec![false; n_fiber_particles],
            n_fluid,
            n_fibers: wanted,
            fiber_particles: lf,
            wrap_momentum: 0.0,
        })
    }
}

fn random_unit(rng: &mut ChaCha8Rng) -> [f64; 3] {
    loop {
        let p: [f64; 3] = [0, 1, 2].map(|_| rng.gen::<f64>() * 2.0 - 1.0);
        let n2 = p[0] * p[0] + p[1] * p[1] + p[2] * p[2];
        if n2 > 1e-6 && n2 <= 1.0 {
            let n = n2.sqrt();
            return p.map(|c| c / n);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numerics::sph::setup::Preset;

    #[test]
    fn placement_keeps_the_lattice_count_and_aligns_fibers() {
        let s = Preset::Meyer2020.setup();
        let st = State::initial(&s, 7).unwrap();
        assert_eq!(st.len(), 15 * 15 * 15);
        assert_eq!(st.n_fibers, 68);
        assert_eq!(st.len() - st.n_fluid, 68 * 5);
        for k in 0..st.n_fibers {
            let a = st.x[st.fiber_particle(k, 0)];
            let b = st.x[st.fiber_particle(k, 1)];
            assert_eq!((a[1], a[2]), (b[1], b[2]));
        }
        // seeded: the same seed places the same fibers, another seed others
        assert_eq!(State::initial(&s, 7).unwrap(), st);
        assert_ne!(State::initial(&s, 8).unwrap().x, st.x);
        let mut r = s.clone();
        r.initial = InitialOrientation::Random;
        let rs = State::initial(&r, 7).unwrap();
        assert_eq!(rs.len(), 15 * 15 * 15);
    }
}
