//! The Barrett-hand object-exploration experiments of paper 002 (Secs. 2.3-3,
//! Figs. 6-9): a hand grasps an object at wrist orientations it chooses and
//! accumulates evidence until its belief about the object exceeds a threshold.
//!
//! # Model and belief
//!
//! - **The 'where' is known.** The orientation of each grasp is the action the
//!   policy chose, so the belief is over the objects only: an identity-only
//!   class space ([`HandModel::belief_space`], `ClassSpace::identity_only`),
//!   uniform at the start of a trial [P002 Eq. 1], updated by Bayes'
//!   rule with each grasp [P002 Eqs. 4-5]; a trial stops once the largest
//!   posterior exceeds the threshold and decides the MAP object [P002 Eq. 6].
//! - **Measurement model** ([`ObjectModel`]). Default `PerOrientation`: the
//!   histogram model of `abp-model` [P002 Eqs. 2-3] is trained on the
//!   hand data set's joint (orientation, object) classes, and a grasp at
//!   orientation `o` is scored with the 6 object entries of its joint
//!   log-likelihood row at location `o`. Option `PerObject`: one histogram set
//!   per object trained on every orientation pooled ([P002 Eqs. 2-3] read
//!   literally, classes = objects).
//! - **Information-gain predictor** ([`build_predictor`]): for each orientation
//!   `o` and object `i`, the predictor holds the object log-likelihood rows of
//!   grasps of `(o, i)`: the training grasp (the training split has one per
//!   class) and, by default, 4 more synthesised by the hand simulator on a seed
//!   stream of their own ([`resimulate`]; never the test split), so `K = 5`.
//!   The training row is scored by the histograms it helped build and is
//!   over-confident; the re-simulated rows are held out. The measurement model
//!   itself is trained on the training split only, for every policy.
//! - A model trained on another object set than the test data (the data set's
//!   test split, or the live hand's objects) is an error naming the first
//!   difference ([`check_object_set`]).
//!
//! # Experiments
//!
//! 1. **Simulated environment** (Figs. 6-7): the test split replayed by an
//!    `abp_sim::ReplayHand`; each trial draws an object uniformly, each grasp a
//!    recorded test grasp of (orientation, object). Random exploration and
//!    information gain do not read the threshold, so one trial serves every
//!    threshold exactly; intrinsic motivation's prediction error
//!    `E(t) = max P - theta` [P002 Eq. 8] does, so it runs each threshold separately.
//! 2. **Live hand** (Figs. 8-9, the paper's "real environment"): every object
//!    explored `repeats` times per policy and threshold, each grasp synthesised
//!    anew by `abp_sim::HandSim` (fresh noise and placement jitter every grasp).
//!
//! Every trial starts with the same initial exploration (default: 0, 120 and
//! 240 degrees, before the stop rule applies), then follows the policy; it is
//! capped at 30 grasps (the number of orientations). [`run_hand_sweep`] writes
//! `manifest.ron`, one file per finished part under `parts/` (`--resume` skips
//! them), `results.csv`, `confusion.csv`, the figures and `report.html`.

mod checks;
mod config;
mod environment;
mod figures;
mod live_setting;
mod montecarlo;
mod policy;
mod predictor;
mod repeats;
mod sweep;
pub(crate) mod tables;

pub use abp_loop::{
    ActionDecision as HandDecision, ActionEnvironment as HandEnvironment, ActionModel as HandModel,
    ActionModelKind as ObjectModel, EpisodeLimits, LiveHandEnvironment, check_object_set,
    run_action_episode as run_hand_episode,
};
pub use checks::hand_checks;
pub use config::{
    HandSweepConfig, InfoGainConfig, IntrinsicConfig, LiveConfig, LiveSetting, ResolvedHandSweep,
    SimulatedConfig, hand_thresholds, initial_classes, orientation_axis,
};
pub use environment::ReplayHandEnvironment;
pub use figures::{CONFUSION_THETA, policy_colour};
pub use montecarlo::{
    HandBlock, HandEnvironmentKind, HandSetup, HandStats, LiveHand, ReplaySplit, replay_object,
    run_live, run_simulated,
};
pub use policy::{HandPolicy, PolicyFactory};
pub use predictor::{build_predictor, resimulate};
pub use repeats::run_hand_repeats;
pub use sweep::{
    HandManifest, HandOutcome, HandResults, HandTimings, PreparedHand, hand_predictor, hand_setup,
    merge_hand, prepare_hand, run_hand_sweep,
};

