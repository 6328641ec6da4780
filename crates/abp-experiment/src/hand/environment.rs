//! Where the hand's grasps come from: the [`HandEnvironment`] seam, the replay
//! "simulated environment" of paper 002 Sec. 3 and any live [`Hand`] (the
//! simulator, or a robot) scored by the object model as grasps arrive.

use abp_hw::{Degrees, Hand};
use abp_sim::ReplayHand;

use super::model::HandModel;
use crate::environment::Evidence;
use crate::likelihood_table::LikelihoodTable;
use crate::{ExperimentError, Result};

/// A source of grasps at chosen wrist orientations.
pub trait HandEnvironment {
    /// Number of orientations (actions) it can grasp at.
    fn n_actions(&self) -> usize;

    /// Rotates the wrist to orientation class `action`, grasps, opens, and
    /// returns the evidence of the grasp over the objects (one entry per object).
    fn grasp(&mut self, action: usize) -> Result<Evidence<'_>>;
}

fn check_action(action: usize, n_actions: usize) -> Result<()> {
    if action < n_actions {
        Ok(())
    } else {
        Err(ExperimentError::AxesMismatch {
            what: format!("action {action}"),
            expected: n_actions,
            found: action + 1,
        })
    }
}

/// The replay environment (paper 002 Sec. 3, "simulated environment"): a grasp
/// at orientation `o` returns a randomly drawn recorded test grasp of (o, object)
/// (an [`abp_sim::ReplayHand`]) and its precomputed object likelihood row.
#[derive(Debug, Clone)]
pub struct ReplayHandEnvironment<'a> {
    hand: ReplayHand,
    table: &'a LikelihoodTable,
    orientations_deg: Vec<f64>,
}

impl<'a> ReplayHandEnvironment<'a> {
    /// Wraps `hand` (over the test split) and `table`, one linear object row per
    /// contact of that split (see [`super::HandSetup`]).
    pub fn new(hand: ReplayHand, table: &'a LikelihoodTable) -> Result<Self> {
        let space = hand.index().space();
        let axis = super::config::orientation_axis(space)?;
        if table.rows() != hand.index().set().len() || table.cols() != space.n_id() {
            return Err(ExperimentError::AxesMismatch {
                what: "replay likelihood table rows x objects".into(),
                expected: hand.index().set().len() * space.n_id(),
                found: table.rows() * table.cols(),
            });
        }
        Ok(Self {
            orientations_deg: (0..axis.classes).map(|c| axis.value(c)).collect(),
            hand,
            table,
        })
    }

    /// Starts a trial: object `object`, recorded grasps drawn with `seed`.
    pub fn start(&mut self, object: usize, seed: u64) -> Result<()> {
        self.hand.set_object(object)?;
        self.hand.reseed(seed);
        Ok(())
    }
}

impl HandEnvironment for ReplayHandEnvironment<'_> {
    fn n_actions(&self) -> usize {
        self.orientations_deg.len()
    }

    fn grasp(&mut self, action: usize) -> Result<Evidence<'_>> {
        check_action(action, self.orientations_deg.len())?;
        self.hand
            .rotate_wrist(Degrees(self.orientations_deg[action]))?;
        let t = self.hand.grasp_index()?;
        let row = self.table.row(t).ok_or(ExperimentError::AxesMismatch {
            what: "replay likelihood table rows".into(),
            expected: t + 1,
            found: self.table.rows(),
        })?;
        Ok(Evidence::Checked(row))
    }
}

/// A live hand (simulator or robot): every grasp is new and is scored by the
/// object model at the commanded orientation (paper 002 Eq. (3)).
#[derive(Debug, Clone)]
pub struct LiveHandEnvironment<'m, H> {
    hand: H,
    model: &'m HandModel,
    scratch: Vec<f64>,
    log_lik: Vec<f64>,
}

impl<'m, H: Hand> LiveHandEnvironment<'m, H> {
    /// Wraps `hand`, whose objects are `objects` (checked against the model's:
    /// a model trained on another object set is an error naming the difference).
    ///
    /// Errors also when the hand cannot reach an orientation of the model or its
    /// contacts have another shape than the model's.
    pub fn new(hand: H, model: &'m HandModel, objects: &[String]) -> Result<Self> {
        model.check_objects(objects, "the live hand")?;
        let wrist = hand.wrist_range();
        if let Some(o) = (0..model.n_orientations())
            .find(|&o| !wrist.contains(Degrees(model.orientation_deg(o))))
        {
            return Err(ExperimentError::InvalidConfig {
                field: "live.simulator",
                reason: format!(
                    "the live hand cannot reach orientation {} deg (wrist range [{}, {}] deg)",
                    model.orientation_deg(o),
                    wrist.min.0,
                    wrist.max.0
                ),
            });
        }
        let shape = hand.contact_shape();
        let (samples, channels) = model.contact_shape();
        if (shape.samples, shape.channels) != (samples, channels) {
            return Err(ExperimentError::AxesMismatch {
                what: "live hand contact samples x channels".into(),
                expected: samples * channels,
                found: shape.samples * shape.channels,
            });
        }
        Ok(Self {
            hand,
            scratch: vec![0.0; model.scratch_len()],
            log_lik: vec![0.0; model.n_objects()],
            model,
        })
    }

    /// The wrapped hand.
    pub fn hand(&self) -> &H {
        &self.hand
    }

    /// The wrapped hand, mutably (e.g. to install the object of a trial).
    pub fn hand_mut(&mut self) -> &mut H {
        &mut self.hand
    }
}

impl<H: Hand> HandEnvironment for LiveHandEnvironment<'_, H> {
    fn n_actions(&self) -> usize {
        self.model.n_orientations()
    }

    fn grasp(&mut self, action: usize) -> Result<Evidence<'_>> {
        check_action(action, self.model.n_orientations())?;
        let contact = self
            .hand
            .grasp_at(Degrees(self.model.orientation_deg(action)))?;
        self.model.object_log_lik_into(
            contact.as_ref(),
            action,
            &mut self.scratch,
            &mut self.log_lik,
        )?;
        Ok(Evidence::LogLikelihood(&self.log_lik))
    }
}
