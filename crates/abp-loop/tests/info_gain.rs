//! Sessions with the information-gain policies and their held-out predictors.

use std::sync::Arc;

use crate::fixtures::*;
use abp_core::{Contact, ContactSet, JointClass};
use abp_filter::Belief;
use abp_hw::{CartesianTapper, Position};
use abp_loop::{
    ActionDecision, ActionSession, Decision, EpisodeScratch, LoopError, SessionParams,
    TapperEnvironment, TapperSession, run_episode,
};
use abp_policy::{
    InfoGainActionParams, InfoGainActions, InfoGainMoveParams, InfoGainMoves, InfoGainParams,
    MoveTargets, Policy,
};
use abp_sim::TapperSim;

#[test]
fn an_info_gain_session_repeats_run_episode_with_the_held_out_predictor() {
    let (space, sim, model, train) = rl_1d_with_train();
    let predictor = abp_loop::tapper_predictor(&model, &train, 2).unwrap();
    assert_eq!(
        (predictor.n_actions(), predictor.n_classes()),
        (1, space.len())
    );
    assert!((0..space.len()).all(|c| predictor.n_rows(0, c) == 2));
    // Held out: the rows are not the in-sample rows of the model trained on all of them.
    let (held, is_held) = abp_loop::training_rows(&model, &train).unwrap();
    assert!(is_held);
    assert_ne!(held, model.likelihood_matrix(&train).unwrap());
    let policy = || -> Box<dyn Policy> {
        Box::new(
            InfoGainMoves::new(
                &space,
                predictor.clone(),
                &InfoGainMoveParams::new(MoveTargets::Stride(vec![2])),
            )
            .unwrap(),
        )
    };
    let mut params = SessionParams::new([0.9, 0.999]);
    params.max_contacts = 25;
    params.seed = 2;
    let start = |sim: &mut TapperSim| {
        sim.set_object(1).unwrap();
        sim.move_to(&Position::new(&[12.5]).unwrap()).unwrap();
    };
    let mut episode_sim = sim.clone();
    start(&mut episode_sim);
    let mut env = TapperEnvironment::new(episode_sim, &model).unwrap();
    let mut scratch = EpisodeScratch::new(Belief::uniform(&space));
    let mut expected = [Decision::default(); 2];
    let mut trajectory = Vec::new();
    run_episode(
        &mut env,
        policy().as_mut(),
        &mut scratch,
        &params.thresholds,
        params.max_contacts,
        &mut params.policy_rng(),
        &mut expected,
        Some(&mut trajectory),
    )
    .unwrap();
    assert!(
        trajectory
            .windows(2)
            .any(|w| w[0].true_location != w[1].true_location),
        "information gain never moved: {trajectory:?}"
    );
    let model = Arc::new(model);
    let mut session = TapperSession::new(Arc::clone(&model), policy(), params).unwrap();
    let mut session_sim = sim.clone();
    start(&mut session_sim);
    let got = drive_session(&mut session, &mut session_sim, &space);
    assert_eq!(got.len(), 2);
    for (g, e) in got.iter().zip(&expected) {
        assert_eq!(
            (g.contacts, g.identity, g.location, g.capped),
            (e.contacts, e.identity, Some(e.location), e.capped)
        );
    }
}

#[test]
fn an_info_gain_action_session_repeats_run_action_episode() {
    let (_, model, train) = palpation_with_train();
    let predictor = abp_loop::action_predictor(&model, &train).unwrap();
    let belief_space = model.belief_space().clone();
    assert_eq!((predictor.n_actions(), predictor.n_classes()), (3, 2));
    assert!((0..3).all(|a| (0..2).all(|i| predictor.n_rows(a, i) == 4)));
    let policy = || {
        InfoGainActions::new(
            &belief_space,
            predictor.clone(),
            &InfoGainActionParams::new([0], InfoGainParams::default()),
        )
        .unwrap()
    };
    let mut params = SessionParams::new([0.9, 0.999]);
    params.max_contacts = 10;
    let contact = |a: usize| {
        let v = (a + 1) as f64 + 0.15;
        Contact::new(2, 1, vec![v, v + 0.05]).unwrap()
    };
    let mut rows = Vec::new();
    for a in 0..3 {
        let mut scratch = vec![0.0; model.scratch_len()];
        let mut out = vec![0.0; 2];
        model
            .object_log_lik_into(contact(a).as_ref(), a, &mut scratch, &mut out)
            .unwrap();
        rows.push(out);
    }
    let mut expected = [ActionDecision::default(); 2];
    table_episode(&model, rows, &mut policy(), &params, &mut expected);
    let mut session = ActionSession::new(Arc::new(model), Box::new(policy()), params).unwrap();
    let (mut got, mut actions) = (Vec::new(), Vec::new());
    while let Some(a) = session.next_action() {
        actions.push(a);
        got.extend(session.observe(contact(a).as_ref()).unwrap().decisions);
    }
    // After the initial action 0, information gain goes where the objects differ most.
    assert_eq!(actions[0], 0);
    assert!(actions[1..].iter().all(|&a| a == 2), "{actions:?}");
    assert_eq!(got.len(), 2);
    for (g, e) in got.iter().zip(&expected) {
        assert_eq!(
            (g.contacts, g.identity, g.capped),
            (e.contacts, e.object, e.capped)
        );
    }
}

#[test]
fn a_predictor_without_training_contacts_of_a_class_is_refused() {
    let (space, model, train) = palpation_with_train();
    let keep: Vec<usize> = (0..train.len())
        .filter(|&t| train.classes()[t] != JointClass(space.joint(1, 1).0))
        .collect();
    let mut partial = ContactSet::empty(2, 1);
    for t in keep {
        partial.push(train.contact(t), train.classes()[t]).unwrap();
    }
    let e = abp_loop::action_predictor(&model, &partial).unwrap_err();
    assert!(
        matches!(e, LoopError::NoPredictorRows { .. }) && e.to_string().contains("\"hard\""),
        "{e}"
    );
}
