//! Running the exploration experiment: preparation (model, held-out predictor,
//! per-action accuracy), the Monte Carlo over the test split, calibration of
//! the predicted entropy reduction, and the output folder (CSVs, figures, report).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use abp_core::{ClassSpace, SeedStream, stream_rng};
use abp_data::{Dataset, Split};
use abp_filter::Belief;
use abp_loop::{
    ActionDecision, ActionEnvironment, ActionModel, ActionModelKind, ActionScratch, EpisodeLimits,
    Evidence, LoopError, run_action_episode,
};
use abp_policy::{
    ActionPolicy, ContactPredictor, ExplorationParams, InfoGainActionParams, InfoGainActions,
    InfoGainParams, InfoGainSpread, IntrinsicMotivation, IntrinsicParams, IntrinsicProgress,
    Objective, RandomExploration,
};
use plotters::style::RGBColor;
use rand::{Rng, RngExt};
use rand_pcg::Pcg64Mcg;

use super::{ExploreConfig, ExplorePolicy};
use crate::config::DatasetSource;
use crate::figures::{Panel, Series, draw_panels};
use crate::hand::tables::{RESULTS_COLUMNS, csv_err};
use crate::output::{OutputDir, write_atomic};
use crate::report::{Check, Report};
use crate::{ExperimentError, MeanSe, Result};

const OBJECT_KEY: u64 = 0x4F42_4A45_4354;
const ENV_KEY: u64 = 0x454E_5649_524F;
const POLICY_KEY: u64 = 0x504F_4C49_4359;
const CALIB_KEY: u64 = 0x4341_4C49_4221;

/// Single-contact accuracy of one action: cross-validated on the training split and on the test split.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PerAction {
    /// The action's value on its axis.
    pub value: f64,
    /// Fraction of training contacts whose held-out row's MAP is the true class.
    pub train_cv: f64,
    /// Fraction of test contacts whose row's MAP is the true class.
    pub test: f64,
}

/// One (policy, threshold) result.
#[derive(Debug, Clone, PartialEq)]
pub struct ExploreRow {
    /// The policy.
    pub policy: ExplorePolicy,
    /// The threshold.
    pub theta: f64,
    /// Contacts per trial.
    pub contacts: MeanSe,
    /// Misclassification per trial (0/1).
    pub error: MeanSe,
    /// Trials stopped by the cap.
    pub capped: u64,
}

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

/// What a finished run returns.
#[derive(Debug, Clone)]
pub struct ExploreOutcome {
    /// Output folder.
    pub out: PathBuf,
    /// Results per policy and threshold.
    pub rows: Vec<ExploreRow>,
    /// Per-action accuracy.
    pub per_action: Vec<PerAction>,
    /// The best fixed action (index).
    pub best_fixed: usize,
    /// Calibration per information-gain policy.
    pub calibration: Vec<Calibration>,
    /// The checks.
    pub checks: Vec<Check>,
    /// Seconds of the Monte Carlo (every policy and threshold).
    pub monte_carlo_s: f64,
}

/// Everything the trials share.
struct Setup {
    belief_space: ClassSpace,
    axis_name: String,
    axis_unit: String,
    n_act: usize,
    n_id: usize,
    test_rows: Vec<f64>,
    by_pair: Vec<Vec<usize>>,
    predictor: ContactPredictor,
    held_out: bool,
    per_action: Vec<PerAction>,
    best_fixed: usize,
    initial: Vec<usize>,
    max_contacts: u32,
}

fn invalid(field: &'static str, reason: impl Into<String>) -> ExperimentError {
    ExperimentError::InvalidConfig {
        field,
        reason: reason.into(),
    }
}

/// The folder of `source`: a shipped dataset folder `datasets/<name>` when it
/// exists, else an embedded recipe built into `datasets/build/<name>`.
fn dataset_dir(source: &DatasetSource, datasets_root: &Path) -> Result<PathBuf> {
    match source {
        DatasetSource::Builtin(name) => {
            let shipped = datasets_root.join(name);
            if shipped.join(abp_data::MANIFEST_FILE).exists() {
                Ok(shipped)
            } else {
                crate::resolve_dataset(source, datasets_root)
            }
        }
        DatasetSource::Dir(d) => Ok(d.clone()),
    }
}

