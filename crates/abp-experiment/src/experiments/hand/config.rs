//! The hand sweep configuration (paper 002 Secs. 2.3-3): a RON file
//! (`Hand(...)`) that deserializes into [`HandSweepConfig`] and resolves,
//! against the dataset and the hand simulator, into the checked [`ResolvedHandSweep`].

use abp_core::{ClassSpace, LocationAxis};
use abp_model::HistogramParams;

/// Histogram regulariser of the hand experiment (its design value; see the table on [`HandSweepConfig`]).
pub(super) const HAND_EPSILON: f64 = 1e-3;
use abp_policy::{InfoGainParams, Objective, Unvisited};
use abp_sim::HandSimParams;
use serde::{Deserialize, Serialize};

pub use super::live_setting::{LiveConfig, LiveSetting};
use super::policy::HandPolicy;
use crate::source::{DatasetSource, parse_config};
use crate::{ExperimentError, Result};
use abp_loop::{ActionModelKind as ObjectModel, check_object_set};

/// The shipped configuration (`crates/abp-experiment/configs/hand.ron`).
const SHIPPED: &str = include_str!("../../../configs/hand.ron");

/// Largest `info_gain.resimulated`: grasps synthesised per (orientation, object).
pub(crate) const MAX_RESIMULATED: usize = 1000;

/// The belief thresholds of paper 002 ([P002 Eq. 6], Figs. 6-7): `{0, 0.05, ..., 0.95, 0.999}` (21 values).
pub fn hand_thresholds() -> Vec<f64> {
    let mut t: Vec<f64> = (0..20).map(|i| f64::from(i) / 20.0).collect();
    t.push(0.999);
    t
}

/// Intrinsic-motivation options ([P002 Eqs. 7-9]; see [`abp_policy::IntrinsicMotivation`]).
///
/// | Name | Default | Purpose | Range |
/// |------|---------|---------|-------|
/// | `unvisited` | `Novel` | interest of an orientation not yet grasped in the trial | `Novel`, `Ignored`, `Interest(v)` with `v` finite |
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct IntrinsicConfig {
    /// Interest of unvisited orientations.
    pub unvisited: Unvisited,
}

/// Information-gain options: the expectation (see [`abp_policy::InfoGainParams`]) and
/// where the predictor's rows come from.
///
/// | Name | Default | Purpose | Range |
/// |------|---------|---------|-------|
/// | `objective` | `Entropy` | minimised in expectation | `Entropy`, `BayesRisk` |
/// | `max_hypotheses` | `6` | objects entering the expectation (6 = all: exact) | `>= 1` |
/// | `mass_fraction` | `1.0` | stop adding hypotheses at this belief mass | `(0, 1]` |
/// | `training_rows` | `true` | use the training grasp of every (orientation, object) | bool |
/// | `resimulated` | `None` = 4 with a live hand simulator, 0 without | extra grasps per (action, object) synthesised by the hand simulator on a stream independent of the test data | `0..=1000`; `training_rows` or `resimulated > 0`; `> 0` needs the live simulator |
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct InfoGainConfig {
    /// Quantity minimised in expectation.
    pub objective: Objective,
    /// Most hypotheses in the expectation.
    pub max_hypotheses: usize,
    /// Belief mass after which no more hypotheses are added.
    pub mass_fraction: f64,
    /// Whether the training grasps are predictor rows.
    pub training_rows: bool,
    /// Re-simulated grasps per (action, object) (default: 4 with a live hand simulator, else 0).
    pub resimulated: Option<usize>,
}

impl Default for InfoGainConfig {
    fn default() -> Self {
        Self {
            objective: Objective::Entropy,
            max_hypotheses: 6,
            mass_fraction: 1.0,
            training_rows: true,
            resimulated: None,
        }
    }
}

/// Re-simulated grasps per (action, object) when `resimulated` is not given and a live hand simulator is on.
const DEFAULT_RESIMULATED: usize = 4;

impl InfoGainConfig {
    /// Re-simulated grasps per (action, object): the given number, else the default (0 without a simulator).
    pub fn resimulated_or_default(&self, simulator: bool) -> usize {
        self.resimulated
            .unwrap_or(if simulator { DEFAULT_RESIMULATED } else { 0 })
    }

    /// The expectation parameters.
    pub fn params(&self) -> InfoGainParams {
        InfoGainParams {
            objective: self.objective,
            max_hypotheses: self.max_hypotheses,
            mass_fraction: self.mass_fraction,
        }
    }
}

