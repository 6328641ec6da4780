//! Public-API tests of the information-gain policies: the informative action
//! wins, expectations are finite and never exceed the current objective for a
//! consistent predictive model (concavity), tapper moves stay in the grid.

use abp_core::{ClassMove, ClassSpace, Identity, LocationAxis, stream_rng};
use abp_filter::Belief;
use abp_policy::{
    ActionPolicy, ContactPredictor, InfoGainActionParams, InfoGainActions, InfoGainMoveParams,
    InfoGainMoves, InfoGainParams, MoveTargets, Objective, Policy, PolicyError,
};
use proptest::prelude::*;

fn ids(n: usize) -> Identity {
    Identity::labelled("object", (0..n).map(|i| format!("o{i}"))).unwrap()
}

fn entropy(p: &[f64]) -> f64 {
    -p.iter()
        .filter(|&&x| x > 0.0)
        .map(|&x| x * x.ln())
        .sum::<f64>()
}

/// Two actions over 3 objects: at `informative` the row of object `c` is
/// `0` at `c` and `-50` elsewhere (a perfect separation); at the other action
/// every row is flat.
fn two_action_predictor(informative: usize) -> ContactPredictor {
    let mut b = ContactPredictor::builder(2, 3).unwrap();
    for a in 0..2 {
        for c in 0..3 {
            for _ in 0..2 {
                let row: Vec<f64> = (0..3)
                    .map(|m| {
                        if a == informative && m != c {
                            -50.0
                        } else {
                            0.0
                        }
                    })
                    .collect();
                b.push_log_row(a, c, &row).unwrap();
            }
        }
    }
    b.build().unwrap()
}

#[test]
fn the_informative_action_is_chosen() {
    let space = ClassSpace::identity_only(ids(3)).unwrap();
    let belief = Belief::from_probs(&space, &[0.5, 0.3, 0.2]).unwrap();
    let mut rng = stream_rng(0, &[]);
    for informative in [0, 1] {
        for objective in [Objective::Entropy, Objective::BayesRisk] {
            let params = InfoGainActionParams::new([], InfoGainParams::exact(objective));
            let mut p =
                InfoGainActions::new(&space, two_action_predictor(informative), &params).unwrap();
            assert_eq!(p.choose(&belief, &mut rng).unwrap(), informative);
            let scores = p.last_scores().to_vec();
            let now = p.current_objective(&belief).unwrap();
            // Perfect separation leaves no uncertainty; a flat row changes nothing.
            assert!(scores[informative].abs() < 1e-12, "{scores:?}");
            assert!((scores[1 - informative] - now).abs() < 1e-12, "{scores:?}");
            assert!(scores.iter().all(|s| s.is_finite()));
        }
    }
    let params = InfoGainActionParams::default();
    let mut p = InfoGainActions::new(&space, two_action_predictor(1), &params).unwrap();
    let h = entropy(&[0.5, 0.3, 0.2]);
    assert!((p.current_objective(&belief).unwrap() - h).abs() < 1e-15);
    assert!((p.expected_objective(&belief, 0).unwrap() - h).abs() < 1e-12);
    assert_eq!(p.name(), "info_gain");
    assert_eq!(p.n_actions(), 2);
}

#[test]
fn the_initial_exploration_comes_first_then_the_best_action() {
    let space = ClassSpace::identity_only(ids(3)).unwrap();
    let belief = Belief::uniform(&space);
    let params = InfoGainActionParams::new([0], InfoGainParams::default());
    let mut p = InfoGainActions::new(&space, two_action_predictor(1), &params).unwrap();
    let mut rng = stream_rng(0, &[]);
    assert_eq!(p.choose(&belief, &mut rng).unwrap(), 0);
    assert_eq!(p.choose(&belief, &mut rng).unwrap(), 1);
    p.reset();
    assert_eq!(p.choose(&belief, &mut rng).unwrap(), 0);
    let boxed: Box<dyn ActionPolicy> = Box::new(p);
    assert_eq!(boxed.n_actions(), 2);
}

