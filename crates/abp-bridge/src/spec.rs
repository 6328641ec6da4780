//! What a client asks for when it configures a session, and the session it gets.
//!
//! Shared by the JSON-lines bridge and the Python `abp.Session`, so both build
//! exactly the same Rust loop ([`abp_loop::TapperSession`] or
//! [`abp_loop::ActionSession`]) from the same options.

use std::sync::Arc;

use abp_core::{ClassMove, ContactRef, LocationGrid};
use abp_loop::{
    ActionModel, ActionSession, ActionStep, LoopError, SessionParams, TapperSession, TapperStep,
};
use abp_model::HistogramModel;
use abp_policy::{
    ActionPolicy, ExplorationParams, FixationNoiseParams, FixationParams, FixationPoint,
    FixationWithNoise, InfoGainActionParams, InfoGainActions, InfoGainMoveParams, InfoGainMoves,
    InfoGainParams, IntrinsicMotivation, IntrinsicParams, MoveTargets, Passive, Policy,
    RandomExploration,
};

use crate::{BridgeError, Result, Served};

/// The control policy of a session.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PolicyKind {
    /// Location-steered: never move ([P000 Fig. 1A]).
    Passive,
    /// Location-steered: fixation point [P000 Eq. 9] gated by `theta_loc` [P000 Eq. 8].
    Fixation,
    /// Location-steered: fixation point with relocation noise `sigma` ([P000 Sec. V-C]).
    FixationNoise,
    /// Action-chosen: uniformly random actions after the initial exploration ([P002 Sec. 3]).
    Random,
    /// Action-chosen: intrinsic motivation [P002 Eq. 8].
    Intrinsic,
    /// Location-steered: information gain over moves, the move whose predicted next
    /// contact leaves the least identity entropy, each candidate's belief shifted by it
    /// [P000 Eq. 10]; predictor from held-out training rows.
    InfoGain,
    /// Action-chosen: information gain over actions (the action whose predicted next
    /// contact leaves the least object entropy; [P002 Eq. 3] rows held out of training).
    InfoGainActions,
}

impl PolicyKind {
    /// Every policy with its client-facing name.
    pub const ALL: [(&'static str, PolicyKind); 7] = [
        ("passive", PolicyKind::Passive),
        ("fixation", PolicyKind::Fixation),
        ("fixation_noise", PolicyKind::FixationNoise),
        ("random", PolicyKind::Random),
        ("intrinsic", PolicyKind::Intrinsic),
        ("info_gain", PolicyKind::InfoGain),
        ("info_gain_actions", PolicyKind::InfoGainActions),
    ];

    /// The policy called `name` (errors name the field `policy` and list the choices).
    pub fn parse(name: &str) -> Result<Self> {
        Self::ALL
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, k)| *k)
            .ok_or_else(|| {
                let names: Vec<&str> = Self::ALL.iter().map(|(n, _)| *n).collect();
                BridgeError::field(
                    "policy",
                    format!("unknown policy {name:?}; one of {}", names.join(", ")),
                )
            })
    }

    /// The client-facing name.
    pub fn name(self) -> &'static str {
        Self::ALL
            .iter()
            .find(|(_, k)| *k == self)
            .map_or("?", |(n, _)| *n)
    }

    /// Whether the policy chooses actions (an action-chosen session) rather than moves.
    pub fn is_action(self) -> bool {
        matches!(
            self,
            PolicyKind::Random | PolicyKind::Intrinsic | PolicyKind::InfoGainActions
        )
    }
}

