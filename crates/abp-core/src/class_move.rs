//! Integer moves on the location grid: one signed class delta per axis.
//!
//! A policy proposes a [`ClassMove`] ([P000 Eq. 9] in class units), a
//! backend executes it (possibly clamped), and the belief is shifted by the
//! move actually executed [P000 Eq. 10].

use serde::{Deserialize, Serialize};

use crate::{CoreError, Result};

/// Most location axes a grid (and so a move) can have.
pub const MAX_AXES: usize = 4;

/// A signed class delta per location axis (at most [`MAX_AXES`] axes). `Copy`, no allocation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
pub struct ClassMove {
    deltas: [i64; MAX_AXES],
    n_axes: u8,
}

impl ClassMove {
    /// The zero move on a grid of `n_axes` axes.
    pub fn zero(n_axes: usize) -> Self {
        assert!(n_axes <= MAX_AXES, "at most {MAX_AXES} location axes");
        Self {
            deltas: [0; MAX_AXES],
            n_axes: n_axes as u8,
        }
    }

    /// A move from per-axis deltas.
    pub fn new(deltas: &[i64]) -> Result<Self> {
        if deltas.len() > MAX_AXES {
            return Err(CoreError::ShapeMismatch {
                expected: MAX_AXES,
                found: deltas.len(),
            });
        }
        let mut m = Self::zero(deltas.len());
        m.deltas[..deltas.len()].copy_from_slice(deltas);
        Ok(m)
    }

    /// Per-axis deltas.
    pub fn deltas(&self) -> &[i64] {
        &self.deltas[..self.n_axes as usize]
    }

    /// Mutable per-axis deltas.
    pub fn deltas_mut(&mut self) -> &mut [i64] {
        &mut self.deltas[..self.n_axes as usize]
    }

    /// Number of axes.
    pub fn n_axes(&self) -> usize {
        self.n_axes as usize
    }

    /// Whether every delta is zero.
    pub fn is_zero(&self) -> bool {
        self.deltas().iter().all(|&d| d == 0)
    }

    /// The opposite move.
    pub fn reversed(&self) -> Self {
        let mut m = *self;
        m.deltas_mut().iter_mut().for_each(|d| *d = -*d);
        m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn moves_hold_their_deltas() {
        let m = ClassMove::new(&[2, -3]).unwrap();
        assert_eq!(m.deltas(), &[2, -3]);
        assert_eq!(m.reversed().deltas(), &[-2, 3]);
        assert!(!m.is_zero());
        assert!(ClassMove::zero(2).is_zero());
        assert!(ClassMove::new(&[0; 5]).is_err());
    }
}
