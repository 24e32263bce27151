//! Time integrators for `dA/dt = f(t, A)` with a numerics report.
//!
//! * [`Scheme::Euler`]: explicit Euler at fixed `dt` (the paper's scheme, dt = 0.025 s).
//! * [`Scheme::Rk4`]: classical fourth-order Runge-Kutta at fixed `dt`.
//! * [`Scheme::Dopri5`]: adaptive Dormand-Prince 5(4) (Hairer, Norsett & Wanner, *Solving
//!   ODEs I*, Sec. II.5) with the standard error norm `rtol |y| + atol`, PI step control and
//!   the order-4 continuous extension for output at the requested times.
//!
//! Why our own Dopri5 rather than a crate: the state is a fixed six-vector, so no allocation
//! per step; and after every accepted step we check that `A` is still a physical orientation
//! tensor (and optionally project it back), which a generic solver does not let us do
//! between steps.
//!
//! Fixed-step schemes march on the grid `t_n = n dt` (last step shortened to hit `t_end`) and
//! give output between grid points by cubic Hermite interpolation with the step's end
//! slopes, so outputs on the grid (the usual case, e.g. OpenFOAM write times) are exact.
//!
//! After each accepted step, and at each interpolated output, the state is checked: NaN/inf, `|tr A - 1| > trace_tol`, or an
//! eigenvalue `< -eigen_tol` stop the solve with [`SolveError::Unphysical`] naming the time
//! and the values, unless `project` is set, in which case negative eigenvalues are clipped,
//! the trace renormalised and the projection counted.

use crate::numerics::tensor::{symmetric_eigen, SymTensor, PAIRS};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// Integration scheme.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Scheme {
    Euler,
    Rk4,
    #[default]
    Dopri5,
}

impl Scheme {
    pub fn name(self) -> &'static str {
        match self {
            Scheme::Euler => "euler",
            Scheme::Rk4 => "rk4",
            Scheme::Dopri5 => "dopri5",
        }
    }
}

impl fmt::Display for Scheme {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Scheme {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.to_ascii_lowercase().as_str() {
            "euler" => Ok(Scheme::Euler),
            "rk4" => Ok(Scheme::Rk4),
            "dopri5" => Ok(Scheme::Dopri5),
            _ => Err(format!(
                "unknown scheme '{s}' (expected euler, rk4 or dopri5)"
            )),
        }
    }
}

/// Integrator settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IntegratorOptions {
    pub scheme: Scheme,
    /// Fixed step (Euler, RK4); ignored by Dopri5 (which picks its own initial step).
    pub dt: f64,
    pub rtol: f64,
    pub atol: f64,
    /// Clip negative eigenvalues and renormalise the trace instead of stopping.
    pub project: bool,
    /// Eigenvalues below `-eigen_tol` leave the physical set.
    pub eigen_tol: f64,
    /// `|tr A - 1|` above `trace_tol` leaves the physical set.
    pub trace_tol: f64,
    /// Hard bound on accepted + rejected steps (guarantees termination).
    pub max_steps: usize,
    /// Whether to check the physical set after every step (the eigen-decomposition it
    /// needs is a few percent of the cost); off only inside trusted inner loops.
    pub check_every_step: bool,
}

impl Default for IntegratorOptions {
    fn default() -> Self {
        IntegratorOptions {
            scheme: Scheme::Dopri5,
            dt: 0.025,
            rtol: 1e-8,
            atol: 1e-10,
            project: false,
            eigen_tol: 1e-6,
            trace_tol: 1e-6,
            max_steps: 20_000_000,
            check_every_step: true,
        }
    }
}

/// What a solve did, numerically.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct SolveReport {
    pub rhs_evaluations: u64,
    pub accepted_steps: u64,
    pub rejected_steps: u64,
    /// `max |tr A - 1|` over the checked states.
    pub max_trace_drift: f64,
    /// Minimum eigenvalue of `A` over the checked states.
    pub min_eigenvalue: f64,
    /// `max |A_ij - A_ji|`: identically zero because `A` is stored as its six independent
    /// components; reported so that every solver in foamfit reports the same four numbers.
    pub max_asymmetry: f64,
    /// Number of projections back onto the physical set (only with `project`), of steps and
    /// of interpolated outputs.
    pub projections: u64,
}

