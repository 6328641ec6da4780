//! Conformance suite every learner must pass, stamped per learner by `conformance!`.

use abp_bandit::{
    ArmGrid, BanditError, EpsilonGreedyParams, GaussianThompsonParams, GridGpThompsonParams,
    GridGpUcbParams, Learner, LearnerSpec, NoiseModel, OptimisticGreedyParams, Ucb1Params,
};
use proptest::prelude::*;
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;

/// Pull `n` times with rewards from their own seeded stream; returns the pulls.
fn drive(learner: &mut dyn Learner, n: usize, seed: u64, scale: f64) -> Vec<usize> {
    let mut select_rng = Pcg64Mcg::seed_from_u64(seed);
    let mut reward_rng = Pcg64Mcg::seed_from_u64(seed ^ 0x9e37_79b9_7f4a_7c15);
    let arms = learner.n_arms() as f64;
    (0..n)
        .map(|_| {
            let arm = learner.select(&mut select_rng);
            // Arm-dependent mean plus uniform noise, in [-scale, scale]-ish units.
            let mean = -scale * (arm as f64 / arms);
            let reward = mean + scale * (reward_rng.random::<f64>() - 0.5);
            learner.update(arm, reward).unwrap();
            arm
        })
        .collect()
}

macro_rules! conformance {
    ($name:ident, $spec:expr) => {
        mod $name {
            use super::*;

            fn build(rows: usize, cols: usize) -> Box<dyn Learner + Send + Sync> {
                let spec: LearnerSpec = $spec;
                spec.build(ArmGrid::new(rows, cols).unwrap()).unwrap()
            }

            proptest! {
                #![proptest_config(ProptestConfig::with_cases(24))]

                #[test]
                fn same_seed_same_pulls(rows in 1_usize..6, cols in 1_usize..9, seed in any::<u64>()) {
                    let a = drive(&mut *build(rows, cols), 150, seed, 4.0);
                    let b = drive(&mut *build(rows, cols), 150, seed, 4.0);
                    prop_assert_eq!(a, b);
                }

                #[test]
                fn selects_in_range_with_finite_estimates(
                    rows in 1_usize..6,
                    cols in 1_usize..9,
                    seed in any::<u64>(),
                    scale in prop_oneof![Just(1e-6), Just(1.0), Just(1e4), Just(1e100)],
                ) {
                    let mut l = build(rows, cols);
                    let pulls = drive(&mut *l, 120, seed, scale);
                    prop_assert!(pulls.iter().all(|&a| a < rows * cols));
                    prop_assert!(l.estimates().iter().all(|v| v.is_finite()));
                    prop_assert_eq!(l.estimates().len(), rows * cols);
                    prop_assert_eq!(l.total_pulls(), 120);
                    for (arm, &count) in l.counts().iter().enumerate() {
                        prop_assert_eq!(count as usize, pulls.iter().filter(|&&a| a == arm).count());
                    }
                    prop_assert!(l.best_arm() < rows * cols);
                }

                #[test]
                fn bad_updates_are_errors_and_change_nothing(
                    rows in 1_usize..5,
                    cols in 1_usize..5,
                    seed in any::<u64>(),
                    bad in prop_oneof![Just(f64::NAN), Just(f64::INFINITY), Just(f64::NEG_INFINITY)],
                ) {
                    let mut l = build(rows, cols);
                    drive(&mut *l, 20, seed, 2.0);
                    let est = l.estimates().to_vec();
                    let counts = l.counts().to_vec();
                    let n = rows * cols;
                    prop_assert_eq!(
                        l.update(n, 0.0),
                        Err(BanditError::ArmOutOfRange { arm: n, n_arms: n })
                    );
                    let non_finite = matches!(
                        l.update(0, bad),
                        Err(BanditError::NonFiniteReward { arm: 0, .. })
                    );
                    prop_assert!(non_finite);
                    prop_assert_eq!(l.estimates(), &est[..]);
                    prop_assert_eq!(l.counts(), &counts[..]);
                }
            }

            #[test]
            fn boxed_learner_forwards() {
                let mut l = build(2, 3);
                let mut rng = Pcg64Mcg::seed_from_u64(1);
                let a = l.select(&mut rng);
                l.update(a, -1.0).unwrap();
                assert_eq!(l.n_arms(), 6);
                assert_eq!(l.counts()[a], 1);
            }
        }
    };
}

conformance!(
    optimistic_greedy,
    LearnerSpec::OptimisticGreedy(OptimisticGreedyParams::default())
);
conformance!(
    epsilon_greedy,
    LearnerSpec::EpsilonGreedy(EpsilonGreedyParams {
        epsilon: 0.3,
        initial_value: 5.0
    })
);
conformance!(ucb1, LearnerSpec::Ucb1(Ucb1Params::default()));
conformance!(
    gaussian_thompson_pooled,
    LearnerSpec::GaussianThompson(GaussianThompsonParams::default())
);
conformance!(
    gaussian_thompson_known,
    LearnerSpec::GaussianThompson(GaussianThompsonParams {
        noise: NoiseModel::Known { std: 0.5 },
        ..GaussianThompsonParams::default()
    })
);
conformance!(
    grid_gp_ucb,
    LearnerSpec::GridGpUcb(GridGpUcbParams::default())
);
conformance!(
    grid_gp_ucb_no_design,
    LearnerSpec::GridGpUcb(GridGpUcbParams {
        design_stride: 0,
        row_length: 0.5,
        ..GridGpUcbParams::default()
    })
);
conformance!(
    grid_gp_thompson,
    LearnerSpec::GridGpThompson(GridGpThompsonParams::default())
);
conformance!(
    grid_gp_thompson_plain,
    LearnerSpec::GridGpThompson(GridGpThompsonParams {
        design_stride: 0,
        arm_std: 0.0,
        noise_weight: 0.0,
        sample_scale: 1.0,
        ..GridGpThompsonParams::default()
    })
);
