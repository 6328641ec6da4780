//! The findings of paper 002 Sec. 3 (and the information-gain comparison),
//! checked on a hand sweep's results: the check table of its report.
//!
//! Per environment (simulated = replay, live = the hand simulator in closed loop):
//!
//! 1. Intrinsic motivation is at least as accurate as random exploration at
//!    every threshold (error not above random's by more than 2 combined SE).
//! 2. Intrinsic motivation is clearly more accurate than random exploration at
//!    the highest threshold (random's error above intrinsic's by more than 2 SE;
//!    paper: 23.8 % vs 0 % simulated, 10 % vs 0 % on the robot).
//! 3. Information gain is at least as accurate as intrinsic motivation at equal
//!    mean contacts (intrinsic's error interpolated at information gain's mean
//!    contacts, within 2 combined SE, wherever the contact ranges overlap).

use super::montecarlo::{HandBlock, HandEnvironmentKind, HandStats};
use super::policy::HandPolicy;
use super::results::HandResults;
use crate::check::Check;
use crate::evidence::Effect;
use crate::evidence_stats::RunEffect;

fn pct(v: f64) -> String {
    format!("{:.1} %", 100.0 * v)
}

fn tol(a: &HandStats, b: &HandStats) -> f64 {
    2.0 * (a.error.se().powi(2) + b.error.se().powi(2)).sqrt()
}

fn missing(name: String, what: &str) -> Check {
    Check {
        name,
        pass: false,
        detail: format!("not checkable: the sweep has no {what}"),
    }
}

/// Paper 002's errors at the highest threshold (0.999): (random, intrinsic).
fn paper_at_top(env: HandEnvironmentKind) -> &'static str {
    match env {
        HandEnvironmentKind::Simulated => "paper Fig. 7: 23.8 % (random) vs 0 % (active)",
        HandEnvironmentKind::Live => "paper Fig. 8 (robot): 10 % vs 0 %",
    }
}

/// Pairs the thresholds the two blocks share.
fn shared<'a>(a: &'a HandBlock, b: &'a HandBlock) -> Vec<(f64, &'a HandStats, &'a HandStats)> {
    a.theta
        .iter()
        .zip(&a.stats)
        .filter_map(|(&t, sa)| {
            b.theta
                .iter()
                .position(|&u| u == t)
                .map(|j| (t, sa, &b.stats[j]))
        })
        .collect()
}

fn at_least_as_accurate(env: HandEnvironmentKind, random: &HandBlock, im: &HandBlock) -> Check {
    let pairs = shared(random, im);
    let name = format!(
        "{}: intrinsic motivation at least as accurate as random exploration at every threshold (within 2 SE)",
        env.name()
    );
    if pairs.is_empty() {
        return missing(name, "shared thresholds");
    }
    let worse: Vec<_> = pairs
        .iter()
        .filter(|(_, r, i)| i.error.mean() - r.error.mean() > tol(r, i))
        .collect();
    let (t, r, i) = pairs
        .iter()
        .max_by(|a, b| {
            (a.2.error.mean() - a.1.error.mean()).total_cmp(&(b.2.error.mean() - b.1.error.mean()))
        })
        .copied()
        .unwrap_or(pairs[0]);
    let mean_gap: f64 = pairs
        .iter()
        .map(|(_, r, i)| r.error.mean() - i.error.mean())
        .sum::<f64>()
        / pairs.len() as f64;
    Check {
        name,
        pass: worse.is_empty(),
        detail: format!(
            "{} of {} thresholds worse beyond 2 SE; closest (or worst) at theta {t}: random {} +/- {}, intrinsic {} +/- {}; mean error gap (random - intrinsic) over thresholds {}",
            worse.len(),
            pairs.len(),
            pct(r.error.mean()),
            pct(r.error.se()),
            pct(i.error.mean()),
            pct(i.error.se()),
            pct(mean_gap)
        ),
    }
}

