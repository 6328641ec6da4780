//! Passive perception: the sensor never moves (paper 000, Fig. 1A).

use abp_core::ClassMove;
use abp_filter::Belief;
use rand::Rng;

use crate::{Policy, Result};

/// Never moves: always the zero move (paper 000, Fig. 1A, the `theta_loc = 1` case).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Passive;

impl Policy for Passive {
    fn name(&self) -> &str {
        "passive"
    }

    fn decide(&mut self, belief: &Belief, _rng: &mut dyn Rng) -> Result<ClassMove> {
        Ok(ClassMove::zero(belief.n_axes()))
    }
}
