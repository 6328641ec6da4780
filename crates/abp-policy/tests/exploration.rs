//! Public-API tests of the action policies of the hand task: random exploration
//! and intrinsic motivation (paper 002, Sec. 2.4, [P002 Eqs. 7-9]).

use abp_core::{ClassSpace, Identity, LocationAxis, stream_rng};
use abp_filter::Belief;
use abp_policy::{
    ActionPolicy, ExplorationParams, IntrinsicMotivation, IntrinsicParams, PolicyError,
    RandomExploration, Unvisited,
};

/// The paper 002 task as the experiment sees it: a belief over the 6 objects only.
fn objects() -> ClassSpace {
    ClassSpace::identity_only(
        Identity::labelled(
            "object",
            [
                "black triangle",
                "red cylinder",
                "blue ball",
                "yellow ball",
                "blue box",
                "white box",
            ],
        )
        .unwrap(),
    )
    .unwrap()
}

/// A two-object belief whose largest posterior is `max`.
fn two(max: f64) -> Belief {
    let s = ClassSpace::identity_only(Identity::labelled("object", ["a", "b"]).unwrap()).unwrap();
    Belief::from_probs(&s, &[1.0 - max, max]).unwrap()
}

fn run(policy: &mut dyn ActionPolicy, seed: u64, n: usize) -> Vec<usize> {
    let b = Belief::uniform(&objects());
    let mut rng = stream_rng(seed, &[3]);
    (0..n)
        .map(|_| {
            let a = policy.choose(&b, &mut rng).unwrap();
            policy.observe(a, &b).unwrap();
            a
        })
        .collect()
}

#[test]
fn random_exploration_is_reproducible_and_honours_the_initial_set() {
    let params = ExplorationParams::new([0, 10, 20]);
    let mut p = RandomExploration::new(30, &params).unwrap();
    let a = run(&mut p, 7, 200);
    p.reset();
    let again = run(&mut p, 7, 200);
    assert_eq!(a, again, "same seed, same sequence");
    p.reset();
    let other = run(&mut p, 8, 200);
    assert_ne!(a, other);
    assert_eq!(&a[..3], &[0, 10, 20]);
    assert_eq!(&other[..3], &[0, 10, 20]);
    assert!(a.iter().all(|&x| x < 30));
    // Without reset, the initial exploration is not repeated.
    let later = run(&mut p, 7, 3);
    assert_ne!(later, [0, 10, 20]);
    assert_eq!(p.name(), "random");
    assert_eq!(p.n_actions(), 30);
}

#[test]
fn random_actions_are_uniform() {
    let mut p = RandomExploration::new(30, &ExplorationParams::default()).unwrap();
    let draws = run(&mut p, 11, 30_000);
    let mut counts = [0usize; 30];
    draws.iter().for_each(|&a| counts[a] += 1);
    // Chi-square with 29 degrees of freedom: the 99.9% quantile is about 58.3.
    let chi2: f64 = counts
        .iter()
        .map(|&c| (c as f64 - 1000.0).powi(2) / 1000.0)
        .sum();
    assert!(chi2 < 58.3, "chi2 = {chi2}, counts {counts:?}");
}

#[test]
fn bad_initial_sets_are_rejected_naming_the_problem() {
    let too_long = ExplorationParams::new((0..31).collect::<Vec<_>>());
    assert_eq!(
        RandomExploration::new(30, &too_long).unwrap_err(),
        PolicyError::InitialExplorationTooLong {
            len: 31,
            n_actions: 30
        }
    );
    let e = RandomExploration::new(30, &ExplorationParams::new([5, 30])).unwrap_err();
    assert_eq!(
        e,
        PolicyError::UnknownAction {
            what: "initial exploration",
            action: 30,
            n_actions: 30
        }
    );
    assert!(e.to_string().contains("0..30"), "{e}");
    assert!(matches!(
        IntrinsicMotivation::new(4, &IntrinsicParams::new([0, 1, 2, 3, 0], 0.5)),
        Err(PolicyError::InitialExplorationTooLong { len: 5, .. })
    ));
    assert!(matches!(
        IntrinsicMotivation::new(4, &IntrinsicParams::new([9], 0.5)),
        Err(PolicyError::UnknownAction { action: 9, .. })
    ));
    let mut p = RandomExploration::new(3, &ExplorationParams::default()).unwrap();
    assert!(matches!(
        p.observe(3, &two(0.5)),
        Err(PolicyError::UnknownAction {
            what: "observed action",
            ..
        })
    ));
}

/// [P002 Eqs. 7-9] by hand: threshold 0.9, two objects, initial
/// exploration [0, 1, 2] of 4 actions, posteriors after the contacts 0.6, 0.7, 0.5.
/// E(0) = 0.5 - 0.9 = -0.4, E(1) = -0.3, E(2) = -0.2, E(3) = -0.4, so
/// I(0) = 0.12, I(1) = 0.06, I(2) = 0.08 and action 3 is unvisited.
fn after_initial(unvisited: Unvisited) -> IntrinsicMotivation {
    let params = IntrinsicParams::new([0, 1, 2], 0.9).with_unvisited(unvisited);
    let mut p = IntrinsicMotivation::new(4, &params).unwrap();
    let mut rng = stream_rng(1, &[]);
    for max in [0.6, 0.7, 0.5] {
        let a = p.choose(&two(0.5), &mut rng).unwrap();
        p.observe(a, &two(max)).unwrap();
    }
    p
}

