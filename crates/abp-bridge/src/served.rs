//! The models a server serves.

use std::sync::Arc;

use abp_data::Dataset;
use abp_loop::{ActionModel, ActionModelKind};
use abp_model::{HistogramModel, HistogramParams};

use crate::Result;

/// What a server scores contacts with: a location model (location-steered sessions)
/// and, for a data set with exactly one location axis, an action model
/// (action-chosen sessions). Shared read-only by every connection.
#[derive(Debug, Clone)]
pub struct Served {
    /// The joint (location, identity) model.
    pub tapper: Option<Arc<HistogramModel>>,
    /// The (action, object) model.
    pub action: Option<Arc<ActionModel>>,
    /// Where the models came from (reported by `hello`).
    pub source: String,
}

impl Served {
    /// Serves a trained model (location-steered sessions only).
    pub fn from_model(model: HistogramModel, source: impl Into<String>) -> Self {
        Self {
            tapper: Some(Arc::new(model)),
            action: None,
            source: source.into(),
        }
    }

    /// Trains on the training split of `dataset`: the location model always, the
    /// action model (per-orientation histograms) too when the data set has exactly one
    /// location axis.
    pub fn from_dataset(
        dataset: &Dataset,
        params: &HistogramParams,
        source: impl Into<String>,
    ) -> Result<Self> {
        let valid = params.check()?;
        let tapper = HistogramModel::train(&dataset.space, &dataset.train, &valid)?;
        let action = if dataset.space.location().n_axes() == 1 {
            Some(Arc::new(ActionModel::train(
                &dataset.space,
                &dataset.train,
                params,
                ActionModelKind::PerOrientation,
            )?))
        } else {
            None
        };
        Ok(Self {
            tapper: Some(Arc::new(tapper)),
            action,
            source: source.into(),
        })
    }
}
