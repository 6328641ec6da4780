//! `accuracy.csv`: single-contact accuracy per true location class.
//!
//! Columns: `loc` (flat location index), `<axis>_<unit>` (class value per axis), `taps`,
//! `identity_accuracy`, `identity_error` (mean [`abp_core::Identity::error`]: in the
//! identity unit with values, else the misclassification rate), `location_accuracy`
//! (fraction of taps with every axis right), then `mae_<axis>_<unit>` and
//! `chance_mae_<axis>_<unit>` per axis. Rates of a class without test taps are empty.
//! Floats are Rust's shortest round-trip form.

use abp_core::ClassSpace;

use super::accuracy::{Accuracy, chance_axis_error};
use crate::{ExperimentError, Result};

/// File name of the table.
pub const ACCURACY_CSV: &str = "accuracy.csv";

fn cell(v: Option<f64>) -> String {
    v.map_or_else(String::new, |v| v.to_string())
}

/// The `accuracy.csv` bytes.
pub(super) fn accuracy_csv(space: &ClassSpace, acc: &Accuracy) -> Result<Vec<u8>> {
    let err = |e: csv::Error| ExperimentError::WriteFailed {
        path: ACCURACY_CSV.into(),
        reason: e.to_string(),
    };
    let grid = space.location();
    let axes = grid.axes();
    let mut header = vec!["loc".to_string()];
    header.extend(axes.iter().map(|a| format!("{}_{}", a.name, a.unit)));
    header.extend(
        [
            "taps",
            "identity_accuracy",
            "identity_error",
            "location_accuracy",
        ]
        .map(String::from),
    );
    for a in axes {
        header.push(format!("mae_{}_{}", a.name, a.unit));
        header.push(format!("chance_mae_{}_{}", a.name, a.unit));
    }
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(&header).map_err(err)?;
    for (l, t) in acc.per_location.iter().enumerate() {
        let mut rec = vec![l.to_string()];
        rec.extend(
            axes.iter()
                .enumerate()
                .map(|(a, axis)| axis.value(grid.coord(l, a)).to_string()),
        );
        rec.push(t.taps.to_string());
        rec.extend(
            [
                t.identity_accuracy(),
                t.identity_error(),
                t.location_accuracy(),
            ]
            .map(cell),
        );
        for (a, axis) in axes.iter().enumerate() {
            rec.push(cell(t.location_mae(a)));
            rec.push(chance_axis_error(grid.coord(l, a), axis.classes, axis.step).to_string());
        }
        w.write_record(&rec).map_err(err)?;
    }
    w.into_inner().map_err(|e| err(e.into_error().into()))
}
