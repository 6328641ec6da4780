//! The manifest of a sweep whose parts are timed by part file name (the RL and
//! hand sweeps): one generic struct over the resolved configuration and the
//! timings, and one [`SweepManifest`] implementation for both.

use std::collections::BTreeMap;
use std::path::PathBuf;

use abp_core::ClassSpace;
use serde::{Deserialize, Serialize, de::DeserializeOwned};

use crate::Result;
use crate::output::{RunIdentity, Shard, SweepIdentity};
use crate::runner::{PartSpec, RunTimes, SweepManifest};

/// The timings of a [`PartsManifest`]: preparation, seconds per part file, and
/// whatever a sweep sums per timing group.
pub trait PartTimings: Default + Clone + Serialize + DeserializeOwned + Send + Sync {
    /// Seconds per finished part, by part file name.
    fn parts_s(&self) -> &BTreeMap<String, f64>;
    /// The same, to record into.
    fn parts_s_mut(&mut self) -> &mut BTreeMap<String, f64>;
    /// What a merge keeps when it forgets the part timings (the preparation).
    fn cleared(&self) -> Self;
    /// `previous` (an earlier run of the folder) with this run's preparation.
    fn carried(&self, previous: &Self) -> Self;
    /// Records that a part of `group` took `seconds` (groups of one part).
    fn record_group(&mut self, _group: &str, _seconds: f64) {}
    /// Records the wall time of a run's timing groups.
    fn record_run(&mut self, run: &RunTimes);
}

/// `manifest.ron` of a sweep folder: kind, resolved configuration, dataset,
/// source revision, shard and timings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PartsManifest<C, T> {
    /// The sweep's kind (`"rl"`, `"hand"`).
    pub kind: String,
    /// The resolved configuration.
    pub config: C,
    /// The class space of the dataset.
    pub space: ClassSpace,
    /// Dataset folder used.
    pub dataset_dir: PathBuf,
    /// Dataset content checksum.
    pub dataset_checksum: String,
    /// Source revision, when known.
    pub git_revision: Option<String>,
    /// Shard this folder holds (`None`: all parts).
    #[serde(default)]
    pub shard: Option<Shard>,
    /// Timings.
    pub timings: T,
}

impl<C: Serialize, T> SweepIdentity for PartsManifest<C, T> {
    fn identity(&self) -> Result<RunIdentity> {
        RunIdentity::new(&self.kind, &self.config, &self.dataset_checksum, self.shard)
    }
}

/// The part file name (under `parts/`) of a part.
fn file_name(part: &PartSpec) -> &str {
    part.file.strip_prefix("parts/").unwrap_or(&part.file)
}

impl<C, T> SweepManifest for PartsManifest<C, T>
where
    C: Serialize + DeserializeOwned + Clone + Send + Sync,
    T: PartTimings,
{
    fn shard(&self) -> Option<Shard> {
        self.shard
    }

    fn set_shard(&mut self, shard: Option<Shard>) {
        self.shard = shard;
    }

    fn carry_timings(&mut self, previous: &Self) {
        self.timings = self.timings.carried(&previous.timings);
    }

    fn clear_timings(&mut self) {
        self.timings = self.timings.cleared();
    }

    fn part_seconds(&self, _index: usize, part: &PartSpec) -> Option<f64> {
        self.timings.parts_s().get(file_name(part)).copied()
    }

    fn record_part(&mut self, _index: usize, part: &PartSpec, seconds: f64) {
        self.timings
            .parts_s_mut()
            .insert(file_name(part).to_string(), seconds);
        self.timings.record_group(part.group, seconds);
    }

    fn record_run(&mut self, run: &RunTimes) {
        self.timings.record_run(run);
    }
}
