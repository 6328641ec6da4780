//! The conformance suite every tapper and hand backend must pass.
//!
//! Each check is a public function that panics with a message when the backend
//! breaks the contract of [`CartesianTapper`] or [`Hand`]; the macros
//! [`tapper_conformance!`](crate::tapper_conformance) and
//! [`hand_conformance!`](crate::hand_conformance) stamp one `#[test]` per check
//! for a backend factory, so downstream crates run the suite in their own tests:
//!
//! ```
//! use abp_core::Contact;
//! use abp_hw::{AxisRange, Millimetres, ScriptedTapper, Workspace};
//!
//! fn scripted() -> ScriptedTapper {
//!     let ws = Workspace::new(vec![AxisRange::new("x", Millimetres(0.0), Millimetres(16.0)).unwrap()]).unwrap();
//!     ScriptedTapper::new(ws, vec![Contact::new(2, 3, vec![0.0; 6]).unwrap()]).unwrap()
//! }
//! abp_hw::tapper_conformance!(scripted_tapper, || scripted());
//! # fn main() { abp_hw::conformance::tapper_out_of_range_is_typed(&mut scripted()); }
//! ```

use crate::{CartesianTapper, Degrees, HAND_CHANNELS, Hand, HwError, Position};

/// Largest position error (mm) a backend may have on a reachable move
/// (the Cartesian robot of paper 000 Sec. IV has ~20 µm accuracy).
pub const POSITION_TOLERANCE_MM: f64 = 0.05;

/// Largest orientation error (degrees) a hand may have on a reachable rotation.
pub const ORIENTATION_TOLERANCE_DEG: f64 = 0.5;

fn fractions(n_axes: usize) -> Vec<Vec<f64>> {
    let pattern = [0.0, 1.0, 0.5, 0.25, 0.9, 0.1, 0.75, 0.3];
    (0..pattern.len())
        .map(|s| {
            (0..n_axes)
                .map(|a| pattern[(s + 3 * a) % pattern.len()])
                .collect()
        })
        .collect()
}

/// The position lies in the workspace, has its axis count and the declared shape is non-empty.
pub fn tapper_workspace_is_consistent<T: CartesianTapper>(t: &mut T) {
    let ws = t.workspace().clone();
    let p = t.position();
    assert_eq!(
        p.n_axes(),
        ws.n_axes(),
        "position and workspace axis counts"
    );
    assert!(ws.contains(&p), "initial position {p:?} outside {ws:?}");
    let shape = t.contact_shape();
    assert!(
        shape.samples > 0 && shape.channels > 0,
        "empty contact shape {shape:?}"
    );
}

/// Moves to reachable targets (corners, centre, interior points) reach them and are reported.
pub fn tapper_moves_reach_target<T: CartesianTapper>(t: &mut T) {
    let ws = t.workspace().clone();
    for f in fractions(ws.n_axes()) {
        let target = ws.lerp(&f).expect("lerp inside the workspace");
        let reached = t
            .move_to(&target)
            .unwrap_or_else(|e| panic!("reachable target {target:?} refused: {e}"));
        assert!(
            reached.max_abs_diff(&target) <= POSITION_TOLERANCE_MM,
            "asked {target:?}, reached {reached:?}"
        );
        assert!(
            ws.contains(&reached),
            "reached {reached:?} outside the workspace"
        );
        assert!(
            t.position().max_abs_diff(&reached) <= 1e-12,
            "position() {:?} differs from the reached {reached:?}",
            t.position()
        );
    }
}