impl fmt::Display for SolveReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "steps {} (rejected {}), RHS evaluations {}, max |tr A - 1| = {:.2e}, min eigenvalue = {:.3e}, max asymmetry = {:.1e}",
            self.accepted_steps,
            self.rejected_steps,
            self.rhs_evaluations,
            self.max_trace_drift,
            self.min_eigenvalue,
            self.max_asymmetry
        )?;
        if self.projections > 0 {
            write!(f, ", projections {}", self.projections)?;
        }
        Ok(())
    }
}

/// The solution at the output times.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    pub times: Vec<f64>,
    pub states: Vec<SymTensor>,
    pub report: SolveReport,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SolveError {
    #[error("A left the physical set at t = {t:.6} s: {reason}; A = [{}] (use --project to clip and renormalise, or a smaller step)", fmt_a(.a))]
    Unphysical {
        t: f64,
        reason: String,
        a: SymTensor,
    },
    #[error("step size underflow at t = {t:.6} s (h = {h:.3e}): the problem is too stiff for dopri5 at this tolerance")]
    StepSizeUnderflow { t: f64, h: f64 },
    #[error("more than {max_steps} steps before t = {t:.6} s; raise the step, loosen the tolerance or shorten the run")]
    TooManySteps { t: f64, max_steps: usize },
    #[error("invalid integrator settings: {0}")]
    Settings(String),
}

fn fmt_a(a: &SymTensor) -> String {
    a.0.iter()
        .map(|x| format!("{x:.6e}"))
        .collect::<Vec<_>>()
        .join(", ")
}

#[inline]
fn axpy(y: &[f64; 6], h: f64, terms: &[(f64, &[f64; 6])]) -> [f64; 6] {
    let mut r = *y;
    for &(c, k) in terms {
        let hc = h * c;
        for i in 0..6 {
            r[i] += hc * k[i];
        }
    }
    r
}

/// The nearest orientation tensor in the sense used by `--project`: negative eigenvalues
/// clipped to zero, then the trace renormalised to one. `None` if nothing positive is left.
pub fn project_onto_physical(a: &SymTensor) -> Option<SymTensor> {
    let e = symmetric_eigen(a);
    let clipped = e.values.map(|l| l.max(0.0));
    let s: f64 = clipped.iter().sum();
    if s.is_nan() || s <= 0.0 {
        return None;
    }
    let mut r = [0.0; 6];
    for n in 0..3 {
        let v = e.vectors[n];
        for (k, &(i, j)) in PAIRS.iter().enumerate() {
            r[k] += clipped[n] / s * v[i] * v[j];
        }
    }
    Some(SymTensor(r))
}

struct Monitor<'o> {
    opts: &'o IntegratorOptions,
    report: SolveReport,
}

impl Monitor<'_> {
    fn check_trace(&self, t: f64, drift: f64, a: SymTensor) -> Result<(), SolveError> {
        if drift > self.opts.trace_tol {
            return Err(SolveError::Unphysical {
                t,
                reason: format!("|tr A - 1| = {drift:.3e} > {:.1e}", self.opts.trace_tol),
                a,
            });
        }
        Ok(())
    }

    /// Checks (and with `project`, repairs) an accepted state.
    fn accept(&mut self, t: f64, y: &mut [f64; 6]) -> Result<(), SolveError> {
        let a = SymTensor(*y);
        if !a.is_finite() {
            return Err(SolveError::Unphysical {
                t,
                reason: "a component is not finite (blow-up)".into(),
                a,
            });
        }
        if !self.opts.check_every_step {
            return Ok(());
        }
        let drift = (a.trace() - 1.0).abs();
        // The eigen-decomposition is only needed where this state could lower the reported
        // minimum eigenvalue or fail the check. Most states (the fit's 1003 output times
        // against about 290 steps) have every eigenvalue above the smallest seen so far,
        // which the principal minors certify at a tenth of the cost; without projection
        // they then change neither the outcome (the minimum already passed the check) nor
        // the report (beyond the eigen-decomposition's own rounding, 1e-16), so the
        // solution is bit for bit that of the full check.
        let seen = self.report.min_eigenvalue;
        if !self.opts.project
            && seen.is_finite()
            && seen >= -self.opts.eigen_tol
            && a.eigenvalues_at_least(seen)
        {
            self.report.max_trace_drift = self.report.max_trace_drift.max(drift);
            return self.check_trace(t, drift, a);
        }
        let e = symmetric_eigen(&a);
        let lmin = e.values[2];
        if self.opts.project && (lmin < 0.0 || drift > 1e-12) {
            let Some(r) = project_onto_physical(&a) else {
                return Err(SolveError::Unphysical {
                    t,
                    reason: "no positive eigenvalue left to project onto".into(),
                    a,
                });
            };
            *y = r.0;
            self.report.projections += 1;
            self.report.max_trace_drift = self.report.max_trace_drift.max(drift);
            self.report.min_eigenvalue = self.report.min_eigenvalue.min(lmin);
            return Ok(());
        }
        self.report.max_trace_drift = self.report.max_trace_drift.max(drift);
        self.report.min_eigenvalue = self.report.min_eigenvalue.min(lmin);
        self.check_trace(t, drift, a)?;
        if lmin < -self.opts.eigen_tol {
            return Err(SolveError::Unphysical {
                t,
                reason: format!(
                    "minimum eigenvalue {lmin:.3e} < -{:.1e}",
                    self.opts.eigen_tol
                ),
                a,
            });
        }
        Ok(())
    }
}

