//! The SOLID sweep driver: output folder, resume, shards and merge, config errors.

use std::fs;
use std::path::Path;

use abp_experiment::config::{DatasetSource, SolidSweepConfig, SweepFile};
use abp_experiment::output::Shard;
use abp_experiment::solid::{SweepOptions, merge_solid, run_solid_sweep};
use abp_experiment::{ExperimentError, Silent};

fn config(dataset: &Path) -> SolidSweepConfig {
    SolidSweepConfig {
        dataset: DatasetSource::Dir(dataset.to_path_buf()),
        theta_id: Some(vec![0.5, 0.9]),
        theta_loc: Some(vec![1.0, 0.5, 0.0]),
        sigma: Some(vec![1.0]),
        fixation: Some(vec![4.0, 1.0]),
        trials: Some(120),
        seed: Some(3),
        max_contacts: Some(30),
        trajectories: Some(4),
        ..SolidSweepConfig::default()
    }
}

fn options(out: &Path) -> SweepOptions {
    crate::common::solid_options(out)
}

fn dataset(dir: &Path) {
    crate::common::write(
        &crate::common::synthetic(&[(8, 1.0), (4, 0.5)], 3, 5, 9),
        dir,
    );
}

#[test]
fn a_sweep_writes_every_output_and_resumes() {
    let tmp = tempfile::tempdir().unwrap();
    let data = tmp.path().join("data");
    dataset(&data);
    let out = tmp.path().join("out");
    let first = run_solid_sweep(&config(&data), &options(&out), &Silent).unwrap();
    for f in [
        "manifest.ron",
        "results.csv",
        "fig5.svg",
        "fig6.svg",
        "fig7.svg",
        "report.html",
    ] {
        assert!(out.join(f).exists(), "{f} missing");
    }
    assert!(
        !out.join("per_location.csv").exists(),
        "per_location.csv is written only when asked"
    );
    let csv = fs::read_to_string(out.join("results.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert_eq!(
        header,
        "theta_id,theta_loc,sigma,policy,trials,mean_taps,se_taps,mean_err_id,se_err_id,capped,mean_err_x,se_err_x,mean_err_y,se_err_y"
    );
    // 4 steering configurations x 2 thresholds.
    assert_eq!(csv.lines().count(), 1 + 8);
    assert_eq!(first.checks.len(), 4);
    // Without --resume the folder is refused; with it nothing is rerun and the results are the same.
    let err = run_solid_sweep(&config(&data), &options(&out), &Silent).unwrap_err();
    assert!(matches!(err, ExperimentError::OutputTaken { .. }), "{err}");
    let mut resume = options(&out);
    resume.resume = true;
    // Removing one configuration's file makes resume rerun exactly that one.
    fs::remove_file(out.join("configs/0001.ron")).unwrap();
    let again = run_solid_sweep(&config(&data), &resume, &Silent).unwrap();
    assert_eq!(again.results, first.results);
    assert_eq!(fs::read_to_string(out.join("results.csv")).unwrap(), csv);
    // A different sweep in the same folder is refused even with --resume.
    let mut other = config(&data);
    other.seed = Some(4);
    let err = run_solid_sweep(&other, &resume, &Silent).unwrap_err();
    assert!(err.to_string().contains("differs"), "{err}");
}

#[test]
fn shards_merge_into_the_unsharded_result() {
    let tmp = tempfile::tempdir().unwrap();
    let data = tmp.path().join("data");
    dataset(&data);
    // per_location.csv, asked for, is recorded in each shard's manifest and written by merge.
    let config = |data: &Path| SolidSweepConfig {
        per_location: Some(true),
        ..config(data)
    };
    let whole =
        run_solid_sweep(&config(&data), &options(&tmp.path().join("whole")), &Silent).unwrap();
    let mut dirs = Vec::new();
    for i in 0..3 {
        let dir = tmp.path().join(format!("shard{i}"));
        let mut o = options(&dir);
        o.shard = Some(Shard { index: i, count: 3 });
        o.threads = Some(1 + i);
        let part = run_solid_sweep(&config(&data), &o, &Silent).unwrap();
        assert!(part.results.is_empty());
        dirs.push(dir);
    }
    let merged = merge_solid(&dirs, &tmp.path().join("merged"), false).unwrap();
    assert_eq!(merged.results, whole.results);
    for f in ["results.csv", "per_location.csv"] {
        assert_eq!(
            fs::read(tmp.path().join("merged").join(f)).unwrap(),
            fs::read(tmp.path().join("whole").join(f)).unwrap(),
            "{f}"
        );
    }
    // A missing shard is an error naming the configuration.
    let err = merge_solid(&dirs[..2], &tmp.path().join("bad"), false).unwrap_err();
    assert!(err.to_string().contains("configuration"), "{err}");
}

#[test]
fn bad_configs_are_rejected_with_the_field() {
    let tmp = tempfile::tempdir().unwrap();
    let data = tmp.path().join("data");
    dataset(&data);
    let cases: Vec<(SolidSweepConfig, &str)> = vec![
        (
            SolidSweepConfig {
                theta_id: Some(vec![]),
                ..config(&data)
            },
            "theta_id",
        ),
        (
            SolidSweepConfig {
                theta_id: Some(vec![1.5]),
                ..config(&data)
            },
            "theta_id",
        ),
        (
            SolidSweepConfig {
                theta_loc: Some(vec![-0.1]),
                ..config(&data)
            },
            "theta_loc",
        ),
        (
            SolidSweepConfig {
                sigma: Some(vec![f64::NAN]),
                ..config(&data)
            },
            "sigma",
        ),
        (
            SolidSweepConfig {
                fixation: Some(vec![40.0, 1.0]),
                ..config(&data)
            },
            "fixation",
        ),
        (
            SolidSweepConfig {
                fixation: Some(vec![4.0]),
                ..config(&data)
            },
            "fixation",
        ),
        (
            SolidSweepConfig {
                trials: Some(0),
                ..config(&data)
            },
            "trials",
        ),
    ];
    for (i, (c, field)) in cases.into_iter().enumerate() {
        let err =
            run_solid_sweep(&c, &options(&tmp.path().join(format!("o{i}"))), &Silent).unwrap_err();
        assert!(err.to_string().contains(field), "case {i}: {err}");
        assert!(
            !tmp.path()
                .join(format!("o{i}"))
                .join("manifest.ron")
                .exists(),
            "nothing written for a bad config"
        );
    }
    let err =
        SweepFile::from_ron("Solid(theta_id: [0.5], colour: 1)", Path::new("x.ron")).unwrap_err();
    assert!(
        err.to_string().contains("x.ron") && err.to_string().contains("colour"),
        "{err}"
    );
    assert!(matches!(
        SweepFile::from_ron("Solid(trials: 10)", Path::new("x.ron")).unwrap(),
        SweepFile::Solid(_)
    ));
}

#[test]
fn a_dataset_without_location_axes_runs_as_a_passive_identity_task() {
    let tmp = tempfile::tempdir().unwrap();
    let data = tmp.path().join("data");
    crate::common::write(&crate::common::synthetic(&[], 3, 20, 4), &data);
    let c = SolidSweepConfig {
        dataset: DatasetSource::Dir(data.clone()),
        theta_id: Some(vec![0.5, 0.9]),
        trials: Some(100),
        ..SolidSweepConfig::default()
    };
    let out = run_solid_sweep(&c, &options(&tmp.path().join("o")), &Silent).unwrap();
    assert_eq!(out.results.len(), 1);
    assert_eq!(out.results[0].steering.policy_name(), "passive");
    let with_fixation = SolidSweepConfig {
        fixation: Some(vec![1.0]),
        ..c
    };
    let err =
        run_solid_sweep(&with_fixation, &options(&tmp.path().join("o2")), &Silent).unwrap_err();
    assert!(
        err.to_string().contains("fixation") && err.to_string().contains("no"),
        "{err}"
    );
}

#[test]
fn a_test_split_missing_a_class_is_rejected() {
    let tmp = tempfile::tempdir().unwrap();
    let data = tmp.path().join("data");
    let mut d = crate::common::synthetic(&[(3, 1.0)], 2, 4, 4);
    // Keep only test contacts of classes other than joint class 0.
    let keep: Vec<usize> = (0..d.test.len())
        .filter(|&t| d.test.class(t).0 != 0)
        .collect();
    let mut test = abp_core::ContactSet::empty(d.test.samples(), d.test.channels());
    for t in keep {
        test.push(d.test.contact(t), d.test.class(t)).unwrap();
    }
    d.test = test;
    crate::common::write(&d, &data);
    let c = SolidSweepConfig {
        dataset: DatasetSource::Dir(data),
        trials: Some(10),
        fixation: Some(vec![1.0]),
        ..SolidSweepConfig::default()
    };
    let err = run_solid_sweep(&c, &options(&tmp.path().join("o")), &Silent).unwrap_err();
    assert!(
        matches!(err, ExperimentError::MissingClasses { count: 1, .. }),
        "{err}"
    );
}
