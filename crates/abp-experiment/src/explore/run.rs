//! Running the exploration experiment: preparation, the Monte Carlo, calibration,
//! and the output folder (manifest, CSVs, figures, report).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::calibration::{Calibration, calibrations};
use super::checks::checks;
use super::figures::{draw, results_csv};
use super::setup::{PerAction, dataset_dir, prepare};
use super::trials::{ExploreRow, monte_carlo};
use super::{ExploreConfig, ExploreSplit};
use crate::Result;
use crate::output::{
    ClaimMode, OutputDir, OutputLock, RunIdentity, SweepIdentity, claim_output, write_atomic,
    write_ron,
};
use crate::report::{Check, Report};

/// The `kind` an exploration sweep's `manifest.ron` records.
const KIND: &str = "explore";

/// `manifest.ron` of an exploration sweep folder: the run identity (kind,
/// configuration, dataset checksum), so a rerun of the same run into its own
/// folder is recognised and another run is refused.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExploreManifest {
    /// Always `"explore"`.
    pub kind: String,
    /// The configuration (every field, resolved).
    pub config: ExploreConfig,
    /// Data set content checksum.
    pub dataset_checksum: String,
    /// Seconds of the Monte Carlo of the run that wrote the folder (not part of the identity).
    pub monte_carlo_s: Option<f64>,
}

impl SweepIdentity for ExploreManifest {
    fn identity(&self) -> Result<RunIdentity> {
        RunIdentity::new(&self.kind, &self.config, &self.dataset_checksum, None)
    }
}

fn manifest(config: &ExploreConfig, datasets_root: &Path) -> Result<ExploreManifest> {
    let dir = dataset_dir(&config.dataset, datasets_root)?;
    Ok(ExploreManifest {
        kind: KIND.into(),
        config: config.clone(),
        dataset_checksum: abp_data::checksum(&dir)?,
        monte_carlo_s: None,
    })
}

/// Claims `out` for the run of `config` (datasets under `datasets_root`): a new
/// or empty folder, or a folder holding **the same** run (its `manifest.ron`
/// records the same configuration and dataset checksum; the rerun rewrites it)
/// is accepted; anything else is refused with what is there, unless `force`
/// moves it aside. Returns the lock to hold while [`run_explore_in`] writes.
pub fn claim_explore_output(
    config: &ExploreConfig,
    datasets_root: &Path,
    out: &Path,
    force: bool,
) -> Result<OutputLock> {
    let m = manifest(config, datasets_root)?;
    let mode = ClaimMode {
        resume: true,
        force,
    };
    Ok(claim_output(&OutputDir::new(out), &m, mode)?.lock)
}

/// What a finished run returns.
#[derive(Debug, Clone)]
pub struct ExploreOutcome {
    /// Output folder.
    pub out: PathBuf,
    /// Results per policy and threshold.
    pub rows: Vec<ExploreRow>,
    /// Per-action accuracy.
    pub per_action: Vec<PerAction>,
    /// The best fixed action (index).
    pub best_fixed: usize,
    /// Calibration per information-gain policy.
    pub calibration: Vec<Calibration>,
    /// The checks.
    pub checks: Vec<Check>,
    /// Seconds of the Monte Carlo (every policy and threshold).
    pub monte_carlo_s: f64,
}

