//! Sweep protocols for a Cartesian tapper: tap, move one step, tap ... over a grid
//! of positions, one pass per object; groups of consecutive taps form the
//! location classes.
//!
//! - 2-D SOLID (paper 000 Sec. IV): per rod, 200 taps 0.1 mm apart along a 20 mm
//!   row, 10 rows 0.4 mm apart; location classes 1 mm x 0.4 mm of 10 taps each;
//!   20 x 10 x 5 = 1,000 joint classes.
//! - 1-D RL (paper 001 Sec. II-B): per rod, 320 taps 0.05 mm apart over 16 mm;
//!   16 classes of 1 mm, 20 taps each.

use abp_core::{ClassSpace, ContactSet, JointClass, MAX_AXES};
use serde::{Deserialize, Serialize};

use super::{ObjectChanger, whole};
use crate::{CartesianTapper, HwError, Position, Result};

/// One swept axis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepAxis {
    /// Axis name (matches the class-space axis).
    pub name: String,
    /// Robot coordinate of the first tap, mm.
    pub start_mm: f64,
    /// Length swept, mm: taps at `start + k * tap_step` for `k * tap_step < range`.
    pub range_mm: f64,
    /// Move between consecutive taps on this axis, mm; must divide `class_mm`.
    pub tap_step_mm: f64,
    /// Width of one location class, mm; must divide `range_mm`.
    pub class_mm: f64,
}

/// A sweep over one or more axes. Axis 0 is swept fastest (the horizontal
/// sweep of paper 000), later axes step once per completed sweep of the
/// earlier ones (the vertical rows).
///
/// | Name | Default | Purpose | Range |
/// |---|---|---|---|
/// | `axes[a].name` | `x`, `y` | axis name | non-empty |
/// | `axes[a].start_mm` | 0 | first tap (robot frame) | finite |
/// | `axes[a].range_mm` | 20 / 4 | swept length | > 0 |
/// | `axes[a].tap_step_mm` | 0.1 / 0.4 | move between taps | > 0, divides `class_mm` |
/// | `axes[a].class_mm` | 1 / 0.4 | location class width | > 0, divides `range_mm` |
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepProtocol {
    /// Swept axes, fastest first; at most [`MAX_AXES`].
    pub axes: Vec<SweepAxis>,
}

impl Default for SweepProtocol {
    fn default() -> Self {
        Self::solid_2d()
    }
}

/// Per-axis counts of a checked sweep.
#[derive(Debug, Clone, Copy)]
struct AxisCounts {
    taps: usize,
    classes: usize,
    taps_per_class: usize,
}

impl SweepProtocol {
    /// The 2-D SOLID collection of paper 000 Sec. IV (x: 20 mm in 0.1 mm steps,
    /// classes of 1 mm; y: 4 mm in 0.4 mm steps, classes of 0.4 mm).
    pub fn solid_2d() -> Self {
        Self {
            axes: vec![
                SweepAxis {
                    name: "x".into(),
                    start_mm: 0.0,
                    range_mm: 20.0,
                    tap_step_mm: 0.1,
                    class_mm: 1.0,
                },
                SweepAxis {
                    name: "y".into(),
                    start_mm: 0.0,
                    range_mm: 4.0,
                    tap_step_mm: 0.4,
                    class_mm: 0.4,
                },
            ],
        }
    }

    /// The 1-D collection of paper 001 Sec. II-B (x: 16 mm in 0.05 mm steps, classes of 1 mm).
    pub fn rl_1d() -> Self {
        Self {
            axes: vec![SweepAxis {
                name: "x".into(),
                start_mm: 0.0,
                range_mm: 16.0,
                tap_step_mm: 0.05,
                class_mm: 1.0,
            }],
        }
    }

    /// Checks every field; errors name the field (e.g. `axes[0].tap_step_mm`).
    pub fn check(&self) -> Result<()> {
        self.counts().map(|_| ())
    }

