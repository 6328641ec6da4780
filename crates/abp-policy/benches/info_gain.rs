//! Criterion benches of the information-gain decisions at the task sizes:
//! the hand (30 orientations x 6 objects, identity-only belief, K = 5 rows) and
//! the tapper (20 x 10 locations x 5 rods = 1,000 joint classes, K = 2 rows).

use std::hint::black_box;

use abp_core::{ClassSpace, Identity, LocationAxis, stream_rng};
use abp_filter::Belief;
use abp_policy::{
    ActionPolicy, ContactPredictor, InfoGainActionParams, InfoGainActions, InfoGainMoveParams,
    InfoGainMoves, InfoGainParams, MoveTargets, Policy,
};
use criterion::{Criterion, criterion_group, criterion_main};

/// A deterministic pseudo-random value in `[0, 1)`.
fn hash01(k: usize) -> f64 {
    let x = (k as u64 + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    ((x ^ (x >> 29)).wrapping_mul(0xBF58_476D_1CE4_E5B9) >> 11) as f64 / (1u64 << 53) as f64
}

fn hand() -> (ClassSpace, ContactPredictor, Belief) {
    let objects = [
        "triangle",
        "cylinder",
        "blue ball",
        "yellow ball",
        "blue box",
        "white box",
    ];
    let space = ClassSpace::identity_only(Identity::labelled("object", objects).unwrap()).unwrap();
    let (n_act, n, k) = (30, 6, 5);
    // Orientation-dependent separability: row of object c at orientation a peaks at c,
    // with a spread that varies with a.
    let mut rows = Vec::with_capacity(n_act * n * k * n);
    for a in 0..n_act {
        let sharp = 0.5 + 3.0 * hash01(a);
        for c in 0..n {
            for r in 0..k {
                for m in 0..n {
                    let d = if m == c { 0.0 } else { 1.0 };
                    rows.push(-sharp * d - 0.8 * hash01((((a * n + c) * k + r) * n) + m));
                }
            }
        }
    }
    let predictor = ContactPredictor::from_log_rows(n_act, n, k, &rows).unwrap();
    let mut belief = Belief::uniform(&space);
    belief
        .update_log(&[-1.0, -0.5, -2.0, -1.5, -0.7, -3.0])
        .unwrap();
    (space, predictor, belief)
}

fn tapper() -> (ClassSpace, ContactPredictor, Belief) {
    let space = ClassSpace::new(
        vec![
            LocationAxis::new("x", "mm", 0.0, 1.0, 20).unwrap(),
            LocationAxis::new("y", "mm", 0.0, 0.4, 10).unwrap(),
        ],
        Identity::labelled("rod", ["4", "6", "8", "10", "12"]).unwrap(),
    )
    .unwrap();
    let (nx, ny, n_id, k) = (20usize, 10usize, 5usize, 2usize);
    let n = space.len();
    // log P(z | n) of a contact from class c: Gaussian in location and identity
    // distance, identity more separable near the middle of the y axis.
    let log_row = |c: usize, r: usize, out: &mut Vec<f64>| {
        let (lc, ic) = (c / n_id, c % n_id);
        let (xc, yc) = ((lc / ny) as f64, (lc % ny) as f64);
        let sep = 0.3 + 2.0 * (-(yc - 4.5).powi(2) / 8.0).exp();
        for m in 0..n {
            let (lm, im) = (m / n_id, m % n_id);
            let (xm, ym) = ((lm / ny) as f64, (lm % ny) as f64);
            let d2 = (xm - xc).powi(2) / 4.0 + (ym - yc).powi(2);
            let di = (im as f64 - ic as f64).abs();
            out.push(-0.5 * d2 - sep * di - 0.5 * hash01((c * k + r) * n + m));
        }
    };
    let _ = nx;
    let mut rows = Vec::with_capacity(n * k * n);
    for c in 0..n {
        for r in 0..k {
            log_row(c, r, &mut rows);
        }
    }
    let predictor = ContactPredictor::from_log_rows(1, n, k, &rows).unwrap();
    // A mid-trial belief: three contacts of class (x 7, y 3, rod 2).
    let mut belief = Belief::uniform(&space);
    let truth = (7 * ny + 3) * n_id + 2;
    for r in 0..3 {
        let mut row = Vec::with_capacity(n);
        log_row(truth, r % k, &mut row);
        belief.update_log(&row).unwrap();
    }
    (space, predictor, belief)
}

/// The palpation size of issue 12: 64 actions x 3 classes, K = 5 held-out rows
/// (two-fold cross-validation of 10 training contacts per class).
fn palpation() -> (ClassSpace, ContactPredictor, Belief) {
    let space =
        ClassSpace::identity_only(Identity::labelled("nodule", ["10mil", "5mil", "na"]).unwrap())
            .unwrap();
    let (n_act, n, k) = (64, 3, 5);
    let mut rows = Vec::with_capacity(n_act * n * k * n);
    for a in 0..n_act {
        let sharp = 0.2 + 4.0 * hash01(1000 + a);
        for c in 0..n {
            for r in 0..k {
                for m in 0..n {
                    let d = if m == c { 0.0 } else { 1.0 };
                    rows.push(-sharp * d - 0.8 * hash01((((a * n + c) * k + r) * n) + m));
                }
            }
        }
    }
    let predictor = ContactPredictor::from_log_rows(n_act, n, k, &rows).unwrap();
    let mut belief = Belief::uniform(&space);
    belief.update_log(&[-1.0, -0.4, -2.0]).unwrap();
    (space, predictor, belief)
}

fn benches(c: &mut Criterion) {
    let mut rng = stream_rng(0, &[]);

    let (space, predictor, belief) = palpation();
    let mut greedy =
        InfoGainActions::new(&space, predictor.clone(), &InfoGainActionParams::default()).unwrap();
    let initial = abp_policy::ExplorationParams::new([]).check(64).unwrap();
    let mut spread = abp_policy::InfoGainSpread::new(
        InfoGainActions::new(&space, predictor.clone(), &InfoGainActionParams::default()).unwrap(),
        initial.clone(),
    )
    .unwrap();
    // k = 26: what the training-split rule gives on palpation-phantom-2.
    let mut robust = abp_policy::InfoGainRobust::new(
        InfoGainActions::new(&space, predictor.clone(), &InfoGainActionParams::default()).unwrap(),
        initial.clone(),
        26,
    )
    .unwrap();
    // The confirmed explorer after contacts that confirm the model (trust ~1 - 2e-4),
    // so nearly every timed choice ranks the 63 untaken actions: its costly branch.
    let mut confirmed = abp_policy::InfoGainConfirmed::new(
        InfoGainActions::new(&space, predictor.clone(), &InfoGainActionParams::default()).unwrap(),
        initial.clone(),
        1,
    )
    .unwrap();
    // The reliable explorer after the same contacts (trust ~0.85): most timed
    // choices rank the untaken actions, the others draw without scoring.
    let mut reliable = abp_policy::InfoGainReliable::new(
        InfoGainActions::new(&space, predictor, &InfoGainActionParams::default()).unwrap(),
        initial,
        1,
    )
    .unwrap();
    let sure = Belief::from_probs(&space, &[0.9, 0.05, 0.05]).unwrap();
    let surer = Belief::from_probs(&space, &[0.99, 0.005, 0.005]).unwrap();
    for _ in 0..10 {
        confirmed.choose(&sure, &mut rng).unwrap();
        confirmed.observe(0, &surer).unwrap();
        reliable.choose(&sure, &mut rng).unwrap();
        reliable.observe(0, &surer).unwrap();
    }
    assert!(confirmed.trust() > 0.999);
    assert!(reliable.trust() > 0.8, "{}", reliable.trust());
    let mut g = c.benchmark_group("info_gain_palpation_64x3_k5");
    g.bench_function("greedy_choose", |b| {
        b.iter(|| black_box(greedy.choose(black_box(&belief), &mut rng).unwrap()))
    });
    g.bench_function("spread_choose", |b| {
        b.iter(|| {
            spread.reset();
            black_box(spread.choose(black_box(&belief), &mut rng).unwrap())
        })
    });
    g.bench_function("robust_choose", |b| {
        b.iter(|| {
            robust.reset();
            black_box(robust.choose(black_box(&belief), &mut rng).unwrap())
        })
    });
    g.bench_function("confirmed_choose", |b| {
        b.iter(|| black_box(confirmed.choose(black_box(&belief), &mut rng).unwrap()))
    });
    g.bench_function("reliable_choose", |b| {
        b.iter(|| black_box(reliable.choose(black_box(&belief), &mut rng).unwrap()))
    });
    g.bench_function("reliable_observe", |b| {
        b.iter(|| {
            reliable.observe(0, black_box(&surer)).unwrap();
            black_box(reliable.trust())
        })
    });
    g.finish();

    let (space, predictor, belief) = hand();
    let mut hand_policy =
        InfoGainActions::new(&space, predictor, &InfoGainActionParams::default()).unwrap();
    let mut g = c.benchmark_group("info_gain_hand_30x6_k5");
    g.bench_function("choose", |b| {
        b.iter(|| black_box(hand_policy.choose(black_box(&belief), &mut rng).unwrap()))
    });
    g.finish();

    let (space, predictor, belief) = tapper();
    let mut g = c.benchmark_group("info_gain_tapper_1000_k2");
    for (name, params) in [
        ("all_201_m16", InfoGainMoveParams::default()),
        (
            "stride2_51_m16",
            InfoGainMoveParams::new(MoveTargets::Stride(vec![2, 2])),
        ),
        (
            "all_201_m4",
            InfoGainMoveParams {
                info: InfoGainParams {
                    max_hypotheses: 4,
                    ..InfoGainParams::default()
                },
                ..InfoGainMoveParams::default()
            },
        ),
    ] {
        let mut policy = InfoGainMoves::new(&space, predictor.clone(), &params).unwrap();
        g.bench_function(name, |b| {
            b.iter(|| black_box(policy.decide(black_box(&belief), &mut rng).unwrap()))
        });
    }
    g.finish();
}

criterion_group!(info_gain, benches);
criterion_main!(info_gain);
