//! The measurement model of an action-chosen task: histograms [P002 Eqs. 2-3]
//! that score one contact against each object at the known action.
//!
//! The data set has joint (action, object) classes with exactly one location
//! axis, the action (a wrist orientation in degrees for the hand of paper 002,
//! a palpation profile, ...); since the policy chose the action, the belief is
//! over the objects only ([`ActionModel::belief_space`]).

use abp_core::{ClassSpace, ContactRef, ContactSet, Identity, JointClass, LocationAxis};
use abp_model::{HistogramModel, HistogramParams};
use serde::{Deserialize, Serialize};

use crate::error::check_len;
use crate::{LoopError, Result};

/// Which histograms score a contact.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum ActionModelKind {
    /// One histogram set per (action, object) class, trained on the joint
    /// classes of the data set; a contact at action `a` is scored with the
    /// object entries of the joint log-likelihood row at location `a`. The
    /// default: the action is known, so only its histograms apply.
    #[default]
    PerOrientation,
    /// One histogram set per object, trained on the contacts of every action
    /// pooled ([P002 Eqs. 2-3] read literally: classes are objects).
    PerObject,
}

/// The action axis of `space`: errors unless it has exactly one location axis.
pub fn action_axis(space: &ClassSpace) -> Result<&LocationAxis> {
    match space.location().axes() {
        [axis] => Ok(axis),
        axes => Err(LoopError::NotAnActionSpace {
            reason: format!(
                "an action-chosen data set has exactly one location axis (the action), found {}",
                axes.len()
            ),
        }),
    }
}

/// Errors unless `test` holds the same objects, in the same order, as `model`:
/// the error names the first difference and where the test objects come from.
pub fn check_object_set(model: &[String], test: &[String], test_source: &str) -> Result<()> {
    let differ = |difference: String| LoopError::DifferentObjects {
        source_name: test_source.to_owned(),
        difference,
    };
    if let Some(k) = (0..model.len().min(test.len())).find(|&k| model[k] != test[k]) {
        return Err(differ(format!(
            "object {} is {:?} in the model but {:?} in {test_source}",
            k + 1,
            model[k],
            test[k]
        )));
    }
    if model.len() != test.len() {
        let (more, extra) = if model.len() > test.len() {
            ("the model", &model[test.len()..])
        } else {
            (test_source, &test[model.len()..])
        };
        return Err(differ(format!(
            "the model has {} objects and {test_source} has {}; only {more} has {:?}",
            model.len(),
            test.len(),
            extra
        )));
    }
    Ok(())
}

/// `train` (labelled with joint (action, object) classes of `space`) relabelled with
/// its objects only: the training set of a per-object model.
pub(crate) fn pooled_by_object(space: &ClassSpace, train: &ContactSet) -> Result<ContactSet> {
    let pooled: Vec<JointClass> = train
        .classes()
        .iter()
        .map(|&c| JointClass(space.id_of(c)))
        .collect();
    Ok(ContactSet::new(
        train.samples(),
        train.channels(),
        train.values().to_vec(),
        pooled,
    )?)
}

/// The trained object model of an action-chosen data set.
#[derive(Debug, Clone)]
pub struct ActionModel {
    kind: ActionModelKind,
    histograms: HistogramModel,
    data_space: ClassSpace,
    belief_space: ClassSpace,
}

impl ActionModel {
    /// Trains the model of kind `kind` on `train`, labelled with the joint
    /// (action, object) classes of `space`.
    ///
    /// Errors: `space` has not exactly one location axis, bad histogram
    /// parameters, or training errors (e.g. a class without contacts).
    pub fn train(
        space: &ClassSpace,
        train: &ContactSet,
        params: &HistogramParams,
        kind: ActionModelKind,
    ) -> Result<Self> {
        action_axis(space)?;
        let valid = params.check()?;
        let belief_space = ClassSpace::identity_only(space.identity().clone())?;
        let histograms = match kind {
            ActionModelKind::PerOrientation => HistogramModel::train(space, train, &valid)?,
            ActionModelKind::PerObject => {
                HistogramModel::train(&belief_space, &pooled_by_object(space, train)?, &valid)?
            }
        };
        Ok(Self {
            kind,
            histograms,
            data_space: space.clone(),
            belief_space,
        })
    }

    /// The model kind.
    pub fn kind(&self) -> ActionModelKind {
        self.kind
    }

