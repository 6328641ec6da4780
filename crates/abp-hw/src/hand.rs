//! The robot hand: a rotating wrist and fingers that close until they touch the object.

use abp_core::Contact;

use crate::{ContactShape, Degrees, Result, WristRange};

/// Channels of a hand contact (paper 002 Sec. 2.2): three finger joint
/// positions, the spread motor and the wrist orientation.
pub const HAND_CHANNELS: usize = 5;

/// Channel index of each proprioceptive reading in a hand contact.
pub mod hand_channel {
    /// Joint position of finger 1 (on the spread motor).
    pub const FINGER_1: usize = 0;
    /// Joint position of finger 2 (on the spread motor).
    pub const FINGER_2: usize = 1;
    /// Joint position of finger 3 (fixed thumb).
    pub const FINGER_3: usize = 2;
    /// Spread motor position.
    pub const SPREAD: usize = 3;
    /// Wrist orientation.
    pub const ORIENTATION: usize = 4;
}

/// A multi-fingered hand on a rotating wrist (paper 002 Secs. 2.1-2.2).
///
/// Contract (checked by [`hand_conformance!`](crate::hand_conformance)):
/// - `rotate_wrist` to a reachable orientation returns it and `orientation()`
///   reports it; an unreachable one returns [`HwError::WristOutOfRange`](crate::HwError)
///   without moving;
/// - `close_until_contact` returns a `samples x 5` contact
///   ([`HAND_CHANNELS`], columns as in [`hand_channel`]); `open` returns the
///   fingers home.
///
/// No `Send` bound (see [`CartesianTapper`](crate::CartesianTapper)); the
/// backends in `abp-sim` are `Send`.
pub trait Hand {
    /// Reachable wrist orientations.
    fn wrist_range(&self) -> WristRange;

    /// Shape of the contacts [`close_until_contact`](Self::close_until_contact) returns
    /// (`channels` is [`HAND_CHANNELS`]).
    fn contact_shape(&self) -> ContactShape;

    /// Current wrist orientation.
    fn orientation(&self) -> Degrees;

    /// Rotates the wrist to `to` and returns the orientation reached.
    fn rotate_wrist(&mut self, to: Degrees) -> Result<Degrees>;

    /// Closes the fingers until each touches the object; returns the proprioceptive record.
    fn close_until_contact(&mut self) -> Result<Contact>;

    /// Opens the fingers to their home position.
    fn open(&mut self) -> Result<()>;

    /// Rotates, grasps and opens again: one contact of the exploration of paper 002 Fig. 3.
    fn grasp_at(&mut self, to: Degrees) -> Result<Contact> {
        self.rotate_wrist(to)?;
        let c = self.close_until_contact()?;
        self.open()?;
        Ok(c)
    }
}

impl<T: Hand + ?Sized> Hand for &mut T {
    fn wrist_range(&self) -> WristRange {
        (**self).wrist_range()
    }
    fn contact_shape(&self) -> ContactShape {
        (**self).contact_shape()
    }
    fn orientation(&self) -> Degrees {
        (**self).orientation()
    }
    fn rotate_wrist(&mut self, to: Degrees) -> Result<Degrees> {
        (**self).rotate_wrist(to)
    }
    fn close_until_contact(&mut self) -> Result<Contact> {
        (**self).close_until_contact()
    }
    fn open(&mut self) -> Result<()> {
        (**self).open()
    }
}

impl<T: Hand + ?Sized> Hand for Box<T> {
    fn wrist_range(&self) -> WristRange {
        (**self).wrist_range()
    }
    fn contact_shape(&self) -> ContactShape {
        (**self).contact_shape()
    }
    fn orientation(&self) -> Degrees {
        (**self).orientation()
    }
    fn rotate_wrist(&mut self, to: Degrees) -> Result<Degrees> {
        (**self).rotate_wrist(to)
    }
    fn close_until_contact(&mut self) -> Result<Contact> {
        (**self).close_until_contact()
    }
    fn open(&mut self) -> Result<()> {
        (**self).open()
    }
}
