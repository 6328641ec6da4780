//! The 'fixation point' strategy [P000 Eq. 9] gated by the location
//! threshold `theta_loc` [P000 Eq. 8].

use abp_core::{ClassMove, LocationGrid, MAX_AXES};
use abp_filter::Belief;
use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::{Policy, PolicyError, Result};

/// Parameters of [`FixationPoint`]; [`FixationParams::check`] validates them
/// against a grid.
///
/// | Name | Default | Purpose | Range |
/// |---|---|---|---|
/// | `target` | — (required) | fixation point `x_fix` relative to the object, physical units per axis (paper 000 Sec. V-B: `[10.0, 1.0]` mm) | inside the grid on every axis |
/// | `theta_loc` | `0.0` | location belief threshold of [P000 Eq. 8]: `1` passive, `(0, 1)` weakly active, `0` active | `[0, 1]` |
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FixationParams {
    /// Fixation point in the axis units, one value per location axis.
    pub target: Vec<f64>,
    /// Location belief threshold `theta_loc` of [P000 Eq. 8].
    #[serde(default)]
    pub theta_loc: f64,
}

impl FixationParams {
    /// Parameters for a fixation point `target` (physical units) and threshold `theta_loc`.
    pub fn new(target: impl Into<Vec<f64>>, theta_loc: f64) -> Self {
        Self {
            target: target.into(),
            theta_loc,
        }
    }

    /// Checks the parameters against `grid` and maps the target to classes
    /// (`LocationAxis::class_of`: the class whose interval holds the value).
    ///
    /// Errors: a target with the wrong number of axes, a target coordinate
    /// outside its axis ([`PolicyError::TargetOutsideGrid`], naming the axis),
    /// or `theta_loc` not a finite value in `[0, 1]`.
    pub fn check(&self, grid: &LocationGrid) -> Result<ValidFixation> {
        check_unit_interval("theta_loc", self.theta_loc)?;
        if self.target.len() != grid.n_axes() {
            return Err(PolicyError::AxisCount {
                what: "target",
                expected: grid.n_axes(),
                found: self.target.len(),
            });
        }
        let mut target = [0; MAX_AXES];
        let mut classes = [1; MAX_AXES];
        for (a, (axis, &value)) in grid.axes().iter().zip(&self.target).enumerate() {
            target[a] = axis
                .class_of(value)
                .ok_or_else(|| PolicyError::TargetOutsideGrid {
                    axis: axis.name.clone(),
                    value,
                    unit: axis.unit.clone(),
                    min: axis.origin,
                    max: axis.origin + axis.span(),
                })?;
            classes[a] = axis.classes;
        }
        Ok(ValidFixation {
            target,
            classes,
            n_axes: grid.n_axes(),
            n_loc: grid.len(),
            theta_loc: self.theta_loc,
        })
    }
}

/// Errors unless `value` is finite and in `[0, 1]`.
pub(crate) fn check_unit_interval(name: &'static str, value: f64) -> Result<()> {
    if (0.0..=1.0).contains(&value) {
        Ok(())
    } else {
        Err(PolicyError::InvalidParameter {
            name,
            value,
            range: "finite and in [0, 1]",
        })
    }
}

/// Checked [`FixationParams`]: the fixation point as classes of one grid.
#[derive(Debug, Clone, PartialEq)]
pub struct ValidFixation {
    target: [usize; MAX_AXES],
    classes: [usize; MAX_AXES],
    n_axes: usize,
    n_loc: usize,
    theta_loc: f64,
}

impl ValidFixation {
    /// The fixation point as a class per axis.
    pub fn target_classes(&self) -> &[usize] {
        &self.target[..self.n_axes]
    }

    /// The location threshold `theta_loc`.
    pub fn theta_loc(&self) -> f64 {
        self.theta_loc
    }

    /// Class counts per axis of the grid the target was checked against.
    pub fn axis_classes(&self) -> &[usize] {
        &self.classes[..self.n_axes]
    }
}

/// Fixation point strategy [P000 Eq. 9] gated by [P000 Eq. 8].
///
/// When the move decision fires (`max_l P(x_l | z_{1:t}) > theta_loc`) with
/// MAP location `x_loc`, the move is `Δ = x_fix - x_loc` per axis in class
/// units: it takes a sensor that is where the belief says onto the fixation
/// point. Otherwise the move is zero. `theta_loc >= 1` never moves (passive;
/// guarded explicitly, so rounding of a marginal to just above 1 cannot
/// trigger a move), `theta_loc = 0` always moves (fully active). Since the
/// MAP location is in the grid and so is `x_fix`, `x_loc + Δ` is always in
/// the grid. `decide` does not allocate.
#[derive(Debug, Clone, PartialEq)]
pub struct FixationPoint {
    valid: ValidFixation,
}