fn check_outputs(output_times: &[f64]) -> Result<(), SolveError> {
    if output_times.is_empty() {
        return Err(SolveError::Settings("no output times".into()));
    }
    if output_times.iter().any(|t| !t.is_finite() || *t < 0.0) {
        return Err(SolveError::Settings(
            "output times must be finite and >= 0".into(),
        ));
    }
    if output_times.windows(2).any(|w| w[1] < w[0]) {
        return Err(SolveError::Settings(
            "output times must be non-decreasing".into(),
        ));
    }
    Ok(())
}

/// Integrates `dA/dt = rhs(t, A)` from `A(0) = a0` and returns `A` at `output_times`
/// (non-decreasing, starting at or after 0).
pub fn integrate<F>(
    mut rhs: F,
    a0: SymTensor,
    output_times: &[f64],
    opts: &IntegratorOptions,
) -> Result<Trajectory, SolveError>
where
    F: FnMut(f64, &SymTensor) -> SymTensor,
{
    check_outputs(output_times)?;
    let mut mon = Monitor {
        opts,
        report: SolveReport {
            min_eigenvalue: f64::INFINITY,
            ..Default::default()
        },
    };
    let mut y0 = a0.0;
    mon.accept(0.0, &mut y0)?;
    let mut f = |t: f64, y: &[f64; 6], rep: &mut SolveReport| -> [f64; 6] {
        rep.rhs_evaluations += 1;
        rhs(t, &SymTensor(*y)).0
    };
    let states = match opts.scheme {
        Scheme::Euler | Scheme::Rk4 => fixed_step(&mut f, y0, output_times, opts, &mut mon)?,
        Scheme::Dopri5 => dopri5(&mut f, y0, output_times, opts, &mut mon)?,
    };
    Ok(Trajectory {
        times: output_times.to_vec(),
        states: states.into_iter().map(SymTensor).collect(),
        report: mon.report,
    })
}

/// Cubic Hermite interpolation on `[t0, t0 + h]` with end values and slopes.
#[inline]
fn hermite(
    y0: &[f64; 6],
    f0: &[f64; 6],
    y1: &[f64; 6],
    f1: &[f64; 6],
    h: f64,
    th: f64,
) -> [f64; 6] {
    let h00 = (1.0 + 2.0 * th) * (1.0 - th) * (1.0 - th);
    let h10 = th * (1.0 - th) * (1.0 - th);
    let h01 = th * th * (3.0 - 2.0 * th);
    let h11 = th * th * (th - 1.0);
    let mut r = [0.0; 6];
    for i in 0..6 {
        r[i] = h00 * y0[i] + h10 * h * f0[i] + h01 * y1[i] + h11 * h * f1[i];
    }
    r
}

type Rhs<'a> = dyn FnMut(f64, &[f64; 6], &mut SolveReport) -> [f64; 6] + 'a;

