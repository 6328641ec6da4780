//! The live tapper loop and the tapper session: it repeats `run_episode`
//! exactly, and its error paths leave it as it was.

use std::sync::Arc;

use crate::fixtures::*;
use abp_core::{ClassMove, ClassSpace, Contact, ContactSet, Identity, JointClass, LocationAxis};
use abp_filter::Belief;
use abp_hw::{CartesianTapper, Position};
use abp_loop::{
    Decision, Environment, EpisodeScratch, LoopError, SessionParams, TapperEnvironment,
    TapperSession, run_episode,
};
use abp_model::{HistogramModel, HistogramParams};
use abp_policy::{FixationNoiseParams, FixationParams, FixationPoint, FixationWithNoise, Policy};
use abp_sim::TapperSim;
use rand::SeedableRng;

#[test]
fn the_loop_runs_live_and_fixates() {
    let (space, mut sim, model) = rl_1d();
    sim.set_object(2).unwrap();
    sim.move_to(&Position::new(&[14.2]).unwrap()).unwrap();
    let mut env = TapperEnvironment::new(sim, &model).unwrap();
    assert_eq!(env.true_location(), 14);
    let mut policy =
        FixationPoint::new(space.location(), &FixationParams::new([8.0], 0.0)).unwrap();
    let mut scratch = EpisodeScratch::new(Belief::uniform(&space));
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(5);
    let mut decisions = [Decision::default(); 2];
    let mut trajectory = Vec::new();
    run_episode(
        &mut env,
        &mut policy,
        &mut scratch,
        &[0.3, 0.6],
        40,
        &mut rng,
        &mut decisions,
        Some(&mut trajectory),
    )
    .unwrap();
    assert!(decisions[0].contacts <= decisions[1].contacts);
    assert_eq!(trajectory[0].true_location, 14);
    // Fully active fixation carries the sensor to the fixation class (8 mm) and keeps it near there.
    let last = trajectory.last().unwrap().true_location;
    assert!(
        (7..=9).contains(&last),
        "ended at class {last}: {trajectory:?}"
    );
    // A move past the range is clamped by the backend and reported as executed.
    let executed = env.execute(&ClassMove::new(&[100]).unwrap()).unwrap();
    assert_eq!(env.true_location(), 15);
    assert_eq!(executed.deltas()[0], 15 - last as i64);
}

#[test]
fn a_session_repeats_run_episode_exactly_with_a_random_policy() {
    let (space, sim, model) = rl_1d();
    let model = Arc::new(model);
    let noisy = || -> Box<dyn Policy> {
        Box::new(
            FixationWithNoise::new(
                space.location(),
                &FixationNoiseParams::new([8.0], 0.0, [2.0]),
            )
            .unwrap(),
        )
    };
    let mut params = SessionParams::new([0.5, 0.9, 0.99]);
    params.max_contacts = 30;
    params.seed = 11;
    let start = |sim: &mut TapperSim| {
        sim.set_object(1).unwrap();
        sim.move_to(&Position::new(&[3.5]).unwrap()).unwrap();
    };

    // The whole-trial loop over the live environment, with the session's stream.
    let mut episode_sim = sim.clone();
    start(&mut episode_sim);
    let mut env = TapperEnvironment::new(episode_sim, &model).unwrap();
    let mut scratch = EpisodeScratch::new(Belief::uniform(&space));
    let mut expected = [Decision::default(); 3];
    run_episode(
        &mut env,
        noisy().as_mut(),
        &mut scratch,
        &params.thresholds,
        params.max_contacts,
        &mut params.policy_rng(),
        &mut expected,
        None,
    )
    .unwrap();

    // The same trial driven one contact at a time, twice (reset repeats it).
    let mut session = TapperSession::new(Arc::clone(&model), noisy(), params.clone()).unwrap();
    for _ in 0..2 {
        let mut session_sim = sim.clone();
        start(&mut session_sim);
        let got = drive_session(&mut session, &mut session_sim, &space);
        assert_eq!(got.len(), 3);
        for (g, e) in got.iter().zip(&expected) {
            assert_eq!(
                (g.contacts, g.identity, g.location, g.capped),
                (e.contacts, e.identity, Some(e.location), e.capped)
            );
        }
        assert!(session.is_done());
        session.reset();
        assert_eq!(session.contacts(), 0);
        assert_eq!(session.belief(), &Belief::uniform(&space));
    }
}

