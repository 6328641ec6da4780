//! Cumulative regret of every learner on synthetic 13 x 16 threshold x fixation bowls shaped like
//! paper 001's problem (the figures of the README).
//! Run with `cargo run --release -p abp-bandit --example regret_table`.

#[path = "../tests/support/mod.rs"]
mod support;

use abp_bandit::{
    EpsilonGreedyParams, GaussianThompsonParams, GridGpUcbParams, LearnerSpec, NoiseModel,
    OptimisticGreedyParams, RiskReward, Ucb1Params,
};
use support::Bowl;

const SEEDS: u64 = 40;
/// The GP defaults were tuned on seeds `0..40`; the table uses seeds not seen in tuning.
const FIRST_SEED: u64 = 1000;
const PULLS: usize = 5000;

fn main() {
    let risk = |ratio| RiskReward {
        alpha: ratio,
        beta: 1.0,
    };
    let envs = [
        ("smooth, a/b = 0.05", Bowl::new(risk(0.05))),
        ("smooth, a/b = 0.2", Bowl::new(risk(0.2))),
        ("smooth, a/b = 0.4", Bowl::new(risk(0.4))),
        ("sharp, a/b = 0.2", Bowl::sharp(risk(0.2))),
    ];
    for (name, bowl) in &envs {
        let (best, best_mean) = bowl.best();
        let gaps: Vec<f64> = bowl.means.iter().map(|m| best_mean - m).collect();
        println!(
            "{name}: best arm {:?}, mean {best_mean:.3}; mean gap {:.2}, max gap {:.2}; noise std {:.2}-{:.2}",
            bowl.grid.cell(best).unwrap(),
            gaps.iter().sum::<f64>() / gaps.len() as f64,
            gaps.iter().copied().fold(0.0, f64::max),
            bowl.noise_std.iter().copied().fold(f64::INFINITY, f64::min),
            bowl.noise_std.iter().copied().fold(0.0, f64::max),
        );
    }
    println!();
    print!("| learner |");
    for (name, _) in &envs {
        print!(" {name} |");
    }
    println!();
    println!("|---|{}", "---|".repeat(envs.len()));
    for (label, spec) in specs() {
        print!("| {label} |");
        for (_, bowl) in &envs {
            let (_, best_mean) = bowl.best();
            let mut regrets = Vec::new();
            let mut simple = 0.0;
            for seed in FIRST_SEED..FIRST_SEED + SEEDS {
                let mut learner = spec.build(bowl.grid).unwrap();
                let run = support::run(&mut learner, bowl, PULLS, seed);
                regrets.push(run.regret);
                simple += best_mean - bowl.means[run.final_best];
            }
            let mean = regrets.iter().sum::<f64>() / SEEDS as f64;
            let worst = regrets.iter().copied().fold(0.0, f64::max);
            print!(
                " {mean:.0} (max {worst:.0}; gap {:.3}) |",
                simple / SEEDS as f64
            );
        }
        println!();
    }
}

fn specs() -> Vec<(&'static str, LearnerSpec)> {
    vec![
        (
            "`OptimisticGreedy` (Q0 = 100, paper 001)",
            LearnerSpec::OptimisticGreedy(OptimisticGreedyParams::default()),
        ),
        (
            "`EpsilonGreedy` (eps = 0.1, Q0 = 100)",
            LearnerSpec::EpsilonGreedy(EpsilonGreedyParams {
                epsilon: 0.1,
                initial_value: 100.0,
            }),
        ),
        (
            "`EpsilonGreedy` (eps = 0.01, Q0 = 100)",
            LearnerSpec::EpsilonGreedy(EpsilonGreedyParams {
                epsilon: 0.01,
                initial_value: 100.0,
            }),
        ),
        (
            "`Ucb1` (defaults: c = 1, s = 1)",
            LearnerSpec::Ucb1(Ucb1Params::default()),
        ),
        (
            "`Ucb1` (c = 1, s = 0.25)",
            LearnerSpec::Ucb1(Ucb1Params {
                exploration: 1.0,
                reward_scale: 0.25,
            }),
        ),
        (
            "`GaussianThompson` (defaults)",
            LearnerSpec::GaussianThompson(GaussianThompsonParams::default()),
        ),
        (
            "`GaussianThompson` (known noise std 1)",
            LearnerSpec::GaussianThompson(GaussianThompsonParams {
                noise: NoiseModel::Known { std: 1.0 },
                ..GaussianThompsonParams::default()
            }),
        ),
        (
            "`GridGpUcb` (defaults)",
            LearnerSpec::GridGpUcb(GridGpUcbParams::default()),
        ),
        (
            "`GridGpUcb` (c = 1, conservative)",
            LearnerSpec::GridGpUcb(GridGpUcbParams {
                exploration: 1.0,
                ..GridGpUcbParams::default()
            }),
        ),
    ]
}
