//! Findings judged over several recordings and run seeds (`--recordings K`,
//! `--repeats R`): the plan of runs, the simulated recordings (the built-in
//! data set rebuilt from other recipe seeds), and the evidence report that
//! says in how many runs each finding holds and pools its effect sizes.
//!
//! Every run is an ordinary sweep folder under `<out>/runs/`; the top folder
//! holds `report.html`, `findings.csv` (one row per effect size, pooled) and
//! `effects.csv` (one row per effect size and run), written by
//! `crate::reports::evidence`.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use abp_data::TapDtype;
use abp_sim::Recipe;

use crate::check::Check;
use crate::evidence_stats::{Interval, RunEffect, pool};
use crate::prepare::builtin_dir;
use crate::source::DatasetSource;
use crate::{ExperimentError, Result};

/// How many recordings and run seeds a sweep is judged over.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RepeatPlan {
    /// Simulated recordings: the shipped recipe, then the same recipe with seeds 1, 2, ...
    pub recordings: usize,
    /// Run seeds per recording: the config's seed, then the next ones.
    pub repeats: usize,
}

impl Default for RepeatPlan {
    fn default() -> Self {
        Self {
            recordings: 1,
            repeats: 1,
        }
    }
}

impl RepeatPlan {
    /// Whether this is a single run (the ordinary sweep, no evidence report).
    pub fn is_single(&self) -> bool {
        self.recordings == 1 && self.repeats == 1
    }

    /// Checks both counts are at least 1.
    pub fn check(&self) -> Result<()> {
        for (field, v) in [("recordings", self.recordings), ("repeats", self.repeats)] {
            if v == 0 {
                return Err(ExperimentError::InvalidConfig {
                    field,
                    reason: "must be at least 1".into(),
                });
            }
        }
        Ok(())
    }
}

/// One run of a plan.
#[derive(Debug, Clone, PartialEq)]
pub struct RunKey {
    /// Recording number, 1-based (1 = the shipped data set).
    pub recording: usize,
    /// Recipe seed of the recording (`None` for a data set folder).
    pub recipe_seed: Option<u64>,
    /// Run seed.
    pub run_seed: u64,
}

impl RunKey {
    /// Folder name under `<out>/runs/`.
    pub fn folder(&self) -> String {
        format!("recording-{}-run-seed-{}", self.recording, self.run_seed)
    }

    /// `"recording 2 (recipe seed 1), run seed 3"`.
    pub fn label(&self) -> String {
        match self.recipe_seed {
            Some(s) => format!(
                "recording {} (recipe seed {s}), run seed {}",
                self.recording, self.run_seed
            ),
            None => format!("recording {}, run seed {}", self.recording, self.run_seed),
        }
    }
}

/// Folder name under `datasets/build/` of a built-in data set rebuilt with `seed`.
pub fn recording_name(name: &str, seed: u64) -> String {
    format!("{name}@seed-{seed}")
}

/// The data sources of `count` recordings of `source`: recording 1 is `source`
/// itself (the shipped recipe seed), recording `k >= 2` the same built-in recipe
/// with recipe seed `k - 1` (skipping the shipped seed), built once into
/// `datasets/build/<name>@seed-<seed>` and reused while its recorded recipe matches. Returns each source with its
/// recipe seed.
pub fn recordings(
    source: &DatasetSource,
    count: usize,
    datasets_root: &Path,
) -> Result<Vec<(DatasetSource, Option<u64>)>> {
    let name = match source {
        DatasetSource::Builtin(name) => name,
        DatasetSource::Dir(dir) => {
            if count > 1 {
                return Err(ExperimentError::InvalidConfig {
                    field: "recordings",
                    reason: format!(
                        "{} is one recorded data set; more recordings need a built-in data set (solid-2d, rl-1d, hand-6) to rebuild from other recipe seeds",
                        dir.display()
                    ),
                });
            }
            return Ok(vec![(source.clone(), None)]);
        }
    };
    let shipped = Recipe::builtin(name)?;
    let mut out = vec![(source.clone(), Some(shipped.seed))];
    let seeds = (1u64..).filter(|&s| s != shipped.seed);
    for seed in seeds.take(count.saturating_sub(1)) {
        let mut recipe = shipped.clone();
        recipe.seed = seed;
        let dir = builtin_dir(datasets_root, &recording_name(name, recipe.seed));
        if !recipe.is_built_in(&dir) {
            tracing::info!(dataset = %name, seed = recipe.seed, dir = %dir.display(), "building a recording from the recipe with another seed");
            recipe.ensure_built(&dir, TapDtype::F32)?;
        }
        out.push((DatasetSource::Dir(dir), Some(recipe.seed)));
    }
    Ok(out)
}

