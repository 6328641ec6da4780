//! Keeping the 'where' belief aligned with the sensor after a move [P000 Eq. 10].

use abp_core::{ClassMove, MAX_AXES};

use crate::{Belief, FilterError, Result, kernel};

impl Belief {
    /// Shifts the belief after the sensor executed the move `mv` [P000 Eq. 10].
    ///
    /// # Sign convention
    ///
    /// The location `x_l` is the location of the **sensor relative to the
    /// object**, per axis in class units. A move of `+d` classes on an axis
    /// (the `Δ` of [P000 Eq. 9], `x_sensor <- x_sensor + Δ`) takes a sensor that was
    /// at class `c` to class `c + d`, so belief moves *with* the sensor:
    ///
    /// `P'(x_l, w_i) = P(x_l - Δ, w_i)`, i.e. the mass at class `c` goes to `c + d`.
    ///
    /// For example the fixation move `Δ = x_fix - x_loc` of [P000 Eq. 9] carries
    /// the MAP location `x_loc` onto `x_fix`. Shift by the move the sensor
    /// actually executed (a backend may clamp a proposed move).
    ///
    /// Classes whose source `x_l - Δ` lies outside the grid get the uniform
    /// prior value `1/N` ([P000 Eq. 10]: "beliefs outside the original range ...
    /// are uniform"); mass shifted off the grid is dropped; then the whole belief
    /// is renormalised. A zero move leaves the belief exactly unchanged.
    /// Allocation-free.
    ///
    /// Errors with [`FilterError::MoveAxes`] (belief unchanged) when the move
    /// has a different number of axes than the grid.
    pub fn shift(&mut self, mv: &ClassMove) -> Result<()> {
        if mv.n_axes() != self.n_axes {
            return Err(FilterError::MoveAxes {
                expected: self.n_axes,
                found: mv.n_axes(),
            });
        }
        if mv.is_zero() {
            return Ok(());
        }
        let d = mv.deltas();
        let last = self.n_axes - 1;
        let n_id = self.n_id;
        let c_last = self.classes[last];
        // Target classes `t` on the last (contiguous) axis with a source `t - d` inside it.
        let lo = clamp_class(i128::from(d[last]), c_last);
        let hi = clamp_class(c_last as i128 + i128::from(d[last]), c_last);
        let fill = 1.0 / self.probs.len() as f64;
        let row = c_last * n_id;
        let mut outer = [0usize; MAX_AXES];
        // Consecutive rows often continue one copy (a move along the outer
        // axes only) or one fill: each run is written once, not row by row.
        let mut runs = Runs::new(&self.probs, &mut self.scratch, fill);
        for o in 0..self.n_loc / c_last {
            let start = o * row;
            // Source flat location of class 0 on the last axis, if the outer axes are inside.
            let mut src = Some(0usize);
            for a in 0..last {
                let s = outer[a] as i128 - i128::from(d[a]);
                src = match src {
                    Some(base) if (0..self.classes[a] as i128).contains(&s) => {
                        Some(base + s as usize * self.strides[a])
                    }
                    _ => None,
                };
            }
            match src {
                Some(base) if lo < hi => {
                    let first = base + (lo as i128 - i128::from(d[last])) as usize;
                    runs.fill(start, lo * n_id);
                    runs.copy(start + lo * n_id, first * n_id, (hi - lo) * n_id);
                    runs.fill(start + hi * n_id, row - hi * n_id);
                }
                _ => runs.fill(start, row),
            }
            debug_assert_eq!(
                o * c_last,
                (0..last).map(|a| outer[a] * self.strides[a]).sum()
            );
            for a in (0..last).rev() {
                outer[a] += 1;
                if outer[a] < self.classes[a] {
                    break;
                }
                outer[a] = 0;
            }
        }
        runs.flush();
        let total = kernel::sum(&self.scratch);
        self.commit_scratch(total, false)
    }
}

/// Writes the shifted belief into `dst` as maximal runs: copies from `src`
/// and fills with the uniform value, each merged with the next when they
/// continue each other. Runs are written in ascending `dst` order and never
/// overlap, so every entry is written exactly once.
struct Runs<'a> {
    src: &'a [f64],
    dst: &'a mut [f64],
    value: f64,
    /// Pending copy: `dst[at..at + len] = src[from..from + len]`.
    copy: (usize, usize, usize),
    /// Pending fill: `dst[at..at + len] = value`.
    fill: (usize, usize),
}

impl<'a> Runs<'a> {
    fn new(src: &'a [f64], dst: &'a mut [f64], value: f64) -> Self {
        Self {
            src,
            dst,
            value,
            copy: (0, 0, 0),
            fill: (0, 0),
        }
    }

    fn copy(&mut self, at: usize, from: usize, len: usize) {
        let (a, f, l) = self.copy;
        if l > 0 && a + l == at && f + l == from {
            self.copy.2 += len;
        } else if len > 0 {
            self.flush_copy();
            self.copy = (at, from, len);
        }
    }

