//! The findings of paper 000 Sec. V, checked on a sweep's results (the report's check table).
//!
//! 1. Fully active fixation gives at least 3x smaller mean horizontal location
//!    error than passive at `theta_id = 0.9` (paper: 1.7 mm -> 0.4 mm).
//! 2. Errors fall as `theta_loc` goes from 1 (passive) through weakly active to 0
//!    (monotone within standard errors) at `theta_id = 0.9`.
//! 3. Relocation noise with `sigma` 1-2 lowers decision time at equal
//!    `theta_id` and improves acuity at equal mean decision time.
//! 4. Decision time rises steeply with `theta_id` (paper: 1-2 contacts below
//!    0.5, about 10 at 0.9).

use abp_core::ClassSpace;

use crate::montecarlo::{OutcomeStats, SteeringResult};
use crate::report::Check;

const THETA: f64 = 0.9;

fn at(r: &SteeringResult, theta: f64) -> Option<&OutcomeStats> {
    r.theta_id
        .iter()
        .position(|&t| (t - theta).abs() < 1e-9)
        .map(|j| &r.overall[j])
}

fn find(
    results: &[SteeringResult],
    pred: impl Fn(&SteeringResult) -> bool,
) -> Option<&SteeringResult> {
    results.iter().find(|r| pred(r))
}

fn missing(name: &str, what: &str) -> Check {
    Check {
        name: name.into(),
        pass: false,
        detail: format!("not checkable: the sweep has no {what}"),
    }
}

/// Interpolates `err(taps)` along a curve of `(mean taps, error)` points, sorted by taps.
pub(super) fn interpolate(curve: &[(f64, f64)], x: f64) -> Option<f64> {
    curve
        .windows(2)
        .find(|w| w[0].0 <= x && x <= w[1].0)
        .map(|w| {
            let (x0, y0, x1, y1) = (w[0].0, w[0].1, w[1].0, w[1].1);
            if x1 - x0 < 1e-12 {
                y0.min(y1)
            } else {
                y0 + (y1 - y0) * (x - x0) / (x1 - x0)
            }
        })
}

