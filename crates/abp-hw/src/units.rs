//! Physical units in types: lengths in millimetres, angles in degrees.

use serde::{Deserialize, Serialize};

/// A length in millimetres.
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd, Default, Serialize, Deserialize)]
#[serde(transparent)]
pub struct Millimetres(pub f64);

/// An angle in degrees.
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd, Default, Serialize, Deserialize)]
#[serde(transparent)]
pub struct Degrees(pub f64);

impl Millimetres {
    /// The value in mm.
    pub fn mm(self) -> f64 {
        self.0
    }
}

impl Degrees {
    /// The value in degrees.
    pub fn deg(self) -> f64 {
        self.0
    }

    /// The value in radians.
    pub fn to_radians(self) -> f64 {
        self.0.to_radians()
    }
}

impl std::fmt::Display for Millimetres {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} mm", self.0)
    }
}

impl std::fmt::Display for Degrees {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} deg", self.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_convert_and_print() {
        assert_eq!(Degrees(180.0).to_radians(), std::f64::consts::PI);
        assert_eq!(Millimetres(2.5).to_string(), "2.5 mm");
        assert_eq!(Degrees(12.0).to_string(), "12 deg");
        assert_eq!(ron::to_string(&Millimetres(1.5)).unwrap(), "1.5");
    }
}
