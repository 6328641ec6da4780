//! Swapping the object under the sensor: an operator action on a real robot,
//! a field assignment in a simulator.

use crate::Result;

/// Puts object `object` (identity index, label `label`) in front of `backend`.
///
/// A simulator implements it by setting its object; a real rig would prompt an
/// operator and wait for confirmation. Closures `FnMut(&mut B, usize, &str) -> Result<()>`
/// implement it.
pub trait ObjectChanger<B: ?Sized> {
    /// Installs object `object` before its data are collected.
    fn change_object(&mut self, backend: &mut B, object: usize, label: &str) -> Result<()>;
}

impl<B: ?Sized, F> ObjectChanger<B> for F
where
    F: FnMut(&mut B, usize, &str) -> Result<()>,
{
    fn change_object(&mut self, backend: &mut B, object: usize, label: &str) -> Result<()> {
        self(backend, object, label)
    }
}
