//! The tables, figures and report of a SOLID sweep (paper 000): `results.csv`,
//! `per_location.csv` (when the config asks for it), Figs. 5-7 and `report.html` with the check table, the
//! acuities beside the paper's and a summary table.

mod figures;

use std::time::Instant;

use abp_core::ClassSpace;

use crate::Result;
use crate::check::Check;
use crate::experiments::solid::paper::{
    Acuity, WHY_DIFFERENT, acuities, acuity_table, far_from_paper, pool_acuities,
};
use crate::experiments::solid::{SolidManifest, solid_checks};
use crate::montecarlo::SteeringResult;
use crate::output::{OutputDir, write_atomic};
use crate::reports::html::Report;
use crate::results::{per_location_csv, results_csv};

/// Writes `results.csv`, `per_location.csv` (when asked), the figures and `report.html` of
/// a complete SOLID sweep; returns the checks. Appends the time of each step to `phases`.
pub(crate) fn write_solid(
    out: &OutputDir,
    manifest: &SolidManifest,
    results: &[SteeringResult],
    phases: &mut Vec<(&'static str, f64)>,
) -> Result<Vec<Check>> {
    let space = &manifest.space;
    let mut lap = Instant::now();
    let mut mark = |phases: &mut Vec<(&'static str, f64)>, what: &'static str| {
        phases.push((what, lap.elapsed().as_secs_f64()));
        lap = Instant::now();
    };
    write_atomic(&out.file("results.csv"), &results_csv(space, results)?)?;
    mark(phases, "results.csv");
    if manifest.config.per_location {
        write_atomic(
            &out.file("per_location.csv"),
            &per_location_csv(space, results)?,
        )?;
        mark(phases, "per_location.csv");
    }
    let figures = figures::draw_all(out, space, &manifest.config, results)?;
    mark(phases, "figures");
    let checks = solid_checks(space, results);
    let mut report = Report::new(
        "abp SOLID sweep",
        &format!(
            "Active Bayesian perception for simultaneous object localisation and identification (paper 000). \
             Dataset {} (checksum {}), {} trials per configuration, seed {}, source revision {}.",
            manifest.dataset_dir.display(),
            manifest.dataset_checksum,
            manifest.config.trials,
            manifest.config.seed,
            manifest.git_revision.as_deref().unwrap_or("unknown"),
        ),
    );
    report.heading("Findings of paper 000 checked on this run");
    report.checks(&checks);
    report.heading("Figures");
    for (file, caption) in &figures {
        report.figure(file, caption);
    }
    if let Some(acuities) = acuities(space, results) {
        report_acuities(&mut report, &[acuities]);
    }
    report.heading("Summary");
    let (header, rows) = summary_table(space, results);
    report.table(&header, &rows);
    write_atomic(&out.file("report.html"), report.html().as_bytes())?;
    mark(phases, "checks and report");
    Ok(checks)
}

fn summary_table(
    space: &ClassSpace,
    results: &[SteeringResult],
) -> (Vec<String>, Vec<Vec<String>>) {
    let mut header: Vec<String> = [
        "policy",
        "theta_loc",
        "sigma",
        "theta_id",
        "mean taps",
        "err id",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    header.extend(
        space
            .location()
            .axes()
            .iter()
            .map(|a| format!("err {} ({})", a.name, a.unit)),
    );
    let mut rows = Vec::new();
    for r in results {
        for (j, s) in r.overall.iter().enumerate() {
            let mut row = vec![
                r.steering.policy_name().to_string(),
                r.steering.theta_loc().to_string(),
                r.steering.sigma().to_string(),
                r.theta_id[j].to_string(),
                format!("{:.2} ± {:.2}", s.taps.mean(), s.taps.se()),
                format!("{:.3} ± {:.3}", s.err_id.mean(), s.err_id.se()),
            ];
            row.extend(
                s.err_loc
                    .iter()
                    .map(|e| format!("{:.3} ± {:.3}", e.mean(), e.se())),
            );
            rows.push(row);
        }
    }
    (header, rows)
}

/// The acuity section of a SOLID report over `runs` (one or several runs' acuities).
pub(crate) fn report_acuities(report: &mut Report, runs: &[Vec<Acuity>]) {
    let pooled = pool_acuities(runs);
    report.heading(&format!(
        "Acuities of paper 000 Fig. 6 beside the paper's (informative, not a check; {})",
        if runs.len() == 1 {
            "this run".to_string()
        } else {
            format!("mean over {} runs with its 95 % interval", runs.len())
        }
    ));
    report.paragraph(
        "Paper 000 Sec. V quotes its acuities for 5 taps; at theta_id 0.9 (about 10 taps in the paper) it gives \
         no other figures, and its passive acuity at the highest thresholds is the same 1.7 / 0.13 / 0.7 mm, so \
         both columns are compared with the quoted values. The noisy row is read at sigma 2.",
    );
    let (header, rows) = acuity_table(&pooled);
    report.table(&header, &rows);
    let flat: Vec<String> = pooled
        .iter()
        .filter(|p| p.acuity.policy == "passive")
        .filter_map(|p| {
            let (c, t) = (p.at_contacts?.estimate, p.at_theta?.estimate);
            (t >= 0.9 * c).then(|| format!("e_{} {c:.3} -> {t:.3}", p.acuity.measure))
        })
        .collect();
    if !flat.is_empty() {
        report.paragraph(&format!(
            "Passive errors from 5 contacts to theta_id 0.9 (more contacts): {}; they improve by less than 10 %, \
             where the paper's improve with the threshold (Fig. 6A-C).",
            flat.join(", ")
        ));
    }
    let far = far_from_paper(&pooled);
    if far.is_empty() {
        report.paragraph("Every acuity is within a factor 2 of the paper's.");
    } else {
        report.paragraph(&format!(
            "Far from the paper (more than 2x either way, at 5 contacts): {}. {WHY_DIFFERENT}",
            far.join("; ")
        ));
    }
}
