//! `ArmGrid`: arms laid out on a 2-D grid, e.g. decision threshold x fixation point (paper 001 Sec. II-A).

use crate::{BanditError, Result};

/// A `rows x cols` grid of arms with a row-major flat index `arm = row * cols + col`.
///
/// In paper 001 (Sec. II-A, "Reinforcement learning") each arm is a strategy
/// `(theta(d), x_fix)`: rows are the `N_theta = 13` decision thresholds and columns the
/// `N_loc = 16` fixation points, 208 arms in all. The first axis (rows) is the slowest, as in
/// `abp-core`'s location grids. Nothing here is tied to 13 x 16: any `rows, cols >= 1` works,
/// and [`ArmGrid::flat`] is the `1 x n` grid of an unstructured arm list.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct ArmGrid {
    rows: usize,
    cols: usize,
}

impl ArmGrid {
    /// A grid of `rows x cols` arms.
    ///
    /// # Errors
    /// [`BanditError::NoArms`] if either size is 0; [`BanditError::GridTooLarge`] if `rows * cols` overflows.
    pub fn new(rows: usize, cols: usize) -> Result<Self> {
        if rows == 0 || cols == 0 {
            return Err(BanditError::NoArms { rows, cols });
        }
        if rows.checked_mul(cols).is_none() {
            return Err(BanditError::GridTooLarge { rows, cols });
        }
        Ok(Self { rows, cols })
    }

    /// The `1 x n_arms` grid: a plain list of arms whose neighbours are the adjacent indices.
    ///
    /// # Errors
    /// [`BanditError::NoArms`] if `n_arms == 0`.
    pub fn flat(n_arms: usize) -> Result<Self> {
        Self::new(1, n_arms)
    }

    /// Number of rows (e.g. decision thresholds).
    #[must_use]
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Number of columns (e.g. fixation points).
    #[must_use]
    pub fn cols(&self) -> usize {
        self.cols
    }

    /// Number of arms, `rows * cols` (never 0).
    #[must_use]
    pub fn n_arms(&self) -> usize {
        self.rows * self.cols
    }

    /// Flat arm index of cell `(row, col)`.
    ///
    /// # Errors
    /// [`BanditError::CellOutOfRange`] if the cell is outside the grid.
    pub fn arm(&self, row: usize, col: usize) -> Result<usize> {
        if row >= self.rows || col >= self.cols {
            return Err(BanditError::CellOutOfRange {
                row,
                col,
                rows: self.rows,
                cols: self.cols,
            });
        }
        Ok(row * self.cols + col)
    }

    /// Cell `(row, col)` of a flat arm index.
    ///
    /// # Errors
    /// [`BanditError::ArmOutOfRange`] if `arm >= n_arms()`.
    pub fn cell(&self, arm: usize) -> Result<(usize, usize)> {
        self.check_arm(arm)?;
        Ok((arm / self.cols, arm % self.cols))
    }

    /// The up-to-four grid neighbours of `arm` (row - 1, row + 1, col - 1, col + 1, in that order).
    ///
    /// Allocation-free; corner arms have two neighbours, a `1 x 1` grid none.
    ///
    /// # Errors
    /// [`BanditError::ArmOutOfRange`] if `arm >= n_arms()`.
    pub fn neighbours(&self, arm: usize) -> Result<impl Iterator<Item = usize> + use<>> {
        let (row, col) = self.cell(arm)?;
        let cols = self.cols;
        let up = (row > 0).then(|| arm - cols);
        let down = (row + 1 < self.rows).then_some(arm + cols);
        let left = (col > 0).then(|| arm - 1);
        let right = (col + 1 < cols).then_some(arm + 1);
        Ok([up, down, left, right].into_iter().flatten())
    }

    /// Squared distance between two arms in grid cells, with the row and column offsets
    /// divided by `row_scale` and `col_scale` (kernel length scales).
    ///
    /// # Errors
    /// [`BanditError::ArmOutOfRange`] if either arm is out of range.
    pub fn scaled_sq_distance(
        &self,
        a: usize,
        b: usize,
        row_scale: f64,
        col_scale: f64,
    ) -> Result<f64> {
        let (ra, ca) = self.cell(a)?;
        let (rb, cb) = self.cell(b)?;
        let dr = (ra as f64 - rb as f64) / row_scale;
        let dc = (ca as f64 - cb as f64) / col_scale;
        Ok(dr * dr + dc * dc)
    }

    /// `Ok` if `arm < n_arms()`.
    ///
    /// # Errors
    /// [`BanditError::ArmOutOfRange`] otherwise.
    pub fn check_arm(&self, arm: usize) -> Result<()> {
        if arm < self.n_arms() {
            Ok(())
        } else {
            Err(BanditError::ArmOutOfRange {
                arm,
                n_arms: self.n_arms(),
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_grid_round_trips() {
        let g = ArmGrid::new(13, 16).unwrap();
        assert_eq!(g.n_arms(), 208);
        for arm in 0..208 {
            let (r, c) = g.cell(arm).unwrap();
            assert_eq!(g.arm(r, c).unwrap(), arm);
        }
        assert_eq!(g.arm(12, 15).unwrap(), 207);
        assert_eq!(g.cell(17).unwrap(), (1, 1));
    }

    #[test]
    fn neighbours_closed_form() {
        let g = ArmGrid::new(3, 4).unwrap();
        let n: Vec<_> = g.neighbours(5).unwrap().collect(); // (1, 1)
        assert_eq!(n, vec![1, 9, 4, 6]);
        let corner: Vec<_> = g.neighbours(0).unwrap().collect();
        assert_eq!(corner, vec![4, 1]);
        let last: Vec<_> = g.neighbours(11).unwrap().collect(); // (2, 3)
        assert_eq!(last, vec![7, 10]);
        assert_eq!(
            ArmGrid::new(1, 1).unwrap().neighbours(0).unwrap().count(),
            0
        );
        let flat: Vec<_> = ArmGrid::flat(5).unwrap().neighbours(4).unwrap().collect();
        assert_eq!(flat, vec![3]);
    }

    #[test]
    fn bad_shapes_and_indices() {
        assert_eq!(
            ArmGrid::new(0, 16),
            Err(BanditError::NoArms { rows: 0, cols: 16 })
        );
        assert_eq!(
            ArmGrid::flat(0),
            Err(BanditError::NoArms { rows: 1, cols: 0 })
        );
        assert_eq!(
            ArmGrid::new(usize::MAX, 2),
            Err(BanditError::GridTooLarge {
                rows: usize::MAX,
                cols: 2
            })
        );
        let g = ArmGrid::new(2, 3).unwrap();
        assert_eq!(
            g.arm(2, 0),
            Err(BanditError::CellOutOfRange {
                row: 2,
                col: 0,
                rows: 2,
                cols: 3
            })
        );
        assert!(g.arm(0, 3).is_err());
        assert_eq!(
            g.cell(6),
            Err(BanditError::ArmOutOfRange { arm: 6, n_arms: 6 })
        );
        assert!(g.neighbours(6).is_err());
        assert!(g.scaled_sq_distance(0, 6, 1.0, 1.0).is_err());
        assert_eq!(g.scaled_sq_distance(0, 5, 2.0, 1.0).unwrap(), 0.25 + 4.0);
    }
}
