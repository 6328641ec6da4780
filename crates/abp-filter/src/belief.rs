//! The joint 'where-what' posterior `P(c_n | z_{1:t})` over a class space (paper 000, Sec. III).

use abp_core::{ClassSpace, JointClass, MAX_AXES};

use crate::kernel::Marginals;
use crate::{FilterError, Result};

/// The joint posterior `P(x_l, w_i | z_{1:t})` over the `N = N_loc * N_id` classes
/// of a [`ClassSpace`], stored location-major (`n = l * N_id + i`).
///
/// The location `x_l` is the location of the **sensor relative to the object**
/// (paper 000, Sec. III). A belief keeps only the shape of the grid (class
/// counts per axis), so it is cheap to clone, and [`Belief::reset`] returns it
/// to the uniform prior without allocating, for reuse across Monte Carlo trials.
///
/// Invariant: every entry is finite and non-negative and the entries sum to 1
/// (up to rounding). Every mutating method either keeps it or returns an error
/// and leaves the belief unchanged.
#[derive(Debug, Clone)]
pub struct Belief {
    /// `P(c_n | z_{1:t})`, location-major.
    pub(crate) probs: Vec<f64>,
    /// Same length as `probs`; holds the next belief while it is being computed.
    pub(crate) scratch: Vec<f64>,
    /// `N_loc`.
    pub(crate) n_loc: usize,
    /// `N_id`.
    pub(crate) n_id: usize,
    /// Number of location axes (0 ..= `MAX_AXES`).
    pub(crate) n_axes: usize,
    /// Class count per axis; entries past `n_axes` are 1.
    pub(crate) classes: [usize; MAX_AXES],
    /// Stride per axis in the flat location index (first axis slowest); past `n_axes` 1.
    pub(crate) strides: [usize; MAX_AXES],
    /// Marginals of `probs`, computed in the normalisation pass of a Bayes
    /// update (one pass instead of one per marginal); valid iff `marginals_valid`.
    pub(crate) marginals: Marginals,
    /// Whether `marginals` describes the current `probs` (cleared by shifts and resets).
    pub(crate) marginals_valid: bool,
}

/// Beliefs are equal when they have the same shape and the same entries
/// (the scratch buffer is ignored).
impl PartialEq for Belief {
    fn eq(&self, other: &Self) -> bool {
        self.n_id == other.n_id
            && self.axis_classes() == other.axis_classes()
            && self.probs == other.probs
    }
}

impl Belief {
    /// The uniform prior `P(c_n) = 1/N` (paper 000, initialisation of [P000 Eqs. 3-4]).
    pub fn uniform(space: &ClassSpace) -> Self {
        let grid = space.location();
        let n_axes = grid.n_axes();
        let mut classes = [1; MAX_AXES];
        let mut strides = [1; MAX_AXES];
        for (a, axis) in grid.axes().iter().enumerate() {
            classes[a] = axis.classes;
            strides[a] = grid.stride(a);
        }
        let n = space.len();
        Self {
            probs: vec![1.0 / n as f64; n],
            scratch: vec![0.0; n],
            n_loc: space.n_loc(),
            n_id: space.n_id(),
            n_axes,
            classes,
            strides,
            marginals: Marginals::new(space.n_loc(), space.n_id()),
            marginals_valid: false,
        }
    }

    /// A belief over `space` proportional to `weights` (location-major), normalised.
    ///
    /// Errors: wrong length, a NaN, infinite or negative weight, or weights
    /// summing to zero ([`FilterError::DegenerateBelief`]).
    pub fn from_probs(space: &ClassSpace, weights: &[f64]) -> Result<Self> {
        let mut belief = Self::uniform(space);
        belief.set_probs(weights)?;
        Ok(belief)
    }

    /// Replaces the belief with `weights` (location-major), normalised; no allocation.
    ///
    /// Errors as [`Belief::from_probs`]; on error the belief is unchanged.
    pub fn set_probs(&mut self, weights: &[f64]) -> Result<()> {
        self.check_row("probability vector", weights.len())?;
        if let Some((index, &value)) = weights
            .iter()
            .enumerate()
            .find(|&(_, &w)| !(w.is_finite() && w >= 0.0))
        {
            return Err(FilterError::InvalidProbability { index, value });
        }
        self.scratch.copy_from_slice(weights);
        let total = crate::kernel::sum(&self.scratch);
        self.commit_scratch(total, true)
    }

    /// Resets to the uniform prior `1/N` without allocating (start of a new trial).
    pub fn reset(&mut self) {
        let p = 1.0 / self.probs.len() as f64;
        self.probs.fill(p);
        self.marginals_valid = false;
    }

    /// The joint belief `P(c_n | z_{1:t})`, location-major (`n = l * N_id + i`).
    pub fn probs(&self) -> &[f64] {
        &self.probs
    }

    /// Belief of flat location `l` and identity `i`, or `None` outside the space.
    pub fn prob(&self, l: usize, i: usize) -> Option<f64> {
        (l < self.n_loc && i < self.n_id).then(|| self.probs[l * self.n_id + i])
    }

