//! The optimizer pair of a fit ([`Optimizer`]) and its effort ([`Budget`]), resolved into
//! the population, generation and iteration counts of one model's fit ([`BudgetSettings`]),
//! and from those the optimizer stages ([`BudgetSettings::global_stage`],
//! [`BudgetSettings::local_stage`], [`BudgetSettings::realization_stages`]).

use crate::numerics::fit::ga::GeneticAlgorithm;
use crate::numerics::fit::lm::LevenbergMarquardt;
use crate::numerics::fit::nm::NelderMead;
use crate::numerics::fit::stage::Stage;
use crate::numerics::model::ModelKind;
use std::fmt;
use std::str::FromStr;

/// Which global + local optimizer pair a fit uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Optimizer {
    /// The paper's method (Sect. 2.3): a genetic algorithm, then Nelder-Mead.
    GaNm,
    /// A smaller genetic algorithm, then Levenberg-Marquardt on the residual vector
    /// ([`crate::numerics::fit::lm`]): the same or lower MSE6 with about a tenth of the evaluations
    /// (docs/fit.md).
    #[default]
    GaLm,
}

impl Optimizer {
    pub fn name(self) -> &'static str {
        match self {
            Optimizer::GaNm => "ga-nm",
            Optimizer::GaLm => "ga-lm",
        }
    }
}

impl fmt::Display for Optimizer {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Optimizer {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.to_ascii_lowercase().as_str() {
            "ga-nm" => Ok(Optimizer::GaNm),
            "ga-lm" => Ok(Optimizer::GaLm),
            _ => Err(format!("unknown optimizer '{s}' (expected ga-lm or ga-nm)")),
        }
    }
}

/// Optimizer effort.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Budget {
    Quick,
    #[default]
    Default,
    Thorough,
}

impl Budget {
    pub fn name(self) -> &'static str {
        match self {
            Budget::Quick => "quick",
            Budget::Default => "default",
            Budget::Thorough => "thorough",
        }
    }

    /// The budget of the nested models fitted first (one level lower: their one or two
    /// parameters converge with less).
    pub fn nested(self) -> Budget {
        match self {
            Budget::Quick | Budget::Default => Budget::Quick,
            Budget::Thorough => Budget::Default,
        }
    }

    /// The settings for a model with `dim` parameters.
    pub fn settings(self, dim: usize, optimizer: Optimizer) -> BudgetSettings {
        let d = dim;
        if optimizer == Optimizer::GaLm {
            return self.lm_settings(d);
        }
        self.nm_settings(d, optimizer)
    }

    /// The settings for `kind` with `dim` parameters. ga-lm's small GA relies on the
    /// nested seed lying in the optimum's basin, as RSC's does for ARD-RSC. MRD, iARD-RPR
    /// and pARD-RPR start from FT, which is a corner of their box (D = (1, 1, 1),
    /// C_M = alpha = beta = 0) and there a local minimum of the bounded problem (MRD on
    /// volfrac10: D3 10 % lower raises MSE6 by 5 %, while D3 = 0.37 with a higher C_I is
    /// 10 % lower). The small GA missed that basin (MRD stayed at FT, pARD-RPR ended 7 %
    /// above ga-nm's optimum), so these families get ga-nm's GA, then Levenberg-Marquardt.
    pub fn settings_for(self, kind: ModelKind, dim: usize, optimizer: Optimizer) -> BudgetSettings {
        let s = self.settings(dim, optimizer);
        let seed_in_basin = !matches!(
            kind,
            ModelKind::Mrd | ModelKind::IardRpr | ModelKind::PardRpr
        );
        if optimizer != Optimizer::GaLm || seed_in_basin {
            return s;
        }
        let nm = self.nm_settings(dim, Optimizer::GaNm);
        BudgetSettings {
            population: s.population.max(nm.population),
            generations: s.generations.max(nm.generations),
            ..s
        }
    }

    /// ga-nm's settings (with `optimizer` recorded).
    fn nm_settings(self, d: usize, optimizer: Optimizer) -> BudgetSettings {
        let lm = BudgetSettings {
            optimizer,
            lm_starts: 0,
            lm_max_iters: 0,
            realization_lm_iters: 0,
            ..self.lm_settings(d)
        };
        let nm = match self {
            Budget::Quick => BudgetSettings {
                population: 8 + 4 * d,
                generations: 5 + 2 * d,
                nm_starts: 1,
                nm_max_iters: 40 * d as u64,
                nm_restarts: 0,
                realization_nm_iters: 10 * d as u64,
                realization_ga: false,
                ..lm
            },
            Budget::Default => BudgetSettings {
                population: 12 + 6 * d,
                generations: 8 + 3 * d,
                nm_starts: 2,
                nm_max_iters: 35 * d as u64,
                nm_restarts: 2,
                realization_nm_iters: 15 * d as u64,
                realization_ga: false,
                ..lm
            },
            Budget::Thorough => BudgetSettings {
                population: 20 + 10 * d,
                generations: 20 + 5 * d,
                nm_starts: 4,
                nm_max_iters: 300 * d as u64,
                nm_restarts: 2,
                realization_nm_iters: 150 * d as u64,
                realization_ga: true,
                ..lm
            },
        };
        BudgetSettings { optimizer, ..nm }
    }

    /// `ga-lm`: the GA only has to land in the right basin (Levenberg-Marquardt converges
    /// from there in tens of iterations), so it is a third to a fifth the size.
    fn lm_settings(self, d: usize) -> BudgetSettings {
        let (population, generations, lm_starts, lm_max_iters, realization_lm_iters) = match self {
            Budget::Quick => (4 + 2 * d, 2 + d / 2, 1, 20, 4),
            Budget::Default => (6 + 2 * d, 3 + d / 2, 2, 40, 6),
            Budget::Thorough => (20 + 10 * d, 20 + 5 * d, 4, 200, 40),
        };
        BudgetSettings {
            optimizer: Optimizer::GaLm,
            population,
            generations,
            nm_starts: 0,
            nm_max_iters: 0,
            nm_restarts: 0,
            realization_nm_iters: 0,
            realization_ga: self == Budget::Thorough,
            lm_starts,
            lm_max_iters,
            realization_lm_iters,
        }
    }
}

