//! The action session: it repeats `run_action_episode` and names its actions.

use std::sync::Arc;

use crate::fixtures::*;
use abp_core::Contact;
use abp_loop::{ActionDecision, ActionSession, LoopError, SessionParams};
use abp_policy::{ExplorationParams, RandomExploration};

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