/// Runs the experiment with datasets under `datasets_root` and writes into `out`.
pub fn run_explore_in(
    config: &ExploreConfig,
    datasets_root: &Path,
    out: &Path,
) -> Result<ExploreOutcome> {
    let dir = dataset_dir(&config.dataset, datasets_root)?;
    let s = prepare(config, &dir)?;
    let start = Instant::now();
    let rows = monte_carlo(config, &s)?;
    let monte_carlo_s = start.elapsed().as_secs_f64();
    let cal = calibrations(config, &s)?;
    let checks = checks(&rows);
    let out_dir = OutputDir::new(out);
    out_dir.create()?;
    write_ron(
        &out_dir.manifest(),
        &ExploreManifest {
            monte_carlo_s: Some(monte_carlo_s),
            ..manifest(config, datasets_root)?
        },
    )?;
    write_atomic(&out_dir.file("results.csv"), &results_csv(&rows)?)?;
    let mut per = String::from("action,value,train_cv_accuracy,test_accuracy\n");
    for (a, p) in s.per_action.iter().enumerate() {
        let _ = writeln!(per, "{a},{},{},{}", p.value, p.train_cv, p.test);
    }
    write_atomic(&out_dir.file("per_action.csv"), per.as_bytes())?;
    let mut cal_csv = String::from("policy,bin,mean_predicted,mean_realised,contacts\n");
    for c in &cal {
        for (b, (p, r, n)) in c.bins.iter().enumerate() {
            let _ = writeln!(cal_csv, "{},{b},{p},{r},{n}", c.policy.name());
        }
    }
    write_atomic(&out_dir.file("calibration.csv"), cal_csv.as_bytes())?;
    let figs = draw(&out_dir, &s, &rows, &cal)?;
    let fixed = &s.per_action[s.best_fixed];
    let mut report = Report::new(
        "abp exploration on recorded data (paper 002 without a simulator)",
        &format!(
            "Data set {}: {} actions on axis `{}` ({}) x {} classes; belief over the classes only; \
             {} ({} trials per policy and threshold, true class drawn uniformly, \
             the same class sequence for every policy); initial exploration {:?} {}; cap {} contacts; \
             information-gain predictor: {} training rows; seed {}; Monte Carlo {:.2} s.",
            dir.display(),
            s.n_act,
            s.axis_name,
            s.axis_unit,
            s.n_id,
            match config.split {
                ExploreSplit::Shipped => "fitted on the training split, the test split replayed",
                ExploreSplit::TrainHalves =>
                    "split check without the test split: fitted on the first half of each class's training recordings, the second half replayed",
            },
            config.trials,
            s.initial
                .iter()
                .map(|&a| s.per_action[a].value)
                .collect::<Vec<_>>(),
            s.axis_unit,
            s.max_contacts,
            if s.held_out {
                "held-out (two-fold cross-validation of the training split)"
            } else {
                "in-sample (a class has fewer than two training contacts)"
            },
            config.seed,
            monte_carlo_s
        ),
    );
    report.heading("Checks");
    report.checks(&checks);
    report.paragraph(&format!(
        "Best fixed action (chosen on the training split by held-out single-contact accuracy): {} = {} {} \
         (training {:.3}, test {:.3}), repeated after the initial exploration: a non-adaptive baseline, not a check.",
        s.axis_name, fixed.value, s.axis_unit, fixed.train_cv, fixed.test
    ));
    report.paragraph(&format!(
        "info-gain-robust draws each action uniformly among the {} untaken actions of best expected gain ({}).",
        s.candidates,
        if s.candidates_by_rule {
            "set on the training split: the actions whose held-out single-contact accuracy is within 2 SE of the best's"
        } else {
            "set by the config's robust_candidates"
        }
    ));
    report.paragraph(&format!(
        "info-gain-blocked draws among the {} best (the same rule on training rows held out in recording order: \
         each half of every class's training contacts scored by a model of the other half). \
         Likelihood exponents of the tempered predictor (log-loss fit on the held-out training rows): {}.",
        s.blocked_candidates,
        temperature_summary(&s.temperatures)
    ));
    report.heading("Summary");
    let header: Vec<String> = ["policy", "theta", "mean contacts", "error", "capped"]
        .map(String::from)
        .to_vec();
    let mut shown: Vec<f64> = [0.5, 0.9, 0.95, 0.999]
        .into_iter()
        .filter(|t| rows.iter().any(|r| r.theta == *t))
        .collect();
    if shown.is_empty() {
        shown = rows.iter().map(|r| r.theta).take(4).collect();
    }
    let table: Vec<Vec<String>> = rows
        .iter()
        .filter(|r| shown.contains(&r.theta))
        .map(|r| {
            vec![
                r.policy.name().into(),
                r.theta.to_string(),
                format!("{:.2} +/- {:.2}", r.contacts.mean(), r.contacts.se()),
                format!("{:.4} +/- {:.4}", r.error.mean(), r.error.se()),
                r.capped.to_string(),
            ]
        })
        .collect();
    report.table(&header, &table);
    if !cal.is_empty() {
        report.heading("Calibration of information gain (test split)");
        let header: Vec<String> = [
            "policy",
            "bin",
            "mean predicted (nats)",
            "mean realised (nats)",
            "contacts",
        ]
        .map(String::from)
        .to_vec();
        let mut table = Vec::new();
        for c in &cal {
            for (b, (p, r, n)) in c.bins.iter().enumerate() {
                table.push(vec![
                    c.policy.name().into(),
                    b.to_string(),
                    format!("{p:.4}"),
                    format!("{r:.4}"),
                    n.to_string(),
                ]);
            }
            table.push(vec![
                c.policy.name().into(),
                "all".into(),
                format!("{:.4}", c.overall.0),
                format!("{:.4}", c.overall.1),
                c.bins.iter().map(|b| b.2).sum::<usize>().to_string(),
            ]);
        }
        report.table(&header, &table);
    }
    report.heading("Figures");
    for (file, caption) in &figs {
        report.figure(file, caption);
    }
    write_atomic(&out_dir.file("report.html"), report.html().as_bytes())?;
    Ok(ExploreOutcome {
        out: out.to_path_buf(),
        rows,
        per_action: s.per_action,
        best_fixed: s.best_fixed,
        calibration: cal,
        checks,
        monte_carlo_s,
    })
}

