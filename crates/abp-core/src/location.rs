//! Location axes and the grid of location classes they span.
//!
//! A location class `c` on an axis covers the physical interval
//! `[origin + c*step, origin + (c+1)*step)`; its representative value (used for
//! errors and moves) is `origin + c*step`, so class differences times `step`
//! give distances in the axis unit. The flat location index `l` over several
//! axes is row-major: the **first axis varies slowest**.

use serde::{Deserialize, Serialize};

use crate::{CoreError, Result};

/// One discretised location axis, e.g. `x` in mm with 20 classes of 1 mm.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LocationAxis {
    /// Axis name, e.g. `"x"`.
    pub name: String,
    /// Physical unit of `origin` and `step`, e.g. `"mm"`.
    pub unit: String,
    /// Physical coordinate of class 0.
    pub origin: f64,
    /// Width of one class in `unit`; strictly positive.
    pub step: f64,
    /// Number of classes; at least 1.
    pub classes: usize,
}

impl LocationAxis {
    /// Builds and checks an axis.
    pub fn new(
        name: impl Into<String>,
        unit: impl Into<String>,
        origin: f64,
        step: f64,
        classes: usize,
    ) -> Result<Self> {
        let axis = Self {
            name: name.into(),
            unit: unit.into(),
            origin,
            step,
            classes,
        };
        axis.check()?;
        Ok(axis)
    }

    /// Checks that the axis describes a usable grid.
    pub fn check(&self) -> Result<()> {
        let bad = |field: &'static str, reason: String| CoreError::InvalidAxis {
            axis: self.name.clone(),
            field,
            reason,
        };
        if self.name.trim().is_empty() {
            return Err(bad("name", "must not be empty".into()));
        }
        if !self.origin.is_finite() {
            return Err(bad(
                "origin",
                format!("must be finite, got {}", self.origin),
            ));
        }
        if !(self.step.is_finite() && self.step > 0.0) {
            return Err(bad(
                "step",
                format!("must be finite and > 0, got {}", self.step),
            ));
        }
        if self.classes == 0 {
            return Err(bad("classes", "must be at least 1".into()));
        }
        Ok(())
    }

    /// Physical value of class `class` (`origin + class*step`).
    pub fn value(&self, class: usize) -> f64 {
        self.origin + class as f64 * self.step
    }

    /// Physical length covered by the axis (`classes * step`).
    pub fn span(&self) -> f64 {
        self.classes as f64 * self.step
    }

    /// Class whose interval holds `value`, or `None` outside the axis.
    pub fn class_of(&self, value: f64) -> Option<usize> {
        // A relative tolerance keeps values on a class boundary (1.2 mm / 0.4 mm =
        // 2.9999999999999996) in the class they start.
        let rel = (value - self.origin) / self.step + 1e-9;
        if !rel.is_finite() || rel < 0.0 {
            return None;
        }
        let c = rel.floor() as usize;
        (c < self.classes).then_some(c)
    }

    /// Nearest class to `value`, clamped into the axis.
    pub fn nearest_class(&self, value: f64) -> usize {
        let rel = ((value - self.origin) / self.step).round();
        if rel.is_nan() || rel <= 0.0 {
            0
        } else {
            (rel as usize).min(self.classes - 1)
        }
    }
}

/// The grid of location classes spanned by zero or more axes.
///
/// Zero axes means a pure identity task: one location class, location known.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "Vec<LocationAxis>", into = "Vec<LocationAxis>")]
pub struct LocationGrid {
    axes: Vec<LocationAxis>,
    /// `strides[a]` = product of the class counts of the axes after `a`.
    strides: Vec<usize>,
    len: usize,
}

impl TryFrom<Vec<LocationAxis>> for LocationGrid {
    type Error = CoreError;
    fn try_from(axes: Vec<LocationAxis>) -> Result<Self> {
        Self::new(axes)
    }
}

impl From<LocationGrid> for Vec<LocationAxis> {
    fn from(grid: LocationGrid) -> Self {
        grid.axes
    }
}

impl LocationGrid {
    /// Builds a grid, checking every axis and that axis names are distinct.
    pub fn new(axes: Vec<LocationAxis>) -> Result<Self> {
        if axes.len() > crate::MAX_AXES {
            return Err(CoreError::InvalidAxis {
                axis: axes[crate::MAX_AXES].name.clone(),
                field: "location",
                reason: format!("at most {} location axes are supported", crate::MAX_AXES),
            });
        }
        for (a, axis) in axes.iter().enumerate() {
            axis.check()?;
            if axes[..a].iter().any(|other| other.name == axis.name) {
                return Err(CoreError::InvalidAxis {
                    axis: axis.name.clone(),
                    field: "name",
                    reason: "is used by more than one axis".into(),
                });
            }
        }
        let len = axes
            .iter()
            .try_fold(1usize, |acc, a| acc.checked_mul(a.classes))
            .ok_or_else(|| CoreError::InvalidAxis {
                axis: axes.last().map(|a| a.name.clone()).unwrap_or_default(),
                field: "classes",
                reason: "the product of class counts over the axes overflows".into(),
            })?;
        let mut strides = vec![1; axes.len()];
        for a in (0..axes.len().saturating_sub(1)).rev() {
            strides[a] = strides[a + 1] * axes[a + 1].classes;
        }
        Ok(Self { axes, strides, len })
    }