impl FixationPoint {
    /// Checks `params` against `grid` and builds the policy.
    pub fn new(grid: &LocationGrid, params: &FixationParams) -> Result<Self> {
        Ok(Self::from_valid(params.check(grid)?))
    }

    /// Builds the policy from checked parameters.
    pub fn from_valid(valid: ValidFixation) -> Self {
        Self { valid }
    }

    /// The checked parameters.
    pub fn params(&self) -> &ValidFixation {
        &self.valid
    }

    /// The MAP flat location `x_loc` when the move decision of [P000 Eq. 8] fires
    /// for `belief`, else `None`.
    pub(crate) fn fired_map(&mut self, belief: &Belief) -> Result<Option<usize>> {
        if belief.axis_classes() != self.valid.axis_classes() {
            return Err(PolicyError::BeliefMismatch {
                expected: self.valid.axis_classes().to_vec(),
                found: belief.axis_classes().to_vec(),
            });
        }
        if self.valid.theta_loc >= 1.0 {
            return Ok(None);
        }
        Ok(belief.move_decision(self.valid.theta_loc))
    }

    /// The move from flat location `from` to the per-axis classes `to`.
    pub(crate) fn move_to(&self, belief: &Belief, from: usize, to: &[usize]) -> ClassMove {
        let mut mv = ClassMove::zero(self.valid.n_axes);
        for (a, (d, &t)) in mv.deltas_mut().iter_mut().zip(to).enumerate() {
            let c = belief.coord(from, a).expect("the belief matches the grid");
            *d = t as i64 - c as i64;
        }
        mv
    }
}

impl Policy for FixationPoint {
    fn name(&self) -> &str {
        "fixation"
    }

    fn decide(&mut self, belief: &Belief, _rng: &mut dyn Rng) -> Result<ClassMove> {
        Ok(match self.fired_map(belief)? {
            Some(map) => self.move_to(belief, map, self.valid.target_classes()),
            None => ClassMove::zero(self.valid.n_axes),
        })
    }
}

#[cfg(test)]
mod tests {
    use abp_core::LocationAxis;

    use super::*;

    fn grid() -> LocationGrid {
        LocationGrid::new(vec![
            LocationAxis::new("x", "mm", 0.0, 1.0, 20).unwrap(),
            LocationAxis::new("y", "mm", 0.0, 0.4, 10).unwrap(),
        ])
        .unwrap()
    }

    #[test]
    fn paper_fixation_point_maps_to_classes() {
        let v = FixationParams::new([10.0, 1.0], 0.0)
            .check(&grid())
            .unwrap();
        assert_eq!(v.target_classes(), &[10, 2]);
        assert_eq!(v.axis_classes(), &[20, 10]);
    }

    #[test]
    fn bad_params_are_rejected() {
        let err = FixationParams::new([10.0, 4.0], 0.0)
            .check(&grid())
            .unwrap_err();
        assert!(
            matches!(&err, PolicyError::TargetOutsideGrid { axis, value, .. } if axis == "y" && *value == 4.0),
            "{err}"
        );
        assert!(err.to_string().contains("[0, 4) mm"), "{err}");
        assert!(matches!(
            FixationParams::new([10.0], 0.0).check(&grid()),
            Err(PolicyError::AxisCount {
                what: "target",
                expected: 2,
                found: 1
            })
        ));
        for theta in [-0.1, 1.5, f64::NAN, f64::INFINITY] {
            assert!(matches!(
                FixationParams::new([10.0, 1.0], theta).check(&grid()),
                Err(PolicyError::InvalidParameter {
                    name: "theta_loc",
                    ..
                })
            ));
        }
    }

    #[test]
    fn params_deserialize_strictly_with_default_threshold() {
        let p: FixationParams = ron::from_str("(target: [10.0, 1.0])").unwrap();
        assert_eq!(p, FixationParams::new([10.0, 1.0], 0.0));
        assert!(ron::from_str::<FixationParams>("(target: [1.0], sigma: 2.0)").is_err());
    }
}