fn argmax(row: &[f64]) -> usize {
    (0..row.len())
        .max_by(|&a, &b| row[a].total_cmp(&row[b]).then(b.cmp(&a)))
        .unwrap_or(0)
}

fn prepare(config: &ExploreConfig, dir: &Path) -> Result<Setup> {
    let params = config.model.check()?;
    let dataset = Dataset::read(dir)?;
    let space = dataset.space.clone();
    let axis = abp_loop::action_axis(&space)?.clone();
    let missing = dataset.missing_classes(Split::Test);
    if let Some(first) = missing.first() {
        return Err(ExperimentError::MissingClasses {
            dataset: dir.to_path_buf(),
            split: "test",
            count: missing.len(),
            example: dataset.describe_class(*first),
        });
    }
    if config.theta.is_empty() {
        return Err(invalid("theta", "must not be empty"));
    }
    if let Some(v) = config
        .theta
        .iter()
        .find(|v| !(v.is_finite() && (0.0..=1.0).contains(*v)))
    {
        return Err(invalid("theta", format!("{v} is outside [0, 1]")));
    }
    if config.policies.is_empty() {
        return Err(invalid("policies", "must not be empty"));
    }
    for (k, p) in config.policies.iter().enumerate() {
        if config.policies[..k].contains(p) {
            return Err(invalid("policies", format!("names {} twice", p.name())));
        }
    }
    if config.trials == 0 {
        return Err(invalid("trials", "must be at least 1"));
    }
    let (n_act, n_id) = (space.n_loc(), space.n_id());
    let mut initial = Vec::with_capacity(config.initial.len());
    for &v in &config.initial {
        let class = axis
            .class_of(v)
            .filter(|&c| (axis.value(c) - v).abs() <= 1e-6 * axis.step)
            .ok_or_else(|| {
                invalid(
                    "initial",
                    format!(
                        "{v} {} is not one of the values of axis `{}` ({} to {} every {})",
                        axis.unit,
                        axis.name,
                        axis.value(0),
                        axis.value(n_act - 1),
                        axis.step
                    ),
                )
            })?;
        if initial.contains(&class) {
            return Err(invalid("initial", format!("names {v} {} twice", axis.unit)));
        }
        initial.push(class);
    }
    let max_contacts = config.max_contacts.unwrap_or(n_act as u32);
    if max_contacts == 0 || (max_contacts as usize) < initial.len() {
        return Err(invalid(
            "max_contacts",
            format!(
                "{max_contacts} must be at least 1 and at least the initial exploration ({})",
                initial.len()
            ),
        ));
    }
    let model = ActionModel::train(
        &space,
        &dataset.train,
        &config.model,
        ActionModelKind::PerOrientation,
    )?;
    // Held-out rows of the training split (never the test split).
    let held = crate::held_out_rows(&space, &dataset.train, &params)?;
    let held_out = held.is_some();
    let in_sample;
    let train_rows: Vec<&[f64]> = match &held {
        Some(m) => (0..dataset.train.len())
            .map(|t| {
                let a = space.loc_of(dataset.train.classes()[t]);
                &m.row(t)[a * n_id..(a + 1) * n_id]
            })
            .collect(),
        None => {
            in_sample = model.object_rows(&dataset.train)?;
            (0..dataset.train.len()).map(|t| in_sample.row(t)).collect()
        }
    };
    let mut builder = ContactPredictor::builder(n_act, n_id)?;
    let mut train_hits = vec![(0usize, 0usize); n_act];
    for (t, row) in train_rows.iter().enumerate() {
        let c = dataset.train.classes()[t];
        let (a, i) = (space.loc_of(c), space.id_of(c));
        builder.push_log_row(a, i, row)?;
        train_hits[a].1 += 1;
        train_hits[a].0 += usize::from(argmax(row) == i);
    }
    let predictor = builder.build()?;
    let test = model.object_rows(&dataset.test)?;
    let mut by_pair = vec![Vec::new(); n_act * n_id];
    let mut test_hits = vec![(0usize, 0usize); n_act];
    for (t, &c) in dataset.test.classes().iter().enumerate() {
        let (a, i) = (space.loc_of(c), space.id_of(c));
        by_pair[a * n_id + i].push(t);
        test_hits[a].1 += 1;
        test_hits[a].0 += usize::from(argmax(test.row(t)) == i);
    }
    let frac = |(h, n): (usize, usize)| if n == 0 { 0.0 } else { h as f64 / n as f64 };
    let per_action: Vec<PerAction> = (0..n_act)
        .map(|a| PerAction {
            value: axis.value(a),
            train_cv: frac(train_hits[a]),
            test: frac(test_hits[a]),
        })
        .collect();
    let best_fixed = (0..n_act)
        .max_by(|&a, &b| {
            per_action[a]
                .train_cv
                .total_cmp(&per_action[b].train_cv)
                .then(b.cmp(&a))
        })
        .unwrap_or(0);
    Ok(Setup {
        belief_space: model.belief_space().clone(),
        axis_name: axis.name.clone(),
        axis_unit: axis.unit.clone(),
        n_act,
        n_id,
        test_rows: test.into_vec(),
        by_pair,
        predictor,
        held_out,
        per_action,
        best_fixed,
        initial,
        max_contacts,
    })
}

