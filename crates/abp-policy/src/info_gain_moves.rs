//! Information gain over sensor moves on the location grid (the tapper task):
//! choose the move whose next contact is expected to leave the least identity
//! uncertainty, with the belief shifted by each candidate move [P000 Eq. 10].

use abp_core::{ClassMove, ClassSpace, LocationGrid, MAX_AXES};
use abp_filter::Belief;
use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::fixation::check_unit_interval;
use crate::info_gain::Scorer;
use crate::{ContactPredictor, InfoGainParams, Policy, PolicyError, Result, ValidInfoGain};

/// The candidate targets of [`InfoGainMoves`]: location classes the MAP
/// location is moved onto (the candidate move to target `t` is
/// `Δ = t - x_loc`, as a fixation move of [P000 Eq. 9]).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub enum MoveTargets {
    /// Every location class of the grid. The default.
    #[default]
    All,
    /// Every `stride[a]`-th class on each axis `a`, starting at class 0
    /// (e.g. `[2, 2]` on the 20 x 10 grid: 10 x 5 = 50 targets).
    Stride(Vec<usize>),
    /// The classes holding these points, in the axis units (like fixation
    /// targets); repeated classes count once.
    Points(Vec<Vec<f64>>),
}

/// Parameters of [`InfoGainMoves`]; [`InfoGainMoveParams::check`] validates them against a grid.
///
/// | Name | Default | Purpose | Range |
/// |---|---|---|---|
/// | `targets` | `All` | candidate target classes for the MAP location | `All`; `Stride(s)` with one `s >= 1` per axis; `Points(p)` with every point inside the grid |
/// | `stay` | `true` | also consider the zero move (tap again here); considered first, so it wins ties | `true`, `false` (with `false` the target list must not be empty) |
/// | `theta_loc` | `0.0` | location threshold of [P000 Eq. 8]: only move when `max_l P(x_l) > theta_loc`; `1` never moves | `[0, 1]` |
/// | `info` | [`InfoGainParams::default`] | objective and hypothesis pruning (table there) | see [`InfoGainParams`] |
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InfoGainMoveParams {
    /// Candidate target classes.
    #[serde(default)]
    pub targets: MoveTargets,
    /// Whether the zero move is a candidate.
    #[serde(default = "yes")]
    pub stay: bool,
    /// Location threshold of [P000 Eq. 8].
    #[serde(default)]
    pub theta_loc: f64,
    /// Objective and pruning.
    #[serde(default)]
    pub info: InfoGainParams,
}

fn yes() -> bool {
    true
}

impl Default for InfoGainMoveParams {
    fn default() -> Self {
        Self {
            targets: MoveTargets::default(),
            stay: true,
            theta_loc: 0.0,
            info: InfoGainParams::default(),
        }
    }
}

impl InfoGainMoveParams {
    /// Default parameters with candidate targets `targets`.
    pub fn new(targets: MoveTargets) -> Self {
        Self {
            targets,
            ..Self::default()
        }
    }

    /// Checks the parameters against `grid` and lists the target classes.
    ///
    /// Errors: a stride or point with the wrong number of axes
    /// ([`PolicyError::AxisCount`]), a zero stride ([`PolicyError::InvalidStride`]),
    /// a point outside the grid ([`PolicyError::TargetOutsideGrid`]), no
    /// candidate at all ([`PolicyError::NoCandidates`]), `theta_loc` outside
    /// `[0, 1]` or bad [`InfoGainParams`].
    pub fn check(&self, grid: &LocationGrid) -> Result<ValidInfoGainMoves> {
        check_unit_interval("theta_loc", self.theta_loc)?;
        let info = self.info.check()?;
        let axes = grid.axes();
        let targets: Vec<usize> = match &self.targets {
            MoveTargets::All => (0..grid.len()).collect(),
            MoveTargets::Stride(stride) => {
                check_axes("stride", stride.len(), grid.n_axes())?;
                if let Some((axis, _)) = axes.iter().zip(stride).find(|(_, s)| **s == 0) {
                    return Err(PolicyError::InvalidStride {
                        axis: axis.name.clone(),
                    });
                }
                (0..grid.len())
                    .filter(|&l| {
                        (0..grid.n_axes()).all(|a| grid.coord(l, a).is_multiple_of(stride[a]))
                    })
                    .collect()
            }
            MoveTargets::Points(points) => {
                let mut out = Vec::with_capacity(points.len());
                for p in points {
                    check_axes("target point", p.len(), grid.n_axes())?;
                    if let Some((axis, &value)) = axes
                        .iter()
                        .zip(p)
                        .find(|(axis, v)| axis.class_of(**v).is_none())
                    {
                        return Err(PolicyError::TargetOutsideGrid {
                            axis: axis.name.clone(),
                            value,
                            unit: axis.unit.clone(),
                            min: axis.origin,
                            max: axis.origin + axis.span(),
                        });
                    }
                    let l = grid
                        .class_of(p)
                        .expect("every coordinate is inside its axis");
                    if !out.contains(&l) {
                        out.push(l);
                    }
                }
                out
            }
        };
        if targets.is_empty() && !self.stay {
            return Err(PolicyError::NoCandidates);
        }
        let mut classes = [1; MAX_AXES];
        for (c, axis) in classes.iter_mut().zip(axes) {
            *c = axis.classes;
        }
        Ok(ValidInfoGainMoves {
            targets,
            stay: self.stay,
            theta_loc: self.theta_loc,
            info,
            classes,
            n_axes: grid.n_axes(),
        })
    }
}