    fn fill(&mut self, at: usize, len: usize) {
        let (a, l) = self.fill;
        if l > 0 && a + l == at {
            self.fill.1 += len;
        } else if len > 0 {
            self.flush_fill();
            self.fill = (at, len);
        }
    }

    fn flush_copy(&mut self) {
        let (at, from, len) = std::mem::take(&mut self.copy);
        self.dst[at..at + len].copy_from_slice(&self.src[from..from + len]);
    }

    fn flush_fill(&mut self) {
        let (at, len) = std::mem::take(&mut self.fill);
        self.dst[at..at + len].fill(self.value);
    }

    fn flush(mut self) {
        self.flush_copy();
        self.flush_fill();
    }
}

/// `x` clamped into `0..=classes`.
fn clamp_class(x: i128, classes: usize) -> usize {
    x.clamp(0, classes as i128) as usize
}

#[cfg(test)]
mod tests {
    use abp_core::{ClassMove, ClassSpace, Identity, LocationAxis};

    use crate::{Belief, FilterError};

    fn line(n_loc: usize) -> ClassSpace {
        ClassSpace::new(
            vec![LocationAxis::new("x", "mm", 0.0, 1.0, n_loc).unwrap()],
            Identity::labelled("rod", ["a"]).unwrap(),
        )
        .unwrap()
    }

    fn close(a: &[f64], b: &[f64]) -> bool {
        a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-15)
    }

    #[test]
    fn one_d_shift_closed_form_with_uniform_fill() {
        let s = line(4);
        let mut b = Belief::from_probs(&s, &[0.1, 0.2, 0.3, 0.4]).unwrap();
        // +1: mass at c goes to c+1; class 0 gets 1/N = 0.25; 0.4 falls off.
        b.shift(&ClassMove::new(&[1]).unwrap()).unwrap();
        let t = 0.25 + 0.1 + 0.2 + 0.3;
        assert!(
            close(b.probs(), &[0.25 / t, 0.1 / t, 0.2 / t, 0.3 / t]),
            "{:?}",
            b.probs()
        );
        // -2 from [0.1, 0.2, 0.3, 0.4]: classes 0, 1 get 0.3, 0.4; classes 2, 3 get 0.25.
        let mut b = Belief::from_probs(&s, &[0.1, 0.2, 0.3, 0.4]).unwrap();
        b.shift(&ClassMove::new(&[-2]).unwrap()).unwrap();
        assert!(close(
            b.probs(),
            &[0.3 / 1.2, 0.4 / 1.2, 0.25 / 1.2, 0.25 / 1.2]
        ));
        // A move past the whole grid gives the uniform belief.
        b.shift(&ClassMove::new(&[9]).unwrap()).unwrap();
        assert!(close(b.probs(), &[0.25; 4]));
    }

    #[test]
    fn two_d_shift_moves_the_peak_by_the_move() {
        let s = ClassSpace::new(
            vec![
                LocationAxis::new("x", "mm", 0.0, 1.0, 5).unwrap(),
                LocationAxis::new("y", "mm", 0.0, 0.4, 4).unwrap(),
            ],
            Identity::labelled("rod", ["a", "b"]).unwrap(),
        )
        .unwrap();
        let grid = s.location();
        let mut w = vec![0.0; s.len()];
        w[s.joint(grid.flat(&[3, 1]).unwrap(), 1).0] = 1.0;
        let mut b = Belief::from_probs(&s, &w).unwrap();
        b.shift(&ClassMove::new(&[-2, 2]).unwrap()).unwrap();
        let n = s.joint(grid.flat(&[1, 3]).unwrap(), 1).0;
        // Filled classes: target x in {3,4} or y in {0,1}: 5*4 - 3*2 = 14 locations, 2 ids.
        let fill = 1.0 / 40.0;
        let total = 1.0 + 28.0 * fill;
        assert!((b.probs()[n] - 1.0 / total).abs() < 1e-15);
        let filled = b
            .probs()
            .iter()
            .filter(|&&p| (p - fill / total).abs() < 1e-15)
            .count();
        assert_eq!(filled, 28);
        assert_eq!(b.probs().iter().filter(|&&p| p == 0.0).count(), 40 - 28 - 1);
    }

    #[test]
    fn wrong_axis_count_is_an_error() {
        let mut b = Belief::uniform(&line(3));
        let before = b.clone();
        assert_eq!(
            b.shift(&ClassMove::new(&[1, 0]).unwrap()),
            Err(FilterError::MoveAxes {
                expected: 1,
                found: 2
            })
        );
        assert_eq!(b, before);
        let mut id_only = Belief::uniform(
            &ClassSpace::identity_only(Identity::labelled("r", ["a", "b"]).unwrap()).unwrap(),
        );
        id_only.shift(&ClassMove::zero(0)).unwrap();
        assert_eq!(id_only.probs(), &[0.5, 0.5]);
    }
}