#[test]
fn intrinsic_interest_is_the_product_of_consecutive_errors() {
    let p = after_initial(Unvisited::Novel);
    for (a, want) in [(0, 0.12), (1, 0.06), (2, 0.08)] {
        let got = p.interest(a).unwrap();
        assert!((got - want).abs() < 1e-12, "I({a}) = {got}, want {want}");
    }
    assert_eq!(p.interest(3), None);
    assert!((p.last_error().unwrap() + 0.4).abs() < 1e-12);
}

#[test]
fn intrinsic_chooses_the_highest_interest_with_the_unvisited_rule() {
    let mut rng = stream_rng(2, &[]);
    let b = two(0.5);
    // Novel: the unvisited state comes first.
    assert_eq!(
        after_initial(Unvisited::Novel)
            .choose(&b, &mut rng)
            .unwrap(),
        3
    );
    // Ignored: the highest visited interest, I(0) = 0.12.
    assert_eq!(
        after_initial(Unvisited::Ignored)
            .choose(&b, &mut rng)
            .unwrap(),
        0
    );
    // A fixed value competes with the remembered interests.
    assert_eq!(
        after_initial(Unvisited::Interest(0.1))
            .choose(&b, &mut rng)
            .unwrap(),
        0
    );
    assert_eq!(
        after_initial(Unvisited::Interest(0.2))
            .choose(&b, &mut rng)
            .unwrap(),
        3
    );
}

#[test]
fn a_revisit_overwrites_the_interest_and_reset_forgets() {
    let mut p = after_initial(Unvisited::Ignored);
    let mut rng = stream_rng(3, &[]);
    let a = p.choose(&two(0.5), &mut rng).unwrap();
    assert_eq!(a, 0);
    // Posterior 0.8: E(4) = -0.1, I(0) = E(3) * E(4) = (-0.4)(-0.1) = 0.04 < I(2) = 0.08.
    p.observe(a, &two(0.8)).unwrap();
    assert!((p.interest(0).unwrap() - 0.04).abs() < 1e-12);
    assert_eq!(p.choose(&two(0.8), &mut rng).unwrap(), 2);
    // A contact that crosses the threshold makes the product negative.
    p.observe(2, &two(0.95)).unwrap();
    assert!((p.interest(2).unwrap() - (-0.1 * 0.05)).abs() < 1e-12);
    p.reset();
    assert_eq!((p.interest(0), p.last_error()), (None, None));
    // The initial exploration starts over.
    assert_eq!(p.choose(&two(0.5), &mut rng).unwrap(), 0);
}

#[test]
fn intrinsic_ties_are_broken_at_random_reproducibly() {
    // No initial exploration, everything unvisited: every state ties.
    let params = IntrinsicParams::new([], 0.9);
    let mut p = IntrinsicMotivation::new(30, &params).unwrap();
    let b = Belief::uniform(&objects());
    let firsts: Vec<usize> = (0..400)
        .map(|seed| {
            p.reset();
            p.choose(&b, &mut stream_rng(seed, &[])).unwrap()
        })
        .collect();
    let distinct = {
        let mut d = firsts.clone();
        d.sort_unstable();
        d.dedup();
        d.len()
    };
    assert!(distinct > 25, "{distinct} distinct first actions");
    p.reset();
    let again = p.choose(&b, &mut stream_rng(17, &[])).unwrap();
    assert_eq!(again, firsts[17]);
    // With Novel, the unvisited states are swept before any revisit.
    p.reset();
    let sweep = run(&mut p, 5, 30);
    let mut sorted = sweep.clone();
    sorted.sort_unstable();
    assert_eq!(sorted, (0..30).collect::<Vec<_>>());
}

#[test]
fn prediction_error_uses_the_identity_marginal_of_a_joint_belief() {
    // 2 locations x 2 objects: joint max 0.4 at (0, a), but identity marginal (0.4, 0.6).
    let s = ClassSpace::new(
        vec![LocationAxis::new("theta", "deg", 0.0, 12.0, 2).unwrap()],
        Identity::labelled("object", ["a", "b"]).unwrap(),
    )
    .unwrap();
    let b = Belief::from_probs(&s, &[0.4, 0.3, 0.0, 0.3]).unwrap();
    let mut p = IntrinsicMotivation::new(2, &IntrinsicParams::new([], 0.5)).unwrap();
    p.observe(1, &b).unwrap();
    // E(0) = 1/2 - 0.5 = 0 so I(1) = 0; E(1) = 0.6 - 0.5 = 0.1.
    assert!((p.last_error().unwrap() - 0.1).abs() < 1e-12);
    assert_eq!(p.interest(1), Some(0.0));
    assert_eq!(p.name(), "intrinsic");
}

#[test]
fn action_policies_are_object_safe() {
    let mut policies: Vec<Box<dyn ActionPolicy>> = vec![
        Box::new(RandomExploration::new(30, &ExplorationParams::new([0, 15])).unwrap()),
        Box::new(IntrinsicMotivation::new(30, &IntrinsicParams::new([0, 15], 0.8)).unwrap()),
    ];
    for p in &mut policies {
        let seq = run(p.as_mut(), 4, 5);
        assert_eq!(&seq[..2], &[0, 15]);
        assert!(seq.iter().all(|&a| a < p.n_actions()));
    }
}
