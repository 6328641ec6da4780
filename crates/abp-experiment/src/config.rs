//! Sweep configurations, as front ends (`cargo xtask sweep`, `abp.run_sweep`)
//! name them: RON files that deserialize into typed, validated structs.
//!
//! Every field is optional; an absent field takes the paper's default for the
//! dataset at hand (see `docs/experiments.md` for the reference table). Values a
//! dataset cannot honour (a fixation point on a dataset without location axes,
//! a threshold outside `[0, 1]`) are rejected with an error naming the field.
//!
//! This module only gathers names: each sweep's configuration lives with its
//! sweep (`solid::config`, `rl::config`, `hand::config`), the shared pieces in
//! a leaf module (`source`), the file-level [`SweepFile`] above them
//! (`sweep_file`). No module of the crate imports this one, so it closes no
//! import cycle.

pub use crate::solid::config::{
    ResolvedSolidSweep, SOLID_EPSILON, SolidSweepConfig, check_fixation, default_fixation,
};
pub use crate::source::{DatasetSource, paper_thresholds};
pub use crate::steering::Steering;
pub use crate::sweep_file::SweepFile;
