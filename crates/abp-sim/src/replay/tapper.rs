//! The replay tapper: the "virtual environment" of paper 000 Sec. IV — a tap at a
//! position returns a randomly drawn recorded contact of that (location, identity) class.

use std::sync::Arc;

use abp_core::{ClassSpace, Contact, ContactSet, JointClass};
use abp_hw::{AxisRange, CartesianTapper, ContactShape, HwError, Millimetres, Position, Workspace};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;

use super::ReplayIndex;
use crate::Result;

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

/// A tapper replaying a recorded split.
///
/// The workspace of axis `a` is `[origin_a, origin_a + classes_a * step_a]` (the
/// axis unit is taken as mm); a position maps to the location class whose
/// interval holds it (the top edge belongs to the last class). A tap draws one
/// contact of the current (location, object) class uniformly with the
/// backend's own seeded generator ([`reseed`](Self::reseed) per trial).
/// [`tap_index`](Self::tap_index) draws without copying, so a Monte Carlo engine
/// can look up a precomputed likelihood row.
#[derive(Debug, Clone)]
pub struct ReplayTapper {
    index: Arc<ReplayIndex>,
    workspace: Workspace,
    position: Position,
    object: usize,
    rng: Pcg64Mcg,
    last: Option<usize>,
}

impl ReplayTapper {
    /// A replay tapper over a shared index, at the grid origin, object 0, noise seed `seed`.
    pub fn new(index: Arc<ReplayIndex>, seed: u64) -> Result<Self> {
        let axes = index
            .space()
            .location()
            .axes()
            .iter()
            .map(|a| {
                AxisRange::new(
                    a.name.clone(),
                    Millimetres(a.origin),
                    Millimetres(a.origin + a.span()),
                )
            })
            .collect::<abp_hw::Result<Vec<_>>>()?;
        let workspace = Workspace::new(axes)?;
        let mut position = Position::zeros(workspace.n_axes())?;
        for (p, a) in position.as_mm_mut().iter_mut().zip(workspace.axes()) {
            *p = a.min.0;
        }
        Ok(Self {
            index,
            workspace,
            position,
            object: 0,
            rng: Pcg64Mcg::seed_from_u64(seed),
            last: None,
        })
    }

    /// Indexes `set` over `space` and builds a replay tapper over it.
    pub fn from_split(space: ClassSpace, set: Arc<ContactSet>, seed: u64) -> Result<Self> {
        Self::new(Arc::new(ReplayIndex::new(space, set)?), seed)
    }

    /// The shared index.
    pub fn index(&self) -> &Arc<ReplayIndex> {
        &self.index
    }

    /// Restarts the generator from `seed` (e.g. one seed per Monte Carlo trial).
    pub fn reseed(&mut self, seed: u64) {
        self.rng = Pcg64Mcg::seed_from_u64(seed);
    }

    /// Installs object (identity) `object`.
    pub fn set_object(&mut self, object: usize) -> abp_hw::Result<()> {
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

    /// The installed object.
    pub fn object(&self) -> usize {
        self.object
    }

    /// Flat location class of the current position.
    pub fn location(&self) -> usize {
        let grid = self.index.space().location();
        grid.axes()
            .iter()
            .zip(self.position.as_mm())
            .enumerate()
            .map(|(a, (ax, &v))| class_on_axis(v, ax.origin, ax.step, ax.classes) * grid.stride(a))
            .sum()
    }

    /// Joint class of the current position and object.
    pub fn joint_class(&self) -> JointClass {
        self.index.space().joint(self.location(), self.object)
    }

    /// Moves to the representative point of flat location class `l` (`origin + c * step`
    /// on each axis).
    pub fn move_to_location(&mut self, l: usize) -> abp_hw::Result<Position> {
        let grid = self.index.space().location();
        if l >= grid.len() {
            return Err(HwError::Core(abp_core::CoreError::IndexOutOfRange {
                what: "location".into(),
                index: l,
                count: grid.len(),
            }));
        }
        let mut target = self.position;
        for (a, (v, ax)) in target.as_mm_mut().iter_mut().zip(grid.axes()).enumerate() {
            *v = ax.value(grid.coord(l, a));
        }
        self.move_to(&target)
    }

    /// Draws a recorded contact of the current class and returns its index in the split.
    pub fn tap_index(&mut self) -> abp_hw::Result<usize> {
        let n = self.joint_class();
        let list = self.index.contacts_of(n);
        if list.is_empty() {
            let space = self.index.space();
            return Err(HwError::NoRecording {
                joint_class: n.0,
                location: space.loc_of(n),
                identity: space.id_of(n),
            });
        }
        let t = list[self.rng.random_range(0..list.len())];
        self.last = Some(t);
        Ok(t)
    }

    /// Index of the contact the last tap returned.
    pub fn last_index(&self) -> Option<usize> {
        self.last
    }
}

impl CartesianTapper for ReplayTapper {
    fn workspace(&self) -> &Workspace {
        &self.workspace
    }

    fn contact_shape(&self) -> ContactShape {
        let set = self.index.set();
        ContactShape {
            samples: set.samples(),
            channels: set.channels(),
        }
    }

    fn position(&self) -> Position {
        self.position
    }

    fn move_to(&mut self, target: &Position) -> abp_hw::Result<Position> {
        self.workspace.check_target(target)?;
        self.position = *target;
        Ok(self.position)
    }

    fn tap(&mut self) -> abp_hw::Result<Contact> {
        let t = self.tap_index()?;
        Ok(self.index.set().contact(t).to_owned())
    }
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
