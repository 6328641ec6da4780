//! One request line split into its fields, a contact's `tap` parsed on the way.
//!
//! Splitting a line into raw fields makes serde_json scan every value; for a
//! contact, the `tap` (600 numbers at SOLID size) is most of the line, and
//! scanning it once to split and again to parse cost as much as scoring the
//! contact. So the split parses a well-formed `tap` (an array of arrays of
//! numbers) straight into the connection's buffer, recording only each sample's
//! length; its shape is checked against the session's model later. A line
//! whose `tap` is anything else is split again the plain way, so every error
//! reply reads as before.

use std::borrow::Cow;
use std::collections::BTreeMap;
use std::fmt;

use serde::Deserialize;
use serde::de::{DeserializeSeed, Deserializer, MapAccess, SeqAccess, Visitor};
use serde_json::value::RawValue;

use super::strip_position;
use super::tap::{TapShape, check_tap_shape, parse_tap};
use crate::{BridgeError, Result};

/// The fields of one request, each still unparsed JSON text, except a `tap`
/// parsed while splitting (then its field holds `null` and `tap` its shape).
pub(super) struct Message<'a> {
    fields: BTreeMap<Cow<'a, str>, &'a RawValue>,
    tap: Option<TapShape>,
}

impl<'a> Message<'a> {
    /// Splits `line`; a well-formed `tap` goes into `values` (C order), its
    /// per-sample lengths into `shape`.
    pub(super) fn parse(
        line: &'a [u8],
        values: &mut Vec<f64>,
        shape: &mut TapShape,
    ) -> Result<Self> {
        let mut de = serde_json::Deserializer::from_slice(line);
        let fast = FieldsSeed {
            values: &mut *values,
            shape: &mut *shape,
        }
        .deserialize(&mut de)
        .and_then(|fields| de.end().map(|()| fields));
        if let Ok((fields, parsed)) = fast {
            return Ok(Self {
                fields,
                tap: parsed.then(|| std::mem::take(shape)),
            });
        }
        let fields = serde_json::from_slice(line).map_err(|e| BridgeError::NotJson {
            reason: e.to_string(),
        })?;
        Ok(Self { fields, tap: None })
    }

    pub(super) fn raw(&self, name: &str) -> Option<&'a RawValue> {
        self.fields.get(name).copied()
    }

    /// Field `name` parsed as `T`, `None` when absent or `null`.
    pub(super) fn get<T: Deserialize<'a>>(&self, name: &str) -> Result<Option<T>> {
        match self.raw(name) {
            None => Ok(None),
            Some(raw) if raw.get() == "null" => Ok(None),
            Some(raw) => serde_json::from_str(raw.get())
                .map(Some)
                .map_err(|e| BridgeError::field(name, strip_position(&e))),
        }
    }

    pub(super) fn req<T: Deserialize<'a>>(&self, name: &str) -> Result<T> {
        self.get(name)?
            .ok_or_else(|| BridgeError::field(name, "missing"))
    }

    /// The `tap` of a contact as a `samples x channels` array in `values`
    /// (where [`Message::parse`] put it, or parsed now from the raw field).
    pub(super) fn tap(&self, samples: usize, channels: usize, values: &mut Vec<f64>) -> Result<()> {
        match &self.tap {
            Some(shape) => check_tap_shape(shape, samples, channels),
            None => parse_tap(self.raw("tap"), samples, channels, values),
        }
    }

    /// Gives the parsed tap's shape buffer back for the next line.
    pub(super) fn recycle(self, shape: &mut TapShape) {
        if let Some(s) = self.tap {
            *shape = s;
        }
    }

    /// Errors naming the first field not in `allowed`.
    pub(super) fn only(&self, op: &str, allowed: &[&str]) -> Result<()> {
        match self
            .fields
            .keys()
            .find(|k| !allowed.contains(&k.as_ref()) && !["op", "id"].contains(&k.as_ref()))
        {
            Some(k) => Err(BridgeError::field(
                k.as_ref(),
                format!("unknown field for `{op}`; it takes {}", allowed.join(", ")),
            )),
            None => Ok(()),
        }
    }
}

/// The top-level object: raw fields, and whether a `tap` was parsed.
struct FieldsSeed<'v> {
    values: &'v mut Vec<f64>,
    shape: &'v mut TapShape,
}

type Fields<'a> = BTreeMap<Cow<'a, str>, &'a RawValue>;

impl<'de> DeserializeSeed<'de> for FieldsSeed<'_> {
    type Value = (Fields<'de>, bool);
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Self::Value, D::Error> {
        d.deserialize_map(self)
    }
}

impl<'de> Visitor<'de> for FieldsSeed<'_> {
    type Value = (Fields<'de>, bool);
    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a JSON object")
    }
    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
        let mut fields = BTreeMap::new();
        let mut parsed = false;
        while let Some(key) = map.next_key::<Cow<'de, str>>()? {
            if key == "tap" {
                self.values.clear();
                self.shape.lengths.clear();
                map.next_value_seed(Samples {
                    values: &mut *self.values,
                    shape: &mut *self.shape,
                })?;
                parsed = true;
                fields.insert(key, RawValue::NULL);
            } else {
                fields.insert(key, map.next_value::<&'de RawValue>()?);
            }
        }
        Ok((fields, parsed))
    }
}

