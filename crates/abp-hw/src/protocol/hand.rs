//! The hand exploration protocol of paper 002 Sec. 2.2: per object and
//! repetition, grasp at evenly spaced wrist orientations (30 orientations 12
//! degrees apart, 6 objects, 5 repetitions: one training and four test sets).

use abp_core::{ClassSpace, ContactSet, JointClass};
use serde::{Deserialize, Serialize};

use super::{ObjectChanger, whole};
use crate::{Degrees, Hand, HwError, Result};

/// Grasp at `orientations` wrist angles `start + o * step`, `repetitions` times per object.
///
/// | Name | Default | Purpose | Range |
/// |---|---|---|---|
/// | `start_deg` | 0 | first wrist orientation | finite |
/// | `step_deg` | 12 | rotation between grasps | > 0 |
/// | `orientations` | 30 | grasps per pass (location classes) | >= 1 |
/// | `repetitions` | 5 | passes per object (1 train + 4 test) | >= 1 |
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HandProtocol {
    /// First wrist orientation, degrees.
    pub start_deg: f64,
    /// Rotation between consecutive grasps, degrees.
    pub step_deg: f64,
    /// Grasps per pass.
    pub orientations: usize,
    /// Passes per object.
    pub repetitions: usize,
}

impl Default for HandProtocol {
    fn default() -> Self {
        Self::paper_002()
    }
}

impl HandProtocol {
    /// 30 orientations 12 degrees apart from 0, 5 repetitions (paper 002 Sec. 2.2).
    pub fn paper_002() -> Self {
        Self {
            start_deg: 0.0,
            step_deg: 12.0,
            orientations: 30,
            repetitions: 5,
        }
    }

    /// Checks every field; errors name the field.
    pub fn check(&self) -> Result<()> {
        let bad = |field: &str, reason: String| HwError::InvalidProtocol {
            field: field.into(),
            reason,
        };
        if !self.start_deg.is_finite() {
            return Err(bad(
                "start_deg",
                format!("must be finite, got {}", self.start_deg),
            ));
        }
        if !(self.step_deg.is_finite() && self.step_deg > 0.0) {
            return Err(bad(
                "step_deg",
                format!("must be finite and > 0, got {}", self.step_deg),
            ));
        }
        if self.orientations == 0 {
            return Err(bad("orientations", "must be at least 1".into()));
        }
        if self.repetitions == 0 {
            return Err(bad("repetitions", "must be at least 1".into()));
        }
        let turn = self.step_deg * self.orientations as f64;
        if turn > 360.0 + 1e-9 {
            return Err(bad(
                "orientations",
                format!(
                    "{} steps of {} deg exceed a full turn",
                    self.orientations, self.step_deg
                ),
            ));
        }
        Ok(())
    }

    /// Whether the orientations cover exactly one full turn (360 / step whole).
    pub fn covers_full_turn(&self) -> bool {
        whole(360.0 / self.step_deg) == Some(self.orientations)
    }

    /// The location axis this protocol labels: `orientation` in `deg`, origin
    /// `start_deg`, step `step_deg`, `orientations` classes.
    pub fn location_axis(&self) -> Result<abp_core::LocationAxis> {
        self.check()?;
        Ok(abp_core::LocationAxis::new(
            "orientation",
            "deg",
            self.start_deg,
            self.step_deg,
            self.orientations,
        )?)
    }

    /// Wrist orientation of grasp `o`.
    pub fn orientation(&self, o: usize) -> Degrees {
        Degrees(self.start_deg + o as f64 * self.step_deg)
    }

    /// Runs the exploration for every identity of `space` and returns one labelled
    /// set per repetition (`result[r]`), each ordered by object then orientation.
    ///
    /// Per object: install it with `changer`, then for each repetition and each
    /// orientation rotate the wrist, close until contact, record, open.
    pub fn run<H, C>(
        &self,
        hand: &mut H,
        changer: &mut C,
        space: &ClassSpace,
    ) -> Result<Vec<ContactSet>>
    where
        H: Hand + ?Sized,
        C: ObjectChanger<H> + ?Sized,
    {
        self.check()?;
        let grid = space.location();
        if grid.n_axes() != 1 || grid.len() != self.orientations {
            return Err(HwError::SpaceMismatch {
                what: "orientation classes".into(),
                protocol: format!("1 axis of {}", self.orientations),
                space: format!("{} axes, {} locations", grid.n_axes(), grid.len()),
            });
        }
        let shape = hand.contact_shape();
        let per = shape.samples * shape.channels;
        let per_rep = self.orientations * space.n_id();
        let mut values: Vec<Vec<f64>> = (0..self.repetitions)
            .map(|_| Vec::with_capacity(per_rep * per))
            .collect();
        let mut classes: Vec<Vec<JointClass>> = (0..self.repetitions)
            .map(|_| Vec::with_capacity(per_rep))
            .collect();
        for (i, label) in space.identity().labels.iter().enumerate() {
            changer.change_object(hand, i, label)?;
            for r in 0..self.repetitions {
                for o in 0..self.orientations {
                    let contact = hand.grasp_at(self.orientation(o))?;
                    shape.check(&contact)?;
                    values[r].extend_from_slice(contact.values());
                    classes[r].push(space.joint(o, i));
                }
            }
        }
        values
            .into_iter()
            .zip(classes)
            .map(|(v, c)| Ok(ContactSet::new(shape.samples, shape.channels, v, c)?))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{ScriptedHand, WristRange};
    use abp_core::{Contact, Identity};

    #[test]
    fn paper_protocol_covers_a_turn_and_checks_fields() {
        let p = HandProtocol::paper_002();
        assert!(p.covers_full_turn());
        assert_eq!(p.orientation(29), Degrees(348.0));
        let mut bad = p.clone();
        bad.step_deg = 0.0;
        assert!(
            matches!(bad.check(), Err(HwError::InvalidProtocol { field, .. }) if field == "step_deg")
        );
        let mut bad = p.clone();
        bad.orientations = 31;
        assert!(
            matches!(bad.check(), Err(HwError::InvalidProtocol { field, .. }) if field == "orientations")
        );
    }

    #[test]
    fn hand_run_labels_orientation_and_object_per_repetition() {
        let p = HandProtocol {
            start_deg: 0.0,
            step_deg: 90.0,
            orientations: 4,
            repetitions: 3,
        };
        let space = ClassSpace::new(
            vec![p.location_axis().unwrap()],
            Identity::labelled("object", ["a", "b"]).unwrap(),
        )
        .unwrap();
        let wrist = WristRange::new(Degrees(0.0), Degrees(270.0)).unwrap();
        let mut h =
            ScriptedHand::new(wrist, vec![Contact::new(2, 5, vec![1.0; 10]).unwrap()]).unwrap();
        let mut changer = |b: &mut ScriptedHand, i: usize, _: &str| {
            b.set_object(i);
            Ok(())
        };
        let reps = p.run(&mut h, &mut changer, &space).unwrap();
        assert_eq!(reps.len(), 3);
        for set in &reps {
            assert_eq!(set.len(), 8);
            for (t, c) in set.classes().iter().enumerate() {
                assert_eq!(*c, space.joint(t % 4, t / 4));
            }
        }
        let log = h.log();
        assert_eq!(log.len(), 24);
        assert_eq!(log[5].orientation, Degrees(90.0));
        assert_eq!(log[12].object, 1);
        assert!(!h.is_closed());
    }
}
