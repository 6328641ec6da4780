//! Model files: save a trained model atomically and load it back (validated) without the
//! training data.
//!
//! Layout (all integers and floats little-endian):
//!
//! | Offset | Size | Content |
//! |--------|------|---------|
//! | 0 | 8 | magic `ABPHIST\0` |
//! | 8 | 4 | format version `u32` (= 1) |
//! | 12 | 8 | header length `H` in bytes, `u64` |
//! | 20 | `H` | RON header: `(space, params, samples, channels, classes)` |
//! | 20 + `H` | `8 * channels` | lower range edge per channel, `f64` |
//! | ... | `8 * channels` | upper range edge per channel, `f64` |
//! | ... | `8 * channels * bins * classes` | `log P(b \| c_n, k)`, `f64`, `[channel][bin][class]` |

use std::io::Write;
use std::path::Path;

use abp_core::ClassSpace;
use serde::{Deserialize, Serialize};

use crate::aligned::LineAligned;
use crate::binning::Binning;
use crate::{HistogramModel, HistogramParams, ModelError, Result};

/// First bytes of every model file.
const MAGIC: [u8; 8] = *b"ABPHIST\0";
/// Format version written and read by this build.
const VERSION: u32 = 1;
/// Bytes before the RON header.
const PREAMBLE: usize = 20;
/// Tolerance on `sum_b P(b | c_n, k) = 1` when loading.
const NORM_TOL: f64 = 1e-9;

/// The RON header of a model file.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Header {
    space: ClassSpace,
    params: HistogramParams,
    samples: usize,
    channels: usize,
    classes: usize,
}

impl HistogramModel {
    /// Saves the model to `path` atomically: writes a temporary file next to it, syncs it,
    /// then renames it over `path`. The format is described in the crate README.
    ///
    /// # Errors
    /// [`ModelError::Io`] or [`ModelError::SerialiseHeader`], naming `path`.
    pub fn save(&self, path: &Path) -> Result<()> {
        let header = Header {
            space: self.space.clone(),
            params: *self.params.params(),
            samples: self.samples,
            channels: self.channels,
            classes: self.n_classes(),
        };
        let text = ron::to_string(&header).map_err(|source| ModelError::SerialiseHeader {
            file: path.to_path_buf(),
            source: Box::new(source),
        })?;
        let floats = self.binning.lower().len() * 2 + self.log_table.len();
        let mut bytes = Vec::with_capacity(PREAMBLE + text.len() + 8 * floats);
        bytes.extend_from_slice(&MAGIC);
        bytes.extend_from_slice(&VERSION.to_le_bytes());
        bytes.extend_from_slice(&(text.len() as u64).to_le_bytes());
        bytes.extend_from_slice(text.as_bytes());
        let all = self
            .binning
            .lower()
            .iter()
            .chain(self.binning.upper())
            .chain(self.log_table.iter());
        for v in all {
            bytes.extend_from_slice(&v.to_le_bytes());
        }
        write_atomic(path, &bytes)
    }

    /// Loads a model saved by [`HistogramModel::save`], validating it.
    ///
    /// # Errors
    /// Every error names the file: [`ModelError::Io`], [`ModelError::BadMagic`],
    /// [`ModelError::UnsupportedVersion`], [`ModelError::Truncated`],
    /// [`ModelError::TrailingBytes`], [`ModelError::BadHeader`],
    /// [`ModelError::BadHeaderField`], [`ModelError::BadRange`], [`ModelError::BadLogProb`],
    /// [`ModelError::NotNormalised`].
    pub fn load(path: &Path) -> Result<Self> {
        let bytes = std::fs::read(path).map_err(|source| ModelError::Io {
            file: path.to_path_buf(),
            source,
        })?;
        decode(path, &bytes)
    }
}

