//! The verdict of a run: each finding of a paper checked against its results
//! ([`Check`]), and their plain-text table for the terminal. The HTML report
//! that shows them is `crate::reports::html`.

use std::fmt::Write as _;

/// One finding of a paper checked against a run.
#[derive(Debug, Clone, PartialEq)]
pub struct Check {
    /// Short name, e.g. `"1. active >= 3x better than passive"`.
    pub name: String,
    /// Whether it holds.
    pub pass: bool,
    /// The figures behind the verdict.
    pub detail: String,
}

/// Renders checks as a plain-text table (for the terminal).
pub fn checks_text(checks: &[Check]) -> String {
    let mut s = String::new();
    for c in checks {
        let _ = writeln!(
            s,
            "[{}] {} — {}",
            if c.pass { "PASS" } else { "FAIL" },
            c.name,
            c.detail
        );
    }
    s
}
