//! The acuities of paper 000 Fig. 6 / Sec. V (horizontal, vertical and identity
//! error of passive, fully active and noisy active perception) beside this
//! simulator's, at 5 contacts and at `theta_id` 0.9, over one or several runs
//! (informative: not a check). The paper compares passive, fully active and active perception
//! with relocation noise "for 5 taps": horizontal, vertical and identity mean
//! absolute errors of 1.7 / 0.13 / 0.7 mm, 0.4 / 0.07 / 0.4 mm and 0.1 / 0.02 /
//! 0.1 mm. Each run's errors are interpolated along its (mean contacts, error)
//! curve over `theta_id` at 5 contacts.

use abp_core::ClassSpace;

use super::checks::interpolate;
use crate::evidence_stats::{Interval, mean_interval};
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

/// Error of `measure` of `r` at identity threshold `theta`.
fn error_at_theta(r: &SteeringResult, measure: usize, theta: f64) -> Option<f64> {
    r.theta_id
        .iter()
        .position(|&t| (t - theta).abs() < 1e-9)
        .map(|j| {
            let s = &r.overall[j];
            s.err_loc.get(measure).unwrap_or(&s.err_id).mean()
        })
}

/// Identity threshold of the second comparison column (paper 000 Fig. 6: about 10 contacts).
pub(crate) const THETA: f64 = 0.9;

/// One acuity of paper 000 Fig. 6 / Sec. V in one run.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Acuity {
    /// Policy row, e.g. `"active-noise (sigma 2)"`.
    pub(crate) policy: String,
    /// Error measure: an axis name or `"id"`.
    pub(crate) measure: String,
    /// Unit of the measure.
    pub(crate) unit: String,
    /// The paper's value (quoted for 5 taps).
    pub(crate) paper: f64,
    /// This run's error at 5 contacts (`None`: outside the run's range of contacts).
    pub(crate) at_contacts: Option<f64>,
    /// This run's error at `theta_id` 0.9.
    pub(crate) at_theta: Option<f64>,
}

/// Every acuity the paper quotes, for one run, or `None` unless the task has the
/// paper's shape: two location axes and an identity with values.
pub(crate) fn acuities(space: &ClassSpace, results: &[SteeringResult]) -> Option<Vec<Acuity>> {
    let axes = space.location().axes();
    if axes.len() != 2 || space.identity().values.is_none() {
        return None;
    }
    let id_unit = space.identity().unit.clone().unwrap_or_else(|| "mm".into());
    let names = [
        (axes[0].name.clone(), axes[0].unit.clone()),
        (axes[1].name.clone(), axes[1].unit.clone()),
        ("id".to_string(), id_unit),
    ];
    let mut out = Vec::new();
    for (policy, sigma, paper) in &PAPER {
        let Some(r) = results
            .iter()
            .find(|r| r.steering.policy_name() == *policy && r.steering.sigma() == *sigma)
        else {
            continue;
        };
        let label = if *sigma > 0.0 {
            format!("{policy} (sigma {sigma})")
        } else {
            policy.to_string()
        };
        for (m, (p, (name, unit))) in paper.iter().zip(&names).enumerate() {
            out.push(Acuity {
                policy: label.clone(),
                measure: name.clone(),
                unit: unit.clone(),
                paper: *p,
                at_contacts: error_at(r, m, CONTACTS),
                at_theta: error_at_theta(r, m, THETA),
            });
        }
    }
    Some(out)
}

/// One acuity pooled over runs.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct PooledAcuity {
    /// The acuity's identity (values of the first run).
    pub(crate) acuity: Acuity,
    /// At 5 contacts over the runs where 5 contacts is inside the range.
    pub(crate) at_contacts: Option<Interval>,
    /// At `theta_id` 0.9 over the runs.
    pub(crate) at_theta: Option<Interval>,
}

/// Pools the acuities of several runs (each from [`acuities`], same order).
pub(crate) fn pool_acuities(runs: &[Vec<Acuity>]) -> Vec<PooledAcuity> {
    let Some(first) = runs.first() else {
        return Vec::new();
    };
    first
        .iter()
        .enumerate()
        .map(|(i, a)| {
            let values = |f: &dyn Fn(&Acuity) -> Option<f64>| -> Vec<f64> {
                runs.iter().filter_map(|r| r.get(i).and_then(f)).collect()
            };
            PooledAcuity {
                acuity: a.clone(),
                at_contacts: mean_interval(&values(&|a| a.at_contacts)),
                at_theta: mean_interval(&values(&|a| a.at_theta)),
            }
        })
        .collect()
}

