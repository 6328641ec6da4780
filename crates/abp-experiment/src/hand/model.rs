//! The object measurement model of the hand task: histograms (paper 002 Eqs. (2)-(3))
//! that score one grasp against each object at the known wrist orientation.

use abp_core::{ClassSpace, ContactRef, ContactSet, Identity, JointClass};
use abp_model::{HistogramModel, HistogramParams};
use serde::{Deserialize, Serialize};

use super::config::orientation_axis;
use crate::{ExperimentError, Result};

/// Which histograms score a grasp (see the [module docs](crate::hand)).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum ObjectModel {
    /// One histogram set per (orientation, object) class, trained on the joint
    /// classes of the hand data set; a grasp at orientation `o` is scored with
    /// the 6 object entries of the joint log-likelihood row at location `o`.
    /// The default: the orientation is known, so only its histograms apply.
    #[default]
    PerOrientation,
    /// One histogram set per object, trained on the grasps of every
    /// orientation pooled (paper 002 Eqs. (2)-(3) read literally: classes are objects).
    PerObject,
}

/// Errors unless `test` holds the same objects, in the same order, as `model`:
/// the error names the first difference and where the test objects come from.
pub fn check_object_set(model: &[String], test: &[String], test_source: &str) -> Result<()> {
    let differ = |reason: String| ExperimentError::InvalidConfig {
        field: "objects",
        reason: format!(
            "the model was trained on a different object set than {test_source}: {reason}"
        ),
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

/// The trained object model of a hand data set.
///
/// The belief is over objects only ([`HandModel::belief_space`], identity-only):
/// the 'where' (orientation) is the action the policy chose, so it is known.
#[derive(Debug, Clone)]
pub struct HandModel {
    kind: ObjectModel,
    histograms: HistogramModel,
    data_space: ClassSpace,
    belief_space: ClassSpace,
}

impl HandModel {
    /// Trains the model of kind `kind` on `train`, labelled with the joint
    /// (orientation, object) classes of the hand data set `space`.
    ///
    /// Errors: `space` is not a hand space (one orientation axis in degrees),
    /// bad histogram parameters, or training errors (e.g. a class without grasps).
    pub fn train(
        space: &ClassSpace,
        train: &ContactSet,
        params: &HistogramParams,
        kind: ObjectModel,
    ) -> Result<Self> {
        orientation_axis(space)?;
        let valid = params.check()?;
        let belief_space = ClassSpace::identity_only(space.identity().clone())?;
        let histograms = match kind {
            ObjectModel::PerOrientation => HistogramModel::train(space, train, &valid)?,
            ObjectModel::PerObject => {
                let pooled: Vec<JointClass> = train
                    .classes()
                    .iter()
                    .map(|&c| JointClass(space.id_of(c)))
                    .collect();
                let set = ContactSet::new(
                    train.samples(),
                    train.channels(),
                    train.values().to_vec(),
                    pooled,
                )?;
                HistogramModel::train(&belief_space, &set, &valid)?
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
    pub fn kind(&self) -> ObjectModel {
        self.kind
    }

    /// The (orientation, object) space of the data set.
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

    /// Number of orientations (= actions).
    pub fn n_orientations(&self) -> usize {
        self.data_space.n_loc()
    }

    /// Wrist orientation of orientation class `o`, degrees.
    pub fn orientation_deg(&self, o: usize) -> f64 {
        self.data_space.location().axes()[0].value(o)
    }

    /// The histograms.
    pub fn histograms(&self) -> &HistogramModel {
        &self.histograms
    }

    /// Length of the scratch row [`HandModel::object_log_lik_into`] needs.
    pub fn scratch_len(&self) -> usize {
        self.histograms.n_classes()
    }

    /// Samples and channels of a contact.
    pub fn contact_shape(&self) -> (usize, usize) {
        (self.histograms.samples(), self.histograms.channels())
    }

    /// Writes `log P(z | object i)` of a grasp `contact` taken at orientation
    /// class `orientation` into `out` (one entry per object; paper 002 Eq. (3),
    /// the mean of `log P(s | c, m)` over samples and motors), using `scratch`
    /// (`scratch_len()` entries) for the full histogram row. No allocation.
    pub fn object_log_lik_into(
        &self,
        contact: ContactRef<'_>,
        orientation: usize,
        scratch: &mut [f64],
        out: &mut [f64],
    ) -> Result<()> {
        let n_id = self.n_objects();
        if orientation >= self.n_orientations() {
            return Err(ExperimentError::AxesMismatch {
                what: format!("orientation class {orientation}"),
                expected: self.n_orientations(),
                found: orientation + 1,
            });
        }
        if out.len() != n_id {
            return Err(ExperimentError::AxesMismatch {
                what: "object log-likelihood row".into(),
                expected: n_id,
                found: out.len(),
            });
        }
        self.histograms.log_likelihood_into(contact, scratch)?;
        let from = match self.kind {
            ObjectModel::PerOrientation => orientation * n_id,
            ObjectModel::PerObject => 0,
        };
        out.copy_from_slice(&scratch[from..from + n_id]);
        Ok(())
    }

    /// The object log-likelihood row of every contact of `set` (labelled with
    /// joint classes of the data space), each scored at its own orientation:
    /// a `[set.len(), n_objects]` matrix.
    pub fn object_rows(&self, set: &ContactSet) -> Result<abp_model::LikelihoodMatrix> {
        let n_id = self.n_objects();
        let mut scratch = vec![0.0; self.scratch_len()];
        let mut data = vec![0.0; set.len() * n_id];
        for ((contact, class), out) in set.iter().zip(data.chunks_exact_mut(n_id)) {
            if class.0 >= self.data_space.len() {
                return Err(ExperimentError::AxesMismatch {
                    what: format!("joint class {}", class.0),
                    expected: self.data_space.len(),
                    found: class.0 + 1,
                });
            }
            let o = self.data_space.loc_of(class);
            self.object_log_lik_into(contact, o, &mut scratch, out)?;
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
