//! The simulator side of an object swap: [`SetObject`] installs the object on the backend.

use abp_hw::{ObjectChanger, Result};

use crate::{HandSim, ReplayHand, ReplayTapper, TapperSim};

/// An [`ObjectChanger`] that installs the object directly (no operator needed).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SetObject;

impl ObjectChanger<TapperSim> for SetObject {
    fn change_object(
        &mut self,
        backend: &mut TapperSim,
        object: usize,
        _label: &str,
    ) -> Result<()> {
        backend.set_object(object)
    }
}

impl ObjectChanger<HandSim> for SetObject {
    fn change_object(&mut self, backend: &mut HandSim, object: usize, _label: &str) -> Result<()> {
        backend.set_object(object)
    }
}

impl ObjectChanger<ReplayTapper> for SetObject {
    fn change_object(
        &mut self,
        backend: &mut ReplayTapper,
        object: usize,
        _label: &str,
    ) -> Result<()> {
        backend.set_object(object)
    }
}

impl ObjectChanger<ReplayHand> for SetObject {
    fn change_object(
        &mut self,
        backend: &mut ReplayHand,
        object: usize,
        _label: &str,
    ) -> Result<()> {
        backend.set_object(object)
    }
}