#[test]
fn shape_errors_are_reported() {
    let space = ClassSpace::identity_only(ids(3)).unwrap();
    let params = InfoGainActionParams::default();
    let other = ClassSpace::identity_only(ids(4)).unwrap();
    assert!(matches!(
        InfoGainActions::new(&other, two_action_predictor(0), &params),
        Err(PolicyError::PredictorShape {
            expected: 4,
            found: 3,
            ..
        })
    ));
    let mut p = InfoGainActions::new(&space, two_action_predictor(0), &params).unwrap();
    assert!(matches!(
        p.choose(&Belief::uniform(&other), &mut stream_rng(0, &[])),
        Err(PolicyError::PredictorShape {
            what: "belief classes",
            ..
        })
    ));
    assert!(matches!(
        p.expected_objective(&Belief::uniform(&space), 2),
        Err(PolicyError::UnknownAction { action: 2, .. })
    ));
    assert!(matches!(
        InfoGainActions::new(
            &space,
            two_action_predictor(0),
            &InfoGainActionParams::new([2], InfoGainParams::default())
        ),
        Err(PolicyError::UnknownAction { action: 2, .. })
    ));
    // The move policy needs a one-action predictor over the joint classes.
    let line = ClassSpace::new(
        vec![LocationAxis::new("x", "mm", 0.0, 1.0, 3).unwrap()],
        ids(1),
    )
    .unwrap();
    assert!(matches!(
        InfoGainMoves::new(
            &line,
            two_action_predictor(0),
            &InfoGainMoveParams::default()
        ),
        Err(PolicyError::PredictorShape {
            expected: 1,
            found: 2,
            ..
        })
    ));
}

/// A consistent discrete model: observation symbols `z`, and for each
/// (action, class) `counts[z] >= 1` copies of the row of `z`, where
/// `L(z | class) = counts_class(z) / K_class`. The rows are then an exact
/// representation of the predictive distribution, so expected posterior
/// objectives can never exceed the current one (concavity).
fn consistent_predictor(
    n_actions: usize,
    n_classes: usize,
    counts: &[Vec<u8>],
) -> ContactPredictor {
    let z_n = counts[0].len();
    let lik = |a: usize, c: usize, z: usize| {
        let row = &counts[a * n_classes + c];
        f64::from(row[z]) / row.iter().map(|&k| f64::from(k)).sum::<f64>()
    };
    let mut b = ContactPredictor::builder(n_actions, n_classes).unwrap();
    for a in 0..n_actions {
        for c in 0..n_classes {
            for z in 0..z_n {
                let row: Vec<f64> = (0..n_classes).map(|m| lik(a, m, z).ln()).collect();
                for _ in 0..counts[a * n_classes + c][z] {
                    b.push_log_row(a, c, &row).unwrap();
                }
            }
        }
    }
    b.build().unwrap()
}

