//! Workspaces: the reachable range (mm) of each tapper axis, and the wrist range of a hand.

use serde::{Deserialize, Serialize};

use crate::{Degrees, HwError, Millimetres, Position, Result};

/// The closed reachable interval `[min, max]` of one tapper axis, in mm.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisRange {
    /// Axis name, e.g. `"x"`.
    pub name: String,
    /// Lowest reachable coordinate.
    pub min: Millimetres,
    /// Highest reachable coordinate (`> min`).
    pub max: Millimetres,
}

impl AxisRange {
    /// A checked axis range.
    pub fn new(name: impl Into<String>, min: Millimetres, max: Millimetres) -> Result<Self> {
        let r = Self {
            name: name.into(),
            min,
            max,
        };
        r.check()?;
        Ok(r)
    }

    /// Checks the bounds are finite and `min < max`.
    pub fn check(&self) -> Result<()> {
        if !(self.min.0.is_finite() && self.max.0.is_finite() && self.min.0 < self.max.0) {
            return Err(HwError::InvalidWorkspace {
                axis: self.name.clone(),
                reason: format!(
                    "bounds must be finite with min < max, got [{}, {}] mm",
                    self.min.0, self.max.0
                ),
            });
        }
        Ok(())
    }

    /// Whether `v` (mm) lies in `[min, max]` (false for NaN).
    pub fn contains(&self, v: f64) -> bool {
        v >= self.min.0 && v <= self.max.0
    }

    /// Length `max - min` in mm.
    pub fn span(&self) -> Millimetres {
        Millimetres(self.max.0 - self.min.0)
    }
}

/// The reachable box of a Cartesian tapper: one [`AxisRange`] per axis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "Vec<AxisRange>", into = "Vec<AxisRange>")]
pub struct Workspace {
    axes: Vec<AxisRange>,
}

impl TryFrom<Vec<AxisRange>> for Workspace {
    type Error = HwError;
    fn try_from(axes: Vec<AxisRange>) -> Result<Self> {
        Self::new(axes)
    }
}

impl From<Workspace> for Vec<AxisRange> {
    fn from(w: Workspace) -> Self {
        w.axes
    }
}

impl Workspace {
    /// A checked workspace (at most [`abp_core::MAX_AXES`] axes, distinct names).
    pub fn new(axes: Vec<AxisRange>) -> Result<Self> {
        if axes.len() > abp_core::MAX_AXES {
            return Err(HwError::AxisMismatch {
                expected: abp_core::MAX_AXES,
                found: axes.len(),
            });
        }
        for (a, axis) in axes.iter().enumerate() {
            axis.check()?;
            if axes[..a].iter().any(|o| o.name == axis.name) {
                return Err(HwError::InvalidWorkspace {
                    axis: axis.name.clone(),
                    reason: "name is used by more than one axis".into(),
                });
            }
        }
        Ok(Self { axes })
    }

    /// The axes.
    pub fn axes(&self) -> &[AxisRange] {
        &self.axes
    }

    /// Number of axes.
    pub fn n_axes(&self) -> usize {
        self.axes.len()
    }

    /// Whether `p` has one coordinate per axis, each inside its range.
    pub fn contains(&self, p: &Position) -> bool {
        p.n_axes() == self.axes.len()
            && self.axes.iter().zip(p.as_mm()).all(|(a, &v)| a.contains(v))
    }

    /// `p` clamped into the workspace (NaN coordinates go to `min`).
    ///
    /// Backends never clamp silently; this is for callers that choose to.
    pub fn clamp(&self, p: &Position) -> Result<Position> {
        self.check_axes(p)?;
        let mut q = *p;
        for (v, a) in q.as_mm_mut().iter_mut().zip(&self.axes) {
            *v = if v.is_nan() {
                a.min.0
            } else {
                v.clamp(a.min.0, a.max.0)
            };
        }
        Ok(q)
    }

    /// `Ok` when `p` is reachable, else the typed error of the first offending axis.
    pub fn check_target(&self, p: &Position) -> Result<()> {
        self.check_axes(p)?;
        for (a, &v) in self.axes.iter().zip(p.as_mm()) {
            if !a.contains(v) {
                return Err(HwError::OutOfRange {
                    axis: a.name.clone(),
                    requested: v,
                    min: a.min.0,
                    max: a.max.0,
                });
            }
        }
        Ok(())
    }

    /// The centre of the workspace.
    pub fn centre(&self) -> Position {
        let mut p = Position::zeros(self.axes.len()).unwrap_or_default();
        for (v, a) in p.as_mm_mut().iter_mut().zip(&self.axes) {
            *v = 0.5 * (a.min.0 + a.max.0);
        }
        p
    }

