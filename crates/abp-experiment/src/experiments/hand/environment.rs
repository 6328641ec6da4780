//! The replay "simulated environment" of paper 002 Sec. 3: an
//! [`abp_loop::ActionEnvironment`] over a recorded test split. The live hand
//! (any [`abp_hw::Hand`] scored as grasps arrive) is
//! [`abp_loop::LiveHandEnvironment`].

use std::sync::Arc;

use abp_loop::{ActionEnvironment, Evidence, LoopError};
use abp_sim::ReplayIndex;
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;

use crate::likelihood_table::LikelihoodTable;
use crate::{ExperimentError, Result};

/// The replay environment (paper 002 Sec. 3, "simulated environment"): a contact
/// at action `a` (the hand's wrist orientation, or any action axis) returns a
/// uniformly drawn recorded test contact of (a, object) and its precomputed
/// object likelihood row. The draws are those of an [`abp_sim::ReplayHand`]
/// over the same index and seed (a generator seeded per trial, one uniform
/// index per contact), without its `deg` and 5-channel restriction.
#[derive(Debug, Clone)]
pub struct ReplayHandEnvironment<'a> {
    index: Arc<ReplayIndex>,
    table: &'a LikelihoodTable,
    object: usize,
    rng: Pcg64Mcg,
}

impl<'a> ReplayHandEnvironment<'a> {
    /// Wraps `index` (over the test split) and `table`, one linear object row per
    /// contact of that split (see [`super::HandSetup`]).
    pub fn new(index: Arc<ReplayIndex>, table: &'a LikelihoodTable) -> Result<Self> {
        let space = index.space();
        super::config::orientation_axis(space)?;
        if table.rows() != index.set().len() || table.cols() != space.n_id() {
            return Err(ExperimentError::LengthMismatch {
                what: "replay likelihood table (recorded contacts x objects)".into(),
                expected: index.set().len() * space.n_id(),
                found: table.rows() * table.cols(),
            });
        }
        Ok(Self {
            index,
            table,
            object: 0,
            rng: Pcg64Mcg::seed_from_u64(0),
        })
    }

    /// Starts a trial: object `object`, recorded contacts drawn with `seed`.
    pub fn start(&mut self, object: usize, seed: u64) -> Result<()> {
        let count = self.index.space().n_id();
        if object >= count {
            return Err(abp_hw::HwError::UnknownObject {
                index: object,
                count,
            }
            .into());
        }
        self.object = object;
        self.rng = Pcg64Mcg::seed_from_u64(seed);
        Ok(())
    }
}

impl ActionEnvironment for ReplayHandEnvironment<'_> {
    fn n_actions(&self) -> usize {
        self.index.space().n_loc()
    }

    fn contact_at(&mut self, action: usize) -> abp_loop::Result<Evidence<'_>> {
        let space = self.index.space();
        if action >= space.n_loc() {
            return Err(LoopError::UnknownAction {
                action,
                n_actions: space.n_loc(),
            });
        }
        let n = space.joint(action, self.object);
        let list = self.index.contacts_of(n);
        if list.is_empty() {
            return Err(LoopError::backend(abp_hw::HwError::NoRecording {
                joint_class: n.0,
                location: action,
                identity: self.object,
            }));
        }
        let t = list[self.rng.random_range(0..list.len())];
        let row = self.table.row(t).ok_or(LoopError::LengthMismatch {
            what: "replay likelihood table rows".into(),
            expected: t + 1,
            found: self.table.rows(),
        })?;
        Ok(Evidence::Checked(row))
    }
}
