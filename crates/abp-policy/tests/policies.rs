//! Public-API tests of the policies: closed-form moves, thresholds, noise statistics.

use abp_core::{ClassMove, ClassSpace, Identity, LocationAxis, stream_rng};
use abp_filter::Belief;
use abp_policy::{
    FixationNoiseParams, FixationParams, FixationPoint, FixationWithNoise, Passive, Policy,
    PolicyError,
};
use proptest::prelude::*;

/// The paper 000 task: 20 x 10 locations (1 mm x 0.4 mm) x 5 rods.
fn paper_space() -> ClassSpace {
    ClassSpace::new(
        vec![
            LocationAxis::new("x", "mm", 0.0, 1.0, 20).unwrap(),
            LocationAxis::new("y", "mm", 0.0, 0.4, 10).unwrap(),
        ],
        Identity::labelled("rod", ["4", "6", "8", "10", "12"]).unwrap(),
    )
    .unwrap()
}

/// A belief with `peak` of the mass at location coords `at` (identity 1), the rest uniform.
fn peaked(space: &ClassSpace, at: &[usize], peak: f64) -> Belief {
    let n = space.len();
    let mut w = vec![(1.0 - peak) / (n - 1) as f64; n];
    let l = space.location().flat(at).unwrap();
    w[space.joint(l, 1).0] = peak;
    Belief::from_probs(space, &w).unwrap()
}

#[test]
fn passive_never_moves() {
    let s = paper_space();
    let mut p = Passive;
    let mut rng = stream_rng(1, &[]);
    for at in [[0, 0], [19, 9], [5, 3]] {
        let mv = p.decide(&peaked(&s, &at, 0.99), &mut rng).unwrap();
        assert_eq!(mv, ClassMove::zero(2));
    }
    assert_eq!(p.name(), "passive");
}

#[test]
fn fixation_moves_from_the_map_location_to_the_fixation_class() {
    let s = paper_space();
    // Paper 000 Sec. V-B: x_fix = (10 mm, 1.0 mm) = classes (10, 2).
    let mut p = FixationPoint::new(s.location(), &FixationParams::new([10.0, 1.0], 0.0)).unwrap();
    let mut rng = stream_rng(1, &[]);
    let mv = p.decide(&peaked(&s, &[3, 7], 0.2), &mut rng).unwrap();
    assert_eq!(mv.deltas(), &[7, -5]);
    let mv = p.decide(&peaked(&s, &[15, 0], 0.2), &mut rng).unwrap();
    assert_eq!(mv.deltas(), &[-5, 2]);
    let mv = p.decide(&peaked(&s, &[10, 2], 0.2), &mut rng).unwrap();
    assert!(mv.is_zero());
    // Executing the move and shifting the belief puts the MAP on the fixation point.
    let mut b = peaked(&s, &[3, 7], 0.2);
    b.shift(&p.decide(&b, &mut rng).unwrap()).unwrap();
    assert_eq!(s.location().coords(b.map_location()), vec![10, 2]);
}

#[test]
fn location_threshold_gates_the_move() {
    let s = paper_space();
    let mut rng = stream_rng(2, &[]);
    let policy =
        |theta| FixationPoint::new(s.location(), &FixationParams::new([10.0, 1.0], theta)).unwrap();
    // theta_loc = 1: passive, even for a belief certain to the last bit.
    let certain = peaked(&s, &[3, 7], 1.0);
    assert!(policy(1.0).decide(&certain, &mut rng).unwrap().is_zero());
    // theta_loc = 0: always moves, even from the uniform prior (MAP = class 0).
    let mv = policy(0.0).decide(&Belief::uniform(&s), &mut rng).unwrap();
    assert_eq!(mv.deltas(), &[10, 2]);
    // Weakly active: fires iff the max location marginal exceeds theta_loc.
    let b = peaked(&s, &[3, 7], 0.5);
    let max = b.location_marginal().into_iter().fold(0.0, f64::max);
    assert!(max > 0.5 && max < 0.51);
    assert!(policy(max - 1e-9).decide(&b, &mut rng).unwrap().deltas() == [7, -5]);
    assert!(policy(max).decide(&b, &mut rng).unwrap().is_zero());
    assert!(policy(0.9).decide(&b, &mut rng).unwrap().is_zero());
}

