//! The Barrett-hand simulator: proprioception of three fingers, spread and
//! wrist while grasping objects at wrist orientations (paper 002 Sec. 2).

mod params;
mod shapes;
mod sim;

pub use params::{HandObject, HandSimParams, paper_002_objects};
pub use shapes::Shape;
pub use sim::HandSim;
