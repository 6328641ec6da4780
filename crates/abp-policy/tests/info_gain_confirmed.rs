//! Public-API tests of [`InfoGainConfirmed`]: valid actions without repeats in a
//! trial, determinism for a seed, the trust in the model that starts at 1/2 and
//! moves with the trial's contacts (up when they agree, down when they
//! contradict), and bad input as errors.

use abp_core::stream_rng;
use abp_filter::Belief;
use abp_policy::{ActionPolicy, InfoGainConfirmed};
use proptest::prelude::*;

use crate::trusted::{
    actions_are_valid_distinct_and_reproducible, explorer,
    initial_exploration_first_and_bad_input_errors, problem, space,
};

fn confirmed(n_id: usize, sharp: &[f64], initial: &[usize], k: usize) -> InfoGainConfirmed {
    explorer(n_id, sharp, initial, k)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    #[test]
    fn actions_are_valid_distinct_within_a_trial_and_reproducible(case in problem()) {
        actions_are_valid_distinct_and_reproducible::<InfoGainConfirmed>(case)?;
    }
}

#[test]
fn trust_starts_at_one_half_and_follows_the_contacts() {
    let s = space(3);
    let uniform = Belief::uniform(&s);
    let sure = |w: [f64; 3]| Belief::from_probs(&s, &w).unwrap();
    let mut p = confirmed(3, &[1.0, 2.0, 3.0, 4.0], &[], 1);
    let mut rng = stream_rng(3, &[1]);
    assert_eq!(p.trust(), 0.5);
    // A first contact from the uniform belief cannot tell the hypotheses apart.
    let a = p.choose(&uniform, &mut rng).unwrap();
    p.observe(a, &sure([0.6, 0.2, 0.2])).unwrap();
    assert!((p.trust() - 0.5).abs() < 1e-12);
    // A contact that agrees with the belief: the model is more likely right.
    let a = p.choose(&sure([0.6, 0.2, 0.2]), &mut rng).unwrap();
    p.observe(a, &sure([0.9, 0.05, 0.05])).unwrap();
    let agreed = p.trust();
    assert!(agreed > 0.5, "{agreed}");
    // One that contradicts it: less likely.
    let a = p.choose(&sure([0.9, 0.05, 0.05]), &mut rng).unwrap();
    p.observe(a, &sure([0.2, 0.7, 0.1])).unwrap();
    assert!(p.trust() < agreed);
    p.reset();
    assert_eq!(p.trust(), 0.5);
}

#[test]
fn a_trial_that_confirms_the_model_follows_the_ranking() {
    // Every contact agrees with a belief that grows towards class 0: the trust
    // tends to 1 and, with one candidate, the choices become the greedy ranking
    // (the sharpest untaken action first).
    let s = space(2);
    let sharp: Vec<f64> = (0..40).map(|a| a as f64 / 10.0).collect();
    let mut p = confirmed(2, &sharp, &[], 1);
    let mut rng = stream_rng(9, &[4]);
    let mut w = 0.5;
    let mut chosen = Vec::new();
    for _ in 0..30 {
        let before = Belief::from_probs(&s, &[w, 1.0 - w]).unwrap();
        chosen.push(p.choose(&before, &mut rng).unwrap());
        w = 1.0 - (1.0 - w) * 0.5;
        p.observe(
            *chosen.last().unwrap(),
            &Belief::from_probs(&s, &[w, 1.0 - w]).unwrap(),
        )
        .unwrap();
    }
    assert!(p.trust() > 0.99, "{}", p.trust());
    // The last ten choices are the sharpest untaken actions, in order.
    let mut untaken: Vec<usize> = (0..40).filter(|a| !chosen[..20].contains(a)).collect();
    untaken.sort_unstable_by(|a, b| b.cmp(a));
    assert_eq!(&chosen[20..], &untaken[..10]);
}

#[test]
fn the_initial_exploration_comes_first_and_bad_input_is_an_error() {
    initial_exploration_first_and_bad_input_errors::<InfoGainConfirmed>("info_gain_confirmed");
}
