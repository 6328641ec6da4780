//! The replay backends return recorded contacts of the class they are at.

use std::sync::Arc;

use abp_core::{ClassSpace, ContactSet, Identity, JointClass, LocationAxis};
use abp_hw::{CartesianTapper, Degrees, Hand, HwError, Position};
use abp_sim::{ReplayHand, ReplayIndex, ReplayTapper, SimError};
use proptest::prelude::*;

/// 2-D space: x 3 classes of 1 mm from 0, y 2 classes of 0.4 mm from 0; 2 rods.
/// Contact values encode (contact index, joint class) so draws can be checked.
fn split(missing: Option<usize>) -> (ClassSpace, Arc<ContactSet>) {
    let space = ClassSpace::new(
        vec![
            LocationAxis::new("x", "mm", 0.0, 1.0, 3).unwrap(),
            LocationAxis::new("y", "mm", 0.0, 0.4, 2).unwrap(),
        ],
        Identity::labelled("rod", ["a", "b"]).unwrap(),
    )
    .unwrap();
    let mut values = Vec::new();
    let mut classes = Vec::new();
    for n in 0..space.len() {
        if Some(n) == missing {
            continue;
        }
        for rep in 0..3 {
            values.extend_from_slice(&[n as f64, rep as f64]);
            classes.push(JointClass(n));
        }
    }
    (
        space,
        Arc::new(ContactSet::new(1, 2, values, classes).unwrap()),
    )
}

#[test]
fn taps_draw_recorded_contacts_of_the_current_class() {
    let (space, set) = split(None);
    let index = Arc::new(ReplayIndex::new(space.clone(), Arc::clone(&set)).unwrap());
    let mut t = ReplayTapper::new(Arc::clone(&index), 1).unwrap();
    assert_eq!(t.workspace().axes()[0].max.0, 3.0);
    assert_eq!(t.workspace().axes()[1].max.0, 0.8);
    t.set_object(1).unwrap();
    t.move_to(&Position::new(&[2.5, 0.5]).unwrap()).unwrap();
    let n = space.joint(space.location().flat(&[2, 1]).unwrap(), 1);
    assert_eq!(t.joint_class(), n);
    for _ in 0..20 {
        let i = t.tap_index().unwrap();
        assert_eq!(set.class(i), n);
        assert_eq!(t.last_index(), Some(i));
        let c = t.tap().unwrap();
        assert_eq!(c.values()[0], n.0 as f64);
    }
    // Class representatives map to their own class (no rounding down at 0.4 * k).
    for l in 0..space.n_loc() {
        t.move_to_location(l).unwrap();
        assert_eq!(t.location(), l);
    }
    // The top edge belongs to the last class.
    t.move_to(&Position::new(&[3.0, 0.8]).unwrap()).unwrap();
    assert_eq!(t.location(), space.n_loc() - 1);
}

#[test]
fn reseeding_reproduces_the_draws_and_workers_share_the_split() {
    let (space, set) = split(None);
    let index = Arc::new(ReplayIndex::new(space, set).unwrap());
    let mut a = ReplayTapper::new(Arc::clone(&index), 0).unwrap();
    let mut b = ReplayTapper::new(Arc::clone(&index), 99).unwrap();
    a.reseed(42);
    b.reseed(42);
    let da: Vec<usize> = (0..16).map(|_| a.tap_index().unwrap()).collect();
    let db: Vec<usize> = (0..16).map(|_| b.tap_index().unwrap()).collect();
    assert_eq!(da, db);
    assert!(
        da.iter().any(|&i| i != da[0]),
        "draws vary within the class"
    );
    assert_eq!(Arc::strong_count(&index), 3);
}

#[test]
fn empty_classes_and_bad_moves_are_typed_errors() {
    let (space, set) = split(Some(3));
    let mut t = ReplayTapper::from_split(space.clone(), set, 1).unwrap();
    // Joint class 3 = location 1 (x 0, y 1), rod b.
    t.set_object(1).unwrap();
    t.move_to(&Position::new(&[0.5, 0.6]).unwrap()).unwrap();
    assert!(matches!(
        t.tap_index(),
        Err(HwError::NoRecording {
            joint_class: 3,
            location: 1,
            identity: 1
        })
    ));
    assert!(matches!(
        t.move_to(&Position::new(&[3.5, 0.0]).unwrap()),
        Err(HwError::OutOfRange { .. })
    ));
    assert!(matches!(
        t.set_object(2),
        Err(HwError::UnknownObject { .. })
    ));
    assert!(matches!(
        ReplayHand::from_split(space, Arc::new(ContactSet::empty(1, 5)), 0),
        Err(SimError::NotAHandSpace { .. })
    ));
}

