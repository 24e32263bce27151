//! The one interface of the fit's optimizers: a [`Stage`] takes starting points
//! ([`Start`]) and returns the candidates it found, best first. The genetic algorithm
//! ([`GeneticAlgorithm`](super::ga::GeneticAlgorithm)), Nelder-Mead
//! ([`NelderMead`](super::nm::NelderMead)) and Levenberg-Marquardt
//! ([`LevenbergMarquardt`](super::lm::LevenbergMarquardt)) are stages; the driver runs a
//! global and a local one alike
//! ([`crate::numerics::fit::driver`]), with the settings of the budget
//! ([`crate::numerics::fit::BudgetSettings::global_stage`],
//! [`crate::numerics::fit::BudgetSettings::local_stage`]).
//!
//! Each stage keeps its own coordinates: the GA and Nelder-Mead search the unit cube,
//! Levenberg-Marquardt the scaled physical parameters. The two do not round-trip to the
//! last bit (`decode(encode(x))` is `x` within roundoff), so a starting point stays in the
//! form it was found in ([`Point`]) and only the stage that needs the other one converts
//! it; a fit's results do not depend on the interface.

use crate::numerics::fit::objective::Objective;
use crate::numerics::fit::FitError;

/// A point in the unit cube and its cost: what every stage returns.
#[derive(Debug, Clone, PartialEq)]
pub struct Candidate {
    pub z: Vec<f64>,
    pub cost: f64,
}

/// A point as it was found: in the unit cube (a GA candidate) or as physical parameters
/// (a nested model's optimum).
#[derive(Debug, Clone, PartialEq)]
pub enum Point {
    Cube(Vec<f64>),
    Physical(Vec<f64>),
}

impl Point {
    /// Unit-cube coordinates.
    pub fn z(&self, obj: &Objective<'_>) -> Vec<f64> {
        match self {
            Point::Cube(z) => z.clone(),
            Point::Physical(x) => obj.encode(x),
        }
    }

    /// Physical parameters.
    pub fn x(&self, obj: &Objective<'_>) -> Vec<f64> {
        match self {
            Point::Cube(z) => obj.decode(z),
            Point::Physical(x) => x.clone(),
        }
    }
}

/// A starting point of a stage and, when the caller has it, its cost under the stage's
/// objective (a stage that needs the cost evaluates it otherwise).
#[derive(Debug, Clone, PartialEq)]
pub struct Start {
    pub point: Point,
    pub cost: Option<f64>,
}

impl Start {
    /// A unit-cube point of unknown cost.
    pub fn cube(z: Vec<f64>) -> Start {
        Start {
            point: Point::Cube(z),
            cost: None,
        }
    }

    /// Physical parameters of unknown cost.
    pub fn physical(x: Vec<f64>) -> Start {
        Start {
            point: Point::Physical(x),
            cost: None,
        }
    }

    /// A candidate of the stage's objective (its cost known).
    pub fn candidate(c: &Candidate) -> Start {
        Start {
            point: Point::Cube(c.z.clone()),
            cost: Some(c.cost),
        }
    }
}

/// One stage of a fit's search.
pub trait Stage {
    /// The stage's name (the label of its progress bar).
    fn name(&self) -> &'static str;

    /// About how many objective evaluations [`Stage::run`] takes from `starts` starting
    /// points of a model with `dim` parameters (the length of its progress bar).
    fn planned(&self, dim: usize, starts: usize) -> u64;

    /// Searches `obj` from `starts`. Returns the candidates found (unit-cube coordinates,
    /// costs under `obj`), best first, the best never worse than the best start the stage
    /// used; empty when it used none (every start invalid).
    fn run(&self, obj: &Objective<'_>, starts: &[Start]) -> Result<Vec<Candidate>, FitError>;
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numerics::closure::ClosureKind;
    use crate::numerics::fit::objective::{default_integrator, FitSetup, NoProgress, Target};
    use crate::numerics::fit::{GeneticAlgorithm, LevenbergMarquardt, NelderMead};
    use crate::numerics::kinematics::VelocityGradient;
    use crate::numerics::model::{ModelKind, ModelSpec};
    use crate::numerics::tensor::SymTensor;

    /// FT data made by FT itself (C_I = 0.01, 0 to 20 s).
    fn ft_target(setup: &FitSetup) -> Target {
        let times: Vec<f64> = (0..=40).map(|i| 0.5 * i as f64).collect();
        let a0 = SymTensor([1.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
        let mut target = Target {
            label: "ft".into(),
            t0: 0.0,
            times,
            data: Vec::new(),
            a0,
        };
        let spec = ModelSpec {
            ci: 0.01,
            ..ModelSpec::new(ModelKind::FolgarTucker, setup.aspect_ratio)
        };
        let obj = Objective::new(ModelKind::FolgarTucker, setup, &target, &NoProgress).unwrap();
        let data = obj.trajectory(&spec).unwrap();
        target.data = data;
        target
    }

    #[test]
    fn every_stage_improves_on_its_start_through_the_one_interface() {
        let setup = FitSetup {
            aspect_ratio: 10.0,
            closure: ClosureKind::Ibof5,
            flow: VelocityGradient::simple_shear(1.0),
            integrator: default_integrator(),
        };
        let target = ft_target(&setup);
        let obj = Objective::new(ModelKind::FolgarTucker, &setup, &target, &NoProgress).unwrap();
        let x0 = vec![0.003];
        let start_cost = obj.cost(&x0);
        let stages: [Box<dyn Stage>; 3] = [
            Box::new(GeneticAlgorithm {
                population: 6,
                generations: 3,
                seed: 5,
            }),
            Box::new(NelderMead {
                step: 0.05,
                max_iters: 40,
                restarts: 1,
                refine: 1,
            }),
            Box::new(LevenbergMarquardt { max_iters: 20 }),
        ];
        for stage in &stages {
            let found = stage.run(&obj, &[Start::physical(x0.clone())]).unwrap();
            assert!(!found.is_empty(), "{}", stage.name());
            assert!(found.windows(2).all(|w| w[0].cost <= w[1].cost));
            assert!(found[0].cost < start_cost, "{}: {found:?}", stage.name());
            assert!(stage.planned(1, 1) > 0);
        }
        // The local stages find C_I itself.
        for stage in &stages[1..] {
            let best = &stage.run(&obj, &[Start::physical(x0.clone())]).unwrap()[0];
            let ci = obj.decode(&best.z)[0];
            assert!((ci / 0.01 - 1.0).abs() < 1e-3, "{}: C_I {ci}", stage.name());
        }
        // Nelder-Mead drops a start of unknown cost outside the cube and evaluates the
        // others; one with a known cost is refined whatever it is.
        let nm = &stages[1];
        assert!(nm.run(&obj, &[Start::cube(vec![1.5])]).unwrap().is_empty());
        let given = Candidate {
            z: vec![1.5],
            cost: obj.cost_z(&[1.5]),
        };
        assert!(!nm
            .run(&obj, &[Start::candidate(&given)])
            .unwrap()
            .is_empty());
    }
}
