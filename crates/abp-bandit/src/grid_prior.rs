//! The Gaussian-process prior over an [`ArmGrid`] shared by [`GridGpUcb`](crate::GridGpUcb)
//! and [`GridGpThompson`](crate::GridGpThompson), and their coarse initial design.

use crate::{ArmGrid, BanditError, Result};

/// Kernel fields of a grid prior, in reward units and grid cells.
pub(crate) struct GridKernel {
    pub(crate) offset_std: f64,
    pub(crate) signal_std: f64,
    pub(crate) row_length: f64,
    pub(crate) col_length: f64,
    /// Std of an independent per-arm term (0 for none).
    pub(crate) arm_std: f64,
}

impl GridKernel {
    /// The prior covariance of the arm means, row-major `n_arms x n_arms`:
    /// `K[a, b] = offset_std^2 + signal_std^2 exp(-d2(a, b) / 2) + [a = b] arm_std^2`,
    /// `d2` the squared grid distance with rows scaled by `row_length` and columns by
    /// `col_length` ([`ArmGrid::scaled_sq_distance`]).
    ///
    /// # Errors
    /// [`BanditError::GridTooLarge`] if `n_arms^2` overflows `usize`.
    pub(crate) fn covariance(&self, grid: ArmGrid) -> Result<Vec<f64>> {
        let n = grid.n_arms();
        let n2 = n.checked_mul(n).ok_or(BanditError::GridTooLarge {
            rows: grid.rows(),
            cols: grid.cols(),
        })?;
        let offset = self.offset_std * self.offset_std;
        let signal = self.signal_std * self.signal_std;
        let arm_var = self.arm_std * self.arm_std;
        let mut cov = Vec::with_capacity(n2);
        for a in 0..n {
            for b in 0..n {
                let d2 = grid.scaled_sq_distance(a, b, self.row_length, self.col_length)?;
                let own = if a == b { arm_var } else { 0.0 };
                cov.push(offset + signal * (-0.5 * d2).exp() + own);
            }
        }
        Ok(cov)
    }
}

/// The arms of the coarse initial design: every `stride`-th row and column (none for 0).
pub(crate) fn design_mask(grid: ArmGrid, stride: usize) -> Vec<bool> {
    (0..grid.n_arms())
        .map(|a| {
            let (row, col) = (a / grid.cols(), a % grid.cols());
            stride > 0 && row % stride == 0 && col % stride == 0
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn covariance_is_the_kernel_and_design_takes_every_stride_cell() {
        let grid = ArmGrid::new(3, 4).unwrap();
        let k = GridKernel {
            offset_std: 2.0,
            signal_std: 1.0,
            row_length: 1.0,
            col_length: 2.0,
            arm_std: 0.5,
        };
        let cov = k.covariance(grid).unwrap();
        assert_eq!(cov.len(), 144);
        // Diagonal: offset^2 + signal^2 + arm^2.
        assert!((cov[0] - (4.0 + 1.0 + 0.25)).abs() < 1e-12);
        // Arms 0 = (0, 0) and 1 = (0, 1): d2 = (1 / 2)^2.
        assert!((cov[1] - (4.0 + (-0.125f64).exp())).abs() < 1e-12);
        assert_eq!(cov[1], cov[12]);
        let mask = design_mask(grid, 2);
        let chosen: Vec<usize> = (0..12).filter(|&a| mask[a]).collect();
        assert_eq!(chosen, vec![0, 2, 8, 10]);
        assert!(design_mask(grid, 0).iter().all(|&d| !d));
    }
}
