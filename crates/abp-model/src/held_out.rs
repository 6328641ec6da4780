//! Held-out likelihood rows of the training split: two-fold cross-validation, so an
//! information-gain predictor sees contacts scored by a model that never saw them.
//!
//! Scoring the training contacts with the model trained on them ([P000 Eq. 2] on
//! its own [P000 Eq. 1] histograms) is over-confident: every sample falls in a bin its own
//! contact filled, so the predicted evidence of a move is sharper than the evidence a
//! new contact gives. Here each class's contacts are split by rank (even / odd), a
//! model is trained on each half, and every contact is scored by the other half's model.
//!
//! The one implementation: the sweeps (abp-experiment) and the online sessions
//! (abp-loop's predictors, the bridge, Python) build information-gain predictors from it.

use abp_core::{ClassSpace, ContactSet};

use crate::{HistogramModel, LikelihoodMatrix, Result, ValidHistogramParams};

/// Which fold each contact of `train` belongs to (its rank within its class, mod 2),
/// or `None` when a class has fewer than two contacts (no fold can leave it out).
fn folds(space: &ClassSpace, train: &ContactSet) -> Option<Vec<usize>> {
    let mut fold = vec![0; train.len()];
    for list in train.indices_by_class(space) {
        if list.len() < 2 {
            return None;
        }
        for (rank, &t) in list.iter().enumerate() {
            fold[t] = rank % 2;
        }
    }
    Some(fold)
}

/// The contacts of `train` in each fold, in order, with their positions in `train`.
fn split(train: &ContactSet, fold: &[usize]) -> Result<[(ContactSet, Vec<usize>); 2]> {
    let mut folds = [0, 1].map(|_| {
        (
            ContactSet::empty(train.samples(), train.channels()),
            Vec::new(),
        )
    });
    for (t, (contact, class)) in train.iter().enumerate() {
        let (set, at) = &mut folds[fold[t]];
        set.push(contact, class)?;
        at.push(t);
    }
    Ok(folds)
}

/// Log-likelihood rows (`[train.len(), space.len()]`, [P000 Eq. 2]) of every training
/// contact, each scored by a model trained ([P000 Eq. 1], `params`) on the other fold of
/// its class.
///
/// Returns `None` when some class has fewer than two training contacts; the caller
/// then falls back to in-sample rows.
///
/// # Errors
/// Model errors of either fold (e.g. a shape mismatch).
pub fn held_out_rows(
    space: &ClassSpace,
    train: &ContactSet,
    params: &ValidHistogramParams,
) -> Result<Option<LikelihoodMatrix>> {
    let Some(fold) = folds(space, train) else {
        return Ok(None);
    };
    let n = space.len();
    let folds = split(train, &fold)?;
    let mut data = vec![0.0; train.len() * n];
    for f in 0..2 {
        let (fit, (score, at)) = (&folds[f].0, &folds[1 - f]);
        let model = HistogramModel::train(space, fit, params)?;
        let rows = model.likelihood_matrix(score)?;
        for (r, &t) in at.iter().enumerate() {
            data[t * n..(t + 1) * n].copy_from_slice(rows.row(r));
        }
    }
    Ok(Some(LikelihoodMatrix::new(train.len(), n, data)?))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::HistogramParams;
    use abp_core::{Identity, JointClass, LocationAxis};

    /// Two classes of noisy contacts (50 samples, one channel; triangular noise of
    /// half-width 0.6) around levels 0 and 0.5.
    fn set(per_class: usize) -> (ClassSpace, ContactSet) {
        use rand::RngExt;
        let axis = LocationAxis::new("x", "mm", 0.0, 1.0, 1).unwrap();
        let space = ClassSpace::new(
            vec![axis],
            Identity::new("rod", None, vec!["a".into(), "b".into()], None).unwrap(),
        )
        .unwrap();
        let mut rng = abp_core::stream_rng(3, &[]);
        let mut s = ContactSet::empty(50, 1);
        for c in 0..2 {
            for _ in 0..per_class {
                let values: Vec<f64> = (0..50)
                    .map(|_| {
                        0.5 * c as f64 + 0.6 * (rng.random::<f64>() + rng.random::<f64>() - 1.0)
                    })
                    .collect();
                s.push(
                    abp_core::ContactRef::new(50, 1, &values).unwrap(),
                    JointClass(c),
                )
                .unwrap();
            }
        }
        (space, s)
    }

    #[test]
    fn held_out_rows_are_less_confident_than_in_sample_rows() {
        let (space, train) = set(10);
        let params = HistogramParams {
            bins: 20,
            epsilon: 1e-3,
            ..HistogramParams::default()
        }
        .check()
        .unwrap();
        let held = held_out_rows(&space, &train, &params).unwrap().unwrap();
        let own = HistogramModel::train(&space, &train, &params)
            .unwrap()
            .likelihood_matrix(&train)
            .unwrap();
        assert_eq!((held.rows(), held.cols()), (20, 2));
        let (mut held_sum, mut own_sum) = (0.0, 0.0);
        for t in 0..train.len() {
            let c = train.class(t).0;
            let margin = |m: &LikelihoodMatrix| m.row(t)[c] - m.row(t)[1 - c];
            // The true class still wins on held-out rows ...
            assert!(margin(&held) > 0.0, "contact {t}: {:?}", held.row(t));
            held_sum += margin(&held);
            own_sum += margin(&own);
        }
        // ... but by less, on average, than when each contact is scored in sample.
        assert!(
            held_sum < 0.97 * own_sum,
            "held out {held_sum} vs in sample {own_sum}"
        );
    }

    #[test]
    fn a_class_with_one_contact_has_no_held_out_rows() {
        let (space, train) = set(1);
        let params = HistogramParams::default().check().unwrap();
        assert!(held_out_rows(&space, &train, &params).unwrap().is_none());
    }
}