fn check_axes(what: &'static str, found: usize, expected: usize) -> Result<()> {
    if found == expected {
        Ok(())
    } else {
        Err(PolicyError::AxisCount {
            what,
            expected,
            found,
        })
    }
}

/// Checked [`InfoGainMoveParams`]: the candidate targets as flat location classes of one grid.
#[derive(Debug, Clone, PartialEq)]
pub struct ValidInfoGainMoves {
    targets: Vec<usize>,
    stay: bool,
    theta_loc: f64,
    info: ValidInfoGain,
    classes: [usize; MAX_AXES],
    n_axes: usize,
}

impl ValidInfoGainMoves {
    /// Candidate target flat locations, in evaluation order.
    pub fn targets(&self) -> &[usize] {
        &self.targets
    }

    /// Whether the zero move is a candidate.
    pub fn stay(&self) -> bool {
        self.stay
    }

    /// The location threshold of [P000 Eq. 8].
    pub fn theta_loc(&self) -> f64 {
        self.theta_loc
    }

    /// The checked expectation parameters.
    pub fn info(&self) -> &ValidInfoGain {
        &self.info
    }

    /// Class counts per axis of the grid it was checked against.
    pub fn axis_classes(&self) -> &[usize] {
        &self.classes[..self.n_axes]
    }
}

/// Information-gain move selection on the location grid (the tapper task); a [`Policy`].
///
/// When the [P000 Eq. 8] gate fires (`max_l P(x_l) > theta_loc`, MAP location
/// `x_loc`), every candidate move `Δ` (the zero move if `stay`, then
/// `t - x_loc` for each candidate target `t`) is scored by the expected
/// objective after the move and one more contact:
///
/// `E_Δ = sum_c P'(c) * mean_k O(identity marginal of P' * row_{c,k})`,
/// `P' = shift(P(. | z_{1:t}), Δ)` ([P000 Eq. 10], computed on a scratch
/// belief reused across decisions),
///
/// with the hypothesis pruning of [`InfoGainParams`] and the rows of a
/// one-action [`ContactPredictor`] over the joint classes (row `k` of class `c`
/// is a contact class `c` produces). The smallest `E_Δ` wins; ties go to the
/// earliest candidate (so the zero move, then targets in flat order). Since
/// `x_loc` and every target are in the grid, `x_loc + Δ` is in the grid.
/// `decide` does not allocate and uses no randomness.
#[derive(Debug, Clone)]
pub struct InfoGainMoves {
    valid: ValidInfoGainMoves,
    predictor: ContactPredictor,
    scorer: Scorer,
    n_id: usize,
    /// Scratch belief for the shifted candidates.
    shifted: Belief,
    /// (move, expected objective) per candidate of the latest decision.
    scores: Vec<(ClassMove, f64)>,
}

impl InfoGainMoves {
    /// Checks `params` against the grid of `space` and builds the policy.
    ///
    /// Errors: bad parameters, or a predictor with more than one action or
    /// whose classes are not the space's joint classes ([`PolicyError::PredictorShape`]).
    pub fn new(
        space: &ClassSpace,
        predictor: ContactPredictor,
        params: &InfoGainMoveParams,
    ) -> Result<Self> {
        let valid = params.check(space.location())?;
        Self::from_valid(space, predictor, valid)
    }

