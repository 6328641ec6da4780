//! The conformance suite rejects broken backends (it is not a tautology), and
//! workspace invariants hold for arbitrary points.

use abp_core::Contact;
use abp_hw::{
    AxisRange, CartesianTapper, ContactShape, HwError, Millimetres, Position, ScriptedTapper,
    Workspace, conformance,
};
use proptest::prelude::*;

/// A tapper that silently clamps out-of-range targets (forbidden by the contract).
struct Clamping(ScriptedTapper);

impl CartesianTapper for Clamping {
    fn workspace(&self) -> &Workspace {
        self.0.workspace()
    }
    fn contact_shape(&self) -> ContactShape {
        self.0.contact_shape()
    }
    fn position(&self) -> Position {
        self.0.position()
    }
    fn move_to(&mut self, target: &Position) -> abp_hw::Result<Position> {
        let clamped = self.0.workspace().clamp(target)?;
        self.0.move_to(&clamped)
    }
    fn tap(&mut self) -> abp_hw::Result<Contact> {
        self.0.tap()
    }
}

/// A tapper that misses its targets by 1 mm.
struct Sloppy(ScriptedTapper);

impl CartesianTapper for Sloppy {
    fn workspace(&self) -> &Workspace {
        self.0.workspace()
    }
    fn contact_shape(&self) -> ContactShape {
        self.0.contact_shape()
    }
    fn position(&self) -> Position {
        self.0.position()
    }
    fn move_to(&mut self, target: &Position) -> abp_hw::Result<Position> {
        self.0.workspace().check_target(target)?;
        let mut off = *target;
        let x = target.as_mm()[0];
        let max = self.0.workspace().axes()[0].max.0;
        off.as_mm_mut()[0] = if x + 1.0 <= max { x + 1.0 } else { x - 1.0 };
        self.0.move_to(&off)
    }
    fn tap(&mut self) -> abp_hw::Result<Contact> {
        self.0.tap()
    }
}

fn workspace() -> Workspace {
    Workspace::new(vec![
        AxisRange::new("x", Millimetres(0.0), Millimetres(20.0)).unwrap(),
        AxisRange::new("y", Millimetres(0.0), Millimetres(4.0)).unwrap(),
    ])
    .unwrap()
}

fn scripted() -> ScriptedTapper {
    ScriptedTapper::new(workspace(), vec![Contact::new(2, 2, vec![0.0; 4]).unwrap()]).unwrap()
}

#[test]
fn clamping_backend_fails_the_out_of_range_check() {
    let r = std::panic::catch_unwind(|| {
        conformance::tapper_out_of_range_is_typed(&mut Clamping(scripted()));
    });
    assert!(
        r.is_err(),
        "a silently clamping backend must fail the suite"
    );
    // The honest double passes the same check.
    conformance::tapper_out_of_range_is_typed(&mut scripted());
}

#[test]
fn inaccurate_backend_fails_the_reach_check() {
    let r = std::panic::catch_unwind(|| {
        conformance::tapper_moves_reach_target(&mut Sloppy(scripted()));
    });
    assert!(
        r.is_err(),
        "a backend missing its targets must fail the suite"
    );
}

proptest! {
    #[test]
    fn check_target_agrees_with_contains_and_clamp_lands_inside(
        x in -5.0f64..25.0, y in -2.0f64..6.0
    ) {
        let w = workspace();
        let p = Position::new(&[x, y]).unwrap();
        prop_assert_eq!(w.check_target(&p).is_ok(), w.contains(&p));
        let c = w.clamp(&p).unwrap();
        prop_assert!(w.contains(&c));
        if w.contains(&p) {
            prop_assert_eq!(c, p);
        } else {
            let is_out_of_range = matches!(w.check_target(&p), Err(HwError::OutOfRange { .. }));
            prop_assert!(is_out_of_range);
        }
    }
}
