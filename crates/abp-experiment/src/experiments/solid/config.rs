//! The SOLID sweep's configuration: a RON file that deserializes into a typed,
//! validated struct.
//!
//! Every field is optional; an absent field takes the paper's default for the
//! dataset at hand (see `docs/experiments.md` for the reference table). Values a
//! dataset cannot honour (a fixation point on a dataset without location axes,
//! a threshold outside `[0, 1]`) are rejected with an error naming the field.

use abp_core::ClassSpace;
use abp_model::HistogramParams;
use serde::{Deserialize, Serialize};

use crate::source::{DatasetSource, paper_thresholds};
use crate::steering::Steering;
use crate::{ExperimentError, Result};

/// A SOLID sweep (paper 000 Secs. IV-V) as written in a RON file.
///
/// | Name | Default | Purpose | Range |
/// |------|---------|---------|-------|
/// | `dataset` | `Builtin("solid-2d")` | data to replay | builtin name or `Dir("path")` |
/// | `model` | `(epsilon: 1e-16)` (100 bins, per-channel) | histogram model, [P000 Eqs. 1-2]; `1e-16` instead of the library's `1e-10`: the calibration of `solid-2d` (docs/simulators.md, "Recalibration with the whole-skin bulge") | see `abp-model` |
/// | `theta_id` | `[0, 0.1, ..., 0.9, 0.95, 0.99]` | identity thresholds, [P000 Eq. 7] | each in `[0, 1]` |
/// | `theta_loc` | same list plus `1` (passive) | location thresholds, [P000 Eq. 8], noise-free fixation | each in `[0, 1]` |
/// | `sigma` | `[1, 2, 3, 4]` | fixation noise (class units), fully active (`theta_loc = 0`) | each `>= 0` |
/// | `fixation` | x centre, y one quarter up (paper: 10 mm, 1.0 mm) | fixation point `x_fix`, [P000 Eq. 9], physical units | inside the grid |
/// | `trials` | `5000` | Monte Carlo trials per configuration | `1..=10^8`, estimated memory <= 8 GiB |
/// | `seed` | `1` | run seed; every stream derives from it | any `u64` |
/// | `max_contacts` | `100` | contact cap per episode | `1..=10^6` |
/// | `trajectories` | `100` (at most `trials`) | trajectories recorded per configuration (Fig. 7) | `<= trials` |
/// | `info_gain` | `false` | also run the information-gain policy | bool |
/// | `per_location` | `false` | also write `per_location.csv` (one row per configuration, threshold and initial location class: 7 MB at the defaults) | bool |
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SolidSweepConfig {
    /// Dataset to replay.
    pub dataset: DatasetSource,
    /// Measurement model options.
    pub model: HistogramParams,
    /// Identity thresholds.
    pub theta_id: Option<Vec<f64>>,
    /// Location thresholds of the noise-free fixation runs (1 = passive).
    pub theta_loc: Option<Vec<f64>>,
    /// Relocation noise of the fully active runs, class units.
    pub sigma: Option<Vec<f64>>,
    /// Fixation point, one physical coordinate per location axis.
    pub fixation: Option<Vec<f64>>,
    /// Trials per configuration.
    pub trials: Option<usize>,
    /// Run seed.
    pub seed: Option<u64>,
    /// Contact cap per episode.
    pub max_contacts: Option<u32>,
    /// Trajectories to record per configuration.
    pub trajectories: Option<usize>,
    /// Whether to add the information-gain policy to the comparison.
    pub info_gain: Option<bool>,
    /// Also write `per_location.csv` (default `false`).
    pub per_location: Option<bool>,
}

/// The SOLID sweep's histogram regulariser `epsilon` ([P000 Eq. 2] asks only for
/// `epsilon << 1`). A `model` written in RON without `epsilon` gets the library
/// default `1e-10` instead.
pub const SOLID_EPSILON: f64 = 1e-16;