/// The replayed test split: a contact at action `a` of the true class is a
/// uniformly drawn recorded test contact of (a, class).
struct TestEnv<'a> {
    setup: &'a Setup,
    object: usize,
    rng: Pcg64Mcg,
}

impl ActionEnvironment for TestEnv<'_> {
    fn n_actions(&self) -> usize {
        self.setup.n_act
    }

    fn contact_at(&mut self, action: usize) -> abp_loop::Result<Evidence<'_>> {
        let n_id = self.setup.n_id;
        let Some(list) = self.setup.by_pair.get(action * n_id + self.object) else {
            return Err(LoopError::UnknownAction {
                action,
                n_actions: self.setup.n_act,
            });
        };
        let t = list[self.rng.random_range(0..list.len())];
        Ok(Evidence::LogLikelihood(
            &self.setup.test_rows[t * n_id..(t + 1) * n_id],
        ))
    }
}

/// The non-adaptive baseline: the initial exploration, then one action repeated.
struct Fixed {
    initial: abp_policy::InitialExploration,
    action: usize,
    step: usize,
}

impl ActionPolicy for Fixed {
    fn name(&self) -> &str {
        "best_fixed"
    }

    fn n_actions(&self) -> usize {
        self.initial.n_actions()
    }

    fn choose(&mut self, _belief: &Belief, _rng: &mut dyn Rng) -> abp_policy::Result<usize> {
        let step = self.step;
        self.step += 1;
        Ok(self.initial.at(step).unwrap_or(self.action))
    }

    fn reset(&mut self) {
        self.step = 0;
    }
}

fn info_params(n_id: usize) -> InfoGainParams {
    InfoGainParams {
        objective: Objective::Entropy,
        max_hypotheses: n_id,
        mass_fraction: 1.0,
    }
}

fn build(s: &Setup, p: ExplorePolicy, theta: f64) -> Result<Box<dyn ActionPolicy>> {
    let init = || ExplorationParams::new(s.initial.clone()).check(s.n_act);
    let gain = |initial: Vec<usize>| {
        InfoGainActions::new(
            &s.belief_space,
            s.predictor.clone(),
            &InfoGainActionParams::new(initial, info_params(s.n_id)),
        )
    };
    Ok(match p {
        ExplorePolicy::Random => Box::new(RandomExploration::from_valid(init()?)),
        ExplorePolicy::Intrinsic => Box::new(IntrinsicMotivation::new(
            s.n_act,
            &IntrinsicParams::new(s.initial.clone(), theta),
        )?),
        ExplorePolicy::IntrinsicProgress => Box::new(IntrinsicProgress::new(init()?, theta)?),
        ExplorePolicy::InfoGain => Box::new(gain(s.initial.clone())?),
        ExplorePolicy::InfoGainSpread => Box::new(InfoGainSpread::new(gain(Vec::new())?, init()?)?),
        ExplorePolicy::BestFixed => Box::new(Fixed {
            initial: init()?,
            action: s.best_fixed,
            step: 0,
        }),
    })
}

