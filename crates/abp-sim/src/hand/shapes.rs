//! Object cross-sections of the hand simulator (paper 002 Fig. 5) and the
//! ray intersection that stops a closing finger.

use serde::{Deserialize, Serialize};

/// The horizontal cross-section of an object at the grasp height, centred on the wrist axis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Shape {
    /// A disc (cylinder, or a ball cut at the grasp height).
    Circle {
        /// Diameter of the cross-section, mm.
        diameter_mm: f64,
    },
    /// A rectangle (box), sides along the object axes at orientation 0.
    Rectangle {
        /// Side along x, mm.
        width_mm: f64,
        /// Side along y, mm.
        depth_mm: f64,
    },
    /// An equilateral triangle (triangular prism), centroid on the axis, one vertex on +x.
    Triangle {
        /// Side length, mm.
        side_mm: f64,
    },
}

impl Shape {
    /// The defining lengths of the shape, with their field names (for checks).
    pub(crate) fn lengths(&self) -> Vec<(&'static str, f64)> {
        match *self {
            Shape::Circle { diameter_mm } => vec![("diameter_mm", diameter_mm)],
            Shape::Rectangle { width_mm, depth_mm } => {
                vec![("width_mm", width_mm), ("depth_mm", depth_mm)]
            }
            Shape::Triangle { side_mm } => vec![("side_mm", side_mm)],
        }
    }

    /// Whether the cross-section is a disc (rotationally symmetric about its centre).
    pub fn is_round(&self) -> bool {
        matches!(self, Shape::Circle { .. })
    }

    /// Largest distance from the centre to the boundary, mm.
    pub fn circumradius(&self) -> f64 {
        match *self {
            Shape::Circle { diameter_mm } => diameter_mm / 2.0,
            Shape::Rectangle { width_mm, depth_mm } => 0.5 * width_mm.hypot(depth_mm),
            Shape::Triangle { side_mm } => side_mm / 3f64.sqrt(),
        }
    }

    /// Polygon vertices at orientation 0 (empty for a circle), counter-clockwise.
    fn vertices(&self) -> Vec<[f64; 2]> {
        match *self {
            Shape::Circle { .. } => Vec::new(),
            Shape::Rectangle { width_mm, depth_mm } => {
                let (a, b) = (width_mm / 2.0, depth_mm / 2.0);
                vec![[a, b], [-a, b], [-a, -b], [a, -b]]
            }
            Shape::Triangle { side_mm } => {
                let r = side_mm / 3f64.sqrt();
                (0..3)
                    .map(|i| {
                        let a = f64::from(i) * 2.0 * std::f64::consts::PI / 3.0;
                        [r * a.cos(), r * a.sin()]
                    })
                    .collect()
            }
        }
    }

    /// Distance `s >= 0` along the ray `origin + s * dir` (`dir` a unit vector) to the
    /// first point of the cross-section placed with centre `centre` and rotated by
    /// `rotation_rad`, or `None` when the ray misses it.
    pub fn ray_hit(
        &self,
        centre: [f64; 2],
        rotation_rad: f64,
        origin: [f64; 2],
        dir: [f64; 2],
    ) -> Option<f64> {
        match *self {
            Shape::Circle { diameter_mm } => {
                let r = diameter_mm / 2.0;
                let o = [origin[0] - centre[0], origin[1] - centre[1]];
                // |o + s d|^2 = r^2  ->  s^2 + 2 (o.d) s + |o|^2 - r^2 = 0
                let b = o[0] * dir[0] + o[1] * dir[1];
                let c = o[0] * o[0] + o[1] * o[1] - r * r;
                let disc = b * b - c;
                if disc < 0.0 {
                    return None;
                }
                let s = -b - disc.sqrt();
                if s >= 0.0 {
                    Some(s)
                } else if c <= 0.0 {
                    Some(0.0) // the ray starts inside the disc
                } else {
                    None
                }
            }
            _ => {
                let (sin, cos) = rotation_rad.sin_cos();
                let place = |p: [f64; 2]| {
                    [
                        centre[0] + cos * p[0] - sin * p[1],
                        centre[1] + sin * p[0] + cos * p[1],
                    ]
                };
                let v: Vec<[f64; 2]> = self.vertices().into_iter().map(place).collect();
                (0..v.len())
                    .filter_map(|i| segment_hit(origin, dir, v[i], v[(i + 1) % v.len()]))
                    .min_by(f64::total_cmp)
            }
        }
    }
}

/// Ray `o + s d` (s >= 0) against segment `a + t (b - a)` (0 <= t <= 1): the hit distance `s`.
fn segment_hit(o: [f64; 2], d: [f64; 2], a: [f64; 2], b: [f64; 2]) -> Option<f64> {
    let e = [b[0] - a[0], b[1] - a[1]];
    let denom = d[0] * e[1] - d[1] * e[0]; // cross(d, e)
    if denom.abs() < 1e-12 {
        return None; // parallel
    }
    let w = [a[0] - o[0], a[1] - o[1]];
    let s = (w[0] * e[1] - w[1] * e[0]) / denom;
    let t = (w[0] * d[1] - w[1] * d[0]) / denom;
    (s >= 0.0 && (-1e-12..=1.0 + 1e-12).contains(&t)).then_some(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closed_form_hits() {
        let c = Shape::Circle { diameter_mm: 20.0 };
        let s = c
            .ray_hit([0.0, 0.0], 0.0, [-50.0, 0.0], [1.0, 0.0])
            .unwrap();
        assert!((s - 40.0).abs() < 1e-12);
        // Lateral offset 6 on a radius-10 disc: hit at x = -8.
        let s = c
            .ray_hit([0.0, 0.0], 0.0, [-50.0, 6.0], [1.0, 0.0])
            .unwrap();
        assert!((s - 42.0).abs() < 1e-12);
        assert_eq!(c.ray_hit([0.0, 0.0], 0.0, [-50.0, 11.0], [1.0, 0.0]), None);
        let r = Shape::Rectangle {
            width_mm: 60.0,
            depth_mm: 40.0,
        };
        let s = r
            .ray_hit([0.0, 0.0], 0.0, [-100.0, 0.0], [1.0, 0.0])
            .unwrap();
        assert!((s - 70.0).abs() < 1e-12);
        // Rotated by 90 degrees the short side faces the ray.
        let s = r
            .ray_hit(
                [0.0, 0.0],
                std::f64::consts::FRAC_PI_2,
                [-100.0, 0.0],
                [1.0, 0.0],
            )
            .unwrap();
        assert!((s - 80.0).abs() < 1e-9);
        let t = Shape::Triangle { side_mm: 30.0 };
        // From -x the ray meets the edge opposite the +x vertex at x = -r/2.
        let rr = 30.0 / 3f64.sqrt();
        let s = t
            .ray_hit([0.0, 0.0], 0.0, [-100.0, 0.0], [1.0, 0.0])
            .unwrap();
        assert!((s - (100.0 - rr / 2.0)).abs() < 1e-9);
        // From +x it meets the vertex at x = r.
        let s = t
            .ray_hit([0.0, 0.0], 0.0, [100.0, 0.0], [-1.0, 0.0])
            .unwrap();
        assert!((s - (100.0 - rr)).abs() < 1e-9);
        assert!((r.circumradius() - 36.055_512_754_639_89).abs() < 1e-9);
    }
}