impl Default for SolidSweepConfig {
    fn default() -> Self {
        Self {
            dataset: DatasetSource::default(),
            model: HistogramParams {
                epsilon: SOLID_EPSILON,
                ..HistogramParams::default()
            },
            theta_id: None,
            theta_loc: None,
            sigma: None,
            fixation: None,
            trials: None,
            seed: None,
            max_contacts: None,
            trajectories: None,
            info_gain: None,
            per_location: None,
        }
    }
}

/// A SOLID sweep with every default applied and every value checked against the dataset.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ResolvedSolidSweep {
    /// Dataset to replay.
    pub dataset: DatasetSource,
    /// Measurement model options.
    pub model: HistogramParams,
    /// Identity thresholds, ascending, distinct.
    pub theta_id: Vec<f64>,
    /// Steering configurations, in run order.
    pub steering: Vec<Steering>,
    /// Fixation point (physical units), empty for a dataset without location axes.
    pub fixation: Vec<f64>,
    /// Trials per configuration.
    pub trials: usize,
    /// Run seed.
    pub seed: u64,
    /// Contact cap per episode.
    pub max_contacts: u32,
    /// Trajectories recorded per configuration.
    pub trajectories: usize,
    /// Whether `per_location.csv` is written (absent in manifests where it is not).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub per_location: bool,
}

fn check_unit_list(field: &'static str, list: &[f64]) -> Result<()> {
    if list.is_empty() {
        return Err(ExperimentError::InvalidConfig {
            field,
            reason: "must not be empty".into(),
        });
    }
    if let Some(v) = list
        .iter()
        .find(|v| !(v.is_finite() && (0.0..=1.0).contains(*v)))
    {
        return Err(ExperimentError::InvalidConfig {
            field,
            reason: format!("{v} is outside [0, 1]"),
        });
    }
    Ok(())
}

fn sorted_distinct(list: &[f64]) -> Vec<f64> {
    let mut v = list.to_vec();
    v.sort_by(f64::total_cmp);
    v.dedup();
    v
}

impl SolidSweepConfig {
    /// Applies defaults for `space` and checks every value.
    pub fn resolve(&self, space: &ClassSpace) -> Result<ResolvedSolidSweep> {
        self.model.check()?;
        let grid = space.location();
        let has_axes = grid.n_axes() > 0;
        let theta_id = self.theta_id.clone().unwrap_or_else(paper_thresholds);
        check_unit_list("theta_id", &theta_id)?;
        let info_gain = self.info_gain.unwrap_or(false);
        let mut steering = Vec::new();
        let fixation;
        if has_axes {
            let mut theta_loc = self.theta_loc.clone().unwrap_or_else(|| {
                let mut t = paper_thresholds();
                t.push(1.0);
                t
            });
            check_unit_list("theta_loc", &theta_loc)?;
            // Run passive first, then weakly to fully active.
            theta_loc = sorted_distinct(&theta_loc);
            theta_loc.reverse();
            let sigma = self
                .sigma
                .clone()
                .unwrap_or_else(|| vec![1.0, 2.0, 3.0, 4.0]);
            if let Some(s) = sigma.iter().find(|s| !(s.is_finite() && **s >= 0.0)) {
                return Err(ExperimentError::InvalidConfig {
                    field: "sigma",
                    reason: format!("{s} must be finite and >= 0"),
                });
            }
            steering.extend(theta_loc.iter().map(|&theta_loc| Steering::Fixation {
                theta_loc,
                sigma: 0.0,
            }));
            steering.extend(
                sorted_distinct(&sigma)
                    .into_iter()
                    .filter(|&s| s > 0.0)
                    .map(|sigma| Steering::Fixation {
                        theta_loc: 0.0,
                        sigma,
                    }),
            );
            if info_gain {
                steering.push(Steering::InfoGain);
            }
            fixation = match &self.fixation {
                Some(f) => f.clone(),
                None => default_fixation(space),
            };
            check_fixation(space, &fixation)?;
        } else {
            let needs_axes = [
                ("fixation", self.fixation.is_some()),
                (
                    "sigma",
                    self.sigma
                        .as_ref()
                        .is_some_and(|s| s.iter().any(|&v| v > 0.0)),
                ),
                (
                    "theta_loc",
                    self.theta_loc
                        .as_ref()
                        .is_some_and(|t| t.iter().any(|&v| v < 1.0)),
                ),
                ("info_gain", info_gain),
            ];
            if let Some((field, _)) = needs_axes.iter().find(|(_, set)| *set) {
                return Err(ExperimentError::InvalidConfig {
                    field,
                    reason: "needs location axes, but the dataset has none (it runs as a passive identity task)"
                        .into(),
                });
            }
            steering.push(Steering::Fixation {
                theta_loc: 1.0,
                sigma: 0.0,
            });
            fixation = Vec::new();
        }
        let trials = self.trials.unwrap_or(5000);
        crate::limits::check_count("trials", trials, crate::limits::MAX_TRIALS)?;
        let max_contacts = self.max_contacts.unwrap_or(100);
        if max_contacts == 0 || max_contacts > crate::limits::MAX_CONTACTS {
            return Err(ExperimentError::InvalidConfig {
                field: "max_contacts",
                reason: format!(
                    "{max_contacts} is outside 1..={}",
                    crate::limits::MAX_CONTACTS
                ),
            });
        }
        let trajectories = match self.trajectories {
            Some(t) if t > trials => {
                return Err(ExperimentError::InvalidConfig {
                    field: "trajectories",
                    reason: format!("{t} is more than the {trials} trials"),
                });
            }
            Some(t) => t,
            None => 100.min(trials),
        };
        check_solid_memory(trials, theta_id.len(), trajectories, max_contacts)?;
        Ok(ResolvedSolidSweep {
            dataset: self.dataset.clone(),
            model: self.model,
            theta_id: sorted_distinct(&theta_id),
            steering,
            fixation,
            trials,
            seed: self.seed.unwrap_or(1),
            max_contacts,
            trajectories,
            per_location: self.per_location.unwrap_or(false),
        })
    }
}

