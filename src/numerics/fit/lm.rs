//! Levenberg-Marquardt on the residual vector of MSE6 (the local stage of `--optimizer
//! ga-lm`).
//!
//! MSE6 is a sum of squares: `MSE6 = |r|^2` with the residuals
//! `r = (A_model(t_k) - A_data(t_k))_c / sqrt(6 N)` over the `N` data times and the six
//! components `c`. Levenberg-Marquardt uses that structure, which Nelder-Mead ignores: a
//! Jacobian `J` of `r` gives the Gauss-Newton model `|r + J dx|^2` of MSE6, so each
//! iteration costs one Jacobian (`d` solves, forward differences, evaluated in parallel)
//! and one or two trial steps (also in parallel), and converges in a few tens of
//! iterations where Nelder-Mead takes hundreds of single solves (Marquardt 1963; the
//! scaled damping `lambda diag(J^T J)` is Marquardt's, the step control Nielsen's
//! "divide by 3 on success" rule, Madsen, Nielsen & Tingleff 2004, Sect. 3.2).
//!
//! The parameters are the physical ones scaled by a typical size (not the unit cube of
//! the GA: its signed-log coordinates are nearly flat near 0, where `b2..b5` cross sign),
//! and every trial point is clipped to the box of the parameter's [`Scale`](crate::numerics::fit::Scale). Points the
//! objective rejects (a constraint, a failed solve) are rejected steps; ARD-RSC points
//! whose `C` is not positive semi-definite are repaired as everywhere in the fit
//! ([`Objective::evaluate_repaired`]) and the iterate moves to the repaired point, so the
//! active constraint `lambda_min(C) = 0` is followed, not fought.

use crate::numerics::fit::ga::sort_candidates;
use crate::numerics::fit::stage::{Stage, Start};
use crate::numerics::fit::{Candidate, FitError, Objective, Outcome};
use rayon::prelude::*;

/// Relative forward-difference step of the Jacobian, in units of the parameter's scale.
/// The objective's dopri5 at rtol 1e-6 has a solution error near 1e-6, smooth in the
/// parameters between step-sequence changes; a step of 1e-3 keeps that noise at about
/// 1e-3 of the column while the truncation error (second derivative times step) stays
/// far below what the damping absorbs.
pub const FD_STEP: f64 = 1e-3;
/// Stop when an accepted step lowers MSE6 by less than this fraction.
pub const FTOL: f64 = 1e-9;
/// Stop when the step (in scaled coordinates) is shorter than this.
pub const XTOL: f64 = 1e-9;
/// Initial damping.
const LAMBDA0: f64 = 1e-3;
/// The second trial step of an iteration uses this times the damping (both are solved
/// at once, on the two cores).
const LAMBDA_WIDE: f64 = 8.0;
/// Give up an iteration after this many rounds of rejected trials.
const MAX_REJECT_ROUNDS: usize = 6;
/// ARD-RSC's `b1` in [`crate::numerics::fit::param_defs`] order.
const B1: usize = 1;

/// A point of the local search: physical parameters, the residuals, MSE6.
#[derive(Debug, Clone)]
struct Point {
    x: Vec<f64>,
    r: Vec<f64>,
    cost: f64,
}

/// What one Levenberg-Marquardt run did.
#[derive(Debug, Clone, PartialEq)]
pub struct LmResult {
    /// The best point, in unit-cube coordinates (as the GA's candidates).
    pub best: Candidate,
    /// Physical parameters of the best point (after the ARD repair).
    pub x: Vec<f64>,
    pub iterations: usize,
}

/// The residuals of a valid point: `(model - data) / sqrt(6 N)`.
fn residuals(obj: &Objective<'_>, states: &[crate::numerics::tensor::SymTensor]) -> Vec<f64> {
    let data = &obj.target.data;
    let n = states.len().min(data.len()).max(1) as f64;
    let w = 1.0 / (6.0 * n).sqrt();
    states
        .iter()
        .zip(data)
        .flat_map(|(m, d)| (0..6).map(move |c| (m.0[c] - d.0[c]) * w))
        .collect()
}

/// Evaluates (and for ARD-RSC repairs) `x`; `None` for an invalid point. With
/// `on_boundary`, ARD-RSC's `b1` is not free: it is requested as 0 and the repair raises it
/// onto the boundary `lambda_min(C) = 0` (the smallest `b1` that keeps `C` PSD along the
/// trajectory, or 0 where `C` is PSD without it).
fn point(obj: &Objective<'_>, x: &[f64], on_boundary: bool) -> Option<Point> {
    let mut x = x.to_vec();
    if on_boundary {
        x[B1] = 0.0;
    }
    let (spec, out, states) = obj.evaluate_repaired_states(&obj.spec(&x));
    match (out, states) {
        (Outcome::Valid { mse6, .. }, Some(states)) => Some(Point {
            x: crate::numerics::fit::spec_values(&spec),
            r: residuals(obj, &states),
            cost: mse6,
        }),
        _ => None,
    }
}