#[test]
fn replay_hand_maps_orientation_to_class() {
    let space = ClassSpace::new(
        vec![LocationAxis::new("orientation", "deg", 0.0, 12.0, 30).unwrap()],
        Identity::labelled("object", ["a", "b"]).unwrap(),
    )
    .unwrap();
    let mut values = Vec::new();
    let mut classes = Vec::new();
    for n in 0..space.len() {
        values.extend_from_slice(&[n as f64, 0.0, 0.0, 0.0, 0.0]);
        classes.push(JointClass(n));
    }
    let set = Arc::new(ContactSet::new(1, 5, values, classes).unwrap());
    let mut h = ReplayHand::from_split(space.clone(), set, 3).unwrap();
    h.set_object(1).unwrap();
    h.rotate_wrist(Degrees(348.0)).unwrap();
    assert_eq!(h.location(), 29);
    let c = h.close_until_contact().unwrap();
    assert_eq!(c.values()[0], space.joint(29, 1).0 as f64);
    h.rotate_wrist(Degrees(24.0)).unwrap();
    let i = h.grasp_index().unwrap();
    assert_eq!(i, space.joint(2, 1).0);
    assert!(matches!(
        h.rotate_wrist(Degrees(361.0)),
        Err(HwError::WristOutOfRange { .. })
    ));
}

proptest! {
    #[test]
    fn any_position_in_the_workspace_taps_its_own_class(x in 0.0f64..=3.0, y in 0.0f64..=0.8, rod in 0usize..2, seed in any::<u64>()) {
        let (space, set) = split(None);
        let mut t = ReplayTapper::from_split(space.clone(), Arc::clone(&set), seed).unwrap();
        t.set_object(rod).unwrap();
        t.move_to(&Position::new(&[x, y]).unwrap()).unwrap();
        let i = t.tap_index().unwrap();
        let l = space.location().class_of(&[x, y]).unwrap_or(t.location());
        prop_assert_eq!(set.class(i), space.joint(l, rod));
    }
}

proptest! {
    /// The prefetch hint of the replay Monte Carlo: the peeked index is the one
    /// the next tap draws, wherever the tapper moves in between, and peeking
    /// leaves the stream as it was (a tapper that peeks before every tap
    /// draws exactly what one that never peeks draws).
    #[test]
    fn peeking_predicts_the_next_tap_and_leaves_the_stream_unchanged(
        seed in any::<u64>(),
        rod in 0usize..2,
        moves in proptest::collection::vec(proptest::option::of(0usize..6), 1..40),
    ) {
        let (space, set) = split(None);
        let index = Arc::new(ReplayIndex::new(space, set).unwrap());
        let mut peeking = ReplayTapper::new(Arc::clone(&index), seed).unwrap();
        let mut plain = ReplayTapper::new(index, seed).unwrap();
        for t in [&mut peeking, &mut plain] {
            t.set_object(rod).unwrap();
        }
        for step in moves {
            if let Some(l) = step {
                peeking.move_to_location(l).unwrap();
                plain.move_to_location(l).unwrap();
            }
            let peeked = peeking.peek_index();
            prop_assert_eq!(peeked, peeking.peek_index(), "a peek draws nothing");
            let drawn = peeking.tap_index().unwrap();
            prop_assert_eq!(peeked, Some(drawn));
            prop_assert_eq!(plain.tap_index().unwrap(), drawn);
        }
    }
}

#[test]
fn peeking_at_a_class_without_recordings_is_none() {
    let (space, set) = split(Some(3));
    let mut t = ReplayTapper::from_split(space, set, 1).unwrap();
    t.set_object(1).unwrap();
    t.move_to(&Position::new(&[0.5, 0.6]).unwrap()).unwrap();
    assert_eq!(t.peek_index(), None);
    assert!(t.tap_index().is_err());
    t.move_to_location(0).unwrap();
    assert_eq!(t.peek_index(), Some(t.tap_index().unwrap()));
}
