//! The loops and sessions of abp-loop: the closed-form stop rule, the live
//! tapper, sessions that repeat `run_episode` / `run_action_episode` exactly,
//! and the session's error paths (each leaves the session as it was).

use std::sync::Arc;

use abp_core::{ClassMove, ClassSpace, Contact, ContactSet, Identity, JointClass, LocationAxis};
use abp_filter::Belief;
use abp_hw::{CartesianTapper, Position};
use abp_loop::{
    ActionDecision, ActionEnvironment, ActionModel, ActionModelKind, ActionScratch, ActionSession,
    Decision, Environment, EpisodeLimits, EpisodeScratch, Evidence, LoopError, SessionParams,
    TapperEnvironment, TapperSession, run_action_episode, run_episode,
};
use abp_model::{HistogramModel, HistogramParams};
use abp_policy::{
    ActionPolicy, ExplorationParams, FixationNoiseParams, FixationParams, FixationPoint,
    FixationWithNoise, InfoGainActionParams, InfoGainActions, InfoGainMoveParams, InfoGainMoves,
    InfoGainParams, MoveTargets, Policy, RandomExploration,
};
use abp_sim::{Protocol, Recipe, SetObject, Simulator, TapperSim};
use proptest::prelude::*;
use rand::SeedableRng;

/// Always returns the same likelihood row: object 0 twice as likely as the others.
struct Biased {
    row: Vec<f64>,
}

impl ActionEnvironment for Biased {
    fn n_actions(&self) -> usize {
        4
    }
    fn contact_at(&mut self, _action: usize) -> abp_loop::Result<Evidence<'_>> {
        Ok(Evidence::Likelihood(&self.row))
    }
}

fn objects(n: usize) -> ClassSpace {
    let labels: Vec<String> = (0..n).map(|k| format!("o{k}")).collect();
    ClassSpace::identity_only(Identity::labelled("object", labels).unwrap()).unwrap()
}

#[test]
fn the_stop_rule_matches_the_closed_form() {
    // P(object 0) after k contacts = 2^k / (2^k + 5): 0.29, 0.44, 0.62, 0.76, 0.86, 0.93.
    let mut env = Biased {
        row: vec![2.0, 1.0, 1.0, 1.0, 1.0, 1.0],
    };
    let mut policy = RandomExploration::new(4, &ExplorationParams::new([3, 1])).unwrap();
    let mut scratch = ActionScratch::new(Belief::uniform(&objects(6)));
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(3);
    let theta = [0.5, 0.9, 0.99];
    let mut d = [ActionDecision::default(); 3];
    let limits = EpisodeLimits {
        min_contacts: 1,
        max_contacts: 8,
    };
    run_action_episode(
        &mut env,
        &mut policy,
        &mut scratch,
        &theta,
        limits,
        &mut rng,
        &mut d,
    )
    .unwrap();
    let at = |contacts, capped| ActionDecision {
        contacts,
        object: 0,
        capped,
    };
    assert_eq!(d, [at(3, false), at(6, false), at(8, true)]);
    // The stop rule first applies after the initial exploration.
    let limits = EpisodeLimits {
        min_contacts: 4,
        max_contacts: 8,
    };
    run_action_episode(
        &mut env,
        &mut policy,
        &mut scratch,
        &theta,
        limits,
        &mut rng,
        &mut d,
    )
    .unwrap();
    assert_eq!(d, [at(4, false), at(6, false), at(8, true)]);
    // A policy over another number of actions is refused.
    let mut wrong = RandomExploration::new(5, &ExplorationParams::default()).unwrap();
    let e = run_action_episode(
        &mut env,
        &mut wrong as &mut dyn ActionPolicy,
        &mut scratch,
        &theta,
        limits,
        &mut rng,
        &mut d,
    )
    .unwrap_err();
    assert!(
        matches!(e, LoopError::LengthMismatch { .. }) && e.to_string().contains("random"),
        "{e}"
    );
}

fn rl_1d() -> (ClassSpace, TapperSim, HistogramModel) {
    let (space, sim, model, _) = rl_1d_with_train();
    (space, sim, model)
}

fn rl_1d_with_train() -> (ClassSpace, TapperSim, HistogramModel, ContactSet) {
    let recipe = Recipe::builtin("rl-1d").unwrap();
    let (Simulator::Tapper(params), Protocol::Sweep(protocol)) =
        (&recipe.simulator, &recipe.protocol)
    else {
        panic!("rl-1d is a tapper sweep")
    };
    let space = recipe.manifest().unwrap().class_space().unwrap();
    let mut sim = TapperSim::new(params, 3).unwrap();
    let train = protocol.run(&mut sim, &mut SetObject, &space).unwrap();
    let model = HistogramModel::train(&space, &train, &HistogramParams::default().check().unwrap())
        .unwrap();
    (space, sim, model, train)
}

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

