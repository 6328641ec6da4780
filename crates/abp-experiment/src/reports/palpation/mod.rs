//! The tables, figures and report of an exploration run (the palpation
//! explorer, paper 002 without a simulator): `results.csv`, `per_action.csv`,
//! `calibration.csv`, the figures and `report.html`.

mod figures;

use std::fmt::Write as _;

use crate::Result;
use crate::experiments::explore::{ExploreConfig, ExplorePolicy, ExploreRun, ExploreSplit};
use crate::output::{OutputDir, write_atomic};
use crate::reports::html::Report;
use figures::{draw, results_csv};

/// Writes the tables, figures and report of `run` (of `config`) into `out_dir`.
pub(crate) fn write_palpation(
    out_dir: &OutputDir,
    config: &ExploreConfig,
    run: &ExploreRun,
) -> Result<()> {
    let (s, rows, cal) = (&run.setup, &run.rows, &run.calibration);
    write_atomic(&out_dir.file("results.csv"), &results_csv(&run.rows)?)?;
    let mut per = String::from("action,value,train_cv_accuracy,test_accuracy\n");
    for (a, p) in s.per_action.iter().enumerate() {
        let _ = writeln!(per, "{a},{},{},{}", p.value, p.train_cv, p.test);
    }
    write_atomic(&out_dir.file("per_action.csv"), per.as_bytes())?;
    let mut cal_csv = String::from("policy,bin,mean_predicted,mean_realised,contacts\n");
    for c in cal {
        for (b, (p, r, n)) in c.bins.iter().enumerate() {
            let _ = writeln!(cal_csv, "{},{b},{p},{r},{n}", c.policy.name());
        }
    }
    write_atomic(&out_dir.file("calibration.csv"), cal_csv.as_bytes())?;
    let figs = draw(out_dir, s, rows, cal)?;
    let fixed = &s.per_action[s.best_fixed];
    let mut report = Report::new(
        "abp exploration on recorded data (paper 002 without a simulator)",
        &format!(
            "Data set {}: {} actions on axis `{}` ({}) x {} classes; belief over the classes only; \
             {} ({} trials per policy and threshold, true class drawn uniformly, \
             the same class sequence for every policy); initial exploration {:?} {}; cap {} contacts; \
             information-gain predictor: {} training rows; seed {}; Monte Carlo {:.2} s.",
            s.dataset_dir.display(),
            s.n_act,
            s.axis_name,
            s.axis_unit,
            s.n_id,
            match config.split {
                ExploreSplit::Shipped => "fitted on the training split, the test split replayed",
                ExploreSplit::TrainHalves =>
                    "split check without the test split: fitted on the first half of each class's training recordings, the second half replayed",
                ExploreSplit::Session =>
                    "session adaptation: fitted on the training split; the first half of each class's test recordings (in recorded order) replayed unlabelled by adaptation trials, the second half replayed by every policy",
            },
            config.trials,
            s.initial
                .iter()
                .map(|&a| s.per_action[a].value)
                .collect::<Vec<_>>(),
            s.axis_unit,
            s.max_contacts,
            if s.held_out {
                "held-out (two-fold cross-validation of the training split)"
            } else {
                "in-sample (a class has fewer than two training contacts)"
            },
            config.seed,
            run.monte_carlo_s
        ),
    );
    report.heading("Checks");
    report.checks(&run.checks);
    report.paragraph(&format!(
        "Best fixed action (chosen on the training split by held-out single-contact accuracy): {} = {} {} \
         (training {:.3}, test {:.3}), repeated after the initial exploration: a non-adaptive baseline, not a check.",
        s.axis_name, fixed.value, s.axis_unit, fixed.train_cv, fixed.test
    ));
    report.paragraph(&format!(
        "info-gain-robust draws each action uniformly among the {} untaken actions of best expected gain ({}).",
        s.candidates,
        if s.candidates_by_rule {
            "set on the training split: the actions whose held-out single-contact accuracy is within 2 SE of the best's"
        } else {
            "set by the config's robust_candidates"
        }
    ));
    report.paragraph(&format!(
        "info-gain-blocked draws among the {} best (the same rule on training rows held out in recording order: \
         each half of every class's training contacts scored by a model of the other half). \
         Likelihood exponents of the tempered predictor (log-loss fit on the held-out training rows): {}.",
        s.blocked_candidates,
        temperature_summary(&s.temperatures)
    ));
    if config.policies.iter().any(|p| {
        matches!(
            p,
            ExplorePolicy::InfoGainConfirmed | ExplorePolicy::InfoGainConfirmedRobust
        )
    }) {
        report.paragraph(
            "info-gain-confirmed and info-gain-confirmed-robust follow the information-gain ranking \
             (greedy among untaken actions, or the draw among the k best) with the probability that \
             the model is right about the trial, else draw uniformly among the untaken actions: a \
             Bayesian comparison, per trial and starting at 1/2, of 'the model is right' against \
             'the contacts carry no class information', updated by each contact's predictive \
             likelihood under both.",
        );
    }
    if config.policies.iter().any(|p| {
        matches!(
            p,
            ExplorePolicy::InfoGainReliable | ExplorePolicy::InfoGainReliableRobust
        )
    }) {
        report.paragraph(
            "info-gain-reliable and info-gain-reliable-robust follow the information-gain ranking \
             (greedy among untaken actions, or the draw among the k best) with the posterior mean \
             probability that a contact of the trial is informative, else draw uniformly among the \
             untaken actions: each contact is informative with an unknown probability (uniform prior \
             at the trial's start), its predictive probability the mixture of the model's and the \
             no-information one; the posterior is integrated on 128 equal cells.",
        );
    }
    if let Some(a) = &s.session {
        report.paragraph(&format!(
            "Session adaptation: {} adaptation trials (random exploration without repeats to the \
             highest threshold) on the {} recordings of the adaptation half; {} reached the threshold \
             and label their contacts with their decision ({} of them wrongly, {:.2} %; the true class \
             counts errors only), giving {} predictor rows (distinct recording and label); {} (action, \
             class) pairs without a labelled contact keep their held-out training rows; \
             info-gain-session-robust draws among the {} best.",
            a.trials,
            a.recordings,
            a.labelled,
            a.mislabelled,
            100.0 * a.mislabelled as f64 / a.labelled.max(1) as f64,
            a.rows,
            a.fallback_pairs,
            a.candidates
        ));
    }
    report.heading("Summary");
    let header: Vec<String> = ["policy", "theta", "mean contacts", "error", "capped"]
        .map(String::from)
        .to_vec();
    let mut shown: Vec<f64> = [0.5, 0.9, 0.95, 0.999]
        .into_iter()
        .filter(|t| rows.iter().any(|r| r.theta == *t))
        .collect();
    if shown.is_empty() {
        shown = rows.iter().map(|r| r.theta).take(4).collect();
    }
    let table: Vec<Vec<String>> = rows
        .iter()
        .filter(|r| shown.contains(&r.theta))
        .map(|r| {
            vec![
                r.policy.name().into(),
                r.theta.to_string(),
                format!("{:.2} +/- {:.2}", r.contacts.mean(), r.contacts.se()),
                format!("{:.4} +/- {:.4}", r.error.mean(), r.error.se()),
                r.capped.to_string(),
            ]
        })
        .collect();
    report.table(&header, &table);
    if !cal.is_empty() {
        report.heading("Calibration of information gain (test split)");
        let header: Vec<String> = [
            "policy",
            "bin",
            "mean predicted (nats)",
            "mean realised (nats)",
            "contacts",
        ]
        .map(String::from)
        .to_vec();
        let mut table = Vec::new();
        for c in cal {
            for (b, (p, r, n)) in c.bins.iter().enumerate() {
                table.push(vec![
                    c.policy.name().into(),
                    b.to_string(),
                    format!("{p:.4}"),
                    format!("{r:.4}"),
                    n.to_string(),
                ]);
            }
            table.push(vec![
                c.policy.name().into(),
                "all".into(),
                format!("{:.4}", c.overall.0),
                format!("{:.4}", c.overall.1),
                c.bins.iter().map(|b| b.2).sum::<usize>().to_string(),
            ]);
        }
        report.table(&header, &table);
    }
    report.heading("Figures");
    for (file, caption) in &figs {
        report.figure(file, caption);
    }
    write_atomic(&out_dir.file("report.html"), report.html().as_bytes())?;
    Ok(())
}

/// Minimum, median and maximum of the fitted likelihood exponents, and how many are below 1.
fn temperature_summary(t: &[f64]) -> String {
    let mut v = t.to_vec();
    v.sort_by(f64::total_cmp);
    match (v.first(), v.last()) {
        (Some(lo), Some(hi)) => format!(
            "min {lo:.3}, median {:.3}, max {hi:.3}; {} of {} below 1",
            v[v.len() / 2],
            v.iter().filter(|&&x| x < 1.0).count(),
            v.len()
        ),
        _ => "none".into(),
    }
}