/// Writes `bytes` to a temporary sibling of `path`, then renames it to `path`.
fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let io_err = |source| ModelError::Io {
        file: path.to_path_buf(),
        source,
    };
    let name = path.file_name().ok_or_else(|| {
        io_err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            "path has no file name",
        ))
    })?;
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(name);
    tmp_name.push(format!(".tmp{}", std::process::id()));
    let tmp = path.with_file_name(tmp_name);
    let result = (|| {
        let mut file = std::fs::File::create(&tmp)?;
        file.write_all(bytes)?;
        file.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if let Err(source) = result {
        // Best effort: the temporary file may not exist; the original error is what matters.
        let _ = std::fs::remove_file(&tmp);
        return Err(io_err(source));
    }
    Ok(())
}

/// Parses and validates the bytes of a model file.
fn decode(path: &Path, bytes: &[u8]) -> Result<HistogramModel> {
    let file = || path.to_path_buf();
    let truncated = |expected: usize| ModelError::Truncated {
        file: file(),
        expected,
        found: bytes.len(),
    };
    if bytes.len() < MAGIC.len() || bytes[..MAGIC.len()] != MAGIC {
        return Err(ModelError::BadMagic {
            file: file(),
            found: bytes[..bytes.len().min(MAGIC.len())].to_vec(),
        });
    }
    if bytes.len() < PREAMBLE {
        return Err(truncated(PREAMBLE));
    }
    let version = u32::from_le_bytes(bytes[8..12].try_into().expect("4 bytes"));
    if version != VERSION {
        return Err(ModelError::UnsupportedVersion {
            file: file(),
            found: version,
            supported: VERSION,
        });
    }
    let header_len = u64::from_le_bytes(bytes[12..20].try_into().expect("8 bytes"));
    let header_end = usize::try_from(header_len)
        .ok()
        .and_then(|h| h.checked_add(PREAMBLE))
        .unwrap_or(usize::MAX);
    if bytes.len() < header_end {
        return Err(truncated(header_end));
    }
    let header: Header = ron::de::from_bytes(&bytes[PREAMBLE..header_end]).map_err(|source| {
        ModelError::BadHeader {
            file: file(),
            source: Box::new(source),
        }
    })?;
    let bad_field = |field: &'static str, reason: String| ModelError::BadHeaderField {
        file: file(),
        field,
        reason,
    };
    let params = header
        .params
        .check()
        .map_err(|e| bad_field("params", e.to_string()))?;
    let n = header.space.len();
    if header.classes != n {
        return Err(bad_field(
            "classes",
            format!("is {} but the class space has {n}", header.classes),
        ));
    }
    for (field, value) in [("samples", header.samples), ("channels", header.channels)] {
        if value == 0 {
            return Err(bad_field(field, "must be at least 1".into()));
        }
    }
    let (k, bins) = (header.channels, params.bins());
    let floats = k
        .checked_mul(bins)
        .and_then(|x| x.checked_mul(n))
        .and_then(|x| x.checked_add(2 * k))
        .ok_or_else(|| bad_field("channels", "gives a table too large to address".into()))?;
    let expected = floats
        .checked_mul(8)
        .and_then(|x| x.checked_add(header_end))
        .ok_or_else(|| bad_field("channels", "gives a table too large to address".into()))?;
    if bytes.len() < expected {
        return Err(truncated(expected));
    }
    if bytes.len() > expected {
        return Err(ModelError::TrailingBytes {
            file: file(),
            expected,
            found: bytes.len(),
        });
    }
    let mut values = bytes[header_end..]
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")));
    let lower: Vec<f64> = values.by_ref().take(k).collect();
    let upper: Vec<f64> = values.by_ref().take(k).collect();
    let log_table: Vec<f64> = values.collect();
    for (channel, (&lo, &hi)) in lower.iter().zip(&upper).enumerate() {
        if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
            return Err(ModelError::BadRange {
                file: file(),
                channel,
                lower: lo,
                upper: hi,
            });
        }
    }
    check_table(path, &log_table, k, bins, n)?;
    Ok(HistogramModel {
        space: header.space,
        params,
        samples: header.samples,
        channels: k,
        binning: Binning::new(bins, lower, upper),
        log_table: LineAligned::from_slice(&log_table),
    })
}

/// Checks every entry is a finite log-probability and every histogram sums to one.
fn check_table(path: &Path, table: &[f64], channels: usize, bins: usize, n: usize) -> Result<()> {
    let mut sums = vec![0.0; n];
    for channel in 0..channels {
        sums.fill(0.0);
        for bin in 0..bins {
            let row = &table[(channel * bins + bin) * n..][..n];
            for (class, (&v, sum)) in row.iter().zip(&mut sums).enumerate() {
                if !(v.is_finite() && v <= 0.0) {
                    return Err(ModelError::BadLogProb {
                        file: path.to_path_buf(),
                        class,
                        channel,
                        bin,
                        value: v,
                    });
                }
                *sum += v.exp();
            }
        }
        if let Some((class, &sum)) = sums
            .iter()
            .enumerate()
            .find(|(_, s)| (**s - 1.0).abs() > NORM_TOL)
        {
            return Err(ModelError::NotNormalised {
                file: path.to_path_buf(),
                class,
                channel,
                sum,
            });
        }
    }
    Ok(())
}
