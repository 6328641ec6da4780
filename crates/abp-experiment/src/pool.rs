//! The worker pool of a sweep: `--threads N` or all cores. Results do not depend on it.

use crate::{ExperimentError, Result};

/// A rayon pool of `threads` workers (`None`: one per core); `Some(0)` is an error.
pub(crate) fn build_pool(threads: Option<usize>) -> Result<rayon::ThreadPool> {
    let mut b = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        if n == 0 {
            return Err(ExperimentError::InvalidConfig {
                field: "threads",
                reason: "must be at least 1".into(),
            });
        }
        b = b.num_threads(n);
    }
    b.build().map_err(|e| ExperimentError::InvalidConfig {
        field: "threads",
        reason: e.to_string(),
    })
}
