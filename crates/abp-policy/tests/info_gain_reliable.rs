//! Public-API tests of [`InfoGainReliable`]: valid actions without repeats in a
//! trial, determinism for a seed, the trust (posterior mean informativeness)
//! that starts at 1/2 and moves with the trial's contacts (up when they agree,
//! down when they contradict), and bad input as errors.

use abp_core::stream_rng;
use abp_filter::Belief;
use abp_policy::{ActionPolicy, InfoGainReliable, RELIABILITY_CELLS};
use proptest::prelude::*;

use crate::trusted::{
    actions_are_valid_distinct_and_reproducible, explorer,
    initial_exploration_first_and_bad_input_errors, problem, space,
};

fn reliable(n_id: usize, sharp: &[f64], initial: &[usize], k: usize) -> InfoGainReliable {
    explorer(n_id, sharp, initial, k)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    #[test]
    fn actions_are_valid_distinct_within_a_trial_and_reproducible(case in problem()) {
        actions_are_valid_distinct_and_reproducible::<InfoGainReliable>(case)?;
    }
}

#[test]
fn trust_starts_at_one_half_and_follows_the_contacts() {
    let s = space(3);
    let uniform = Belief::uniform(&s);
    let sure = |w: [f64; 3]| Belief::from_probs(&s, &w).unwrap();
    let mut p = reliable(3, &[1.0, 2.0, 3.0, 4.0], &[], 1);
    let mut rng = stream_rng(3, &[1]);
    assert!((p.trust() - 0.5).abs() < 1e-12);
    // A first contact from the uniform belief cannot tell informative from not.
    let a = p.choose(&uniform, &mut rng).unwrap();
    p.observe(a, &sure([0.6, 0.2, 0.2])).unwrap();
    assert!((p.trust() - 0.5).abs() < 1e-12);
    // A contact that agrees with the belief: contacts are more likely informative.
    let a = p.choose(&sure([0.6, 0.2, 0.2]), &mut rng).unwrap();
    p.observe(a, &sure([0.9, 0.05, 0.05])).unwrap();
    let agreed = p.trust();
    assert!(agreed > 0.5, "{agreed}");
    // One that contradicts it: less likely.
    let a = p.choose(&sure([0.9, 0.05, 0.05]), &mut rng).unwrap();
    p.observe(a, &sure([0.2, 0.7, 0.1])).unwrap();
    assert!(p.trust() < agreed);
    p.reset();
    assert!((p.trust() - 0.5).abs() < 1e-12);
    assert_eq!(p.posterior().len(), RELIABILITY_CELLS);
}

#[test]
fn agreeing_contacts_raise_the_trust_and_contradicting_ones_lower_it() {
    // Every contact agrees with a belief that grows towards class 0: the trust
    // rises with each contact (the likelihood of rho, 1 - rho + rho r with
    // r > 1, favours large rho) towards 1. Then contacts that reverse the
    // belief each time lower it below 1/2.
    let s = space(2);
    let sharp: Vec<f64> = (0..40).map(|a| a as f64 / 10.0).collect();
    let mut p = reliable(2, &sharp, &[], 1);
    let mut rng = stream_rng(9, &[4]);
    let mut w = 0.5;
    let mut last = p.trust();
    for t in 0..30 {
        let before = Belief::from_probs(&s, &[w, 1.0 - w]).unwrap();
        let a = p.choose(&before, &mut rng).unwrap();
        w = 1.0 - (1.0 - w) * 0.5;
        p.observe(a, &Belief::from_probs(&s, &[w, 1.0 - w]).unwrap())
            .unwrap();
        if t > 0 {
            assert!(p.trust() > last, "contact {t}: {last} -> {}", p.trust());
        }
        last = p.trust();
    }
    assert!(last > 0.8, "{last}");
    assert!(last < 1.0);
    p.reset();
    let mut w = 0.8;
    for _ in 0..30 {
        let before = Belief::from_probs(&s, &[w, 1.0 - w]).unwrap();
        let a = p.choose(&before, &mut rng).unwrap();
        w = 1.0 - w;
        p.observe(a, &Belief::from_probs(&s, &[w, 1.0 - w]).unwrap())
            .unwrap();
        assert!(p.trust() < last + 1e-12);
        last = p.trust();
    }
    assert!(last < 0.2, "{last}");
    assert!(last > 0.0);
}

#[test]
fn the_initial_exploration_comes_first_and_bad_input_is_an_error() {
    initial_exploration_first_and_bad_input_errors::<InfoGainReliable>("info_gain_reliable");
}
