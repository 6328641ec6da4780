//! The structure-exploiting learner beats paper 001's optimistic greedy on smooth synthetic
//! threshold x fixation bowls (13 x 16 arms, 5,000 pulls); the full table is the
//! `regret_table` example.

use crate::support::Bowl;
use abp_bandit::{
    GridGpUcbParams, Learner, LearnerSpec, OptimisticGreedyParams, RiskReward, best_mean,
};

fn mean_regret(spec: LearnerSpec, bowl: &Bowl, seeds: std::ops::Range<u64>) -> f64 {
    let n = (seeds.end - seeds.start) as f64;
    seeds
        .map(|seed| {
            let mut learner = spec.build(bowl.grid).unwrap();
            crate::support::run(&mut learner, bowl, 5000, seed).regret
        })
        .sum::<f64>()
        / n
}

#[test]
fn bowls_are_shaped_like_the_paper() {
    let bowl = Bowl::new(RiskReward::default());
    assert_eq!(bowl.grid.n_arms(), 208);
    let (best, mean) = bowl.best();
    assert_eq!(best_mean(&bowl.means).unwrap(), mean);
    let (row, col) = bowl.grid.cell(best).unwrap();
    assert!(row > 0 && row < 12 && (6..=8).contains(&col), "{row} {col}");
    // Unimodal in the threshold for every fixation point.
    for c in 0..16 {
        let col: Vec<f64> = (0..13).map(|r| bowl.means[r * 16 + c]).collect();
        let peak = col
            .iter()
            .enumerate()
            .fold(0, |b, (i, &v)| if v > col[b] { i } else { b });
        assert!(col[..=peak].windows(2).all(|w| w[0] <= w[1]));
        assert!(col[peak..].windows(2).all(|w| w[0] >= w[1]));
    }
}

#[test]
fn grid_gp_ucb_beats_optimistic_greedy() {
    let greedy = LearnerSpec::OptimisticGreedy(OptimisticGreedyParams::default());
    let gp = LearnerSpec::GridGpUcb(GridGpUcbParams::default());
    for bowl in [
        Bowl::new(RiskReward::default()),
        Bowl::sharp(RiskReward::default()),
    ] {
        let g = mean_regret(greedy, &bowl, 500..504);
        let s = mean_regret(gp, &bowl, 500..504);
        assert!(s < 0.75 * g, "grid GP {s:.0} vs greedy {g:.0}");
    }
}

#[test]
fn greedy_converges_near_the_best_arm() {
    // Paper 001 Fig. 6: the greedy learner ends near the optimum (in reward, not necessarily the arm).
    let bowl = Bowl::new(RiskReward::default());
    let mut learner = LearnerSpec::default().build(bowl.grid).unwrap();
    crate::support::run(&mut learner, &bowl, 5000, 7);
    let (_, best) = bowl.best();
    assert!(best - bowl.means[learner.best_arm()] < 0.2);
}