    /// The (action, object) space of the data set.
    pub fn data_space(&self) -> &ClassSpace {
        &self.data_space
    }

    /// The identity-only space of the belief (the objects).
    pub fn belief_space(&self) -> &ClassSpace {
        &self.belief_space
    }

    /// The objects.
    pub fn identity(&self) -> &Identity {
        self.data_space.identity()
    }

    /// Number of objects.
    pub fn n_objects(&self) -> usize {
        self.data_space.n_id()
    }

    /// Number of actions.
    pub fn n_actions(&self) -> usize {
        self.data_space.n_loc()
    }

    /// The action axis (name, unit, origin, step).
    pub fn action_axis(&self) -> &LocationAxis {
        &self.data_space.location().axes()[0]
    }

    /// Value of action `a` in the action axis's unit (degrees for the hand).
    pub fn action_value(&self, a: usize) -> f64 {
        self.action_axis().value(a)
    }

    /// The histograms.
    pub fn histograms(&self) -> &HistogramModel {
        &self.histograms
    }

    /// Length of the scratch row [`ActionModel::object_log_lik_into`] needs.
    pub fn scratch_len(&self) -> usize {
        self.histograms.n_classes()
    }

    /// Samples and channels of a contact.
    pub fn contact_shape(&self) -> (usize, usize) {
        (self.histograms.samples(), self.histograms.channels())
    }

    /// Writes `log P(z | object i)` of a `contact` taken at action `action`
    /// into `out` (one entry per object; [P002 Eq. 3], the mean of
    /// `log P(s | c, m)` over samples and channels), using `scratch`
    /// (`scratch_len()` entries) for the full histogram row. No allocation.
    pub fn object_log_lik_into(
        &self,
        contact: ContactRef<'_>,
        action: usize,
        scratch: &mut [f64],
        out: &mut [f64],
    ) -> Result<()> {
        let n_id = self.n_objects();
        crate::environment::check_action(action, self.n_actions())?;
        check_len("object log-likelihood row", n_id, out.len())?;
        self.histograms.log_likelihood_into(contact, scratch)?;
        let from = match self.kind {
            ActionModelKind::PerOrientation => action * n_id,
            ActionModelKind::PerObject => 0,
        };
        out.copy_from_slice(&scratch[from..from + n_id]);
        Ok(())
    }

    /// The object log-likelihood row of every contact of `set` (labelled with
    /// joint classes of the data space), each scored at its own action:
    /// a `[set.len(), n_objects]` matrix.
    pub fn object_rows(&self, set: &ContactSet) -> Result<abp_model::LikelihoodMatrix> {
        let n_id = self.n_objects();
        let mut scratch = vec![0.0; self.scratch_len()];
        let mut data = vec![0.0; set.len() * n_id];
        for ((contact, class), out) in set.iter().zip(data.chunks_exact_mut(n_id)) {
            if class.0 >= self.data_space.len() {
                return Err(LoopError::LengthMismatch {
                    what: format!("joint classes (class {} of the contact set)", class.0),
                    expected: self.data_space.len(),
                    found: class.0 + 1,
                });
            }
            let a = self.data_space.loc_of(class);
            self.object_log_lik_into(contact, a, &mut scratch, out)?;
        }
        Ok(abp_model::LikelihoodMatrix::new(set.len(), n_id, data)?)
    }

    /// Errors unless `labels` (the objects of some test data, described by
    /// `source`) are the objects the model was trained on.
    pub fn check_objects(&self, labels: &[String], source: &str) -> Result<()> {
        check_object_set(&self.identity().labels, labels, source)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn labels(v: &[&str]) -> Vec<String> {
        v.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn object_sets_must_match_and_errors_name_the_difference() {
        let a = labels(&["box", "ball"]);
        check_object_set(&a, &a, "the test split").unwrap();
        let e = check_object_set(&a, &labels(&["box", "cube"]), "the test split")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("object 2") && e.contains("\"ball\"") && e.contains("\"cube\""),
            "{e}"
        );
        let e = check_object_set(
            &a,
            &labels(&["box", "ball", "cone"]),
            "the live hand simulator",
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("\"cone\"") && e.contains("live hand simulator"),
            "{e}"
        );
        let e = check_object_set(&a, &labels(&["box"]), "the test split")
            .unwrap_err()
            .to_string();
        assert!(e.contains("\"ball\"") && e.contains("has 2 objects"), "{e}");
    }
}
