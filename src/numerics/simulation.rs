//! An orientation problem in a homogeneous flow: model, closure, velocity gradient and
//! initial state, solved by one of the [`crate::numerics::integrate`] schemes.

use crate::numerics::closure::{Closure, ClosureKind};
use crate::numerics::integrate::{integrate, IntegratorOptions, SolveError, Trajectory};
use crate::numerics::kinematics::VelocityGradient;
use crate::numerics::model::{ModelError, ModelSpec, OrientationModel};
use crate::numerics::tensor::SymTensor;

/// Tolerance of the checks on a user-given initial state.
pub const A0_TOL: f64 = 1e-6;

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ProblemError {
    #[error(transparent)]
    Model(#[from] ModelError),
    #[error("initial orientation A0: {0}")]
    InitialState(String),
    #[error(transparent)]
    Solve(#[from] SolveError),
}

/// Checks that `a` is an orientation tensor: finite, trace 1 and positive semi-definite
/// (within [`A0_TOL`]).
pub fn check_orientation_tensor(a: &SymTensor) -> Result<(), String> {
    if !a.is_finite() {
        return Err("a component is not finite".into());
    }
    let tr = a.trace();
    if (tr - 1.0).abs() > A0_TOL {
        return Err(format!("trace is {tr}, must be 1 (A11 + A22 + A33)"));
    }
    let lmin = a.min_eigenvalue();
    if lmin < -A0_TOL {
        return Err(format!(
            "not positive semi-definite (minimum eigenvalue {lmin:.3e})"
        ));
    }
    Ok(())
}

/// A model, a closure, a constant velocity gradient and `A(0)`.
pub struct OrientationProblem {
    pub spec: ModelSpec,
    pub closure_kind: ClosureKind,
    pub flow: VelocityGradient,
    pub a0: SymTensor,
    model: Box<dyn OrientationModel>,
    closure: Box<dyn Closure>,
}

impl OrientationProblem {
    pub fn new(
        spec: ModelSpec,
        closure_kind: ClosureKind,
        flow: VelocityGradient,
        a0: SymTensor,
    ) -> Result<Self, ProblemError> {
        check_orientation_tensor(&a0).map_err(ProblemError::InitialState)?;
        Ok(OrientationProblem {
            model: spec.build()?,
            closure: closure_kind.build(),
            spec,
            closure_kind,
            flow,
            a0,
        })
    }

    /// `DA/Dt` at `a`.
    pub fn rate(&self, a: &SymTensor) -> SymTensor {
        self.model.rate(a, &self.flow, self.closure.as_ref())
    }

    /// Solves and returns `A` at `output_times`.
    pub fn solve(
        &self,
        output_times: &[f64],
        opts: &IntegratorOptions,
    ) -> Result<Trajectory, ProblemError> {
        let flow = self.flow;
        let model = self.model.as_ref();
        let closure = self.closure.as_ref();
        Ok(integrate(
            |_t, a| model.rate(a, &flow, closure),
            self.a0,
            output_times,
            opts,
        )?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn initial_state_checks() {
        assert!(check_orientation_tensor(&SymTensor::isotropic()).is_ok());
        assert!(check_orientation_tensor(&SymTensor([0.5, 0.0, 0.0, 0.0, 0.0, 0.0])).is_err());
        assert!(check_orientation_tensor(&SymTensor([1.2, 0.0, 0.0, -0.2, 0.0, 0.0])).is_err());
        assert!(check_orientation_tensor(&SymTensor([0.5, 0.6, 0.0, 0.5, 0.0, 0.0])).is_err());
        assert!(check_orientation_tensor(&SymTensor([f64::NAN, 0.0, 0.0, 0.5, 0.0, 0.5])).is_err());
    }
}
