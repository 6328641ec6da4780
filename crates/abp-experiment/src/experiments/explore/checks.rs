//! The check table of the exploration experiment.

use super::ExplorePolicy;
use super::trials::ExploreRow;
use crate::check::Check;

pub(super) fn find(rows: &[ExploreRow], p: ExplorePolicy, theta: f64) -> Option<&ExploreRow> {
    rows.iter().find(|r| r.policy == p && r.theta == theta)
}

/// The check table of issue 12 (paper 002's findings as they should hold on any data).
pub(super) fn checks(rows: &[ExploreRow]) -> Vec<Check> {
    let mut out = Vec::new();
    let thetas: Vec<f64> = rows
        .iter()
        .filter(|r| r.policy == ExplorePolicy::Random)
        .map(|r| r.theta)
        .collect();
    let Some(&top) = thetas.last() else {
        return out;
    };
    let mut policies: Vec<ExplorePolicy> = Vec::new();
    for r in rows {
        if !matches!(r.policy, ExplorePolicy::Random | ExplorePolicy::BestFixed)
            && !policies.contains(&r.policy)
        {
            policies.push(r.policy);
        }
    }
    for p in policies {
        let mut worse = Vec::new();
        for &t in &thetas {
            let (Some(r), Some(q)) = (find(rows, ExplorePolicy::Random, t), find(rows, p, t))
            else {
                continue;
            };
            let se = (r.error.se().powi(2) + q.error.se().powi(2)).sqrt();
            if q.error.mean() > r.error.mean() + 2.0 * se {
                worse.push(format!(
                    "{t}: {:.4} vs {:.4}",
                    q.error.mean(),
                    r.error.mean()
                ));
            }
        }
        out.push(Check {
            name: format!(
                "{} at least as accurate as random at every threshold (within 2 SE)",
                p.name()
            ),
            pass: worse.is_empty(),
            detail: if worse.is_empty() {
                format!("{} thresholds", thetas.len())
            } else {
                format!("worse at {}", worse.join("; "))
            },
        });
        if p.is_info_gain()
            && let (Some(r), Some(q)) = (find(rows, ExplorePolicy::Random, top), find(rows, p, top))
        {
            let ratio = q.contacts.mean() / r.contacts.mean();
            out.push(Check {
                name: format!("{} at most 1.1x random's mean contacts at {top}", p.name()),
                pass: ratio <= 1.1,
                detail: format!(
                    "{:.2} vs {:.2} contacts ({ratio:.2}x); error {:.4} vs {:.4}",
                    q.contacts.mean(),
                    r.contacts.mean(),
                    q.error.mean(),
                    r.error.mean()
                ),
            });
        }
    }
    out
}
