//! The RL sweep (paper 001) on a small synthetic dataset: determinism across
//! thread counts, brute-force optimum selection, reproducible pull sequences,
//! resume, and clear errors for bad input.

use std::path::Path;
use std::sync::atomic::Ordering;

use crate::common::count::Count;
use abp_bandit::{BanditError, LearnerSpec, RiskReward};
use abp_experiment::config::DatasetSource;
use abp_experiment::rl::{
    ArmSet, BlockParams, BruteForceMap, BruteForceParams, FixationSet, PerceptionBandit,
    RiskRatios, RlSweepConfig, run_block, run_brute_force, run_learner,
};
use abp_experiment::solid::SweepOptions;
use abp_experiment::{ExperimentError, MeanSe, Silent, prepare_replay};
use abp_model::HistogramParams;

pub(crate) fn dataset() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    crate::common::write(&crate::common::synthetic(&[(8, 1.0)], 3, 6, 5), dir.path());
    dir
}

pub(crate) fn small_config(data: &Path) -> RlSweepConfig {
    let mut c = RlSweepConfig {
        dataset: DatasetSource::Dir(data.to_path_buf()),
        theta_id: vec![0.0, 0.5, 0.9],
        max_contacts: 30,
        final_window: 40,
        ..RlSweepConfig::default()
    };
    c.brute_force.episodes = 150;
    c.brute_force.trajectories = 5;
    c.brute_force.fixed_theta_id = 0.9;
    c.learning_run.trials = 200;
    c.learning_run.smooth = 20;
    c.risk_sweep.ratios = RiskRatios::List(vec![0.05, 0.3]);
    c.risk_sweep.trials = 200;
    c.risk_sweep.repeats = 3;
    c.comparison.ratios = vec![0.1];
    c.comparison.trials = 200;
    c.comparison.repeats = 2;
    c.comparison.regret_every = 50;
    c.comparison.learners = vec![
        LearnerSpec::default(),
        ron::from_str("GridGpUcb(())").unwrap(),
    ];
    c
}

fn options(out: &Path, threads: usize, resume: bool) -> SweepOptions {
    SweepOptions {
        out: out.to_path_buf(),
        resume,
        force: false,
        shard: None,
        threads: Some(threads),
        git_revision: None,
        datasets_root: out.join("datasets"),
    }
}

const OUTPUT_FILES: [&str; 13] = [
    "manifest.ron",
    "brute_force.csv",
    "decision_times.csv",
    "learning_run.csv",
    "risk_sweep.csv",
    "learners.csv",
    "regret.csv",
    "fig4.svg",
    "fig5.svg",
    "fig6.svg",
    "fig7.svg",
    "regret.svg",
    "report.html",
];

#[test]
fn sweep_is_identical_for_any_thread_count_and_writes_every_output() {
    let data = dataset();
    let config = small_config(data.path());
    let out = tempfile::tempdir().unwrap();
    let (a, b) = (out.path().join("one"), out.path().join("two"));
    let count = Count::default();
    let one = abp_experiment::rl::run_rl_sweep(&config, &options(&a, 1, false), &count).unwrap();
    let two = abp_experiment::rl::run_rl_sweep(&config, &options(&b, 2, false), &Silent).unwrap();
    assert_eq!(one.results, two.results);
    for f in OUTPUT_FILES {
        assert!(a.join(f).exists(), "{f} missing");
    }
    for f in [
        "brute_force.csv",
        "risk_sweep.csv",
        "learners.csv",
        "regret.csv",
        "learning_run.csv",
    ] {
        assert_eq!(
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
            "{f}"
        );
    }
    // Every planned episode reported progress: 8 fixation points x 150, 200,
    // 2 ratios x 3 x 200, 2 learners x 1 ratio x 2 x 200.
    let planned = 8 * 150 + 200 + 2 * 3 * 200 + 2 * 2 * 200;
    assert_eq!(count.planned.load(Ordering::SeqCst), planned);
    assert_eq!(count.trials.load(Ordering::SeqCst), planned);
    assert_eq!(count.started.load(Ordering::SeqCst), 2 + 2 + 2);
    // brute_force.csv: the brief's columns first, one row per arm.
    let csv = std::fs::read_to_string(a.join("brute_force.csv")).unwrap();
    assert!(
        csv.starts_with("theta_id,fixation,mean_taps,se_taps,mean_err_id,se_err_id"),
        "{csv}"
    );
    assert_eq!(csv.lines().count(), 1 + 3 * 8);
    // The learning run is the risk-sweep learner's repeat 0 when the ratios agree.
    assert_eq!(
        one.results.as_ref().unwrap().learning_run.trace.arms.len(),
        200
    );
    assert_eq!(one.checks.len(), 6);
}

