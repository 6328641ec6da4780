//! The loops and sessions of abp-loop: the closed-form stop rule, the live
//! tapper, sessions that repeat `run_episode` / `run_action_episode` exactly,
//! and the session's error paths (each leaves the session as it was).
//! One test binary (`autotests = false`), one module per part of the crate.

mod action;
mod fixtures;
mod info_gain;
mod pending_shift;
mod properties;
mod stop_rule;
mod tapper;
