//! Tables of a hand sweep: `results.csv` (one row per environment, policy and
//! threshold) and `confusion.csv` (one row per confusion-matrix cell), plus the
//! report's summary table. Floats in shortest round-trip form.

use abp_core::Identity;

use crate::experiments::hand::HandBlock;
use crate::experiments::hand::HandResults;
use crate::{ExperimentError, Result};

/// The columns of an exploration `results.csv` (the hand sweep and the
/// exploration sweep on any action data set write the same schema, so scripts
/// written against one read the other).
pub(crate) const RESULTS_COLUMNS: [&str; 9] = [
    "environment",
    "policy",
    "theta",
    "trials",
    "mean_contacts",
    "se_contacts",
    "mean_err",
    "se_err",
    "capped",
];

/// Names the table a CSV write failed in.
pub(crate) fn csv_err(file: &'static str) -> impl Fn(csv::Error) -> ExperimentError {
    move |e| ExperimentError::WriteFailed {
        path: file.into(),
        reason: e.to_string(),
    }
}

fn blocks(results: &HandResults) -> impl Iterator<Item = &HandBlock> {
    results.simulated.iter().chain(&results.live)
}

/// `results.csv`: `environment,policy,theta,trials,mean_contacts,se_contacts,mean_err,se_err,capped`.
pub(super) fn results_csv(results: &HandResults) -> Result<Vec<u8>> {
    let err = csv_err("results.csv");
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(RESULTS_COLUMNS).map_err(&err)?;
    for b in blocks(results) {
        for (t, s) in b.theta.iter().zip(&b.stats) {
            w.write_record([
                b.environment.name().to_string(),
                b.policy.name().to_string(),
                t.to_string(),
                s.contacts.n.to_string(),
                s.contacts.mean().to_string(),
                s.contacts.se().to_string(),
                s.error.mean().to_string(),
                s.error.se().to_string(),
                s.capped.to_string(),
            ])
            .map_err(&err)?;
        }
    }
    w.into_inner().map_err(|e| ExperimentError::WriteFailed {
        path: "results.csv".into(),
        reason: e.to_string(),
    })
}

/// `confusion.csv`: `environment,policy,theta,true_object,decided_object,count` (labels, every cell).
pub(super) fn confusion_csv(results: &HandResults, identity: &Identity) -> Result<Vec<u8>> {
    let err = csv_err("confusion.csv");
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record([
        "environment",
        "policy",
        "theta",
        "true_object",
        "decided_object",
        "count",
    ])
    .map_err(&err)?;
    let n = identity.len();
    for b in blocks(results) {
        for (t, s) in b.theta.iter().zip(&b.stats) {
            for (k, count) in s.confusion.iter().enumerate() {
                w.write_record([
                    b.environment.name().to_string(),
                    b.policy.name().to_string(),
                    t.to_string(),
                    identity.labels[k / n].clone(),
                    identity.labels[k % n].clone(),
                    count.to_string(),
                ])
                .map_err(&err)?;
            }
        }
    }
    w.into_inner().map_err(|e| ExperimentError::WriteFailed {
        path: "confusion.csv".into(),
        reason: e.to_string(),
    })
}

/// The report's summary: error and contacts at the thresholds nearest `at`, per environment and policy.
pub(super) fn summary(results: &HandResults, at: &[f64]) -> (Vec<String>, Vec<Vec<String>>) {
    let header = [
        "environment",
        "policy",
        "theta",
        "error",
        "contacts",
        "capped",
        "trials",
    ]
    .map(String::from)
    .to_vec();
    let mut rows = Vec::new();
    for b in blocks(results) {
        let mut picked: Vec<usize> = at
            .iter()
            .filter_map(|&t| super::figures::nearest(&b.theta, t))
            .collect();
        picked.dedup();
        for j in picked {
            let s = &b.stats[j];
            rows.push(vec![
                b.environment.name().to_string(),
                b.policy.name().to_string(),
                b.theta[j].to_string(),
                format!(
                    "{:.2} +/- {:.2} %",
                    100.0 * s.error.mean(),
                    100.0 * s.error.se()
                ),
                format!("{:.2} +/- {:.2}", s.contacts.mean(), s.contacts.se()),
                s.capped.to_string(),
                s.contacts.n.to_string(),
            ]);
        }
    }
    (header, rows)
}
