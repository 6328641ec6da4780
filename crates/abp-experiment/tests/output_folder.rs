//! Issue 15: an output folder belongs to one run; two writers cannot both
//! write; every numeric flag is checked before anything is written; extreme
//! values give a clear error, never a panic, abort or NaN.

use std::fs;
use std::path::Path;
use std::sync::{Arc, Barrier};

use abp_experiment::config::{DatasetSource, SolidSweepConfig};
use abp_experiment::output::Shard;
use abp_experiment::solid::{SweepOptions, merge_solid, run_solid_sweep};
use abp_experiment::{ExperimentError, Silent};
use abp_model::HistogramParams;

fn config(dataset: &Path, seed: u64) -> SolidSweepConfig {
    SolidSweepConfig {
        dataset: DatasetSource::Dir(dataset.to_path_buf()),
        theta_id: Some(vec![0.5, 0.9]),
        theta_loc: Some(vec![1.0, 0.0]),
        sigma: Some(vec![]),
        fixation: Some(vec![4.0, 1.0]),
        trials: Some(40),
        seed: Some(seed),
        max_contacts: Some(20),
        trajectories: Some(2),
        ..SolidSweepConfig::default()
    }
}

fn options(out: &Path) -> SweepOptions {
    SweepOptions {
        out: out.to_path_buf(),
        resume: false,
        force: false,
        shard: None,
        threads: Some(1),
        git_revision: None,
        datasets_root: out.with_extension("unused-datasets"),
    }
}

fn dataset(dir: &Path) {
    crate::common::write(
        &crate::common::synthetic(&[(8, 1.0), (4, 0.5)], 3, 5, 9),
        dir,
    );
}

#[test]
fn two_writers_at_once_give_exactly_one_refusal() {
    let tmp = tempfile::tempdir().unwrap();
    let data = tmp.path().join("data");
    dataset(&data);
    let out = tmp.path().join("out");
    let barrier = Arc::new(Barrier::new(2));
    let handles: Vec<_> = [1u64, 2]
        .into_iter()
        .map(|seed| {
            let (data, out, barrier) = (data.clone(), out.clone(), Arc::clone(&barrier));
            std::thread::spawn(move || {
                barrier.wait();
                run_solid_sweep(&config(&data, seed), &options(&out), &Silent).map(|_| seed)
            })
        })
        .collect();
    let results: Vec<_> = handles.into_iter().map(|h| h.join().unwrap()).collect();
    let ok: Vec<u64> = results
        .iter()
        .filter_map(|r| r.as_ref().ok().copied())
        .collect();
    assert_eq!(ok.len(), 1, "{results:?}");
    let err = results.iter().find_map(|r| r.as_ref().err()).unwrap();
    // The loser either found the lock held, or (started later) the winner's finished sweep.
    assert!(
        matches!(
            err,
            ExperimentError::OutputLocked { .. } | ExperimentError::OutputTaken { .. }
        ),
        "{err}"
    );
    // The folder holds the winner's run only: rerunning it with --resume computes nothing.
    let mut resume = options(&out);
    resume.resume = true;
    let again = run_solid_sweep(&config(&data, ok[0]), &resume, &Silent).unwrap();
    let fresh = run_solid_sweep(
        &config(&data, ok[0]),
        &options(&tmp.path().join("f")),
        &Silent,
    )
    .unwrap();
    assert_eq!(again.results, fresh.results);
    assert_eq!(
        fs::read(out.join("results.csv")).unwrap(),
        fs::read(tmp.path().join("f/results.csv")).unwrap()
    );
}