/// Moves beyond either bound of each axis (and NaN targets, wrong axis counts) give the
/// typed error and leave the position unchanged.
pub fn tapper_out_of_range_is_typed<T: CartesianTapper>(t: &mut T) {
    let ws = t.workspace().clone();
    let start = t.move_to(&ws.centre()).expect("centre is reachable");
    for (a, axis) in ws.axes().iter().enumerate() {
        let span = axis.span().0;
        for bad in [
            axis.max.0 + 0.01 * span,
            axis.min.0 - 1.0,
            axis.max.0 + 1e3,
            f64::NAN,
        ] {
            let mut target = start;
            target.as_mm_mut()[a] = bad;
            match t.move_to(&target) {
                Err(HwError::OutOfRange {
                    axis: name,
                    requested,
                    min,
                    max,
                }) => {
                    assert_eq!(name, axis.name, "error names the axis");
                    assert!(
                        requested == bad || (bad.is_nan() && requested.is_nan()),
                        "requested {requested} vs {bad}"
                    );
                    assert_eq!((min, max), (axis.min.0, axis.max.0), "error bounds");
                }
                other => panic!("target {target:?} gave {other:?}, expected OutOfRange"),
            }
            assert!(
                t.position().max_abs_diff(&start) <= 1e-12,
                "position changed after a refused move"
            );
        }
    }
    let wrong = Position::zeros((ws.n_axes() + 1).min(abp_core::MAX_AXES)).expect("few axes");
    if wrong.n_axes() != ws.n_axes() {
        assert!(
            matches!(t.move_to(&wrong), Err(HwError::AxisMismatch { .. })),
            "a position with the wrong axis count must be refused"
        );
        assert!(t.position().max_abs_diff(&start) <= 1e-12);
    }
}

/// Taps at several positions have the declared shape and finite values, and do not move the sensor.
pub fn tapper_taps_have_declared_shape<T: CartesianTapper>(t: &mut T) {
    let ws = t.workspace().clone();
    let shape = t.contact_shape();
    for f in fractions(ws.n_axes()).into_iter().take(5) {
        let at = t
            .move_to(&ws.lerp(&f).expect("lerp"))
            .expect("reachable target");
        let c = t
            .tap()
            .unwrap_or_else(|e| panic!("tap at {at:?} failed: {e}"));
        assert_eq!(
            (c.samples(), c.channels()),
            (shape.samples, shape.channels),
            "tap shape"
        );
        assert!(
            c.values().iter().all(|v| v.is_finite()),
            "non-finite tap values"
        );
        assert!(
            t.position().max_abs_diff(&at) <= 1e-12,
            "a tap moved the sensor"
        );
    }
}

/// `move_by` adds the delta to the current position; an out-of-range delta is refused.
pub fn tapper_move_by_composes<T: CartesianTapper>(t: &mut T) {
    let ws = t.workspace().clone();
    let start = t.move_to(&ws.centre()).expect("centre is reachable");
    let mut delta = Position::zeros(ws.n_axes()).expect("axes");
    for (d, a) in delta.as_mm_mut().iter_mut().zip(ws.axes()) {
        *d = 0.1 * a.span().0;
    }
    let reached = t.move_by(&delta).expect("small move from the centre");
    for ((r, s), d) in reached.as_mm().iter().zip(start.as_mm()).zip(delta.as_mm()) {
        assert!(
            (r - (s + d)).abs() <= POSITION_TOLERANCE_MM,
            "move_by result"
        );
    }
    if let Some(a) = ws.axes().first() {
        let mut far = Position::zeros(ws.n_axes()).expect("axes");
        far.as_mm_mut()[0] = 2.0 * a.span().0;
        let before = t.position();
        assert!(matches!(t.move_by(&far), Err(HwError::OutOfRange { .. })));
        assert!(t.position().max_abs_diff(&before) <= 1e-12);
    }
}

fn wrist_targets<H: Hand>(h: &H) -> Vec<Degrees> {
    let r = h.wrist_range();
    [0.0, 1.0, 0.5, 0.1, 0.77]
        .iter()
        .map(|&f| {
            if f >= 1.0 {
                r.max
            } else {
                Degrees(r.min.0 + f * (r.max.0 - r.min.0))
            }
        })
        .collect()
}

/// Rotations within range reach the target and are reported; the shape has 5 channels.
pub fn hand_rotations_reach_target<H: Hand>(h: &mut H) {
    assert!(
        h.wrist_range().contains(h.orientation()),
        "initial orientation"
    );
    assert_eq!(h.contact_shape().channels, HAND_CHANNELS, "hand channels");
    assert!(h.contact_shape().samples > 0, "hand samples");
    for to in wrist_targets(h) {
        let reached = h
            .rotate_wrist(to)
            .unwrap_or_else(|e| panic!("reachable orientation {to} refused: {e}"));
        assert!(
            (reached.0 - to.0).abs() <= ORIENTATION_TOLERANCE_DEG,
            "asked {to}, reached {reached}"
        );
        assert_eq!(h.orientation(), reached, "orientation() after a rotation");
    }
}