/// The box of each parameter (its [`crate::numerics::fit::Scale`] on `[0, 1]`) and the typical size used
/// to scale it: the start's magnitude, at least 1 % of the box.
fn bounds_and_scales(obj: &Objective<'_>, x0: &[f64]) -> (Vec<(f64, f64)>, Vec<f64>) {
    let bounds: Vec<(f64, f64)> = obj
        .defs
        .iter()
        .map(|d| {
            let (a, b) = (d.scale.decode(0.0), d.scale.decode(1.0));
            (a.min(b), a.max(b))
        })
        .collect();
    let scales = bounds
        .iter()
        .zip(x0)
        .map(|(&(lo, hi), &x)| x.abs().max(0.01 * (hi - lo)))
        .collect();
    (bounds, scales)
}

/// Forward-difference Jacobian of the residuals in scaled coordinates (`dr/d(x/s)`),
/// the columns evaluated in parallel. A column whose both one-sided moves are invalid
/// (the point is on a constraint in that direction) is zero: the damped step then leaves
/// that parameter alone.
fn jacobian(
    obj: &Objective<'_>,
    p: &Point,
    bounds: &[(f64, f64)],
    scales: &[f64],
    on_boundary: bool,
) -> Vec<Vec<f64>> {
    (0..p.x.len())
        .into_par_iter()
        .map(|i| {
            if on_boundary && i == B1 {
                return vec![0.0; p.r.len()];
            }
            let h = FD_STEP * scales[i];
            let (lo, hi) = bounds[i];
            let dirs: [f64; 2] = if p.x[i] + h <= hi {
                [1.0, -1.0]
            } else {
                [-1.0, 1.0]
            };
            for dir in dirs {
                let v = p.x[i] + dir * h;
                if v < lo || v > hi {
                    continue;
                }
                let mut y = p.x.clone();
                y[i] = v;
                if let Some(q) = point(obj, &y, on_boundary) {
                    // The repair may have moved other parameters (b1): difference the
                    // moved point, divided by the intended step, as the local slope along
                    // the constraint.
                    return q
                        .r
                        .iter()
                        .zip(&p.r)
                        .map(|(a, b)| (a - b) / (dir * FD_STEP))
                        .collect();
                }
            }
            vec![0.0; p.r.len()]
        })
        .collect()
}

/// Solves `(J^T J + lambda diag(J^T J)) dx = -J^T r` (scaled coordinates) by Cholesky.
fn damped_step(jtj: &[Vec<f64>], g: &[f64], lambda: f64) -> Option<Vec<f64>> {
    let d = g.len();
    let dmax = (0..d).map(|i| jtj[i][i]).fold(0.0f64, f64::max);
    if dmax.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
        return None;
    }
    let m = nalgebra::DMatrix::from_fn(d, d, |i, j| {
        if i == j {
            // Marquardt's scaling, with a floor so that a flat direction stays bounded.
            jtj[i][i] + lambda * jtj[i][i].max(1e-12 * dmax)
        } else {
            jtj[i][j]
        }
    });
    let rhs = nalgebra::DVector::from_fn(d, |i, _| -g[i]);
    let chol = m.cholesky()?;
    let dx = chol.solve(&rhs);
    dx.iter()
        .all(|v| v.is_finite())
        .then(|| dx.iter().copied().collect())
}

/// Levenberg-Marquardt from the physical point `x0` for at most `max_iters` iterations
/// (in all). Returns `None` if `x0` itself is not valid. Never returns a point worse than
/// `x0`.
///
/// For ARD-RSC the optimum usually lies on the boundary `lambda_min(C) = 0` (docs/fit.md),
/// where MSE6 has a kink in `b1`: a step that lowers `b1` is repaired back, so the
/// Gauss-Newton model is wrong there and the steps shrink to nothing along the valley of
/// the weakly determined `b2, b3, b5`. So when the free run ends on that boundary, a second
/// run follows it: `b1` becomes the dependent "smallest admissible" value and the other
/// five parameters are fitted (an active-set step; MSE6 is smooth along the boundary).
pub fn levenberg_marquardt(obj: &Objective<'_>, x0: &[f64], max_iters: usize) -> Option<LmResult> {
    let free = run(obj, x0, max_iters, false)?;
    if !obj.kind.uses_b() || free.iterations >= max_iters {
        return Some(free);
    }
    // On the boundary: b1 snapped from 0 comes back to (nearly) the same value.
    let snapped = point(obj, &free.x, true)?;
    if (snapped.x[B1] - free.x[B1]).abs() > 1e-3 * free.x[B1].abs().max(1e-12) {
        return Some(free);
    }
    match run(obj, &free.x, max_iters - free.iterations, true) {
        Some(b) if b.best.cost < free.best.cost => Some(LmResult {
            iterations: free.iterations + b.iterations,
            ..b
        }),
        _ => Some(free),
    }
}

