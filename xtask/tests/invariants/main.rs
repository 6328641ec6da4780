//! Repository invariants, one test binary: the architecture of
//! docs/ARCHITECTURE.md against the dependency graph, and the equation tags
//! cited in code and docs against docs/equations.md, and the module layers of
//! abp-experiment.

mod architecture;
mod equations;
mod modules;

use std::path::{Path, PathBuf};

/// The workspace root.
fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask sits in the workspace root")
        .to_path_buf()
}