/// The runs of `plan`: recordings outer, run seeds `base, base + 1, ...` inner.
pub fn plan_runs(
    plan: RepeatPlan,
    sources: &[(DatasetSource, Option<u64>)],
    base_seed: u64,
) -> Vec<(RunKey, DatasetSource)> {
    let mut runs = Vec::new();
    for (k, (source, recipe_seed)) in sources.iter().enumerate().take(plan.recordings) {
        for r in 0..plan.repeats {
            runs.push((
                RunKey {
                    recording: k + 1,
                    recipe_seed: *recipe_seed,
                    run_seed: base_seed.wrapping_add(r as u64),
                },
                source.clone(),
            ));
        }
    }
    runs
}

/// One run's effect size behind one finding.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Effect {
    /// Finding number (1-based position in the run's check table).
    pub(crate) finding: usize,
    /// What is measured, with its unit.
    pub(crate) name: String,
    /// The finding's bar on it, in words.
    pub(crate) bar: String,
    /// The value and its Monte Carlo SE.
    pub(crate) run: RunEffect,
}

/// What one run of a plan found.
#[derive(Debug, Clone)]
pub struct RunEvidence {
    /// Which run.
    pub key: RunKey,
    /// Its output folder.
    pub dir: PathBuf,
    /// Its check table.
    pub checks: Vec<Check>,
    /// Its effect sizes.
    pub(crate) effects: Vec<Effect>,
}

/// One effect size pooled over the runs.
#[derive(Debug, Clone, PartialEq)]
pub struct PooledEffect {
    /// Finding number.
    pub finding: usize,
    /// What is measured.
    pub name: String,
    /// The finding's bar on it.
    pub bar: String,
    /// Pooled estimate and interval.
    pub interval: Interval,
}

/// One finding over the runs.
#[derive(Debug, Clone, PartialEq)]
pub struct FindingEvidence {
    /// Finding number.
    pub number: usize,
    /// The finding (the first run's check name).
    pub name: String,
    /// Verdict per run, in run order.
    pub passes: Vec<bool>,
    /// Its effect sizes.
    pub effects: Vec<PooledEffect>,
}

impl FindingEvidence {
    /// Runs in which the finding holds.
    pub fn holds(&self) -> usize {
        self.passes.iter().filter(|p| **p).count()
    }
}

/// Pools the runs' checks and effects finding by finding.
pub fn summarise(runs: &[RunEvidence]) -> Vec<FindingEvidence> {
    let Some(first) = runs.first() else {
        return Vec::new();
    };
    first
        .checks
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let number = i + 1;
            let mut names: Vec<(&str, &str)> = Vec::new();
            for e in runs.iter().flat_map(|r| &r.effects) {
                if e.finding == number && !names.iter().any(|(n, _)| *n == e.name) {
                    names.push((&e.name, &e.bar));
                }
            }
            let effects = names
                .into_iter()
                .filter_map(|(name, bar)| {
                    let values: Vec<RunEffect> = runs
                        .iter()
                        .flat_map(|r| &r.effects)
                        .filter(|e| e.finding == number && e.name == name)
                        .map(|e| e.run)
                        .collect();
                    pool(&values).map(|interval| PooledEffect {
                        finding: number,
                        name: name.to_string(),
                        bar: bar.to_string(),
                        interval,
                    })
                })
                .collect();
            FindingEvidence {
                number,
                name: c.name.clone(),
                passes: runs
                    .iter()
                    .map(|r| r.checks.get(i).is_some_and(|c| c.pass))
                    .collect(),
                effects,
            }
        })
        .collect()
}

/// What a sweep over several recordings and run seeds returns.
#[derive(Debug, Clone)]
pub struct EvidenceOutcome {
    /// The top output folder.
    pub out: PathBuf,
    /// Every run.
    pub runs: Vec<RunEvidence>,
    /// Every finding over the runs.
    pub findings: Vec<FindingEvidence>,
    /// Monte Carlo seconds summed over the runs.
    pub monte_carlo_s: f64,
}

impl EvidenceOutcome {
    /// The findings as terminal text: `[k/N] finding — pooled effects`.
    pub fn text(&self) -> String {
        let mut s = String::new();
        for f in &self.findings {
            let _ = writeln!(
                s,
                "[{}/{}] {} — {}",
                f.holds(),
                f.passes.len(),
                f.name,
                effects_text(&f.effects)
            );
        }
        s
    }
}

