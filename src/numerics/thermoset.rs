//! Thermoset matrix models of the non-isothermal, curing filling simulation (paper Sect.
//! 3.3.2): the Castro-Macosko viscosity of the curing matrix and the Kamal-Sourour cure
//! kinetics.
//!
//! These are the reference implementations of the plugin's C++ code
//! (`of-plugin/viscosityModels/castroMacosko/` and the `thermosetEnergy` function object);
//! the expressions are evaluated in the same order so that the two agree to roundoff
//! (`tests/plugin_thermal.rs`).
//!
//! Units: SI throughout. Temperatures in K, shear rate in 1/s, viscosities in Pa s
//! (dynamic), stresses in Pa, activation energies in J/mol, heat of reaction in J/kg.

/// Universal gas constant [J/(mol K)] (CODATA 2018, exact).
pub const GAS_CONSTANT: f64 = 8.314462618;

/// An invalid model parameter: which model, which parameter, its value and the rule.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ThermosetError {
    #[error("{model}: parameter '{name}' = {value} is invalid: {rule}")]
    InvalidParameter {
        model: &'static str,
        name: &'static str,
        value: f64,
        rule: &'static str,
    },
}

fn check(
    model: &'static str,
    name: &'static str,
    value: f64,
    ok: bool,
    rule: &'static str,
) -> Result<(), ThermosetError> {
    if ok && value.is_finite() {
        Ok(())
    } else {
        Err(ThermosetError::InvalidParameter {
            model,
            name,
            value,
            rule,
        })
    }
}

/// Castro-Macosko viscosity of a curing thermoset:
///
/// ```text
/// eta = eta0(T) / (1 + (eta0(T) gamma_dot / tau_star)^(1-n)) * (alpha_gel / (alpha_gel - cure))^(C1 + C2 cure)
/// eta0(T) = B exp(Tb / T)
/// ```
///
/// a Cross-WLF-like shear thinning (`n` the power-law index, `tau_star` the transition
/// stress) times the divergence of the viscosity at the gel point `alpha_gel`.
///
/// **Gelation, numerically:** the cure factor diverges as `cure -> alpha_gel`, which no
/// flow solver can take. The viscosity is therefore capped at `eta_max`: `eta =
/// min(eta, eta_max)`, and `eta = eta_max` for `cure >= alpha_gel` (where the formula has
/// no real value) and where `eta0` overflows. A gelled region then flows like a very
/// viscous fluid instead of freezing; `eta_max` should be several decades above the
/// processing viscosity, so that gelled melt practically stops, but not so high that the
/// momentum matrix becomes ill-conditioned.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CastroMacosko {
    /// `B` \[Pa s\], pre-factor of the zero-shear viscosity, > 0.
    pub b: f64,
    /// `Tb` \[K\], temperature sensitivity of the zero-shear viscosity (finite).
    pub tb: f64,
    /// Power-law index `n`, in [0, 1).
    pub n: f64,
    /// Transition shear stress `tau*` \[Pa\], > 0.
    pub tau_star: f64,
    /// Degree of cure at the gel point, in (0, 1].
    pub alpha_gel: f64,
    /// Exponent constant `C1` (finite).
    pub c1: f64,
    /// Exponent constant `C2` (finite).
    pub c2: f64,
    /// Cap of the viscosity \[Pa s\] (the numerical treatment of gelation), > 0.
    pub eta_max: f64,
}

impl CastroMacosko {
    /// Checks every parameter (finite and within the range given at the field).
    pub fn validate(&self) -> Result<(), ThermosetError> {
        const M: &str = "Castro-Macosko";
        check(M, "B", self.b, self.b > 0.0, "must be > 0")?;
        check(M, "Tb", self.tb, true, "must be finite")?;
        check(
            M,
            "n",
            self.n,
            (0.0..1.0).contains(&self.n),
            "must be in [0, 1)",
        )?;
        check(
            M,
            "tau_star",
            self.tau_star,
            self.tau_star > 0.0,
            "must be > 0",
        )?;
        check(
            M,
            "alpha_gel",
            self.alpha_gel,
            self.alpha_gel > 0.0 && self.alpha_gel <= 1.0,
            "must be in (0, 1]",
        )?;
        check(M, "C1", self.c1, true, "must be finite")?;
        check(M, "C2", self.c2, true, "must be finite")?;
        check(
            M,
            "eta_max",
            self.eta_max,
            self.eta_max > 0.0,
            "must be > 0",
        )?;
        Ok(())
    }