fn clearly_better_at_top(env: HandEnvironmentKind, random: &HandBlock, im: &HandBlock) -> Check {
    let pairs = shared(random, im);
    let name = format!(
        "{}: intrinsic motivation clearly more accurate than random at the highest threshold",
        env.name()
    );
    let Some(&(t, r, i)) = pairs.last() else {
        return missing(name, "shared thresholds");
    };
    let gap = r.error.mean() - i.error.mean();
    Check {
        name,
        pass: gap > tol(r, i),
        detail: format!(
            "theta {t}: random {} +/- {} ({:.2} contacts), intrinsic {} +/- {} ({:.2} contacts); gap {} vs 2 SE {} ({})",
            pct(r.error.mean()),
            pct(r.error.se()),
            r.contacts.mean(),
            pct(i.error.mean()),
            pct(i.error.se()),
            i.contacts.mean(),
            pct(gap),
            pct(tol(r, i)),
            paper_at_top(env)
        ),
    }
}

/// `(mean contacts, error, error SE)` of every threshold, sorted by contacts.
fn curve(b: &HandBlock) -> Vec<(f64, f64, f64)> {
    let mut c: Vec<_> = b
        .stats
        .iter()
        .map(|s| (s.contacts.mean(), s.error.mean(), s.error.se()))
        .collect();
    c.sort_by(|a, b| a.0.total_cmp(&b.0));
    c
}

/// Linear interpolation of `(error, se)` at `x` along a curve sorted by contacts.
fn interpolate(curve: &[(f64, f64, f64)], x: f64) -> Option<(f64, f64)> {
    curve
        .windows(2)
        .find(|w| w[0].0 <= x && x <= w[1].0)
        .map(|w| {
            let (a, b) = (w[0], w[1]);
            if b.0 - a.0 < 1e-12 {
                (a.1.min(b.1), a.2.max(b.2))
            } else {
                let f = (x - a.0) / (b.0 - a.0);
                (a.1 + f * (b.1 - a.1), a.2 + f * (b.2 - a.2))
            }
        })
}

fn info_gain_vs_intrinsic(env: HandEnvironmentKind, im: &HandBlock, ig: &HandBlock) -> Check {
    let name = format!(
        "{}: information gain at least as accurate as intrinsic motivation at equal mean contacts (within 2 SE)",
        env.name()
    );
    let im_curve = curve(im);
    let mut compared = Vec::new();
    for &(c, e, se) in &curve(ig) {
        if let Some((e_im, se_im)) = interpolate(&im_curve, c) {
            compared.push((c, e, se, e_im, se_im));
        }
    }
    if compared.is_empty() {
        let span = |v: &[(f64, f64, f64)]| {
            format!(
                "{:.2}-{:.2}",
                v.first().map_or(0.0, |p| p.0),
                v.last().map_or(0.0, |p| p.0)
            )
        };
        return Check {
            name,
            pass: false,
            detail: format!(
                "not checkable: mean contacts do not overlap (information gain {}, intrinsic {})",
                span(&curve(ig)),
                span(&im_curve)
            ),
        };
    }
    let worse = compared
        .iter()
        .filter(|(_, e, se, e_im, se_im)| e - e_im > 2.0 * (se * se + se_im * se_im).sqrt())
        .count();
    let better = compared
        .iter()
        .filter(|(_, e, se, e_im, se_im)| e_im - e > 2.0 * (se * se + se_im * se_im).sqrt())
        .count();
    let mean_diff = compared.iter().map(|p| p.1 - p.3).sum::<f64>() / compared.len() as f64;
    let best = |b: &HandBlock| {
        b.stats
            .iter()
            .zip(&b.theta)
            .min_by(|a, b| a.0.error.mean().total_cmp(&b.0.error.mean()))
            .map(|(s, &t)| {
                format!(
                    "{} at {:.2} contacts (theta {t})",
                    pct(s.error.mean()),
                    s.contacts.mean()
                )
            })
            .unwrap_or_default()
    };
    Check {
        name,
        pass: worse == 0,
        detail: format!(
            "{} information-gain points inside intrinsic's contact range: {better} better, {worse} worse beyond 2 SE; mean error difference (info gain - intrinsic) {}; lowest error: info gain {}, intrinsic {}",
            compared.len(),
            pct(mean_diff),
            best(ig),
            best(im)
        ),
    }
}

