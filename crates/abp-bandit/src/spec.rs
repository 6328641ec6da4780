//! `LearnerSpec`: a learner chosen by configuration (e.g. a RON experiment file).

use serde::{Deserialize, Serialize};

use crate::{
    ArmGrid, EpsilonGreedy, EpsilonGreedyParams, GaussianThompson, GaussianThompsonParams,
    GridGpThompson, GridGpThompsonParams, GridGpUcb, GridGpUcbParams, Learner, OptimisticGreedy,
    OptimisticGreedyParams, Result, Ucb1, Ucb1Params,
};

/// Which learner to run, with its parameters; reads from RON as e.g.
/// `OptimisticGreedy((initial_value: 100.0))` or `GridGpUcb((row_length: 3.0))`
/// (missing fields take their defaults, unknown fields are errors).
///
/// ```
/// use abp_bandit::{ArmGrid, LearnerSpec};
///
/// let spec: LearnerSpec = ron::from_str("GridGpUcb((exploration: 0.8))").unwrap();
/// let grid = ArmGrid::new(13, 16)?; // thresholds x fixation points, paper 001
/// let learner = spec.build(grid)?;
/// assert_eq!((spec.name(), learner.n_arms()), ("grid_gp_ucb", 208));
/// # Ok::<(), abp_bandit::BanditError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[non_exhaustive]
pub enum LearnerSpec {
    /// [`OptimisticGreedy`], the learner of paper 001 [P001 Eq. 10].
    OptimisticGreedy(OptimisticGreedyParams),
    /// [`EpsilonGreedy`].
    EpsilonGreedy(EpsilonGreedyParams),
    /// [`Ucb1`].
    Ucb1(Ucb1Params),
    /// [`GaussianThompson`].
    GaussianThompson(GaussianThompsonParams),
    /// [`GridGpUcb`], pooling neighbouring arms of the grid.
    GridGpUcb(GridGpUcbParams),
    /// [`GridGpThompson`], Thompson sampling from the same grid posterior.
    GridGpThompson(GridGpThompsonParams),
}

impl Default for LearnerSpec {
    fn default() -> Self {
        Self::OptimisticGreedy(OptimisticGreedyParams::default())
    }
}

impl LearnerSpec {
    /// Check the parameters and build the learner over the arms of `grid`
    /// (only [`GridGpUcb`] and [`GridGpThompson`] use the grid's shape; the others see `grid.n_arms()` plain arms).
    ///
    /// # Errors
    /// The parameter set's `check()` error, or the learner constructor's.
    pub fn build(&self, grid: ArmGrid) -> Result<Box<dyn Learner + Send + Sync>> {
        let n = grid.n_arms();
        Ok(match self {
            Self::OptimisticGreedy(p) => Box::new(OptimisticGreedy::new(n, p.check()?)?),
            Self::EpsilonGreedy(p) => Box::new(EpsilonGreedy::new(n, p.check()?)?),
            Self::Ucb1(p) => Box::new(Ucb1::new(n, p.check()?)?),
            Self::GaussianThompson(p) => Box::new(GaussianThompson::new(n, p.check()?)?),
            Self::GridGpUcb(p) => Box::new(GridGpUcb::new(grid, p.check()?)?),
            Self::GridGpThompson(p) => Box::new(GridGpThompson::new(grid, p.check()?)?),
        })
    }

    /// A short name of the learner kind (`"optimistic_greedy"`, `"grid_gp_ucb"`, ...) for logs and tables.
    #[must_use]
    pub fn name(&self) -> &'static str {
        match self {
            Self::OptimisticGreedy(_) => "optimistic_greedy",
            Self::EpsilonGreedy(_) => "epsilon_greedy",
            Self::Ucb1(_) => "ucb1",
            Self::GaussianThompson(_) => "gaussian_thompson",
            Self::GridGpUcb(_) => "grid_gp_ucb",
            Self::GridGpThompson(_) => "grid_gp_thompson",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::BanditError;

    #[test]
    fn builds_every_kind_from_ron() {
        let grid = ArmGrid::new(13, 16).unwrap();
        for (text, name) in [
            (
                "OptimisticGreedy((initial_value: 100.0))",
                "optimistic_greedy",
            ),
            ("EpsilonGreedy((epsilon: 0.05))", "epsilon_greedy"),
            ("Ucb1((reward_scale: 4.0))", "ucb1"),
            (
                "GaussianThompson((noise: Known(std: 1.0)))",
                "gaussian_thompson",
            ),
            ("GridGpUcb((row_length: 3.0))", "grid_gp_ucb"),
            ("GridGpThompson((sample_scale: 0.5))", "grid_gp_thompson"),
        ] {
            let spec: LearnerSpec = ron::from_str(text).unwrap();
            assert_eq!(spec.name(), name);
            let l = spec.build(grid).unwrap();
            assert_eq!(l.n_arms(), 208);
        }
    }

    #[test]
    fn rejects_bad_configs() {
        assert!(ron::from_str::<LearnerSpec>("Ucb1((explore: 1.0))").is_err());
        assert!(ron::from_str::<LearnerSpec>("Softmax(())").is_err());
        let spec: LearnerSpec = ron::from_str("EpsilonGreedy((epsilon: 1.5))").unwrap();
        assert!(matches!(
            spec.build(ArmGrid::flat(3).unwrap()),
            Err(BanditError::InvalidParam {
                name: "epsilon",
                ..
            })
        ));
    }
}
