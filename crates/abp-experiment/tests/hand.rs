//! The hand sweep (paper 002) on the builtin `hand-6` data set with small
//! trial counts: determinism across thread counts, exactness of the shared
//! threshold episode, the closed-form stop rule, resume, and clear errors for
//! bad input.

use std::path::Path;
use std::sync::atomic::Ordering;

use crate::common::count::Count;
use abp_core::ClassSpace;
use abp_experiment::config::DatasetSource;
use abp_experiment::hand::{
    HandModel, HandPolicy, HandSweepConfig, LiveHand, LiveHandEnvironment, ObjectModel,
    ReplaySplit, hand_predictor, hand_setup, prepare_hand, run_hand_sweep, run_live, run_simulated,
};
use abp_experiment::solid::SweepOptions;
use abp_experiment::{ExperimentError, Silent};
use abp_sim::HandSimParams;

pub(crate) fn small_config() -> HandSweepConfig {
    let mut c = HandSweepConfig {
        dataset: DatasetSource::Builtin("hand-6".into()),
        theta: vec![0.0, 0.5, 0.8, 0.95, 0.999],
        ..HandSweepConfig::default()
    };
    c.simulated.trials = 120;
    c.live.options_mut().repeats = 3;
    c.live.options_mut().theta = Some(vec![0.5, 0.999]);
    c.info_gain.resimulated = Some(1);
    c
}

fn options(out: &Path, root: &Path, threads: usize, resume: bool) -> SweepOptions {
    SweepOptions {
        out: out.to_path_buf(),
        resume,
        force: false,
        shard: None,
        threads: Some(threads),
        git_revision: None,
        datasets_root: root.to_path_buf(),
    }
}

const OUTPUT_FILES: [&str; 10] = [
    "manifest.ron",
    "results.csv",
    "confusion.csv",
    "fig6.svg",
    "fig7.svg",
    "fig8.svg",
    "fig9.svg",
    "tradeoff.svg",
    "report.html",
    "parts/simulated-intrinsic-04.ron",
];

#[test]
fn sweep_is_identical_for_any_thread_count_writes_every_output_and_resumes() {
    let root = tempfile::tempdir().unwrap();
    let config = small_config();
    let (a, b) = (root.path().join("one"), root.path().join("two"));
    let count = Count::default();
    let one = run_hand_sweep(&config, &options(&a, root.path(), 1, false), &count).unwrap();
    let two = run_hand_sweep(&config, &options(&b, root.path(), 2, false), &Silent).unwrap();
    assert_eq!(one.results, two.results);
    for f in OUTPUT_FILES {
        assert!(a.join(f).exists(), "{f} missing");
    }
    for f in ["results.csv", "confusion.csv"] {
        assert_eq!(
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
            "{f}"
        );
    }
    // Random and info gain: one run over all thresholds; intrinsic: one per threshold.
    let planned = 120 * (1 + 5 + 1) + 6 * 3 * (1 + 2 + 1);
    assert_eq!(count.planned.load(Ordering::SeqCst), planned);
    assert_eq!(count.trials.load(Ordering::SeqCst), planned);
    assert_eq!(one.checks.len(), 6);
    let csv = std::fs::read_to_string(a.join("results.csv")).unwrap();
    assert!(
        csv.starts_with("environment,policy,theta,trials,mean_contacts"),
        "{csv}"
    );
    assert_eq!(csv.lines().count(), 1 + 3 * 5 + 3 * 2);
    let report = std::fs::read_to_string(a.join("report.html")).unwrap();
    assert!(report.contains("black triangle") && report.contains("fig9.svg"));
    // Every stat holds every trial.
    let r = one.results.as_ref().unwrap();
    for b in r.simulated.iter().chain(&r.live) {
        for s in &b.stats {
            assert_eq!(s.contacts.n as usize, b.trials);
            assert_eq!(s.confusion.iter().sum::<u64>() as usize, b.trials);
        }
    }

    // Resume skips every part and gives the same results.
    let count = Count::default();
    let again = run_hand_sweep(&config, &options(&a, root.path(), 2, true), &count).unwrap();
    assert_eq!(again.results, one.results);
    assert_eq!(again.skipped, (1 + 5 + 1) + (1 + 2 + 1));
    assert_eq!(count.trials.load(Ordering::SeqCst), 0);
    // A different sweep in the same folder is refused; so is a rerun without --resume.
    let mut other = config.clone();
    other.seed = 9;
    let e = run_hand_sweep(&other, &options(&a, root.path(), 2, true), &Silent).unwrap_err();
    assert!(matches!(e, ExperimentError::OutputTaken { .. }), "{e}");
    let e = run_hand_sweep(&config, &options(&a, root.path(), 2, false), &Silent).unwrap_err();
    assert!(e.to_string().contains("--resume"), "{e}");
}

