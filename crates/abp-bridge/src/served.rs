//! The models a server serves.

use std::sync::{Arc, Mutex};

use abp_core::ContactSet;
use abp_data::Dataset;
use abp_loop::{ActionModel, ActionModelKind, TAPPER_PREDICTOR_ROWS};
use abp_model::{HistogramModel, HistogramParams};
use abp_policy::ContactPredictor;

use crate::{BridgeError, Result};

/// What a server scores contacts with: a location model (location-steered sessions)
/// and, for a data set with exactly one location axis, an action model
/// (action-chosen sessions); with the training split, the contact predictors of the
/// information-gain policies. Shared read-only by every connection.
#[derive(Debug, Clone)]
pub struct Served {
    /// The joint (location, identity) model.
    pub tapper: Option<Arc<HistogramModel>>,
    /// The (action, object) model.
    pub action: Option<Arc<ActionModel>>,
    /// The training split the models were trained on (labelled with joint classes):
    /// the information-gain predictors are built from it, never from test data.
    pub train: Option<Arc<ContactSet>>,
    /// Where the models came from (reported by `hello`).
    pub source: String,
    /// Predictors built so far (on the first information-gain session), shared by clones.
    predictors: Arc<Mutex<Predictors>>,
}

#[derive(Debug, Default)]
struct Predictors {
    tapper: Option<ContactPredictor>,
    action: Option<ContactPredictor>,
}

impl Served {
    /// Serves the given models; `train` (the training split they were trained on) enables
    /// the information-gain policies.
    pub fn new(
        tapper: Option<Arc<HistogramModel>>,
        action: Option<Arc<ActionModel>>,
        train: Option<Arc<ContactSet>>,
        source: impl Into<String>,
    ) -> Self {
        Self {
            tapper,
            action,
            train,
            source: source.into(),
            predictors: Arc::default(),
        }
    }

    /// Serves a trained model (location-steered sessions only, no information gain).
    pub fn from_model(model: HistogramModel, source: impl Into<String>) -> Self {
        Self::new(Some(Arc::new(model)), None, None, source)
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
        Ok(Self::new(
            Some(Arc::new(tapper)),
            action,
            Some(Arc::new(dataset.train.clone())),
            source,
        ))
    }

    fn training(&self, policy: &str) -> Result<&ContactSet> {
        self.train.as_deref().ok_or_else(|| {
            BridgeError::field(
                "policy",
                format!(
                    "`{policy}` predicts contacts from the training split: serve a data set, not a model file"
                ),
            )
        })
    }

    fn cache(&self) -> std::sync::MutexGuard<'_, Predictors> {
        // A panic while building leaves at most a missing entry: rebuild it.
        self.predictors
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
    }

    /// The one-action predictor of `info_gain` over the location model (held-out rows of
    /// the training split, [`TAPPER_PREDICTOR_ROWS`] per joint class; built once).
    pub fn tapper_predictor(&self, model: &HistogramModel) -> Result<ContactPredictor> {
        let mut cache = self.cache();
        if let Some(p) = &cache.tapper {
            return Ok(p.clone());
        }
        let p =
            abp_loop::tapper_predictor(model, self.training("info_gain")?, TAPPER_PREDICTOR_ROWS)?;
        cache.tapper = Some(p.clone());
        Ok(p)
    }

    /// The per-action predictor of `info_gain_actions` over the action model (held-out
    /// object rows of the training split; built once).
    pub fn action_predictor(&self, model: &ActionModel) -> Result<ContactPredictor> {
        let mut cache = self.cache();
        if let Some(p) = &cache.action {
            return Ok(p.clone());
        }
        let p = abp_loop::action_predictor(model, self.training("info_gain_actions")?)?;
        cache.action = Some(p.clone());
        Ok(p)
    }
}
