//! Identity classes ('what'): labels with optional numeric values.
//!
//! When `values` is present, identity errors are absolute differences of values
//! in `unit` (e.g. mm of rod diameter, as in 000 Sec. IV); when absent, the
//! identity error is the misclassification rate.

use serde::{Deserialize, Serialize};

use crate::{CoreError, Result};

/// The identity classes of a task.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Identity {
    /// What is identified, e.g. `"diameter"` or `"object"`.
    pub name: String,
    /// Unit of `values`, when the identities are numeric.
    #[serde(default)]
    pub unit: Option<String>,
    /// One label per identity class; at least one, all distinct.
    pub labels: Vec<String>,
    /// Optional numeric value per class (same length as `labels`, finite).
    #[serde(default)]
    pub values: Option<Vec<f64>>,
}

impl Identity {
    /// Builds and checks an identity description.
    pub fn new(
        name: impl Into<String>,
        unit: Option<String>,
        labels: Vec<String>,
        values: Option<Vec<f64>>,
    ) -> Result<Self> {
        let id = Self {
            name: name.into(),
            unit,
            labels,
            values,
        };
        id.check()?;
        Ok(id)
    }

    /// Labelled identities without numeric values (error = misclassification rate).
    pub fn labelled<S: Into<String>>(
        name: impl Into<String>,
        labels: impl IntoIterator<Item = S>,
    ) -> Result<Self> {
        Self::new(
            name,
            None,
            labels.into_iter().map(Into::into).collect(),
            None,
        )
    }

    /// Checks the description is consistent.
    pub fn check(&self) -> Result<()> {
        let bad = |field: &'static str, reason: String| CoreError::InvalidIdentity {
            name: self.name.clone(),
            field,
            reason,
        };
        if self.labels.is_empty() {
            return Err(bad(
                "labels",
                "must hold at least one identity class".into(),
            ));
        }
        for (i, label) in self.labels.iter().enumerate() {
            if self.labels[..i].contains(label) {
                return Err(bad(
                    "labels",
                    format!("label {label:?} appears more than once"),
                ));
            }
        }
        if let Some(values) = &self.values {
            if values.len() != self.labels.len() {
                return Err(bad(
                    "values",
                    format!(
                        "has {} entries but there are {} labels",
                        values.len(),
                        self.labels.len()
                    ),
                ));
            }
            if let Some(v) = values.iter().find(|v| !v.is_finite()) {
                return Err(bad("values", format!("must be finite, got {v}")));
            }
        }
        Ok(())
    }

    /// Number of identity classes `N_id`.
    pub fn len(&self) -> usize {
        self.labels.len()
    }

    /// Always false: a checked identity has at least one class.
    pub fn is_empty(&self) -> bool {
        self.labels.is_empty()
    }

    /// Whether identity errors are measured in `unit` (values present).
    pub fn has_values(&self) -> bool {
        self.values.is_some()
    }

    /// Error between true identity `truth` and decided identity `decided`:
    /// `|value(truth) - value(decided)|` with values, else `0` or `1`.
    pub fn error(&self, truth: usize, decided: usize) -> f64 {
        match &self.values {
            Some(v) => (v[truth] - v[decided]).abs(),
            None => f64::from(u8::from(truth != decided)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_use_values_when_present() {
        let id = Identity::new(
            "d",
            Some("mm".into()),
            vec!["4".into(), "6".into(), "8".into()],
            Some(vec![4.0, 6.0, 8.0]),
        )
        .unwrap();
        assert_eq!(id.error(0, 2), 4.0);
        let id = Identity::labelled("object", ["a", "b"]).unwrap();
        assert_eq!(id.error(0, 1), 1.0);
        assert_eq!(id.error(1, 1), 0.0);
    }

    #[test]
    fn inconsistent_identities_are_rejected() {
        assert!(Identity::labelled("o", Vec::<String>::new()).is_err());
        assert!(Identity::labelled("o", ["a", "a"]).is_err());
        let err = Identity::new("d", None, vec!["a".into()], Some(vec![1.0, 2.0])).unwrap_err();
        assert!(matches!(
            err,
            CoreError::InvalidIdentity {
                field: "values",
                ..
            }
        ));
    }
}
