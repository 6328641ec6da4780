//! The replay hand: the simulated environment of paper 002 Sec. 3 — a grasp at a
//! wrist orientation returns a randomly drawn recorded contact of that
//! (orientation, object) class.

use std::sync::Arc;

use abp_core::{ClassSpace, Contact, ContactSet, JointClass};
use abp_hw::{ContactShape, Degrees, HAND_CHANNELS, Hand, WristRange};

use super::ReplayIndex;
use super::draw::{ReplayDraw, class_on_axis};
use crate::{Result, SimError};

/// A hand replaying a recorded hand dataset (one location axis: the wrist
/// orientation in degrees; contacts of 5 channels).
///
/// The wrist range is `[origin, origin + classes * step]`; an orientation maps to
/// the class whose interval holds it (the top edge belongs to the last class).
/// [`grasp_index`](Self::grasp_index) draws without copying.
#[derive(Debug, Clone)]
pub struct ReplayHand {
    draw: ReplayDraw,
    wrist: WristRange,
    orientation: Degrees,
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
            draw: ReplayDraw::new(index, seed),
        })
    }

    /// Indexes `set` over `space` and builds a replay hand over it.
    pub fn from_split(space: ClassSpace, set: Arc<ContactSet>, seed: u64) -> Result<Self> {
        Self::new(Arc::new(ReplayIndex::new(space, set)?), seed)
    }

    /// The shared index.
    pub fn index(&self) -> &Arc<ReplayIndex> {
        self.draw.index()
    }

    /// Restarts the generator from `seed`.
    pub fn reseed(&mut self, seed: u64) {
        self.draw.reseed(seed);
    }

    /// Installs object `object`.
    pub fn set_object(&mut self, object: usize) -> abp_hw::Result<()> {
        self.draw.set_object(object)
    }

    /// The installed object.
    pub fn object(&self) -> usize {
        self.draw.object()
    }

    /// Orientation class of the current wrist orientation.
    pub fn location(&self) -> usize {
        let a = &self.index().space().location().axes()[0];
        class_on_axis(self.orientation.0, a.origin, a.step, a.classes)
    }

    /// Joint class of the current orientation and object.
    pub fn joint_class(&self) -> JointClass {
        self.draw.joint_class(self.location())
    }

    /// Draws a recorded contact of the current class and returns its index in the split.
    pub fn grasp_index(&mut self) -> abp_hw::Result<usize> {
        let n = self.joint_class();
        self.draw.draw(n)
    }

    /// Index of the contact the last grasp returned.
    pub fn last_index(&self) -> Option<usize> {
        self.draw.last()
    }
}

impl Hand for ReplayHand {
    fn wrist_range(&self) -> WristRange {
        self.wrist
    }

    fn contact_shape(&self) -> ContactShape {
        ContactShape {
            samples: self.index().set().samples(),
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
        Ok(self.draw.contact(t))
    }

    fn open(&mut self) -> abp_hw::Result<()> {
        Ok(())
    }
}