/// The simulated environment (paper 002 Sec. 3, Figs. 6-7): replay of the test split.
///
/// | Name | Default | Purpose | Range |
/// |------|---------|---------|-------|
/// | `trials` | `10000` | trials per threshold (object drawn uniformly per trial) | `1..=10^8`, estimated memory <= 8 GiB |
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimulatedConfig {
    /// Trials per threshold.
    pub trials: usize,
}

impl Default for SimulatedConfig {
    fn default() -> Self {
        Self { trials: 10_000 }
    }
}

/// The hand sweep of paper 002 as written in a RON file (`Hand(...)`); every field is optional.
///
/// | Name | Default | Purpose | Range |
/// |------|---------|---------|-------|
/// | `dataset` | `Builtin("hand-6")` | a data set with one location axis, the action (the hand's `orientation` in deg, or e.g. palpation's `action`) | builtin name or `Dir("path")` |
/// | `model` | `(epsilon: 1e-3)` (100 bins, per-channel) | histograms, [P002 Eqs. 2-3]; the hand experiment was designed with `epsilon = 1e-3` before the library default became `1e-10` (with `1e-10` intrinsic motivation's lead over random at 0.999 shrinks below 2 SE; see `docs/experiments.md`) | see `abp-model` |
/// | `object_model` | `PerOrientation` | score a grasp with the (orientation, object) histograms at the known orientation, or `PerObject` (orientations pooled) | `PerOrientation`, `PerObject` |
/// | `theta` | `[0, 0.05, ..., 0.95, 0.999]` | belief thresholds, [P002 Eq. 6] | each in `[0, 1]`, non-empty |
/// | `policies` | `[Random, Intrinsic, InfoGain]` | exploration policies compared | non-empty, distinct |
/// | `initial` (alias `initial_deg`) | `[0, 120, 240]` | initial exploration: the actions of the first contacts of every trial, in the action axis's unit | distinct values of the axis (that the live hand can reach), at most the number of actions |
/// | `stop_in_initial` | `false` | whether [P002 Eq. 6] may stop the trial during the initial exploration | bool |
/// | `max_contacts` | `30` (the number of orientations) | contact cap per trial | `>= 1` and `>=` the initial exploration |
/// | `seed` | `1` | run seed | any `u64` |
/// | `intrinsic` | see [`IntrinsicConfig`] | [P002 Eqs. 7-9] | |
/// | `info_gain` | see [`InfoGainConfig`] | information gain | |
/// | `simulated` | see [`SimulatedConfig`] | Figs. 6-7 | |
/// | `live` | absent = on when a shipped simulator matches the data set | Figs. 8-9: `None` (off) or `(...)` ([`LiveConfig`]; an error when no simulator matches) | see [`LiveSetting`] |
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HandSweepConfig {
    /// Hand data set.
    pub dataset: DatasetSource,
    /// Histogram options.
    pub model: HistogramParams,
    /// Which histograms score a grasp.
    pub object_model: ObjectModel,
    /// Belief thresholds.
    pub theta: Vec<f64>,
    /// Policies compared.
    pub policies: Vec<HandPolicy>,
    /// Initial exploration, in the action axis's unit.
    #[serde(alias = "initial_deg")]
    pub initial: Vec<f64>,
    /// Whether the stop rule applies during the initial exploration.
    pub stop_in_initial: bool,
    /// Contact cap per trial.
    pub max_contacts: u32,
    /// Run seed.
    pub seed: u64,
    /// Intrinsic-motivation options.
    pub intrinsic: IntrinsicConfig,
    /// Information-gain options.
    pub info_gain: InfoGainConfig,
    /// The simulated (replay) environment.
    pub simulated: SimulatedConfig,
    /// The live simulator environment.
    #[serde(skip_serializing_if = "LiveSetting::is_auto")]
    pub live: LiveSetting,
}

impl Default for HandSweepConfig {
    fn default() -> Self {
        Self {
            dataset: DatasetSource::Builtin("hand-6".into()),
            model: HistogramParams {
                epsilon: HAND_EPSILON,
                ..HistogramParams::default()
            },
            object_model: ObjectModel::default(),
            theta: hand_thresholds(),
            policies: vec![
                HandPolicy::Random,
                HandPolicy::Intrinsic,
                HandPolicy::InfoGain,
            ],
            initial: vec![0.0, 120.0, 240.0],
            stop_in_initial: false,
            max_contacts: 30,
            seed: 1,
            intrinsic: IntrinsicConfig::default(),
            info_gain: InfoGainConfig::default(),
            simulated: SimulatedConfig::default(),
            live: LiveSetting::Auto,
        }
    }
}