#[test]
fn a_belief_of_another_grid_is_an_error() {
    let s = paper_space();
    let other = ClassSpace::new(
        vec![LocationAxis::new("x", "mm", 0.0, 1.0, 200).unwrap()],
        Identity::labelled("rod", ["a"]).unwrap(),
    )
    .unwrap();
    let mut p = FixationPoint::new(s.location(), &FixationParams::new([10.0, 1.0], 0.0)).unwrap();
    let err = p
        .decide(&Belief::uniform(&other), &mut stream_rng(0, &[]))
        .unwrap_err();
    assert_eq!(
        err,
        PolicyError::BeliefMismatch {
            expected: vec![20, 10],
            found: vec![200]
        }
    );
}

fn noisy(s: &ClassSpace, target: [f64; 2], sigma: [f64; 2]) -> FixationWithNoise {
    FixationWithNoise::new(s.location(), &FixationNoiseParams::new(target, 0.0, sigma)).unwrap()
}

#[test]
fn noise_is_reproducible_and_sigma_zero_is_noise_free() {
    let s = paper_space();
    let b = peaked(&s, &[4, 6], 0.3);
    let moves = |seed| {
        let mut p = noisy(&s, [10.0, 1.0], [2.0, 1.0]);
        let mut rng = stream_rng(seed, &[7]);
        (0..50)
            .map(|_| p.decide(&b, &mut rng).unwrap())
            .collect::<Vec<_>>()
    };
    assert_eq!(moves(11), moves(11));
    assert_ne!(moves(11), moves(12));
    let mut quiet = noisy(&s, [10.0, 1.0], [0.0, 0.0]);
    let mut exact =
        FixationPoint::new(s.location(), &FixationParams::new([10.0, 1.0], 0.0)).unwrap();
    let mut rng = stream_rng(3, &[]);
    for at in [[0, 0], [19, 9], [4, 6]] {
        let b = peaked(&s, &at, 0.3);
        assert_eq!(
            quiet.decide(&b, &mut rng).unwrap(),
            exact.decide(&b, &mut rng).unwrap()
        );
    }
    assert_eq!(quiet.name(), "fixation_noise");
}

#[test]
fn noisy_targets_spread_with_sigma() {
    // A wide 1-D grid so clamping never happens: targets ~ round(50 + N(0, 3)).
    let s = ClassSpace::new(
        vec![LocationAxis::new("x", "mm", 0.0, 1.0, 101).unwrap()],
        Identity::labelled("rod", ["a", "b"]).unwrap(),
    )
    .unwrap();
    let mut w = vec![1.0; s.len()];
    w[s.joint(20, 0).0] = 50.0;
    let b = Belief::from_probs(&s, &w).unwrap();
    let mut p = FixationWithNoise::new(s.location(), &FixationNoiseParams::new([50.0], 0.0, [3.0]))
        .unwrap();
    let mut rng = stream_rng(42, &[]);
    let targets: Vec<f64> = (0..4000)
        .map(|_| (20 + p.decide(&b, &mut rng).unwrap().deltas()[0]) as f64)
        .collect();
    let mean = targets.iter().sum::<f64>() / targets.len() as f64;
    let var = targets.iter().map(|t| (t - mean).powi(2)).sum::<f64>() / (targets.len() - 1) as f64;
    // Rounding adds 1/12 to the variance.
    let want = (9.0f64 + 1.0 / 12.0).sqrt();
    assert!((mean - 50.0).abs() < 0.3, "mean {mean}");
    assert!(
        (var.sqrt() - want).abs() < 0.15 * want,
        "sd {} vs {want}",
        var.sqrt()
    );
    assert!(targets.iter().all(|t| t.fract() == 0.0));
}

