//! Every parameter of the Barrett-hand simulator, with its check. Equations in
//! `docs/simulators.md`.

use serde::{Deserialize, Serialize};

use super::Shape;
use crate::Result;
use crate::error::invalid;

/// One test object: a label and its cross-section at the grasp height.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HandObject {
    /// Identity label, e.g. `"blue box"`.
    pub label: String,
    /// Cross-section.
    pub shape: Shape,
}

/// The six objects of paper 002 Fig. 5 (sizes are this simulator's choice; the
/// paper gives none): black triangle, red cylinder, blue ball, yellow ball, blue
/// box, white box.
pub fn paper_002_objects() -> Vec<HandObject> {
    let o = |label: &str, shape| HandObject {
        label: label.into(),
        shape,
    };
    vec![
        o("black triangle", Shape::Triangle { side_mm: 75.0 }),
        o("red cylinder", Shape::Circle { diameter_mm: 60.0 }),
        o("blue ball", Shape::Circle { diameter_mm: 72.0 }),
        o("yellow ball", Shape::Circle { diameter_mm: 48.0 }),
        o(
            "blue box",
            Shape::Rectangle {
                width_mm: 60.0,
                depth_mm: 40.0,
            },
        ),
        o(
            "white box",
            Shape::Rectangle {
                width_mm: 85.0,
                depth_mm: 55.0,
            },
        ),
    ]
}

/// Parameters of [`HandSim`](crate::HandSim).
///
/// Every field may be omitted in RON (its default is used); unknown fields are errors.
///
/// | Name | Default | Purpose | Range |
/// |---|---|---|---|
/// | `objects` | [`paper_002_objects`] | labels and cross-sections | >= 1, lengths > 0, labels distinct |
/// | `open_radius_mm` | 120 | start of each finger's closing line from the wrist axis, `r_0` | > every object's circumradius + jitter |
/// | `finger_offset_mm` | 15 | lateral offset of fingers 1, 2 from their closing direction, `w` | >= 0, < `open_radius_mm` |
/// | `spread_deg` | 30 | spread motor angle `sigma`: fingers 1, 2 close along `theta +/- sigma` | `[0, 90]` |
/// | `finger_open_deg` | 0 | joint angle at the open position | finite |
/// | `finger_closed_deg` | 140 | joint angle after the full travel `r_0` | > `finger_open_deg` |
/// | `finger_speed_deg_s` | 60 | closing speed | > 0 |
/// | `compliance_deg` | 0.8 | extra flexion after contact as force builds | >= 0 |
/// | `compliance_time_s` | 0.1 | time constant of that flexion | > 0 |
/// | `samples` | 50 | samples per contact | >= 1 |
/// | `sample_rate_hz` | 50 | sampling rate | > 0 |
/// | `wrist_min_deg` | 0 | wrist range lower bound | finite |
/// | `wrist_max_deg` | 360 | wrist range upper bound | > `wrist_min_deg` |
/// | `finger_noise_deg` | 0.3 | encoder noise s.d. of each finger sample | >= 0 |
/// | `spread_noise_deg` | 0.2 | encoder noise s.d. of the spread sample | >= 0 |
/// | `orientation_noise_deg` | 0.2 | noise s.d. of the wrist sample | >= 0 |
/// | `placement_jitter_mm` | 2.0 | s.d. of the object's unknown offset per grasp (x and y) | >= 0 |
/// | `rotation_jitter_deg` | 2.0 | s.d. of the object's unknown rotation per grasp | >= 0 |
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HandSimParams {
    /// The objects (identity classes).
    pub objects: Vec<HandObject>,
    /// Start of each closing line, distance from the wrist axis.
    pub open_radius_mm: f64,
    /// Lateral offset of fingers 1 and 2.
    pub finger_offset_mm: f64,
    /// Spread motor angle.
    pub spread_deg: f64,
    /// Joint angle at the open position.
    pub finger_open_deg: f64,
    /// Joint angle after the full travel.
    pub finger_closed_deg: f64,
    /// Closing speed of the fingers.
    pub finger_speed_deg_s: f64,
    /// Extra flexion after contact.
    pub compliance_deg: f64,
    /// Time constant of the post-contact flexion.
    pub compliance_time_s: f64,
    /// Samples per contact.
    pub samples: usize,
    /// Sampling rate.
    pub sample_rate_hz: f64,
    /// Lowest wrist orientation.
    pub wrist_min_deg: f64,
    /// Highest wrist orientation.
    pub wrist_max_deg: f64,
    /// Finger encoder noise.
    pub finger_noise_deg: f64,
    /// Spread encoder noise.
    pub spread_noise_deg: f64,
    /// Wrist orientation noise.
    pub orientation_noise_deg: f64,
    /// Object offset per grasp.
    pub placement_jitter_mm: f64,
    /// Object rotation per grasp.
    pub rotation_jitter_deg: f64,
}