/// The comparison table (header, rows) of pooled acuities: this simulator's errors
/// (mean over runs with a 95 % interval when there are several) beside the paper's,
/// and their ratio.
pub(crate) fn acuity_table(pooled: &[PooledAcuity]) -> (Vec<String>, Vec<Vec<String>>) {
    let header = [
        "policy",
        "error",
        "paper (5 taps)",
        "at 5 contacts",
        "ratio to paper",
        "at theta_id 0.9",
        "ratio to paper",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let show = |i: &Option<Interval>, paper: f64| match i {
        Some(i) => (i.show(3), format!("{:.2}", i.estimate / paper)),
        None => ("n/a: outside this run's range".into(), "n/a".into()),
    };
    let rows = pooled
        .iter()
        .map(|p| {
            let a = &p.acuity;
            let (c, cr) = show(&p.at_contacts, a.paper);
            let (t, tr) = show(&p.at_theta, a.paper);
            vec![
                a.policy.clone(),
                format!("e_{} ({})", a.measure, a.unit),
                a.paper.to_string(),
                c,
                cr,
                t,
                tr,
            ]
        })
        .collect();
    (header, rows)
}

/// The acuities more than 2x away from the paper's (either way), in words, for the
/// report's text: `"e_y of passive 0.76 mm vs 0.13 (5.8x)"`.
pub(crate) fn far_from_paper(pooled: &[PooledAcuity]) -> Vec<String> {
    pooled
        .iter()
        .filter_map(|p| {
            let a = &p.acuity;
            let v = p.at_contacts.or(p.at_theta)?.estimate;
            let r = v / a.paper;
            (!(0.5..=2.0).contains(&r)).then(|| {
                format!(
                    "e_{} of {} {v:.3} {} vs {} ({r:.1}x)",
                    a.measure, a.policy, a.unit, a.paper
                )
            })
        })
        .collect()
}

/// Why the simulator's acuities differ from paper 000's (from `docs/simulators.md`,
/// "Recalibration with the whole-skin bulge").
pub(crate) const WHY_DIFFERENT: &str = "Why (docs/simulators.md, \"Recalibration with the whole-skin bulge\"): \
    the simulated taxels drift in sensitivity between the training and the test session \
    (session_gain_drift 0.2 in solid-2d). The drift is what makes passive perception confidently wrong at \
    the ends of the sweep, as in paper 000, but a taxel that reads 20 % louder looks like a deeper tap or a \
    larger rod, so it confuses depth (e_y) and rod (e_id) more than position (e_x), whose errors are \
    smaller than the paper's. The drift is fixed for the whole test session, so more contacts of the same \
    class repeat the same bias, and passive acuity does not improve with more contacts as the paper's \
    does. A gentler drift matches the paper's vertical and identity acuity but makes finding 2 depend on \
    the run seed under the old pairwise check. The simulator is not recalibrated to these figures here.";

#[cfg(test)]
mod tests {
    use abp_core::{Identity, LocationAxis};

    use super::*;
    use crate::stats::MeanSe;
    use crate::steering::Steering;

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
        let space = space(Some(vec![4.0, 6.0]));
        let one = acuities(&space, &results).unwrap();
        assert_eq!(one.len(), 9);
        let pooled = pool_acuities(std::slice::from_ref(&one));
        let (header, rows) = acuity_table(&pooled);
        assert_eq!(header.len(), 7);
        assert_eq!(
            rows[0][..5],
            ["passive", "e_x (mm)", "1.7", "0.750 (no interval)", "0.44"]
        );
        assert!(rows[3][3].starts_with("n/a"), "{:?}", rows[3]);
        assert_eq!(rows[6][0], "active-noise (sigma 2)");
        assert_eq!(rows[6][3], "0.150 (no interval)");
        // theta_id 0.9 is not among these runs' thresholds (0 and 0.1).
        assert_eq!(rows[6][5], "n/a: outside this run's range");
        // Far from the paper: passive e_x 0.75 vs 1.7 (0.44x), active e_y 0.1 vs 0.07 is not.
        let far = far_from_paper(&pooled);
        assert!(
            far.iter().any(|f| f.starts_with("e_x of passive")),
            "{far:?}"
        );
        assert!(
            !far.iter().any(|f| f.starts_with("e_y of passive")),
            "{far:?}"
        );
        // Two runs: mean with an interval.
        let mut other = one;
        other[0].at_contacts = Some(0.85);
        let two = pool_acuities(&[acuities(&space, &results).unwrap(), other]);
        let i = two[0].at_contacts.unwrap();
        assert!((i.estimate - 0.8).abs() < 1e-12 && i.lo.unwrap() < 0.75 && i.hi.unwrap() > 0.85);
        // Not the paper's task shape: no table.
        assert!(acuities(&self::space(None), &results).is_none());
    }
}
