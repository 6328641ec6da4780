//! The findings of paper 000 Sec. V, checked on a sweep's results (the report's check table).
//!
//! 1. Fully active fixation gives at least 3x smaller mean horizontal location
//!    error than passive at `theta_id = 0.9` (paper: 1.7 mm -> 0.4 mm).
//! 2. Errors fall as `theta_loc` goes from 1 (passive) through weakly active to 0
//!    at `theta_id = 0.9`: the weighted least-squares slope of the horizontal
//!    error against `theta_loc` has its 95 % interval above 0, and no error
//!    measure has a slope significantly below 0. One test per measure, so a
//!    plateau near `theta_loc = 0` does not fail by chance as a chain of
//!    pairwise comparisons does (`docs/simulators.md`).
//! 3. Relocation noise with `sigma` 1-2 lowers decision time at equal
//!    `theta_id` and improves acuity at equal mean decision time.
//! 4. Decision time rises steeply with `theta_id` (paper: 1-2 contacts below
//!    0.5, about 10 at 0.9).

use abp_core::ClassSpace;

use crate::check::Check;
use crate::evidence::Effect;
use crate::evidence_stats::{LEVEL, RunEffect, Trend, weighted_slope};
use crate::montecarlo::{OutcomeStats, SteeringResult};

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

/// The noise-free fixation runs at `theta_id = 0.9`, by `theta_loc` descending.
fn theta_loc_chain(results: &[SteeringResult]) -> Vec<(f64, &OutcomeStats)> {
    let mut chain: Vec<(f64, &OutcomeStats)> = results
        .iter()
        .filter(|r| {
            r.steering.sigma() == 0.0
                && matches!(r.steering, crate::steering::Steering::Fixation { .. })
        })
        .filter_map(|r| at(r, THETA).map(|s| (r.steering.theta_loc(), s)))
        .collect();
    chain.sort_by(|a, b| b.0.total_cmp(&a.0));
    chain
}

/// Names of the error measures: the location axes, then the identity.
fn measure_names(space: &ClassSpace) -> Vec<String> {
    let mut names: Vec<String> = space
        .location()
        .axes()
        .iter()
        .map(|a| a.name.clone())
        .collect();
    names.push("id".into());
    names
}

/// `(theta_loc, error, SE)` of measure `m` (location axes first, then identity) along `chain`.
fn chain_points(chain: &[(f64, &OutcomeStats)], m: usize) -> Vec<(f64, f64, f64)> {
    chain
        .iter()
        .map(|(t, s)| {
            let e = s.err_loc.get(m).unwrap_or(&s.err_id);
            (*t, e.mean(), e.se())
        })
        .collect()
}

/// SE of `a / b` from the SEs of `a` and `b` (delta method, independent).
fn ratio_se(a: f64, sa: f64, b: f64, sb: f64) -> f64 {
    (a / b).abs() * ((sa / a).powi(2) + (sb / b).powi(2)).sqrt()
}

