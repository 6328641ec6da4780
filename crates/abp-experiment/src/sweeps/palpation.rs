//! The palpation explorer end to end (paper 002 without a simulator): the
//! experiment ([`crate::experiments::explore`]) run once, its manifest, and its
//! tables, figures and report ([`crate::reports`]).

use std::path::Path;

use crate::Result;
use crate::experiments::explore::{
    ExploreConfig, ExploreManifest, ExploreOutcome, explore_run, manifest,
};
use crate::output::{OutputDir, write_ron};
use crate::reports::palpation::write_palpation;

/// Runs the experiment with datasets under `datasets_root` and writes into `out`.
pub fn run_explore_in(
    config: &ExploreConfig,
    datasets_root: &Path,
    out: &Path,
) -> Result<ExploreOutcome> {
    let run = explore_run(config, datasets_root)?;
    let out_dir = OutputDir::new(out);
    out_dir.create()?;
    write_ron(
        &out_dir.manifest(),
        &ExploreManifest {
            monte_carlo_s: Some(run.monte_carlo_s),
            ..manifest(config, datasets_root)?
        },
    )?;
    write_palpation(&out_dir, config, &run)?;
    Ok(ExploreOutcome {
        out: out.to_path_buf(),
        best_fixed: run.setup.best_fixed,
        per_action: run.setup.per_action,
        rows: run.rows,
        calibration: run.calibration,
        checks: run.checks,
        monte_carlo_s: run.monte_carlo_s,
    })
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
    use std::path::PathBuf;

    use super::*;
    use crate::ExperimentError;
    use crate::experiments::explore::{
        ExplorePolicy, ExploreRow, ExploreSplit, claim_explore_output,
    };

    fn find(rows: &[ExploreRow], p: ExplorePolicy, theta: f64) -> Option<&ExploreRow> {
        rows.iter().find(|r| r.policy == p && r.theta == theta)
    }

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
    fn the_shipped_session_config_adapts_and_checks_the_session_explorer() {
        let text = include_str!("../../configs/palpation-session.ron");
        let shipped = ExploreConfig::from_ron(text, Path::new("palpation-session.ron")).unwrap();
        assert_eq!(shipped.split, ExploreSplit::Session);
        assert!(
            shipped
                .policies
                .contains(&ExplorePolicy::InfoGainSessionRobust)
        );
        let config = ExploreConfig {
            trials: 60,
            calibration_trials: 10,
            theta: vec![0.5, 0.999],
            ..shipped
        };
        let tmp = tempfile::tempdir().unwrap();
        let o = run_explore_in(&config, &root(), tmp.path()).unwrap();
        assert_eq!(o.rows.len(), config.policies.len() * 2);
        assert_eq!(
            o.checks
                .iter()
                .filter(|c| c.name.starts_with("info-gain-session-robust"))
                .count(),
            2
        );
        let report = std::fs::read_to_string(tmp.path().join("report.html")).unwrap();
        assert!(report.contains("session adaptation: fitted on the training split"));
        assert!(report.contains("adaptation trials (random exploration without repeats"));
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
