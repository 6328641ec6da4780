//! `cargo xtask serve`: the JSON-lines robot bridge (`docs/bridge.md`).

use std::net::SocketAddr;
use std::path::PathBuf;
use std::sync::Arc;

use abp_bridge::Served;
use abp_data::Dataset;
use abp_model::{HistogramModel, HistogramParams};
use anyhow::{Context, bail};
use clap::Args;

use crate::cli::ModelArgs;
use crate::likelihood::model_params;

/// Where the bridge listens and what it serves.
#[derive(Debug, Args)]
#[command(group(clap::ArgGroup::new("transport").required(true).args(["stdio", "listen"])))]
#[command(group(clap::ArgGroup::new("source").required(true).args(["model", "dataset"])))]
pub(crate) struct ServeArgs {
    /// Serve one client on stdin/stdout.
    #[arg(long)]
    pub(crate) stdio: bool,
    /// Serve TCP clients on this address (loopback only unless --allow-remote); port 0 picks one.
    #[arg(long, value_name = "ADDR:PORT")]
    pub(crate) listen: Option<SocketAddr>,
    /// Allow --listen on a non-loopback address.
    #[arg(long)]
    pub(crate) allow_remote: bool,
    /// A trained model file (`HistogramModel::save`): location-steered sessions.
    #[arg(long)]
    pub(crate) model: Option<PathBuf>,
    /// A dataset folder, trained on at start: location-steered sessions, and
    /// action-chosen ones when it has exactly one location axis.
    #[arg(long)]
    pub(crate) dataset: Option<PathBuf>,
    #[command(flatten)]
    pub(crate) model_args: ModelArgs,
}

pub(crate) fn run(args: ServeArgs) -> anyhow::Result<()> {
    let served = match (&args.model, &args.dataset) {
        (Some(file), None) => {
            if args.model_args.bins.is_some()
                || args.model_args.epsilon.is_some()
                || args.model_args.range.is_some()
            {
                bail!("--bins, --epsilon and --range apply to --dataset, not to a trained --model");
            }
            let model = HistogramModel::load(file)?;
            Served::from_model(model, file.display().to_string())
        }
        (None, Some(dir)) => {
            let params = model_params(HistogramParams::default(), &args.model_args);
            let dataset = Dataset::read(dir)?;
            Served::from_dataset(&dataset, &params, dir.display().to_string())
                .with_context(|| format!("training on {}", dir.display()))?
        }
        _ => bail!("give one of --model and --dataset"),
    };
    if args.stdio {
        tracing::info!("abp-bridge serving {} on stdin/stdout", served.source);
        let ended = abp_bridge::serve_stdio(&served)?;
        tracing::info!("stdin: connection ended ({ended:?})");
        return Ok(());
    }
    let Some(addr) = args.listen else {
        bail!("give one of --stdio and --listen");
    };
    let listener = abp_bridge::bind(addr, args.allow_remote)?;
    let local = listener.local_addr()?;
    // The first stdout line names the bound address (port 0 picks one).
    println!("abp-bridge listening on {local}");
    use std::io::Write;
    std::io::stdout().flush()?;
    tracing::info!("abp-bridge serving {} on {local}", served.source);
    abp_bridge::serve_tcp(Arc::new(served), listener)?;
    Ok(())
}