/// A tap's samples (arrays of numbers) of any shape.
struct Samples<'v> {
    values: &'v mut Vec<f64>,
    shape: &'v mut TapShape,
}

impl<'de> DeserializeSeed<'de> for Samples<'_> {
    type Value = ();
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<(), D::Error> {
        d.deserialize_seq(self)
    }
}

impl<'de> Visitor<'de> for Samples<'_> {
    type Value = ();
    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("an array of arrays of numbers")
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<(), A::Error> {
        while let Some(n) = seq.next_element_seed(Numbers(&mut *self.values))? {
            self.shape.lengths.push(n);
        }
        Ok(())
    }
}

/// One sample: numbers appended to the buffer; its length.
struct Numbers<'v>(&'v mut Vec<f64>);

impl<'de> DeserializeSeed<'de> for Numbers<'_> {
    type Value = usize;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<usize, D::Error> {
        d.deserialize_seq(self)
    }
}

impl<'de> Visitor<'de> for Numbers<'_> {
    type Value = usize;
    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("an array of numbers")
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<usize, A::Error> {
        let mut n = 0;
        while let Some(v) = seq.next_element::<f64>()? {
            self.0.push(v);
            n += 1;
        }
        Ok(n)
    }
}

#[cfg(test)]
mod tests {
    use proptest::prelude::*;

    use super::*;

    /// The plain way: split into raw fields, then parse the tap from its raw text.
    fn plain(line: &str, samples: usize, channels: usize) -> Result<Vec<f64>> {
        let fields: Fields<'_> = serde_json::from_str(line).map_err(|e| BridgeError::NotJson {
            reason: e.to_string(),
        })?;
        let mut out = Vec::new();
        parse_tap(fields.get("tap").copied(), samples, channels, &mut out)?;
        Ok(out)
    }

    fn split(line: &str, samples: usize, channels: usize) -> Result<Vec<f64>> {
        let (mut values, mut shape) = (vec![9.0], TapShape::default());
        let msg = Message::parse(line.as_bytes(), &mut values, &mut shape)?;
        msg.tap(samples, channels, &mut values)?;
        Ok(values)
    }

    fn same(line: &str, samples: usize, channels: usize) {
        let (a, b) = (
            split(line, samples, channels),
            plain(line, samples, channels),
        );
        match (&a, &b) {
            (Ok(x), Ok(y)) => assert_eq!(x, y, "{line}"),
            (Err(x), Err(y)) => assert_eq!(x.to_string(), y.to_string(), "{line}"),
            _ => panic!("{line}: {a:?} vs {b:?}"),
        }
    }

    #[test]
    fn malformed_taps_get_the_plain_errors() {
        for tap in [
            "\"loud\"",
            "null",
            "[]",
            "[[1,2],[3]]",
            "[[1,2],[3,4],[5,6]]",
            "[[1,\"x\"],[3,4]]",
            "[[1,2],[3,[4]]]",
            "[[1,2],3]",
            "[[1e400,2],[3,4]]",
            "[[1,2],[3,4]",
        ] {
            same(
                &format!(r#"{{"op":"contact","session":"s","tap":{tap}}}"#),
                2,
                2,
            );
        }
        same(r#"{"op":"contact","tap":[[1,2],[3,4]],"tap":"loud"}"#, 2, 2);
        same(r#"{"op":"contact","tap":"loud","tap":[[1,2],[3,4]]}"#, 2, 2);
        same(r#"{"op":"contact","session":"s"}"#, 2, 2);
        same(r#"not json"#, 2, 2);
        let mut v = Vec::new();
        let msg = Message::parse(
            br#"{"op":"configure","tap":[[1]],"zz":1}"#,
            &mut v,
            &mut TapShape::default(),
        )
        .unwrap();
        assert!(
            msg.only("configure", &["zz"])
                .unwrap_err()
                .to_string()
                .contains("tap")
        );
    }

    proptest! {
        #[test]
        fn split_parse_equals_the_plain_parse(
            rows in prop::collection::vec(prop::collection::vec(-1e3f64..1e3, 0..5), 0..5),
            samples in 1usize..4,
            channels in 1usize..4,
            spaced in any::<bool>(),
        ) {
            let tap = serde_json::to_string(&rows).unwrap();
            let tap = if spaced { tap.replace(',', " , ").replace('[', "[ ") } else { tap };
            let line = format!(r#"{{"session":"s","tap":{tap},"op":"contact","id":[1]}}"#);
            same(&line, samples, channels);
            let (mut values, mut shape) = (Vec::new(), TapShape::default());
            let msg = Message::parse(line.as_bytes(), &mut values, &mut shape).unwrap();
            prop_assert_eq!(msg.raw("id").map(RawValue::get), Some("[1]"));
            prop_assert!(msg.tap.is_some());
        }
    }
}