#[test]
fn resume_skips_finished_parts_and_refuses_other_sweeps() {
    let data = dataset();
    let config = small_config(data.path());
    let out = tempfile::tempdir().unwrap();
    let dir = out.path().join("run");
    let first =
        abp_experiment::rl::run_rl_sweep(&config, &options(&dir, 2, false), &Silent).unwrap();
    assert_eq!(first.skipped, 0);
    // Without --resume a folder holding the sweep is refused.
    assert!(matches!(
        abp_experiment::rl::run_rl_sweep(&config, &options(&dir, 2, false), &Silent),
        Err(ExperimentError::OutputTaken { .. })
    ));
    // Lose one risk block and the report; resume recomputes only that block.
    std::fs::remove_file(dir.join("parts").join("risk-001.ron")).unwrap();
    std::fs::remove_file(dir.join("report.html")).unwrap();
    let count = Count::default();
    let second =
        abp_experiment::rl::run_rl_sweep(&config, &options(&dir, 1, true), &count).unwrap();
    let parts = 2 + 2 + 2;
    assert_eq!(second.skipped, parts - 1);
    assert_eq!(count.skipped.load(Ordering::SeqCst), parts - 1);
    assert_eq!(count.started.load(Ordering::SeqCst), 1);
    assert_eq!(count.trials.load(Ordering::SeqCst), 3 * 200);
    assert_eq!(second.results, first.results);
    assert!(dir.join("report.html").exists());
    // A different configuration is refused even with --resume.
    let mut other = config.clone();
    other.seed = 99;
    assert!(matches!(
        abp_experiment::rl::run_rl_sweep(&other, &options(&dir, 1, true), &Silent),
        Err(ExperimentError::OutputTaken { .. })
    ));
}

fn map_from(arms: ArmSet, outcomes: &[(f64, f64)]) -> BruteForceMap {
    let cells = outcomes
        .iter()
        .map(|&(taps, err)| {
            let mut s = abp_experiment::montecarlo::OutcomeStats::default();
            // Two values around each mean, so the mean is exact and the SE non-zero.
            for d in [-0.5, 0.5] {
                s.taps.push(taps + d);
                s.err_id.push(err + d);
            }
            s
        })
        .collect();
    BruteForceMap {
        arms,
        episodes: 2,
        cells,
    }
}

#[test]
fn brute_force_optimum_matches_a_hand_computation() {
    let data = dataset();
    let prepared = prepare_replay(data.path(), &HistogramParams::default()).unwrap();
    let arms = ArmSet::new(&prepared.setup.space, &[0.5, 0.9], &[1.0, 4.0, 6.0]).unwrap();
    // Arm order: (0.5, 1), (0.5, 4), (0.5, 6), (0.9, 1), (0.9, 4), (0.9, 6); (T, e) per arm.
    let map = map_from(
        arms,
        &[
            (2.0, 3.0),
            (2.0, 1.0),
            (3.0, 1.2),
            (8.0, 0.5),
            (6.0, 0.1),
            (9.0, 0.2),
        ],
    );
    // alpha/beta = 0.1: rewards -3.2, -1.2, -1.5, -1.3, -0.7, -1.1 -> arm 4 (0.9, 4 mm).
    let o = map.optimum(0.1);
    assert_eq!((o.arm, o.theta_id, o.fixation), (4, 0.9, 4.0));
    assert!((o.reward - (-0.7)).abs() < 1e-12 && (o.taps - 6.0).abs() < 1e-12);
    // alpha/beta = 0.5: -4, -2, -2.7, -4.5, -3.1, -4.7 -> arm 1 (0.5, 4 mm).
    let o = map.optimum(0.5);
    assert_eq!((o.arm, o.theta_id, o.fixation), (1, 0.5, 4.0));
    assert!((o.reward - (-2.0)).abs() < 1e-12);
    assert!(!o.fixation_irrelevant);
    let means = map.arm_means(0.5);
    assert!((means[5] - (-4.7)).abs() < 1e-12);
    // Every fixation point equal: the optimum says the fixation point is irrelevant.
    let flat = map_from(map.arms.clone(), &[(1.0, 2.0); 6]);
    let o = flat.optimum(0.3);
    assert_eq!(o.arm, 0);
    assert!(o.fixation_irrelevant);
}