fn fixed_step(
    f: &mut Rhs<'_>,
    y0: [f64; 6],
    output_times: &[f64],
    opts: &IntegratorOptions,
    mon: &mut Monitor<'_>,
) -> Result<Vec<[f64; 6]>, SolveError> {
    let dt = opts.dt;
    if !(dt.is_finite() && dt > 0.0) {
        return Err(SolveError::Settings(format!("dt must be > 0, got {dt}")));
    }
    let t_end = *output_times.last().unwrap_or(&0.0);
    let n_steps = ((t_end / dt) - 1e-9).ceil().max(0.0) as usize;
    if n_steps > opts.max_steps {
        return Err(SolveError::TooManySteps {
            t: 0.0,
            max_steps: opts.max_steps,
        });
    }
    let mut out = Vec::with_capacity(output_times.len());
    let mut next_out = 0;
    let mut t = 0.0;
    let mut y = y0;
    let mut fy = f(t, &y, &mut mon.report);
    while next_out < output_times.len() && output_times[next_out] <= 0.0 {
        out.push(y);
        next_out += 1;
    }
    for n in 0..n_steps {
        let t_new = if n + 1 == n_steps {
            t_end
        } else {
            (n + 1) as f64 * dt
        };
        let h = t_new - t;
        let mut y_new = match opts.scheme {
            Scheme::Euler => axpy(&y, h, &[(1.0, &fy)]),
            _ => {
                let k1 = fy;
                let k2 = f(
                    t + 0.5 * h,
                    &axpy(&y, 0.5 * h, &[(1.0, &k1)]),
                    &mut mon.report,
                );
                let k3 = f(
                    t + 0.5 * h,
                    &axpy(&y, 0.5 * h, &[(1.0, &k2)]),
                    &mut mon.report,
                );
                let k4 = f(t + h, &axpy(&y, h, &[(1.0, &k3)]), &mut mon.report);
                axpy(
                    &y,
                    h,
                    &[
                        (1.0 / 6.0, &k1),
                        (1.0 / 3.0, &k2),
                        (1.0 / 3.0, &k3),
                        (1.0 / 6.0, &k4),
                    ],
                )
            }
        };
        mon.accept(t_new, &mut y_new)?;
        mon.report.accepted_steps += 1;
        let f_new = f(t_new, &y_new, &mut mon.report);
        while next_out < output_times.len() && output_times[next_out] <= t_new {
            let to = output_times[next_out];
            if to >= t_new {
                out.push(y_new);
            } else {
                let mut v = hermite(&y, &fy, &y_new, &f_new, h, (to - t) / h);
                mon.accept(to, &mut v)?;
                out.push(v);
            }
            next_out += 1;
        }
        t = t_new;
        y = y_new;
        fy = f_new;
    }
    while out.len() < output_times.len() {
        out.push(y);
    }
    Ok(out)
}

// Dormand-Prince 5(4) tableau.
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
// Dense output (Hairer's CONTD5).
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

/// Hairer's weighted RMS norm of `err`, scaled by `atol + rtol max(|y|, |y_new|)`.
fn error_norm(y: &[f64; 6], y_new: &[f64; 6], err: &[f64; 6], rtol: f64, atol: f64) -> f64 {
    let mut s = 0.0;
    for i in 0..6 {
        let sc = atol + rtol * y[i].abs().max(y_new[i].abs());
        let e = err[i] / sc;
        s += e * e;
    }
    (s / 6.0).sqrt()
}

/// The same weighted RMS norm of `v`, scaled by `y` alone (for the initial step).
fn norm(v: &[f64; 6], y: &[f64; 6], rtol: f64, atol: f64) -> f64 {
    error_norm(y, y, v, rtol, atol)
}

/// Hairer's starting step (HINIT) for the 5th-order pair: an explicit Euler trial step
/// sizes `h` so that the first step's error is about `rtol`, capped at `t_end`.
fn dopri5_initial_step(
    f: &mut Rhs<'_>,
    y: &[f64; 6],
    k1: &[f64; 6],
    t_end: f64,
    (rtol, atol): (f64, f64),
    report: &mut SolveReport,
) -> f64 {
    let d0 = norm(y, y, rtol, atol);
    let d1 = norm(k1, y, rtol, atol);
    let mut h = if d0 < 1e-5 || d1 < 1e-5 {
        1e-6
    } else {
        0.01 * d0 / d1
    };
    h = h.min(t_end);
    let y1 = axpy(y, h, &[(1.0, k1)]);
    let f1 = f(h, &y1, report);
    let mut df = [0.0; 6];
    for i in 0..6 {
        df[i] = f1[i] - k1[i];
    }
    let d2 = norm(&df, y, rtol, atol) / h;
    let h1 = if d1.max(d2) <= 1e-15 {
        (h * 1e-3).max(1e-6)
    } else {
        (0.01 / d1.max(d2)).powf(0.2)
    };
    (100.0 * h).min(h1).min(t_end)
}

