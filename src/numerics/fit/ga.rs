//! The global stage of a fit: a real-coded genetic algorithm in the unit cube (tournament
//! selection, SBX crossover, polynomial mutation, elitism; Deb & Agrawal 1995), the
//! population evaluated in parallel with rayon, all random draws from one ChaCha8 stream.

use crate::numerics::fit::objective::Objective;
use crate::numerics::fit::stage::Candidate;
use crate::numerics::fit::stage::{Stage, Start};
use crate::numerics::fit::FitError;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

pub(super) fn sort_candidates(v: &mut [Candidate]) {
    v.sort_by(|a, b| a.cost.total_cmp(&b.cost));
}

pub(super) fn evaluate_all(obj: &Objective<'_>, zs: Vec<Vec<f64>>) -> Vec<Candidate> {
    zs.into_par_iter()
        .map(|z| {
            let cost = obj.cost_z(&z);
            Candidate { z, cost }
        })
        .collect()
}

/// SBX crossover and polynomial mutation constants (Deb & Agrawal 1995).
pub(super) const ETA_C: f64 = 15.0;
pub(super) const ETA_M: f64 = 20.0;
const CROSSOVER_PROB: f64 = 0.9;
pub(super) const TOURNAMENT: usize = 3;

fn tournament<'c>(pop: &'c [Candidate], rng: &mut ChaCha8Rng) -> &'c Candidate {
    let mut best = &pop[rng.gen_range(0..pop.len())];
    for _ in 1..TOURNAMENT {
        let c = &pop[rng.gen_range(0..pop.len())];
        if c.cost < best.cost {
            best = c;
        }
    }
    best
}

fn sbx(a: f64, b: f64, rng: &mut ChaCha8Rng) -> (f64, f64) {
    let u: f64 = rng.gen();
    let beta = if u <= 0.5 {
        (2.0 * u).powf(1.0 / (ETA_C + 1.0))
    } else {
        (1.0 / (2.0 * (1.0 - u))).powf(1.0 / (ETA_C + 1.0))
    };
    let c1 = 0.5 * ((1.0 + beta) * a + (1.0 - beta) * b);
    let c2 = 0.5 * ((1.0 - beta) * a + (1.0 + beta) * b);
    (c1.clamp(0.0, 1.0), c2.clamp(0.0, 1.0))
}

fn mutate(x: f64, rng: &mut ChaCha8Rng) -> f64 {
    let u: f64 = rng.gen();
    let delta = if u < 0.5 {
        (2.0 * u).powf(1.0 / (ETA_M + 1.0)) - 1.0
    } else {
        1.0 - (2.0 * (1.0 - u)).powf(1.0 / (ETA_M + 1.0))
    };
    (x + delta).clamp(0.0, 1.0)
}

/// The genetic algorithm. `seeds` (unit-cube points) join the initial population, the rest
/// is a Latin hypercube sample. Returns the final population, best first.
pub fn genetic_algorithm(
    obj: &Objective<'_>,
    seeds: &[Vec<f64>],
    population: usize,
    generations: usize,
    rng: &mut ChaCha8Rng,
) -> Vec<Candidate> {
    let d = obj.dim();
    let p = population.max(4);
    let mut init: Vec<Vec<f64>> = seeds
        .iter()
        .take(p)
        .map(|s| s.iter().map(|v| v.clamp(0.0, 1.0)).collect())
        .collect();
    let n_random = p - init.len();
    if n_random > 0 {
        // Latin hypercube: one point per stratum and dimension, strata shuffled.
        let mut strata: Vec<Vec<usize>> = (0..d).map(|_| (0..n_random).collect()).collect();
        for s in strata.iter_mut() {
            for i in (1..s.len()).rev() {
                let j = rng.gen_range(0..=i);
                s.swap(i, j);
            }
        }
        for k in 0..n_random {
            init.push(
                strata
                    .iter()
                    .map(|st| (st[k] as f64 + rng.gen::<f64>()) / n_random as f64)
                    .collect(),
            );
        }
    }
    let mut pop = evaluate_all(obj, init);
    sort_candidates(&mut pop);
    let elite = (p / 10).max(2).min(p);
    let pm = 1.0 / d as f64;
    for _ in 0..generations {
        let mut children: Vec<Vec<f64>> = Vec::with_capacity(p - elite);
        while children.len() < p - elite {
            let a = tournament(&pop, rng).z.clone();
            let b = tournament(&pop, rng).z.clone();
            let (mut c1, mut c2) = (a.clone(), b.clone());
            if rng.gen::<f64>() < CROSSOVER_PROB {
                for j in 0..d {
                    if rng.gen::<f64>() < 0.5 {
                        let (x, y) = sbx(a[j], b[j], rng);
                        c1[j] = x;
                        c2[j] = y;
                    }
                }
            }
            for c in [&mut c1, &mut c2] {
                for v in c.iter_mut() {
                    if rng.gen::<f64>() < pm {
                        *v = mutate(*v, rng);
                    }
                }
            }
            children.push(c1);
            if children.len() < p - elite {
                children.push(c2);
            }
        }
        let mut next: Vec<Candidate> = pop[..elite].to_vec();
        next.extend(evaluate_all(obj, children));
        sort_candidates(&mut next);
        pop = next;
    }
    pop
}

/// The genetic algorithm as a [`Stage`]: the starts (their costs unused: the GA evaluates
/// its whole population) join the initial population; the random stream is seeded with
/// `seed`. Returns the final population.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GeneticAlgorithm {
    pub population: usize,
    pub generations: usize,
    pub seed: u64,
}

impl Stage for GeneticAlgorithm {
    fn name(&self) -> &'static str {
        "GA"
    }

    fn planned(&self, _dim: usize, _starts: usize) -> u64 {
        (self.population * (self.generations + 1)) as u64
    }

    fn run(&self, obj: &Objective<'_>, starts: &[Start]) -> Result<Vec<Candidate>, FitError> {
        let seeds: Vec<Vec<f64>> = starts.iter().map(|s| s.point.z(obj)).collect();
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        Ok(genetic_algorithm(
            obj,
            &seeds,
            self.population,
            self.generations,
            &mut rng,
        ))
    }
}
