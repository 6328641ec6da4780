//! The arms of paper 001 Sec. II-A: every strategy `(theta_id, x_fix)`, a decision
//! threshold [P001 Eq. 5] times a fixation point [P001 Eq. 6], laid out as an
//! [`abp_bandit::ArmGrid`] with thresholds as rows and fixation points as columns.

use abp_bandit::ArmGrid;
use abp_core::ClassSpace;
use serde::{Deserialize, Serialize};

use crate::{ExperimentError, Result};

/// Thresholds x fixation points; arm `a = d * n_fixation + x` (row `d` = threshold,
/// column `x` = fixation point), as [`ArmGrid::arm`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "RawArmSet", into = "RawArmSet")]
pub struct ArmSet {
    theta_id: Vec<f64>,
    fixation: Vec<f64>,
    fixation_classes: Vec<usize>,
    grid: ArmGrid,
}

/// The serialized form of an [`ArmSet`].
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawArmSet {
    theta_id: Vec<f64>,
    fixation: Vec<f64>,
    fixation_classes: Vec<usize>,
}

impl TryFrom<RawArmSet> for ArmSet {
    type Error = ExperimentError;

    fn try_from(raw: RawArmSet) -> Result<Self> {
        if raw.fixation.len() != raw.fixation_classes.len() {
            return Err(ExperimentError::LengthMismatch {
                what: "arm set field `fixation_classes` (one per `fixation` point)".into(),
                expected: raw.fixation.len(),
                found: raw.fixation_classes.len(),
            });
        }
        let grid = ArmGrid::new(raw.theta_id.len(), raw.fixation.len())?;
        Ok(Self {
            theta_id: raw.theta_id,
            fixation: raw.fixation,
            fixation_classes: raw.fixation_classes,
            grid,
        })
    }
}

impl From<ArmSet> for RawArmSet {
    fn from(a: ArmSet) -> Self {
        Self {
            theta_id: a.theta_id,
            fixation: a.fixation,
            fixation_classes: a.fixation_classes,
        }
    }
}

impl ArmSet {
    /// Arms over `space` (one location axis): thresholds `theta_id` (each in `[0, 1]`,
    /// sorted ascending, duplicates dropped) times fixation points `fixation`
    /// (physical values inside the grid, mapped to their class and stored as the
    /// class representative `origin + c * step`; sorted by class, distinct classes).
    ///
    /// Errors: an empty list, a threshold outside `[0, 1]`, a fixation point
    /// outside the grid or two in the same class, a space without exactly one axis.
    pub fn new(space: &ClassSpace, theta_id: &[f64], fixation: &[f64]) -> Result<Self> {
        let bad =
            |field: &'static str, reason: String| ExperimentError::InvalidConfig { field, reason };
        let grid = space.location();
        if grid.n_axes() != 1 {
            return Err(bad(
                "fixation",
                format!(
                    "arms need exactly one location axis, the dataset has {}",
                    grid.n_axes()
                ),
            ));
        }
        if theta_id.is_empty() {
            return Err(bad("theta_id", "must not be empty".into()));
        }
        if let Some(t) = theta_id
            .iter()
            .find(|t| !(t.is_finite() && (0.0..=1.0).contains(*t)))
        {
            return Err(bad("theta_id", format!("{t} is outside [0, 1]")));
        }
        if fixation.is_empty() {
            return Err(bad("fixation", "must not be empty".into()));
        }
        let axis = &grid.axes()[0];
        let mut classes = Vec::with_capacity(fixation.len());
        for &v in fixation {
            let c = axis.class_of(v).ok_or_else(|| {
                bad(
                    "fixation",
                    format!(
                        "{v} {} is outside axis `{}` [{}, {})",
                        axis.unit,
                        axis.name,
                        axis.origin,
                        axis.origin + axis.span()
                    ),
                )
            })?;
            if classes.contains(&c) {
                return Err(bad(
                    "fixation",
                    format!("two fixation points fall in class {c} ({v} {})", axis.unit),
                ));
            }
            classes.push(c);
        }
        classes.sort_unstable();
        let mut theta: Vec<f64> = theta_id.to_vec();
        theta.sort_by(f64::total_cmp);
        theta.dedup();
        let grid = ArmGrid::new(theta.len(), classes.len())?;
        Ok(Self {
            theta_id: theta,
            fixation: classes.iter().map(|&c| axis.value(c)).collect(),
            fixation_classes: classes,
            grid,
        })
    }