#[test]
fn brute_force_is_thread_independent_and_fig4_shares_the_map() {
    let data = dataset();
    let prepared = prepare_replay(data.path(), &HistogramParams::default()).unwrap();
    let fix: Vec<f64> = (0..8).map(f64::from).collect();
    let arms = ArmSet::new(&prepared.setup.space, &[0.0, 0.5, 0.9], &fix).unwrap();
    let fixed_arm = arms.arm(2, 4).unwrap();
    let params = BruteForceParams {
        episodes: 300,
        max_contacts: 30,
        seed: 3,
        fixed_arm,
        trajectories: 10,
    };
    let pool = |n| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap()
    };
    let one =
        pool(1).install(|| run_brute_force(&prepared.setup, &arms, &params, &Silent).unwrap());
    let three =
        pool(3).install(|| run_brute_force(&prepared.setup, &arms, &params, &Silent).unwrap());
    assert_eq!(one, three);
    // Threshold 0 decides at the first contact, before any move: every fixation point ties.
    for x in 0..8 {
        assert_eq!(one.map.cells[x].taps.mean(), 1.0);
        assert_eq!(one.map.cells[x], one.map.cells[0]);
    }
    assert!(one.map.optimum(10.0).fixation_irrelevant);
    // The Fig. 4 histogram is the fixed arm's decision times: same count and mean as the map.
    let cell = &one.map.cells[fixed_arm];
    let mut hist = MeanSe::default();
    for (t, &n) in one.fixed.histogram.iter().enumerate() {
        for _ in 0..n {
            hist.push(t as f64);
        }
    }
    assert_eq!(hist.n, cell.taps.n);
    assert!((hist.mean() - cell.taps.mean()).abs() < 1e-9);
    assert_eq!(one.fixed.trajectories.len(), 10);
    assert_eq!(one.fixed.fixation, 4.0);
}

#[test]
fn pull_sequences_are_reproducible_per_seed() {
    let data = dataset();
    let prepared = prepare_replay(data.path(), &HistogramParams::default()).unwrap();
    let fix: Vec<f64> = (0..8).map(f64::from).collect();
    let arms = ArmSet::new(&prepared.setup.space, &[0.0, 0.5, 0.9], &fix).unwrap();
    let spec = LearnerSpec::default();
    let run = |seed, repeat| {
        let mut b = PerceptionBandit::new(&prepared.setup, &arms, 30, seed).unwrap();
        run_learner(&mut b, &spec, 0.2, 150, repeat, &Silent).unwrap()
    };
    let a = run(7, 0);
    assert_eq!(a, run(7, 0));
    assert_ne!(a.arms, run(8, 0).arms);
    assert_ne!(a.arms, run(7, 1).arms);
    // Optimistic greedy (Q0 = 100) tries every one of the 24 arms once first.
    let mut first: Vec<usize> = a.arms[..24].to_vec();
    first.sort_unstable();
    assert_eq!(first, (0..24).collect::<Vec<_>>());
    // [P001 Eq. 9] with beta = 1: r = -0.2 T - e.
    for t in 0..a.arms.len() {
        let r = -0.2 * f64::from(a.taps[t]) - a.err_id[t];
        assert!((a.reward[t] - r).abs() < 1e-12);
    }
    // A pull is a function of (seed, repeat, trial, arm) only.
    let mut b = PerceptionBandit::new(&prepared.setup, &arms, 30, 7).unwrap();
    let p = b.pull(a.arms[30], 0, 30).unwrap();
    assert_eq!((p.contacts, p.err_id), (a.taps[30], a.err_id[30]));
    assert!(b.pull(arms.len(), 0, 0).is_err());
}

