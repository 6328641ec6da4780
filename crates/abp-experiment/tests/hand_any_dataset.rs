//! The hand experiment on a data set no shipped simulator matches (the real
//! palpation data): the live environment is off by default, an explicit one is
//! an error naming `live`, and the replay runs with the dataset's action axis.

use std::path::{Path, PathBuf};

use abp_experiment::Silent;
use abp_experiment::config::DatasetSource;
use abp_experiment::hand::{HandSweepConfig, LiveSetting, prepare_hand, run_hand_sweep};
use abp_experiment::solid::SweepOptions;

fn palpation() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../datasets/palpation-phantom-2")
}

fn config() -> HandSweepConfig {
    let mut c = HandSweepConfig {
        dataset: DatasetSource::Dir(palpation()),
        theta: vec![0.5, 0.9],
        initial: vec![0.0, 21.0],
        max_contacts: 64,
        ..HandSweepConfig::default()
    };
    c.simulated.trials = 60;
    c
}

#[test]
fn hand_runs_on_palpation_data_without_a_live_environment() {
    let root = tempfile::tempdir().unwrap();
    let prepared = prepare_hand(&config(), root.path()).unwrap();
    assert!(
        prepared.config.live_simulator.is_none(),
        "no simulator matches"
    );
    assert_eq!(prepared.config.initial, vec![0, 21]);
    assert_eq!(prepared.config.info_gain.resimulated, Some(0));
    let out = root.path().join("out");
    let options = SweepOptions {
        out: out.clone(),
        resume: false,
        force: false,
        shard: None,
        threads: Some(1),
        git_revision: None,
        datasets_root: root.path().to_path_buf(),
    };
    run_hand_sweep(&config(), &options, &Silent).unwrap();
    let csv = std::fs::read_to_string(out.join("results.csv")).unwrap();
    assert!(csv.starts_with(
        "environment,policy,theta,trials,mean_contacts,se_contacts,mean_err,se_err,capped\n"
    ));
    assert!(!csv.contains("\nlive,"), "no live rows");
    assert_eq!(
        csv.lines().filter(|l| l.starts_with("simulated,")).count(),
        3 * 2
    );
    let report = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(
        report.contains("axis `action` (index)"),
        "report names the axis"
    );
    assert!(!report.contains("live: intrinsic"), "no live checks");
}

#[test]
fn an_explicit_live_environment_or_bad_initial_on_palpation_data_names_the_field() {
    let root = tempfile::tempdir().unwrap();
    let err = |c: &HandSweepConfig| prepare_hand(c, root.path()).unwrap_err().to_string();
    let mut c = config();
    c.live.options_mut().repeats = 2;
    let e = err(&c);
    assert!(e.contains("`live`") && e.contains("index"), "{e}");
    let mut c = config();
    c.live = LiveSetting::Off;
    c.info_gain.resimulated = Some(2);
    assert!(err(&c).contains("info_gain.resimulated"));
    let mut c = config();
    c.initial = vec![120.0];
    let e = err(&c);
    assert!(
        e.contains("`initial`") && e.contains("120 index") && e.contains("action"),
        "{e}"
    );
}
