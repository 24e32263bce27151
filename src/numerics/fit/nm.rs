//! The local stage of `--optimizer ga-nm` (the paper's method): Nelder-Mead (argmin) in
//! the unit cube, with restarts from a smaller simplex.

use crate::numerics::fit::ga::{evaluate_all, sort_candidates};
use crate::numerics::fit::objective::{Objective, PENALTY};
use crate::numerics::fit::stage::{Candidate, Stage, Start};
use crate::numerics::fit::FitError;
use argmin::core::{CostFunction, Executor, State};
use rayon::prelude::*;

struct NmCost<'o, 'a> {
    obj: &'o Objective<'a>,
}

impl CostFunction for NmCost<'_, '_> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, z: &Self::Param) -> Result<f64, argmin::core::Error> {
        Ok(self.obj.cost_z(z))
    }
}

/// Nelder-Mead (argmin) in the unit cube from `start`, with an initial simplex of edge
/// `step` (pointing inwards at the bounds), then `restarts` restarts with a 4x smaller
/// simplex. Never returns a point worse than `start`.
pub fn nelder_mead(
    obj: &Objective<'_>,
    start: &Candidate,
    step: f64,
    max_iters: u64,
    restarts: usize,
) -> Result<Candidate, FitError> {
    let mut best = start.clone();
    let mut h = step;
    for _ in 0..=restarts {
        let d = best.z.len();
        let mut simplex = vec![best.z.clone()];
        for i in 0..d {
            let mut v = best.z.clone();
            v[i] = if v[i] + h <= 1.0 { v[i] + h } else { v[i] - h };
            simplex.push(v);
        }
        let tol = (best.cost.abs() * 1e-8).max(1e-18);
        let solver = argmin::solver::neldermead::NelderMead::new(simplex)
            .with_sd_tolerance(tol)
            .map_err(|e| FitError::Optimizer(e.to_string()))?;
        let res = Executor::new(NmCost { obj }, solver)
            .configure(|s| s.max_iters(max_iters))
            .run()
            .map_err(|e| FitError::Optimizer(e.to_string()))?;
        let state = res.state();
        if let Some(z) = state.get_best_param() {
            let c = state.get_best_cost();
            if c < best.cost {
                best = Candidate {
                    z: z.clone(),
                    cost: c,
                };
            }
        }
        h *= 0.25;
    }
    Ok(best)
}

/// Nelder-Mead as a [`Stage`]: [`nelder_mead`] (initial simplex edge `step`, `max_iters`,
/// `restarts`) from the best `refine` starts, in parallel.
///
/// A start given with its cost is refined as it is. The others are taken once each and
/// only inside the unit cube, evaluated (in parallel), and dropped when invalid; those
/// beyond the best `refine` are returned unrefined, so the result is never worse than
/// any start.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NelderMead {
    pub step: f64,
    pub max_iters: u64,
    pub restarts: usize,
    pub refine: usize,
}

impl Stage for NelderMead {
    fn name(&self) -> &'static str {
        "Nelder-Mead"
    }

    fn planned(&self, dim: usize, starts: usize) -> u64 {
        starts.min(self.refine.max(1)) as u64
            * (self.max_iters * 3 / 2 + dim as u64 + 1)
            * (self.restarts as u64 + 1)
    }

    fn run(&self, obj: &Objective<'_>, starts: &[Start]) -> Result<Vec<Candidate>, FitError> {
        // (z, known cost) in the order given.
        let mut points: Vec<(Vec<f64>, Option<f64>)> = Vec::new();
        for s in starts {
            let z = s.point.z(obj);
            let fresh = points.iter().all(|(p, _)| *p != z);
            if s.cost.is_some() || (fresh && z.iter().all(|v| (0.0..=1.0).contains(v))) {
                points.push((z, s.cost));
            }
        }
        let unknown: Vec<Vec<f64>> = points
            .iter()
            .filter(|(_, c)| c.is_none())
            .map(|(z, _)| z.clone())
            .collect();
        let mut evaluated = evaluate_all(obj, unknown).into_iter();
        // In the order given: known costs as they are, evaluated ones when valid.
        let mut candidates: Vec<Candidate> = points
            .into_iter()
            .filter_map(|(z, cost)| match cost {
                Some(cost) => Some(Candidate { z, cost }),
                None => evaluated.next().filter(|c| c.cost < PENALTY),
            })
            .collect();
        sort_candidates(&mut candidates);
        let n_refine = self.refine.max(1).min(candidates.len());
        let kept = candidates.split_off(n_refine);
        let mut all = candidates
            .par_iter()
            .map(|s| nelder_mead(obj, s, self.step, self.max_iters, self.restarts))
            .collect::<Result<Vec<_>, _>>()?;
        all.extend(kept);
        sort_candidates(&mut all);
        Ok(all)
    }
}