/// The options of one session.
///
/// | Name | Default | Meaning | Range |
/// |---|---|---|---|
/// | `policy` | — | see [`PolicyKind`] | `passive`, `fixation`, `fixation_noise`, `random`, `intrinsic`, `info_gain`, `info_gain_actions` |
/// | `theta_id` | — | identity thresholds [P000 Eq. 7]; one session decides them all | ascending, each in (0, 1) |
/// | `theta_loc` | `0` | location threshold of the fixation and `info_gain` policies [P000 Eq. 8] | `[0, 1]` |
/// | `fixation` | the grid centre | fixation point, physical units per axis [P000 Eq. 9] | inside the grid |
/// | `sigma` | — (required by `fixation_noise`) | relocation noise, class units per axis (one value = every axis) | `>= 0` |
/// | `initial` | `[]` | action policies: actions of the first contacts | distinct, `< n_actions` |
/// | `stride` | `2` (the SOLID sweep's) | `info_gain`: candidate targets every `stride`-th class per axis (one value = every axis), plus staying | `>= 1` |
/// | `max_hypotheses` | `16` | information gain: most hypothesis classes in the expectation | `>= 1` |
/// | `mass_fraction` | `0.99` | information gain: belief mass after which no more hypotheses are added | `(0, 1]` |
/// | `max_contacts` | `100` | contact cap | `>= 1` |
/// | `min_contacts` | `1` | action sessions: the stop rule applies from this contact on | `1..=max_contacts` |
/// | `seed` | `0` | the policy's random stream | any |
#[derive(Debug, Clone, PartialEq)]
pub struct SessionSpec {
    /// The policy.
    pub policy: PolicyKind,
    /// Identity thresholds, ascending.
    pub theta_id: Vec<f64>,
    /// Location threshold of the fixation policies.
    pub theta_loc: f64,
    /// Fixation point (physical units); `None` = the centre class of every axis.
    pub fixation: Option<Vec<f64>>,
    /// Relocation noise per axis (class units).
    pub sigma: Option<Vec<f64>>,
    /// Initial exploration of the action policies.
    pub initial: Vec<usize>,
    /// `info_gain`: target stride per axis (`None` = 2 on every axis).
    pub stride: Option<Vec<usize>>,
    /// Information gain: objective and hypothesis pruning.
    pub info: InfoGainParams,
    /// Contact cap.
    pub max_contacts: u32,
    /// First contact the stop rule applies at (action sessions).
    pub min_contacts: u32,
    /// Seed of the policy's random stream.
    pub seed: u64,
}

impl SessionSpec {
    /// `policy` deciding `theta_id`, every other option at its default.
    pub fn new(policy: PolicyKind, theta_id: impl Into<Vec<f64>>) -> Self {
        Self {
            policy,
            theta_id: theta_id.into(),
            theta_loc: 0.0,
            fixation: None,
            sigma: None,
            initial: Vec::new(),
            stride: None,
            info: InfoGainParams::default(),
            max_contacts: 100,
            min_contacts: 1,
            seed: 0,
        }
    }

    /// Errors naming the first option that was set although the policy does not
    /// read it (a `sigma` given to `info_gain` would otherwise be ignored silently).
    fn check_options_read(&self) -> Result<()> {
        use PolicyKind::{Fixation, FixationNoise, InfoGain, InfoGainActions, Intrinsic, Random};
        let p = self.policy;
        let set_but_unread = [
            (
                "theta_loc",
                self.theta_loc != 0.0,
                matches!(p, Fixation | FixationNoise | InfoGain),
            ),
            (
                "fixation",
                self.fixation.is_some(),
                matches!(p, Fixation | FixationNoise),
            ),
            ("sigma", self.sigma.is_some(), matches!(p, FixationNoise)),
            (
                "initial",
                !self.initial.is_empty(),
                matches!(p, Random | Intrinsic | InfoGainActions),
            ),
            ("stride", self.stride.is_some(), matches!(p, InfoGain)),
            (
                "max_hypotheses",
                self.info.max_hypotheses != InfoGainParams::default().max_hypotheses,
                matches!(p, InfoGain | InfoGainActions),
            ),
            (
                "mass_fraction",
                self.info.mass_fraction != InfoGainParams::default().mass_fraction,
                matches!(p, InfoGain | InfoGainActions),
            ),
            ("min_contacts", self.min_contacts != 1, p.is_action()),
        ];
        match set_but_unread.iter().find(|(_, set, read)| *set && !*read) {
            Some(&(field, _, _)) => Err(BridgeError::field(
                field,
                format!(
                    "policy `{}` does not read `{field}`: leave it out (see docs/bridge.md for which policy reads which option)",
                    p.name()
                ),
            )),
            None => Ok(()),
        }
    }

    fn params(&self) -> Result<SessionParams> {
        self.check_options_read()?;
        let params = SessionParams {
            thresholds: self.theta_id.clone(),
            max_contacts: self.max_contacts,
            min_contacts: self.min_contacts,
            seed: self.seed,
        };
        params.check().map_err(rename_thresholds)?;
        Ok(params)
    }
}

/// `abp-loop` calls the identity thresholds `thresholds`; clients call them `theta_id`.
fn rename_thresholds(e: LoopError) -> BridgeError {
    match e {
        LoopError::InvalidParams { field, reason } => BridgeError::field(
            if field == "thresholds" {
                "theta_id"
            } else {
                field
            },
            reason,
        ),
        other => BridgeError::Loop(other),
    }
}

/// The centre of every axis of `grid`, in physical units (a point inside the centre class).
pub fn grid_centre(grid: &LocationGrid) -> Vec<f64> {
    grid.axes()
        .iter()
        .map(|a| a.origin + ((a.classes / 2) as f64 + 0.5) * a.step)
        .collect()
}

