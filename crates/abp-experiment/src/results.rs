//! Tables of a SOLID sweep: `results.csv` (one row per configuration) and
//! `per_location.csv` (one row per configuration and initial location class).
//!
//! Floats are written in Rust's shortest round-trip form, so the files are
//! byte-identical for identical results.

use abp_core::ClassSpace;

use crate::montecarlo::{OutcomeStats, SteeringResult};
use crate::{ExperimentError, Result};

fn csv_err(e: impl std::fmt::Display) -> ExperimentError {
    write_err("results.csv", e)
}

fn location_err(e: impl std::fmt::Display) -> ExperimentError {
    write_err("per_location.csv", e)
}

fn write_err(file: &str, e: impl std::fmt::Display) -> ExperimentError {
    ExperimentError::WriteFailed {
        path: file.into(),
        reason: e.to_string(),
    }
}

fn header(space: &ClassSpace, first: &[&str], rest: &[&str]) -> Vec<String> {
    let mut h: Vec<String> = first.iter().map(|s| s.to_string()).collect();
    h.extend(rest.iter().map(|s| s.to_string()));
    for axis in space.location().axes() {
        h.push(format!("mean_err_{}", axis.name));
        h.push(format!("se_err_{}", axis.name));
    }
    h
}

fn stats_fields(s: &OutcomeStats) -> Vec<String> {
    let mut f = vec![
        s.taps.n.to_string(),
        s.taps.mean().to_string(),
        s.taps.se().to_string(),
        s.err_id.mean().to_string(),
        s.err_id.se().to_string(),
        s.capped.to_string(),
    ];
    for e in &s.err_loc {
        f.push(e.mean().to_string());
        f.push(e.se().to_string());
    }
    f
}

const STAT_COLUMNS: [&str; 6] = [
    "trials",
    "mean_taps",
    "se_taps",
    "mean_err_id",
    "se_err_id",
    "capped",
];

/// `results.csv`: `theta_id,theta_loc,sigma,policy,trials,mean_taps,se_taps,mean_err_id,se_err_id,capped`
/// then `mean_err_<axis>,se_err_<axis>` per location axis.
pub fn results_csv(space: &ClassSpace, results: &[SteeringResult]) -> Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(header(
        space,
        &["theta_id", "theta_loc", "sigma", "policy"],
        &STAT_COLUMNS,
    ))
    .map_err(csv_err)?;
    for r in results {
        for (j, s) in r.overall.iter().enumerate() {
            let mut rec = vec![
                r.theta_id[j].to_string(),
                r.steering.theta_loc().to_string(),
                r.steering.sigma().to_string(),
                r.steering.policy_name().to_string(),
            ];
            rec.extend(stats_fields(s));
            w.write_record(rec).map_err(csv_err)?;
        }
    }
    w.into_inner().map_err(csv_err)
}

/// `per_location.csv`: as `results.csv` plus the initial location class (`loc`, flat
/// index, and its physical coordinate per axis).
pub fn per_location_csv(space: &ClassSpace, results: &[SteeringResult]) -> Result<Vec<u8>> {
    let grid = space.location();
    let mut first = vec![
        "theta_id".to_string(),
        "theta_loc".into(),
        "sigma".into(),
        "policy".into(),
        "loc".into(),
    ];
    first.extend(grid.axes().iter().map(|a| format!("{}_{}", a.name, a.unit)));
    let first_ref: Vec<&str> = first.iter().map(String::as_str).collect();
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(header(space, &first_ref, &STAT_COLUMNS))
        .map_err(location_err)?;
    let mut out = w.into_inner().map_err(location_err)?;
    // One block of rows per configuration, formatted in parallel and joined in
    // order: the same bytes as writing the rows one after the other.
    use rayon::prelude::*;
    let blocks: Vec<Vec<u8>> = results
        .par_iter()
        .map(|r| per_location_rows(space, r))
        .collect::<Result<_>>()?;
    for block in blocks {
        out.extend_from_slice(&block);
    }
    Ok(out)
}

/// The `per_location.csv` rows of one configuration (no header).
fn per_location_rows(space: &ClassSpace, r: &SteeringResult) -> Result<Vec<u8>> {
    let grid = space.location();
    let mut w = csv::Writer::from_writer(Vec::new());
    for (j, per_loc) in r.per_location.iter().enumerate() {
        for (l, s) in per_loc.iter().enumerate() {
            let mut rec = vec![
                r.theta_id[j].to_string(),
                r.steering.theta_loc().to_string(),
                r.steering.sigma().to_string(),
                r.steering.policy_name().to_string(),
                l.to_string(),
            ];
            rec.extend(
                grid.axes()
                    .iter()
                    .enumerate()
                    .map(|(a, axis)| axis.value(grid.coord(l, a)).to_string()),
            );
            rec.extend(stats_fields(s));
            w.write_record(rec).map_err(location_err)?;
        }
    }
    w.into_inner().map_err(location_err)
}