/// A hand sweep with every default applied and every value checked.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ResolvedHandSweep {
    /// Hand data set.
    pub dataset: DatasetSource,
    /// Histogram options.
    pub model: HistogramParams,
    /// Which histograms score a grasp.
    pub object_model: ObjectModel,
    /// Belief thresholds, ascending, distinct.
    pub theta: Vec<f64>,
    /// Policies, in run order.
    pub policies: Vec<HandPolicy>,
    /// Initial exploration as orientation classes (actions).
    pub initial: Vec<usize>,
    /// Initial exploration in the action axis's unit.
    #[serde(alias = "initial_deg")]
    pub initial_values: Vec<f64>,
    /// Whether the stop rule applies during the initial exploration.
    pub stop_in_initial: bool,
    /// Contact cap per trial.
    pub max_contacts: u32,
    /// Run seed.
    pub seed: u64,
    /// Interest of unvisited orientations (intrinsic motivation).
    pub unvisited: Unvisited,
    /// Information-gain options.
    pub info_gain: InfoGainConfig,
    /// Trials per threshold in the simulated environment.
    pub trials: usize,
    /// Live explorations per object, policy and threshold.
    pub live_repeats: usize,
    /// Live thresholds, ascending, distinct.
    pub live_theta: Vec<f64>,
    /// The live hand simulator (`None`: no live environment).
    pub live_simulator: Option<HandSimParams>,
}

impl ResolvedHandSweep {
    /// Contacts before the stop rule of [P002 Eq. 6] applies.
    pub fn min_contacts(&self) -> u32 {
        if self.stop_in_initial {
            1
        } else {
            self.initial.len().max(1) as u32
        }
    }
}

fn invalid(field: &'static str, reason: impl Into<String>) -> ExperimentError {
    ExperimentError::InvalidConfig {
        field,
        reason: reason.into(),
    }
}

fn check_thresholds(field: &'static str, list: &[f64]) -> Result<Vec<f64>> {
    if list.is_empty() {
        return Err(invalid(field, "must not be empty"));
    }
    if let Some(v) = list
        .iter()
        .find(|v| !(v.is_finite() && (0.0..=1.0).contains(*v)))
    {
        return Err(invalid(field, format!("{v} is outside [0, 1]")));
    }
    let mut v = list.to_vec();
    v.sort_by(f64::total_cmp);
    v.dedup();
    Ok(v)
}

/// The action axis of an exploration data set: exactly one location axis
/// (the hand's wrist orientation in `deg`, or any other unit).
pub fn orientation_axis(space: &ClassSpace) -> Result<&LocationAxis> {
    match space.location().axes() {
        [axis] => Ok(axis),
        axes => Err(invalid(
            "dataset",
            format!(
                "an exploration data set has exactly one location axis (the action, e.g. the wrist orientation), found {}",
                axes.len()
            ),
        )),
    }
}

/// Why the hand simulator `sim` cannot be the live environment of a data set over `space`, if it cannot.
fn live_mismatch(space: &ClassSpace, axis: &LocationAxis, sim: &HandSimParams) -> Result<()> {
    sim.check()?;
    if axis.unit != "deg" {
        return Err(invalid(
            "live",
            format!(
                "the live hand simulator turns its wrist in deg, but the data set's action axis `{}` is in `{}`",
                axis.name, axis.unit
            ),
        ));
    }
    let sim_labels: Vec<String> = sim.objects.iter().map(|o| o.label.clone()).collect();
    check_object_set(
        &space.identity().labels,
        &sim_labels,
        "the live hand simulator",
    )?;
    let (sim_lo, sim_hi) = (sim.wrist_min_deg, sim.wrist_max_deg);
    if let Some(c) = (0..axis.classes).find(|&c| {
        let v = axis.value(c);
        v < sim_lo || v > sim_hi
    }) {
        return Err(invalid(
            "live.simulator",
            format!(
                "the live hand simulator cannot reach orientation {} deg of the data set (wrist range [{sim_lo}, {sim_hi}] deg)",
                axis.value(c)
            ),
        ));
    }
    Ok(())
}

