//! The documented ranges of the numeric flags and config fields, checked
//! before anything is written (`docs/experiments.md`, "Ranges of flags and
//! config fields").
//!
//! Counts that size allocations (trials, episodes, repeats, re-simulated
//! grasps) are bounded twice: by a hard maximum, and by an estimate of the
//! memory the run would hold, refused above [`MEMORY_LIMIT`] with the estimate
//! in the message.

use crate::{ExperimentError, Result};

/// Worker threads may be at most this many times the machine's cores.
pub const MAX_THREADS_PER_CORE: usize = 4;

/// The most memory a run may be estimated to need (8 GiB).
pub const MEMORY_LIMIT: u128 = 8 << 30;

/// Largest trials (or episodes, repeats x trials) of one configuration or part.
pub const MAX_TRIALS: usize = 100_000_000;

/// Largest contact cap of an episode.
pub const MAX_CONTACTS: u32 = 1_000_000;

/// The machine's cores (1 when unknown).
pub fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get)
}

/// The largest `--threads` accepted on this machine.
pub fn max_threads() -> usize {
    MAX_THREADS_PER_CORE * cores()
}

/// Checks `--threads`: `None` (all cores) or `1..=max_threads()`.
pub fn check_threads(threads: Option<usize>) -> Result<()> {
    let Some(n) = threads else { return Ok(()) };
    let max = max_threads();
    if n == 0 || n > max {
        return Err(ExperimentError::InvalidConfig {
            field: "threads",
            reason: format!(
                "{n} is outside 1..={max} ({MAX_THREADS_PER_CORE} x the {} cores of this machine)",
                cores()
            ),
        });
    }
    Ok(())
}

/// Checks a count is in `1..=max`.
pub fn check_count(field: &'static str, value: usize, max: usize) -> Result<()> {
    if value == 0 || value > max {
        return Err(ExperimentError::InvalidConfig {
            field,
            reason: format!("{value} is outside 1..={max}"),
        });
    }
    Ok(())
}

/// Bytes in words: `12.5 GiB`.
pub fn bytes_text(bytes: u128) -> String {
    let gib = bytes as f64 / f64::from(1u32 << 30);
    if gib >= 1.0 {
        format!("{gib:.1} GiB")
    } else {
        format!("{:.1} MiB", bytes as f64 / f64::from(1u32 << 20))
    }
}

/// Refuses a run whose estimated memory `bytes` (`how`: the formula in words)
/// is above [`MEMORY_LIMIT`], naming `field`.
pub fn check_memory(field: &'static str, bytes: u128, how: &str) -> Result<()> {
    if bytes > MEMORY_LIMIT {
        return Err(ExperimentError::InvalidConfig {
            field,
            reason: format!(
                "the run would need about {} ({how}), above the {} limit",
                bytes_text(bytes),
                bytes_text(MEMORY_LIMIT)
            ),
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn threads_are_bounded_by_the_cores() {
        assert!(check_threads(None).is_ok());
        assert!(check_threads(Some(1)).is_ok());
        assert!(check_threads(Some(max_threads())).is_ok());
        for bad in [0, max_threads() + 1, 100_000, usize::MAX] {
            let e = check_threads(Some(bad)).unwrap_err().to_string();
            assert!(e.contains("threads") && e.contains("cores"), "{e}");
        }
    }

    #[test]
    fn memory_estimates_are_in_the_message() {
        assert!(check_memory("trials", MEMORY_LIMIT, "x").is_ok());
        let e = check_memory("trials", 80 * 1_000_000_000_000, "1e12 trials x 80 bytes")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("`trials`") && e.contains("74505.8 GiB") && e.contains("8.0 GiB"),
            "{e}"
        );
        assert!(check_count("trials", 0, 5).is_err());
        assert!(check_count("trials", 6, 5).is_err());
        assert!(check_count("trials", 5, 5).is_ok());
    }
}
