//! `Valid<P>`: a parameter set that passed its `check()`.

use std::ops::Deref;

/// Parameters `P` that passed `P::check()`; only the `check()` methods of this crate build one.
///
/// Learner constructors take `Valid<XParams>`, so an algorithm never sees an unchecked value
/// ("parse, don't validate"). Read the fields through [`Deref`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Valid<P>(P);

impl<P> Valid<P> {
    /// Wrap parameters whose `check()` succeeded (crate-internal: only `check()` calls this).
    pub(crate) fn new_checked(params: P) -> Self {
        Self(params)
    }

    /// The checked parameters, unwrapped.
    pub fn into_inner(self) -> P {
        self.0
    }
}

impl<P> Deref for Valid<P> {
    type Target = P;

    fn deref(&self) -> &P {
        &self.0
    }
}

impl<P> AsRef<P> for Valid<P> {
    fn as_ref(&self) -> &P {
        &self.0
    }
}
