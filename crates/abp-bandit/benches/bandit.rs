//! Cost of one learning trial (`select` + `update`) for every learner at paper 001's 208 arms
//! (13 thresholds x 16 fixation points).

use std::hint::black_box;

use abp_bandit::{
    ArmGrid, EpsilonGreedyParams, GaussianThompsonParams, GridGpThompsonParams, GridGpUcbParams,
    Learner, LearnerSpec, NoiseModel, OptimisticGreedyParams, Ucb1Params,
};
use criterion::{Criterion, criterion_group, criterion_main};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;

fn specs() -> Vec<(&'static str, LearnerSpec)> {
    vec![
        (
            "optimistic_greedy",
            LearnerSpec::OptimisticGreedy(OptimisticGreedyParams::default()),
        ),
        (
            "epsilon_greedy",
            LearnerSpec::EpsilonGreedy(EpsilonGreedyParams::default()),
        ),
        ("ucb1", LearnerSpec::Ucb1(Ucb1Params::default())),
        (
            "gaussian_thompson_pooled",
            LearnerSpec::GaussianThompson(GaussianThompsonParams::default()),
        ),
        (
            "gaussian_thompson_known",
            LearnerSpec::GaussianThompson(GaussianThompsonParams {
                noise: NoiseModel::Known { std: 1.0 },
                ..GaussianThompsonParams::default()
            }),
        ),
        (
            "grid_gp_ucb",
            LearnerSpec::GridGpUcb(GridGpUcbParams::default()),
        ),
        (
            "grid_gp_thompson",
            LearnerSpec::GridGpThompson(GridGpThompsonParams::default()),
        ),
    ]
}

fn pull_cost(c: &mut Criterion) {
    let grid = ArmGrid::new(13, 16).unwrap();
    let means: Vec<f64> = (0..grid.n_arms())
        .map(|a| {
            let (r, col) = grid.cell(a).unwrap();
            -0.05 * (r as f64 - 4.0).powi(2) - 0.02 * (col as f64 - 7.0).powi(2)
        })
        .collect();
    let mut group = c.benchmark_group("select_update_208_arms");
    for (name, spec) in specs() {
        let mut learner = spec.build(grid).unwrap();
        let mut rng = Pcg64Mcg::seed_from_u64(1);
        let mut noise = Pcg64Mcg::seed_from_u64(2);
        // Warm up past the initial exploration so the steady state is measured.
        for _ in 0..1000 {
            let a = learner.select(&mut rng);
            learner
                .update(a, means[a] + noise.random::<f64>() - 0.5)
                .unwrap();
        }
        group.bench_function(name, |b| {
            b.iter(|| {
                let a = learner.select(&mut rng);
                let r = means[a] + noise.random::<f64>() - 0.5;
                learner.update(black_box(a), black_box(r)).unwrap();
            });
        });
    }
    group.finish();
}

criterion_group!(benches, pull_cost);
criterion_main!(benches);
