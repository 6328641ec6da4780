//! The worker pool of a sweep: `--threads N` or all cores. Results do not depend on it.

use crate::{ExperimentError, Result};

/// A rayon pool of `threads` workers (`None`: one per core); outside
/// `1..=`[`max_threads`](crate::limits::max_threads) is an error.
pub(crate) fn build_pool(threads: Option<usize>) -> Result<rayon::ThreadPool> {
    crate::limits::check_threads(threads)?;
    let mut b = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        b = b.num_threads(n);
    }
    b.build().map_err(|e| ExperimentError::InvalidConfig {
        field: "threads",
        reason: e.to_string(),
    })
}
