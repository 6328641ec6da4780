//! The closed-form stop rule of the action-chosen loop.

use crate::fixtures::*;
use abp_filter::Belief;
use abp_loop::{ActionDecision, ActionScratch, EpisodeLimits, LoopError, run_action_episode};
use abp_policy::{ActionPolicy, ExplorationParams, RandomExploration};
use rand::SeedableRng;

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
