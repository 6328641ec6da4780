//! Range checks shared by the `check()` methods of every parameter set.

use crate::{BanditError, Result};

/// `value` must be finite.
pub(crate) fn finite(name: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(invalid(name, value, "finite"))
    }
}

/// `value` must be finite and `>= 0`.
pub(crate) fn non_negative(name: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(invalid(name, value, "finite and >= 0"))
    }
}

/// `value` must be finite and `> 0`.
pub(crate) fn positive(name: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(invalid(name, value, "finite and > 0"))
    }
}

/// `value` must lie in `[0, 1]`.
pub(crate) fn unit_interval(name: &'static str, value: f64) -> Result<f64> {
    if (0.0..=1.0).contains(&value) {
        Ok(value)
    } else {
        Err(invalid(name, value, "in [0, 1]"))
    }
}

fn invalid(name: &'static str, value: f64, expected: &'static str) -> BanditError {
    BanditError::InvalidParam {
        name,
        value,
        expected,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges() {
        assert!(finite("x", 1e300).is_ok());
        assert!(finite("x", f64::NAN).is_err());
        assert!(non_negative("x", 0.0).is_ok());
        assert!(non_negative("x", -1e-12).is_err());
        assert!(non_negative("x", f64::INFINITY).is_err());
        assert!(positive("x", 0.0).is_err());
        assert!(positive("x", 1e-300).is_ok());
        assert!(unit_interval("x", 1.0).is_ok());
        assert!(unit_interval("x", 1.0 + 1e-12).is_err());
        assert!(unit_interval("x", f64::NAN).is_err());
        assert_eq!(
            positive("noise_std", -2.0),
            Err(BanditError::InvalidParam {
                name: "noise_std",
                value: -2.0,
                expected: "finite and > 0"
            })
        );
    }
}
