//! The Cartesian tapper: a tactile fingertip on a robot that moves in mm and taps.

use abp_core::Contact;

use crate::{HwError, Position, Result, Workspace};

/// The shape of every contact a backend produces: `samples x channels`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct ContactShape {
    /// Time samples per contact (50 for a 1 s tap at 50 Hz, paper 000 Sec. IV).
    pub samples: usize,
    /// Channels per sample (12 taxels for the fingertip).
    pub channels: usize,
}

impl ContactShape {
    /// Checks that `contact` has this shape.
    pub fn check(&self, contact: &Contact) -> Result<()> {
        if contact.samples() != self.samples || contact.channels() != self.channels {
            return Err(HwError::ContactShape {
                expected_samples: self.samples,
                expected_channels: self.channels,
                found_samples: contact.samples(),
                found_channels: contact.channels(),
            });
        }
        Ok(())
    }
}

/// A tactile sensor on a Cartesian robot (paper 000 Sec. IV, Fig. 2): it moves
/// to positions in mm and taps the object below it.
///
/// Contract (checked by [`tapper_conformance!`](crate::tapper_conformance)):
/// - `move_to` a reachable target returns the position reached (within the
///   robot's accuracy) and `position()` reports it afterwards;
/// - `move_to` an unreachable target returns [`HwError::OutOfRange`] (or
///   [`HwError::AxisMismatch`]) **without moving**: never a panic, never a silent clamp;
/// - `tap` returns a contact of shape [`contact_shape`](Self::contact_shape) and
///   does not change the position.
///
/// The trait has no `Send` bound so single-threaded drivers (a serial port
/// handle, a scripted double with `Rc`) can implement it; a driver that runs
/// a backend on a worker thread asks for `T: CartesianTapper + Send`. Every
/// backend in `abp-sim` is `Send`.
pub trait CartesianTapper {
    /// The reachable box.
    fn workspace(&self) -> &Workspace;

    /// The shape of the contacts [`tap`](Self::tap) returns.
    fn contact_shape(&self) -> ContactShape;

    /// Current position (mm).
    fn position(&self) -> Position;

    /// Moves to `target` and returns the position reached.
    fn move_to(&mut self, target: &Position) -> Result<Position>;

    /// Taps the object at the current position and returns the recorded contact.
    fn tap(&mut self) -> Result<Contact>;

    /// Moves by `delta` (mm per axis) from the current position.
    fn move_by(&mut self, delta: &Position) -> Result<Position> {
        let mut target = self.position();
        if delta.n_axes() != target.n_axes() {
            return Err(HwError::AxisMismatch {
                expected: target.n_axes(),
                found: delta.n_axes(),
            });
        }
        for (t, d) in target.as_mm_mut().iter_mut().zip(delta.as_mm()) {
            *t += d;
        }
        self.move_to(&target)
    }

    /// Moves to `target`, then taps.
    fn tap_at(&mut self, target: &Position) -> Result<Contact> {
        self.move_to(target)?;
        self.tap()
    }
}

impl<T: CartesianTapper + ?Sized> CartesianTapper for &mut T {
    fn workspace(&self) -> &Workspace {
        (**self).workspace()
    }
    fn contact_shape(&self) -> ContactShape {
        (**self).contact_shape()
    }
    fn position(&self) -> Position {
        (**self).position()
    }
    fn move_to(&mut self, target: &Position) -> Result<Position> {
        (**self).move_to(target)
    }
    fn tap(&mut self) -> Result<Contact> {
        (**self).tap()
    }
}

impl<T: CartesianTapper + ?Sized> CartesianTapper for Box<T> {
    fn workspace(&self) -> &Workspace {
        (**self).workspace()
    }
    fn contact_shape(&self) -> ContactShape {
        (**self).contact_shape()
    }
    fn position(&self) -> Position {
        (**self).position()
    }
    fn move_to(&mut self, target: &Position) -> Result<Position> {
        (**self).move_to(target)
    }
    fn tap(&mut self) -> Result<Contact> {
        (**self).tap()
    }
}