/// A small joint space (0-2 location axes of 1-3 classes, 1-3 identities), a
/// random belief over it, 1-3 actions, 2-3 symbols with counts 1-3.
fn problem() -> impl Strategy<Value = (ClassSpace, Vec<f64>, usize, Vec<Vec<u8>>)> {
    (
        prop::collection::vec(1usize..=3, 0..=2),
        1usize..=3,
        1usize..=3,
        2usize..=3,
    )
        .prop_flat_map(|(axes, n_id, n_actions, z_n)| {
            let s = ClassSpace::new(
                axes.iter()
                    .enumerate()
                    .map(|(a, &c)| LocationAxis::new(format!("a{a}"), "mm", 0.0, 1.0, c).unwrap())
                    .collect(),
                ids(n_id),
            )
            .unwrap();
            let n = s.len();
            (
                Just(s),
                prop::collection::vec(0.0f64..1.0, n),
                Just(n_actions),
                prop::collection::vec(prop::collection::vec(1u8..=3, z_n), n_actions * n),
            )
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    #[test]
    fn expected_objective_never_exceeds_the_current_one((s, w, n_actions, counts) in problem()) {
        prop_assume!(w.iter().any(|&x| x > 1e-3));
        let belief = Belief::from_probs(&s, &w).unwrap();
        let predictor = consistent_predictor(n_actions, s.len(), &counts);
        for objective in [Objective::Entropy, Objective::BayesRisk] {
            let params = InfoGainActionParams::new([], InfoGainParams::exact(objective));
            let mut p = InfoGainActions::new(&s, predictor.clone(), &params).unwrap();
            let now = p.current_objective(&belief).unwrap();
            prop_assert!(now.is_finite() && now >= 0.0);
            let chosen = p.choose(&belief, &mut stream_rng(0, &[])).unwrap();
            prop_assert!(chosen < n_actions);
            for a in 0..n_actions {
                let e = p.expected_objective(&belief, a).unwrap();
                prop_assert!(e.is_finite() && e >= -1e-12, "{objective:?} E = {e}");
                prop_assert!(e <= now + 1e-9, "{objective:?} action {a}: {e} > {now}");
                prop_assert!(p.last_scores()[chosen] <= e + 1e-15);
            }
        }
    }

    #[test]
    fn after_a_move_the_expectation_never_exceeds_the_shifted_objective(
        (s, w, _n, counts) in problem(), d0 in -3i64..=3, d1 in -3i64..=3,
    ) {
        prop_assume!(w.iter().any(|&x| x > 1e-3));
        let belief = Belief::from_probs(&s, &w).unwrap();
        let n_axes = s.location().n_axes();
        let mv = ClassMove::new(&[d0, d1][..n_axes]).unwrap();
        let predictor = consistent_predictor(1, s.len(), &counts[..s.len()]);
        for objective in [Objective::Entropy, Objective::BayesRisk] {
            let params = InfoGainMoveParams {
                info: InfoGainParams::exact(objective),
                ..InfoGainMoveParams::default()
            };
            let mut p = InfoGainMoves::new(&s, predictor.clone(), &params).unwrap();
            let now = p.current_objective_after(&belief, &mv).unwrap();
            let e = p.expected_objective_after(&belief, &mv).unwrap();
            prop_assert!(e.is_finite());
            prop_assert!(e <= now + 1e-9, "{objective:?}: {e} > {now}");
        }
    }
}

/// The tapper task: 20 x 10 locations (1 mm x 0.4 mm) x 5 rods.
fn tapper() -> ClassSpace {
    ClassSpace::new(
        vec![
            LocationAxis::new("x", "mm", 0.0, 1.0, 20).unwrap(),
            LocationAxis::new("y", "mm", 0.0, 0.4, 10).unwrap(),
        ],
        Identity::labelled("rod", ["4", "6", "8", "10", "12"]).unwrap(),
    )
    .unwrap()
}

/// `log P(z | n)` of a contact from class `c` (row `r` of `k`): Gaussian in
/// location and identity distance; identities separate well only near y = 7.
fn tapper_row(c: usize, r: usize) -> Vec<f64> {
    let (ny, n_id, n) = (10, 5, 1000);
    let (lc, ic) = (c / n_id, c % n_id);
    let (xc, yc) = ((lc / ny) as f64, (lc % ny) as f64);
    let sep = 0.05 + 4.0 * (-(yc - 7.0).powi(2) / 2.0).exp();
    (0..n)
        .map(|m| {
            let (lm, im) = (m / n_id, m % n_id);
            let (xm, ym) = ((lm / ny) as f64, (lm % ny) as f64);
            let d2 = (xm - xc).powi(2) / 2.0 + (ym - yc).powi(2);
            -0.5 * d2 - sep * (im as f64 - ic as f64).abs() - 0.1 * ((m * 7 + r * 3) % 5) as f64
        })
        .collect()
}

fn tapper_predictor() -> ContactPredictor {
    let mut rows = Vec::with_capacity(1000 * 2 * 1000);
    for c in 0..1000 {
        for r in 0..2 {
            rows.extend(tapper_row(c, r));
        }
    }
    ContactPredictor::from_log_rows(1, 1000, 2, &rows).unwrap()
}

#[test]
fn tapper_moves_keep_the_map_in_the_grid_and_seek_the_informative_row() {
    let s = tapper();
    let grid = s.location();
    let predictor = tapper_predictor();
    let mut rng = stream_rng(9, &[]);
    for params in [
        InfoGainMoveParams::default(),
        InfoGainMoveParams::new(MoveTargets::Stride(vec![3, 2])),
        InfoGainMoveParams {
            stay: false,
            ..InfoGainMoveParams::new(MoveTargets::Points(vec![vec![0.5, 0.1], vec![19.5, 3.9]]))
        },
    ] {
        let mut p = InfoGainMoves::new(&s, predictor.clone(), &params).unwrap();
        for (truth, taps) in [
            ((3, 1, 2), 2),
            ((17, 8, 0), 3),
            ((10, 7, 4), 1),
            ((0, 0, 1), 4),
        ] {
            let c = s.joint(grid.flat(&[truth.0, truth.1]).unwrap(), truth.2).0;
            let mut b = Belief::uniform(&s);
            for r in 0..taps {
                b.update_log(&tapper_row(c, r % 2)).unwrap();
            }
            let map = grid.coords(b.map_location());
            let mv = p.decide(&b, &mut rng).unwrap();
            for (a, axis) in grid.axes().iter().enumerate() {
                let t = map[a] as i64 + mv.deltas()[a];
                assert!((0..axis.classes as i64).contains(&t), "axis {a}: {t}");
            }
            assert!(p.last_scores().iter().all(|(_, e)| e.is_finite()));
            let best = p
                .last_scores()
                .iter()
                .map(|(_, e)| *e)
                .fold(f64::INFINITY, f64::min);
            let chosen = p.last_scores().iter().find(|(m, _)| *m == mv).unwrap().1;
            assert_eq!(chosen, best);
        }
    }
    // From a belief peaked at y = 1, with every target allowed, the best move
    // goes to where identities separate (y near 7).
    let mut p = InfoGainMoves::new(&s, predictor, &InfoGainMoveParams::default()).unwrap();
    let c = s.joint(grid.flat(&[5, 1]).unwrap(), 2).0;
    let mut b = Belief::uniform(&s);
    b.update_log(&tapper_row(c, 0)).unwrap();
    b.update_log(&tapper_row(c, 1)).unwrap();
    let map = grid.coords(b.map_location());
    let mv = p.decide(&b, &mut rng).unwrap();
    let to_y = map[1] as i64 + mv.deltas()[1];
    assert!((6..=8).contains(&to_y), "moved to y = {to_y} from {map:?}");
    assert_eq!(p.last_scores().len(), 200, "stay + 199 other targets");
    let stay = p.last_scores()[0];
    assert!(stay.0.is_zero());
    assert!(p.expected_objective_after(&b, &mv).unwrap() < stay.1);
}

#[test]
fn uninformative_rows_stay_and_the_gate_can_block_moves() {
    let s = ClassSpace::new(
        vec![LocationAxis::new("x", "mm", 0.0, 1.0, 6).unwrap()],
        ids(2),
    )
    .unwrap();
    let flat = ContactPredictor::from_log_rows(1, 12, 1, &[0.0; 144]).unwrap();
    let b = Belief::from_probs(
        &s,
        &[1.0, 2.0, 8.0, 2.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0],
    )
    .unwrap();
    let mut rng = stream_rng(0, &[]);
    let mut p = InfoGainMoves::new(&s, flat.clone(), &InfoGainMoveParams::default()).unwrap();
    // Flat rows: a contact changes nothing, so every score is the objective of
    // the shifted belief alone ([P000 Eq. 10] drops and fills mass, which can
    // change the identity marginal), and the decision is its argmin.
    let mv = p.decide(&b, &mut rng).unwrap();
    let scores = p.last_scores().to_vec();
    assert_eq!(scores.len(), 6);
    assert!(scores[0].0.is_zero());
    let h = entropy(&b.identity_marginal());
    assert!((scores[0].1 - h).abs() < 1e-12);
    for (m, e) in &scores {
        let now = p.current_objective_after(&b, m).unwrap();
        assert!((e - now).abs() < 1e-12, "{m:?}: {e} vs {now}");
    }
    let best = scores
        .iter()
        .fold((ClassMove::zero(1), f64::INFINITY), |acc, &(m, e)| {
            if e < acc.1 { (m, e) } else { acc }
        });
    assert_eq!(mv, best.0);
    // All-flat belief and rows: every candidate ties and the zero move wins.
    assert!(p.decide(&Belief::uniform(&s), &mut rng).unwrap().is_zero());
    assert_eq!(p.name(), "info_gain");
    let gated = InfoGainMoveParams {
        theta_loc: 1.0,
        ..InfoGainMoveParams::default()
    };
    let mut p = InfoGainMoves::new(&s, flat.clone(), &gated).unwrap();
    assert!(p.decide(&b, &mut rng).unwrap().is_zero());
    assert!(p.last_scores().is_empty());
    // Only location 4 separates the identities: from a MAP at location 1 move +3.
    let mut rows = vec![0.0; 12 * 12];
    for c in [8, 9] {
        for m in 0..12 {
            rows[c * 12 + m] = if m % 2 == c % 2 { 0.0 } else { -30.0 };
        }
    }
    let located = ContactPredictor::from_log_rows(1, 12, 1, &rows).unwrap();
    let mut w = vec![0.01; 12];
    w[2] = 0.5;
    w[3] = 0.4;
    let b = Belief::from_probs(&s, &w).unwrap();
    let mut p = InfoGainMoves::new(&s, located, &InfoGainMoveParams::default()).unwrap();
    assert_eq!(p.decide(&b, &mut rng).unwrap().deltas(), &[3]);
}

#[test]
fn move_params_are_checked_against_the_grid() {
    let s = tapper();
    let grid = s.location();
    let v = InfoGainMoveParams::new(MoveTargets::Stride(vec![2, 5]))
        .check(grid)
        .unwrap();
    assert_eq!(v.targets().len(), 10 * 2);
    assert_eq!(
        InfoGainMoveParams::default()
            .check(grid)
            .unwrap()
            .targets()
            .len(),
        200
    );
    let pts = MoveTargets::Points(vec![vec![10.0, 1.0], vec![10.5, 1.1], vec![0.0, 0.0]]);
    let v = InfoGainMoveParams::new(pts).check(grid).unwrap();
    assert_eq!(v.targets(), &[grid.flat(&[10, 2]).unwrap(), 0]);
    assert!(matches!(
        InfoGainMoveParams::new(MoveTargets::Stride(vec![1, 0])).check(grid),
        Err(PolicyError::InvalidStride { axis }) if axis == "y"
    ));
    assert!(matches!(
        InfoGainMoveParams::new(MoveTargets::Stride(vec![1])).check(grid),
        Err(PolicyError::AxisCount { what: "stride", .. })
    ));
    assert!(matches!(
        InfoGainMoveParams::new(MoveTargets::Points(vec![vec![10.0, 4.0]])).check(grid),
        Err(PolicyError::TargetOutsideGrid { axis, .. }) if axis == "y"
    ));
    let none = InfoGainMoveParams {
        stay: false,
        ..InfoGainMoveParams::new(MoveTargets::Points(vec![]))
    };
    assert_eq!(none.check(grid), Err(PolicyError::NoCandidates));
    let p: InfoGainMoveParams = ron::from_str(
        "(targets: Stride([2, 2]), theta_loc: 0.5, info: (objective: BayesRisk, max_hypotheses: 8))",
    )
    .unwrap();
    assert_eq!(p.targets, MoveTargets::Stride(vec![2, 2]));
    assert!(p.stay);
    assert_eq!(p.info.max_hypotheses, 8);
    assert_eq!(p.info.mass_fraction, 0.99);
    assert!(ron::from_str::<InfoGainMoveParams>("(target: All)").is_err());
    let a: InfoGainActionParams = ron::from_str("(initial: [0, 10, 20])").unwrap();
    assert_eq!(
        a,
        InfoGainActionParams::new([0, 10, 20], InfoGainParams::default())
    );
}