/// Refuses a SOLID sweep whose Monte Carlo would hold more than
/// [`MEMORY_LIMIT`](crate::limits::MEMORY_LIMIT): every trial's outcome (one
/// decision per threshold) is held until the configuration is summarised, and
/// each recorded trajectory holds up to `max_contacts` steps.
fn check_solid_memory(
    trials: usize,
    thresholds: usize,
    trajectories: usize,
    max_contacts: u32,
) -> Result<()> {
    let per_trial = 96 + thresholds as u128 * std::mem::size_of::<crate::Decision>() as u128;
    let per_trajectory = 24 * u128::from(max_contacts);
    let bytes = trials as u128 * per_trial + trajectories as u128 * per_trajectory;
    crate::limits::check_memory(
        "trials",
        bytes,
        &format!(
            "{trials} trials x {per_trial} bytes + {trajectories} trajectories x {per_trajectory} bytes"
        ),
    )
}

/// Paper 000 Sec. V-B: "centered horizontally and low down the vertical range"
/// (10 mm, 1.0 mm of 20 mm x 4 mm): axis 0 at its middle, axis 1 at a quarter, others in the middle.
pub fn default_fixation(space: &ClassSpace) -> Vec<f64> {
    space
        .location()
        .axes()
        .iter()
        .enumerate()
        .map(|(a, axis)| {
            let frac = if a == 1 { 0.25 } else { 0.5 };
            axis.origin + frac * axis.span()
        })
        .collect()
}

/// Checks a physical fixation point lies inside the grid.
pub fn check_fixation(space: &ClassSpace, fixation: &[f64]) -> Result<()> {
    let grid = space.location();
    if fixation.len() != grid.n_axes() {
        return Err(ExperimentError::InvalidConfig {
            field: "fixation",
            reason: format!(
                "has {} coordinates but the dataset has {} location axes",
                fixation.len(),
                grid.n_axes()
            ),
        });
    }
    for (axis, &v) in grid.axes().iter().zip(fixation) {
        if axis.class_of(v).is_none() {
            return Err(ExperimentError::InvalidConfig {
                field: "fixation",
                reason: format!(
                    "{v} {} is outside axis `{}` [{}, {})",
                    axis.unit,
                    axis.name,
                    axis.origin,
                    axis.origin + axis.span()
                ),
            });
        }
    }
    Ok(())
}
