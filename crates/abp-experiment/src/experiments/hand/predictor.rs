//! The contact predictor of information gain on the hand: for each orientation
//! `o` and object `i`, a few object log-likelihood rows of grasps of `(o, i)`
//! (the training grasp, plus optional re-simulated grasps that never touch the test data).

use abp_core::{ClassSpace, ContactSet, derive_seed};
use abp_hw::{Degrees, Hand};
use abp_policy::ContactPredictor;
use abp_sim::{HandSim, HandSimParams};

use crate::{ExperimentError, Result};
use abp_loop::ActionModel as HandModel;

/// Seed-path key of the predictor's re-simulated grasps.
const RESIM_KEY: u64 = 0x5052_4544_4943;

/// Synthesises `per_class` grasps of every (orientation, object) class of
/// `space` with a hand simulator on `params`, on the stream of run seed
/// `seed` (independent of the data set's recipe streams: the test split is never used).
///
/// Errors when the simulator's objects are not `space`'s, or a grasp fails.
pub fn resimulate(
    params: &HandSimParams,
    space: &ClassSpace,
    per_class: usize,
    seed: u64,
) -> Result<ContactSet> {
    let labels: Vec<String> = params.objects.iter().map(|o| o.label.clone()).collect();
    abp_loop::check_object_set(&space.identity().labels, &labels, "the re-simulating hand")?;
    let axis = super::config::orientation_axis(space)?;
    let mut sim = HandSim::new(params, derive_seed(seed, &[RESIM_KEY]))?;
    let shape = sim.contact_shape();
    let mut set = ContactSet::empty(shape.samples, shape.channels);
    for i in 0..space.n_id() {
        sim.set_object(i)?;
        for _ in 0..per_class {
            for o in 0..axis.classes {
                let contact = sim.grasp_at(Degrees(axis.value(o)))?;
                set.push(contact.as_ref(), space.joint(o, i))?;
            }
        }
    }
    Ok(set)
}

/// Builds the predictor: each contact of every set of `sets` (labelled with
/// joint classes of the model's data space) adds its object log-likelihood row
/// (scored at its own orientation) to (its orientation, its object).
///
/// Errors when an (orientation, object) pair ends up without a row.
pub fn build_predictor(model: &HandModel, sets: &[&ContactSet]) -> Result<ContactPredictor> {
    let space = model.data_space();
    let mut builder = ContactPredictor::builder(model.n_actions(), model.n_objects())?;
    for set in sets {
        let rows = model.object_rows(set)?;
        for (t, &class) in set.classes().iter().enumerate() {
            builder.push_log_row(space.loc_of(class), space.id_of(class), rows.row(t))?;
        }
    }
    builder.build().map_err(|e| match e {
        abp_policy::PolicyError::MissingPrediction { action, class } => {
            ExperimentError::ClassesWithoutContacts {
                what: "the grasps given to the information-gain predictor (training split and re-simulated grasps)".into(),
                count: 1,
                example: format!(
                    "orientation {} deg, object {:?}",
                    model.action_value(action),
                    model.identity().labels[class]
                ),
            }
        }
        other => other.into(),
    })
}
