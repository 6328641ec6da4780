//! Single-contact classification: a histogram model trained on the training split
//! decides every test tap by its maximum-likelihood joint class [P000 Eqs. 1-2];
//! tallies of identity and location errors overall and per true location class, and the
//! chance level of a uniform random guess.

use abp_core::{ClassSpace, ContactSet, JointClass};
use abp_model::{HistogramModel, LikelihoodMatrix, ValidHistogramParams};

use crate::Result;

/// Sums of decision outcomes over a set of test taps.
#[derive(Debug, Clone, PartialEq)]
pub struct Tally {
    /// Number of test taps.
    pub taps: usize,
    /// Taps whose decided identity is the true one.
    pub identity_correct: usize,
    /// Taps whose decided location class is the true one (every axis).
    pub location_correct: usize,
    /// Sum of identity errors ([`abp_core::Identity::error`]: `|value|` differences in
    /// the identity unit when the identities have values, else 0/1 misclassifications).
    pub identity_error_sum: f64,
    /// Per location axis, sum of `|true - decided|` location values, in the axis unit.
    pub location_error_sum: Vec<f64>,
}

fn ratio(sum: f64, n: usize) -> Option<f64> {
    (n > 0).then(|| sum / n as f64)
}

impl Tally {
    /// An empty tally over `n_axes` location axes.
    pub fn new(n_axes: usize) -> Self {
        Self {
            taps: 0,
            identity_correct: 0,
            location_correct: 0,
            identity_error_sum: 0.0,
            location_error_sum: vec![0.0; n_axes],
        }
    }

    /// Adds `other` into `self`.
    pub fn merge(&mut self, other: &Tally) {
        self.taps += other.taps;
        self.identity_correct += other.identity_correct;
        self.location_correct += other.location_correct;
        self.identity_error_sum += other.identity_error_sum;
        for (a, b) in self
            .location_error_sum
            .iter_mut()
            .zip(&other.location_error_sum)
        {
            *a += b;
        }
    }

    /// Fraction of taps with the right identity (`None` without taps).
    pub fn identity_accuracy(&self) -> Option<f64> {
        ratio(self.identity_correct as f64, self.taps)
    }

    /// Fraction of taps with the right location class (`None` without taps).
    pub fn location_accuracy(&self) -> Option<f64> {
        ratio(self.location_correct as f64, self.taps)
    }

    /// Mean identity error (`None` without taps).
    pub fn identity_error(&self) -> Option<f64> {
        ratio(self.identity_error_sum, self.taps)
    }

    /// Mean absolute location error along `axis`, in its unit (`None` without taps).
    ///
    /// # Panics
    /// If `axis` is not an axis of the tally.
    pub fn location_mae(&self, axis: usize) -> Option<f64> {
        ratio(self.location_error_sum[axis], self.taps)
    }
}

/// What a uniform random guess of the joint class would score on the same test taps.
#[derive(Debug, Clone, PartialEq)]
pub struct Chance {
    /// `1 / N_id`.
    pub identity_accuracy: f64,
    /// `1 / N_loc`.
    pub location_accuracy: f64,
    /// Mean identity error of a uniform guess, averaged over the test taps.
    pub identity_error: f64,
    /// Per axis, mean absolute location error of a uniform guess, averaged over the test taps.
    pub location_mae: Vec<f64>,
}

/// Mean `|c - u| * step` over a uniform guess `u` of `n` classes on an axis, for true class `c`:
/// `step * (c(c+1)/2 + (n-1-c)(n-c)/2) / n`.
pub fn chance_axis_error(c: usize, n: usize, step: f64) -> f64 {
    let (c, n) = (c as f64, n as f64);
    step * (c * (c + 1.0) / 2.0 + (n - 1.0 - c) * (n - c) / 2.0) / n
}

/// Single-contact classification results of a dataset.
#[derive(Debug, Clone, PartialEq)]
pub struct Accuracy {
    /// Over all test taps.
    pub overall: Tally,
    /// Per true location class `l` (flat index of the location grid).
    pub per_location: Vec<Tally>,
    /// Chance level over the same taps.
    pub chance: Chance,
    /// Identity confusion counts, `confusion[truth * N_id + decided]`.
    pub confusion: Vec<usize>,
    /// The model parameters used.
    pub model: ValidHistogramParams,
}

/// Index of the largest entry (the first one on ties); `None` when no entry is finite.
fn argmax(row: &[f64]) -> Option<usize> {
    let mut best: Option<(usize, f64)> = None;
    for (n, &v) in row.iter().enumerate() {
        if v.is_finite() && best.is_none_or(|(_, b)| v > b) {
            best = Some((n, v));
        }
    }
    best.map(|(n, _)| n)
}

/// Trains a histogram model on `train` and decides every tap of `test` by the joint
/// class of largest likelihood `log P(z_t | c_n)` ([P000 Eq. 2]; a flat prior, so
/// this is the single-contact MAP decision), tallying the outcomes.
///
/// # Errors
/// Training and likelihood errors of [`HistogramModel`];
/// [`ExperimentError::NonFiniteLikelihood`](crate::ExperimentError::NonFiniteLikelihood)
/// when a test tap has no finite likelihood.
pub fn single_contact_accuracy(
    space: &ClassSpace,
    train: &ContactSet,
    test: &ContactSet,
    params: &ValidHistogramParams,
) -> Result<Accuracy> {
    let model = HistogramModel::train(space, train, params)?;
    let matrix = model.likelihood_matrix(test)?;
    tally(space, test, &matrix, *params)
}