/// Minimum, median and maximum of the fitted likelihood exponents, and how many are below 1.
fn temperature_summary(t: &[f64]) -> String {
    let mut v = t.to_vec();
    v.sort_by(f64::total_cmp);
    match (v.first(), v.last()) {
        (Some(lo), Some(hi)) => format!(
            "min {lo:.3}, median {:.3}, max {hi:.3}; {} of {} below 1",
            v[v.len() / 2],
            v.iter().filter(|&&x| x < 1.0).count(),
            v.len()
        ),
        _ => "none".into(),
    }
}

/// Runs the experiment (datasets under `<workspace>/datasets`) into `out`.
pub fn run_explore(config: &ExploreConfig, workspace: &Path, out: &Path) -> Result<ExploreOutcome> {
    run_explore_in(config, &workspace.join("datasets"), out)
}

/// [`run_explore`] on a pool of `threads` workers (`None`: one per core); the
/// results do not depend on the number.
pub fn run_explore_threads(
    config: &ExploreConfig,
    workspace: &Path,
    out: &Path,
    threads: Option<usize>,
) -> Result<ExploreOutcome> {
    crate::pool::build_pool(threads)?.install(|| run_explore(config, workspace, out))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ExperimentError;
    use crate::explore::ExplorePolicy;
    use crate::explore::checks::find;

    fn root() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../datasets")
    }

    #[test]
    fn palpation_runs_end_to_end_with_the_axis_name_and_valid_results() {
        let config = ExploreConfig {
            trials: 200,
            calibration_trials: 50,
            theta: vec![0.5, 0.9, 0.999],
            ..ExploreConfig::palpation().unwrap()
        };
        let tmp = std::env::temp_dir().join(format!("abp-explore-test-{}", std::process::id()));
        let o = run_explore_in(&config, &root(), &tmp).unwrap();
        assert_eq!(o.rows.len(), 7 * 3);
        for r in &o.rows {
            assert_eq!(r.contacts.n, 200);
            assert!((0.0..=1.0).contains(&r.error.mean()));
            assert!(r.contacts.mean() >= 1.0 && r.contacts.mean() <= 64.0);
        }
        // More evidence, fewer errors: random at 0.999 beats random at 0.5.
        let e = |t| {
            find(&o.rows, ExplorePolicy::Random, t)
                .unwrap()
                .error
                .mean()
        };
        assert!(e(0.999) < e(0.5), "{} vs {}", e(0.999), e(0.5));
        assert_eq!(o.per_action.len(), 64);
        assert!(o.per_action.iter().all(|a| (0.0..=1.0).contains(&a.test)));
        let report = std::fs::read_to_string(tmp.join("report.html")).unwrap();
        assert!(
            report.contains("axis `action` (index)"),
            "report names the axis"
        );
        let csv = std::fs::read_to_string(tmp.join("results.csv")).unwrap();
        assert!(csv.starts_with(
            "environment,policy,theta,trials,mean_contacts,se_contacts,mean_err,se_err,capped\n"
        ));
        assert!(!o.calibration.is_empty() && o.calibration.iter().all(|c| c.overall.0.is_finite()));
        // The robust explorer is calibrated and checked like the other information-gain policies.
        assert!(
            o.calibration
                .iter()
                .any(|c| c.policy == ExplorePolicy::InfoGainRobust)
        );
        assert_eq!(
            o.checks
                .iter()
                .filter(|c| c.name.starts_with("info-gain-robust"))
                .count(),
            2
        );
        assert!(report.contains("untaken actions of best expected gain"));
        let _ = std::fs::remove_dir_all(&tmp);
    }

    #[test]
    fn the_candidate_explorers_run_are_calibrated_and_checked() {
        let text = include_str!("../../configs/palpation-candidates.ron");
        assert!(
            crate::explore::is_explore(text),
            "a commented file is an Explore config"
        );
        assert!(!crate::explore::is_explore("// Explore\nHand()"));
        let config = ExploreConfig {
            trials: 60,
            calibration_trials: 10,
            theta: vec![0.5, 0.999],
            ..ExploreConfig::from_ron(text, Path::new("palpation-candidates.ron")).unwrap()
        };
        let tmp = tempfile::tempdir().unwrap();
        let o = run_explore_in(&config, &root(), tmp.path()).unwrap();
        let n = config.policies.len();
        assert_eq!(o.rows.len(), n * 2);
        // Every policy but random is calibrated and has both checks.
        assert_eq!(o.calibration.len(), n - 1);
        assert!(
            o.calibration
                .iter()
                .all(|c| c.overall.0.is_finite() && c.overall.1.is_finite())
        );
        assert_eq!(o.checks.len(), 2 * (n - 1));
        let report = std::fs::read_to_string(tmp.path().join("report.html")).unwrap();
        assert!(report.contains("info-gain-blocked draws among the"));
        assert!(report.contains("below 1"));
    }

    #[test]
    fn a_rerun_into_its_own_folder_is_accepted_and_another_run_is_refused() {
        let config = ExploreConfig {
            trials: 40,
            calibration_trials: 10,
            theta: vec![0.9],
            policies: vec![ExplorePolicy::Random, ExplorePolicy::InfoGainRobust],
            split: ExploreSplit::TrainHalves,
            ..ExploreConfig::palpation().unwrap()
        };
        let tmp = tempfile::tempdir().unwrap();
        let out = tmp.path().join("out");
        let run = |c: &ExploreConfig, force: bool| -> Result<Vec<u8>> {
            let _lock = claim_explore_output(c, &root(), &out, force)?;
            run_explore_in(c, &root(), &out)?;
            Ok(std::fs::read(out.join("results.csv")).unwrap())
        };
        let first = run(&config, false).unwrap();
        assert_eq!(
            run(&config, false).unwrap(),
            first,
            "same run, same results"
        );
        let report = std::fs::read_to_string(out.join("report.html")).unwrap();
        assert!(report.contains("split check without the test split"));
        assert!(report.contains("info-gain-robust"));
        let other = ExploreConfig {
            seed: 2,
            ..config.clone()
        };
        let e = run(&other, false).unwrap_err();
        assert!(
            matches!(&e, ExperimentError::OutputTaken { what, .. } if what.contains("seed")),
            "{e}"
        );
        run(&other, true).unwrap();
        assert!(tmp.path().join("out.old-1").join("manifest.ron").exists());
        // The robust explorer's k must be at least 1: a config of 0 is refused.
        let zero = ExploreConfig {
            robust_candidates: Some(0),
            ..config
        };
        let e = run_explore_in(&zero, &root(), Path::new("/nonexistent-abp-out")).unwrap_err();
        assert!(matches!(
            e,
            ExperimentError::InvalidConfig {
                field: "robust_candidates",
                ..
            }
        ));
    }

    #[test]
    fn bad_configs_name_the_field() {
        let base = ExploreConfig::palpation().unwrap();
        for (c, field) in [
            (
                ExploreConfig {
                    initial: vec![0.5],
                    ..base.clone()
                },
                "initial",
            ),
            (
                ExploreConfig {
                    initial: vec![3.0, 3.0],
                    ..base.clone()
                },
                "initial",
            ),
            (
                ExploreConfig {
                    theta: vec![1.5],
                    ..base.clone()
                },
                "theta",
            ),
            (
                ExploreConfig {
                    trials: 0,
                    ..base.clone()
                },
                "trials",
            ),
            (
                ExploreConfig {
                    max_contacts: Some(0),
                    ..base.clone()
                },
                "max_contacts",
            ),
        ] {
            let e = run_explore_in(&c, &root(), Path::new("/nonexistent-abp-out")).unwrap_err();
            assert!(
                matches!(&e, ExperimentError::InvalidConfig { field: f, .. } if *f == field),
                "{field}: {e}"
            );
        }
        let c = ExploreConfig::from_ron("Explore(initial_deg: [1.0, 2.0])", Path::new("x.ron"))
            .unwrap();
        assert_eq!(c.initial, vec![1.0, 2.0], "initial_deg is an alias");
        assert!(ExploreConfig::from_ron("Explore(orientation: 1)", Path::new("x.ron")).is_err());
    }
}