use crate::Result;
use crate::output::{OutputDir, write_atomic};
use crate::report::{Check, Report};

/// Writes the tables, figures and report of a finished hand sweep; returns the checks.
pub fn finalize(
    out: &OutputDir,
    manifest: &HandManifest,
    results: &HandResults,
) -> Result<Vec<Check>> {
    let config = &manifest.config;
    let identity = manifest.space.identity();
    write_atomic(&out.file("results.csv"), &tables::results_csv(results)?)?;
    write_atomic(
        &out.file("confusion.csv"),
        &tables::confusion_csv(results, identity)?,
    )?;
    let figures = figures::draw_all(out, results, identity)?;
    let checks = hand_checks(results);
    let t = &manifest.timings;
    let secs = |v: Option<f64>| v.map_or("n/a".to_string(), |s| format!("{s:.2} s"));
    let (axis_name, axis_unit) = match manifest.space.location().axes() {
        [axis] => (axis.name.as_str(), axis.unit.as_str()),
        _ => ("action", ""),
    };
    let mut report = Report::new(
        "abp hand sweep (paper 002)",
        &format!(
            "Active object exploration with a robotic hand (paper 002). Data set {} (checksum {}), \
             {} actions on axis `{}` ({}) x {} objects; belief over the objects only, contacts scored by the {:?} \
             histogram model; policies {}; initial exploration {:?} {} ({}), cap {} contacts; \
             simulated environment: {} trials per threshold; live hand simulator: {}; \
             intrinsic motivation with unvisited actions {:?}; \
             information gain with {} predictor rows per (action, object); seed {}, source revision {}.",
            manifest.dataset_dir.display(),
            manifest.dataset_checksum,
            manifest.space.n_loc(),
            axis_name,
            axis_unit,
            manifest.space.n_id(),
            config.object_model,
            config
                .policies
                .iter()
                .map(|p| p.name())
                .collect::<Vec<_>>()
                .join(", "),
            config.initial_values,
            axis_unit,
            if config.stop_in_initial {
                "the stop rule applies during it"
            } else {
                "completed before the stop rule applies"
            },
            config.max_contacts,
            config.trials,
            if config.live_simulator.is_some() {
                format!(
                    "{} explorations per object, policy and threshold",
                    config.live_repeats
                )
            } else {
                "off (no shipped simulator matches the data set, or `live: None`)".to_string()
            },
            config.unvisited,
            usize::from(config.info_gain.training_rows) + config.info_gain.resimulated.unwrap_or(0),
            config.seed,
            manifest.git_revision.as_deref().unwrap_or("unknown"),
        ),
    );
    report.heading("Findings of paper 002 checked on this run");
    report.checks(&checks);
    report.paragraph(&format!(
        "Timings: prepare {:.2} s, predictor {}, simulated environment {}, live hand {}.",
        t.prepare_s,
        secs(t.predictor_s),
        secs(t.simulated_s),
        secs(t.live_s)
    ));
    if config.policies.contains(&HandPolicy::Intrinsic)
        && config.unvisited == abp_policy::Unvisited::Novel
        && config.max_contacts as usize <= manifest.space.n_loc()
    {
        report.paragraph(&format!(
            "Reading of intrinsic motivation: unvisited actions are Novel (interest +inf) and a trial \
             ends within {} contacts, at most the {} actions, so [P002 Eq. 9] never compares remembered \
             interests: intrinsic motivation visits unvisited actions in random order (random \
             exploration without repeats). See docs/experiments.md for the other readings.",
            config.max_contacts,
            manifest.space.n_loc()
        ));
    }
    report.heading("Summary at thresholds 0, 0.5, 0.95 and 0.999");
    let (header, rows) = tables::summary(results, &[0.0, 0.5, 0.95, 0.999]);
    report.table(&header, &rows);
    report.heading("Figures");
    for (file, caption) in &figures {
        report.figure(file, caption);
    }
    write_atomic(&out.file("report.html"), report.html().as_bytes())?;
    Ok(checks)
}
