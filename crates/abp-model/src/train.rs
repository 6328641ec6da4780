//! Training: per-class, per-channel histograms of the training split, regularised and
//! normalised into `log P(b | c_n, k)` (paper 000, Eq. (1)).

use abp_core::{ClassSpace, ContactSet, JointClass};

use crate::binning::Binning;
use crate::{HistogramModel, ModelError, Result, ValidHistogramParams};

impl HistogramModel {
    /// Trains the model on `train`, whose labels are joint classes of `space`.
    ///
    /// Bin edges come from the training values (per channel, or one global range, see
    /// [`BinRange`](crate::BinRange)). For joint class `c_n` and channel `k`, `h(b, k)` counts
    /// the training samples of that class and channel in bin `b`, and (paper 000, Eq. (1)
    /// with the `h + epsilon` regulariser of Sec. III)
    ///
    /// `P(b | c_n, k) = (h(b, k) + epsilon) / sum_b' (h(b', k) + epsilon)`.
    ///
    /// # Errors
    /// [`ModelError::EmptyTrainingSet`] for an empty set, [`ModelError::ShapeMismatch`] for
    /// zero samples or channels, [`ModelError::ClassOutOfRange`] for a label outside `space`,
    /// and [`ModelError::EmptyClass`] when a joint class has no training contact.
    pub fn train(
        space: &ClassSpace,
        train: &ContactSet,
        params: &ValidHistogramParams,
    ) -> Result<Self> {
        if train.is_empty() {
            return Err(ModelError::EmptyTrainingSet);
        }
        let (samples, channels) = (train.samples(), train.channels());
        for (what, found) in [
            ("training samples", samples),
            ("training channels", channels),
        ] {
            if found == 0 {
                return Err(ModelError::ShapeMismatch {
                    what,
                    expected: 1,
                    found,
                });
            }
        }
        let n_classes = space.len();
        let bins = params.bins();
        let binning = Binning::from_values(bins, channels, train.values(), params.range());

        let mut per_class = vec![0usize; n_classes];
        let mut counts = vec![0u32; channels * bins * n_classes];
        for (t, (contact, class)) in train.iter().enumerate() {
            let n = class.0;
            if n >= n_classes {
                return Err(ModelError::ClassOutOfRange {
                    contact: t,
                    class: n,
                    classes: n_classes,
                });
            }
            per_class[n] += 1;
            for row in contact.values().chunks_exact(channels) {
                for (k, &v) in row.iter().enumerate() {
                    let b = binning.bin_of(k, v);
                    counts[(k * bins + b) * n_classes + n] += 1;
                }
            }
        }
        if let Some(n) = per_class.iter().position(|&c| c == 0) {
            let class = JointClass(n);
            return Err(ModelError::EmptyClass {
                class: n,
                location: space.location().coords(space.loc_of(class)),
                identity: space.identity().labels[space.id_of(class)].clone(),
            });
        }

        // Denominator of Eq. (1): every sample of the class lands in exactly one bin.
        let eps = params.epsilon();
        let log_total: Vec<f64> = per_class
            .iter()
            .map(|&c| ((c * samples) as f64 + bins as f64 * eps).ln())
            .collect();
        let mut log_table = vec![0.0; counts.len()];
        for (row_out, row_in) in log_table
            .chunks_exact_mut(n_classes)
            .zip(counts.chunks_exact(n_classes))
        {
            for ((out, &h), &lt) in row_out.iter_mut().zip(row_in).zip(&log_total) {
                *out = (f64::from(h) + eps).ln() - lt;
            }
        }
        tracing::debug!(
            classes = n_classes,
            channels,
            bins,
            contacts = train.len(),
            "trained histogram model"
        );
        Ok(Self {
            space: space.clone(),
            params: *params,
            samples,
            channels,
            binning,
            log_table,
        })
    }
}