#[test]
fn learning_blocks_are_thread_independent() {
    let data = dataset();
    let prepared = prepare_replay(data.path(), &HistogramParams::default()).unwrap();
    let fix: Vec<f64> = (0..8).map(f64::from).collect();
    let arms = ArmSet::new(&prepared.setup.space, &[0.0, 0.5, 0.9], &fix).unwrap();
    let bf = run_brute_force(
        &prepared.setup,
        &arms,
        &BruteForceParams {
            episodes: 50,
            max_contacts: 30,
            seed: 1,
            fixed_arm: 0,
            trajectories: 0,
        },
        &Silent,
    )
    .unwrap();
    let params = BlockParams {
        setup: &prepared.setup,
        map: &bf.map,
        max_contacts: 30,
        seed: 4,
        trials: 120,
        repeats: 4,
        final_window: 20,
        regret_every: 25,
    };
    let spec: LearnerSpec = ron::from_str("EpsilonGreedy(())").unwrap();
    let pool = |n| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap()
    };
    let one = pool(1).install(|| run_block(&params, &spec, 0.2, &Silent).unwrap());
    let two = pool(2).install(|| run_block(&params, &spec, 0.2, &Silent).unwrap());
    assert_eq!(one, two);
    assert_eq!(one.runs.len(), 4);
    for r in &one.runs {
        assert_eq!(r.regret.len(), 5); // 25, 50, 75, 100, 120
        assert!(r.regret.windows(2).all(|w| w[1] >= w[0] - 1e-9));
        assert!(r.regret[0] >= 0.0);
    }
}

fn resolve_err(config: &RlSweepConfig) -> ExperimentError {
    let data = dataset();
    let prepared = prepare_replay(data.path(), &HistogramParams::default()).unwrap();
    config.resolve(&prepared.setup.space).unwrap_err()
}

