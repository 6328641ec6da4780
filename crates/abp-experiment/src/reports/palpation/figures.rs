//! The exploration experiment's CSV of results and its figures.

use plotters::style::RGBColor;

use crate::experiments::explore::{
    Calibration, ExplorePolicy, ExploreRow, ExploreSetup, PerAction,
};
use crate::output::OutputDir;
use crate::reports::figures::{Panel, Series, draw_panels};
use crate::reports::hand::tables::{RESULTS_COLUMNS, csv_err};
use crate::{ExperimentError, Result};

fn colour(p: ExplorePolicy) -> RGBColor {
    match p {
        ExplorePolicy::Random => RGBColor(214, 39, 40),
        ExplorePolicy::Intrinsic => RGBColor(44, 160, 44),
        ExplorePolicy::IntrinsicProgress => RGBColor(23, 190, 207),
        ExplorePolicy::InfoGain => RGBColor(31, 119, 180),
        ExplorePolicy::InfoGainSpread => RGBColor(148, 103, 189),
        ExplorePolicy::InfoGainRobust => RGBColor(255, 127, 14),
        ExplorePolicy::BestFixed => RGBColor(127, 127, 127),
        ExplorePolicy::InfoGainTempered => RGBColor(140, 86, 75),
        ExplorePolicy::InfoGainTemperedSpread => RGBColor(227, 119, 194),
        ExplorePolicy::InfoGainTemperedRobust => RGBColor(188, 189, 34),
        ExplorePolicy::LogLoss => RGBColor(0, 0, 0),
        ExplorePolicy::LogLossRobust => RGBColor(0, 128, 128),
        ExplorePolicy::LogLossMixed => RGBColor(128, 0, 0),
        ExplorePolicy::InfoGainBlocked => RGBColor(255, 187, 120),
        ExplorePolicy::InfoGainConfirmed => RGBColor(0, 0, 205),
        ExplorePolicy::InfoGainConfirmedRobust => RGBColor(34, 139, 34),
        ExplorePolicy::InfoGainReliable => RGBColor(199, 21, 133),
        ExplorePolicy::InfoGainReliableRobust => RGBColor(184, 134, 11),
        ExplorePolicy::InfoGainSession => RGBColor(65, 105, 225),
        ExplorePolicy::InfoGainSessionSpread => RGBColor(138, 43, 226),
        ExplorePolicy::InfoGainSessionRobust => RGBColor(210, 105, 30),
    }
}

pub(super) fn results_csv(rows: &[ExploreRow]) -> Result<Vec<u8>> {
    let err = csv_err("results.csv");
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(RESULTS_COLUMNS).map_err(&err)?;
    for r in rows {
        w.write_record([
            "simulated".to_string(),
            r.policy.name().to_string(),
            r.theta.to_string(),
            r.contacts.n.to_string(),
            r.contacts.mean().to_string(),
            r.contacts.se().to_string(),
            r.error.mean().to_string(),
            r.error.se().to_string(),
            r.capped.to_string(),
        ])
        .map_err(&err)?;
    }
    w.into_inner().map_err(|e| ExperimentError::WriteFailed {
        path: "results.csv".into(),
        reason: e.to_string(),
    })
}