    /// Builds the policy from parameters checked against the grid of `space`.
    pub fn from_valid(
        space: &ClassSpace,
        predictor: ContactPredictor,
        valid: ValidInfoGainMoves,
    ) -> Result<Self> {
        let shifted = Belief::uniform(space);
        if shifted.axis_classes() != valid.axis_classes() {
            return Err(PolicyError::BeliefMismatch {
                expected: valid.axis_classes().to_vec(),
                found: shifted.axis_classes().to_vec(),
            });
        }
        if predictor.n_actions() != 1 {
            return Err(PolicyError::PredictorShape {
                what: "predictor actions (all moves share one row model)",
                expected: 1,
                found: predictor.n_actions(),
            });
        }
        if predictor.n_classes() != space.len() {
            return Err(PolicyError::PredictorShape {
                what: "predictor classes vs class space",
                expected: space.len(),
                found: predictor.n_classes(),
            });
        }
        Ok(Self {
            scorer: Scorer::new(valid.info, space.identity(), space.len()),
            scores: Vec::with_capacity(valid.targets.len() + 1),
            n_id: space.n_id(),
            shifted,
            predictor,
            valid,
        })
    }

    /// The checked parameters.
    pub fn params(&self) -> &ValidInfoGainMoves {
        &self.valid
    }

    /// The contact predictor.
    pub fn predictor(&self) -> &ContactPredictor {
        &self.predictor
    }

    /// The expected objective `E_Δ` of moving by `mv` and then taking one contact.
    ///
    /// Errors: a belief of another shape, or a move with the wrong number of axes.
    pub fn expected_objective_after(&mut self, belief: &Belief, mv: &ClassMove) -> Result<f64> {
        self.check_belief(belief)?;
        self.score(belief, mv)
    }

    /// The objective of `belief` shifted by `mv`, without a contact.
    pub fn current_objective_after(&mut self, belief: &Belief, mv: &ClassMove) -> Result<f64> {
        self.check_belief(belief)?;
        self.shifted.set_probs(belief.probs())?;
        self.shifted.shift(mv)?;
        Ok(self.scorer.current(self.shifted.probs()))
    }

    /// (move, expected objective) for every candidate of the latest decision
    /// that passed the [P000 Eq. 8] gate, in evaluation order.
    pub fn last_scores(&self) -> &[(ClassMove, f64)] {
        &self.scores
    }

    fn check_belief(&self, belief: &Belief) -> Result<()> {
        if belief.axis_classes() != self.valid.axis_classes() {
            return Err(PolicyError::BeliefMismatch {
                expected: self.valid.axis_classes().to_vec(),
                found: belief.axis_classes().to_vec(),
            });
        }
        if belief.n_id() != self.n_id {
            return Err(PolicyError::PredictorShape {
                what: "belief identities",
                expected: self.n_id,
                found: belief.n_id(),
            });
        }
        Ok(())
    }

    fn score(&mut self, belief: &Belief, mv: &ClassMove) -> Result<f64> {
        if mv.is_zero() {
            if mv.n_axes() != self.valid.n_axes {
                return Err(abp_filter::FilterError::MoveAxes {
                    expected: self.valid.n_axes,
                    found: mv.n_axes(),
                }
                .into());
            }
            return Ok(self.scorer.expected(belief.probs(), &self.predictor, 0));
        }
        self.shifted.set_probs(belief.probs())?;
        self.shifted.shift(mv)?;
        Ok(self
            .scorer
            .expected(self.shifted.probs(), &self.predictor, 0))
    }
}

impl Policy for InfoGainMoves {
    fn name(&self) -> &str {
        "info_gain"
    }

    fn decide(&mut self, belief: &Belief, _rng: &mut dyn Rng) -> Result<ClassMove> {
        self.check_belief(belief)?;
        let n_axes = self.valid.n_axes;
        let zero = ClassMove::zero(n_axes);
        self.scores.clear();
        if self.valid.theta_loc >= 1.0 {
            return Ok(zero);
        }
        let Some(map) = belief.move_decision(self.valid.theta_loc) else {
            return Ok(zero);
        };
        let mut best = (zero, f64::INFINITY);
        if self.valid.stay {
            let e = self.score(belief, &zero)?;
            self.scores.push((zero, e));
            best = (zero, e);
        }
        for t in 0..self.valid.targets.len() {
            let target = self.valid.targets[t];
            if self.valid.stay && target == map {
                continue;
            }
            let mut mv = zero;
            for (a, d) in mv.deltas_mut().iter_mut().enumerate() {
                let to = belief.coord(target, a).expect("targets are in the grid");
                let from = belief.coord(map, a).expect("the MAP is in the grid");
                *d = to as i64 - from as i64;
            }
            let e = self.score(belief, &mv)?;
            self.scores.push((mv, e));
            if e < best.1 {
                best = (mv, e);
            }
        }
        Ok(best.0)
    }
}