/// Checks findings 1-4 of paper 000 on `results`.
pub fn solid_checks(space: &ClassSpace, results: &[SteeringResult]) -> Vec<Check> {
    let mut checks = Vec::new();
    if space.location().n_axes() == 0 {
        return checks;
    }
    let axis0 = &space.location().axes()[0];
    let passive = find(results, |r| r.steering.policy_name() == "passive");
    let active = find(results, |r| r.steering.policy_name() == "active");
    // 1.
    let name1 = format!(
        "1. active >= 3x smaller {} error than passive at theta_id = {THETA}",
        axis0.name
    );
    checks.push(match (passive.and_then(|r| at(r, THETA)), active.and_then(|r| at(r, THETA))) {
        (Some(p), Some(a)) => {
            let (ep, ea) = (p.err_loc[0].mean(), a.err_loc[0].mean());
            Check {
                name: name1,
                pass: ep >= 3.0 * ea,
                detail: format!(
                    "passive {ep:.3} {u} ({:.1} contacts), active {ea:.3} {u} ({:.1} contacts): ratio {:.1} (paper 1.7 -> 0.4 mm)",
                    p.taps.mean(),
                    a.taps.mean(),
                    ep / ea.max(1e-12),
                    u = axis0.unit
                ),
            }
        }
        _ => missing(&name1, "passive and active runs at theta_id = 0.9"),
    });
    // 2.
    let name2 =
        format!("2. errors fall as theta_loc goes 1 -> 0 (theta_id = {THETA}, within 2 SE)");
    let mut chain: Vec<(f64, &OutcomeStats)> = results
        .iter()
        .filter(|r| {
            r.steering.sigma() == 0.0
                && matches!(r.steering, crate::config::Steering::Fixation { .. })
        })
        .filter_map(|r| at(r, THETA).map(|s| (r.steering.theta_loc(), s)))
        .collect();
    chain.sort_by(|a, b| b.0.total_cmp(&a.0));
    if chain.len() < 2 {
        checks.push(missing(&name2, "two or more theta_loc values"));
    } else {
        let mut violations = Vec::new();
        let measures = space.location().n_axes() + 1;
        for m in 0..measures {
            let get = |s: &OutcomeStats| {
                if m < s.err_loc.len() {
                    s.err_loc[m]
                } else {
                    s.err_id
                }
            };
            for w in chain.windows(2) {
                let (a, b) = (get(w[0].1), get(w[1].1));
                let tol = 2.0 * (a.se().powi(2) + b.se().powi(2)).sqrt();
                if b.mean() > a.mean() + tol {
                    violations.push(format!(
                        "measure {m}: theta_loc {} -> {}: {:.3} -> {:.3}",
                        w[0].0,
                        w[1].0,
                        a.mean(),
                        b.mean()
                    ));
                }
            }
        }
        let first = chain.first().map(|c| c.1);
        let last = chain.last().map(|c| c.1);
        let overall = match (first, last) {
            (Some(f), Some(l)) => l.err_loc[0].mean() < f.err_loc[0].mean(),
            _ => false,
        };
        checks.push(Check {
            name: name2,
            pass: violations.is_empty() && overall,
            detail: if violations.is_empty() {
                format!(
                    "{} error over theta_loc {:?}: {:?}",
                    axis0.name,
                    chain.iter().map(|c| c.0).collect::<Vec<_>>(),
                    chain
                        .iter()
                        .map(|c| (c.1.err_loc[0].mean() * 1000.0).round() / 1000.0)
                        .collect::<Vec<_>>()
                )
            } else {
                violations.join("; ")
            },
        });
    }
    // 3.
    let name3 =
        "3. noise sigma 1-2: fewer contacts at equal theta_id, better acuity at equal contacts"
            .to_string();
    match active {
        None => checks.push(missing(&name3, "noise-free active run")),
        Some(act) => {
            let mut curve: Vec<(f64, f64)> = act
                .overall
                .iter()
                .map(|s| (s.taps.mean(), s.err_loc[0].mean()))
                .collect();
            curve.sort_by(|a, b| a.0.total_cmp(&b.0));
            let noisy: Vec<&SteeringResult> = results
                .iter()
                .filter(|r| r.steering.policy_name() == "active-noise" && r.steering.sigma() <= 2.0)
                .collect();
            if noisy.is_empty() {
                checks.push(missing(&name3, "noisy run with sigma 1 or 2"));
            } else {
                let mut pass = true;
                let mut details = Vec::new();
                for r in noisy {
                    let (Some(n), Some(a)) = (at(r, THETA), at(act, THETA)) else {
                        continue;
                    };
                    let faster = n.taps.mean() < a.taps.mean();
                    let reference = interpolate(&curve, n.taps.mean());
                    let better = reference.is_some_and(|e| n.err_loc[0].mean() < e);
                    pass &= faster && better;
                    details.push(format!(
                        "sigma {}: {:.2} vs {:.2} contacts; {} error {:.3} vs noise-free {} at equal contacts",
                        r.steering.sigma(),
                        n.taps.mean(),
                        a.taps.mean(),
                        axis0.name,
                        n.err_loc[0].mean(),
                        reference.map_or("n/a".into(), |e| format!("{e:.3}"))
                    ));
                }
                checks.push(Check {
                    name: name3,
                    pass: pass && !details.is_empty(),
                    detail: details.join("; "),
                });
            }
        }
    }
    // 4. The paper's statement covers every theta_loc ("varying theta_loc does not
    // appreciably affect decision time"), so it is checked on passive and active alike.
    let name4 = "4. decision time rises steeply with theta_id (<= 2.5 contacts below 0.5, >= 3x that at 0.9), passive and active".to_string();
    let runs: Vec<&SteeringResult> = [passive, active].into_iter().flatten().collect();
    if runs.is_empty() {
        checks.push(missing(&name4, "passive or active run"));
    } else {
        let mut pass = true;
        let mut details = Vec::new();
        for r in runs {
            let low: Vec<f64> = r
                .theta_id
                .iter()
                .zip(&r.overall)
                .filter(|(t, _)| **t < 0.5)
                .map(|(_, s)| s.taps.mean())
                .collect();
            let low_max = low.iter().copied().fold(0.0, f64::max);
            match (
                at(r, 0.5).map(|s| s.taps.mean()),
                at(r, THETA).map(|s| s.taps.mean()),
            ) {
                (Some(t5), Some(t9)) => {
                    pass &= !low.is_empty() && low_max <= 2.5 && t9 >= 3.0 * t5;
                    details.push(format!(
                        "{}: max {low_max:.2} contacts below 0.5, {t5:.2} at 0.5, {t9:.2} at 0.9",
                        r.steering.policy_name()
                    ));
                }
                _ => {
                    pass = false;
                    details.push(format!(
                        "{}: thresholds 0.5 and 0.9 missing",
                        r.steering.policy_name()
                    ));
                }
            }
        }
        details.push("paper: 1-2 below 0.5, ~10 at 0.9".into());
        checks.push(Check {
            name: name4,
            pass,
            detail: details.join("; "),
        });
    }
    checks
}