fn tally(
    space: &ClassSpace,
    test: &ContactSet,
    matrix: &LikelihoodMatrix,
    model: ValidHistogramParams,
) -> Result<Accuracy> {
    let grid = space.location();
    let identity = space.identity();
    let (n_axes, n_id) = (grid.n_axes(), space.n_id());
    let mut per_location = vec![Tally::new(n_axes); grid.len()];
    let mut confusion = vec![0usize; n_id * n_id];
    let mut chance_id = 0.0;
    let mut chance_loc = vec![0.0; n_axes];
    // Chance identity error of each true identity, mean over a uniform guess.
    let chance_id_of: Vec<f64> = (0..n_id)
        .map(|i| (0..n_id).map(|j| identity.error(i, j)).sum::<f64>() / n_id as f64)
        .collect();
    for t in 0..test.len() {
        let truth = test.class(t);
        let decided = JointClass(
            argmax(matrix.row(t)).ok_or(crate::ExperimentError::NonFiniteLikelihood { row: t })?,
        );
        let (l, i) = (space.loc_of(truth), space.id_of(truth));
        let (ld, id) = (space.loc_of(decided), space.id_of(decided));
        let tally = &mut per_location[l];
        tally.taps += 1;
        tally.identity_correct += usize::from(i == id);
        tally.location_correct += usize::from(l == ld);
        tally.identity_error_sum += identity.error(i, id);
        for (a, axis) in grid.axes().iter().enumerate() {
            let (c, cd) = (grid.coord(l, a), grid.coord(ld, a));
            tally.location_error_sum[a] += (c as f64 - cd as f64).abs() * axis.step;
            chance_loc[a] += chance_axis_error(c, axis.classes, axis.step);
        }
        confusion[i * n_id + id] += 1;
        chance_id += chance_id_of[i];
    }
    let mut overall = Tally::new(n_axes);
    for t in &per_location {
        overall.merge(t);
    }
    let taps = test.len().max(1) as f64;
    let chance = Chance {
        identity_accuracy: 1.0 / n_id as f64,
        location_accuracy: 1.0 / grid.len() as f64,
        identity_error: chance_id / taps,
        location_mae: chance_loc.iter().map(|s| s / taps).collect(),
    };
    Ok(Accuracy {
        overall,
        per_location,
        chance,
        confusion,
        model,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use abp_core::{Identity, LocationAxis};

    #[test]
    fn chance_axis_error_matches_brute_force() {
        for n in 1..8 {
            for c in 0..n {
                let brute = (0..n)
                    .map(|u| (c as f64 - u as f64).abs() * 0.5)
                    .sum::<f64>()
                    / n as f64;
                assert!(
                    (chance_axis_error(c, n, 0.5) - brute).abs() < 1e-12,
                    "c={c} n={n}"
                );
            }
        }
    }

    #[test]
    fn argmax_takes_the_first_finite_maximum() {
        assert_eq!(argmax(&[1.0, 3.0, 3.0, 2.0]), Some(1));
        assert_eq!(argmax(&[f64::NEG_INFINITY, f64::NAN, -5.0]), Some(2));
        assert_eq!(argmax(&[f64::NAN]), None);
        assert_eq!(argmax(&[]), None);
    }

    #[test]
    fn tally_counts_a_hand_made_matrix() {
        let x = LocationAxis::new("x", "mm", 0.0, 2.0, 3).unwrap();
        let id = Identity::new(
            "d",
            Some("mm".into()),
            vec!["a".into(), "b".into()],
            Some(vec![4.0, 10.0]),
        )
        .unwrap();
        let space = ClassSpace::new(vec![x], id).unwrap();
        // Three taps: (l0, a) decided (l0, a); (l1, b) decided (l2, a); (l2, b) decided (l2, b).
        let classes = vec![space.joint(0, 0), space.joint(1, 1), space.joint(2, 1)];
        let test = ContactSet::new(1, 1, vec![0.0; 3], classes).unwrap();
        let mut data = vec![-9.0; 3 * 6];
        data[space.joint(0, 0).0] = -1.0;
        data[6 + space.joint(2, 0).0] = -1.0;
        data[12 + space.joint(2, 1).0] = -1.0;
        let matrix = LikelihoodMatrix::new(3, 6, data).unwrap();
        let acc = tally(&space, &test, &matrix, ValidHistogramParams::default()).unwrap();
        assert_eq!(acc.overall.taps, 3);
        assert_eq!(acc.overall.identity_correct, 2);
        assert_eq!(acc.overall.location_correct, 2);
        assert!((acc.overall.identity_error().unwrap() - 2.0).abs() < 1e-12);
        assert!((acc.overall.location_mae(0).unwrap() - 2.0 / 3.0).abs() < 1e-12);
        assert_eq!(acc.per_location[1].identity_accuracy(), Some(0.0));
        assert_eq!(acc.per_location[1].location_mae(0), Some(2.0));
        assert_eq!(acc.confusion, vec![1, 0, 1, 1]);
        assert_eq!(acc.chance.identity_accuracy, 0.5);
        assert!((acc.chance.identity_error - 3.0).abs() < 1e-12);
        let want = (chance_axis_error(0, 3, 2.0)
            + chance_axis_error(1, 3, 2.0)
            + chance_axis_error(2, 3, 2.0))
            / 3.0;
        assert!((acc.chance.location_mae[0] - want).abs() < 1e-12);
        let mut bad = matrix.into_vec();
        bad[6..12].fill(f64::NAN);
        let bad = LikelihoodMatrix::new(3, 6, bad).unwrap();
        assert!(matches!(
            tally(&space, &test, &bad, ValidHistogramParams::default()),
            Err(crate::ExperimentError::NonFiniteLikelihood { row: 1 })
        ));
    }
}
