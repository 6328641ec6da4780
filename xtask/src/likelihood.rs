//! `cargo xtask likelihood`: the test-split likelihood matrix of a dataset.

use abp_data::Dataset;
use abp_model::{BinRange, HistogramModel, HistogramParams};
use anyhow::Context;

use crate::cli::{LikelihoodArgs, ModelArgs, RangeArg};

/// Applies command-line model options over `base`.
pub(crate) fn model_params(base: HistogramParams, args: &ModelArgs) -> HistogramParams {
    let mut p = base;
    if let Some(b) = args.bins {
        p.bins = b;
    }
    if let Some(e) = args.epsilon {
        p.epsilon = e;
    }
    if let Some(r) = args.range {
        p.range = match r {
            RangeArg::PerChannel => BinRange::PerChannel,
            RangeArg::Global => BinRange::Global,
        };
    }
    p
}

pub(crate) fn run(args: LikelihoodArgs) -> anyhow::Result<()> {
    let params = model_params(HistogramParams::default(), &args.model).check()?;
    let dataset = Dataset::read(&args.dataset)?;
    let start = std::time::Instant::now();
    let model = HistogramModel::train(&dataset.space, &dataset.train, &params)?;
    let matrix = model.likelihood_matrix(&dataset.test)?;
    let secs = start.elapsed().as_secs_f64();
    abp_data::write_npy_f64(
        &args.out,
        &[matrix.rows() as u64, matrix.cols() as u64],
        matrix.as_slice(),
    )
    .with_context(|| format!("writing {}", args.out.display()))?;
    println!(
        "wrote {} ({} test taps x {} joint classes, location-major n = l * N_id + i) in {secs:.2} s",
        args.out.display(),
        matrix.rows(),
        matrix.cols()
    );
    Ok(())
}