    fn counts(&self) -> Result<Vec<AxisCounts>> {
        if self.axes.len() > MAX_AXES {
            return Err(HwError::InvalidProtocol {
                field: "axes".into(),
                reason: format!("at most {MAX_AXES} axes, got {}", self.axes.len()),
            });
        }
        self.axes
            .iter()
            .enumerate()
            .map(|(a, ax)| {
                let bad = |f: &str, reason: String| HwError::InvalidProtocol {
                    field: format!("axes[{a}].{f}"),
                    reason,
                };
                if ax.name.trim().is_empty() {
                    return Err(bad("name", "must not be empty".into()));
                }
                if !ax.start_mm.is_finite() {
                    return Err(bad(
                        "start_mm",
                        format!("must be finite, got {}", ax.start_mm),
                    ));
                }
                for (f, v) in [
                    ("range_mm", ax.range_mm),
                    ("tap_step_mm", ax.tap_step_mm),
                    ("class_mm", ax.class_mm),
                ] {
                    if !(v.is_finite() && v > 0.0) {
                        return Err(bad(f, format!("must be finite and > 0, got {v}")));
                    }
                }
                let classes = whole(ax.range_mm / ax.class_mm).ok_or_else(|| {
                    bad(
                        "class_mm",
                        format!(
                            "{} mm does not divide the range {} mm",
                            ax.class_mm, ax.range_mm
                        ),
                    )
                })?;
                let taps_per_class = whole(ax.class_mm / ax.tap_step_mm).ok_or_else(|| {
                    bad(
                        "tap_step_mm",
                        format!(
                            "{} mm does not divide the class width {} mm",
                            ax.tap_step_mm, ax.class_mm
                        ),
                    )
                })?;
                Ok(AxisCounts {
                    taps: classes * taps_per_class,
                    classes,
                    taps_per_class,
                })
            })
            .collect()
    }

    /// Number of taps per object.
    pub fn taps_per_object(&self) -> Result<usize> {
        Ok(self.counts()?.iter().map(|c| c.taps).product())
    }

    /// Number of taps in each location class.
    pub fn taps_per_class(&self) -> Result<usize> {
        Ok(self.counts()?.iter().map(|c| c.taps_per_class).product())
    }

    /// The location axes this sweep labels: origin `start_mm` (class values are robot
    /// coordinates), step = class width, unit mm.
    pub fn location_axes(&self) -> Result<Vec<abp_core::LocationAxis>> {
        let counts = self.counts()?;
        self.axes
            .iter()
            .zip(counts)
            .map(|(ax, c)| {
                abp_core::LocationAxis::new(
                    ax.name.clone(),
                    "mm",
                    ax.start_mm,
                    ax.class_mm,
                    c.classes,
                )
                .map_err(HwError::from)
            })
            .collect()
    }

    fn check_space(&self, counts: &[AxisCounts], space: &ClassSpace) -> Result<()> {
        let grid = space.location();
        if grid.n_axes() != self.axes.len() {
            return Err(HwError::SpaceMismatch {
                what: "number of location axes".into(),
                protocol: self.axes.len().to_string(),
                space: grid.n_axes().to_string(),
            });
        }
        for ((ax, c), sa) in self.axes.iter().zip(counts).zip(grid.axes()) {
            if sa.classes != c.classes {
                return Err(HwError::SpaceMismatch {
                    what: format!("class count of axis `{}`", ax.name),
                    protocol: c.classes.to_string(),
                    space: sa.classes.to_string(),
                });
            }
            if (sa.step - ax.class_mm).abs() > 1e-9 * ax.class_mm {
                return Err(HwError::SpaceMismatch {
                    what: format!("class width of axis `{}`", ax.name),
                    protocol: ax.class_mm.to_string(),
                    space: sa.step.to_string(),
                });
            }
        }
        Ok(())
    }