pub(super) fn draw(
    out: &OutputDir,
    s: &ExploreSetup,
    rows: &[ExploreRow],
    cal: &[Calibration],
) -> Result<Vec<(String, String)>> {
    let mut policies: Vec<ExplorePolicy> = Vec::new();
    for r in rows {
        if !policies.contains(&r.policy) {
            policies.push(r.policy);
        }
    }
    let line = |p: ExplorePolicy, f: &dyn Fn(&ExploreRow) -> (f64, f64, f64)| Series {
        label: p.name().into(),
        colour: colour(p),
        points: rows.iter().filter(|r| r.policy == p).map(f).collect(),
        width: 2,
        alpha: 1.0,
    };
    let panel = |title: &str, x: &str, y: &str, f: &dyn Fn(&ExploreRow) -> (f64, f64, f64)| Panel {
        title: title.into(),
        x_label: x.into(),
        y_label: y.into(),
        series: policies.iter().map(|&p| line(p, f)).collect(),
        legend: true,
    };
    let mut figs = Vec::new();
    draw_panels(
        &out.file("fig_error_contacts.svg"),
        &[
            panel("A  error", "belief threshold", "error", &|r| {
                (r.theta, r.error.mean(), r.error.se())
            }),
            panel("B  contacts", "belief threshold", "mean contacts", &|r| {
                (r.theta, r.contacts.mean(), r.contacts.se())
            }),
        ],
        1,
        2,
        (520, 380),
    )?;
    figs.push((
        "fig_error_contacts.svg".into(),
        "Error (A) and mean contacts (B) against the belief threshold, as paper 002 Fig. 6 (test split replayed; bands +/- 1 SE).".into(),
    ));
    draw_panels(
        &out.file("fig_error_vs_contacts.svg"),
        &[panel(
            "error at equal cost",
            "mean contacts",
            "error",
            &|r| (r.contacts.mean(), r.error.mean(), r.error.se()),
        )],
        1,
        1,
        (620, 420),
    )?;
    figs.push((
        "fig_error_vs_contacts.svg".into(),
        "Error against mean contacts, one point per threshold: lower-left is better.".into(),
    ));
    let axis = format!("{} ({})", s.axis_name, s.axis_unit);
    let acc = |label: &str, c: RGBColor, f: fn(&PerAction) -> f64| Series {
        label: label.into(),
        colour: c,
        points: s.per_action.iter().map(|a| (a.value, f(a), 0.0)).collect(),
        width: 2,
        alpha: 1.0,
    };
    draw_panels(
        &out.file("fig_per_action.svg"),
        &[Panel {
            title: "single-contact accuracy per action".into(),
            x_label: axis,
            y_label: "accuracy".into(),
            series: vec![
                acc("training split, held out", RGBColor(31, 119, 180), |a| {
                    a.train_cv
                }),
                acc("test split", RGBColor(214, 39, 40), |a| a.test),
            ],
            legend: true,
        }],
        1,
        1,
        (820, 380),
    )?;
    figs.push((
        "fig_per_action.svg".into(),
        format!(
            "Single-contact accuracy of each action: cross-validated on the training split (what the explorer can know) and on the test split (what it meets). Chance {:.2}.",
            1.0 / s.n_id as f64
        ),
    ));
    if !cal.is_empty() {
        let mut series: Vec<Series> = cal
            .iter()
            .map(|c| Series {
                label: c.policy.name().into(),
                colour: colour(c.policy),
                points: c.bins.iter().map(|b| (b.0, b.1, 0.0)).collect(),
                width: 2,
                alpha: 1.0,
            })
            .collect();
        let hi = cal
            .iter()
            .flat_map(|c| c.bins.iter().map(|b| b.0))
            .fold(0.0, f64::max);
        series.push(Series {
            label: "predicted = realised".into(),
            colour: RGBColor(0, 0, 0),
            points: vec![(0.0, 0.0, 0.0), (hi, hi, 0.0)],
            width: 1,
            alpha: 0.5,
        });
        draw_panels(
            &out.file("fig_calibration.svg"),
            &[Panel {
                title: "calibration of information gain".into(),
                x_label: "predicted entropy reduction (nats)".into(),
                y_label: "realised entropy reduction (nats)".into(),
                series,
                legend: true,
            }],
            1,
            1,
            (620, 420),
        )?;
        figs.push((
            "fig_calibration.svg".into(),
            "Predicted (held-out training rows) vs realised (test split) entropy reduction per contact, mean per bin of equal counts.".into(),
        ));
    }
    Ok(figs)
}
