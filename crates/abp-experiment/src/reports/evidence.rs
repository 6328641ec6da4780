//! The evidence report of a sweep over several recordings and run seeds:
//! `report.html` (each finding's k of K x R and its pooled effect sizes),
//! `findings.csv` and `effects.csv` (see [`crate::evidence`]).

use std::fmt::Write as _;
use std::path::Path;

use crate::Result;
use crate::evidence::{
    EvidenceOutcome, FindingEvidence, PooledEffect, RunEvidence, effects_text, summarise,
};
use crate::evidence_stats::LEVEL;
use crate::output::write_atomic;
use crate::reports::html::Report;

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

fn opt(v: Option<f64>) -> String {
    v.map_or(String::new(), |v| v.to_string())
}

/// `findings.csv`: one row per finding and pooled effect size.
fn findings_csv(findings: &[FindingEvidence]) -> String {
    let mut s = String::from("finding,name,holds,runs,effect,bar,estimate,lo,hi\n");
    for f in findings {
        let rows: Vec<Option<&PooledEffect>> = if f.effects.is_empty() {
            vec![None]
        } else {
            f.effects.iter().map(Some).collect()
        };
        for e in rows {
            let _ = writeln!(
                s,
                "{},{},{},{},{},{},{},{},{}",
                f.number,
                csv_field(&f.name),
                f.holds(),
                f.passes.len(),
                csv_field(e.map_or("", |e| e.name.as_str())),
                csv_field(e.map_or("", |e| e.bar.as_str())),
                e.map_or(String::new(), |e| e.interval.estimate.to_string()),
                opt(e.and_then(|e| e.interval.lo)),
                opt(e.and_then(|e| e.interval.hi)),
            );
        }
    }
    s
}

/// `effects.csv`: one row per effect size and run.
fn effects_csv(runs: &[RunEvidence]) -> String {
    let mut s = String::from("recording,recipe_seed,run_seed,finding,pass,effect,bar,value,se\n");
    for r in runs {
        for e in &r.effects {
            let _ = writeln!(
                s,
                "{},{},{},{},{},{},{},{},{}",
                r.key.recording,
                r.key.recipe_seed.map_or(String::new(), |v| v.to_string()),
                r.key.run_seed,
                e.finding,
                r.checks.get(e.finding - 1).is_some_and(|c| c.pass),
                csv_field(&e.name),
                csv_field(&e.bar),
                e.run.value,
                opt(e.run.se),
            );
        }
    }
    s
}

/// Writes the evidence report and tables of `runs` into `out`; `extra` adds
/// sections (e.g. the acuity table) after the findings.
pub(crate) fn write_evidence(
    out: &Path,
    title: &str,
    intro: &str,
    runs: Vec<RunEvidence>,
    monte_carlo_s: f64,
    extra: impl FnOnce(&mut Report),
) -> Result<EvidenceOutcome> {
    std::fs::create_dir_all(out).map_err(crate::error::io_err(out))?;
    let findings = summarise(&runs);
    let n = runs.len();
    let recordings = runs.iter().map(|r| r.key.recording).max().unwrap_or(0);
    let mut report = Report::new(title, intro);
    report.heading(&format!(
        "Findings over {recordings} recording(s) x {} run seed(s) ({n} runs)",
        n / recordings.max(1)
    ));
    report.paragraph(&format!(
        "Each finding is checked in each run with the bar of the single-run report; \"holds in\" counts the runs \
         where it passes. Effect sizes are pooled over the runs: the mean with a {:.0} % Student t interval over \
         the runs (it holds the spread between recordings and run seeds as well as the Monte Carlo error), or, \
         for one run, that run's value with its {:.0} % Monte Carlo interval.",
        100.0 * LEVEL,
        100.0 * LEVEL
    ));
    let header: Vec<String> = [
        "finding",
        "holds in",
        "effect sizes (pooled, 95 % interval)",
        "per run",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let rows: Vec<Vec<String>> = findings
        .iter()
        .map(|f| {
            vec![
                f.name.clone(),
                format!("{} of {n}", f.holds()),
                effects_text(&f.effects),
                f.passes
                    .iter()
                    .map(|p| if *p { 'P' } else { 'F' })
                    .collect(),
            ]
        })
        .collect();
    report.table(&header, &rows);
    extra(&mut report);
    report.heading("Runs");
    let header: Vec<String> = ["run", "checks", "folder"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let rows: Vec<Vec<String>> = runs
        .iter()
        .map(|r| {
            vec![
                r.key.label(),
                r.checks
                    .iter()
                    .map(|c| if c.pass { 'P' } else { 'F' })
                    .collect(),
                r.dir
                    .strip_prefix(out)
                    .unwrap_or(&r.dir)
                    .join("report.html")
                    .display()
                    .to_string(),
            ]
        })
        .collect();
    report.table(&header, &rows);
    report.paragraph(&format!(
        "Monte Carlo: {monte_carlo_s:.2} s summed over the runs."
    ));
    write_atomic(&out.join("report.html"), report.html().as_bytes())?;
    write_atomic(
        &out.join("findings.csv"),
        findings_csv(&findings).as_bytes(),
    )?;
    write_atomic(&out.join("effects.csv"), effects_csv(&runs).as_bytes())?;
    Ok(EvidenceOutcome {
        out: out.to_path_buf(),
        runs,
        findings,
        monte_carlo_s,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::evidence::tests::run;

    #[test]
    fn the_tables_hold_one_row_per_pooled_effect_and_per_run_effect() {
        let runs = vec![
            run(1, 1, &[true, true], 3.5),
            run(2, 1, &[false, true], 2.5),
            run(3, 1, &[true, false], 4.5),
        ];
        let csv = findings_csv(&summarise(&runs));
        assert!(csv.contains("1,1. finding,2,3,ratio,>= 3,3.5,"), "{csv}");
        assert_eq!(effects_csv(&runs).lines().count(), 4);
    }
}
