//! The results of a finished hand sweep: one block per policy and environment.

use super::montecarlo::{HandBlock, HandEnvironmentKind};
use super::policy::HandPolicy;

/// Every block of a finished sweep: one per policy and environment, over all thresholds.
#[derive(Debug, Clone, PartialEq)]
pub struct HandResults {
    /// Replay of the test split (Figs. 6-7), in policy order.
    pub simulated: Vec<HandBlock>,
    /// The live hand simulator (Figs. 8-9), in policy order.
    pub live: Vec<HandBlock>,
}

impl HandResults {
    /// The block of `policy` in `environment`.
    pub fn block(
        &self,
        environment: HandEnvironmentKind,
        policy: HandPolicy,
    ) -> Option<&HandBlock> {
        match environment {
            HandEnvironmentKind::Simulated => &self.simulated,
            HandEnvironmentKind::Live => &self.live,
        }
        .iter()
        .find(|b| b.policy == policy)
    }
}