/// Checks an initial exploration given in the action axis's unit and returns its classes.
///
/// Errors (field `initial`): more entries than actions, an entry outside a
/// range of `wrists` (an action a hand cannot reach; the name says which hand),
/// an entry that is not one of the axis's values, or an action named twice.
pub fn initial_classes(
    axis: &LocationAxis,
    initial: &[f64],
    wrists: &[(&str, f64, f64)],
) -> Result<Vec<usize>> {
    const FIELD: &str = "initial";
    let (name, unit) = (&axis.name, &axis.unit);
    if initial.len() > axis.classes {
        return Err(invalid(
            FIELD,
            format!(
                "has {} values of `{name}` but only {} are available",
                initial.len(),
                axis.classes
            ),
        ));
    }
    let mut classes = Vec::with_capacity(initial.len());
    for &v in initial {
        for &(hand, lo, hi) in wrists {
            if !(v.is_finite() && v >= lo && v <= hi) {
                return Err(invalid(
                    FIELD,
                    format!(
                        "the {hand} cannot reach {name} {v} {unit} (range [{lo}, {hi}] {unit})"
                    ),
                ));
            }
        }
        let class = axis
            .class_of(v)
            .filter(|&c| (axis.value(c) - v).abs() <= 1e-6 * axis.step);
        let Some(class) = class else {
            return Err(invalid(
                FIELD,
                format!(
                    "{v} {unit} is not one of the data set's values of `{name}` ({} to {} {unit} every {})",
                    axis.value(0),
                    axis.value(axis.classes - 1),
                    axis.step
                ),
            ));
        };
        if classes.contains(&class) {
            return Err(invalid(FIELD, format!("names {name} {v} {unit} twice")));
        }
        classes.push(class);
    }
    Ok(classes)
}

impl HandSweepConfig {
    /// The shipped configuration (`configs/hand.ron`).
    pub fn shipped() -> Result<Self> {
        // The file's one variant: `Hand(...)`, as a sweep file writes it.
        #[derive(Deserialize)]
        enum Shipped {
            Hand(HandSweepConfig),
        }
        let Shipped::Hand(c) = parse_config(SHIPPED, std::path::Path::new("configs/hand.ron"))?;
        Ok(c)
    }

