//! Public-API tests of [`InfoGainReliable`]: valid actions without repeats in a
//! trial, determinism for a seed, the trust (posterior mean informativeness)
//! that starts at 1/2 and moves with the trial's contacts (up when they agree,
//! down when they contradict), and bad input as errors.

use abp_core::{ClassSpace, Identity, stream_rng};
use abp_filter::Belief;
use abp_policy::{
    ActionPolicy, ContactPredictor, ExplorationParams, InfoGainActionParams, InfoGainActions,
    InfoGainParams, InfoGainReliable, PolicyError, RELIABILITY_CELLS,
};
use proptest::prelude::*;

fn space(n_id: usize) -> ClassSpace {
    ClassSpace::identity_only(
        Identity::labelled("object", (0..n_id).map(|i| format!("o{i}"))).unwrap(),
    )
    .unwrap()
}

/// `n_actions` actions over `n_id` classes; at action `a` the row of class `c`
/// is `0` at `c` and `-sharp[a]` elsewhere.
fn predictor(n_id: usize, sharp: &[f64]) -> ContactPredictor {
    let mut b = ContactPredictor::builder(sharp.len(), n_id).unwrap();
    for (a, &s) in sharp.iter().enumerate() {
        for c in 0..n_id {
            let row: Vec<f64> = (0..n_id).map(|m| if m == c { 0.0 } else { -s }).collect();
            b.push_log_row(a, c, &row).unwrap();
        }
    }
    b.build().unwrap()
}

fn reliable(n_id: usize, sharp: &[f64], initial: &[usize], k: usize) -> InfoGainReliable {
    let inner = InfoGainActions::new(
        &space(n_id),
        predictor(n_id, sharp),
        &InfoGainActionParams::new([], InfoGainParams::exact(Default::default())),
    )
    .unwrap();
    let init = ExplorationParams::new(initial.to_vec())
        .check(sharp.len())
        .unwrap();
    InfoGainReliable::new(inner, init, k).unwrap()
}

/// One trial of `n` choices; the belief after contact `t` is `beliefs[t % len]`.
fn trial(p: &mut InfoGainReliable, beliefs: &[Belief], seed: u64, n: usize) -> Vec<usize> {
    let mut rng = stream_rng(seed, &[15]);
    p.reset();
    let mut current = 0;
    (0..n)
        .map(|t| {
            let a = p.choose(&beliefs[current], &mut rng).unwrap();
            current = (t + 1) % beliefs.len();
            p.observe(a, &beliefs[current]).unwrap();
            assert!((0.0..=1.0).contains(&p.trust()), "trust {}", p.trust());
            a
        })
        .collect()
}

fn problem() -> impl Strategy<Value = (usize, Vec<f64>, Vec<Vec<f64>>, usize, u64)> {
    (2usize..=4, 1usize..=8).prop_flat_map(|(n_id, n_act)| {
        (
            Just(n_id),
            prop::collection::vec(0.0f64..8.0, n_act),
            prop::collection::vec(prop::collection::vec(1e-9f64..1.0, n_id), 1..4),
            1usize..=n_act + 1,
            any::<u64>(),
        )
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    #[test]
    fn actions_are_valid_distinct_within_a_trial_and_reproducible(
        (n_id, sharp, ws, k, seed) in problem()
    ) {
        let n = sharp.len();
        let beliefs: Vec<Belief> = ws
            .iter()
            .map(|w| Belief::from_probs(&space(n_id), w).unwrap())
            .collect();
        let mut p = reliable(n_id, &sharp, &[], k);
        let a = trial(&mut p, &beliefs, seed, 2 * n);
        prop_assert!(a.iter().all(|&x| x < n));
        for half in [&a[..n], &a[n..]] {
            let mut seen = half.to_vec();
            seen.sort_unstable();
            seen.dedup();
            prop_assert_eq!(seen.len(), n, "{:?}", a);
        }
        let trust = p.trust();
        prop_assert!(trust.is_finite());
        prop_assert_eq!(&trial(&mut p, &beliefs, seed, 2 * n), &a, "same seed, same trial");
        prop_assert_eq!(p.trust(), trust);
        prop_assert_eq!(p.candidates(), k.min(n));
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
    let s = space(3);
    let belief = Belief::uniform(&s);
    let mut p = reliable(3, &[1.0, 5.0, 2.0, 0.5], &[3, 0], 2);
    let a = trial(&mut p, std::slice::from_ref(&belief), 4, 4);
    assert_eq!(&a[..2], &[3, 0]);
    assert!(matches!(
        p.observe(9, &belief),
        Err(PolicyError::UnknownAction { action: 9, .. })
    ));
    // A belief over other classes after the contact than before it.
    p.choose(&belief, &mut stream_rng(1, &[1])).unwrap();
    assert!(matches!(
        p.observe(0, &Belief::uniform(&space(2))),
        Err(PolicyError::PredictorShape { .. })
    ));
    let inner = || {
        InfoGainActions::new(
            &s,
            predictor(3, &[1.0, 2.0]),
            &InfoGainActionParams::new([], InfoGainParams::default()),
        )
        .unwrap()
    };
    let two = ExplorationParams::default().check(2).unwrap();
    assert!(matches!(
        InfoGainReliable::new(inner(), two.clone(), 0),
        Err(PolicyError::InvalidCount {
            name: "candidates",
            ..
        })
    ));
    let three = ExplorationParams::default().check(3).unwrap();
    assert!(matches!(
        InfoGainReliable::new(inner(), three, 1),
        Err(PolicyError::PredictorShape { .. })
    ));
    assert_eq!(
        InfoGainReliable::new(inner(), two, 1).unwrap().name(),
        "info_gain_reliable"
    );
}