/// Drives a session with the live simulator the way a robot's loop would:
/// tap, observe, execute the requested move, report it.
fn drive_session(
    session: &mut TapperSession,
    sim: &mut TapperSim,
    space: &ClassSpace,
) -> Vec<abp_loop::ThresholdDecision> {
    let grid = space.location();
    let mut decisions = Vec::new();
    loop {
        let contact = sim.tap().unwrap();
        let step = session.observe(contact.as_ref()).unwrap();
        decisions.extend(step.decisions.iter().copied());
        if step.done {
            return decisions;
        }
        if let Some(requested) = &step.next_move {
            let before = sim.position();
            let mut target = before;
            target.as_mm_mut()[0] += requested.deltas()[0] as f64 * grid.axes()[0].step;
            let target = sim.workspace().clamp(&target).unwrap();
            let reached = sim.move_to(&target).unwrap();
            let executed = abp_loop::executed_move(grid, &before, &reached);
            session.moved(&executed).unwrap();
        }
    }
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

/// An action-chosen environment whose object rows are drawn from a table per action.
struct Table {
    rows: Vec<Vec<f64>>,
    n_actions: usize,
}

impl ActionEnvironment for Table {
    fn n_actions(&self) -> usize {
        self.n_actions
    }
    fn contact_at(&mut self, action: usize) -> abp_loop::Result<Evidence<'_>> {
        Ok(Evidence::LogLikelihood(&self.rows[action]))
    }
}

/// `run_action_episode` over a [`Table`] of `rows` (one object row per action) with the
/// session's stream, limits and thresholds.
fn table_episode(
    model: &ActionModel,
    rows: Vec<Vec<f64>>,
    policy: &mut dyn ActionPolicy,
    params: &SessionParams,
    expected: &mut [ActionDecision],
) {
    let mut env = Table {
        n_actions: rows.len(),
        rows,
    };
    let mut scratch = ActionScratch::new(Belief::uniform(model.belief_space()));
    let limits = EpisodeLimits {
        min_contacts: params.min_contacts,
        max_contacts: params.max_contacts,
    };
    run_action_episode(
        &mut env,
        policy,
        &mut scratch,
        &params.thresholds,
        limits,
        &mut params.policy_rng(),
        expected,
    )
    .unwrap();
}

fn palpation_like() -> (ClassSpace, ActionModel) {
    let (space, model, _) = palpation_with_train();
    (space, model)
}

fn palpation_with_train() -> (ClassSpace, ActionModel, ContactSet) {
    // 3 actions x 2 objects, 2 samples x 1 channel; action 2 separates the objects best.
    let space = ClassSpace::new(
        vec![LocationAxis::new("action", "index", 0.0, 1.0, 3).unwrap()],
        Identity::labelled("nodule", ["none", "hard"]).unwrap(),
    )
    .unwrap();
    let mut values = Vec::new();
    let mut classes = Vec::new();
    for a in 0..3 {
        for i in 0..2 {
            for k in 0..4 {
                let v = (i * (a + 1)) as f64 + 0.1 * k as f64;
                values.extend([v, v + 0.05]);
                classes.push(JointClass(a * 2 + i));
            }
        }
    }
    let train = ContactSet::new(2, 1, values, classes).unwrap();
    let params = HistogramParams {
        bins: 6,
        ..HistogramParams::default()
    };
    let model =
        ActionModel::train(&space, &train, &params, ActionModelKind::PerOrientation).unwrap();
    (space, model, train)
}

