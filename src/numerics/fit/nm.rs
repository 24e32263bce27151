//! The local stage of `--optimizer ga-nm` (the paper's method): Nelder-Mead (argmin) in
//! the unit cube, with restarts from a smaller simplex.

use crate::numerics::fit::ga::Candidate;
use crate::numerics::fit::objective::Objective;
use crate::numerics::fit::FitError;
use argmin::core::{CostFunction, Executor, State};
use argmin::solver::neldermead::NelderMead;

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
        let solver = NelderMead::new(simplex)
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
