//! The error type of `abp-bandit`.

/// Errors raised by bandit learners, their parameters, arm grids and the reward of [P001 Eq. 9].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum BanditError {
    /// A learner, grid or regret computation was given zero arms.
    #[error("a bandit needs at least one arm (got {rows} x {cols})")]
    NoArms {
        /// Number of grid rows asked for (1 for a flat arm list).
        rows: usize,
        /// Number of grid columns asked for (the arm count for a flat arm list).
        cols: usize,
    },
    /// The arm count of a grid overflows `usize`.
    #[error("arm grid {rows} x {cols} is too large")]
    GridTooLarge {
        /// Number of grid rows asked for.
        rows: usize,
        /// Number of grid columns asked for.
        cols: usize,
    },
    /// An arm index is not below the number of arms.
    #[error("arm {arm} is out of range (there are {n_arms} arms)")]
    ArmOutOfRange {
        /// The arm index given.
        arm: usize,
        /// Number of arms.
        n_arms: usize,
    },
    /// A grid cell `(row, col)` lies outside the grid.
    #[error("grid cell ({row}, {col}) is outside the {rows} x {cols} arm grid")]
    CellOutOfRange {
        /// Row given.
        row: usize,
        /// Column given.
        col: usize,
        /// Number of rows of the grid.
        rows: usize,
        /// Number of columns of the grid.
        cols: usize,
    },
    /// A reward is NaN or infinite.
    #[error("reward {reward} for arm {arm} is not finite")]
    NonFiniteReward {
        /// Arm the reward was given for.
        arm: usize,
        /// The offending reward.
        reward: f64,
    },
    /// A true arm mean (e.g. given to the regret helper) is NaN or infinite.
    #[error("mean {mean} of arm {arm} is not finite")]
    NonFiniteMean {
        /// Arm index.
        arm: usize,
        /// The offending mean.
        mean: f64,
    },
    /// A parameter is outside its valid range.
    #[error("parameter `{name}` = {value} is invalid: must be {expected}")]
    InvalidParam {
        /// Name of the parameter (the field name of its `XParams` struct).
        name: &'static str,
        /// The value given.
        value: f64,
        /// The valid range, in words (e.g. `"finite and > 0"`).
        expected: &'static str,
    },
    /// Both risk coefficients of [P001 Eq. 9] are zero, so every outcome has the same reward.
    #[error("risk coefficients alpha and beta are both zero: the reward carries no information")]
    DegenerateRisk,
}

/// Result alias of `abp-bandit`.
pub type Result<T, E = BanditError> = std::result::Result<T, E>;
