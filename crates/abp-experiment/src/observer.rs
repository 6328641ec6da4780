//! Observer hooks of long runs: progress bars, logs and checkpoints plug in here.

/// Receives progress events of a sweep. Every method has a no-op default.
pub trait SweepObserver: Sync {
    /// The sweep is prepared: `configs` configurations of `trials` trials each will run.
    fn planned(&self, _configs: usize, _trials: usize) {}
    /// Configuration `index` (described by `label`) is skipped because it is already done.
    fn skipped(&self, _index: usize, _label: &str) {}
    /// Configuration `index` starts.
    fn started(&self, _index: usize, _label: &str) {}
    /// One trial finished (called from worker threads).
    fn trial_done(&self) {}
    /// Configuration `index` finished in `seconds`.
    fn finished(&self, _index: usize, _label: &str, _seconds: f64) {}
}

/// An observer that ignores every event.
#[derive(Debug, Clone, Copy, Default)]
pub struct Silent;

impl SweepObserver for Silent {}
