//! Running mean and standard error, accumulated in a fixed order so results
//! are bit-identical whatever the thread count.

use serde::{Deserialize, Serialize};

/// Mean and standard error of a sample, accumulated one value at a time.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct MeanSe {
    /// Number of values.
    pub n: u64,
    /// Sum of the values.
    pub sum: f64,
    /// Sum of the squared values.
    pub sum_sq: f64,
}

impl MeanSe {
    /// Adds one value.
    pub fn push(&mut self, x: f64) {
        self.n += 1;
        self.sum += x;
        self.sum_sq += x * x;
    }

    /// Adds every value of `other` (merging two accumulators).
    pub fn merge(&mut self, other: &MeanSe) {
        self.n += other.n;
        self.sum += other.sum;
        self.sum_sq += other.sum_sq;
    }

    /// Sample mean (NaN-free: 0 for an empty accumulator).
    pub fn mean(&self) -> f64 {
        if self.n == 0 {
            0.0
        } else {
            self.sum / self.n as f64
        }
    }

    /// Standard error of the mean, `sqrt(s^2 / n)` with the unbiased sample variance `s^2`
    /// (0 for fewer than two values).
    pub fn se(&self) -> f64 {
        if self.n < 2 {
            return 0.0;
        }
        let n = self.n as f64;
        let var = ((self.sum_sq - self.sum * self.sum / n) / (n - 1.0)).max(0.0);
        (var / n).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mean_and_se_match_closed_form() {
        let mut m = MeanSe::default();
        for x in [1.0, 2.0, 3.0, 4.0] {
            m.push(x);
        }
        assert_eq!(m.mean(), 2.5);
        // sample variance 5/3, se = sqrt(5/12)
        assert!((m.se() - (5.0f64 / 12.0).sqrt()).abs() < 1e-12);
        let mut a = MeanSe::default();
        a.push(1.0);
        a.push(2.0);
        let mut b = MeanSe::default();
        b.push(3.0);
        b.push(4.0);
        a.merge(&b);
        assert_eq!(a, m);
        assert_eq!(MeanSe::default().mean(), 0.0);
    }
}