fn policy_err(field: &'static str) -> impl FnOnce(abp_policy::PolicyError) -> BridgeError {
    move |source| BridgeError::Policy { field, source }
}

fn tapper_policy(
    spec: &SessionSpec,
    model: &HistogramModel,
    served: &Served,
) -> Result<Box<dyn Policy>> {
    let grid = model.space().location();
    let target = || spec.fixation.clone().unwrap_or_else(|| grid_centre(grid));
    let field = if spec.fixation.is_some() {
        "fixation"
    } else {
        "theta_loc"
    };
    Ok(match spec.policy {
        PolicyKind::Passive => Box::new(Passive),
        PolicyKind::Fixation => Box::new(
            FixationPoint::new(grid, &FixationParams::new(target(), spec.theta_loc))
                .map_err(policy_err(field))?,
        ),
        PolicyKind::FixationNoise => {
            let sigma = match spec.sigma.as_deref() {
                None => {
                    return Err(BridgeError::field(
                        "sigma",
                        "policy `fixation_noise` needs the relocation noise `sigma` (class units)",
                    ));
                }
                Some([s]) => vec![*s; grid.n_axes()],
                Some(s) => s.to_vec(),
            };
            Box::new(
                FixationWithNoise::new(
                    grid,
                    &FixationNoiseParams::new(target(), spec.theta_loc, sigma),
                )
                .map_err(policy_err("sigma"))?,
            )
        }
        PolicyKind::InfoGain => {
            let stride = match spec.stride.as_deref() {
                None => vec![2; grid.n_axes()],
                Some([s]) => vec![*s; grid.n_axes()],
                Some(s) => s.to_vec(),
            };
            let params = InfoGainMoveParams {
                targets: MoveTargets::Stride(stride),
                theta_loc: spec.theta_loc,
                info: spec.info.clone(),
                ..InfoGainMoveParams::default()
            };
            let valid = params
                .check(grid)
                .map_err(|e| policy_err(param_field(&e, "stride"))(e))?;
            Box::new(
                InfoGainMoves::from_valid(model.space(), served.tapper_predictor(model)?, valid)
                    .map_err(policy_err("policy"))?,
            )
        }
        PolicyKind::Random | PolicyKind::Intrinsic | PolicyKind::InfoGainActions => {
            unreachable!("action policies are built by action_policy")
        }
    })
}

