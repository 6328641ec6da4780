#![doc = include_str!("../README.md")]

mod doubles;
mod error;
mod hand;
mod position;
mod tapper;
mod units;
mod workspace;

pub mod conformance;
pub mod protocol;

pub use doubles::{GraspRecord, ScriptedHand, ScriptedTapper, TapRecord};
pub use error::{DriverError, HwError, Result};
pub use hand::{HAND_CHANNELS, Hand, hand_channel};
pub use position::Position;
pub use protocol::{HandProtocol, ObjectChanger, SweepAxis, SweepProtocol};
pub use tapper::{CartesianTapper, ContactShape};
pub use units::{Degrees, Millimetres};
pub use workspace::{AxisRange, Workspace, WristRange};