/// Checks findings 1-3 in both environments.
pub fn hand_checks(results: &HandResults) -> Vec<Check> {
    let mut checks = Vec::new();
    for env in [HandEnvironmentKind::Simulated, HandEnvironmentKind::Live] {
        // A run without the live environment (`live: None`, or no simulator matches the data) checks the replay only.
        if env == HandEnvironmentKind::Live && results.live.is_empty() {
            continue;
        }
        let random = results.block(env, HandPolicy::Random);
        let im = results.block(env, HandPolicy::Intrinsic);
        let ig = results.block(env, HandPolicy::InfoGain);
        match (random, im) {
            (Some(r), Some(i)) => {
                checks.push(at_least_as_accurate(env, r, i));
                checks.push(clearly_better_at_top(env, r, i));
            }
            _ => checks.push(missing(
                format!("{}: intrinsic motivation vs random exploration", env.name()),
                "random and intrinsic runs",
            )),
        }
        match (im, ig) {
            (Some(i), Some(g)) => checks.push(info_gain_vs_intrinsic(env, i, g)),
            _ => checks.push(missing(
                format!("{}: information gain vs intrinsic motivation", env.name()),
                "intrinsic and information-gain runs",
            )),
        }
    }
    checks
}

/// The effect sizes behind [`hand_checks`] on one run (finding numbers are the
/// positions in its check table): error gaps in percentage points.
pub(crate) fn hand_effects(results: &HandResults) -> Vec<Effect> {
    let mut out = Vec::new();
    let mut finding = 0;
    let mut push = |finding: usize, name: String, bar: &str, value: f64, se: Option<f64>| {
        out.push(Effect {
            finding,
            name,
            bar: bar.into(),
            run: RunEffect { value, se },
        });
    };
    for env in [HandEnvironmentKind::Simulated, HandEnvironmentKind::Live] {
        let e = env.name();
        let random = results.block(env, HandPolicy::Random);
        let im = results.block(env, HandPolicy::Intrinsic);
        let ig = results.block(env, HandPolicy::InfoGain);
        match (random, im) {
            (Some(r), Some(i)) => {
                let pairs = shared(r, i);
                finding += 1;
                if !pairs.is_empty() {
                    let gap = pairs
                        .iter()
                        .map(|(_, r, i)| r.error.mean() - i.error.mean())
                        .sum::<f64>()
                        / pairs.len() as f64;
                    push(
                        finding,
                        format!("{e}: mean error gap random - intrinsic over thresholds (points)"),
                        "not below 0 beyond 2 SE at any threshold",
                        100.0 * gap,
                        None,
                    );
                }
                finding += 1;
                if let Some(&(_, r, i)) = pairs.last() {
                    push(
                        finding,
                        format!(
                            "{e}: error gap random - intrinsic at the highest threshold (points)"
                        ),
                        "> 2 SE",
                        100.0 * (r.error.mean() - i.error.mean()),
                        Some(100.0 * tol(r, i) / 2.0),
                    );
                }
            }
            _ => finding += 1,
        }
        finding += 1;
        if let (Some(i), Some(g)) = (im, ig) {
            let im_curve = curve(i);
            let diffs: Vec<f64> = curve(g)
                .iter()
                .filter_map(|&(c, e, _)| interpolate(&im_curve, c).map(|(e_im, _)| e - e_im))
                .collect();
            if !diffs.is_empty() {
                push(
                    finding,
                    format!(
                        "{e}: mean error difference info gain - intrinsic at equal contacts (points)"
                    ),
                    "not above 0 beyond 2 SE anywhere",
                    100.0 * diffs.iter().sum::<f64>() / diffs.len() as f64,
                    None,
                );
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolation_is_linear_and_bounded() {
        let c = [(1.0, 0.4, 0.01), (3.0, 0.2, 0.03)];
        let (e, se) = interpolate(&c, 2.0).unwrap();
        assert!((e - 0.3).abs() < 1e-12 && (se - 0.02).abs() < 1e-12);
        assert!(interpolate(&c, 0.5).is_none());
        assert!(interpolate(&c, 3.5).is_none());
    }
}