/// Unreachable (and NaN) orientations give [`HwError::WristOutOfRange`] without moving.
pub fn hand_out_of_range_is_typed<H: Hand>(h: &mut H) {
    let r = h.wrist_range();
    let start = h
        .rotate_wrist(Degrees(0.5 * (r.min.0 + r.max.0)))
        .expect("mid orientation is reachable");
    for bad in [r.max.0 + 1.0, r.min.0 - 1.0, f64::NAN, f64::INFINITY] {
        match h.rotate_wrist(Degrees(bad)) {
            Err(HwError::WristOutOfRange {
                requested_deg,
                min_deg,
                max_deg,
            }) => {
                assert!(requested_deg == bad || (bad.is_nan() && requested_deg.is_nan()));
                assert_eq!((min_deg, max_deg), (r.min.0, r.max.0));
            }
            other => panic!("orientation {bad} gave {other:?}, expected WristOutOfRange"),
        }
        assert_eq!(
            h.orientation(),
            start,
            "orientation changed after a refused rotation"
        );
    }
}

/// Grasps at several orientations have the declared `samples x 5` shape and finite
/// values; open/close cycles repeat.
pub fn hand_grasps_have_declared_shape<H: Hand>(h: &mut H) {
    let shape = h.contact_shape();
    for to in wrist_targets(h) {
        h.rotate_wrist(to).expect("reachable orientation");
        for _ in 0..2 {
            let c = h
                .close_until_contact()
                .unwrap_or_else(|e| panic!("grasp at {to} failed: {e}"));
            assert_eq!((c.samples(), c.channels()), (shape.samples, HAND_CHANNELS));
            assert!(c.values().iter().all(|v| v.is_finite()));
            h.open().expect("open after a grasp");
        }
        let c = h.grasp_at(to).expect("grasp_at");
        assert_eq!(c.channels(), HAND_CHANNELS);
    }
}

/// Stamps the tapper conformance suite as a test module `$name` for a backend factory
/// `$make` (an expression callable with no argument, e.g. `|| make_backend()`).
#[macro_export]
macro_rules! tapper_conformance {
    ($name:ident, $make:expr) => {
        #[cfg(test)]
        // A factory given as `|| make()` is idiomatic in the macro call.
        #[allow(clippy::redundant_closure)]
        mod $name {
            #[allow(unused_imports)]
            use super::*;

            #[test]
            fn workspace_is_consistent() {
                $crate::conformance::tapper_workspace_is_consistent(&mut ($make)());
            }
            #[test]
            fn moves_reach_target() {
                $crate::conformance::tapper_moves_reach_target(&mut ($make)());
            }
            #[test]
            fn out_of_range_is_typed() {
                $crate::conformance::tapper_out_of_range_is_typed(&mut ($make)());
            }
            #[test]
            fn taps_have_declared_shape() {
                $crate::conformance::tapper_taps_have_declared_shape(&mut ($make)());
            }
            #[test]
            fn move_by_composes() {
                $crate::conformance::tapper_move_by_composes(&mut ($make)());
            }
        }
    };
}

/// Stamps the hand conformance suite as a test module `$name` for a backend factory `$make`.
#[macro_export]
macro_rules! hand_conformance {
    ($name:ident, $make:expr) => {
        #[cfg(test)]
        // A factory given as `|| make()` is idiomatic in the macro call.
        #[allow(clippy::redundant_closure)]
        mod $name {
            #[allow(unused_imports)]
            use super::*;

            #[test]
            fn rotations_reach_target() {
                $crate::conformance::hand_rotations_reach_target(&mut ($make)());
            }
            #[test]
            fn out_of_range_is_typed() {
                $crate::conformance::hand_out_of_range_is_typed(&mut ($make)());
            }
            #[test]
            fn grasps_have_declared_shape() {
                $crate::conformance::hand_grasps_have_declared_shape(&mut ($make)());
            }
        }
    };
}