#[test]
fn session_errors_say_what_happened_and_leave_the_session_as_it_was() {
    let (space, mut sim, model) = rl_1d();
    let policy = FixationPoint::new(space.location(), &FixationParams::new([8.0], 0.0)).unwrap();
    let mut session = TapperSession::new(
        Arc::new(model),
        Box::new(policy),
        SessionParams::new([0.999]),
    )
    .unwrap();
    let e = session.moved(&ClassMove::new(&[1]).unwrap()).unwrap_err();
    assert!(matches!(e, LoopError::NoMoveRequested), "{e}");

    // A contact of the wrong shape.
    let wrong = Contact::new(2, 1, vec![0.0, 0.0]).unwrap();
    assert!(session.observe(wrong.as_ref()).is_err());
    assert_eq!(session.contacts(), 0);
    // A log-likelihood row of the wrong length.
    let e = session.observe_log_likelihood(&[0.0; 3]).unwrap_err();
    assert!(e.to_string().contains("log-likelihood row"), "{e}");

    sim.set_object(0).unwrap();
    sim.move_to(&Position::new(&[0.5]).unwrap()).unwrap();
    let step = session.observe(sim.tap().unwrap().as_ref()).unwrap();
    let requested = step
        .next_move
        .expect("fixation at 8 mm asks to move from 0.5 mm");
    let before = session.belief().clone();
    let e = session.observe(sim.tap().unwrap().as_ref()).unwrap_err();
    assert!(matches!(e, LoopError::MovePending { .. }), "{e}");
    assert!(e.to_string().contains("moved"), "{e}");
    assert_eq!(session.belief(), &before);
    assert_eq!(session.pending_move(), Some(&requested));
    // A move over the wrong number of axes is refused and the move stays pending.
    assert!(session.moved(&ClassMove::new(&[1, 1]).unwrap()).is_err());
    assert_eq!(session.pending_move(), Some(&requested));
    session.moved(&requested).unwrap();
    assert!(session.pending_move().is_none());
}

#[test]
fn bad_session_parameters_are_refused_naming_the_field() {
    let space = ClassSpace::new(
        vec![LocationAxis::new("x", "mm", 0.0, 1.0, 2).unwrap()],
        Identity::labelled("rod", ["a", "b"]).unwrap(),
    )
    .unwrap();
    let train = ContactSet::new(
        1,
        1,
        vec![0.0, 1.0, 2.0, 3.0],
        (0..4).map(JointClass).collect(),
    )
    .unwrap();
    let model = Arc::new(
        HistogramModel::train(&space, &train, &HistogramParams::default().check().unwrap())
            .unwrap(),
    );
    let policy = || Box::new(abp_policy::Passive) as Box<dyn Policy>;
    for (params, field) in [
        (SessionParams::new([0.9, 0.5]), "thresholds"),
        (SessionParams::new([1.0]), "thresholds"),
        (SessionParams::new(Vec::new()), "thresholds"),
        (
            SessionParams {
                max_contacts: 0,
                ..SessionParams::new([0.5])
            },
            "max_contacts",
        ),
        (
            SessionParams {
                min_contacts: 0,
                ..SessionParams::new([0.5])
            },
            "min_contacts",
        ),
    ] {
        let e = TapperSession::new(Arc::clone(&model), policy(), params).unwrap_err();
        assert!(e.to_string().contains(&format!("`{field}`")), "{e}");
    }
}