impl Default for HandSimParams {
    fn default() -> Self {
        Self {
            objects: paper_002_objects(),
            open_radius_mm: 120.0,
            finger_offset_mm: 15.0,
            spread_deg: 30.0,
            finger_open_deg: 0.0,
            finger_closed_deg: 140.0,
            finger_speed_deg_s: 60.0,
            compliance_deg: 0.8,
            compliance_time_s: 0.1,
            samples: 50,
            sample_rate_hz: 50.0,
            wrist_min_deg: 0.0,
            wrist_max_deg: 360.0,
            finger_noise_deg: 0.3,
            spread_noise_deg: 0.2,
            orientation_noise_deg: 0.2,
            placement_jitter_mm: 2.0,
            rotation_jitter_deg: 2.0,
        }
    }
}

fn finite_at_least(field: &str, v: f64, min: f64, strict: bool) -> Result<()> {
    let ok = v.is_finite() && if strict { v > min } else { v >= min };
    if ok {
        Ok(())
    } else {
        let op = if strict { ">" } else { ">=" };
        Err(invalid(
            field,
            format!("must be finite and {op} {min}, got {v}"),
        ))
    }
}

impl HandSimParams {
    /// Checks every field; the error names the first offending one.
    pub fn check(&self) -> Result<()> {
        if self.objects.is_empty() {
            return Err(invalid("objects", "needs at least one object"));
        }
        for (i, o) in self.objects.iter().enumerate() {
            if o.label.trim().is_empty() {
                return Err(invalid(format!("objects[{i}].label"), "must not be empty"));
            }
            if self.objects[..i].iter().any(|p| p.label == o.label) {
                return Err(invalid(
                    format!("objects[{i}].label"),
                    format!("label {:?} appears twice", o.label),
                ));
            }
            for (f, v) in o.shape.lengths() {
                finite_at_least(&format!("objects[{i}].shape.{f}"), v, 0.0, true)?;
            }
            let reach = o.shape.circumradius() + 4.0 * self.placement_jitter_mm.max(0.0);
            if reach >= self.open_radius_mm {
                return Err(invalid(
                    "open_radius_mm",
                    format!(
                        "{} mm does not clear object {:?} (circumradius + 4 jitter s.d. = {reach} mm)",
                        self.open_radius_mm, o.label
                    ),
                ));
            }
        }
        finite_at_least("open_radius_mm", self.open_radius_mm, 0.0, true)?;
        finite_at_least("finger_offset_mm", self.finger_offset_mm, 0.0, false)?;
        if self.finger_offset_mm >= self.open_radius_mm {
            return Err(invalid("finger_offset_mm", "must be below open_radius_mm"));
        }
        if !(self.spread_deg.is_finite() && (0.0..=90.0).contains(&self.spread_deg)) {
            return Err(invalid(
                "spread_deg",
                format!("must lie in [0, 90], got {}", self.spread_deg),
            ));
        }
        if !self.finger_open_deg.is_finite() {
            return Err(invalid("finger_open_deg", "must be finite"));
        }
        finite_at_least(
            "finger_closed_deg",
            self.finger_closed_deg,
            self.finger_open_deg,
            true,
        )?;
        finite_at_least("finger_speed_deg_s", self.finger_speed_deg_s, 0.0, true)?;
        finite_at_least("compliance_deg", self.compliance_deg, 0.0, false)?;
        finite_at_least("compliance_time_s", self.compliance_time_s, 0.0, true)?;
        if self.samples == 0 {
            return Err(invalid("samples", "must be at least 1"));
        }
        finite_at_least("sample_rate_hz", self.sample_rate_hz, 0.0, true)?;
        if !self.wrist_min_deg.is_finite() {
            return Err(invalid("wrist_min_deg", "must be finite"));
        }
        finite_at_least(
            "wrist_max_deg",
            self.wrist_max_deg,
            self.wrist_min_deg,
            true,
        )?;
        for (f, v) in [
            ("finger_noise_deg", self.finger_noise_deg),
            ("spread_noise_deg", self.spread_noise_deg),
            ("orientation_noise_deg", self.orientation_noise_deg),
            ("placement_jitter_mm", self.placement_jitter_mm),
            ("rotation_jitter_deg", self.rotation_jitter_deg),
        ] {
            finite_at_least(f, v, 0.0, false)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::SimError;

    #[test]
    fn defaults_are_valid_and_bad_fields_are_named() {
        HandSimParams::default().check().unwrap();
        let mut p = HandSimParams::default();
        p.objects[4].shape = Shape::Rectangle {
            width_mm: -1.0,
            depth_mm: 3.0,
        };
        assert!(
            matches!(p.check(), Err(SimError::InvalidParam { field, .. }) if field == "objects[4].shape.width_mm")
        );
        let p = HandSimParams {
            open_radius_mm: 40.0,
            ..Default::default()
        };
        assert!(
            matches!(p.check(), Err(SimError::InvalidParam { field, .. }) if field == "open_radius_mm")
        );
        let mut p = HandSimParams::default();
        p.objects[1].label = "blue ball".into();
        assert!(
            matches!(p.check(), Err(SimError::InvalidParam { field, .. }) if field == "objects[2].label" || field == "objects[1].label")
        );
    }
}