#[test]
fn noisy_targets_are_clamped_into_the_grid() {
    let s = paper_space();
    // Fixation at the corner (0, 0) with large noise: about half the draws leave the grid.
    let mut p = noisy(&s, [0.0, 0.0], [4.0, 4.0]);
    let b = peaked(&s, &[12, 5], 0.4);
    let mut rng = stream_rng(5, &[]);
    let mut at_edge = 0;
    for _ in 0..500 {
        let mv = p.decide(&b, &mut rng).unwrap();
        let (tx, ty) = (12 + mv.deltas()[0], 5 + mv.deltas()[1]);
        assert!(
            (0..20).contains(&tx) && (0..10).contains(&ty),
            "({tx}, {ty})"
        );
        at_edge += usize::from(tx == 0);
    }
    assert!(at_edge > 200, "{at_edge} of 500 clamped to x = 0");
}

#[test]
fn policies_are_object_safe() {
    let s = paper_space();
    let mut policies: Vec<Box<dyn Policy>> = vec![
        Box::new(Passive),
        Box::new(FixationPoint::new(s.location(), &FixationParams::new([10.0, 1.0], 0.0)).unwrap()),
        Box::new(noisy(&s, [10.0, 1.0], [1.0, 1.0])),
    ];
    let b = peaked(&s, &[2, 2], 0.3);
    let mut rng = stream_rng(9, &[]);
    let names: Vec<&str> = policies.iter().map(|p| p.name()).collect();
    assert_eq!(names, ["passive", "fixation", "fixation_noise"]);
    for p in &mut policies {
        p.reset();
        let mv = p.decide(&b, &mut rng).unwrap();
        assert_eq!(mv.n_axes(), 2);
    }
}

/// A grid of 1-3 axes, a random belief over it, a fixation point inside it (physical
/// units), sigmas and a threshold.
fn case() -> impl Strategy<Value = (ClassSpace, Vec<f64>, Vec<f64>, Vec<f64>, f64)> {
    (
        prop::collection::vec((1usize..=8, 0.1f64..2.0), 1..=3),
        1usize..=3,
    )
        .prop_flat_map(|(axes, n_id)| {
            let k = axes.len();
            let target: Vec<BoxedStrategy<f64>> = axes
                .iter()
                .map(|&(c, step)| (0.0..c as f64 * step * 0.999).boxed())
                .collect();
            let s = ClassSpace::new(
                axes.iter()
                    .enumerate()
                    .map(|(a, &(c, step))| {
                        LocationAxis::new(format!("a{a}"), "mm", -1.0, step, c).unwrap()
                    })
                    .collect(),
                Identity::labelled("id", (0..n_id).map(|i| format!("w{i}"))).unwrap(),
            )
            .unwrap();
            let n = s.len();
            (
                Just(s),
                prop::collection::vec(0.0f64..1.0, n),
                target,
                prop::collection::vec(0.0f64..6.0, k),
                0.0f64..=1.0,
            )
        })
}

proptest! {
    #[test]
    fn map_plus_move_stays_in_the_grid((s, w, target, sigma, theta) in case(), seed in any::<u64>()) {
        prop_assume!(w.iter().any(|&x| x > 0.0));
        let b = Belief::from_probs(&s, &w).unwrap();
        // `case` draws targets relative to origin 0; the axes start at -1.
        let target: Vec<f64> = target.iter().map(|t| t - 1.0).collect();
        let grid = s.location();
        let map = grid.coords(b.map_location());
        let mut rng = stream_rng(seed, &[]);
        let mut exact = FixationPoint::new(grid, &FixationParams::new(target.clone(), theta)).unwrap();
        let mut noise = FixationWithNoise::new(grid, &FixationNoiseParams::new(target.clone(), theta, sigma)).unwrap();
        let fix = grid.coords(grid.class_of(&target).unwrap());
        let fired = b.location_marginal().into_iter().fold(0.0, f64::max) > theta && theta < 1.0;
        let mv = exact.decide(&b, &mut rng).unwrap();
        for a in 0..grid.n_axes() {
            let t = map[a] as i64 + mv.deltas()[a];
            prop_assert_eq!(t, if fired { fix[a] as i64 } else { map[a] as i64 });
        }
        for _ in 0..5 {
            let mv = noise.decide(&b, &mut rng).unwrap();
            prop_assert!(fired || mv.is_zero());
            for (a, axis) in grid.axes().iter().enumerate() {
                let t = map[a] as i64 + mv.deltas()[a];
                prop_assert!((0..axis.classes as i64).contains(&t), "axis {a}: {t}");
            }
        }
    }
}