impl fmt::Display for Budget {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Budget {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.to_ascii_lowercase().as_str() {
            "quick" => Ok(Budget::Quick),
            "default" => Ok(Budget::Default),
            "thorough" => Ok(Budget::Thorough),
            _ => Err(format!(
                "unknown budget '{s}' (expected quick, default or thorough)"
            )),
        }
    }
}

/// The optimizer settings of one model's fit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BudgetSettings {
    pub optimizer: Optimizer,
    pub population: usize,
    pub generations: usize,
    /// Nelder-Mead runs from the best distinct GA points (in parallel).
    pub nm_starts: usize,
    pub nm_max_iters: u64,
    /// Restarts of each Nelder-Mead run from its result with a smaller simplex.
    pub nm_restarts: usize,
    /// Nelder-Mead iterations of each per-realization fit.
    pub realization_nm_iters: u64,
    /// Whether each per-realization fit also runs a (half-size) GA first.
    pub realization_ga: bool,
    /// `ga-lm`: Levenberg-Marquardt runs from the best distinct GA points and the seeds.
    pub lm_starts: usize,
    /// `ga-lm`: iterations of each run (one Jacobian and one or two trial steps each).
    pub lm_max_iters: usize,
    /// `ga-lm`: iterations of each per-realization fit.
    pub realization_lm_iters: usize,
}

/// Initial simplex edge (unit cube) of Nelder-Mead from the GA's points, and from the
/// ensemble optimum in a per-realization fit (already close).
const NM_STEP: f64 = 0.05;
const REALIZATION_NM_STEP: f64 = 0.02;

impl BudgetSettings {
    /// The global stage: the genetic algorithm, its random stream seeded with `seed`.
    pub fn global_stage(&self, seed: u64) -> GeneticAlgorithm {
        GeneticAlgorithm {
            population: self.population,
            generations: self.generations,
            seed,
        }
    }

    /// How many distinct GA points the local stage starts from (besides the seeds).
    pub fn local_starts(&self) -> usize {
        match self.optimizer {
            Optimizer::GaNm => self.nm_starts,
            Optimizer::GaLm => self.lm_starts,
        }
        .max(1)
    }

    /// The local stage of the optimizer.
    pub fn local_stage(&self) -> Box<dyn Stage> {
        match self.optimizer {
            Optimizer::GaNm => Box::new(NelderMead {
                step: NM_STEP,
                max_iters: self.nm_max_iters,
                restarts: self.nm_restarts,
                refine: self.nm_starts,
            }),
            Optimizer::GaLm => Box::new(LevenbergMarquardt {
                max_iters: self.lm_max_iters,
            }),
        }
    }

    /// The stages of a per-realization fit, from the ensemble optimum: the half-size GA
    /// when the budget runs one (its random stream seeded with `seed`), then the local
    /// stage.
    pub fn realization_stages(&self, seed: u64) -> Vec<Box<dyn Stage>> {
        let mut stages: Vec<Box<dyn Stage>> = Vec::new();
        if self.realization_ga {
            stages.push(Box::new(GeneticAlgorithm {
                population: self.population / 2,
                generations: self.generations / 2,
                seed,
            }));
        }
        stages.push(match self.optimizer {
            Optimizer::GaNm => Box::new(NelderMead {
                step: REALIZATION_NM_STEP,
                max_iters: self.realization_nm_iters,
                restarts: 0,
                refine: 1,
            }),
            Optimizer::GaLm => Box::new(LevenbergMarquardt {
                max_iters: self.realization_lm_iters,
            }),
        });
        stages
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn budget_names_parse() {
        assert!("Thorough".parse::<Budget>().unwrap() == Budget::Thorough);
        assert!("slow".parse::<Budget>().is_err());
    }
}