fn run(obj: &Objective<'_>, x0: &[f64], max_iters: usize, on_boundary: bool) -> Option<LmResult> {
    let (bounds, scales) = bounds_and_scales(obj, x0);
    let x0: Vec<f64> = x0
        .iter()
        .zip(&bounds)
        .map(|(&v, &(lo, hi))| v.clamp(lo, hi))
        .collect();
    let mut p = point(obj, &x0, on_boundary)?;
    let mut lambda = LAMBDA0;
    let mut iterations = 0;
    while iterations < max_iters {
        iterations += 1;
        let cols = jacobian(obj, &p, &bounds, &scales, on_boundary);
        let d = cols.len();
        let jtj: Vec<Vec<f64>> = (0..d)
            .map(|i| (0..d).map(|j| dot(&cols[i], &cols[j])).collect())
            .collect();
        let g: Vec<f64> = (0..d).map(|i| dot(&cols[i], &p.r)).collect();
        let mut accepted = false;
        let mut converged = false;
        for _ in 0..MAX_REJECT_ROUNDS {
            let trials: Vec<(f64, Vec<f64>)> = [lambda, lambda * LAMBDA_WIDE]
                .into_iter()
                .filter_map(|l| {
                    let dx = damped_step(&jtj, &g, l)?;
                    let x: Vec<f64> = (0..d)
                        .map(|i| (p.x[i] + dx[i] * scales[i]).clamp(bounds[i].0, bounds[i].1))
                        .collect();
                    Some((l, x))
                })
                .collect();
            if trials.is_empty() {
                converged = true;
                break;
            }
            let step = trials
                .iter()
                .map(|(_, x)| {
                    (0..d)
                        .map(|i| ((x[i] - p.x[i]) / scales[i]).powi(2))
                        .sum::<f64>()
                        .sqrt()
                })
                .fold(0.0f64, f64::max);
            if step < XTOL {
                converged = true;
                break;
            }
            let results: Vec<(f64, Option<Point>)> = trials
                .into_par_iter()
                .map(|(l, x)| (l, point(obj, &x, on_boundary)))
                .collect();
            // The smaller damping (the longer step) wins a tie.
            let best = results
                .into_iter()
                .filter_map(|(l, q)| q.map(|q| (l, q)))
                .filter(|(_, q)| q.cost < p.cost)
                .min_by(|a, b| a.1.cost.total_cmp(&b.1.cost));
            match best {
                Some((l, q)) => {
                    let gain = (p.cost - q.cost) / p.cost.max(f64::MIN_POSITIVE);
                    lambda = (l / 3.0).max(1e-12);
                    p = q;
                    accepted = true;
                    converged = gain < FTOL;
                    break;
                }
                None => lambda *= LAMBDA_WIDE * 4.0,
            }
        }
        if converged || !accepted {
            break;
        }
    }
    Some(LmResult {
        best: Candidate {
            z: obj.encode(&p.x),
            cost: p.cost,
        },
        x: p.x,
        iterations,
    })
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Levenberg-Marquardt as a [`Stage`]: [`levenberg_marquardt`] (at most `max_iters`
/// iterations) from every start, in parallel, each start taken once in physical
/// coordinates (its cost unused: the run evaluates its start). Starts that are not valid
/// give nothing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LevenbergMarquardt {
    pub max_iters: usize,
}

impl Stage for LevenbergMarquardt {
    fn name(&self) -> &'static str {
        "Levenberg-Marquardt"
    }

    fn planned(&self, dim: usize, starts: usize) -> u64 {
        starts as u64 * self.max_iters as u64 * (dim as u64 + 2)
    }

    fn run(&self, obj: &Objective<'_>, starts: &[Start]) -> Result<Vec<Candidate>, FitError> {
        let mut xs: Vec<Vec<f64>> = Vec::new();
        for s in starts {
            let x = s.point.x(obj);
            if !xs.contains(&x) {
                xs.push(x);
            }
        }
        let mut all: Vec<Candidate> = xs
            .par_iter()
            .filter_map(|x| levenberg_marquardt(obj, x, self.max_iters))
            .map(|r| r.best)
            .collect();
        sort_candidates(&mut all);
        Ok(all)
    }
}
