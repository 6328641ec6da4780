//! Property tests of the promises the bandit math makes ([P001 Eq. 10] and the learners).

use abp_bandit::{
    ArmGrid, ArmStats, GridGpUcb, GridGpUcbParams, Learner, OptimisticGreedy,
    OptimisticGreedyParams, Ucb1, Ucb1Params, argmax, incremental_mean,
};
use proptest::prelude::*;
use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;

fn rel_close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * a.abs().max(b.abs()).max(1e-300)
}

proptest! {
    /// [P001 Eq. 10] applied reward by reward equals the batch mean, whatever the initial value.
    #[test]
    fn incremental_mean_is_batch_mean(
        rewards in prop::collection::vec(-1e3_f64..1e3, 1..300),
        initial in -1e3_f64..1e3,
    ) {
        let batch = rewards.iter().sum::<f64>() / rewards.len() as f64;
        let folded = rewards
            .iter()
            .enumerate()
            .fold(initial, |q, (n, &r)| incremental_mean(q, n as u64, r));
        // 1e-9 relative to the size of the rewards (a mean near 0 has no relative precision).
        let size = rewards.iter().fold(batch.abs(), |m, r| m.max(r.abs()));
        prop_assert!((folded - batch).abs() <= 1e-9 * size, "{folded} vs {batch}");
        if batch.abs() > 1e-3 * size {
            prop_assert!(rel_close(folded, batch, 1e-9 * 1e3), "{folded} vs {batch}");
        }

        let mut stats = ArmStats::new(2, initial).unwrap();
        for &r in &rewards {
            stats.push(1, r).unwrap();
        }
        prop_assert_eq!(stats.means()[1], folded);
        prop_assert_eq!(stats.means()[0], initial);
        prop_assert_eq!(stats.counts()[1], rewards.len() as u64);
        if rewards.len() >= 2 {
            let var = rewards.iter().map(|r| (r - batch).powi(2)).sum::<f64>()
                / (rewards.len() - 1) as f64;
            let got = stats.variance(1).unwrap();
            prop_assert!((got - var).abs() <= 1e-8 * var.max(1.0), "{got} vs {var}");
        }
    }

    /// Greedy picks an argmax of the estimates; ties are broken by the rng, reproducibly.
    #[test]
    fn greedy_picks_an_argmax_reproducibly(
        rewards in prop::collection::vec(-3_i32..=0, 1..40),
        seed in any::<u64>(),
    ) {
        let p = OptimisticGreedyParams { initial_value: 100.0 }.check().unwrap();
        let mut l = OptimisticGreedy::new(rewards.len(), p).unwrap();
        for (arm, &r) in rewards.iter().enumerate() {
            l.update(arm, f64::from(r)).unwrap();
        }
        let max = l.estimates().iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let mut twin = l.clone();
        let (mut rng_a, mut rng_b) = (Pcg64Mcg::seed_from_u64(seed), Pcg64Mcg::seed_from_u64(seed));
        for _ in 0..5 {
            let a = l.select(&mut rng_a);
            prop_assert_eq!(l.estimates()[a], max);
            prop_assert_eq!(a, twin.select(&mut rng_b));
        }
        // The free function agrees on the set of maxima.
        let mut rng = Pcg64Mcg::seed_from_u64(seed);
        let i = argmax(l.estimates(), &mut rng).unwrap();
        prop_assert_eq!(l.estimates()[i], max);
    }

    /// Ties are spread over every maximum: across seeds, each tied arm gets picked.
    #[test]
    fn ties_reach_every_maximum(n in 2_usize..6, seed in any::<u64>()) {
        let values = vec![1.0; n];
        let mut rng = Pcg64Mcg::seed_from_u64(seed);
        let mut seen = vec![false; n];
        for _ in 0..200 {
            seen[argmax(&values, &mut rng).unwrap()] = true;
        }
        prop_assert!(seen.iter().all(|&s| s));
    }

    /// With an initial value above every reward, greedy pulls every arm once before any twice.
    #[test]
    fn optimistic_greedy_tries_every_arm_first(
        n in 1_usize..60,
        seed in any::<u64>(),
        rewards_seed in any::<u64>(),
        q0 in 10.0_f64..1e6,
    ) {
        use rand::RngExt;
        let p = OptimisticGreedyParams { initial_value: q0 }.check().unwrap();
        let mut l = OptimisticGreedy::new(n, p).unwrap();
        let mut rng = Pcg64Mcg::seed_from_u64(seed);
        let mut rewards = Pcg64Mcg::seed_from_u64(rewards_seed);
        let mut seen = vec![false; n];
        for _ in 0..n {
            let a = l.select(&mut rng);
            prop_assert!(!seen[a], "arm {a} pulled twice before all were tried");
            seen[a] = true;
            l.update(a, rewards.random_range(-10.0..10.0)).unwrap();
        }
    }

    /// UCB1 and the GP learner with `design_stride = 1` also try every arm first.
    #[test]
    fn ucb_and_full_design_try_every_arm_first(
        rows in 1_usize..5,
        cols in 1_usize..7,
        seed in any::<u64>(),
    ) {
        let grid = ArmGrid::new(rows, cols).unwrap();
        let n = grid.n_arms();
        let ucb = Ucb1::new(n, Ucb1Params::default().check().unwrap()).unwrap();
        let gp_params = GridGpUcbParams { design_stride: 1, ..GridGpUcbParams::default() };
        let gp = GridGpUcb::new(grid, gp_params.check().unwrap()).unwrap();
        let learners: [Box<dyn Learner>; 2] = [Box::new(ucb), Box::new(gp)];
        for mut l in learners {
            let mut rng = Pcg64Mcg::seed_from_u64(seed);
            let mut seen = vec![false; n];
            for t in 0..n {
                let a = l.select(&mut rng);
                prop_assert!(!seen[a]);
                seen[a] = true;
                l.update(a, -(t as f64)).unwrap();
            }
        }
    }

    /// Grid neighbours are symmetric, adjacent and round-trip through (row, col).
    #[test]
    fn grid_neighbours_are_symmetric(rows in 1_usize..20, cols in 1_usize..20, pick in any::<prop::sample::Index>()) {
        let g = ArmGrid::new(rows, cols).unwrap();
        let a = pick.index(g.n_arms());
        let (r, c) = g.cell(a).unwrap();
        prop_assert_eq!(g.arm(r, c).unwrap(), a);
        let mut count = 0;
        for b in g.neighbours(a).unwrap() {
            count += 1;
            prop_assert!(g.neighbours(b).unwrap().any(|x| x == a));
            prop_assert_eq!(g.scaled_sq_distance(a, b, 1.0, 1.0).unwrap(), 1.0);
        }
        let expected = usize::from(r > 0) + usize::from(r + 1 < rows) + usize::from(c > 0) + usize::from(c + 1 < cols);
        prop_assert_eq!(count, expected);
    }
}