pub(crate) fn effects_text(effects: &[PooledEffect]) -> String {
    if effects.is_empty() {
        return "no effect size".into();
    }
    effects
        .iter()
        .map(|e| format!("{} {} (bar {})", e.name, e.interval.show(3), e.bar))
        .collect::<Vec<_>>()
        .join("; ")
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A run with one effect size (finding 1) and the given check verdicts.
    pub(crate) fn run(recording: usize, seed: u64, passes: &[bool], effect: f64) -> RunEvidence {
        RunEvidence {
            key: RunKey {
                recording,
                recipe_seed: Some(recording as u64),
                run_seed: seed,
            },
            dir: PathBuf::from(format!("runs/{recording}-{seed}")),
            checks: passes
                .iter()
                .enumerate()
                .map(|(i, &pass)| Check {
                    name: format!("{}. finding", i + 1),
                    pass,
                    detail: String::new(),
                })
                .collect(),
            effects: vec![Effect {
                finding: 1,
                name: "ratio".into(),
                bar: ">= 3".into(),
                run: RunEffect {
                    value: effect,
                    se: Some(0.1),
                },
            }],
        }
    }

    #[test]
    fn findings_count_runs_and_pool_effects() {
        let runs = vec![
            run(1, 1, &[true, true], 3.5),
            run(2, 1, &[false, true], 2.5),
            run(3, 1, &[true, false], 4.5),
        ];
        let f = summarise(&runs);
        assert_eq!(f.len(), 2);
        assert_eq!(f[0].holds(), 2);
        assert_eq!(f[0].passes, [true, false, true]);
        assert_eq!(f[1].holds(), 2);
        let e = &f[0].effects[0].interval;
        assert!((e.estimate - 3.5).abs() < 1e-12);
        // t(2) 97.5 % = 4.303, sd 1, se 1/sqrt 3.
        let half = 4.303 / 3f64.sqrt();
        assert!((e.hi.unwrap() - 3.5 - half).abs() < 2e-3);
        assert!(f[1].effects.is_empty());
    }

    #[test]
    fn plans_order_recordings_then_seeds_and_refuse_zero() {
        let sources = vec![
            (DatasetSource::Builtin("solid-2d".into()), Some(2013)),
            (DatasetSource::Dir("x".into()), Some(1)),
        ];
        let plan = RepeatPlan {
            recordings: 2,
            repeats: 3,
        };
        let runs = plan_runs(plan, &sources, 5);
        assert_eq!(runs.len(), 6);
        assert_eq!(runs[0].0.run_seed, 5);
        assert_eq!(runs[2].0.run_seed, 7);
        assert_eq!(runs[3].0.recording, 2);
        assert_eq!(runs[3].0.folder(), "recording-2-run-seed-5");
        assert!(RepeatPlan::default().is_single());
        assert!(
            RepeatPlan {
                recordings: 0,
                repeats: 1
            }
            .check()
            .is_err()
        );
        // A folder is one recording.
        let dir = DatasetSource::Dir("somewhere".into());
        assert!(recordings(&dir, 2, Path::new(".")).is_err());
        assert_eq!(recordings(&dir, 1, Path::new(".")).unwrap().len(), 1);
    }

    #[test]
    fn recordings_are_built_once_with_other_recipe_seeds() {
        let root = tempfile::tempdir().unwrap();
        let source = DatasetSource::Builtin("hand-6".into());
        let list = recordings(&source, 2, root.path()).unwrap();
        let shipped = Recipe::builtin("hand-6").unwrap().seed;
        assert_eq!(list[0], (source.clone(), Some(shipped)));
        let DatasetSource::Dir(dir) = &list[1].0 else {
            panic!("recording 2 is a folder")
        };
        assert_eq!(dir, &root.path().join("build").join("hand-6@seed-1"));
        assert_eq!(list[1].1, Some(1));
        let checksum = abp_data::checksum(dir).unwrap();
        let modified = std::fs::metadata(dir.join(abp_data::MANIFEST_FILE))
            .unwrap()
            .modified()
            .unwrap();
        // Reused, not rebuilt.
        recordings(&source, 2, root.path()).unwrap();
        let again = std::fs::metadata(dir.join(abp_data::MANIFEST_FILE))
            .unwrap()
            .modified()
            .unwrap();
        assert_eq!(modified, again);
        assert_eq!(abp_data::checksum(dir).unwrap(), checksum);
    }
}