#[test]
fn bad_input_is_a_clear_error() {
    let data = dataset();
    let base = small_config(data.path());
    let field_of = |c: &RlSweepConfig| match resolve_err(c) {
        ExperimentError::InvalidConfig { field, reason } => {
            assert!(!reason.is_empty());
            field
        }
        other => panic!("expected InvalidConfig, got {other:?}"),
    };
    let bandit_of = |c: &RlSweepConfig| match resolve_err(c) {
        ExperimentError::Bandit(e) => e,
        other => panic!("expected a bandit error, got {other:?}"),
    };
    let with = |f: &dyn Fn(&mut RlSweepConfig)| {
        let mut c = base.clone();
        f(&mut c);
        c
    };
    // Risk coefficients.
    let risk = |alpha, beta| with(&|c| c.learning_run.risk = RiskReward { alpha, beta });
    assert!(matches!(
        bandit_of(&risk(-0.1, 1.0)),
        BanditError::InvalidParam { name: "alpha", .. }
    ));
    assert!(matches!(
        bandit_of(&risk(0.2, -1.0)),
        BanditError::InvalidParam { name: "beta", .. }
    ));
    assert_eq!(bandit_of(&risk(0.0, 0.0)), BanditError::DegenerateRisk);
    assert_eq!(field_of(&risk(0.2, 0.0)), "learning_run.risk.beta");
    assert_eq!(
        field_of(&with(
            &|c| c.risk_sweep.ratios = RiskRatios::List(vec![0.1, -0.2])
        )),
        "risk_sweep.ratios"
    );
    assert_eq!(
        field_of(&with(&|c| c.comparison.ratios = vec![f64::NAN])),
        "comparison.ratios"
    );
    // Empty arm lists, thresholds outside [0, 1], fixation points outside the grid.
    assert_eq!(field_of(&with(&|c| c.theta_id.clear())), "theta_id");
    assert_eq!(
        field_of(&with(&|c| c.fixation = FixationSet::Points(vec![]))),
        "fixation"
    );
    assert_eq!(
        field_of(&with(&|c| c.theta_id = vec![0.5, 1.2])),
        "theta_id"
    );
    assert_eq!(field_of(&with(&|c| c.theta_id = vec![-0.1])), "theta_id");
    assert_eq!(
        field_of(&with(&|c| c.fixation = FixationSet::Points(vec![2.0, 8.0]))),
        "fixation"
    );
    assert_eq!(
        field_of(&with(&|c| c.fixation = FixationSet::Points(vec![-1.0]))),
        "fixation"
    );
    assert_eq!(
        field_of(&with(&|c| c.brute_force.fixed_fixation = Some(20.0))),
        "brute_force.fixed_fixation"
    );
    assert_eq!(
        field_of(&with(&|c| c.brute_force.fixed_theta_id = 0.7)),
        "brute_force.fixed_theta_id"
    );
    // Optimistic value not finite.
    let nan: LearnerSpec = ron::from_str("OptimisticGreedy((initial_value: NaN))").unwrap();
    let inf: LearnerSpec = ron::from_str("OptimisticGreedy((initial_value: inf))").unwrap();
    for spec in [nan, inf] {
        assert!(matches!(
            bandit_of(&with(&|c| c.learning_run.learner = spec)),
            BanditError::InvalidParam {
                name: "initial_value",
                ..
            }
        ));
        assert!(matches!(
            bandit_of(&with(&|c| c.comparison.learners.push(spec))),
            BanditError::InvalidParam {
                name: "initial_value",
                ..
            }
        ));
    }
    // Counts.
    assert_eq!(
        field_of(&with(&|c| c.comparison.learners.clear())),
        "comparison.learners"
    );
    assert_eq!(
        field_of(&with(&|c| c.risk_sweep.repeats = 0)),
        "risk_sweep.repeats"
    );
    assert_eq!(field_of(&with(&|c| c.final_window = 500)), "final_window");
    assert_eq!(field_of(&with(&|c| c.max_contacts = 0)), "max_contacts");
    // A dataset without location axes cannot host the arms.
    let flat = tempfile::tempdir().unwrap();
    crate::common::write(&crate::common::synthetic(&[], 3, 6, 5), flat.path());
    let prepared = prepare_replay(flat.path(), &HistogramParams::default()).unwrap();
    assert!(matches!(
        base.resolve(&prepared.setup.space),
        Err(ExperimentError::InvalidConfig {
            field: "dataset",
            ..
        })
    ));
}

mod optimum_invariants {
    use abp_core::{ClassSpace, Identity, LocationAxis};
    use abp_experiment::rl::ArmSet;
    use proptest::prelude::*;

    fn arms() -> ArmSet {
        let space = ClassSpace::new(
            vec![LocationAxis::new("x", "mm", 0.0, 1.0, 4).unwrap()],
            Identity::labelled("rod", ["a", "b"]).unwrap(),
        )
        .unwrap();
        ArmSet::new(&space, &[0.2, 0.5, 0.9], &[0.0, 1.0, 2.0, 3.0]).unwrap()
    }

    proptest! {
        /// The optimum is the best arm mean, and (comparative statics of [P001 Eq. 9]) its mean
        /// decision time never rises as alpha/beta grows, whatever the map.
        #[test]
        fn optimum_is_the_best_mean_and_its_time_falls_with_the_ratio(
            outcomes in proptest::collection::vec((1.0f64..50.0, 0.0f64..8.0), 12),
            r1 in 0.0f64..1.0,
            dr in 0.0f64..1.0,
        ) {
            let map = super::map_from(arms(), &outcomes);
            let (lo, hi) = (map.optimum(r1), map.optimum(r1 + dr));
            let best = map.arm_means(r1).into_iter().fold(f64::NEG_INFINITY, f64::max);
            prop_assert_eq!(lo.reward, best);
            prop_assert!(hi.taps <= lo.taps + 1e-9, "{lo:?} -> {hi:?}");
        }
    }
}