/// One Dormand-Prince 5(4) step from `(t, y)` of size `h`: the stage derivatives
/// `k[0..7]` (`k[0]` is the given `k1`, `k[6]` is f at `y_new`, reused by FSAL), the
/// 5th-order solution and the embedded error estimate.
struct Dopri5Step {
    k: [[f64; 6]; 7],
    y_new: [f64; 6],
    err: [f64; 6],
}

fn dopri5_step(
    f: &mut Rhs<'_>,
    t: f64,
    y: &[f64; 6],
    h: f64,
    k1: [f64; 6],
    report: &mut SolveReport,
) -> Dopri5Step {
    let k2 = f(t + C2 * h, &axpy(y, h, &[(A21, &k1)]), report);
    let k3 = f(t + C3 * h, &axpy(y, h, &[(A31, &k1), (A32, &k2)]), report);
    let k4 = f(
        t + C4 * h,
        &axpy(y, h, &[(A41, &k1), (A42, &k2), (A43, &k3)]),
        report,
    );
    let k5 = f(
        t + C5 * h,
        &axpy(y, h, &[(A51, &k1), (A52, &k2), (A53, &k3), (A54, &k4)]),
        report,
    );
    let k6 = f(
        t + h,
        &axpy(
            y,
            h,
            &[(A61, &k1), (A62, &k2), (A63, &k3), (A64, &k4), (A65, &k5)],
        ),
        report,
    );
    let y_new = axpy(
        y,
        h,
        &[(A71, &k1), (A73, &k3), (A74, &k4), (A75, &k5), (A76, &k6)],
    );
    let k7 = f(t + h, &y_new, report);
    let mut err = [0.0; 6];
    for i in 0..6 {
        err[i] = h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
    }
    Dopri5Step {
        k: [k1, k2, k3, k4, k5, k6, k7],
        y_new,
        err,
    }
}

/// Hairer's 4th-order continuous extension of an accepted step on `[t, t + h]`
/// (DOPRI5's dense output): `y(t + theta h)` from the step's stages.
struct Dopri5Dense {
    y: [f64; 6],
    r: [[f64; 6]; 4],
}

impl Dopri5Dense {
    fn new(y: &[f64; 6], step: &Dopri5Step, h: f64) -> Dopri5Dense {
        let [k1, _, k3, k4, k5, k6, k7] = &step.k;
        let mut r = [[0.0; 6]; 4];
        for i in 0..6 {
            let ydiff = step.y_new[i] - y[i];
            let bspl = h * k1[i] - ydiff;
            r[0][i] = ydiff;
            r[1][i] = bspl;
            r[2][i] = ydiff - h * k7[i] - bspl;
            r[3][i] =
                h * (D1 * k1[i] + D3 * k3[i] + D4 * k4[i] + D5 * k5[i] + D6 * k6[i] + D7 * k7[i]);
        }
        Dopri5Dense { y: *y, r }
    }

    fn at(&self, th: f64) -> [f64; 6] {
        let th1 = 1.0 - th;
        let [r2, r3, r4, r5] = &self.r;
        let mut v = [0.0; 6];
        for i in 0..6 {
            v[i] = self.y[i] + th * (r2[i] + th1 * (r3[i] + th * (r4[i] + th1 * r5[i])));
        }
        v
    }
}

