//! Every backend of abp-sim passes the abp-hw conformance suite.

use std::sync::Arc;

use abp_core::{ClassSpace, ContactSet, Identity};
use abp_hw::{HandProtocol, SweepAxis, SweepProtocol};
use abp_sim::{
    HandSim, HandSimParams, ReplayHand, ReplayIndex, ReplayTapper, SetObject, TapperSim,
    TapperSimParams,
};

fn tapper_2d() -> TapperSim {
    TapperSim::new(&TapperSimParams::default(), 11).unwrap()
}

fn tapper_1d() -> TapperSim {
    TapperSim::new(&TapperSimParams::rl_1d(), 11).unwrap()
}

fn hand() -> HandSim {
    HandSim::new(&HandSimParams::default(), 5).unwrap()
}

/// A small recorded split: 1-D sweep over 4 mm in classes of 1 mm, 2 taps each.
fn recorded_tapper_split() -> (ClassSpace, Arc<ContactSet>) {
    let params = TapperSimParams {
        x_range_mm: 4.0,
        centre_x_mm: 2.0,
        y_range_mm: None,
        rod_diameters_mm: vec![4.0, 8.0],
        ..TapperSimParams::rl_1d()
    };
    let proto = SweepProtocol {
        axes: vec![SweepAxis {
            name: "x".into(),
            start_mm: 0.0,
            range_mm: 4.0,
            tap_step_mm: 0.5,
            class_mm: 1.0,
        }],
    };
    let space = ClassSpace::new(
        proto.location_axes().unwrap(),
        Identity::labelled("rod", ["4", "8"]).unwrap(),
    )
    .unwrap();
    let mut sim = TapperSim::new(&params, 1).unwrap();
    let set = proto.run(&mut sim, &mut SetObject, &space).unwrap();
    (space, Arc::new(set))
}

fn replay_tapper() -> ReplayTapper {
    let (space, set) = recorded_tapper_split();
    ReplayTapper::new(Arc::new(ReplayIndex::new(space, set).unwrap()), 3).unwrap()
}

fn replay_hand() -> ReplayHand {
    let proto = HandProtocol {
        start_deg: 0.0,
        step_deg: 90.0,
        orientations: 4,
        repetitions: 1,
    };
    let params = HandSimParams::default();
    let space = ClassSpace::new(
        vec![proto.location_axis().unwrap()],
        Identity::labelled("object", params.objects.iter().map(|o| o.label.clone())).unwrap(),
    )
    .unwrap();
    let mut sim = HandSim::new(&params, 2).unwrap();
    let reps = proto.run(&mut sim, &mut SetObject, &space).unwrap();
    let set = Arc::new(reps.into_iter().next().unwrap());
    ReplayHand::from_split(space, set, 9).unwrap()
}

abp_hw::tapper_conformance!(sim_tapper_2d, tapper_2d);
abp_hw::tapper_conformance!(sim_tapper_1d, tapper_1d);
abp_hw::tapper_conformance!(replay_tapper_backend, replay_tapper);
abp_hw::hand_conformance!(sim_hand, hand);
abp_hw::hand_conformance!(replay_hand_backend, replay_hand);

#[test]
fn backends_are_send() {
    fn is_send<T: Send + 'static>() {}
    is_send::<TapperSim>();
    is_send::<ReplayTapper>();
    is_send::<HandSim>();
    is_send::<ReplayHand>();
}