    /// Zero-shear viscosity of the uncured matrix, `eta0 = B exp(Tb / T)` \[Pa s\].
    pub fn eta0(&self, t: f64) -> f64 {
        self.b * (self.tb / t).exp()
    }

    /// Viscosity \[Pa s\] at temperature `t` \[K\] (> 0), shear rate `gamma_dot` \[1/s\] (>= 0)
    /// and degree of cure `cure`, capped at `eta_max` (see the type's documentation).
    pub fn eta(&self, t: f64, gamma_dot: f64, cure: f64) -> f64 {
        if cure >= self.alpha_gel {
            return self.eta_max;
        }
        let eta0 = self.eta0(t);
        if !eta0.is_finite() {
            return self.eta_max;
        }
        let shear = eta0 / (1.0 + (eta0 * gamma_dot / self.tau_star).powf(1.0 - self.n));
        let cure_factor = (self.alpha_gel / (self.alpha_gel - cure)).powf(self.c1 + self.c2 * cure);
        (shear * cure_factor).min(self.eta_max)
    }
}

/// Kamal-Sourour cure kinetics (autocatalytic):
///
/// ```text
/// d cure/dt = R(T, cure) = (k1 + k2 cure^m) (1 - cure)^n,   ki = Ai exp(-Ei / (R_gas T))
/// ```
///
/// with the released heat `heat_of_reaction * R` per unit mass [W/kg]. The rate is 0 for
/// `cure >= 1` (fully cured), and a negative `cure` (a roundoff undershoot of a
/// transported field) is taken as 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KamalSourour {
    /// `A1` \[1/s\], >= 0.
    pub a1: f64,
    /// `E1` [J/mol], >= 0.
    pub e1: f64,
    /// `A2` \[1/s\], >= 0.
    pub a2: f64,
    /// `E2` [J/mol], >= 0.
    pub e2: f64,
    /// Autocatalytic exponent `m`, >= 0.
    pub m: f64,
    /// Reaction order `n`, >= 0.
    pub n: f64,
    /// Total heat of reaction \[J/kg\], >= 0 (exothermic).
    pub heat_of_reaction: f64,
}

impl KamalSourour {
    /// Checks every parameter (finite, non-negative).
    pub fn validate(&self) -> Result<(), ThermosetError> {
        const M: &str = "Kamal-Sourour";
        for (name, v) in [
            ("A1", self.a1),
            ("E1", self.e1),
            ("A2", self.a2),
            ("E2", self.e2),
            ("m", self.m),
            ("n", self.n),
            ("heat_of_reaction", self.heat_of_reaction),
        ] {
            check(M, name, v, v >= 0.0, "must be >= 0")?;
        }
        Ok(())
    }

    /// Rate constants `(k1, k2)` \[1/s\] at temperature `t` \[K\].
    pub fn k(&self, t: f64) -> (f64, f64) {
        (
            self.a1 * (-self.e1 / (GAS_CONSTANT * t)).exp(),
            self.a2 * (-self.e2 / (GAS_CONSTANT * t)).exp(),
        )
    }

    /// Cure rate `d cure/dt` \[1/s\] at temperature `t` \[K\] (> 0) and degree of cure `cure`.
    pub fn rate(&self, t: f64, cure: f64) -> f64 {
        let c = cure.max(0.0);
        if c >= 1.0 {
            return 0.0;
        }
        let (k1, k2) = self.k(t);
        (k1 + k2 * c.powf(self.m)) * (1.0 - c).powf(self.n)
    }

