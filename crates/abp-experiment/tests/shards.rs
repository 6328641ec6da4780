//! The one sweep runner on the RL and hand sweeps: any shard split merges into
//! the unsharded run's files, and a run killed in the middle of a part resumes
//! into the same files, computing only what was not finished.

use std::fs;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::sync::atomic::Ordering;

use crate::common::count::Count;
use abp_experiment::hand::{merge_hand, run_hand_sweep};
use abp_experiment::output::Shard;
use abp_experiment::rl::{RiskRatios, RlSweepConfig, merge_rl, run_rl_sweep};
use abp_experiment::runner::SweepOptions;
use abp_experiment::{ExperimentError, Silent, SweepObserver};

fn options(out: &Path, datasets_root: &Path, threads: usize) -> SweepOptions {
    SweepOptions {
        out: out.to_path_buf(),
        resume: false,
        force: false,
        shard: None,
        threads: Some(threads),
        git_revision: None,
        datasets_root: datasets_root.to_path_buf(),
    }
}

fn sharded(o: &SweepOptions, index: usize, count: usize) -> SweepOptions {
    SweepOptions {
        shard: Some(Shard { index, count }),
        threads: Some(1 + index % 2),
        ..o.clone()
    }
}

/// The CSV files of a folder, by name.
fn csvs(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut files: Vec<(String, Vec<u8>)> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "csv"))
        .map(|p| {
            let bytes = fs::read(&p).unwrap();
            (p.file_name().unwrap().to_string_lossy().into_owned(), bytes)
        })
        .collect();
    files.sort();
    files
}

fn assert_same_csvs(a: &Path, b: &Path) {
    let (x, y) = (csvs(a), csvs(b));
    assert!(!x.is_empty(), "no CSV in {}", a.display());
    assert_eq!(
        x.iter().map(|f| &f.0).collect::<Vec<_>>(),
        y.iter().map(|f| &f.0).collect::<Vec<_>>()
    );
    for ((name, l), (_, r)) in x.iter().zip(&y) {
        assert!(
            l == r,
            "{name} differs between {} and {}",
            a.display(),
            b.display()
        );
    }
}

/// Panics when part `at` starts: a run killed in the middle of that part.
struct KillAt(usize);

impl SweepObserver for KillAt {
    fn started(&self, index: usize, _: &str) {
        assert_ne!(index, self.0, "killed at part {index}");
    }
}

fn rl_config(data: &Path) -> RlSweepConfig {
    let mut c = crate::rl::small_config(data);
    c.brute_force.episodes = 60;
    c.learning_run.trials = 80;
    c.risk_sweep.ratios = RiskRatios::List(vec![0.05, 0.3]);
    c.risk_sweep.trials = 80;
    c.risk_sweep.repeats = 2;
    c.comparison.trials = 80;
    c.comparison.repeats = 1;
    c.comparison.regret_every = 40;
    c.final_window = 20;
    c
}

#[test]
fn rl_shards_merge_into_the_unsharded_run_and_a_killed_run_resumes() {
    let data = crate::rl::dataset();
    let tmp = tempfile::tempdir().unwrap();
    let config = rl_config(data.path());
    let base = options(&tmp.path().join("whole"), tmp.path(), 2);
    let whole = run_rl_sweep(&config, &base, &Silent).unwrap();
    for count in [2, 3] {
        let dirs: Vec<PathBuf> = (0..count)
            .map(|i| tmp.path().join(format!("rl-{i}of{count}")))
            .collect();
        for (i, dir) in dirs.iter().enumerate() {
            let o = SweepOptions {
                out: dir.clone(),
                ..sharded(&base, i, count)
            };
            let part = run_rl_sweep(&config, &o, &Silent).unwrap();
            assert!(part.results.is_none() && part.checks.is_empty());
        }
        let out = tmp.path().join(format!("rl-merged{count}"));
        let merged = merge_rl(&dirs, &out, false).unwrap();
        assert_eq!(merged.results, whole.results);
        assert_same_csvs(&out, base.out.as_path());
        // A missing shard is an error naming a part it would hold.
        let e = merge_rl(&dirs[1..], &tmp.path().join("bad"), false).unwrap_err();
        assert!(matches!(e, ExperimentError::Merge { .. }), "{e}");
        assert!(e.to_string().contains("none of the shard folders"), "{e}");
    }

    // Killed when the learning run (part 1) starts: the shared brute-force map
    // and its first half are written, nothing else; resume runs the rest only.
    let killed = SweepOptions {
        out: tmp.path().join("killed"),
        ..base.clone()
    };
    let run = catch_unwind(AssertUnwindSafe(|| {
        run_rl_sweep(&config, &killed, &KillAt(1))
    }));
    assert!(run.is_err(), "the run was not killed");
    let parts = killed.out.join("parts");
    assert!(parts.join("brute_force.ron").is_file());
    assert!(!parts.join("learning_run.ron").exists());
    let count = Count::default();
    let resume = SweepOptions {
        resume: true,
        ..killed.clone()
    };
    let resumed = run_rl_sweep(&config, &resume, &count).unwrap();
    // The learning run, 2 risk blocks and 2 comparison blocks; the map is skipped.
    assert_eq!(count.started.load(Ordering::SeqCst), 5);
    assert_eq!(resumed.skipped, 1);
    assert_eq!(resumed.results, whole.results);
    assert_same_csvs(&killed.out, &base.out);
}