#[test]
fn foreign_content_is_refused_saying_what_is_there_and_force_moves_it_aside() {
    let tmp = tempfile::tempdir().unwrap();
    let data = tmp.path().join("data");
    dataset(&data);
    // A user's own folder without a manifest.
    let out = tmp.path().join("mine");
    fs::create_dir_all(out.join("configs")).unwrap();
    fs::write(out.join("results.csv"), "my own results").unwrap();
    let err = run_solid_sweep(&config(&data, 1), &options(&out), &Silent).unwrap_err();
    let text = err.to_string();
    assert!(
        text.contains("mine") && text.contains("results.csv") && text.contains("--force"),
        "{text}"
    );
    assert_eq!(
        fs::read_to_string(out.join("results.csv")).unwrap(),
        "my own results"
    );
    let mut force = options(&out);
    force.force = true;
    run_solid_sweep(&config(&data, 1), &force, &Silent).unwrap();
    assert_eq!(
        fs::read_to_string(tmp.path().join("mine.old-1/results.csv")).unwrap(),
        "my own results"
    );
    assert!(out.join("manifest.ron").is_file());

    // A dataset folder is not taken for a sweep (nor a sweep for a dataset).
    let err = run_solid_sweep(&config(&data, 1), &options(&data), &Silent).unwrap_err();
    assert!(err.to_string().contains("holds a dataset"), "{err}");
    let err = abp_experiment::output::claim_dataset_output(&out, false).unwrap_err();
    assert!(err.to_string().contains("holds a solid sweep"), "{err}");

    // Another sweep of the same kind names the differing field, even with --resume.
    let mut resume = options(&out);
    resume.resume = true;
    let mut other = config(&data, 1);
    other.trials = Some(30);
    let err = run_solid_sweep(&other, &resume, &Silent).unwrap_err();
    assert!(
        err.to_string()
            .contains("config field `trials` differs: 40 there, 30 here"),
        "{err}"
    );
    // A manifest-less folder holding part files of another run is not resumed.
    fs::remove_file(out.join("manifest.ron")).unwrap();
    let err = run_solid_sweep(&other, &resume, &Silent).unwrap_err();
    assert!(err.to_string().contains("no manifest.ron"), "{err}");
}

#[test]
fn a_part_file_of_another_run_is_refused_on_resume() {
    let tmp = tempfile::tempdir().unwrap();
    let data = tmp.path().join("data");
    dataset(&data);
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    run_solid_sweep(&config(&data, 1), &options(&a), &Silent).unwrap();
    run_solid_sweep(&config(&data, 2), &options(&b), &Silent).unwrap();
    fs::copy(b.join("configs/0001.ron"), a.join("configs/0001.ron")).unwrap();
    let mut resume = options(&a);
    resume.resume = true;
    let err = run_solid_sweep(&config(&data, 1), &resume, &Silent).unwrap_err();
    assert!(
        matches!(err, ExperimentError::ForeignPart { .. }) && err.to_string().contains("0001.ron"),
        "{err}"
    );
}

#[test]
fn merge_refuses_an_unrelated_finished_sweep_unless_forced() {
    let tmp = tempfile::tempdir().unwrap();
    let data = tmp.path().join("data");
    dataset(&data);
    let mut dirs = Vec::new();
    for i in 0..2 {
        let dir = tmp.path().join(format!("shard{i}"));
        let mut o = options(&dir);
        o.shard = Some(Shard { index: i, count: 2 });
        run_solid_sweep(&config(&data, 1), &o, &Silent).unwrap();
        dirs.push(dir);
    }
    let unrelated = tmp.path().join("unrelated");
    run_solid_sweep(&config(&data, 9), &options(&unrelated), &Silent).unwrap();
    let before = fs::read(unrelated.join("results.csv")).unwrap();
    let err = merge_solid(&dirs, &unrelated, false).unwrap_err();
    assert!(
        err.to_string().contains("config field `seed` differs"),
        "{err}"
    );
    assert_eq!(fs::read(unrelated.join("results.csv")).unwrap(), before);
    // Merging into a shard folder, or merging a non-shard, is refused too.
    assert!(merge_solid(&dirs, &dirs[0], false).is_err());
    let err = merge_solid(
        &[dirs[0].clone(), data.clone()],
        &tmp.path().join("m"),
        false,
    )
    .unwrap_err();
    assert!(err.to_string().contains("holds a dataset"), "{err}");
    merge_solid(&dirs, &unrelated, true).unwrap();
    assert_eq!(
        fs::read(tmp.path().join("unrelated.old-1/results.csv")).unwrap(),
        before
    );
    // Merging again into the merged folder is the same run: accepted.
    merge_solid(&dirs, &unrelated, false).unwrap();
}