/// Dormand-Prince 5(4) with Hairer's PI step-size control and dense output at
/// `output_times`; every accepted state and every interpolated output goes through the
/// monitor (trace, eigenvalues, projection).
fn dopri5(
    f: &mut Rhs<'_>,
    y0: [f64; 6],
    output_times: &[f64],
    opts: &IntegratorOptions,
    mon: &mut Monitor<'_>,
) -> Result<Vec<[f64; 6]>, SolveError> {
    let (rtol, atol) = (opts.rtol, opts.atol);
    if !(rtol > 0.0 && atol > 0.0 && rtol.is_finite() && atol.is_finite()) {
        return Err(SolveError::Settings(format!(
            "rtol and atol must be > 0, got {rtol} and {atol}"
        )));
    }
    let t_end = *output_times.last().unwrap_or(&0.0);
    let mut out = Vec::with_capacity(output_times.len());
    let mut next_out = 0;
    let mut t = 0.0;
    let mut y = y0;
    while next_out < output_times.len() && output_times[next_out] <= 0.0 {
        out.push(y);
        next_out += 1;
    }
    if t_end <= 0.0 {
        return Ok(out);
    }
    let mut k1 = f(t, &y, &mut mon.report);
    let mut h = dopri5_initial_step(f, &y, &k1, t_end, (rtol, atol), &mut mon.report);

    let mut err_old: f64 = 1e-4;
    let mut steps = 0usize;
    let mut last_rejected = false;
    while t < t_end {
        steps += 1;
        if steps > opts.max_steps {
            return Err(SolveError::TooManySteps {
                t,
                max_steps: opts.max_steps,
            });
        }
        if h < 1e-14 * t.abs().max(1.0) {
            return Err(SolveError::StepSizeUnderflow { t, h });
        }
        if t + 1.01 * h >= t_end {
            h = t_end - t;
        }
        let step = dopri5_step(f, t, &y, h, k1, &mut mon.report);
        let y_new = step.y_new;
        let e = error_norm(&y, &y_new, &step.err, rtol, atol);
        if !e.is_finite() {
            mon.report.rejected_steps += 1;
            h *= 0.1;
            last_rejected = true;
            continue;
        }
        // PI step-size control (Hairer's DOPRI5 defaults: beta = 0.04).
        let fac11 = e.powf(0.2 - 0.04 * 0.75);
        let mut fac = fac11 / err_old.powf(0.04);
        fac = (fac / 0.9).clamp(0.1, 5.0);
        if e > 1.0 {
            mon.report.rejected_steps += 1;
            h /= (fac11 / 0.9).clamp(1.0, 10.0);
            last_rejected = true;
            continue;
        }
        err_old = e.max(1e-4);
        let t_new = t + h;
        let mut y_acc = y_new;
        mon.accept(t_new, &mut y_acc)?;
        mon.report.accepted_steps += 1;
        let projected = y_acc != y_new;
        if next_out < output_times.len() && output_times[next_out] <= t_new {
            let dense = Dopri5Dense::new(&y, &step, h);
            while next_out < output_times.len() && output_times[next_out] <= t_new {
                let to = output_times[next_out];
                if to >= t_new {
                    out.push(y_acc);
                } else {
                    let mut v = dense.at((to - t) / h);
                    // The interpolant can dip below the step ends: check it too.
                    mon.accept(to, &mut v)?;
                    out.push(v);
                }
                next_out += 1;
            }
        }
        y = y_acc;
        t = t_new;
        // FSAL: k7 is f at the new point unless the state was projected.
        k1 = if projected {
            f(t, &y, &mut mon.report)
        } else {
            step.k[6]
        };
        let fac = if last_rejected { fac.max(1.0) } else { fac };
        h /= fac;
        last_rejected = false;
    }
    while out.len() < output_times.len() {
        out.push(y);
    }
    Ok(out)
}