    /// The point at fraction `f[a]` (0 = min, 1 = max) of each axis; fractions are clamped to `[0, 1]`.
    pub fn lerp(&self, f: &[f64]) -> Result<Position> {
        if f.len() != self.axes.len() {
            return Err(HwError::AxisMismatch {
                expected: self.axes.len(),
                found: f.len(),
            });
        }
        let mut p = Position::zeros(self.axes.len())?;
        for ((v, a), &t) in p.as_mm_mut().iter_mut().zip(&self.axes).zip(f) {
            let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
            *v = if t >= 1.0 {
                a.max.0
            } else {
                a.min.0 + t * (a.max.0 - a.min.0)
            };
        }
        Ok(p)
    }

    fn check_axes(&self, p: &Position) -> Result<()> {
        if p.n_axes() != self.axes.len() {
            return Err(HwError::AxisMismatch {
                expected: self.axes.len(),
                found: p.n_axes(),
            });
        }
        Ok(())
    }
}

/// The closed reachable interval of a hand's wrist rotation, in degrees.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WristRange {
    /// Lowest reachable orientation.
    pub min: Degrees,
    /// Highest reachable orientation (`> min`).
    pub max: Degrees,
}

impl WristRange {
    /// A checked wrist range.
    pub fn new(min: Degrees, max: Degrees) -> Result<Self> {
        if !(min.0.is_finite() && max.0.is_finite() && min.0 < max.0) {
            return Err(HwError::InvalidWorkspace {
                axis: "wrist".into(),
                reason: format!(
                    "bounds must be finite with min < max, got [{}, {}] deg",
                    min.0, max.0
                ),
            });
        }
        Ok(Self { min, max })
    }

    /// Whether `a` lies in `[min, max]` (false for NaN).
    pub fn contains(&self, a: Degrees) -> bool {
        a.0 >= self.min.0 && a.0 <= self.max.0
    }

    /// `a` clamped into the range (NaN goes to `min`).
    pub fn clamp(&self, a: Degrees) -> Degrees {
        if a.0.is_nan() {
            self.min
        } else {
            Degrees(a.0.clamp(self.min.0, self.max.0))
        }
    }

    /// `Ok` when `a` is reachable, else [`HwError::WristOutOfRange`].
    pub fn check_target(&self, a: Degrees) -> Result<()> {
        if self.contains(a) {
            Ok(())
        } else {
            Err(HwError::WristOutOfRange {
                requested_deg: a.0,
                min_deg: self.min.0,
                max_deg: self.max.0,
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ws() -> Workspace {
        Workspace::new(vec![
            AxisRange::new("x", Millimetres(0.0), Millimetres(20.0)).unwrap(),
            AxisRange::new("y", Millimetres(0.0), Millimetres(4.0)).unwrap(),
        ])
        .unwrap()
    }

    #[test]
    fn contains_clamp_and_check() {
        let w = ws();
        let inside = Position::new(&[10.0, 4.0]).unwrap();
        let outside = Position::new(&[-1.0, 5.0]).unwrap();
        assert!(w.contains(&inside));
        assert!(!w.contains(&outside));
        assert_eq!(w.clamp(&outside).unwrap().as_mm(), &[0.0, 4.0]);
        let err = w.check_target(&outside).unwrap_err();
        assert_eq!(
            err,
            HwError::OutOfRange {
                axis: "x".into(),
                requested: -1.0,
                min: 0.0,
                max: 20.0
            }
        );
        let nan = Position::new(&[f64::NAN, 1.0]).unwrap();
        assert!(!w.contains(&nan));
        assert!(w.check_target(&nan).is_err());
        assert!(matches!(
            w.check_target(&Position::zeros(1).unwrap()),
            Err(HwError::AxisMismatch {
                expected: 2,
                found: 1
            })
        ));
        assert_eq!(w.centre().as_mm(), &[10.0, 2.0]);
        assert_eq!(w.lerp(&[1.0, 0.25]).unwrap().as_mm(), &[20.0, 1.0]);
    }

    #[test]
    fn bad_workspaces_are_rejected() {
        assert!(AxisRange::new("x", Millimetres(1.0), Millimetres(1.0)).is_err());
        assert!(AxisRange::new("x", Millimetres(f64::NAN), Millimetres(1.0)).is_err());
        let x = AxisRange::new("x", Millimetres(0.0), Millimetres(1.0)).unwrap();
        assert!(Workspace::new(vec![x.clone(), x]).is_err());
        assert!(WristRange::new(Degrees(10.0), Degrees(0.0)).is_err());
        let w = WristRange::new(Degrees(0.0), Degrees(348.0)).unwrap();
        assert!(w.contains(Degrees(348.0)));
        assert!(matches!(
            w.check_target(Degrees(360.0)),
            Err(HwError::WristOutOfRange { .. })
        ));
        assert_eq!(w.clamp(Degrees(-5.0)), Degrees(0.0));
    }
}
