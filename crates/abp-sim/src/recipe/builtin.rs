//! The recipes of `datasets/`, embedded at build time.

/// Names of the built-in recipes.
pub(crate) const BUILTIN_NAMES: &[&str] = &["solid-2d", "rl-1d", "hand-6"];

/// RON text of built-in recipe `name`.
pub(super) fn text(name: &str) -> Option<&'static str> {
    match name {
        "solid-2d" => Some(include_str!("../../../../datasets/solid-2d.ron")),
        "rl-1d" => Some(include_str!("../../../../datasets/rl-1d.ron")),
        "hand-6" => Some(include_str!("../../../../datasets/hand-6.ron")),
        _ => None,
    }
}