#[test]
fn hand_shards_merge_into_the_unsharded_run_and_a_killed_run_resumes() {
    let tmp = tempfile::tempdir().unwrap();
    let mut config = crate::hand::small_config();
    config.simulated.trials = 40;
    config.live.options_mut().repeats = 1;
    let base = options(&tmp.path().join("whole"), tmp.path(), 2);
    let whole = run_hand_sweep(&config, &base, &Silent).unwrap();
    let n_parts = fs::read_dir(base.out.join("parts")).unwrap().count();
    for count in [2, 5] {
        let dirs: Vec<PathBuf> = (0..count)
            .map(|i| tmp.path().join(format!("hand-{i}of{count}")))
            .collect();
        for (i, dir) in dirs.iter().enumerate() {
            let o = SweepOptions {
                out: dir.clone(),
                ..sharded(&base, i, count)
            };
            let part = run_hand_sweep(&config, &o, &Silent).unwrap();
            assert!(part.results.is_none() && part.checks.is_empty());
            let held = fs::read_dir(dir.join("parts")).unwrap().count();
            assert!(
                held < n_parts,
                "shard {i}/{count} holds {held} of {n_parts} parts"
            );
        }
        let out = tmp.path().join(format!("hand-merged{count}"));
        let merged = merge_hand(&dirs, &out, false).unwrap();
        assert_eq!(merged.results, whole.results);
        assert_same_csvs(&out, &base.out);
    }
    // Shards of another sweep do not merge.
    let mut other = config.clone();
    other.seed = 77;
    let o = SweepOptions {
        out: tmp.path().join("other"),
        ..sharded(&base, 1, 2)
    };
    run_hand_sweep(&other, &o, &Silent).unwrap();
    let e = merge_hand(
        &[tmp.path().join("hand-0of2"), o.out.clone()],
        &tmp.path().join("mixed"),
        false,
    )
    .unwrap_err();
    assert!(
        e.to_string().contains("not a shard of the same sweep"),
        "{e}"
    );

    // Killed when part 3 starts (parts run one after the other): parts 0-2 are
    // written; resume computes the others only.
    let killed = SweepOptions {
        out: tmp.path().join("killed"),
        ..base.clone()
    };
    let run = catch_unwind(AssertUnwindSafe(|| {
        run_hand_sweep(&config, &killed, &KillAt(3))
    }));
    assert!(run.is_err(), "the run was not killed");
    assert_eq!(fs::read_dir(killed.out.join("parts")).unwrap().count(), 3);
    let count = Count::default();
    let resume = SweepOptions {
        resume: true,
        ..killed.clone()
    };
    let resumed = run_hand_sweep(&config, &resume, &count).unwrap();
    assert_eq!(count.started.load(Ordering::SeqCst), n_parts - 3);
    assert_eq!(resumed.skipped, 3);
    assert_eq!(resumed.results, whole.results);
    assert_same_csvs(&killed.out, &base.out);
}
