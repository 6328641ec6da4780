//! The fixed initial exploration that precedes every action policy
//! (paper 002, Sec. 3: "an exploration around the object to have an initial belief").

use serde::{Deserialize, Serialize};

use crate::{PolicyError, Result};

/// Parameters of the initial exploration; [`ExplorationParams::check`]
/// validates them against the number of actions.
///
/// | Name | Default | Purpose | Range |
/// |---|---|---|---|
/// | `initial` | `[]` | actions of the first contacts of every trial, in order (e.g. orientation indices `[0, 5, 10, 15, 20, 25]`) | distinct indices `< n_actions`; at most `n_actions` entries |
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExplorationParams {
    /// Actions of the first contacts of a trial, in order.
    #[serde(default)]
    pub initial: Vec<usize>,
}

impl ExplorationParams {
    /// An initial exploration of the actions `initial`, in order.
    pub fn new(initial: impl Into<Vec<usize>>) -> Self {
        Self {
            initial: initial.into(),
        }
    }

    /// Checks the sequence against `n_actions` actions.
    ///
    /// Errors: `n_actions == 0` ([`PolicyError::InvalidCount`]), more entries
    /// than actions ([`PolicyError::InitialExplorationTooLong`]), an index
    /// `>= n_actions` ([`PolicyError::UnknownAction`]) or an action named
    /// twice ([`PolicyError::RepeatedAction`]).
    pub fn check(&self, n_actions: usize) -> Result<InitialExploration> {
        check_n_actions(n_actions)?;
        if self.initial.len() > n_actions {
            return Err(PolicyError::InitialExplorationTooLong {
                len: self.initial.len(),
                n_actions,
            });
        }
        for (second, &action) in self.initial.iter().enumerate() {
            check_action("initial exploration", action, n_actions)?;
            if let Some(first) = self.initial[..second].iter().position(|&a| a == action) {
                return Err(PolicyError::RepeatedAction {
                    action,
                    first,
                    second,
                });
            }
        }
        Ok(InitialExploration {
            actions: self.initial.clone(),
            n_actions,
        })
    }
}

/// A checked initial exploration: distinct actions below `n_actions`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct InitialExploration {
    actions: Vec<usize>,
    n_actions: usize,
}

impl InitialExploration {
    /// The actions of the first contacts, in order.
    pub fn actions(&self) -> &[usize] {
        &self.actions
    }

    /// Number of actions it was checked against.
    pub fn n_actions(&self) -> usize {
        self.n_actions
    }

    /// The action of the `step`-th contact of a trial (0-based), if it is
    /// still in the initial exploration.
    pub fn at(&self, step: usize) -> Option<usize> {
        self.actions.get(step).copied()
    }
}

/// Errors unless there is at least one action.
pub(crate) fn check_n_actions(n_actions: usize) -> Result<()> {
    if n_actions == 0 {
        Err(PolicyError::InvalidCount {
            name: "n_actions",
            value: 0,
            range: ">= 1",
        })
    } else {
        Ok(())
    }
}

/// Errors unless `action < n_actions`.
pub(crate) fn check_action(what: &'static str, action: usize, n_actions: usize) -> Result<()> {
    if action < n_actions {
        Ok(())
    } else {
        Err(PolicyError::UnknownAction {
            what,
            action,
            n_actions,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn valid_sequences_are_kept_in_order() {
        let v = ExplorationParams::new([4, 0, 2]).check(5).unwrap();
        assert_eq!(v.actions(), &[4, 0, 2]);
        assert_eq!((v.at(0), v.at(2), v.at(3)), (Some(4), Some(2), None));
        assert_eq!(v.n_actions(), 5);
        assert!(
            ExplorationParams::default()
                .check(1)
                .unwrap()
                .actions()
                .is_empty()
        );
        // Every action once is allowed.
        assert!(ExplorationParams::new([2, 1, 0]).check(3).is_ok());
    }

    #[test]
    fn bad_sequences_name_what_is_wrong() {
        let e = ExplorationParams::new([0, 1, 2, 3]).check(3).unwrap_err();
        assert_eq!(
            e,
            PolicyError::InitialExplorationTooLong {
                len: 4,
                n_actions: 3
            }
        );
        let e = ExplorationParams::new([0, 30]).check(30).unwrap_err();
        assert_eq!(
            e,
            PolicyError::UnknownAction {
                what: "initial exploration",
                action: 30,
                n_actions: 30
            }
        );
        assert!(e.to_string().contains("action 30"), "{e}");
        let e = ExplorationParams::new([3, 1, 3]).check(30).unwrap_err();
        assert_eq!(
            e,
            PolicyError::RepeatedAction {
                action: 3,
                first: 0,
                second: 2
            }
        );
        assert!(matches!(
            ExplorationParams::default().check(0),
            Err(PolicyError::InvalidCount {
                name: "n_actions",
                ..
            })
        ));
    }

    #[test]
    fn params_deserialize_strictly() {
        let p: ExplorationParams = ron::from_str("(initial: [0, 15])").unwrap();
        assert_eq!(p, ExplorationParams::new([0, 15]));
        let p: ExplorationParams = ron::from_str("()").unwrap();
        assert_eq!(p, ExplorationParams::default());
        assert!(ron::from_str::<ExplorationParams>("(initial: [], extra: 1)").is_err());
    }
}
