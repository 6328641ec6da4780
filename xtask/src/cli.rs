//! Command-line arguments.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand, ValueEnum};

/// abp: active Bayesian perception for robot touch.
#[derive(Debug, Parser)]
#[command(name = "cargo xtask", version, about)]
pub(crate) struct Cli {
    #[command(subcommand)]
    pub(crate) command: Command,
}

#[derive(Debug, Subcommand)]
pub(crate) enum Command {
    /// Run a sweep: the SOLID default, a RON config file, or a shipped one (`rl`, `hand`).
    Sweep(Box<SweepArgs>),
    /// Write the test-split likelihood matrix [n_test_taps, n_classes] of a dataset as .npy (float64).
    Likelihood(LikelihoodArgs),
    /// Build, inspect or report datasets.
    Dataset(DatasetArgs),
    /// Time the default sweep's Monte Carlo and the likelihood matrix (figures for the README).
    Bench(BenchArgs),
    /// Serve online perception sessions over JSON lines (stdio or loopback TCP; docs/bridge.md).
    Serve(crate::serve::ServeArgs),
}

/// Bin-range choice of the histogram model.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub(crate) enum RangeArg {
    /// Each channel binned over its own training range.
    PerChannel,
    /// One range over all channels.
    Global,
}

/// Histogram model options shared by `sweep` and `likelihood`.
#[derive(Debug, Clone, Args)]
pub(crate) struct ModelArgs {
    /// Histogram bins per channel (default 100).
    #[arg(long)]
    pub(crate) bins: Option<usize>,
    /// Regulariser added to every bin count (default 1e-10; the SOLID sweep uses 1e-16, the hand sweep 1e-3).
    #[arg(long)]
    pub(crate) epsilon: Option<f64>,
    /// Bin edges per channel or global.
    #[arg(long, value_enum)]
    pub(crate) range: Option<RangeArg>,
}

#[derive(Debug, Args)]
#[command(args_conflicts_with_subcommands = true)]
pub(crate) struct SweepArgs {
    #[command(subcommand)]
    pub(crate) sub: Option<SweepSub>,
    /// RON config file, or `rl` / `hand` / `palpation` for the shipped configs; none = the SOLID default.
    pub(crate) config: Option<String>,
    /// Dataset folder in the standard format (overrides the config).
    #[arg(long)]
    pub(crate) dataset: Option<PathBuf>,
    /// Identity thresholds, comma-separated.
    #[arg(long, value_delimiter = ',')]
    pub(crate) theta_id: Option<Vec<f64>>,
    /// Location thresholds of the noise-free fixation runs, comma-separated (1 = passive).
    #[arg(long, value_delimiter = ',')]
    pub(crate) theta_loc: Option<Vec<f64>>,
    /// Relocation noise values (class units), comma-separated.
    #[arg(long, value_delimiter = ',')]
    pub(crate) sigma: Option<Vec<f64>>,
    /// Fixation point X[,Y] in physical units.
    #[arg(long, value_delimiter = ',')]
    pub(crate) fixation: Option<Vec<f64>>,
    /// Trials per configuration.
    #[arg(long)]
    pub(crate) trials: Option<usize>,
    /// Run seed.
    #[arg(long)]
    pub(crate) seed: Option<u64>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub(crate) threads: Option<usize>,
    /// Output folder (default results/<sweep>).
    #[arg(long)]
    pub(crate) out: Option<PathBuf>,
    /// Skip configurations already finished in --out.
    #[arg(long)]
    pub(crate) resume: bool,
    /// Move whatever else --out holds aside (to <out>.old-<n>) instead of refusing.
    #[arg(long)]
    pub(crate) force: bool,
    /// Run only shard I of N (I/N, 0-based).
    #[arg(long)]
    pub(crate) shard: Option<String>,
    /// Also run the information-gain policy.
    #[arg(long)]
    pub(crate) info_gain: bool,
    /// Also write per_location.csv (SOLID sweep; 7 MB at the defaults).
    #[arg(long)]
    pub(crate) per_location: bool,
    /// Simulated recordings to judge the findings over: the built-in data set rebuilt from this many recipe seeds (the shipped seed, then 1, 2, ...; cached under datasets/build/NAME@seed-S).
    #[arg(long, default_value_t = 1)]
    pub(crate) recordings: usize,
    /// Run seeds per recording (the config's seed, then the next ones).
    #[arg(long, default_value_t = 1)]
    pub(crate) repeats: usize,
    #[command(flatten)]
    pub(crate) model: ModelArgs,
}

