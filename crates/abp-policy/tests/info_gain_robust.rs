//! Public-API tests of [`InfoGainRobust`]: valid actions, no repeats within a
//! trial until every action was taken, determinism for a seed, the choice drawn
//! from the `k` best-ranked actions, and the training-split rule for `k`.

use abp_core::stream_rng;
use abp_filter::Belief;
use abp_policy::{
    ActionPolicy, ExplorationParams, InfoGainActionParams, InfoGainActions, InfoGainParams,
    InfoGainRobust, InfoGainSpread, PolicyError, plausibly_best_count,
};
use proptest::prelude::*;

use crate::trusted::{constructor_errors, k_best, predictor, space};

fn robust(n_id: usize, sharp: &[f64], initial: &[usize], k: usize) -> InfoGainRobust {
    k_best(InfoGainRobust::new, n_id, sharp, initial, k)
}

/// One trial of `n` choices from a fixed belief.
fn trial(p: &mut InfoGainRobust, belief: &Belief, seed: u64, n: usize) -> Vec<usize> {
    let mut rng = stream_rng(seed, &[12]);
    p.reset();
    (0..n)
        .map(|_| {
            let a = p.choose(belief, &mut rng).unwrap();
            p.observe(a, belief).unwrap();
            a
        })
        .collect()
}

fn problem() -> impl Strategy<Value = (usize, Vec<f64>, Vec<f64>, usize, u64)> {
    (2usize..=4, 1usize..=8).prop_flat_map(|(n_id, n_act)| {
        (
            Just(n_id),
            prop::collection::vec(0.0f64..8.0, n_act),
            prop::collection::vec(0.01f64..1.0, n_id),
            1usize..=n_act + 1,
            any::<u64>(),
        )
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    #[test]
    fn actions_are_valid_distinct_within_a_trial_and_reproducible(
        (n_id, sharp, w, k, seed) in problem()
    ) {
        let n = sharp.len();
        let belief = Belief::from_probs(&space(n_id), &w).unwrap();
        let mut p = robust(n_id, &sharp, &[], k);
        let a = trial(&mut p, &belief, seed, 2 * n);
        prop_assert!(a.iter().all(|&x| x < n));
        // The first n choices take every action once, then the memory restarts.
        for half in [&a[..n], &a[n..]] {
            let mut seen = half.to_vec();
            seen.sort_unstable();
            seen.dedup();
            prop_assert_eq!(seen.len(), n, "{:?}", a);
        }
        prop_assert_eq!(&trial(&mut p, &belief, seed, 2 * n), &a, "same seed, same trial");
        prop_assert_eq!(p.candidates(), k.min(n));
    }

    #[test]
    fn the_choice_is_among_the_k_best_ranked_untaken_actions(
        (n_id, sharp, w, k, seed) in problem()
    ) {
        let belief = Belief::from_probs(&space(n_id), &w).unwrap();
        let mut p = robust(n_id, &sharp, &[], k);
        let mut scorer = InfoGainActions::new(
            &space(n_id),
            predictor(n_id, &sharp),
            &InfoGainActionParams::new([], InfoGainParams::exact(Default::default())),
        )
        .unwrap();
        let e: Vec<f64> = (0..sharp.len())
            .map(|a| scorer.expected_objective(&belief, a).unwrap())
            .collect();
        let a = p.choose(&belief, &mut stream_rng(seed, &[1])).unwrap();
        // Fewer than k actions rank strictly better than the chosen one.
        let better = e.iter().filter(|&&x| x < e[a]).count();
        prop_assert!(better < k, "action {a} has {better} better of {e:?}, k = {k}");
    }

    #[test]
    fn with_one_candidate_it_is_info_gain_spread((n_id, sharp, w, _k, seed) in problem()) {
        let belief = Belief::from_probs(&space(n_id), &w).unwrap();
        let n = sharp.len();
        let mut r = robust(n_id, &sharp, &[], 1);
        let inner = InfoGainActions::new(
            &space(n_id),
            predictor(n_id, &sharp),
            &InfoGainActionParams::new([], InfoGainParams::exact(Default::default())),
        )
        .unwrap();
        let mut s = InfoGainSpread::new(inner, ExplorationParams::default().check(n).unwrap()).unwrap();
        let mut rng = stream_rng(seed, &[2]);
        for _ in 0..n {
            let a = r.choose(&belief, &mut rng).unwrap();
            let b = s.choose(&belief, &mut rng).unwrap();
            // Spread keeps the lowest index among equal scores, as the robust ranking does.
            prop_assert_eq!(a, b);
            r.observe(a, &belief).unwrap();
            s.observe(b, &belief).unwrap();
        }
    }

    #[test]
    fn the_rule_gives_between_one_and_all_actions(
        hits in prop::collection::vec((0usize..50, 0usize..50), 1..40)
    ) {
        let hits: Vec<(usize, usize)> = hits.into_iter().map(|(h, n)| (h.min(n), n)).collect();
        let k = plausibly_best_count(&hits).unwrap();
        prop_assert!((1..=hits.len()).contains(&k));
        // The action of best (shrunk) accuracy is always counted: adding a copy
        // of the list's best action adds one.
        let best = *hits
            .iter()
            .max_by(|a, b| {
                let p = |&(h, n): &(usize, usize)| (h as f64 + 1.0) / (n as f64 + 2.0);
                p(a).total_cmp(&p(b))
            })
            .unwrap();
        let mut more = hits.clone();
        more.push(best);
        prop_assert_eq!(plausibly_best_count(&more).unwrap(), k + 1);
    }
}

#[test]
fn the_initial_exploration_comes_first_and_bad_input_is_an_error() {
    let belief = Belief::uniform(&space(3));
    let mut p = robust(3, &[1.0, 5.0, 2.0, 0.5], &[3, 0], 2);
    let a = trial(&mut p, &belief, 4, 4);
    assert_eq!(&a[..2], &[3, 0]);
    // Left: actions 1 and 2, both among the 2 best.
    let mut rest = a[2..].to_vec();
    rest.sort_unstable();
    assert_eq!(rest, [1, 2]);
    assert!(matches!(
        p.observe(9, &belief),
        Err(PolicyError::UnknownAction { action: 9, .. })
    ));
    constructor_errors(InfoGainRobust::new, "info_gain_robust");
}

#[test]
fn every_candidate_is_drawn_over_many_trials() {
    // Four equally informative actions and k = 2: the choice is always one of
    // the two lowest-indexed (ties by index) ... unless scores differ; here they
    // are all equal, so exactly actions 0 and 1 are eligible first.
    let belief = Belief::uniform(&space(3));
    let mut p = robust(3, &[3.0, 3.0, 3.0, 3.0], &[], 2);
    let firsts: Vec<usize> = (0..200).map(|s| trial(&mut p, &belief, s, 1)[0]).collect();
    assert!(firsts.iter().all(|&a| a < 2));
    assert!(
        firsts.contains(&0) && firsts.contains(&1),
        "both candidates drawn"
    );
}
