//! `abp.run_sweep`: any sweep `cargo xtask sweep` runs, from Python.

use std::path::{Path, PathBuf};

use abp_experiment::Silent;
use abp_experiment::config::{SolidSweepConfig, SweepFile};
use abp_experiment::hand::{HandSweepConfig, run_hand_sweep};
use abp_experiment::rl::{RlSweepConfig, run_rl_sweep};
use abp_experiment::solid::{SweepOptions, run_solid_sweep};
use pyo3::prelude::*;

use crate::error::{PyAbpError, Result};

/// The sweep `config` names and its default output name.
fn load(config: &str) -> Result<(SweepFile, String)> {
    Ok(match config.trim() {
        "solid" | "" => (
            SweepFile::Solid(SolidSweepConfig::default()),
            "solid".into(),
        ),
        "rl" => (SweepFile::Rl(RlSweepConfig::shipped()?), "rl".into()),
        "hand" => (SweepFile::Hand(HandSweepConfig::shipped()?), "hand".into()),
        text if text.contains('(') && !Path::new(text).is_file() => (
            SweepFile::from_ron(text, Path::new("<config string>"))?,
            "sweep".into(),
        ),
        file => {
            let path = PathBuf::from(file);
            let name = path
                .file_stem()
                .map_or_else(|| "sweep".into(), |s| s.to_string_lossy().into_owned());
            (SweepFile::read(&path)?, name)
        }
    })
}

/// Runs a sweep and returns its output folder.
///
/// `config`: `"solid"` (the default SOLID sweep), `"rl"` or `"hand"` (the shipped
/// configs), a RON file path, or RON text such as `"Solid(trials: 100)"`, exactly as
/// `cargo xtask sweep` reads them. `out`: output folder (default `results/<name>` under
/// the working directory); `datasets_root`: where built-in dataset recipes are built
/// (`<root>/build/<name>`, default `datasets` under the working directory); `threads`:
/// worker threads (default all cores); `resume`: skip configurations already finished in
/// `out`. Runs without the GIL.
#[pyfunction]
#[pyo3(signature = (config = "solid", out = None, *, datasets_root = None, threads = None, resume = false))]
pub(crate) fn run_sweep(
    py: Python<'_>,
    config: &str,
    out: Option<PathBuf>,
    datasets_root: Option<PathBuf>,
    threads: Option<usize>,
    resume: bool,
) -> PyResult<PathBuf> {
    if threads == Some(0) {
        return Err(PyAbpError::arg("threads", "must be >= 1").into());
    }
    let (file, name) = load(config)?;
    let options = SweepOptions {
        out: out.unwrap_or_else(|| PathBuf::from("results").join(&name)),
        resume,
        force: false,
        shard: None,
        threads,
        git_revision: None,
        datasets_root: datasets_root.unwrap_or_else(|| PathBuf::from("datasets")),
    };
    let out = py.detach(|| -> Result<PathBuf> {
        Ok(match &file {
            SweepFile::Solid(c) => run_solid_sweep(c, &options, &Silent)?.out,
            SweepFile::Rl(c) => run_rl_sweep(c, &options, &Silent)?.out,
            SweepFile::Hand(c) => run_hand_sweep(c, &options, &Silent)?.out,
        })
    })?;
    Ok(out)
}