    /// Thresholds, ascending (arm rows).
    pub fn theta_id(&self) -> &[f64] {
        &self.theta_id
    }

    /// Fixation points, physical values (arm columns).
    pub fn fixation(&self) -> &[f64] {
        &self.fixation
    }

    /// Location class of every fixation point.
    pub fn fixation_classes(&self) -> &[usize] {
        &self.fixation_classes
    }

    /// The arm grid (rows = thresholds, columns = fixation points).
    pub fn grid(&self) -> ArmGrid {
        self.grid
    }

    /// Number of arms.
    pub fn len(&self) -> usize {
        self.grid.n_arms()
    }

    /// Always `false`: an arm set has at least one arm.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Arm of threshold index `d` and fixation index `x`.
    pub fn arm(&self, d: usize, x: usize) -> Result<usize> {
        Ok(self.grid.arm(d, x)?)
    }

    /// `(threshold index, fixation index)` of `arm`.
    pub fn cell(&self, arm: usize) -> Result<(usize, usize)> {
        Ok(self.grid.cell(arm)?)
    }

    /// Threshold of `arm` (`arm < len()`).
    pub fn theta_of(&self, arm: usize) -> f64 {
        self.theta_id[arm / self.fixation.len()]
    }

    /// Fixation point of `arm`, physical units (`arm < len()`).
    pub fn fixation_of(&self, arm: usize) -> f64 {
        self.fixation[arm % self.fixation.len()]
    }
}

#[cfg(test)]
mod tests {

    use super::*;

    fn space() -> ClassSpace {
        abp_testkit::grid_space(&[16], &["a", "b"])
    }

    #[test]
    fn paper_arms_are_208_and_round_trip() {
        let fix: Vec<f64> = (0..16).map(f64::from).collect();
        let arms = ArmSet::new(&space(), &super::super::rl_thresholds(), &fix).unwrap();
        assert_eq!(arms.len(), 208);
        let a = arms.arm(10, 8).unwrap();
        assert_eq!((arms.theta_of(a), arms.fixation_of(a)), (0.95, 8.0));
        assert_eq!(arms.cell(a).unwrap(), (10, 8));
        let text = ron::to_string(&arms).unwrap();
        assert_eq!(ron::from_str::<ArmSet>(&text).unwrap(), arms);
    }

    #[test]
    fn points_map_to_class_representatives_sorted() {
        let arms = ArmSet::new(&space(), &[0.9, 0.5], &[8.7, 3.2]).unwrap();
        assert_eq!(arms.theta_id(), &[0.5, 0.9]);
        assert_eq!(arms.fixation(), &[3.0, 8.0]);
        assert_eq!(arms.fixation_classes(), &[3, 8]);
    }

    #[test]
    fn bad_arms_are_errors() {
        let s = space();
        let field = |r: Result<ArmSet>| match r {
            Err(ExperimentError::InvalidConfig { field, .. }) => field,
            other => panic!("{other:?}"),
        };
        assert_eq!(field(ArmSet::new(&s, &[], &[1.0])), "theta_id");
        assert_eq!(field(ArmSet::new(&s, &[0.5], &[])), "fixation");
        assert_eq!(field(ArmSet::new(&s, &[1.5], &[1.0])), "theta_id");
        assert_eq!(field(ArmSet::new(&s, &[f64::NAN], &[1.0])), "theta_id");
        assert_eq!(field(ArmSet::new(&s, &[0.5], &[16.0])), "fixation");
        assert_eq!(field(ArmSet::new(&s, &[0.5], &[-0.1])), "fixation");
        assert_eq!(field(ArmSet::new(&s, &[0.5], &[2.1, 2.6])), "fixation");
    }
}
