//! The file-level enum of every sweep (`Solid(...)`, `Rl(...)`, `Hand(...)`):
//! what a front end (`cargo xtask sweep FILE`, `abp.run_sweep`) parses a sweep
//! file into. It sits above the three sweep configurations; none of them
//! imports it.

use serde::{Deserialize, Serialize};

use crate::Result;
use crate::source::parse_config;

/// A sweep configuration file: the kind of sweep, then its fields, e.g.
/// `Solid(theta_id: [0.5, 0.9], trials: 1000)`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[allow(clippy::large_enum_variant)] // parsed once per run: the variants' sizes do not matter
pub enum SweepFile {
    /// A SOLID sweep (paper 000).
    Solid(crate::experiments::solid::config::SolidSweepConfig),
    /// The reinforcement-learning sweep (paper 001).
    Rl(crate::experiments::rl::RlSweepConfig),
    /// The Barrett-hand exploration sweep (paper 002).
    Hand(crate::experiments::hand::HandSweepConfig),
}

impl SweepFile {
    /// Parses a sweep file's text; `file` names it in errors.
    pub fn from_ron(text: &str, file: &std::path::Path) -> Result<Self> {
        parse_config(text, file)
    }

    /// Reads and parses a sweep file.
    pub fn read(path: &std::path::Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(crate::error::io_err(path))?;
        Self::from_ron(&text, path)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ron_forms_of_learners_and_ratios() {
        let text = "Rl(risk_sweep: (ratios: List([0.1, 0.3]), learner: GridGpUcb(exploration: 1.0)), \
                    comparison: (learners: [OptimisticGreedy(), Ucb1(reward_scale: 2.0)]), \
                    fixation: Points([4.0, 8.0]))";
        let SweepFile::Rl(c) = SweepFile::from_ron(text, std::path::Path::new("t.ron")).unwrap()
        else {
            panic!("not an Rl sweep");
        };
        assert_eq!(
            c.risk_sweep.ratios,
            crate::experiments::rl::RiskRatios::List(vec![0.1, 0.3])
        );
        assert_eq!(c.comparison.learners.len(), 2);
        assert_eq!(
            c.fixation,
            crate::experiments::rl::FixationSet::Points(vec![4.0, 8.0])
        );
        assert!(SweepFile::from_ron("Rl(alpha: 1.0)", std::path::Path::new("t.ron")).is_err());
    }
}
