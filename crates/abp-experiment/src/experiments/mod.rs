//! The experiments of the three papers: configurations, Monte Carlo and
//! results types, and the checks of each paper's findings. They know nothing of
//! figures or HTML: `crate::reports` draws their results and `crate::sweeps`
//! ties the two on the runner.

pub mod explore;
pub mod hand;
pub mod rl;
pub mod solid;
