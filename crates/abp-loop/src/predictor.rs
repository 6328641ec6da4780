//! Contact predictors of the information-gain policies, built from a training split
//! the way the sweeps build them: every training contact scored by a model that never
//! saw it (two-fold cross-validation, [`abp_model::held_out_rows`]), or in sample when a
//! class has a single training contact. The test split is never used.
//!
//! - [`tapper_predictor`]: one action, `k` rows per joint class (location-steered
//!   information gain over moves, [P000 Eq. 10] shifts the belief per candidate move);
//! - [`action_predictor`]: one action per model action, every training contact of
//!   (action, object) adds its object row [P002 Eq. 3] scored at its own action.

use abp_core::{ContactSet, JointClass};
use abp_model::{HistogramModel, LikelihoodMatrix, held_out_rows};
use abp_policy::{ContactPredictor, PolicyError};

use crate::{ActionModel, ActionModelKind, LoopError, Result};

/// Rows per joint class of the SOLID sweep's information-gain predictor.
pub const TAPPER_PREDICTOR_ROWS: usize = 2;

/// Held-out rows of `train` under `model`'s space and parameters, or `model`'s own
/// rows when some class has fewer than two training contacts. The flag says whether
/// the rows are held out.
///
/// Errors: `train`'s contacts or labels do not fit the model.
pub fn training_rows(
    model: &HistogramModel,
    train: &ContactSet,
) -> Result<(LikelihoodMatrix, bool)> {
    Ok(match held_out_rows(model.space(), train, model.params())? {
        Some(rows) => (rows, true),
        None => {
            tracing::warn!(
                "a class has one training contact: the information-gain predictor uses in-sample rows"
            );
            (model.likelihood_matrix(train)?, false)
        }
    })
}

fn missing(what: String) -> LoopError {
    LoopError::NoPredictorRows { what }
}

/// The one-action predictor of information gain over moves: for every joint class `c`
/// of `model`, `k` (at most the class's contact count) training rows spread evenly over
/// the class's contacts of `train` (labelled with `model`'s joint classes).
///
/// Errors: `k == 0`, a class without training contacts, or `train` not fitting `model`.
pub fn tapper_predictor(
    model: &HistogramModel,
    train: &ContactSet,
    k: usize,
) -> Result<ContactPredictor> {
    if k == 0 {
        return Err(LoopError::InvalidParams {
            field: "k",
            reason: "at least one predictor row per class".into(),
        });
    }
    let space = model.space();
    let (rows, _) = training_rows(model, train)?;
    let mut builder = ContactPredictor::builder(1, space.len())?;
    for (c, list) in train.indices_by_class(space).iter().enumerate() {
        if list.is_empty() {
            return Err(missing(format!("joint class {c}")));
        }
        let take = k.min(list.len());
        for j in 0..take {
            builder.push_log_row(0, c, rows.row(list[j * list.len() / take]))?;
        }
    }
    Ok(builder.build()?)
}

/// The predictor of information gain over actions: every contact of `train` (labelled
/// with the joint (action, object) classes of `model`'s data space) adds its held-out
/// object row, scored at its own action, to (its action, its object).
///
/// Errors: an (action, object) pair without training contacts, or `train` not fitting
/// `model`.
pub fn action_predictor(model: &ActionModel, train: &ContactSet) -> Result<ContactPredictor> {
    let space = model.data_space();
    let n_id = model.n_objects();
    let mut builder = ContactPredictor::builder(model.n_actions(), n_id)?;
    if let Some(&JointClass(c)) = train.classes().iter().find(|c| c.0 >= space.len()) {
        return Err(LoopError::LengthMismatch {
            what: format!("joint classes (class {c} of the training split)"),
            expected: space.len(),
            found: c + 1,
        });
    }
    match model.kind() {
        ActionModelKind::PerOrientation => {
            // The joint rows of the (action, object) histograms; a contact's object row
            // is the slice at its own action.
            let (rows, _) = training_rows(model.histograms(), train)?;
            for (t, &class) in train.classes().iter().enumerate() {
                let (a, i) = (space.loc_of(class), space.id_of(class));
                builder.push_log_row(a, i, &rows.row(t)[a * n_id..(a + 1) * n_id])?;
            }
        }
        ActionModelKind::PerObject => {
            let set = crate::action_model::pooled_by_object(space, train)?;
            let (rows, _) = training_rows(model.histograms(), &set)?;
            for (t, &class) in train.classes().iter().enumerate() {
                builder.push_log_row(space.loc_of(class), space.id_of(class), rows.row(t))?;
            }
        }
    }
    builder.build().map_err(|e| match e {
        PolicyError::MissingPrediction { action, class } => missing(format!(
            "{} {} {}, object {:?}",
            model.action_axis().name,
            model.action_value(action),
            model.action_axis().unit,
            model.identity().labels[class]
        )),
        other => other.into(),
    })
}
