//! Calibration of information gain: predicted vs realised entropy reduction per
//! contact on the replayed split.

use std::path::Path;

use abp_core::stream_rng;
use abp_filter::Belief;
use abp_loop::ActionEnvironment;
use abp_policy::{InfoGainActionParams, InfoGainActions};
use rand::RngExt;

use super::setup::{CALIB_KEY, ENV_KEY, OBJECT_KEY, Setup, TestEnv, dataset_dir, prepare};
use super::trials::{build, info_params, predictor_of};
use super::{ExploreConfig, ExplorePolicy};
use crate::Result;

/// Predicted vs realised entropy reduction per contact of one policy (test split).
#[derive(Debug, Clone, PartialEq)]
pub struct Calibration {
    /// The policy.
    pub policy: ExplorePolicy,
    /// Per bin of predicted reduction (equal counts): mean predicted, mean realised, contacts.
    pub bins: Vec<(f64, f64, usize)>,
    /// Mean predicted and realised reduction over every contact.
    pub overall: (f64, f64),
}

/// Predicted vs realised entropy reduction per contact of `policy` on the test
/// split, over `trials` trials at threshold `theta`, in `bins` equal-count bins.
fn calibrate(
    config: &ExploreConfig,
    s: &Setup,
    policy: ExplorePolicy,
    theta: f64,
    bins: usize,
) -> Result<Calibration> {
    // The policy's own prediction: the tempered predictor for the tempered
    // policies, the session predictor for the session policies.
    let predictor = predictor_of(s, policy)?;
    let mut scorer = InfoGainActions::new(
        &s.belief_space,
        predictor.clone(),
        &InfoGainActionParams::new(Vec::new(), info_params(s.n_id)),
    )?;
    let mut pol = build(s, policy, theta)?;
    let mut rng = stream_rng(config.seed, &[CALIB_KEY, policy.key()]);
    let mut objects = stream_rng(config.seed, &[CALIB_KEY, OBJECT_KEY]);
    let mut env = TestEnv {
        setup: s,
        object: 0,
        rng: stream_rng(config.seed, &[CALIB_KEY, ENV_KEY, policy.key()]),
    };
    let mut pairs = Vec::new();
    let mut belief = Belief::uniform(&s.belief_space);
    for _ in 0..config.calibration_trials {
        env.object = objects.random_range(0..s.n_id);
        belief.reset();
        pol.reset();
        for _ in 0..s.max_contacts {
            let h0 = scorer.current_objective(&belief)?;
            let a = pol.choose(&belief, &mut rng)?;
            let predicted = h0 - scorer.expected_objective(&belief, a)?;
            env.contact_at(a)?.update(&mut belief)?;
            pol.observe(a, &belief)?;
            let realised = h0 - scorer.current_objective(&belief)?;
            pairs.push((predicted, realised));
            if belief.probs().iter().copied().fold(0.0, f64::max) > theta {
                break;
            }
        }
    }
    pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
    let n = pairs.len();
    let mean = |v: &[(f64, f64)]| {
        let k = v.len().max(1) as f64;
        (
            v.iter().map(|p| p.0).sum::<f64>() / k,
            v.iter().map(|p| p.1).sum::<f64>() / k,
        )
    };
    let bins = (0..bins)
        .filter_map(|b| {
            let chunk = &pairs[b * n / bins..(b + 1) * n / bins];
            (!chunk.is_empty()).then(|| {
                let (p, r) = mean(chunk);
                (p, r, chunk.len())
            })
        })
        .collect();
    Ok(Calibration {
        policy,
        bins,
        overall: mean(&pairs),
    })
}

/// Predicted vs realised entropy reduction of the information-gain policies (see [`run_explore`]).
pub fn calibration(config: &ExploreConfig, datasets_root: &Path) -> Result<Vec<Calibration>> {
    let s = prepare(config, &dataset_dir(&config.dataset, datasets_root)?)?;
    calibrations(config, &s)
}

pub(super) fn calibrations(config: &ExploreConfig, s: &Setup) -> Result<Vec<Calibration>> {
    if config.calibration_trials == 0 {
        return Ok(Vec::new());
    }
    let top = config.theta.iter().copied().fold(0.0, f64::max);
    use rayon::prelude::*;
    let policies: Vec<ExplorePolicy> = config
        .policies
        .iter()
        .copied()
        .filter(ExplorePolicy::is_info_gain)
        .collect();
    policies
        .par_iter()
        .map(|&p| calibrate(config, s, p, top, 5))
        .collect()
}
