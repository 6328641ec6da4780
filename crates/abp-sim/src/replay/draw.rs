//! What every replay backend shares: the indexed split, the installed object, the
//! seeded generator that draws a recorded contact of a class, and the last draw.

use std::sync::Arc;

use abp_core::{Contact, JointClass};
use abp_hw::HwError;
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;

use super::ReplayIndex;

/// Location class of `v` on an axis of `classes` classes starting at `origin`:
/// `floor((v - origin) / step)`, with values within `1e-9` class widths below a
/// boundary counted in the upper class, and the top edge in the last class.
pub(crate) fn class_on_axis(v: f64, origin: f64, step: f64, classes: usize) -> usize {
    let rel = ((v - origin) / step + 1e-9).floor();
    if rel <= 0.0 {
        0
    } else {
        (rel as usize).min(classes - 1)
    }
}

/// The draw state of a replay backend.
#[derive(Debug, Clone)]
pub(crate) struct ReplayDraw {
    index: Arc<ReplayIndex>,
    object: usize,
    rng: Pcg64Mcg,
    last: Option<usize>,
}

impl ReplayDraw {
    /// Object 0 installed, generator seeded with `seed`, nothing drawn yet.
    pub(crate) fn new(index: Arc<ReplayIndex>, seed: u64) -> Self {
        Self {
            index,
            object: 0,
            rng: Pcg64Mcg::seed_from_u64(seed),
            last: None,
        }
    }

    pub(crate) fn index(&self) -> &Arc<ReplayIndex> {
        &self.index
    }

    pub(crate) fn reseed(&mut self, seed: u64) {
        self.rng = Pcg64Mcg::seed_from_u64(seed);
    }

    /// Installs object (identity) `object`; an index beyond the identities is an error.
    pub(crate) fn set_object(&mut self, object: usize) -> abp_hw::Result<()> {
        let count = self.index.space().n_id();
        if object >= count {
            return Err(HwError::UnknownObject {
                index: object,
                count,
            });
        }
        self.object = object;
        Ok(())
    }

    pub(crate) fn object(&self) -> usize {
        self.object
    }

    /// Joint class of flat location class `location` and the installed object.
    pub(crate) fn joint_class(&self, location: usize) -> JointClass {
        self.index.space().joint(location, self.object)
    }

    /// Draws a recorded contact of joint class `n` uniformly and returns its index in
    /// the split; a class without recordings is an error.
    pub(crate) fn draw(&mut self, n: JointClass) -> abp_hw::Result<usize> {
        let list = self.index.contacts_of(n);
        if list.is_empty() {
            let space = self.index.space();
            return Err(HwError::NoRecording {
                joint_class: n.0,
                location: space.loc_of(n),
                identity: space.id_of(n),
            });
        }
        let t = pick(list, &mut self.rng);
        self.last = Some(t);
        Ok(t)
    }

    /// The index [`draw`](Self::draw) would return for joint class `n` next,
    /// from a copy of the generator: the generator (and so every later draw)
    /// is unchanged. `None` for a class without recordings.
    pub(crate) fn peek(&self, n: JointClass) -> Option<usize> {
        let list = self.index.contacts_of(n);
        if list.is_empty() {
            return None;
        }
        Some(pick(list, &mut self.rng.clone()))
    }

    /// A copy of recorded contact `t`.
    pub(crate) fn contact(&self, t: usize) -> Contact {
        self.index.set().contact(t).to_owned()
    }

    pub(crate) fn last(&self) -> Option<usize> {
        self.last
    }
}

/// One entry of the non-empty `list`, uniformly, with one draw of `rng`.
fn pick(list: &[usize], rng: &mut Pcg64Mcg) -> usize {
    list[rng.random_range(0..list.len())]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn class_on_axis_counts_edges_upwards() {
        assert_eq!(class_on_axis(0.0, 0.0, 0.4, 10), 0);
        assert_eq!(class_on_axis(0.4 * 7.0, 0.0, 0.4, 10), 7);
        assert_eq!(class_on_axis(1.2, 0.0, 0.4, 10), 3);
        assert_eq!(class_on_axis(4.0, 0.0, 0.4, 10), 9);
        assert_eq!(class_on_axis(0.399, 0.0, 0.4, 10), 0);
        assert_eq!(class_on_axis(-0.1, 0.0, 0.4, 10), 0);
    }
}
