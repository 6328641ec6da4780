//! What the tests of the k-best explorers share (the constructor checks, also
//! used by [`abp_policy::InfoGainRobust`]'s tests), and of the two that weigh the
//! trial's trust in the model ([`InfoGainConfirmed`] and [`InfoGainReliable`], both built on
//! `abp_policy`'s trusted choice): the predictor fixture, one trial, the
//! problem strategy, the property that actions are valid, distinct within a
//! trial and reproducible, and the initial exploration and bad-input checks.

use abp_core::{ClassSpace, Identity, stream_rng};
use abp_filter::Belief;
use abp_policy::{
    ActionPolicy, ContactPredictor, ExplorationParams, InfoGainActionParams, InfoGainActions,
    InfoGainConfirmed, InfoGainParams, InfoGainReliable, InitialExploration, PolicyError,
};
use proptest::prelude::*;

/// An explorer whose choice follows its trust in the model.
pub(crate) trait Trusting: ActionPolicy + Sized {
    fn build(
        inner: InfoGainActions,
        initial: InitialExploration,
        candidates: usize,
    ) -> Result<Self, PolicyError>;
    fn trust(&self) -> f64;
    fn candidates(&self) -> usize;
}

impl Trusting for InfoGainConfirmed {
    fn build(i: InfoGainActions, e: InitialExploration, k: usize) -> Result<Self, PolicyError> {
        Self::new(i, e, k)
    }
    fn trust(&self) -> f64 {
        InfoGainConfirmed::trust(self)
    }
    fn candidates(&self) -> usize {
        InfoGainConfirmed::candidates(self)
    }
}

impl Trusting for InfoGainReliable {
    fn build(i: InfoGainActions, e: InitialExploration, k: usize) -> Result<Self, PolicyError> {
        Self::new(i, e, k)
    }
    fn trust(&self) -> f64 {
        InfoGainReliable::trust(self)
    }
    fn candidates(&self) -> usize {
        InfoGainReliable::candidates(self)
    }
}

pub(crate) fn space(n_id: usize) -> ClassSpace {
    ClassSpace::identity_only(
        Identity::labelled("object", (0..n_id).map(|i| format!("o{i}"))).unwrap(),
    )
    .unwrap()
}

/// `n_actions` actions over `n_id` classes; at action `a` the row of class `c`
/// is `0` at `c` and `-sharp[a]` elsewhere.
pub(crate) fn predictor(n_id: usize, sharp: &[f64]) -> ContactPredictor {
    let mut b = ContactPredictor::builder(sharp.len(), n_id).unwrap();
    for (a, &s) in sharp.iter().enumerate() {
        for c in 0..n_id {
            let row: Vec<f64> = (0..n_id).map(|m| if m == c { 0.0 } else { -s }).collect();
            b.push_log_row(a, c, &row).unwrap();
        }
    }
    b.build().unwrap()
}

/// The explorer over [`predictor`] with exact expectations.
pub(crate) fn explorer<P: Trusting>(n_id: usize, sharp: &[f64], initial: &[usize], k: usize) -> P {
    k_best(P::build, n_id, sharp, initial, k)
}

/// A k-best explorer `build(inner, initial, k)` over [`predictor`] with exact
/// expectations and the initial exploration `initial`.
pub(crate) fn k_best<P>(
    build: impl FnOnce(InfoGainActions, InitialExploration, usize) -> Result<P, PolicyError>,
    n_id: usize,
    sharp: &[f64],
    initial: &[usize],
    k: usize,
) -> P {
    let inner = InfoGainActions::new(
        &space(n_id),
        predictor(n_id, sharp),
        &InfoGainActionParams::new([], InfoGainParams::exact(Default::default())),
    )
    .unwrap();
    let init = ExplorationParams::new(initial.to_vec())
        .check(sharp.len())
        .unwrap();
    build(inner, init, k).unwrap()
}

/// One trial of `n` choices; the belief after contact `t` is `beliefs[t % len]`.
pub(crate) fn trial<P: Trusting>(p: &mut P, beliefs: &[Belief], seed: u64, n: usize) -> Vec<usize> {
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

/// Classes, per-action sharpness, beliefs, candidates and a seed.
pub(crate) type Problem = (usize, Vec<f64>, Vec<Vec<f64>>, usize, u64);

pub(crate) fn problem() -> impl Strategy<Value = Problem> {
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

/// Two trials' worth of choices: every action once per trial, all valid, the
/// trust finite, and the same seed repeating the trial exactly.
pub(crate) fn actions_are_valid_distinct_and_reproducible<P: Trusting>(
    (n_id, sharp, ws, k, seed): Problem,
) -> Result<(), TestCaseError> {
    let n = sharp.len();
    let beliefs: Vec<Belief> = ws
        .iter()
        .map(|w| Belief::from_probs(&space(n_id), w).unwrap())
        .collect();
    let mut p: P = explorer(n_id, &sharp, &[], k);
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
    prop_assert_eq!(
        &trial(&mut p, &beliefs, seed, 2 * n),
        &a,
        "same seed, same trial"
    );
    prop_assert_eq!(p.trust(), trust);
    prop_assert_eq!(p.candidates(), k.min(n));
    Ok(())
}

/// The initial exploration comes first; an unknown action, a belief over other
/// classes, zero candidates and an initial exploration over another number of
/// actions are errors; the policy is called `name`.
pub(crate) fn initial_exploration_first_and_bad_input_errors<P: Trusting>(name: &str) {
    let s = space(3);
    let belief = Belief::uniform(&s);
    let mut p: P = explorer(3, &[1.0, 5.0, 2.0, 0.5], &[3, 0], 2);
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
    constructor_errors(P::build, name);
}

/// The constructor of a k-best explorer (`build(inner, initial, candidates)`):
/// zero candidates and an initial exploration over another number of actions
/// than the predictor's are errors; a valid one is called `name`.
pub(crate) fn constructor_errors<P: ActionPolicy>(
    build: impl Fn(InfoGainActions, InitialExploration, usize) -> Result<P, PolicyError>,
    name: &str,
) {
    let inner = || {
        InfoGainActions::new(
            &space(3),
            predictor(3, &[1.0, 2.0]),
            &InfoGainActionParams::new([], InfoGainParams::default()),
        )
        .unwrap()
    };
    let two = ExplorationParams::default().check(2).unwrap();
    assert!(matches!(
        build(inner(), two.clone(), 0),
        Err(PolicyError::InvalidCount {
            name: "candidates",
            ..
        })
    ));
    let three = ExplorationParams::default().check(3).unwrap();
    assert!(matches!(
        build(inner(), three, 1),
        Err(PolicyError::PredictorShape { .. })
    ));
    assert_eq!(build(inner(), two, 1).unwrap().name(), name);
}