/// The session option a policy parameter error is about (`default` unless it names one).
fn param_field(e: &abp_policy::PolicyError, default: &'static str) -> &'static str {
    use abp_policy::PolicyError::{InvalidCount, InvalidParameter};
    match e {
        InvalidCount { name, .. } | InvalidParameter { name, .. }
            if ["max_hypotheses", "mass_fraction", "theta_loc"].contains(name) =>
        {
            name
        }
        _ => default,
    }
}

fn action_policy(
    spec: &SessionSpec,
    model: &ActionModel,
    served: &Served,
) -> Result<Box<dyn ActionPolicy>> {
    let n_actions = model.n_actions();
    Ok(match spec.policy {
        PolicyKind::Random => Box::new(
            RandomExploration::new(n_actions, &ExplorationParams::new(spec.initial.clone()))
                .map_err(policy_err("initial"))?,
        ),
        PolicyKind::Intrinsic => {
            // [P002 Eq. 8] reads the trial's decision threshold: the largest one here.
            let theta = spec.theta_id.last().copied().unwrap_or(0.5);
            Box::new(
                IntrinsicMotivation::new(
                    n_actions,
                    &IntrinsicParams::new(spec.initial.clone(), theta),
                )
                .map_err(policy_err("initial"))?,
            )
        }
        PolicyKind::InfoGainActions => {
            let params = InfoGainActionParams::new(spec.initial.clone(), spec.info.clone());
            let valid = params
                .check(n_actions)
                .map_err(|e| policy_err(param_field(&e, "initial"))(e))?;
            Box::new(
                InfoGainActions::from_valid(
                    model.belief_space(),
                    served.action_predictor(model)?,
                    valid,
                )
                .map_err(policy_err("policy"))?,
            )
        }
        _ => unreachable!("location-steered policies are built by tapper_policy"),
    })
}

/// One online session of either shape.
#[derive(Debug)]
pub enum AnySession {
    /// Location-steered (paper 000).
    Tapper(TapperSession),
    /// Action-chosen (paper 002).
    Action(ActionSession),
}

/// What one contact gave.
#[derive(Debug, Clone, PartialEq)]
pub enum AnyStep {
    /// From a location-steered session.
    Tapper(TapperStep),
    /// From an action-chosen session.
    Action(ActionStep),
}

impl AnyStep {
    /// Every threshold decided, or the contact cap reached.
    pub fn done(&self) -> bool {
        match self {
            AnyStep::Tapper(s) => s.done,
            AnyStep::Action(s) => s.done,
        }
    }
}

impl AnySession {
    /// Builds the session `spec` asks for: a location-steered one over `served.tapper`,
    /// or an action-chosen one over `served.action` (the information-gain policies with
    /// the predictors of `served`'s training split). Errors name the option at fault, or
    /// say which model the server lacks.
    pub fn new(spec: &SessionSpec, served: &Served) -> Result<Self> {
        let params = spec.params()?;
        if spec.policy.is_action() {
            let model = served.action.as_ref().ok_or_else(|| {
                BridgeError::field(
                    "policy",
                    format!(
                        "`{}` chooses actions: it needs a data set with exactly one location axis (the action)",
                        spec.policy.name()
                    ),
                )
            })?;
            let policy = action_policy(spec, model, served)?;
            Ok(Self::Action(
                ActionSession::new(Arc::clone(model), policy, params).map_err(rename_thresholds)?,
            ))
        } else {
            let model = served.tapper.as_ref().ok_or_else(|| {
                BridgeError::field(
                    "policy",
                    format!(
                        "`{}` steers locations: no location model is served",
                        spec.policy.name()
                    ),
                )
            })?;
            let policy = tapper_policy(spec, model, served)?;
            Ok(Self::Tapper(
                TapperSession::new(Arc::clone(model), policy, params).map_err(rename_thresholds)?,
            ))
        }
    }

    /// `(samples, channels)` of the contacts the session scores.
    pub fn contact_shape(&self) -> (usize, usize) {
        match self {
            AnySession::Tapper(s) => (s.model().samples(), s.model().channels()),
            AnySession::Action(s) => s.model().contact_shape(),
        }
    }

    /// Length of a log-likelihood row this session takes (joint classes or objects).
    pub fn row_len(&self) -> usize {
        match self {
            AnySession::Tapper(s) => s.model().n_classes(),
            AnySession::Action(s) => s.model().n_objects(),
        }
    }

    /// Scores and takes one contact.
    pub fn observe(&mut self, contact: ContactRef<'_>) -> Result<AnyStep> {
        Ok(match self {
            AnySession::Tapper(s) => AnyStep::Tapper(s.observe(contact)?),
            AnySession::Action(s) => AnyStep::Action(s.observe(contact)?),
        })
    }

    /// Takes one contact the caller scored (`log P(z | class)`).
    pub fn observe_log_likelihood(&mut self, row: &[f64]) -> Result<AnyStep> {
        Ok(match self {
            AnySession::Tapper(s) => AnyStep::Tapper(s.observe_log_likelihood(row)?),
            AnySession::Action(s) => AnyStep::Action(s.observe_log_likelihood(row)?),
        })
    }

    /// Reports the executed move (location-steered sessions; errors name `move`).
    pub fn moved(&mut self, deltas: &[i64]) -> Result<()> {
        match self {
            AnySession::Tapper(s) => {
                let mv = ClassMove::new(deltas)
                    .map_err(|e| BridgeError::field("move", e.to_string()))?;
                s.moved(&mv)
                    .map_err(|e| BridgeError::field("move", e.to_string()))
            }
            AnySession::Action(_) => Err(BridgeError::field(
                "move",
                "an action-chosen session takes no moves: take the contact at `next_action`",
            )),
        }
    }

    /// Starts a new trial.
    pub fn reset(&mut self) -> Result<()> {
        match self {
            AnySession::Tapper(s) => {
                s.reset();
                Ok(())
            }
            AnySession::Action(s) => Ok(s.reset()?),
        }
    }

    /// The action of the next contact (action sessions that are not done).
    pub fn next_action(&self) -> Option<usize> {
        match self {
            AnySession::Tapper(_) => None,
            AnySession::Action(s) => s.next_action(),
        }
    }

    /// The move asked for and not yet reported (location-steered sessions).
    pub fn pending_move(&self) -> Option<&ClassMove> {
        match self {
            AnySession::Tapper(s) => s.pending_move(),
            AnySession::Action(_) => None,
        }
    }

    /// Contacts of the current trial.
    pub fn contacts(&self) -> u32 {
        match self {
            AnySession::Tapper(s) => s.contacts(),
            AnySession::Action(s) => s.contacts(),
        }
    }

    /// `"tapper"` or `"action"`.
    pub fn kind(&self) -> &'static str {
        match self {
            AnySession::Tapper(_) => "tapper",
            AnySession::Action(_) => "action",
        }
    }
}