    /// A grid with no axes (pure identity task).
    pub fn empty() -> Self {
        Self {
            axes: Vec::new(),
            strides: Vec::new(),
            len: 1,
        }
    }

    /// The axes, first (slowest-varying) first.
    pub fn axes(&self) -> &[LocationAxis] {
        &self.axes
    }

    /// Number of axes.
    pub fn n_axes(&self) -> usize {
        self.axes.len()
    }

    /// Number of location classes `N_loc` (1 when there are no axes).
    pub fn len(&self) -> usize {
        self.len
    }

    /// Always false: a grid has at least one location class.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Stride of axis `a` in the flat location index.
    pub fn stride(&self, axis: usize) -> usize {
        self.strides[axis]
    }

    /// Flat row-major index of per-axis classes `coords` (first axis slowest).
    pub fn flat(&self, coords: &[usize]) -> Result<usize> {
        if coords.len() != self.axes.len() {
            return Err(CoreError::ShapeMismatch {
                expected: self.axes.len(),
                found: coords.len(),
            });
        }
        let mut l = 0;
        for (a, (&c, axis)) in coords.iter().zip(&self.axes).enumerate() {
            if c >= axis.classes {
                return Err(CoreError::IndexOutOfRange {
                    what: format!("location axis `{}`", axis.name),
                    index: c,
                    count: axis.classes,
                });
            }
            l += c * self.strides[a];
        }
        Ok(l)
    }

    /// Class on axis `axis` of flat location index `l`.
    pub fn coord(&self, l: usize, axis: usize) -> usize {
        (l / self.strides[axis]) % self.axes[axis].classes
    }

    /// Per-axis classes of flat location index `l`, written into `out`.
    pub fn coords_into(&self, l: usize, out: &mut [usize]) {
        for a in 0..self.axes.len() {
            out[a] = self.coord(l, a);
        }
    }

    /// Per-axis classes of flat location index `l`.
    pub fn coords(&self, l: usize) -> Vec<usize> {
        (0..self.axes.len()).map(|a| self.coord(l, a)).collect()
    }

    /// Location class holding the physical point `values` (one per axis), if inside the grid.
    pub fn class_of(&self, values: &[f64]) -> Option<usize> {
        if values.len() != self.axes.len() {
            return None;
        }
        let mut l = 0;
        for (a, (&v, axis)) in values.iter().zip(&self.axes).enumerate() {
            l += axis.class_of(v)? * self.strides[a];
        }
        Some(l)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid() -> LocationGrid {
        LocationGrid::new(vec![
            LocationAxis::new("x", "mm", 0.0, 1.0, 20).unwrap(),
            LocationAxis::new("y", "mm", 0.0, 0.4, 10).unwrap(),
        ])
        .unwrap()
    }

    #[test]
    fn flat_index_is_row_major_first_axis_slowest() {
        let g = grid();
        assert_eq!(g.len(), 200);
        assert_eq!(g.flat(&[0, 1]).unwrap(), 1);
        assert_eq!(g.flat(&[1, 0]).unwrap(), 10);
        assert_eq!(g.flat(&[19, 9]).unwrap(), 199);
        for l in 0..g.len() {
            assert_eq!(g.flat(&g.coords(l)).unwrap(), l);
        }
    }

    #[test]
    fn physical_points_map_to_classes() {
        let g = grid();
        assert_eq!(g.class_of(&[10.0, 1.0]), Some(g.flat(&[10, 2]).unwrap()));
        assert_eq!(g.class_of(&[20.0, 1.0]), None);
        assert_eq!(g.class_of(&[-0.1, 1.0]), None);
        assert_eq!(g.axes()[1].class_of(1.2), Some(3));
        assert_eq!(g.axes()[1].class_of(-1e-12), Some(0));
        assert_eq!(g.axes()[1].nearest_class(3.9), 9);
        assert_eq!(g.axes()[1].nearest_class(-3.0), 0);
    }

    #[test]
    fn bad_axes_are_rejected_with_the_field() {
        let err = LocationAxis::new("x", "mm", 0.0, 0.0, 3).unwrap_err();
        assert!(
            matches!(err, CoreError::InvalidAxis { field: "step", .. }),
            "{err}"
        );
        let err = LocationAxis::new("x", "mm", 0.0, 1.0, 0).unwrap_err();
        assert!(
            matches!(
                err,
                CoreError::InvalidAxis {
                    field: "classes",
                    ..
                }
            ),
            "{err}"
        );
        let x = LocationAxis::new("x", "mm", 0.0, 1.0, 3).unwrap();
        let err = LocationGrid::new(vec![x.clone(), x]).unwrap_err();
        assert!(
            matches!(err, CoreError::InvalidAxis { field: "name", .. }),
            "{err}"
        );
    }

    #[test]
    fn overflowing_grids_are_errors() {
        let big = |n: &str| LocationAxis::new(n, "mm", 0.0, 1.0, usize::MAX / 2).unwrap();
        let err = LocationGrid::new(vec![big("x"), big("y")]).unwrap_err();
        assert!(
            matches!(
                err,
                CoreError::InvalidAxis {
                    field: "classes",
                    ..
                }
            ),
            "{err}"
        );
    }

    #[test]
    fn empty_grid_has_one_location() {
        let g = LocationGrid::new(vec![]).unwrap();
        assert_eq!(g.len(), 1);
        assert_eq!(g.flat(&[]).unwrap(), 0);
        assert_eq!(g, LocationGrid::empty());
    }
}
