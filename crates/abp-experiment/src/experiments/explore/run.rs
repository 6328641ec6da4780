//! Running the exploration experiment: preparation, the Monte Carlo,
//! calibration and checks ([`ExploreRun`]), and the identity of its output
//! folder (manifest, claim). `crate::sweeps::palpation` writes the folder,
//! `crate::reports::palpation` its tables, figures and report.

use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::ExploreConfig;
use super::calibration::{Calibration, calibrations};
use super::checks::checks;
use super::setup::{PerAction, dataset_dir, prepare};
use super::trials::{ExploreRow, monte_carlo};
use crate::Result;
use crate::check::Check;
use crate::output::{ClaimMode, OutputDir, OutputLock, RunIdentity, SweepIdentity, claim_output};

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

/// The manifest of the run of `config` (datasets under `datasets_root`), without timings.
pub(crate) fn manifest(config: &ExploreConfig, datasets_root: &Path) -> Result<ExploreManifest> {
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
/// moves it aside. Returns the lock to hold while `run_explore_in` writes.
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

/// What the report of a run shows of its setup (the data set and the actions).
#[derive(Debug, Clone)]
pub struct ExploreSetup {
    /// The data set folder.
    pub dataset_dir: PathBuf,
    /// Name of the action axis.
    pub axis_name: String,
    /// Unit of the action axis.
    pub axis_unit: String,
    /// Number of actions.
    pub n_act: usize,
    /// Number of classes.
    pub n_id: usize,
    /// Whether the information-gain predictor's rows are held out.
    pub held_out: bool,
    /// Per-action single-contact accuracy.
    pub per_action: Vec<PerAction>,
    /// The best fixed action (index).
    pub best_fixed: usize,
    /// How many actions info-gain-robust draws among.
    pub candidates: usize,
    /// Whether that count was set by the held-out rule (else by the config).
    pub candidates_by_rule: bool,
    /// How many actions info-gain-blocked draws among (the same rule on rows
    /// held out in recording order).
    pub blocked_candidates: usize,
    /// The tempered predictor's likelihood exponent per action.
    pub temperatures: Vec<f64>,
    /// The initial exploration (action indices).
    pub initial: Vec<usize>,
    /// The cap on contacts per trial.
    pub max_contacts: u32,
    /// The adaptation phase of `split: Session`.
    pub session: Option<super::SessionSummary>,
}

/// A finished run before anything is written: its setup, results and checks.
#[derive(Debug, Clone)]
pub struct ExploreRun {
    /// The setup.
    pub setup: ExploreSetup,
    /// Results per policy and threshold.
    pub rows: Vec<ExploreRow>,
    /// Calibration per information-gain policy.
    pub calibration: Vec<Calibration>,
    /// The checks.
    pub checks: Vec<Check>,
    /// Seconds of the Monte Carlo (every policy and threshold).
    pub monte_carlo_s: f64,
}

/// Runs the experiment with datasets under `datasets_root` (nothing is written).
pub(crate) fn explore_run(config: &ExploreConfig, datasets_root: &Path) -> Result<ExploreRun> {
    let dir = dataset_dir(&config.dataset, datasets_root)?;
    let s = prepare(config, &dir)?;
    let start = Instant::now();
    let rows = monte_carlo(config, &s)?;
    let monte_carlo_s = start.elapsed().as_secs_f64();
    let calibration = calibrations(config, &s)?;
    let checks = checks(&rows);
    Ok(ExploreRun {
        setup: ExploreSetup {
            dataset_dir: dir,
            axis_name: s.axis_name,
            axis_unit: s.axis_unit,
            n_act: s.n_act,
            n_id: s.n_id,
            held_out: s.held_out,
            per_action: s.per_action,
            best_fixed: s.best_fixed,
            candidates: s.candidates,
            candidates_by_rule: s.candidates_by_rule,
            blocked_candidates: s.blocked_candidates,
            temperatures: s.temperatures,
            initial: s.initial,
            max_contacts: s.max_contacts,
            session: s.session.as_ref().map(|x| x.summary),
        },
        rows,
        calibration,
        checks,
        monte_carlo_s,
    })
}
