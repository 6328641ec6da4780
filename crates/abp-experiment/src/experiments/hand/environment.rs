//! The replay "simulated environment" of paper 002 Sec. 3: an
//! [`abp_loop::ActionEnvironment`] over a recorded test split. The live hand
//! (any [`abp_hw::Hand`] scored as grasps arrive) is
//! [`abp_loop::LiveHandEnvironment`].

use abp_hw::{Degrees, Hand};
use abp_loop::{ActionEnvironment, Evidence, LoopError};
use abp_sim::ReplayHand;

use crate::likelihood_table::LikelihoodTable;
use crate::{ExperimentError, Result};

/// The replay environment (paper 002 Sec. 3, "simulated environment"): a grasp
/// at orientation `o` returns a randomly drawn recorded test grasp of (o, object)
/// (an [`abp_sim::ReplayHand`]) and its precomputed object likelihood row.
#[derive(Debug, Clone)]
pub struct ReplayHandEnvironment<'a> {
    hand: ReplayHand,
    table: &'a LikelihoodTable,
    orientations_deg: Vec<f64>,
}

impl<'a> ReplayHandEnvironment<'a> {
    /// Wraps `hand` (over the test split) and `table`, one linear object row per
    /// contact of that split (see [`super::HandSetup`]).
    pub fn new(hand: ReplayHand, table: &'a LikelihoodTable) -> Result<Self> {
        let space = hand.index().space();
        let axis = super::config::orientation_axis(space)?;
        if table.rows() != hand.index().set().len() || table.cols() != space.n_id() {
            return Err(ExperimentError::LengthMismatch {
                what: "replay likelihood table (recorded grasps x objects)".into(),
                expected: hand.index().set().len() * space.n_id(),
                found: table.rows() * table.cols(),
            });
        }
        Ok(Self {
            orientations_deg: (0..axis.classes).map(|c| axis.value(c)).collect(),
            hand,
            table,
        })
    }

    /// Starts a trial: object `object`, recorded grasps drawn with `seed`.
    pub fn start(&mut self, object: usize, seed: u64) -> Result<()> {
        self.hand.set_object(object)?;
        self.hand.reseed(seed);
        Ok(())
    }
}

impl ActionEnvironment for ReplayHandEnvironment<'_> {
    fn n_actions(&self) -> usize {
        self.orientations_deg.len()
    }

    fn contact_at(&mut self, action: usize) -> abp_loop::Result<Evidence<'_>> {
        let Some(&deg) = self.orientations_deg.get(action) else {
            return Err(LoopError::UnknownAction {
                action,
                n_actions: self.orientations_deg.len(),
            });
        };
        self.hand
            .rotate_wrist(Degrees(deg))
            .map_err(LoopError::backend)?;
        let t = self.hand.grasp_index().map_err(LoopError::backend)?;
        let row = self.table.row(t).ok_or(LoopError::LengthMismatch {
            what: "replay likelihood table rows".into(),
            expected: t + 1,
            found: self.table.rows(),
        })?;
        Ok(Evidence::Checked(row))
    }
}
