//! The replay hand: the simulated environment of paper 002 Sec. 3 — a grasp at a
//! wrist orientation returns a randomly drawn recorded contact of that
//! (orientation, object) class.

use std::sync::Arc;

use abp_core::{ClassSpace, Contact, ContactSet, JointClass};
use abp_hw::{ContactShape, Degrees, HAND_CHANNELS, Hand, HwError, WristRange};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;

use super::ReplayIndex;
use super::tapper::class_on_axis;
use crate::{Result, SimError};

/// A hand replaying a recorded hand dataset (one location axis: the wrist
/// orientation in degrees; contacts of 5 channels).
///
/// The wrist range is `[origin, origin + classes * step]`; an orientation maps to
/// the class whose interval holds it (the top edge belongs to the last class).
/// [`grasp_index`](Self::grasp_index) draws without copying.
#[derive(Debug, Clone)]
pub struct ReplayHand {
    index: Arc<ReplayIndex>,
    wrist: WristRange,
    orientation: Degrees,
    object: usize,
    rng: Pcg64Mcg,
    last: Option<usize>,
}

impl ReplayHand {
    /// A replay hand over a shared index, at the first orientation, object 0.
    pub fn new(index: Arc<ReplayIndex>, seed: u64) -> Result<Self> {
        let axes = index.space().location().axes();
        let [axis] = axes else {
            return Err(SimError::NotAHandSpace {
                reason: format!("needs exactly one location axis, found {}", axes.len()),
            });
        };
        if axis.unit != "deg" {
            return Err(SimError::NotAHandSpace {
                reason: format!(
                    "the orientation axis unit must be `deg`, found `{}`",
                    axis.unit
                ),
            });
        }
        if index.set().channels() != HAND_CHANNELS {
            return Err(SimError::NotAHandSpace {
                reason: format!(
                    "hand contacts have {HAND_CHANNELS} channels, found {}",
                    index.set().channels()
                ),
            });
        }
        let wrist = WristRange::new(Degrees(axis.origin), Degrees(axis.origin + axis.span()))?;
        Ok(Self {
            orientation: wrist.min,
            wrist,
            index,
            object: 0,
            rng: Pcg64Mcg::seed_from_u64(seed),
            last: None,
        })
    }

    /// Indexes `set` over `space` and builds a replay hand over it.
    pub fn from_split(space: ClassSpace, set: Arc<ContactSet>, seed: u64) -> Result<Self> {
        Self::new(Arc::new(ReplayIndex::new(space, set)?), seed)
    }

    /// The shared index.
    pub fn index(&self) -> &Arc<ReplayIndex> {
        &self.index
    }

    /// Restarts the generator from `seed`.
    pub fn reseed(&mut self, seed: u64) {
        self.rng = Pcg64Mcg::seed_from_u64(seed);
    }

    /// Installs object `object`.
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

    /// Orientation class of the current wrist orientation.
    pub fn location(&self) -> usize {
        let a = &self.index.space().location().axes()[0];
        class_on_axis(self.orientation.0, a.origin, a.step, a.classes)
    }

    /// Joint class of the current orientation and object.
    pub fn joint_class(&self) -> JointClass {
        self.index.space().joint(self.location(), self.object)
    }

    /// Draws a recorded contact of the current class and returns its index in the split.
    pub fn grasp_index(&mut self) -> abp_hw::Result<usize> {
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

    /// Index of the contact the last grasp returned.
    pub fn last_index(&self) -> Option<usize> {
        self.last
    }
}

impl Hand for ReplayHand {
    fn wrist_range(&self) -> WristRange {
        self.wrist
    }

    fn contact_shape(&self) -> ContactShape {
        ContactShape {
            samples: self.index.set().samples(),
            channels: HAND_CHANNELS,
        }
    }

    fn orientation(&self) -> Degrees {
        self.orientation
    }

    fn rotate_wrist(&mut self, to: Degrees) -> abp_hw::Result<Degrees> {
        self.wrist.check_target(to)?;
        self.orientation = to;
        Ok(to)
    }

    fn close_until_contact(&mut self) -> abp_hw::Result<Contact> {
        let t = self.grasp_index()?;
        Ok(self.index.set().contact(t).to_owned())
    }

    fn open(&mut self) -> abp_hw::Result<()> {
        Ok(())
    }
}
