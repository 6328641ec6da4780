//! Speed of the RL sweep of paper 001 on the shipped `rl-1d` dataset (built into
//! `datasets/build/rl-1d` when missing): the brute-force map (16 fixation points
//! x 10,000 episodes, each serving 13 thresholds = 2,080,000 arm-episodes), one
//! pull, one 5,000-trial learning run, and one risk-sweep block (the shipped 30
//! runs x 5,000; the whole sweep is 100 such blocks, spread over the cores).

use std::hint::black_box;
use std::path::Path;
use std::time::Duration;

use abp_bandit::LearnerSpec;
use abp_experiment::rl::{
    BlockParams, BruteForceParams, PerceptionBandit, RlSweepConfig, run_block, run_brute_force,
    run_learner,
};
use abp_experiment::{Silent, prepare_replay, resolve_dataset};
use criterion::{Criterion, criterion_group, criterion_main};

fn rl(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../datasets");
    let config = RlSweepConfig::shipped().unwrap();
    let dir = resolve_dataset(&config.dataset, &root).unwrap();
    let prepared = prepare_replay(&dir, &config.model).unwrap();
    let setup = &prepared.setup;
    let resolved = config.resolve(&setup.space).unwrap();
    let arms = &resolved.arms;
    let params = BruteForceParams {
        episodes: resolved.episodes,
        max_contacts: resolved.max_contacts,
        seed: resolved.seed,
        fixed_arm: resolved.fixed_arm,
        trajectories: resolved.trajectories,
    };
    let mut group = c.benchmark_group("rl");
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(40));
    group.bench_function("brute_force_map_16x10000", |b| {
        b.iter(|| black_box(run_brute_force(setup, arms, &params, &Silent).unwrap()))
    });
    let brute = run_brute_force(setup, arms, &params, &Silent).unwrap();
    let ratio = 0.2;
    let best = brute.map.optimum(ratio).arm;
    let spec = LearnerSpec::default();
    group.bench_function("pull_optimal_arm_at_0.2", |b| {
        let mut bandit = PerceptionBandit::new(setup, arms, resolved.max_contacts, 1).unwrap();
        let mut trial = 0;
        b.iter(|| {
            trial += 1;
            black_box(bandit.pull(best, 0, trial).unwrap())
        })
    });
    group.bench_function("learning_run_optimistic_greedy_5000", |b| {
        let mut bandit = PerceptionBandit::new(setup, arms, resolved.max_contacts, 1).unwrap();
        b.iter(|| black_box(run_learner(&mut bandit, &spec, ratio, 5000, 0, &Silent).unwrap()))
    });
    let block = BlockParams {
        setup,
        map: &brute.map,
        max_contacts: resolved.max_contacts,
        seed: resolved.seed,
        trials: config.risk_sweep.trials,
        repeats: config.risk_sweep.repeats,
        final_window: resolved.final_window,
        regret_every: 50,
    };
    let name = format!(
        "risk_block_{}x{}_at_0.2",
        config.risk_sweep.repeats, config.risk_sweep.trials
    );
    group.bench_function(&name, |b| {
        b.iter(|| black_box(run_block(&block, &spec, ratio, &Silent).unwrap()))
    });
    group.finish();
}

criterion_group!(benches, rl);
criterion_main!(benches);
