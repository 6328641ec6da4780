//! The tables, figures and report of a hand sweep (paper 002): `results.csv`,
//! `confusion.csv`, Figs. 6-9 and the trade-off figure, and `report.html` with
//! the check table.

mod figures;
pub(crate) mod tables;

pub use figures::{CONFUSION_THETA, policy_colour};

use crate::Result;
use crate::check::Check;
use crate::experiments::hand::{HandManifest, HandPolicy, HandResults, hand_checks};
use crate::output::{OutputDir, write_atomic};
use crate::reports::html::Report;

/// Writes the tables, figures and report of a finished hand sweep; returns the checks.
pub(crate) fn write_hand(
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
