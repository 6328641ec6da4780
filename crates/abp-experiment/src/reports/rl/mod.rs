//! The tables, figures and report of an RL sweep (paper 001): the CSV tables,
//! Figs. 4-7 and the regret figure, and `report.html` with the check table.

mod figures;
mod tables;

use crate::Result;
use crate::check::Check;
use crate::experiments::rl::{RlManifest, RlResults, rl_checks};
use crate::output::{OutputDir, write_atomic};
use crate::reports::html::Report;

/// Writes the tables, figures and report of a finished RL sweep; returns the checks.
pub(crate) fn write_rl(
    out: &OutputDir,
    manifest: &RlManifest,
    results: &RlResults,
) -> Result<Vec<Check>> {
    let config = &manifest.config;
    let space = &manifest.space;
    for (name, bytes) in tables::all(config, results)? {
        write_atomic(&out.file(name), &bytes)?;
    }
    let figures = figures::draw_all(out, space, config, results)?;
    let checks = rl_checks(space, config, results);
    let t = &manifest.timings;
    let secs = |v: Option<f64>| v.map_or("n/a".to_string(), |s| format!("{s:.2} s"));
    let mut report = Report::new(
        "abp RL sweep",
        &format!(
            "Active Bayesian perception and reinforcement learning (paper 001). Dataset {} (checksum {}), \
             {} arms ({} thresholds x {} fixation points), {} episodes per arm in the brute-force map, seed {}, \
             source revision {}. Rewards r = -(alpha/beta) T - e ([P001 Eq. 9] with beta = 1), e the identity error in {}.",
            manifest.dataset_dir.display(),
            manifest.dataset_checksum,
            config.arms.len(),
            config.arms.theta_id().len(),
            config.arms.fixation().len(),
            config.episodes,
            config.seed,
            manifest.git_revision.as_deref().unwrap_or("unknown"),
            space.identity().unit.as_deref().unwrap_or("identity units"),
        ),
    );
    report.heading("Findings of paper 001 checked on this run");
    report.checks(&checks);
    report.paragraph(&format!(
        "Timings: prepare {:.2} s, brute-force map {}, learning run {}, risk sweep {}, learner comparison {}.",
        t.prepare_s,
        secs(t.brute_force_s),
        secs(t.learning_run_s),
        secs(t.risk_sweep_s),
        secs(t.comparison_s)
    ));
    report.heading("Figures");
    for (file, caption) in &figures {
        report.figure(file, caption);
    }
    report.heading("Learner comparison");
    let (header, rows) = tables::learner_summary(config, results);
    report.table(&header, &rows);
    report.heading("Brute-force optimum and learnt strategy against alpha/beta (every 10th value)");
    let (header, rows) = tables::risk_summary(results, 10);
    report.table(&header, &rows);
    write_atomic(&out.file("report.html"), report.html().as_bytes())?;
    Ok(checks)
}