/// The effect sizes of findings 1-4 on one run's `results` (those it can compute).
pub(crate) fn solid_effects(space: &ClassSpace, results: &[SteeringResult]) -> Vec<Effect> {
    let mut out = Vec::new();
    if space.location().n_axes() == 0 {
        return out;
    }
    let axis0 = &space.location().axes()[0];
    let u = &axis0.unit;
    let mut push = |finding: usize, name: String, bar: &str, value: f64, se: f64| {
        out.push(Effect {
            finding,
            name,
            bar: bar.into(),
            run: RunEffect {
                value,
                se: Some(se),
            },
        });
    };
    let passive = find(results, |r| r.steering.policy_name() == "passive");
    let active = find(results, |r| r.steering.policy_name() == "active");
    if let (Some(p), Some(a)) = (
        passive.and_then(|r| at(r, THETA)),
        active.and_then(|r| at(r, THETA)),
    ) {
        let (ep, ea) = (p.err_loc[0], a.err_loc[0]);
        push(
            1,
            format!("passive / active {} error at theta_id {THETA}", axis0.name),
            ">= 3",
            ep.mean() / ea.mean().max(1e-12),
            ratio_se(ep.mean(), ep.se(), ea.mean().max(1e-12), ea.se()),
        );
    }
    let chain = theta_loc_chain(results);
    if let Some(t) = weighted_slope(&chain_points(&chain, 0)) {
        push(
            2,
            format!(
                "slope of {} error against theta_loc ({u} per unit)",
                axis0.name
            ),
            "> 0",
            t.slope,
            t.se,
        );
    }
    if let Some(act) = active {
        let mut curve: Vec<(f64, f64, f64)> = act
            .overall
            .iter()
            .map(|s| (s.taps.mean(), s.err_loc[0].mean(), s.err_loc[0].se()))
            .collect();
        curve.sort_by(|a, b| a.0.total_cmp(&b.0));
        let means: Vec<(f64, f64)> = curve.iter().map(|c| (c.0, c.1)).collect();
        let ses: Vec<(f64, f64)> = curve.iter().map(|c| (c.0, c.2)).collect();
        for r in results
            .iter()
            .filter(|r| r.steering.policy_name() == "active-noise" && r.steering.sigma() <= 2.0)
        {
            let (Some(n), Some(a)) = (at(r, THETA), at(act, THETA)) else {
                continue;
            };
            let sigma = r.steering.sigma();
            push(
                3,
                format!("sigma {sigma}: contacts saved at theta_id {THETA}"),
                "> 0",
                a.taps.mean() - n.taps.mean(),
                (a.taps.se().powi(2) + n.taps.se().powi(2)).sqrt(),
            );
            let x = n.taps.mean();
            if let (Some(e), Some(se)) = (interpolate(&means, x), interpolate(&ses, x)) {
                push(
                    3,
                    format!(
                        "sigma {sigma}: {} error below noise-free at equal contacts ({u})",
                        axis0.name
                    ),
                    "> 0",
                    e - n.err_loc[0].mean(),
                    (se.powi(2) + n.err_loc[0].se().powi(2)).sqrt(),
                );
            }
        }
    }
    for r in [passive, active].into_iter().flatten() {
        let policy = r.steering.policy_name();
        if let Some((_, s)) = r
            .theta_id
            .iter()
            .zip(&r.overall)
            .filter(|(t, _)| **t < 0.5)
            .max_by(|a, b| a.1.taps.mean().total_cmp(&b.1.taps.mean()))
        {
            push(
                4,
                format!("{policy}: most contacts below theta_id 0.5"),
                "<= 2.5",
                s.taps.mean(),
                s.taps.se(),
            );
        }
        if let (Some(t5), Some(t9)) = (at(r, 0.5), at(r, THETA)) {
            push(
                4,
                format!("{policy}: contacts at theta_id {THETA} / at 0.5"),
                ">= 3",
                t9.taps.mean() / t5.taps.mean().max(1e-12),
                ratio_se(
                    t9.taps.mean(),
                    t9.taps.se(),
                    t5.taps.mean().max(1e-12),
                    t5.taps.se(),
                ),
            );
        }
    }
    out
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
    // 2. One trend test per error measure instead of pairwise comparisons
    // between neighbouring theta_loc values (36 of them at the paper's 13 values x 3
    // measures, each a 2 % false alarm once the errors flatten out).
    let name2 = format!(
        "2. errors fall as theta_loc goes 1 -> 0 (theta_id = {THETA}; slope of error against theta_loc, {:.0} % interval above 0, no measure rising)",
        100.0 * LEVEL
    );
    let chain = theta_loc_chain(results);
    if chain.len() < 2 {
        checks.push(missing(&name2, "two or more theta_loc values"));
    } else {
        let names = measure_names(space);
        let trends: Vec<Option<Trend>> = (0..names.len())
            .map(|m| weighted_slope(&chain_points(&chain, m)))
            .collect();
        let x_rises = trends[0].is_some_and(|t| t.rises());
        let rising: Vec<&str> = trends
            .iter()
            .zip(&names)
            .filter(|(t, _)| t.is_some_and(|t| t.falls()))
            .map(|(_, n)| n.as_str())
            .collect();
        let slopes: Vec<String> = trends
            .iter()
            .zip(&names)
            .map(|(t, n)| match t {
                Some(t) => format!("{n} {}", t.interval.show(3)),
                None => format!("{n} n/a"),
            })
            .collect();
        checks.push(Check {
            name: name2,
            pass: x_rises && rising.is_empty(),
            detail: format!(
                "slope per unit theta_loc (weighted least squares over {} theta_loc values): {}; {}; {} error over theta_loc {:?}: {:?}",
                chain.len(),
                slopes.join(", "),
                if rising.is_empty() {
                    "no measure rises towards theta_loc 0".to_string()
                } else {
                    format!("rising towards theta_loc 0: {}", rising.join(", "))
                },
                axis0.name,
                chain.iter().map(|c| c.0).collect::<Vec<_>>(),
                chain
                    .iter()
                    .map(|c| (c.1.err_loc[0].mean() * 1000.0).round() / 1000.0)
                    .collect::<Vec<_>>()
            ),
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

#[cfg(test)]
mod tests {
    use abp_core::stream_rng;
    use rand::RngExt;

    use super::*;
    use crate::MeanSe;
    use crate::source::paper_thresholds;
    use crate::steering::Steering;

    /// A SE of `se` and a mean of `mean` from two values.
    fn stat(mean: f64, se: f64) -> MeanSe {
        let mut m = MeanSe::default();
        m.push(mean - se);
        m.push(mean + se);
        m
    }

    /// Noise-free fixation runs over the paper's `theta_loc` values with errors
    /// `f(theta_loc) + noise` at `theta_id` 0.9 (the only threshold).
    fn chain(f: impl Fn(f64) -> f64, se: f64, seed: u64) -> Vec<SteeringResult> {
        chain_with(f, |_| 0.1, |_| 0.5, se, seed)
    }

    /// As [`chain`], with the y and identity errors `fy` and `fid` of `theta_loc`.
    fn chain_with(
        f: impl Fn(f64) -> f64,
        fy: impl Fn(f64) -> f64,
        fid: impl Fn(f64) -> f64,
        se: f64,
        seed: u64,
    ) -> Vec<SteeringResult> {
        let mut rng = stream_rng(seed, &[5]);
        let mut t = paper_thresholds();
        t.push(1.0);
        t.iter()
            .map(|&theta_loc| {
                // Uniform noise of variance se^2.
                let mut noise = || se * 3f64.sqrt() * (2.0 * rng.random::<f64>() - 1.0);
                let e = f(theta_loc);
                SteeringResult {
                    steering: Steering::Fixation {
                        theta_loc,
                        sigma: 0.0,
                    },
                    theta_id: vec![THETA],
                    overall: vec![OutcomeStats {
                        taps: stat(5.0, 0.1),
                        err_loc: vec![stat(e + noise(), se), stat(fy(theta_loc) + noise(), se)],
                        err_id: stat(fid(theta_loc) + noise(), se),
                        capped: 0,
                    }],
                    per_location: Vec::new(),
                    trajectories: Vec::new(),
                }
            })
            .collect()
    }

    fn space() -> ClassSpace {
        abp_testkit::grid_space(&[20, 10], &["a", "b"])
    }

    fn finding2(results: &[SteeringResult]) -> Check {
        solid_checks(&space(), results)
            .into_iter()
            .find(|c| c.name.starts_with("2."))
            .unwrap()
    }

    #[test]
    fn finding_2_fails_on_a_flat_curve_and_holds_on_a_plateau_that_rises_to_passive() {
        // A flat curve passes by chance in about 2.5 % of draws (one-sided test on
        // x, times the chance that neither other measure falls): at most 5 % of 400
        // (expected 10, SD 3; the 36 pairwise comparisons this replaces fail a
        // flat curve almost always, but also a plateau).
        let flat_passes = (0..400)
            .filter(|&seed| finding2(&chain(|_| 0.05, 0.004, seed)).pass)
            .count();
        assert!(flat_passes <= 20, "{flat_passes} of 400 flat curves pass");
        for seed in 0..20 {
            // Finding 2's shape: a floor near theta_loc 0 (where pairwise 2-SE
            // comparisons fail by chance), rising towards passive.
            let rising = finding2(&chain_with(
                |t| 0.03 + 0.3 * t.powi(3),
                |t| 0.4 + 0.3 * t,
                |t| 0.6 + 0.9 * t,
                0.004,
                seed,
            ));
            assert!(rising.pass, "seed {seed}: {}", rising.detail);
        }
        // An error measure that rises towards theta_loc 0 fails the finding, even
        // when x falls.
        let mut r = chain(|t| 0.03 + 0.3 * t, 0.004, 1);
        for s in &mut r {
            let t = s.steering.theta_loc();
            s.overall[0].err_id = stat(0.9 - 0.4 * t, 0.004);
        }
        let c = finding2(&r);
        assert!(
            !c.pass && c.detail.contains("rising towards theta_loc 0: id"),
            "{}",
            c.detail
        );
        // Effect size: the x slope with its SE.
        let e = solid_effects(&space(), &chain(|t| 0.03 + 0.3 * t, 0.004, 2));
        let slope = e.iter().find(|e| e.finding == 2).unwrap();
        assert!((slope.run.value - 0.3).abs() < 0.03, "{slope:?}");
    }
}
