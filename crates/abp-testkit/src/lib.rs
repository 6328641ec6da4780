#![doc = include_str!("../README.md")]

use abp_core::{ClassSpace, Identity, LocationAxis};

/// Step of each location axis in [`grid_space`], in mm: `x` 1 mm, `y` 0.4 mm, further
/// axes 1 mm (the SOLID grid of paper 000 is 1 mm in x and 0.4 mm in y).
const STEPS_MM: [f64; 2] = [1.0, 0.4];

/// Names of the location axes of [`grid_space`], in order.
const AXES: [&str; 3] = ["x", "y", "z"];

/// The SOLID size of paper 000: 20 x 10 locations x 5 rods (4-12 mm), 1,000 joint classes.
pub fn solid_space() -> ClassSpace {
    grid_space(&[20, 10], &["4", "6", "8", "10", "12"])
}

/// A grid of `shape[a]` classes on axis `a` (`x`, `y`, `z`; origin 0, steps of
/// [`STEPS_MM`]) and an identity `rod` with the given labels.
///
/// # Panics
/// On an empty or too long `shape`, a zero axis, or empty or repeated labels: a fixture
/// that cannot be built is a broken test, said at once.
pub fn grid_space(shape: &[usize], labels: &[&str]) -> ClassSpace {
    assert!(
        !shape.is_empty() && shape.len() <= AXES.len(),
        "grid_space takes 1 to {} axes",
        AXES.len()
    );
    let axes = shape
        .iter()
        .enumerate()
        .map(|(a, &n)| {
            let step = STEPS_MM.get(a).copied().unwrap_or(1.0);
            LocationAxis::new(AXES[a], "mm", 0.0, step, n).expect("a valid test axis")
        })
        .collect();
    ClassSpace::new(axes, identity(labels)).expect("a valid test class space")
}

/// Identities only (no location axis): the class space of an action data set.
///
/// # Panics
/// On empty or repeated labels.
pub fn identity_space(labels: &[&str]) -> ClassSpace {
    ClassSpace::identity_only(identity(labels)).expect("a valid test class space")
}

fn identity(labels: &[&str]) -> Identity {
    Identity::labelled("rod", labels.iter().copied()).expect("valid test labels")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spaces_have_the_documented_shapes() {
        let s = solid_space();
        assert_eq!((s.location().len(), s.identity().len()), (200, 5));
        let g = grid_space(&[3, 4], &["a", "b"]);
        assert_eq!(g.location().axes()[1].value(1), 0.4);
        assert_eq!(identity_space(&["a"]).location().len(), 1);
    }
}