/// Output times `0, dt, 2 dt, ..., t_end` (always including `t_end`).
pub fn output_grid(t_end: f64, interval: f64) -> Vec<f64> {
    let mut v = Vec::new();
    if interval.is_nan() || interval <= 0.0 || t_end.is_nan() || t_end <= 0.0 {
        v.push(0.0);
        if t_end > 0.0 {
            v.push(t_end);
        }
        return v;
    }
    let n = (t_end / interval - 1e-9).ceil() as usize;
    for i in 0..n {
        v.push(i as f64 * interval);
    }
    v.push(t_end);
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A linear test ODE on the trace-free part: dA/dt = -(A - I/3), exact
    /// A(t) = I/3 + (A0 - I/3) e^{-t}.
    fn relax(_t: f64, a: &SymTensor) -> SymTensor {
        SymTensor::isotropic().sub(a)
    }

    fn exact(t: f64) -> SymTensor {
        let a0 = SymTensor([1.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
        SymTensor::isotropic().add(&a0.sub(&SymTensor::isotropic()).scale((-t).exp()))
    }

    #[test]
    fn convergence_orders() {
        let a0 = SymTensor([1.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
        let times = output_grid(2.0, 0.5);
        let mut errs = vec![];
        for scheme in [Scheme::Euler, Scheme::Rk4] {
            let mut e = vec![];
            for dt in [0.02, 0.01] {
                let opts = IntegratorOptions {
                    scheme,
                    dt,
                    ..Default::default()
                };
                let tr = integrate(relax, a0, &times, &opts).unwrap();
                e.push(tr.states.last().unwrap().max_abs_diff(&exact(2.0)));
            }
            errs.push(e[0] / e[1]);
        }
        assert!((errs[0] - 2.0).abs() < 0.1, "euler ratio {}", errs[0]);
        assert!((errs[1] - 16.0).abs() < 1.0, "rk4 ratio {}", errs[1]);
    }

    #[test]
    fn dopri5_meets_tolerance_and_dense_output() {
        let a0 = SymTensor([1.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
        let times: Vec<f64> = (0..=37).map(|i| i as f64 * 0.27).collect();
        for rtol in [1e-6, 1e-9, 1e-12] {
            let opts = IntegratorOptions {
                rtol,
                atol: rtol * 1e-2,
                ..Default::default()
            };
            let tr = integrate(relax, a0, &times, &opts).unwrap();
            for (t, a) in tr.times.iter().zip(tr.states.iter()) {
                assert!(
                    a.max_abs_diff(&exact(*t)) < 50.0 * rtol,
                    "rtol {rtol} t {t}"
                );
            }
            assert_eq!(tr.states.len(), times.len());
            assert!(tr.report.max_trace_drift < 1e-14);
        }
    }

    #[test]
    fn unphysical_state_stops_with_time_and_values() {
        // Drives A11 negative: dA/dt = -2 e1e1 + 2 e2e2 (trace-free).
        let rhs = |_t: f64, _a: &SymTensor| SymTensor([-2.0, 0.0, 0.0, 2.0, 0.0, 0.0]);
        let a0 = SymTensor([1.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
        let opts = IntegratorOptions {
            scheme: Scheme::Euler,
            dt: 0.01,
            ..Default::default()
        };
        let err = integrate(rhs, a0, &[0.0, 1.0], &opts).unwrap_err();
        match &err {
            SolveError::Unphysical { t, .. } => assert!((*t - 0.51).abs() < 1e-9, "{t}"),
            other => panic!("{other}"),
        }
        assert!(err.to_string().contains("t = 0.51"));
        // With projection it runs through and counts.
        let opts = IntegratorOptions {
            project: true,
            ..opts
        };
        let tr = integrate(rhs, a0, &[0.0, 1.0], &opts).unwrap();
        assert!(tr.report.projections > 0);
        let last = tr.states.last().unwrap();
        assert!((last.trace() - 1.0).abs() < 1e-14 && last.min_eigenvalue() >= -1e-15);
    }

    #[test]
    fn nan_rhs_is_reported_not_written() {
        let rhs = |_t: f64, _a: &SymTensor| SymTensor([f64::NAN; 6]);
        let a0 = SymTensor::isotropic();
        for scheme in [Scheme::Euler, Scheme::Rk4] {
            let opts = IntegratorOptions {
                scheme,
                ..Default::default()
            };
            assert!(matches!(
                integrate(rhs, a0, &[0.0, 1.0], &opts),
                Err(SolveError::Unphysical { .. })
            ));
        }
        let opts = IntegratorOptions::default();
        assert!(integrate(rhs, a0, &[0.0, 1.0], &opts).is_err());
    }

    #[test]
    fn settings_are_checked() {
        let a0 = SymTensor::isotropic();
        let bad_dt = IntegratorOptions {
            scheme: Scheme::Euler,
            dt: 0.0,
            ..Default::default()
        };
        assert!(integrate(relax, a0, &[0.0, 1.0], &bad_dt).is_err());
        assert!(integrate(relax, a0, &[1.0, 0.5], &IntegratorOptions::default()).is_err());
        assert!(integrate(relax, a0, &[], &IntegratorOptions::default()).is_err());
    }

    #[test]
    fn output_grid_includes_ends() {
        assert_eq!(output_grid(1.0, 0.25), vec![0.0, 0.25, 0.5, 0.75, 1.0]);
        assert_eq!(output_grid(1.0, 0.3).last(), Some(&1.0));
        assert_eq!(output_grid(1.0, 0.3).len(), 5);
    }
}