    /// Runs the sweep for every identity of `space`: installs each object with
    /// `changer`, then taps at every grid position (axis 0 fastest) and labels
    /// each contact with its joint class.
    ///
    /// Contacts are ordered by object, then position in tapping order.
    pub fn run<T, C>(
        &self,
        tapper: &mut T,
        changer: &mut C,
        space: &ClassSpace,
    ) -> Result<ContactSet>
    where
        T: CartesianTapper + ?Sized,
        C: ObjectChanger<T> + ?Sized,
    {
        let counts = self.counts()?;
        self.check_space(&counts, space)?;
        if tapper.workspace().n_axes() != self.axes.len() {
            return Err(HwError::AxisMismatch {
                expected: self.axes.len(),
                found: tapper.workspace().n_axes(),
            });
        }
        let shape = tapper.contact_shape();
        let per_object: usize = counts.iter().map(|c| c.taps).product();
        let total = per_object * space.n_id();
        let mut values = Vec::with_capacity(total * shape.samples * shape.channels);
        let mut classes = Vec::with_capacity(total);
        let n_axes = self.axes.len();
        let mut k = [0usize; MAX_AXES];
        let mut class = [0usize; MAX_AXES];
        for (i, label) in space.identity().labels.iter().enumerate() {
            changer.change_object(tapper, i, label)?;
            for t in 0..per_object {
                // Axis 0 fastest: decompose t into per-axis tap indices.
                let mut rest = t;
                for a in 0..n_axes {
                    k[a] = rest % counts[a].taps;
                    rest /= counts[a].taps;
                    class[a] = k[a] / counts[a].taps_per_class;
                }
                let mut target = Position::zeros(n_axes)?;
                for (a, v) in target.as_mm_mut().iter_mut().enumerate() {
                    let ax = &self.axes[a];
                    *v = ax.start_mm + k[a] as f64 * ax.tap_step_mm;
                }
                let contact = tapper.tap_at(&target)?;
                shape.check(&contact)?;
                values.extend_from_slice(contact.values());
                let l = space.location().flat(&class[..n_axes])?;
                classes.push(JointClass(l * space.n_id() + i));
            }
        }
        Ok(ContactSet::new(
            shape.samples,
            shape.channels,
            values,
            classes,
        )?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{AxisRange, Millimetres, ScriptedTapper, Workspace};
    use abp_core::{Contact, Identity};

    #[test]
    fn paper_protocols_have_the_paper_counts() {
        let s = SweepProtocol::solid_2d();
        assert_eq!(s.taps_per_object().unwrap(), 2000);
        assert_eq!(s.taps_per_class().unwrap(), 10);
        let axes = s.location_axes().unwrap();
        assert_eq!((axes[0].classes, axes[1].classes), (20, 10));
        let r = SweepProtocol::rl_1d();
        assert_eq!(r.taps_per_object().unwrap(), 320);
        assert_eq!(r.taps_per_class().unwrap(), 20);
        assert_eq!(r.location_axes().unwrap()[0].classes, 16);
    }

    #[test]
    fn bad_steps_name_the_field() {
        let mut s = SweepProtocol::solid_2d();
        s.axes[0].tap_step_mm = 0.3;
        let e = s.check().unwrap_err();
        assert!(
            matches!(&e, HwError::InvalidProtocol { field, .. } if field == "axes[0].tap_step_mm"),
            "{e}"
        );
        let mut s = SweepProtocol::solid_2d();
        s.axes[1].class_mm = 0.7;
        let e = s.check().unwrap_err();
        assert!(
            matches!(&e, HwError::InvalidProtocol { field, .. } if field == "axes[1].class_mm"),
            "{e}"
        );
        let mut s = SweepProtocol::rl_1d();
        s.axes[0].range_mm = -1.0;
        assert!(s.check().is_err());
    }

    #[test]
    fn sweep_taps_every_position_and_labels_by_group() {
        let proto = SweepProtocol {
            axes: vec![
                SweepAxis {
                    name: "x".into(),
                    start_mm: 1.0,
                    range_mm: 2.0,
                    tap_step_mm: 0.5,
                    class_mm: 1.0,
                },
                SweepAxis {
                    name: "y".into(),
                    start_mm: 0.0,
                    range_mm: 0.8,
                    tap_step_mm: 0.4,
                    class_mm: 0.4,
                },
            ],
        };
        let space = ClassSpace::new(
            proto.location_axes().unwrap(),
            Identity::labelled("rod", ["a", "b"]).unwrap(),
        )
        .unwrap();
        let ws = Workspace::new(vec![
            AxisRange::new("x", Millimetres(0.0), Millimetres(5.0)).unwrap(),
            AxisRange::new("y", Millimetres(0.0), Millimetres(1.0)).unwrap(),
        ])
        .unwrap();
        let script: Vec<Contact> = (0..3)
            .map(|i| Contact::new(1, 1, vec![f64::from(i)]).unwrap())
            .collect();
        let mut t = ScriptedTapper::new(ws, script).unwrap();
        let mut changes = Vec::new();
        let mut changer = |b: &mut ScriptedTapper, i: usize, label: &str| {
            b.set_object(i);
            changes.push(label.to_string());
            Ok(())
        };
        let set = proto.run(&mut t, &mut changer, &space).unwrap();
        assert_eq!(changes, ["a", "b"]);
        assert_eq!(set.len(), 16);
        let log = t.log();
        // x fastest: 1.0, 1.5, 2.0, 2.5 then y steps.
        assert_eq!(log[1].position.as_mm(), &[1.5, 0.0]);
        assert_eq!(log[4].position.as_mm(), &[1.0, 0.4]);
        for (n, rec) in log.iter().enumerate() {
            let kx = n % 4;
            let ky = (n / 4) % 2;
            let expected = space.joint(space.location().flat(&[kx / 2, ky]).unwrap(), n / 8);
            assert_eq!(set.class(n), expected, "tap {n}");
            assert_eq!(rec.object, n / 8);
            assert_eq!(set.contact(n).values()[0], (n % 3) as f64);
        }
        // A space of the wrong shape is refused.
        let wrong = ClassSpace::new(
            SweepProtocol::rl_1d().location_axes().unwrap(),
            Identity::labelled("rod", ["a"]).unwrap(),
        )
        .unwrap();
        assert!(matches!(
            proto.run(
                &mut t,
                &mut |_: &mut ScriptedTapper, _: usize, _: &str| Ok(()),
                &wrong
            ),
            Err(HwError::SpaceMismatch { .. })
        ));
    }
}
