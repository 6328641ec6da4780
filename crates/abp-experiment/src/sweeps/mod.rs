//! The sweeps end to end, above the experiments and the reports: each sweep's
//! experiment on the one runner ([`crate::runner::Sweep`]), published by its
//! report ([`crate::runner::Publish`]); the run, merge and repeated-runs entry
//! points. The public names are re-exported as `crate::solid`, `crate::rl` and
//! `crate::hand`.

pub mod hand;
pub mod palpation;
mod plan;
pub mod rl;
pub mod solid;
