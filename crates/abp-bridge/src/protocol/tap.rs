//! Parsing a contact's `tap` (`samples` arrays of `channels` numbers) straight into the
//! session's buffer.

use serde_json::value::RawValue;

use super::strip_position;
use crate::{BridgeError, Result};

/// Parses `tap`, a `samples x channels` array of arrays, into `out` (sample-major).
/// Parses a `tap` (`samples` arrays of `channels` numbers) straight into `out`, without a
/// `Vec` per sample; errors say which sample is off.
struct TapSeed<'o> {
    samples: usize,
    channels: usize,
    out: &'o mut Vec<f64>,
}

/// One sample of a tap: `channels` numbers appended to `out`.
struct SampleSeed<'o> {
    index: usize,
    channels: usize,
    out: &'o mut Vec<f64>,
}

impl<'de> serde::de::DeserializeSeed<'de> for TapSeed<'_> {
    type Value = ();
    fn deserialize<D: serde::Deserializer<'de>>(self, d: D) -> Result<(), D::Error> {
        d.deserialize_seq(self)
    }
}

impl<'de> serde::de::Visitor<'de> for TapSeed<'_> {
    type Value = ();
    fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "an array of {} arrays of {} numbers",
            self.samples, self.channels
        )
    }
    fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut seq: A) -> Result<(), A::Error> {
        use serde::de::Error;
        let mut index = 0;
        loop {
            if index == self.samples {
                if seq.next_element::<serde::de::IgnoredAny>()?.is_some() {
                    let mut n = self.samples + 1;
                    while seq.next_element::<serde::de::IgnoredAny>()?.is_some() {
                        n += 1;
                    }
                    return Err(A::Error::custom(format_args!(
                        "has {n} samples, the model expects {} (x {} channels)",
                        self.samples, self.channels
                    )));
                }
                return Ok(());
            }
            let seed = SampleSeed {
                index,
                channels: self.channels,
                out: &mut *self.out,
            };
            if seq.next_element_seed(seed)?.is_none() {
                return Err(A::Error::custom(format_args!(
                    "has {index} samples, the model expects {} (x {} channels)",
                    self.samples, self.channels
                )));
            }
            index += 1;
        }
    }
}

impl<'de> serde::de::DeserializeSeed<'de> for SampleSeed<'_> {
    type Value = ();
    fn deserialize<D: serde::Deserializer<'de>>(self, d: D) -> Result<(), D::Error> {
        d.deserialize_seq(self)
    }
}

impl<'de> serde::de::Visitor<'de> for SampleSeed<'_> {
    type Value = ();
    fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "sample {} as an array of {} numbers",
            self.index, self.channels
        )
    }
    fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut seq: A) -> Result<(), A::Error> {
        use serde::de::Error;
        let mut found = 0;
        while let Some(v) = seq.next_element::<f64>()? {
            if found < self.channels {
                self.out.push(v);
            }
            found += 1;
        }
        if found != self.channels {
            return Err(A::Error::custom(format_args!(
                "sample {} has {found} channels, the model expects {}",
                self.index, self.channels
            )));
        }
        Ok(())
    }
}

/// The sample lengths of a tap parsed before its session (and so its shape) was known.
#[derive(Debug, Default)]
pub(super) struct TapShape {
    /// Numbers in each sample, in order.
    pub(super) lengths: Vec<usize>,
}

/// Errors unless `shape` is `samples x channels`, with the messages of [`parse_tap`]
/// (the first sample with the wrong number of channels, then the number of samples).
pub(super) fn check_tap_shape(shape: &TapShape, samples: usize, channels: usize) -> Result<()> {
    if let Some((index, &found)) = shape
        .lengths
        .iter()
        .take(samples)
        .enumerate()
        .find(|&(_, &n)| n != channels)
    {
        return Err(BridgeError::field(
            "tap",
            format!("sample {index} has {found} channels, the model expects {channels}"),
        ));
    }
    if shape.lengths.len() != samples {
        return Err(BridgeError::field(
            "tap",
            format!(
                "has {} samples, the model expects {samples} (x {channels} channels)",
                shape.lengths.len()
            ),
        ));
    }
    Ok(())
}

pub(super) fn parse_tap(
    raw: Option<&RawValue>,
    samples: usize,
    channels: usize,
    out: &mut Vec<f64>,
) -> Result<()> {
    use serde::de::DeserializeSeed;
    let raw = raw.ok_or_else(|| BridgeError::field("tap", "missing"))?;
    out.clear();
    out.reserve(samples * channels);
    let mut de = serde_json::Deserializer::from_str(raw.get());
    TapSeed {
        samples,
        channels,
        out,
    }
    .deserialize(&mut de)
    .and_then(|()| de.end())
    .map_err(|e| {
        let text = strip_position(&e);
        // Shape errors are ours; type errors get the expected shape.
        if text.contains("the model expects") {
            BridgeError::field("tap", text)
        } else {
            BridgeError::field(
                "tap",
                format!("must be an array of {samples} arrays of {channels} numbers ({text})"),
            )
        }
    })
}