    /// Heat release per unit mass [W/kg], `heat_of_reaction * rate`.
    pub fn heat_rate(&self, t: f64, cure: f64) -> f64 {
        self.heat_of_reaction * self.rate(t, cure)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cm() -> CastroMacosko {
        CastroMacosko {
            b: 1.0e-6,
            tb: 8000.0,
            n: 0.3,
            tau_star: 5.0e4,
            alpha_gel: 0.3,
            c1: 1.5,
            c2: 1.0,
            eta_max: 1.0e7,
        }
    }

    fn ks() -> KamalSourour {
        KamalSourour {
            a1: 1.0e5,
            e1: 8.0e4,
            a2: 1.0e6,
            e2: 7.5e4,
            m: 1.0,
            n: 1.5,
            heat_of_reaction: 1.0e5,
        }
    }

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    #[test]
    fn castro_macosko_hand_computed() {
        // Hand computation at T = 400 K, gd = 10 1/s, cure = 0.1:
        // eta0 = 1e-6 exp(20) = 485.165195409790 Pa s
        // eta0 gd / tau* = 0.0970330390819580; ^0.7 = exp(0.7 ln 0.097033039) =
        //   exp(0.7 * -2.332704) = 0.195364
        // shear part = 485.165195 / 1.195364 = 405.872
        // cure factor = (0.3/0.2)^(1.5 + 0.1) = 1.5^1.6 = exp(1.6 * 0.405465108) = 1.913137
        // eta = 405.872 * 1.913137 = 776.49 Pa s
        let m = cm();
        let eta0 = 485.165_195_409_790_3;
        assert!(rel(m.eta0(400.0), eta0) < 1e-14);
        let x: f64 = (eta0 * 10.0 / 5.0e4_f64).ln() * 0.7;
        let shear = eta0 / (1.0 + x.exp());
        assert!(rel(shear, 405.872) < 1e-5, "{shear}");
        let factor = (1.6 * 1.5_f64.ln()).exp();
        assert!(rel(factor, 1.913137) < 1e-6, "{factor}");
        let eta = m.eta(400.0, 10.0, 0.1);
        assert!(rel(eta, shear * factor) < 1e-14, "{eta}");
        assert!(rel(eta, 776.49) < 1e-5, "{eta}");
    }

    #[test]
    fn castro_macosko_limits() {
        let m = cm();
        for &t in &[350.0, 400.0, 450.0] {
            let eta0 = m.eta0(t);
            // gamma_dot -> 0: eta0 times the cure factor
            for &c in &[0.0, 0.1, 0.25] {
                let factor = (m.alpha_gel / (m.alpha_gel - c)).powf(m.c1 + m.c2 * c);
                assert!(rel(m.eta(t, 0.0, c), eta0 * factor) < 1e-15);
                assert!(rel(m.eta(t, 1e-12, c), eta0 * factor) < 1e-6);
            }
            // cure = 0: no cure factor (exactly)
            for &gd in &[0.0, 1.0, 1e3] {
                let shear = eta0 / (1.0 + (eta0 * gd / m.tau_star).powf(1.0 - m.n));
                assert_eq!(m.eta(t, gd, 0.0), shear);
            }
            // shear thinning: decreasing in the shear rate, and for n > 0 the power law
            // eta ~ gd^(n-1) at high rates
            let (e1, e2) = (m.eta(t, 1e6, 0.0), m.eta(t, 1e7, 0.0));
            assert!(e2 < e1);
            assert!(rel(e2 / e1, 10f64.powf(m.n - 1.0)) < 1e-2);
        }
        // decreasing in T, increasing in cure
        assert!(m.eta(400.0, 1.0, 0.1) > m.eta(420.0, 1.0, 0.1));
        assert!(m.eta(400.0, 1.0, 0.2) > m.eta(400.0, 1.0, 0.1));
    }

    #[test]
    fn castro_macosko_gelation_cap() {
        let m = cm();
        assert_eq!(m.eta(400.0, 1.0, 0.3), m.eta_max);
        assert_eq!(m.eta(400.0, 1.0, 0.9), m.eta_max);
        assert_eq!(m.eta(400.0, 1.0, 1.0), m.eta_max);
        // just below the gel point the formula exceeds the cap
        assert_eq!(m.eta(400.0, 1.0, 0.3 - 1e-9), m.eta_max);
        // overflow of eta0 (T -> 0)
        assert_eq!(m.eta(1e-3, 1.0, 0.0), m.eta_max);
        // below the cap it is not touched
        assert!(m.eta(400.0, 1.0, 0.1) < m.eta_max);
    }

    #[test]
    fn kamal_sourour_hand_computed() {
        // T = 450 K: R T = 3741.50818 J/mol
        // k1 = 1e5 exp(-8e4/3741.50818) = 1e5 exp(-21.381752) = 5.1763e-5 1/s
        // k2 = 1e6 exp(-7.5e4/3741.50818) = 1e6 exp(-20.045393) = 1.96968e-3 1/s
        // rate(0.2) = (k1 + 0.2 k2) 0.8^1.5 = (5.1763e-5 + 3.93937e-4) 0.715542 = 3.18917e-4
        let k = ks();
        let rt = GAS_CONSTANT * 450.0;
        assert!(rel(rt, 3741.5081781) < 1e-10);
        let (k1, k2) = k.k(450.0);
        assert!(rel(k1, 1e5 * (-21.381_752_f64).exp()) < 1e-6, "{k1}");
        assert!(rel(k2, 1e6 * (-20.045_393_f64).exp()) < 1e-6, "{k2}");
        assert!(rel(k1, 5.1763e-5) < 1e-4, "{k1}");
        assert!(rel(k2, 1.96968e-3) < 1e-5, "{k2}");
        let r = k.rate(450.0, 0.2);
        assert!(rel(r, (k1 + 0.2 * k2) * 0.8f64.powf(1.5)) < 1e-15);
        assert!(rel(r, 3.18917e-4) < 1e-5, "{r}");
        assert!(rel(k.heat_rate(450.0, 0.2), 1e5 * r) < 1e-15);
        // cure = 0: only the non-catalytic k1 (m > 0)
        assert_eq!(k.rate(450.0, 0.0), k1);
    }

    #[test]
    fn kamal_sourour_limits() {
        let k = ks();
        for &t in &[300.0, 400.0, 500.0] {
            assert_eq!(k.rate(t, 1.0), 0.0);
            assert_eq!(k.rate(t, 1.2), 0.0);
            assert_eq!(k.rate(t, -1e-12), k.rate(t, 0.0));
            assert!(k.rate(t, 0.999_999) > 0.0);
        }
        // monotone in T at every cure
        for &c in &[0.0, 0.1, 0.5, 0.9, 0.999] {
            let mut last = 0.0;
            for i in 0..50 {
                let r = k.rate(300.0 + 5.0 * i as f64, c);
                assert!(r > last, "c {c}, step {i}: {r} <= {last}");
                last = r;
            }
        }
    }

    #[test]
    fn validation() {
        assert!(cm().validate().is_ok());
        assert!(ks().validate().is_ok());
        let bad = [
            CastroMacosko { b: 0.0, ..cm() },
            CastroMacosko { n: 1.0, ..cm() },
            CastroMacosko { n: -0.1, ..cm() },
            CastroMacosko {
                tau_star: -1.0,
                ..cm()
            },
            CastroMacosko {
                alpha_gel: 0.0,
                ..cm()
            },
            CastroMacosko {
                alpha_gel: 1.1,
                ..cm()
            },
            CastroMacosko {
                c1: f64::NAN,
                ..cm()
            },
            CastroMacosko {
                tb: f64::INFINITY,
                ..cm()
            },
            CastroMacosko {
                eta_max: 0.0,
                ..cm()
            },
        ];
        for m in bad {
            assert!(m.validate().is_err(), "{m:?}");
        }
        let e = CastroMacosko { n: 1.0, ..cm() }.validate().unwrap_err();
        assert_eq!(
            e.to_string(),
            "Castro-Macosko: parameter 'n' = 1 is invalid: must be in [0, 1)"
        );
        let bad = [
            KamalSourour { a1: -1.0, ..ks() },
            KamalSourour {
                e2: f64::NAN,
                ..ks()
            },
            KamalSourour { m: -1.0, ..ks() },
            KamalSourour {
                heat_of_reaction: -1.0,
                ..ks()
            },
        ];
        for k in bad {
            assert!(k.validate().is_err(), "{k:?}");
        }
    }
}
