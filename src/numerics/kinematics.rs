//! Flow kinematics: the velocity gradient and what the orientation models need from it.
//!
//! Convention (the same in the CLI, the TOML files and the OpenFOAM plugin):
//! `L_ij = du_i/dx_j`, `D = (L + L^T)/2`, `W = (L - L^T)/2`, scalar shear rate
//! `gd = sqrt(2 D:D)`. With this `W` the Jeffery rotation term is `W.A - A.W`; the paper's
//! eq. 12 writes `-(W A - A W)` because it uses Tucker's opposite-sign vorticity.
//!
//! The paper's simple shear `u2 = G x1` (flow along x2, gradient along x1) is `L21 = G`.
//! Note that OpenFOAM's `fvc::grad(U)` is `(grad U)_ij = du_j/dx_i`, i.e. `L^T`.

use crate::numerics::tensor::SymTensor;
use nalgebra::Matrix3;
use std::fmt;
use std::str::FromStr;

/// Tolerance of the incompressibility check `|tr L| <= TRACE_TOL * max(|L_ij|)`.
pub const TRACE_TOL: f64 = 1e-9;

/// A constant velocity gradient `L_ij = du_i/dx_j` and its derived quantities.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VelocityGradient {
    l: Matrix3<f64>,
    d: SymTensor,
    w: Matrix3<f64>,
    shear_rate: f64,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum KinematicsError {
    #[error("velocity gradient: expected 'L11,L12,L13;L21,L22,L23;L31,L32,L33' (3 rows of 3 numbers separated by ';' and ','), got '{0}'")]
    Format(String),
    #[error("velocity gradient: '{value}' (row {row}, column {col}) is not a number")]
    Number {
        value: String,
        row: usize,
        col: usize,
    },
    #[error("velocity gradient: component L{row}{col} = {value} is not finite")]
    NotFinite { value: f64, row: usize, col: usize },
    #[error("velocity gradient is not traceless (tr L = {trace:e}): the flow is not incompressible. Orientation models assume tr L = 0; allow it explicitly if intended")]
    NotTraceless { trace: f64 },
}

impl VelocityGradient {
    /// From the full matrix `L_ij = du_i/dx_j`.
    pub fn new(l: Matrix3<f64>) -> Self {
        let d = SymTensor::from_matrix_sym(&l);
        let w = 0.5 * (l - l.transpose());
        let shear_rate = (2.0 * d.ddot(&d)).sqrt();
        VelocityGradient {
            l,
            d,
            w,
            shear_rate,
        }
    }

    /// Simple shear `u2 = G x1`, i.e. `L21 = G` (the paper's case).
    pub fn simple_shear(g: f64) -> Self {
        let mut l = Matrix3::zeros();
        l[(1, 0)] = g;
        Self::new(l)
    }

    /// From row-major components.
    pub fn from_rows(rows: [[f64; 3]; 3]) -> Self {
        Self::new(Matrix3::from_fn(|i, j| rows[i][j]))
    }

    /// Rejects a velocity gradient that is not traceless (relative to its size).
    pub fn check_traceless(&self) -> Result<(), KinematicsError> {
        let trace = self.l.trace();
        let size = self.l.amax();
        if trace.abs() > TRACE_TOL * size.max(f64::MIN_POSITIVE) && trace != 0.0 {
            return Err(KinematicsError::NotTraceless { trace });
        }
        Ok(())
    }

    pub fn l(&self) -> &Matrix3<f64> {
        &self.l
    }

    /// Rate of deformation `D = (L + L^T)/2`.
    pub fn d(&self) -> &SymTensor {
        &self.d
    }

    /// Spin `W = (L - L^T)/2`.
    pub fn w(&self) -> &Matrix3<f64> {
        &self.w
    }

    /// Scalar shear rate `gd = sqrt(2 D:D)`.
    pub fn shear_rate(&self) -> f64 {
        self.shear_rate
    }

    pub fn rows(&self) -> [[f64; 3]; 3] {
        [0, 1, 2].map(|i| [0, 1, 2].map(|j| self.l[(i, j)]))
    }
}

impl fmt::Display for VelocityGradient {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let r = self.rows();
        write!(
            f,
            "{},{},{};{},{},{};{},{},{}",
            r[0][0], r[0][1], r[0][2], r[1][0], r[1][1], r[1][2], r[2][0], r[2][1], r[2][2]
        )
    }
}

impl FromStr for VelocityGradient {
    type Err = KinematicsError;

    /// Parses `'L11,L12,L13;L21,L22,L23;L31,L32,L33'` (rows separated by `;`).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let rows: Vec<&str> = s.split(';').collect();
        if rows.len() != 3 {
            return Err(KinematicsError::Format(s.to_string()));
        }
        let mut m = [[0.0; 3]; 3];
        for (i, row) in rows.iter().enumerate() {
            let cols: Vec<&str> = row.split(',').collect();
            if cols.len() != 3 {
                return Err(KinematicsError::Format(s.to_string()));
            }
            for (j, c) in cols.iter().enumerate() {
                let v: f64 = c.trim().parse().map_err(|_| KinematicsError::Number {
                    value: c.trim().to_string(),
                    row: i + 1,
                    col: j + 1,
                })?;
                if !v.is_finite() {
                    return Err(KinematicsError::NotFinite {
                        value: v,
                        row: i + 1,
                        col: j + 1,
                    });
                }
                m[i][j] = v;
            }
        }
        Ok(Self::from_rows(m))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn simple_shear_has_unit_shear_rate() {
        let k = VelocityGradient::simple_shear(1.0);
        assert!((k.shear_rate() - 1.0).abs() < 1e-15);
        assert_eq!(k.d().get(0, 1), 0.5);
        // W21 = +G/2: the spin turns x1 towards x2.
        assert_eq!(k.w()[(1, 0)], 0.5);
        assert_eq!(k.w()[(0, 1)], -0.5);
        k.check_traceless().unwrap();
    }

    #[test]
    fn parse_and_display_round_trip() {
        let k: VelocityGradient = "0,0,0; 2.5,0,0; 0,0,0".parse().unwrap();
        assert_eq!(k, VelocityGradient::simple_shear(2.5));
        let again: VelocityGradient = k.to_string().parse().unwrap();
        assert_eq!(again, k);
    }

    #[test]
    fn parse_errors_name_the_problem() {
        assert!(matches!(
            "1,2,3;4,5,6".parse::<VelocityGradient>(),
            Err(KinematicsError::Format(_))
        ));
        assert!(matches!(
            "0,0,0;x,0,0;0,0,0".parse::<VelocityGradient>(),
            Err(KinematicsError::Number { row: 2, col: 1, .. })
        ));
        assert!(matches!(
            "0,0,0;inf,0,0;0,0,0".parse::<VelocityGradient>(),
            Err(KinematicsError::NotFinite { .. })
        ));
    }

    #[test]
    fn compressible_flow_is_flagged() {
        let k: VelocityGradient = "1,0,0;0,0,0;0,0,0".parse().unwrap();
        assert!(k.check_traceless().is_err());
        let e: VelocityGradient = "1,0,0;0,-0.5,0;0,0,-0.5".parse().unwrap();
        e.check_traceless().unwrap();
        assert!((e.shear_rate() - 3f64.sqrt()).abs() < 1e-14);
    }
}