#[test]
fn an_action_session_repeats_run_action_episode_and_names_its_actions() {
    let (space, model) = palpation_like();
    assert_eq!(model.n_actions(), 3);
    assert_eq!(model.action_axis().unit, "index");
    let model = Arc::new(model);
    let policy = || RandomExploration::new(3, &ExplorationParams::new([1])).unwrap();
    let mut params = SessionParams::new([0.6, 0.9, 0.99]);
    params.seed = 4;
    params.max_contacts = 12;
    // Scores of one contact per action for a hard nodule, as the model gives them.
    let mut rows = Vec::new();
    for a in 0..3 {
        let v = (a + 1) as f64;
        let contact = Contact::new(2, 1, vec![v, v + 0.05]).unwrap();
        let mut scratch = vec![0.0; model.scratch_len()];
        let mut out = vec![0.0; 2];
        model
            .object_log_lik_into(contact.as_ref(), a, &mut scratch, &mut out)
            .unwrap();
        rows.push(out);
    }
    let mut expected = [ActionDecision::default(); 3];
    table_episode(&model, rows.clone(), &mut policy(), &params, &mut expected);

    let mut session = ActionSession::new(Arc::clone(&model), Box::new(policy()), params).unwrap();
    assert_eq!(
        session.next_action(),
        Some(1),
        "the initial exploration comes first"
    );
    let mut got = Vec::new();
    while let Some(a) = session.next_action() {
        let v = (a + 1) as f64;
        let contact = Contact::new(2, 1, vec![v, v + 0.05]).unwrap();
        let step = session.observe(contact.as_ref()).unwrap();
        assert_eq!(step.action, a);
        assert!((step.identity_marginal.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        got.extend(step.decisions);
    }
    assert_eq!(got.len(), 3);
    for (g, e) in got.iter().zip(&expected) {
        assert_eq!(
            (g.contacts, g.identity, g.capped),
            (e.contacts, e.object, e.capped)
        );
        assert_eq!(g.location, None);
    }
    let e = session.observe_log_likelihood(&[0.0, 0.0]).unwrap_err();
    assert!(matches!(e, LoopError::SessionDone { .. }), "{e}");
    assert_eq!(space.n_loc(), 3);
}

#[test]
fn an_action_session_refuses_a_policy_over_other_actions() {
    let (_, model) = palpation_like();
    let policy = RandomExploration::new(5, &ExplorationParams::default()).unwrap();
    let e = ActionSession::new(Arc::new(model), Box::new(policy), SessionParams::new([0.9]))
        .unwrap_err();
    assert!(e.to_string().contains("actions of policy"), "{e}");
}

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

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Whatever the evidence, a session's marginals stay normalised and finite,
    /// its decisions come in threshold order, and it repeats `run_episode`.
    #[test]
    fn session_steps_stay_normalised_and_repeat_the_episode(
        rows in proptest::collection::vec(proptest::collection::vec(-30.0f64..0.0, 8), 1..20),
        seed in 0u64..1000,
    ) {
        let space = ClassSpace::new(
            vec![LocationAxis::new("x", "mm", 0.0, 1.0, 4).unwrap()],
            Identity::labelled("rod", ["a", "b"]).unwrap(),
        ).unwrap();
        let train = ContactSet::new(1, 1, (0..8).map(f64::from).collect(), (0..8).map(JointClass).collect()).unwrap();
        let model = Arc::new(HistogramModel::train(&space, &train, &HistogramParams::default().check().unwrap()).unwrap());
        let mut params = SessionParams::new([0.6, 0.8, 0.95]);
        params.max_contacts = rows.len() as u32;
        params.seed = seed;
        let policy = || -> Box<dyn Policy> {
            Box::new(FixationWithNoise::new(space.location(), &FixationNoiseParams::new([1.0], 0.3, [1.0])).unwrap())
        };

        /// Replays `rows` in order; moves clamp to the grid.
        struct Scripted<'r> { rows: &'r [Vec<f64>], next: usize, at: i64 }
        impl Environment for Scripted<'_> {
            fn observe(&mut self) -> abp_loop::Result<Evidence<'_>> {
                self.next += 1;
                Ok(Evidence::LogLikelihood(&self.rows[self.next - 1]))
            }
            fn execute(&mut self, requested: &ClassMove) -> abp_loop::Result<ClassMove> {
                let to = (self.at + requested.deltas()[0]).clamp(0, 3);
                let executed = ClassMove::new(&[to - self.at])?;
                self.at = to;
                Ok(executed)
            }
            fn true_location(&self) -> usize { self.at as usize }
        }

        let mut env = Scripted { rows: &rows, next: 0, at: 0 };
        let mut scratch = EpisodeScratch::new(Belief::uniform(&space));
        let mut expected = [Decision::default(); 3];
        run_episode(&mut env, policy().as_mut(), &mut scratch, &params.thresholds, params.max_contacts, &mut params.policy_rng(), &mut expected, None).unwrap();

        let mut session = TapperSession::new(model, policy(), params).unwrap();
        let mut at = 0i64;
        let mut got = Vec::new();
        for row in &rows {
            let step = session.observe_log_likelihood(row).unwrap();
            for m in [&step.identity_marginal, &step.location_marginal] {
                prop_assert!(m.iter().all(|p| p.is_finite() && *p >= 0.0));
                prop_assert!((m.iter().sum::<f64>() - 1.0).abs() < 1e-9);
            }
            got.extend(step.decisions.iter().copied());
            if step.done { break; }
            if let Some(requested) = &step.next_move {
                let to = (at + requested.deltas()[0]).clamp(0, 3);
                session.moved(&ClassMove::new(&[to - at]).unwrap()).unwrap();
                at = to;
            }
        }
        prop_assert_eq!(got.len(), 3);
        prop_assert!(got.windows(2).all(|w| w[0].threshold <= w[1].threshold && w[0].contacts <= w[1].contacts));
        for (g, e) in got.iter().zip(&expected) {
            prop_assert_eq!((g.contacts, g.identity, g.location, g.capped), (e.contacts, e.identity, Some(e.location), e.capped));
        }
    }
}