    /// Applies defaults and checks every value against the data set's class space
    /// `space`; `recipe_simulator` is the hand simulator the data set was built
    /// with, when known (the default live simulator).
    pub fn resolve(
        &self,
        space: &ClassSpace,
        recipe_simulator: Option<&HandSimParams>,
    ) -> Result<ResolvedHandSweep> {
        self.model.check()?;
        let axis = orientation_axis(space)?;
        let theta = check_thresholds("theta", &self.theta)?;
        if self.policies.is_empty() {
            return Err(invalid("policies", "must not be empty"));
        }
        for (k, p) in self.policies.iter().enumerate() {
            if self.policies[..k].contains(p) {
                return Err(invalid("policies", format!("names {} twice", p.name())));
            }
        }
        // The live environment: given (it must match), off, or on when a shipped simulator matches.
        let shipped = || recipe_simulator.cloned().unwrap_or_default();
        let live = match &self.live {
            LiveSetting::Off => None,
            LiveSetting::On(l) => {
                let sim = l.simulator.clone().unwrap_or_else(shipped);
                live_mismatch(space, axis, &sim).map_err(|e| match e {
                    e @ ExperimentError::InvalidConfig { .. } => e,
                    other => invalid("live", other.to_string()),
                })?;
                Some((l.clone(), sim))
            }
            LiveSetting::Auto => {
                let sim = shipped();
                live_mismatch(space, axis, &sim)
                    .is_ok()
                    .then(|| (LiveConfig::default(), sim))
            }
        };
        let mut wrists = vec![("replayed data set", axis.origin, axis.origin + axis.span())];
        if let Some((_, sim)) = &live {
            wrists.push(("live hand simulator", sim.wrist_min_deg, sim.wrist_max_deg));
        }
        let initial = initial_classes(axis, &self.initial, &wrists)?;
        if self.max_contacts == 0 {
            return Err(invalid("max_contacts", "must be at least 1"));
        }
        if (self.max_contacts as usize) < initial.len() {
            return Err(invalid(
                "max_contacts",
                format!(
                    "{} is shorter than the initial exploration ({} grasps)",
                    self.max_contacts,
                    initial.len()
                ),
            ));
        }
        if let Unvisited::Interest(v) = self.intrinsic.unvisited
            && !v.is_finite()
        {
            return Err(invalid(
                "intrinsic.unvisited",
                format!("interest {v} must be finite"),
            ));
        }
        self.info_gain.params().check()?;
        let resimulated = self.info_gain.resimulated_or_default(live.is_some());
        if resimulated > 0 && live.is_none() {
            return Err(invalid(
                "info_gain.resimulated",
                "re-simulated grasps need the live hand simulator (this run has none): set it to 0",
            ));
        }
        if !self.info_gain.training_rows && resimulated == 0 {
            return Err(invalid(
                "info_gain",
                "the predictor needs rows: set training_rows: true or resimulated > 0",
            ));
        }
        if resimulated > MAX_RESIMULATED {
            return Err(invalid(
                "info_gain.resimulated",
                format!("{resimulated} is outside 0..={MAX_RESIMULATED} grasps per class"),
            ));
        }
        crate::limits::check_count(
            "simulated.trials",
            self.simulated.trials,
            crate::limits::MAX_TRIALS,
        )?;
        let live_repeats = live.as_ref().map_or(0, |(l, _)| l.repeats);
        if live.is_some() {
            crate::limits::check_count("live.repeats", live_repeats, crate::limits::MAX_TRIALS)?;
        }
        // Every trial's outcome (one decision per threshold) is held until its part is
        // summarised: at most 96 bytes plus one decision per threshold.
        let per_trial = 96 + theta.len() as u128 * std::mem::size_of::<crate::Decision>() as u128;
        crate::limits::check_memory(
            "simulated.trials",
            self.simulated.trials as u128 * per_trial,
            &format!("{} trials x {per_trial} bytes", self.simulated.trials),
        )?;
        let live_theta = match live.as_ref().and_then(|(l, _)| l.theta.as_ref()) {
            Some(t) => check_thresholds("live.theta", t)?,
            None if live.is_some() => theta.clone(),
            None => Vec::new(),
        };
        Ok(ResolvedHandSweep {
            dataset: self.dataset.clone(),
            model: self.model,
            object_model: self.object_model,
            theta,
            policies: self.policies.clone(),
            initial_values: initial.iter().map(|&c| axis.value(c)).collect(),
            initial,
            stop_in_initial: self.stop_in_initial,
            max_contacts: self.max_contacts,
            seed: self.seed,
            unvisited: self.intrinsic.unvisited,
            info_gain: InfoGainConfig {
                resimulated: Some(resimulated),
                ..self.info_gain.clone()
            },
            trials: self.simulated.trials,
            live_repeats,
            live_theta,
            live_simulator: live.map(|(_, sim)| sim),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> HandSweepConfig {
        #[derive(Deserialize)]
        enum F {
            Hand(HandSweepConfig),
        }
        let F::Hand(c) = parse_config(text, std::path::Path::new("x.ron")).unwrap();
        c
    }

    #[test]
    fn live_is_auto_off_or_on_and_initial_deg_is_an_alias() {
        assert_eq!(parse("Hand()").live, LiveSetting::Auto);
        assert_eq!(parse("Hand(live: None)").live, LiveSetting::Off);
        let on = parse("Hand(live: (repeats: 3))").live;
        assert!(
            matches!(&on, LiveSetting::On(l) if l.repeats == 3),
            "{on:?}"
        );
        assert_eq!(parse("Hand(initial_deg: [12.0])").initial, vec![12.0]);
        assert_eq!(parse("Hand(initial: [12.0])").initial, vec![12.0]);
        // Written back, Auto is left out, Off is `None` and On is `Some(...)`.
        assert!(!ron::to_string(&parse("Hand()")).unwrap().contains("live"));
        assert_eq!(ron::to_string(&LiveSetting::Off).unwrap(), "None");
        assert!(ron::to_string(&on).unwrap().starts_with("Some("));
    }

    #[test]
    fn thresholds_are_the_papers() {
        let t = hand_thresholds();
        assert_eq!(t.len(), 21);
        assert_eq!((t[0], t[1], t[19], t[20]), (0.0, 0.05, 0.95, 0.999));
        assert_eq!(t[7], 0.35);
    }

    #[test]
    fn shipped_config_parses_and_equals_the_defaults() {
        assert_eq!(
            HandSweepConfig::shipped().unwrap(),
            HandSweepConfig::default()
        );
    }
}