#[derive(Debug, Subcommand)]
pub(crate) enum SweepSub {
    /// Merge shard folders of one sweep into one output, identical to an unsharded run.
    Merge {
        /// Shard output folders.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Merged output folder.
        #[arg(long)]
        out: PathBuf,
        /// Move whatever else --out holds aside (to <out>.old-<n>) instead of refusing.
        #[arg(long)]
        force: bool,
    },
}

#[derive(Debug, Args)]
pub(crate) struct LikelihoodArgs {
    /// Dataset folder.
    #[arg(long)]
    pub(crate) dataset: PathBuf,
    /// Output .npy file.
    #[arg(long)]
    pub(crate) out: PathBuf,
    #[command(flatten)]
    pub(crate) model: ModelArgs,
}

#[derive(Debug, Args)]
pub(crate) struct DatasetArgs {
    #[command(subcommand)]
    pub(crate) command: DatasetCommand,
}

#[derive(Debug, Subcommand)]
pub(crate) enum DatasetCommand {
    /// Print classes, taps per class and split, value ranges and problems found.
    Info {
        /// Dataset folder.
        dir: PathBuf,
    },
    /// Build a dataset from its recipe in datasets/ (deterministic: same recipe, same bytes).
    Build {
        /// Recipe name (solid-2d, rl-1d, hand-6) or a recipe file.
        name: Option<String>,
        /// Build every embedded recipe.
        #[arg(long)]
        all: bool,
        /// Output folder (default datasets/build/<name>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Move whatever --out holds aside (to <out>.old-<n>) when it is not a dataset.
        #[arg(long)]
        force: bool,
    },
    /// Write SVG figures (paper 000 Figs. 3-4) and the single-contact accuracy per location.
    Report {
        /// Dataset folder.
        dir: PathBuf,
        /// Output folder (default <DIR>/report).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Identity label for the sweep figure (default: the first).
        #[arg(long)]
        identity: Option<String>,
        /// Per-tap summary plotted: peak or mean.
        #[arg(long, default_value = "peak")]
        summary: String,
        #[command(flatten)]
        model: crate::cli::ModelArgs,
    },
    /// Build a dataset folder from per-recording .npy/.csv files named by a pattern (docs/dataset-format.md).
    Import {
        /// Folder of recordings, one [samples, channels] array per file.
        dir: PathBuf,
        /// Import spec (RON `Import(...)`: pattern, axes, units, identity labels, split rule);
        /// or give the same fields with the flags below instead.
        #[arg(long)]
        spec: Option<PathBuf>,
        /// Dataset name (without --spec).
        #[arg(long)]
        name: Option<String>,
        /// File-name pattern without extension, e.g. `{identity}_{action}_{trial}` (without --spec).
        #[arg(long)]
        pattern: Option<String>,
        /// Sampling rate of a recording, Hz (without --spec).
        #[arg(long)]
        rate: Option<f64>,
        /// A location axis `name:unit:origin:step:classes`, once per axis in order (without --spec).
        #[arg(long = "axis")]
        axes: Vec<String>,
        /// Identity classes `name=label,label,...` (without --spec).
        #[arg(long)]
        identity: Option<String>,
        /// Split: trials >= N are test (without --spec).
        #[arg(long)]
        test_from: Option<u64>,
        /// Split: per joint class this fraction of the recordings, drawn with --split-seed, is test (without --spec).
        #[arg(long)]
        test_fraction: Option<f64>,
        /// Seed of the --test-fraction draw (default 0).
        #[arg(long)]
        split_seed: Option<u64>,
        /// Sensor, copied into the manifest (without --spec).
        #[arg(long)]
        sensor: Option<String>,
        /// Description, copied into the manifest (without --spec).
        #[arg(long)]
        description: Option<String>,
        /// Output dataset folder.
        #[arg(long)]
        out: PathBuf,
        /// Replace an existing output folder.
        #[arg(long)]
        force: bool,
    },
}

#[derive(Debug, Args)]
pub(crate) struct BenchArgs {
    /// Trials per configuration (default: the paper's 5000).
    #[arg(long)]
    pub(crate) trials: Option<usize>,
    /// Worker threads.
    #[arg(long)]
    pub(crate) threads: Option<usize>,
    /// Also time the vectorised numpy reference (`bench/solid_numpy.py`) on the
    /// 2-D comparison sweep (12 theta_id x 3 theta_loc) and print the ratios.
    #[arg(long)]
    pub(crate) compare_numpy: bool,
    /// Folder of the benchmark sweeps' outputs (`bench-solid/`, `bench-compare/`,
    /// each replaced by the next run; default: the workspace's `results/`). Give
    /// each of two binaries timed side by side its own folder.
    #[arg(long)]
    pub(crate) out: Option<std::path::PathBuf>,
}