#[test]
fn one_episode_serves_every_threshold_exactly_when_the_policy_ignores_it() {
    let root = tempfile::tempdir().unwrap();
    let config = small_config();
    let prepared = prepare_hand(&config, root.path()).unwrap();
    let setup = hand_setup(&prepared, Some(hand_predictor(&prepared).unwrap()));
    let theta = &prepared.config.theta;
    let live = LiveHand::new(prepared.config.live_simulator.as_ref().unwrap()).unwrap();
    for policy in [HandPolicy::Random, HandPolicy::InfoGain] {
        let shared = run_simulated(&setup, &prepared.split, policy, theta, 150, &Silent).unwrap();
        let shared_live = run_live(&setup, &live, policy, theta, 2, &Silent).unwrap();
        for (j, &t) in theta.iter().enumerate() {
            let alone = run_simulated(&setup, &prepared.split, policy, &[t], 150, &Silent).unwrap();
            assert_eq!(alone.stats[0], shared.stats[j], "{policy:?} theta {t}");
            let alone = run_live(&setup, &live, policy, &[t], 2, &Silent).unwrap();
            assert_eq!(
                alone.stats[0], shared_live.stats[j],
                "{policy:?} live theta {t}"
            );
        }
        // The test can fail: thresholds do change the outcome.
        assert_ne!(shared.stats[0], shared.stats[theta.len() - 1]);
    }
    // Intrinsic motivation reads the threshold: each runs alone, and a block over
    // several thresholds is the concatenation of single-threshold runs.
    let both = run_simulated(
        &setup,
        &prepared.split,
        HandPolicy::Intrinsic,
        &[0.5, 0.95],
        100,
        &Silent,
    )
    .unwrap();
    let high = run_simulated(
        &setup,
        &prepared.split,
        HandPolicy::Intrinsic,
        &[0.95],
        100,
        &Silent,
    )
    .unwrap();
    assert_eq!(both.stats[1], high.stats[0]);
}

