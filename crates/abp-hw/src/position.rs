//! Tapper positions: one coordinate in mm per location axis, `Copy` and allocation-free.

use abp_core::MAX_AXES;
use serde::{Deserialize, Serialize};

use crate::{HwError, Millimetres, Result};

/// A tapper position: one coordinate (mm) per axis, at most [`MAX_AXES`] axes.
///
/// The 2-D task of paper 000 Sec. IV uses axis 0 = `x` (horizontal, along the
/// fingertip) and axis 1 = `y` (vertical, the tapping direction); the 1-D task of
/// paper 001 Sec. II-B has the single axis `x`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(try_from = "Vec<f64>", into = "Vec<f64>")]
pub struct Position {
    coords_mm: [f64; MAX_AXES],
    n_axes: u8,
}

impl TryFrom<Vec<f64>> for Position {
    type Error = HwError;
    fn try_from(v: Vec<f64>) -> Result<Self> {
        Self::new(&v)
    }
}

impl From<Position> for Vec<f64> {
    fn from(p: Position) -> Self {
        p.as_mm().to_vec()
    }
}

impl Position {
    /// A position from per-axis coordinates in mm (at most [`MAX_AXES`]).
    pub fn new(coords_mm: &[f64]) -> Result<Self> {
        if coords_mm.len() > MAX_AXES {
            return Err(HwError::AxisMismatch {
                expected: MAX_AXES,
                found: coords_mm.len(),
            });
        }
        let mut p = Self {
            coords_mm: [0.0; MAX_AXES],
            n_axes: coords_mm.len() as u8,
        };
        p.coords_mm[..coords_mm.len()].copy_from_slice(coords_mm);
        Ok(p)
    }

    /// A position from typed coordinates.
    pub fn from_mm(coords: &[Millimetres]) -> Result<Self> {
        let mut raw = [0.0; MAX_AXES];
        if coords.len() > MAX_AXES {
            return Err(HwError::AxisMismatch {
                expected: MAX_AXES,
                found: coords.len(),
            });
        }
        for (r, c) in raw.iter_mut().zip(coords) {
            *r = c.0;
        }
        Self::new(&raw[..coords.len()])
    }

    /// The origin (all zeros) of an `n_axes`-axis space, `n_axes <= MAX_AXES`.
    pub fn zeros(n_axes: usize) -> Result<Self> {
        if n_axes > MAX_AXES {
            return Err(HwError::AxisMismatch {
                expected: MAX_AXES,
                found: n_axes,
            });
        }
        Self::new(&[0.0; MAX_AXES][..n_axes])
    }

    /// Number of axes.
    pub fn n_axes(&self) -> usize {
        self.n_axes as usize
    }

    /// Coordinates in mm, one per axis.
    pub fn as_mm(&self) -> &[f64] {
        &self.coords_mm[..self.n_axes as usize]
    }

    /// Mutable coordinates in mm.
    pub fn as_mm_mut(&mut self) -> &mut [f64] {
        &mut self.coords_mm[..self.n_axes as usize]
    }

    /// Coordinate of `axis`, or `None` when the position has fewer axes.
    pub fn get(&self, axis: usize) -> Option<Millimetres> {
        self.as_mm().get(axis).copied().map(Millimetres)
    }

    /// Largest per-axis absolute difference to `other` in mm (`inf` if the axis counts differ).
    pub fn max_abs_diff(&self, other: &Position) -> f64 {
        if self.n_axes != other.n_axes {
            return f64::INFINITY;
        }
        self.as_mm()
            .iter()
            .zip(other.as_mm())
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn positions_hold_their_coordinates() {
        let p = Position::new(&[1.5, 2.0]).unwrap();
        assert_eq!(p.n_axes(), 2);
        assert_eq!(p.get(1), Some(Millimetres(2.0)));
        assert_eq!(p.get(2), None);
        assert_eq!(
            Position::from_mm(&[Millimetres(1.5), Millimetres(2.0)]).unwrap(),
            p
        );
        assert!(Position::new(&[0.0; 5]).is_err());
        assert!(Position::zeros(5).is_err());
        assert_eq!(Position::zeros(2).unwrap().as_mm(), &[0.0, 0.0]);
        let q = Position::new(&[1.0, 2.5]).unwrap();
        assert_eq!(p.max_abs_diff(&q), 0.5);
        assert!(p.max_abs_diff(&Position::zeros(1).unwrap()).is_infinite());
        let back: Position = ron::from_str(&ron::to_string(&p).unwrap()).unwrap();
        assert_eq!(back, p);
    }
}
