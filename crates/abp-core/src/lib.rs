#![doc = include_str!("../README.md")]

mod class_move;
mod class_space;
mod contact;
mod error;
mod identity;
mod location;
mod seed;

pub use class_move::{ClassMove, MAX_AXES};
pub use class_space::{ClassSpace, JointClass};
pub use contact::{Contact, ContactRef, ContactSet, FiniteValues, first_non_finite};
pub use error::{CoreError, Result};
pub use identity::Identity;
pub use location::{LocationAxis, LocationGrid};
pub use seed::{SeedStream, derive_seed, stream_rng};
