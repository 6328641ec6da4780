//! This run's acuities at 5 contacts beside those of paper 000 Sec. V (informative:
//! not a check). The paper compares passive, fully active and active perception
//! with relocation noise "for 5 taps": horizontal, vertical and identity mean
//! absolute errors of 1.7 / 0.13 / 0.7 mm, 0.4 / 0.07 / 0.4 mm and 0.1 / 0.02 /
//! 0.1 mm. Each run's errors are interpolated along its (mean contacts, error)
//! curve over `theta_id` at 5 contacts.

use abp_core::ClassSpace;

use super::checks::interpolate;
use crate::montecarlo::{OutcomeStats, SteeringResult};

/// Mean decision time at which paper 000 Sec. V quotes its acuities.
const CONTACTS: f64 = 5.0;

/// Paper 000 Sec. V: `(policy, sigma, [e_loc1, e_loc2, e_id] in mm)`; the noisy
/// row is read at `sigma = 2`, where the paper's improvement levels off.
const PAPER: [(&str, f64, [f64; 3]); 3] = [
    ("passive", 0.0, [1.7, 0.13, 0.7]),
    ("active", 0.0, [0.4, 0.07, 0.4]),
    ("active-noise", 2.0, [0.1, 0.02, 0.1]),
];

/// Error of `measure` (location axes first, then identity) of `r` at `contacts`.
fn error_at(r: &SteeringResult, measure: usize, contacts: f64) -> Option<f64> {
    let get = |s: &OutcomeStats| s.err_loc.get(measure).unwrap_or(&s.err_id).mean();
    let mut curve: Vec<(f64, f64)> = r.overall.iter().map(|s| (s.taps.mean(), get(s))).collect();
    curve.sort_by(|a, b| a.0.total_cmp(&b.0));
    interpolate(&curve, contacts)
}

/// The comparison table (header, rows), or `None` unless the task has the
/// paper's shape: two location axes and an identity with values.
pub(super) fn paper_table(
    space: &ClassSpace,
    results: &[SteeringResult],
) -> Option<(Vec<String>, Vec<Vec<String>>)> {
    let axes = space.location().axes();
    if axes.len() != 2 || space.identity().values.is_none() {
        return None;
    }
    let mut header = vec!["policy".to_string()];
    for name in [axes[0].name.as_str(), axes[1].name.as_str(), "id"] {
        header.push(format!("err {name} at {CONTACTS} contacts (paper)"));
    }
    let rows = PAPER
        .iter()
        .filter_map(|(policy, sigma, paper)| {
            let r = results
                .iter()
                .find(|r| r.steering.policy_name() == *policy && r.steering.sigma() == *sigma)?;
            let mut row = vec![if *sigma > 0.0 {
                format!("{policy} (sigma {sigma})")
            } else {
                policy.to_string()
            }];
            for (m, p) in paper.iter().enumerate() {
                row.push(match error_at(r, m, CONTACTS) {
                    Some(e) => format!("{e:.3} ({p})"),
                    None => format!("n/a: 5 contacts outside this run's range ({p})"),
                });
            }
            Some(row)
        })
        .collect();
    Some((header, rows))
}

#[cfg(test)]
mod tests {
    use abp_core::{Identity, LocationAxis};

    use super::*;
    use crate::config::Steering;
    use crate::stats::MeanSe;

    fn stats(taps: f64, errors: [f64; 3]) -> OutcomeStats {
        let one = |v: f64| {
            let mut m = MeanSe::default();
            m.push(v);
            m
        };
        OutcomeStats {
            taps: one(taps),
            err_loc: vec![one(errors[0]), one(errors[1])],
            err_id: one(errors[2]),
            capped: 0,
        }
    }

    fn run(theta_loc: f64, sigma: f64, points: &[(f64, [f64; 3])]) -> SteeringResult {
        SteeringResult {
            steering: Steering::Fixation { theta_loc, sigma },
            theta_id: (0..points.len()).map(|i| i as f64 / 10.0).collect(),
            overall: points.iter().map(|&(t, e)| stats(t, e)).collect(),
            per_location: Vec::new(),
            trajectories: Vec::new(),
        }
    }

    fn space(values: Option<Vec<f64>>) -> ClassSpace {
        let axes = vec![
            LocationAxis::new("x", "mm", 0.0, 1.0, 4).unwrap(),
            LocationAxis::new("y", "mm", 0.0, 0.4, 2).unwrap(),
        ];
        let identity = Identity::new("d", None, vec!["a".into(), "b".into()], values).unwrap();
        ClassSpace::new(axes, identity).unwrap()
    }

    #[test]
    fn errors_are_read_at_five_contacts_beside_the_papers() {
        let results = vec![
            // Passive: 5 contacts half-way between 2 and 8.
            run(1.0, 0.0, &[(2.0, [1.0, 0.2, 0.8]), (8.0, [0.5, 0.1, 0.6])]),
            // Active: 5 contacts beyond its range.
            run(0.0, 0.0, &[(1.0, [0.3, 0.1, 0.5]), (3.0, [0.2, 0.05, 0.3])]),
            // Noisy at sigma 1 is not the paper's row; sigma 2 is.
            run(0.0, 1.0, &[(4.0, [9.0, 9.0, 9.0]), (6.0, [9.0, 9.0, 9.0])]),
            run(
                0.0,
                2.0,
                &[(4.0, [0.2, 0.04, 0.2]), (6.0, [0.1, 0.02, 0.1])],
            ),
        ];
        let (header, rows) = paper_table(&space(Some(vec![4.0, 6.0])), &results).unwrap();
        assert_eq!(header.len(), 4);
        assert_eq!(
            rows[0],
            ["passive", "0.750 (1.7)", "0.150 (0.13)", "0.700 (0.7)"]
        );
        assert!(rows[1][1].starts_with("n/a"), "{:?}", rows[1]);
        assert_eq!(
            rows[2],
            [
                "active-noise (sigma 2)",
                "0.150 (0.1)",
                "0.030 (0.02)",
                "0.150 (0.1)"
            ]
        );
        // Not the paper's task shape: no table.
        assert!(paper_table(&space(None), &results).is_none());
    }
}