fn resolve_err(config: &HandSweepConfig) -> String {
    let root = tempfile::tempdir().unwrap();
    match prepare_hand(config, root.path()) {
        Ok(_) => panic!("config accepted"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn bad_initial_explorations_are_rejected_naming_what_is_wrong() {
    let mut c = small_config();
    c.initial = (0..31).map(|k| f64::from(k) * 12.0).collect();
    let e = resolve_err(&c);
    assert!(
        e.contains("`initial`")
            && e.contains("31 values of `orientation`")
            && e.contains("only 30"),
        "{e}"
    );
    c.initial = vec![0.0, 400.0];
    let e = resolve_err(&c);
    assert!(
        e.contains("cannot reach orientation 400 deg") && e.contains("[0, 360]"),
        "{e}"
    );
    c.initial = vec![-12.0];
    let e = resolve_err(&c);
    assert!(e.contains("cannot reach orientation -12 deg"), "{e}");
    c.initial = vec![5.0];
    let e = resolve_err(&c);
    assert!(
        e.contains("5 deg is not one of the data set's values of `orientation`"),
        "{e}"
    );
    c.initial = vec![24.0, 24.0];
    let e = resolve_err(&c);
    assert!(e.contains("twice"), "{e}");
    // A live hand whose wrist stops at 180 degrees cannot reach 240 degrees.
    let mut c = small_config();
    c.live.options_mut().simulator = Some(HandSimParams {
        wrist_max_deg: 180.0,
        ..HandSimParams::default()
    });
    let e = resolve_err(&c);
    assert!(e.contains("cannot reach orientation 192 deg"), "{e}");
    // Other values name their field.
    let mut c = small_config();
    c.max_contacts = 2;
    assert!(resolve_err(&c).contains("max_contacts"));
    let mut c = small_config();
    c.theta = vec![0.5, 1.5];
    assert!(resolve_err(&c).contains("`theta`"));
    let mut c = small_config();
    c.policies = vec![HandPolicy::Random, HandPolicy::Random];
    assert!(resolve_err(&c).contains("twice"));
    let mut c = small_config();
    c.info_gain.training_rows = false;
    c.info_gain.resimulated = Some(0);
    assert!(resolve_err(&c).contains("info_gain"));
}

#[test]
fn a_model_and_test_data_with_different_objects_are_rejected() {
    // The live hand holds a green ball where the model has the yellow one.
    let mut c = small_config();
    let mut sim = HandSimParams::default();
    sim.objects[3].label = "green ball".into();
    c.live.options_mut().simulator = Some(sim.clone());
    let e = resolve_err(&c);
    assert!(
        e.contains("different object set")
            && e.contains("\"yellow ball\"")
            && e.contains("\"green ball\""),
        "{e}"
    );
    // The same at the environment seam, and for a replayed test split.
    let root = tempfile::tempdir().unwrap();
    let prepared = prepare_hand(&small_config(), root.path()).unwrap();
    let model = &prepared.model;
    let labels: Vec<String> = sim.objects.iter().map(|o| o.label.clone()).collect();
    let hand = abp_sim::HandSim::new(&sim, 1).unwrap();
    let e = LiveHandEnvironment::new(hand, model, &labels)
        .unwrap_err()
        .to_string();
    assert!(e.contains("object 4") && e.contains("green ball"), "{e}");
    let space = &prepared.dataset.space;
    let mut identity = space.identity().clone();
    identity.labels.pop();
    let fewer = ClassSpace::new(space.location().axes().to_vec(), identity).unwrap();
    let e = ReplaySplit::new(
        model,
        &fewer,
        std::sync::Arc::new(prepared.dataset.test.clone()),
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("\"white box\"") && e.contains("test data"),
        "{e}"
    );
}

#[test]
fn the_per_object_model_scores_every_orientation_alike() {
    let root = tempfile::tempdir().unwrap();
    let prepared = prepare_hand(&small_config(), root.path()).unwrap();
    let space = &prepared.dataset.space;
    let params = abp_model::HistogramParams::default();
    let pooled = HandModel::train(
        space,
        &prepared.dataset.train,
        &params,
        ObjectModel::PerObject,
    )
    .unwrap();
    assert_eq!(pooled.scratch_len(), 6);
    let joint = HandModel::train(
        space,
        &prepared.dataset.train,
        &params,
        ObjectModel::PerOrientation,
    )
    .unwrap();
    assert_eq!(joint.scratch_len(), 180);
    // The pooled model ignores the orientation index; the joint one does not.
    let c = prepared.dataset.test.contact(0);
    let (mut s, mut a, mut b) = (vec![0.0; 6], vec![0.0; 6], vec![0.0; 6]);
    pooled.object_log_lik_into(c, 0, &mut s, &mut a).unwrap();
    pooled.object_log_lik_into(c, 7, &mut s, &mut b).unwrap();
    let mut s = vec![0.0; 180];
    assert_eq!(a, b);
    joint.object_log_lik_into(c, 0, &mut s, &mut a).unwrap();
    joint.object_log_lik_into(c, 7, &mut s, &mut b).unwrap();
    assert_ne!(a, b);
    assert!(joint.object_log_lik_into(c, 30, &mut s, &mut a).is_err());
}