    /// Number of joint classes `N`.
    pub fn len(&self) -> usize {
        self.probs.len()
    }

    /// Always false: a belief has at least one class.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Number of location classes `N_loc`.
    pub fn n_loc(&self) -> usize {
        self.n_loc
    }

    /// Number of identity classes `N_id`.
    pub fn n_id(&self) -> usize {
        self.n_id
    }

    /// Number of location axes.
    pub fn n_axes(&self) -> usize {
        self.n_axes
    }

    /// Class count of each location axis (first axis slowest).
    pub fn axis_classes(&self) -> &[usize] {
        &self.classes[..self.n_axes]
    }

    /// Class on axis `axis` of flat location `l` (row-major, first axis slowest),
    /// or `None` when `l` or `axis` is out of range.
    pub fn coord(&self, l: usize, axis: usize) -> Option<usize> {
        (l < self.n_loc && axis < self.n_axes)
            .then(|| (l / self.strides[axis]) % self.classes[axis])
    }

    /// Whether this belief has the shape of `space` (same axis class counts and `N_id`).
    pub fn matches(&self, space: &ClassSpace) -> bool {
        let grid = space.location();
        self.n_id == space.n_id()
            && self.n_axes == grid.n_axes()
            && grid
                .axes()
                .iter()
                .zip(self.axis_classes())
                .all(|(axis, &c)| axis.classes == c)
    }

    /// The MAP joint class `argmax_n P(c_n | z_{1:t})`; ties go to the lowest index.
    pub fn map_joint(&self) -> JointClass {
        JointClass(crate::kernel::argmax(&self.probs).0)
    }

    /// Errors unless a row of `found` entries fits the class space.
    pub(crate) fn check_row(&self, what: &'static str, found: usize) -> Result<()> {
        if found == self.probs.len() {
            Ok(())
        } else {
            Err(FilterError::ShapeMismatch {
                what,
                expected: self.probs.len(),
                found,
            })
        }
    }

    /// Normalises `scratch` (whose entries sum to `total`) and makes it the belief;
    /// with `marginals`, the marginals are computed in the same pass.
    ///
    /// Errors with [`FilterError::DegenerateBelief`] (belief unchanged) when
    /// `total` is zero, subnormal or not finite.
    pub(crate) fn commit_scratch(&mut self, total: f64, marginals: bool) -> Result<()> {
        if !(total.is_finite() && total >= f64::MIN_POSITIVE) {
            return Err(FilterError::DegenerateBelief { total_mass: total });
        }
        if marginals {
            crate::kernel::scale_with_marginals(
                &mut self.scratch,
                1.0 / total,
                &mut self.marginals,
            );
        } else {
            crate::kernel::scale(&mut self.scratch, 1.0 / total);
        }
        self.marginals_valid = marginals;
        std::mem::swap(&mut self.probs, &mut self.scratch);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use abp_core::Identity;

    fn space() -> ClassSpace {
        abp_testkit::grid_space(&[4, 3], &["a", "b"])
    }

    #[test]
    fn uniform_prior_and_shape() {
        let b = Belief::uniform(&space());
        assert_eq!((b.len(), b.n_loc(), b.n_id(), b.n_axes()), (24, 12, 2, 2));
        assert_eq!(b.axis_classes(), &[4, 3]);
        assert!(b.probs().iter().all(|&p| p == 1.0 / 24.0));
        assert_eq!(b.coord(7, 0), Some(2));
        assert_eq!(b.coord(7, 1), Some(1));
        assert_eq!(b.coord(12, 0), None);
        assert!(b.matches(&space()));
        assert!(!b.matches(
            &ClassSpace::identity_only(Identity::labelled("r", ["a", "b"]).unwrap()).unwrap()
        ));
    }

    #[test]
    fn from_probs_normalises_and_rejects_bad_weights() {
        let s = space();
        let mut w = vec![0.0; 24];
        w[5] = 3.0;
        w[6] = 1.0;
        let b = Belief::from_probs(&s, &w).unwrap();
        assert_eq!(b.prob(2, 1), Some(0.75));
        assert_eq!(b.prob(3, 0), Some(0.25));
        assert_eq!(b.map_joint(), JointClass(5));
        w[0] = -1.0;
        assert_eq!(
            Belief::from_probs(&s, &w),
            Err(FilterError::InvalidProbability {
                index: 0,
                value: -1.0
            })
        );
        assert!(matches!(
            Belief::from_probs(&s, &[0.0; 24]),
            Err(FilterError::DegenerateBelief { total_mass }) if total_mass == 0.0
        ));
        assert!(matches!(
            Belief::from_probs(&s, &[1.0; 3]),
            Err(FilterError::ShapeMismatch {
                expected: 24,
                found: 3,
                ..
            })
        ));
    }

    #[test]
    fn reset_returns_to_uniform() {
        let s = space();
        let mut w = vec![1.0; 24];
        w[3] = 50.0;
        let mut b = Belief::from_probs(&s, &w).unwrap();
        b.reset();
        assert_ne!(b.scratch, Belief::uniform(&s).scratch);
        assert_eq!(b, Belief::uniform(&s));
    }
}
