//! The joint 'where-what' class space `c_n = (x_l, w_i)` of 000 Sec. III.
//!
//! Joint class order is **location-major**: `n = l * N_id + i`, where `l` is the
//! row-major flat location index (first axis slowest) and `i` the identity.
//! Every matrix abp exports uses this order.

use serde::{Deserialize, Serialize};

use crate::{CoreError, Identity, LocationAxis, LocationGrid, Result};

/// Index of a joint (location, identity) class, `n = l * N_id + i`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub struct JointClass(pub usize);

/// The joint class space of a task: a location grid times identity classes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "RawClassSpace", into = "RawClassSpace")]
pub struct ClassSpace {
    location: LocationGrid,
    identity: Identity,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawClassSpace {
    location: Vec<LocationAxis>,
    identity: Identity,
}

impl TryFrom<RawClassSpace> for ClassSpace {
    type Error = CoreError;
    fn try_from(raw: RawClassSpace) -> Result<Self> {
        Self::new(raw.location, raw.identity)
    }
}

impl From<ClassSpace> for RawClassSpace {
    fn from(space: ClassSpace) -> Self {
        Self {
            location: space.location.into(),
            identity: space.identity,
        }
    }
}

impl ClassSpace {
    /// Builds and checks a class space.
    pub fn new(location: Vec<LocationAxis>, identity: Identity) -> Result<Self> {
        identity.check()?;
        Ok(Self {
            location: LocationGrid::new(location)?,
            identity,
        })
    }

    /// A pure identity task (no location axes, location known).
    pub fn identity_only(identity: Identity) -> Result<Self> {
        Self::new(Vec::new(), identity)
    }

    /// The location grid.
    pub fn location(&self) -> &LocationGrid {
        &self.location
    }

    /// The identity classes.
    pub fn identity(&self) -> &Identity {
        &self.identity
    }

    /// Number of location classes `N_loc`.
    pub fn n_loc(&self) -> usize {
        self.location.len()
    }

    /// Number of identity classes `N_id`.
    pub fn n_id(&self) -> usize {
        self.identity.len()
    }

    /// Number of joint classes `N = N_loc * N_id`.
    pub fn len(&self) -> usize {
        self.n_loc() * self.n_id()
    }

    /// Always false: a class space has at least one class.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Joint index of flat location `l` and identity `i` (location-major).
    pub fn joint(&self, l: usize, i: usize) -> JointClass {
        debug_assert!(l < self.n_loc() && i < self.n_id());
        JointClass(l * self.n_id() + i)
    }

    /// Checked joint index of flat location `l` and identity `i`.
    pub fn try_joint(&self, l: usize, i: usize) -> Result<JointClass> {
        if l >= self.n_loc() {
            return Err(CoreError::IndexOutOfRange {
                what: "location".into(),
                index: l,
                count: self.n_loc(),
            });
        }
        if i >= self.n_id() {
            return Err(CoreError::IndexOutOfRange {
                what: "identity".into(),
                index: i,
                count: self.n_id(),
            });
        }
        Ok(self.joint(l, i))
    }

    /// Joint index from per-axis location classes and identity (a dataset label row).
    pub fn joint_from_label(&self, coords: &[usize], identity: usize) -> Result<JointClass> {
        let l = self.location.flat(coords)?;
        self.try_joint(l, identity)
    }

    /// Flat location index of a joint class.
    pub fn loc_of(&self, n: JointClass) -> usize {
        n.0 / self.n_id()
    }

    /// Identity index of a joint class.
    pub fn id_of(&self, n: JointClass) -> usize {
        n.0 % self.n_id()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn joint_order_is_location_major() {
        let space = ClassSpace::new(
            vec![LocationAxis::new("x", "mm", 0.0, 1.0, 3).unwrap()],
            Identity::labelled("rod", ["a", "b"]).unwrap(),
        )
        .unwrap();
        assert_eq!(space.len(), 6);
        assert_eq!(space.joint(1, 0), JointClass(2));
        assert_eq!(space.joint(2, 1), JointClass(5));
        for n in 0..space.len() {
            let n = JointClass(n);
            assert_eq!(space.joint(space.loc_of(n), space.id_of(n)), n);
        }
        assert!(space.try_joint(3, 0).is_err());
        assert!(space.try_joint(0, 2).is_err());
    }

    #[test]
    fn ron_round_trip_and_unknown_fields() {
        let text = r#"(location: [(name: "x", unit: "mm", origin: 0.0, step: 1.0, classes: 4)],
                       identity: (name: "d", unit: Some("mm"), labels: ["4", "6"], values: Some([4.0, 6.0])))"#;
        let space: ClassSpace = ron::from_str(text).unwrap();
        assert_eq!(space.len(), 8);
        let back: ClassSpace = ron::from_str(&ron::to_string(&space).unwrap()).unwrap();
        assert_eq!(back, space);
        let bad = text.replace("classes: 4", "classes: 4, colour: 1");
        assert!(ron::from_str::<ClassSpace>(&bad).is_err());
        let zero = text.replace("classes: 4", "classes: 0");
        assert!(ron::from_str::<ClassSpace>(&zero).is_err());
    }
}