fn theta_key(p: ExplorePolicy, theta: f64) -> u64 {
    if p.reads_threshold() {
        SeedStream::key_f64(theta)
    } else {
        u64::MAX
    }
}

fn monte_carlo(config: &ExploreConfig, s: &Setup) -> Result<Vec<ExploreRow>> {
    let mut theta = config.theta.clone();
    theta.sort_by(f64::total_cmp);
    theta.dedup();
    let limits = EpisodeLimits {
        min_contacts: s.initial.len().max(1) as u32,
        max_contacts: s.max_contacts,
    };
    let mut rows = Vec::new();
    for &p in &config.policies {
        let groups: Vec<Vec<f64>> = if p.reads_threshold() {
            theta.iter().map(|&t| vec![t]).collect()
        } else {
            vec![theta.clone()]
        };
        for g in groups {
            let tk = theta_key(p, g[0]);
            let mut policy = build(s, p, g[0])?;
            let mut rng = stream_rng(config.seed, &[POLICY_KEY, p.key(), tk]);
            // The same sequence of true classes for every policy and threshold.
            let mut objects = stream_rng(config.seed, &[OBJECT_KEY]);
            let mut env = TestEnv {
                setup: s,
                object: 0,
                rng: stream_rng(config.seed, &[ENV_KEY, p.key(), tk]),
            };
            let mut scratch = ActionScratch::new(Belief::uniform(&s.belief_space));
            let mut decisions = vec![ActionDecision::default(); g.len()];
            let mut acc: Vec<ExploreRow> = g
                .iter()
                .map(|&t| ExploreRow {
                    policy: p,
                    theta: t,
                    contacts: MeanSe::default(),
                    error: MeanSe::default(),
                    capped: 0,
                })
                .collect();
            for _ in 0..config.trials {
                env.object = objects.random_range(0..s.n_id);
                let truth = env.object;
                run_action_episode(
                    &mut env,
                    policy.as_mut(),
                    &mut scratch,
                    &g,
                    limits,
                    &mut rng,
                    &mut decisions,
                )?;
                for (r, d) in acc.iter_mut().zip(&decisions) {
                    r.contacts.push(f64::from(d.contacts));
                    r.error.push(f64::from(u8::from(d.object != truth)));
                    r.capped += u64::from(d.capped);
                }
            }
            rows.extend(acc);
        }
    }
    Ok(rows)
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
    let mut scorer = InfoGainActions::new(
        &s.belief_space,
        s.predictor.clone(),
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

fn calibrations(config: &ExploreConfig, s: &Setup) -> Result<Vec<Calibration>> {
    if config.calibration_trials == 0 {
        return Ok(Vec::new());
    }
    let top = config.theta.iter().copied().fold(0.0, f64::max);
    [ExplorePolicy::InfoGain, ExplorePolicy::InfoGainSpread]
        .into_iter()
        .filter(|p| config.policies.contains(p))
        .map(|p| calibrate(config, s, p, top, 5))
        .collect()
}

fn find(rows: &[ExploreRow], p: ExplorePolicy, theta: f64) -> Option<&ExploreRow> {
    rows.iter().find(|r| r.policy == p && r.theta == theta)
}

/// The check table of issue 12 (paper 002's findings as they should hold on any data).
fn checks(rows: &[ExploreRow]) -> Vec<Check> {
    let mut out = Vec::new();
    let thetas: Vec<f64> = rows
        .iter()
        .filter(|r| r.policy == ExplorePolicy::Random)
        .map(|r| r.theta)
        .collect();
    let Some(&top) = thetas.last() else {
        return out;
    };
    for p in [
        ExplorePolicy::Intrinsic,
        ExplorePolicy::IntrinsicProgress,
        ExplorePolicy::InfoGain,
        ExplorePolicy::InfoGainSpread,
    ] {
        if !rows.iter().any(|r| r.policy == p) {
            continue;
        }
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
        if matches!(p, ExplorePolicy::InfoGain | ExplorePolicy::InfoGainSpread)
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

fn colour(p: ExplorePolicy) -> RGBColor {
    match p {
        ExplorePolicy::Random => RGBColor(214, 39, 40),
        ExplorePolicy::Intrinsic => RGBColor(44, 160, 44),
        ExplorePolicy::IntrinsicProgress => RGBColor(23, 190, 207),
        ExplorePolicy::InfoGain => RGBColor(31, 119, 180),
        ExplorePolicy::InfoGainSpread => RGBColor(148, 103, 189),
        ExplorePolicy::BestFixed => RGBColor(127, 127, 127),
    }
}

fn results_csv(rows: &[ExploreRow]) -> Result<Vec<u8>> {
    let err = csv_err("results.csv");
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(RESULTS_COLUMNS).map_err(&err)?;
    for r in rows {
        w.write_record([
            "simulated".to_string(),
            r.policy.name().to_string(),
            r.theta.to_string(),
            r.contacts.n.to_string(),
            r.contacts.mean().to_string(),
            r.contacts.se().to_string(),
            r.error.mean().to_string(),
            r.error.se().to_string(),
            r.capped.to_string(),
        ])
        .map_err(&err)?;
    }
    w.into_inner().map_err(|e| ExperimentError::CorruptResults {
        path: "results.csv".into(),
        reason: e.to_string(),
    })
}

fn draw(
    out: &OutputDir,
    s: &Setup,
    rows: &[ExploreRow],
    cal: &[Calibration],
) -> Result<Vec<(String, String)>> {
    let mut policies: Vec<ExplorePolicy> = Vec::new();
    for r in rows {
        if !policies.contains(&r.policy) {
            policies.push(r.policy);
        }
    }
    let line = |p: ExplorePolicy, f: &dyn Fn(&ExploreRow) -> (f64, f64, f64)| Series {
        label: p.name().into(),
        colour: colour(p),
        points: rows.iter().filter(|r| r.policy == p).map(f).collect(),
        width: 2,
        alpha: 1.0,
    };
    let panel = |title: &str, x: &str, y: &str, f: &dyn Fn(&ExploreRow) -> (f64, f64, f64)| Panel {
        title: title.into(),
        x_label: x.into(),
        y_label: y.into(),
        series: policies.iter().map(|&p| line(p, f)).collect(),
        legend: true,
    };
    let mut figs = Vec::new();
    draw_panels(
        &out.file("fig_error_contacts.svg"),
        &[
            panel("A  error", "belief threshold", "error", &|r| {
                (r.theta, r.error.mean(), r.error.se())
            }),
            panel("B  contacts", "belief threshold", "mean contacts", &|r| {
                (r.theta, r.contacts.mean(), r.contacts.se())
            }),
        ],
        1,
        2,
        (520, 380),
    )?;
    figs.push((
        "fig_error_contacts.svg".into(),
        "Error (A) and mean contacts (B) against the belief threshold, as paper 002 Fig. 6 (test split replayed; bands +/- 1 SE).".into(),
    ));
    draw_panels(
        &out.file("fig_error_vs_contacts.svg"),
        &[panel(
            "error at equal cost",
            "mean contacts",
            "error",
            &|r| (r.contacts.mean(), r.error.mean(), r.error.se()),
        )],
        1,
        1,
        (620, 420),
    )?;
    figs.push((
        "fig_error_vs_contacts.svg".into(),
        "Error against mean contacts, one point per threshold: lower-left is better.".into(),
    ));
    let axis = format!("{} ({})", s.axis_name, s.axis_unit);
    let acc = |label: &str, c: RGBColor, f: fn(&PerAction) -> f64| Series {
        label: label.into(),
        colour: c,
        points: s.per_action.iter().map(|a| (a.value, f(a), 0.0)).collect(),
        width: 2,
        alpha: 1.0,
    };
    draw_panels(
        &out.file("fig_per_action.svg"),
        &[Panel {
            title: "single-contact accuracy per action".into(),
            x_label: axis,
            y_label: "accuracy".into(),
            series: vec![
                acc("training split, held out", RGBColor(31, 119, 180), |a| {
                    a.train_cv
                }),
                acc("test split", RGBColor(214, 39, 40), |a| a.test),
            ],
            legend: true,
        }],
        1,
        1,
        (820, 380),
    )?;
    figs.push((
        "fig_per_action.svg".into(),
        format!(
            "Single-contact accuracy of each action: cross-validated on the training split (what the explorer can know) and on the test split (what it meets). Chance {:.2}.",
            1.0 / s.n_id as f64
        ),
    ));
    if !cal.is_empty() {
        let mut series: Vec<Series> = cal
            .iter()
            .map(|c| Series {
                label: c.policy.name().into(),
                colour: colour(c.policy),
                points: c.bins.iter().map(|b| (b.0, b.1, 0.0)).collect(),
                width: 2,
                alpha: 1.0,
            })
            .collect();
        let hi = cal
            .iter()
            .flat_map(|c| c.bins.iter().map(|b| b.0))
            .fold(0.0, f64::max);
        series.push(Series {
            label: "predicted = realised".into(),
            colour: RGBColor(0, 0, 0),
            points: vec![(0.0, 0.0, 0.0), (hi, hi, 0.0)],
            width: 1,
            alpha: 0.5,
        });
        draw_panels(
            &out.file("fig_calibration.svg"),
            &[Panel {
                title: "calibration of information gain".into(),
                x_label: "predicted entropy reduction (nats)".into(),
                y_label: "realised entropy reduction (nats)".into(),
                series,
                legend: true,
            }],
            1,
            1,
            (620, 420),
        )?;
        figs.push((
            "fig_calibration.svg".into(),
            "Predicted (held-out training rows) vs realised (test split) entropy reduction per contact, mean per bin of equal counts.".into(),
        ));
    }
    Ok(figs)
}

/// Runs the experiment with datasets under `datasets_root` and writes into `out`.
pub fn run_explore_in(
    config: &ExploreConfig,
    datasets_root: &Path,
    out: &Path,
) -> Result<ExploreOutcome> {
    let dir = dataset_dir(&config.dataset, datasets_root)?;
    let s = prepare(config, &dir)?;
    let start = Instant::now();
    let rows = monte_carlo(config, &s)?;
    let monte_carlo_s = start.elapsed().as_secs_f64();
    let cal = calibrations(config, &s)?;
    let checks = checks(&rows);
    let out_dir = OutputDir::new(out);
    out_dir.create()?;
    write_atomic(&out_dir.file("results.csv"), &results_csv(&rows)?)?;
    let mut per = String::from("action,value,train_cv_accuracy,test_accuracy\n");
    for (a, p) in s.per_action.iter().enumerate() {
        let _ = writeln!(per, "{a},{},{},{}", p.value, p.train_cv, p.test);
    }
    write_atomic(&out_dir.file("per_action.csv"), per.as_bytes())?;
    let mut cal_csv = String::from("policy,bin,mean_predicted,mean_realised,contacts\n");
    for c in &cal {
        for (b, (p, r, n)) in c.bins.iter().enumerate() {
            let _ = writeln!(cal_csv, "{},{b},{p},{r},{n}", c.policy.name());
        }
    }
    write_atomic(&out_dir.file("calibration.csv"), cal_csv.as_bytes())?;
    let figs = draw(&out_dir, &s, &rows, &cal)?;
    let fixed = &s.per_action[s.best_fixed];
    let mut report = Report::new(
        "abp exploration on recorded data (paper 002 without a simulator)",
        &format!(
            "Data set {}: {} actions on axis `{}` ({}) x {} classes; belief over the classes only; \
             the test split replayed ({} trials per policy and threshold, true class drawn uniformly, \
             the same class sequence for every policy); initial exploration {:?} {}; cap {} contacts; \
             information-gain predictor: {} training rows; seed {}; Monte Carlo {:.2} s.",
            dir.display(),
            s.n_act,
            s.axis_name,
            s.axis_unit,
            s.n_id,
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
            monte_carlo_s
        ),
    );
    report.heading("Checks");
    report.checks(&checks);
    report.paragraph(&format!(
        "Best fixed action (chosen on the training split by held-out single-contact accuracy): {} = {} {} \
         (training {:.3}, test {:.3}), repeated after the initial exploration: a non-adaptive baseline, not a check.",
        s.axis_name, fixed.value, s.axis_unit, fixed.train_cv, fixed.test
    ));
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
        for c in &cal {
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
    Ok(ExploreOutcome {
        out: out.to_path_buf(),
        rows,
        per_action: s.per_action,
        best_fixed: s.best_fixed,
        calibration: cal,
        checks,
        monte_carlo_s,
    })
}

/// Runs the experiment (datasets under `<workspace>/datasets`) into `out`.
pub fn run_explore(config: &ExploreConfig, workspace: &Path, out: &Path) -> Result<ExploreOutcome> {
    run_explore_in(config, &workspace.join("datasets"), out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn root() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../datasets")
    }

    #[test]
    fn palpation_runs_end_to_end_with_the_axis_name_and_valid_results() {
        let config = ExploreConfig {
            trials: 200,
            calibration_trials: 50,
            theta: vec![0.5, 0.9, 0.999],
            ..ExploreConfig::palpation().unwrap()
        };
        let tmp = std::env::temp_dir().join(format!("abp-explore-test-{}", std::process::id()));
        let o = run_explore_in(&config, &root(), &tmp).unwrap();
        assert_eq!(o.rows.len(), 6 * 3);
        for r in &o.rows {
            assert_eq!(r.contacts.n, 200);
            assert!((0.0..=1.0).contains(&r.error.mean()));
            assert!(r.contacts.mean() >= 1.0 && r.contacts.mean() <= 64.0);
        }
        // More evidence, fewer errors: random at 0.999 beats random at 0.5.
        let e = |t| {
            find(&o.rows, ExplorePolicy::Random, t)
                .unwrap()
                .error
                .mean()
        };
        assert!(e(0.999) < e(0.5), "{} vs {}", e(0.999), e(0.5));
        assert_eq!(o.per_action.len(), 64);
        assert!(o.per_action.iter().all(|a| (0.0..=1.0).contains(&a.test)));
        let report = std::fs::read_to_string(tmp.join("report.html")).unwrap();
        assert!(
            report.contains("axis `action` (index)"),
            "report names the axis"
        );
        let csv = std::fs::read_to_string(tmp.join("results.csv")).unwrap();
        assert!(csv.starts_with(
            "environment,policy,theta,trials,mean_contacts,se_contacts,mean_err,se_err,capped\n"
        ));
        assert!(!o.calibration.is_empty() && o.calibration.iter().all(|c| c.overall.0.is_finite()));
        let _ = std::fs::remove_dir_all(&tmp);
    }

    #[test]
    fn bad_configs_name_the_field() {
        let base = ExploreConfig::palpation().unwrap();
        for (c, field) in [
            (
                ExploreConfig {
                    initial: vec![0.5],
                    ..base.clone()
                },
                "initial",
            ),
            (
                ExploreConfig {
                    initial: vec![3.0, 3.0],
                    ..base.clone()
                },
                "initial",
            ),
            (
                ExploreConfig {
                    theta: vec![1.5],
                    ..base.clone()
                },
                "theta",
            ),
            (
                ExploreConfig {
                    trials: 0,
                    ..base.clone()
                },
                "trials",
            ),
            (
                ExploreConfig {
                    max_contacts: Some(0),
                    ..base.clone()
                },
                "max_contacts",
            ),
        ] {
            let e = run_explore_in(&c, &root(), Path::new("/nonexistent-abp-out")).unwrap_err();
            assert!(
                matches!(&e, ExperimentError::InvalidConfig { field: f, .. } if *f == field),
                "{field}: {e}"
            );
        }
        let c = ExploreConfig::from_ron("Explore(initial_deg: [1.0, 2.0])", Path::new("x.ron"))
            .unwrap();
        assert_eq!(c.initial, vec![1.0, 2.0], "initial_deg is an alias");
        assert!(ExploreConfig::from_ron("Explore(orientation: 1)", Path::new("x.ron")).is_err());
    }
}