#[test]
fn numeric_flags_out_of_range_are_refused_before_anything_is_written() {
    let tmp = tempfile::tempdir().unwrap();
    let data = tmp.path().join("data");
    dataset(&data);
    let model = |bins: usize, epsilon: f64| HistogramParams {
        bins,
        epsilon,
        ..HistogramParams::default()
    };
    let cases: Vec<(SolidSweepConfig, Option<usize>, &str)> = vec![
        (config(&data, 1), Some(0), "threads"),
        (config(&data, 1), Some(100_000), "threads"),
        (
            SolidSweepConfig {
                trials: Some(usize::MAX),
                ..config(&data, 1)
            },
            None,
            "trials",
        ),
        (
            SolidSweepConfig {
                trials: Some(1_000_000_000_000),
                ..config(&data, 1)
            },
            None,
            "trials",
        ),
        (
            SolidSweepConfig {
                trials: Some(90_000_000),
                ..config(&data, 1)
            },
            None,
            "GiB",
        ),
        (
            SolidSweepConfig {
                trajectories: Some(41),
                ..config(&data, 1)
            },
            None,
            "trajectories",
        ),
        (
            SolidSweepConfig {
                max_contacts: Some(u32::MAX),
                ..config(&data, 1)
            },
            None,
            "max_contacts",
        ),
        (
            SolidSweepConfig {
                model: model(usize::MAX, 1e-16),
                ..config(&data, 1)
            },
            None,
            "bins",
        ),
        (
            SolidSweepConfig {
                model: model(4_611_686_018_427_387_904, 1e-16),
                ..config(&data, 1)
            },
            None,
            "bins",
        ),
        (
            SolidSweepConfig {
                model: model(1_000_001, 1e-16),
                ..config(&data, 1)
            },
            None,
            "bins",
        ),
        (
            SolidSweepConfig {
                model: model(100, 1e308),
                ..config(&data, 1)
            },
            None,
            "epsilon",
        ),
        (
            SolidSweepConfig {
                model: model(100, 1e-320),
                ..config(&data, 1)
            },
            None,
            "epsilon",
        ),
    ];
    for (i, (c, threads, field)) in cases.into_iter().enumerate() {
        let out = tmp.path().join(format!("o{i}"));
        let mut o = options(&out);
        o.threads = threads.or(o.threads);
        let err = run_solid_sweep(&c, &o, &Silent).unwrap_err();
        assert!(err.to_string().contains(field), "case {i}: {err}");
        assert!(!out.exists(), "case {i}: the folder was created");
    }
}

mod flags {
    use super::*;
    use proptest::prelude::*;

    fn count() -> impl Strategy<Value = usize> {
        prop_oneof![
            3 => 0usize..30,
            1 => Just(usize::MAX),
            1 => Just(1usize << 62),
            1 => 1_000_000_000usize..1_000_000_000_000,
        ]
    }

    fn float() -> impl Strategy<Value = f64> {
        prop_oneof![
            Just(1e-16),
            Just(1e-3),
            Just(0.0),
            Just(-1.0),
            Just(1e308),
            Just(1e-320),
            Just(f64::NAN),
            Just(f64::INFINITY),
            1e-12f64..1e5,
        ]
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 24, .. ProptestConfig::default() })]
        /// Any numeric flag value gives a clear error or a finished run, never a
        /// panic (a panic fails the test), and a refusal writes nothing.
        #[test]
        fn any_numeric_flags_give_a_clear_error_or_success(
            trials in count(),
            trajectories in count(),
            max_contacts in prop_oneof![0u32..40, Just(u32::MAX)],
            bins in prop_oneof![0usize..200, Just(usize::MAX), Just(1usize << 62)],
            epsilon in float(),
            threads in prop_oneof![0usize..4, Just(100_000usize), Just(usize::MAX)],
            seed in any::<u64>(),
        ) {
            let tmp = tempfile::tempdir().unwrap();
            let data = tmp.path().join("data");
            dataset(&data);
            let c = SolidSweepConfig {
                trials: Some(trials),
                trajectories: Some(trajectories),
                max_contacts: Some(max_contacts),
                model: HistogramParams { bins, epsilon, ..HistogramParams::default() },
                ..config(&data, seed)
            };
            let out = tmp.path().join("out");
            let mut o = options(&out);
            o.threads = Some(threads);
            match run_solid_sweep(&c, &o, &Silent) {
                Ok(r) => {
                    for s in r.results.iter().flat_map(|r| &r.overall) {
                        prop_assert!(s.taps.mean().is_finite() && s.err_id.mean().is_finite());
                    }
                }
                Err(e) => {
                    prop_assert!(!e.to_string().is_empty());
                    prop_assert!(!out.exists(), "{e}");
                }
            }
        }
    }
}
