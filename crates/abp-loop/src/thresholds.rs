//! Progress of one trial through an ascending list of identity thresholds.
//!
//! The stop rule itself is [`abp_filter::stop_decision`] ([P000 Eq. 7] =
//! [P002 Eq. 6]); this module only walks the list, so that one trial serves
//! every threshold a policy that does not read the threshold would stop at.

use abp_filter::stop_decision;

use crate::{LoopError, Result};

/// Errors unless `thresholds` is non-empty, ascending and inside (0, 1).
pub(crate) fn check_thresholds(thresholds: &[f64]) -> Result<()> {
    let invalid = |reason: String| LoopError::InvalidParams {
        field: "thresholds",
        reason,
    };
    if thresholds.is_empty() {
        return Err(invalid("give at least one threshold".into()));
    }
    if let Some(t) = thresholds.iter().find(|t| !(**t > 0.0 && **t < 1.0)) {
        return Err(invalid(format!("{t} is outside (0, 1)")));
    }
    if thresholds.windows(2).any(|w| w[1] < w[0]) {
        return Err(invalid(format!("{thresholds:?} is not ascending")));
    }
    Ok(())
}

/// Which thresholds of a trial are decided.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub(crate) struct Progress {
    /// Index of the first threshold not yet decided.
    pub(crate) next: usize,
}

impl Progress {
    /// Whether every threshold of `thresholds` is decided.
    pub(crate) fn all_decided(self, thresholds: &[f64]) -> bool {
        self.next >= thresholds.len()
    }

    /// Decides every not-yet-decided threshold that the largest entry of
    /// `marginal` strictly exceeds [P000 Eq. 7]; returns the indices decided
    /// now and the MAP identity they decide.
    pub(crate) fn cross(
        &mut self,
        marginal: &[f64],
        thresholds: &[f64],
    ) -> Option<(std::ops::Range<usize>, usize)> {
        let start = self.next;
        let mut identity = None;
        while let Some(&theta) = thresholds.get(self.next) {
            match stop_decision(marginal, theta) {
                Some(i) => {
                    identity = Some(i);
                    self.next += 1;
                }
                None => break,
            }
        }
        identity.map(|i| (start..self.next, i))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crossing_decides_every_threshold_below_the_largest_belief_strictly() {
        let t = [0.5, 0.7, 0.9];
        let mut p = Progress::default();
        assert_eq!(p.cross(&[0.5, 0.5], &t), None, "0.5 is not above 0.5");
        assert_eq!(p.cross(&[0.2, 0.8], &t), Some((0..2, 1)));
        assert!(!p.all_decided(&t));
        assert_eq!(p.cross(&[0.85, 0.15], &t), None);
        assert_eq!(p.cross(&[0.95, 0.05], &t), Some((2..3, 0)));
        assert!(p.all_decided(&t));
        assert_eq!(p.cross(&[1.0, 0.0], &t), None);
    }

    #[test]
    fn thresholds_must_be_ascending_and_inside_the_unit_interval() {
        check_thresholds(&[0.1, 0.5, 0.5, 0.99]).unwrap();
        for bad in [&[][..], &[0.0], &[1.0], &[0.5, 0.4], &[f64::NAN]] {
            let e = check_thresholds(bad).unwrap_err().to_string();
            assert!(e.contains("`thresholds`"), "{e}");
        }
    }
}
