//! Keeping the 'where' belief aligned with the sensor after a move [P000 Eq. 10],
//! on its own ([`Belief::shift`]) or fused into the next Bayes update
//! [P000 Eqs. 3-4] ([`Belief::update_checked_after_shift`] and its siblings).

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
    /// When a Bayes update follows at once (the loop's next contact),
    /// [`Belief::update_checked_after_shift`] and its siblings do both in the
    /// passes of the update alone.
    ///
    /// Errors with [`FilterError::MoveAxes`] (belief unchanged) when the move
    /// has a different number of axes than the grid.
    pub fn shift(&mut self, mv: &ClassMove) -> Result<()> {
        self.check_move(mv)?;
        if mv.is_zero() {
            return Ok(());
        }
        Layout::of(self).translate(mv.deltas(), &self.probs, &mut self.scratch);
        let total = kernel::sum(&self.scratch);
        self.commit_scratch(total, false)
    }

    /// Errors unless `mv` has one delta per location axis.
    pub(crate) fn check_move(&self, mv: &ClassMove) -> Result<()> {
        if mv.n_axes() == self.n_axes {
            Ok(())
        } else {
            Err(FilterError::MoveAxes {
                expected: self.n_axes,
                found: mv.n_axes(),
            })
        }
    }

    /// The shift by the non-zero move `mv` [P000 Eq. 10] and the Bayes update
    /// with the row `row` (`lik` below) [P000 Eqs. 3-4] in the passes
    /// of the update alone: `posterior[n] = lik[n] src(n) / U`, with `src(n)`
    /// the shifted-from entry or the fill value `1/N`, and `U = sum_n
    /// lik[n] src(n)`. The returned normaliser of the update as [P000 Eq. 4]
    /// defines it is `T = U / S`, with `S = sum_n src(n)` the shift's own
    /// normaliser (the shifted mass before renormalising): the one of shifting
    /// and then updating (up to rounding).
    ///
    /// The shifted belief is written into the scratch buffer first
    /// ([`Layout::translate`]: one copy and the fills, which need no row, so
    /// they run while the row comes from memory), then `weigh_sum` multiplies
    /// it by the row in place and returns `(U, S)` (for the replayed rows in
    /// one pass: [`kernel::weigh_linear_f32_in_place`]).
    ///
    /// `row` and `mv` must have been checked against the belief. `prefetch` is
    /// given the row first (a replayed row from memory has its cache lines
    /// asked for: [`crate::prefetch::prefetch_lines`]).
    ///
    /// Errors with [`FilterError::DegenerateBelief`] (belief unchanged, the
    /// shift not applied either) when `T` or `U` is zero, subnormal or not finite.
    pub(crate) fn weigh_shifted<T: Copy>(
        &mut self,
        mv: &ClassMove,
        row: &[T],
        prefetch: impl Fn(&[T]),
        weigh_sum: impl FnOnce(&mut [f64], &[T]) -> (f64, f64),
    ) -> Result<f64> {
        debug_assert!(!mv.is_zero() && mv.n_axes() == self.n_axes);
        debug_assert_eq!(row.len(), self.probs.len());
        prefetch(row);
        Layout::of(self).translate(mv.deltas(), &self.probs, &mut self.scratch);
        let (total, shifted_mass) = weigh_sum(&mut self.scratch, row);
        let normaliser = total / shifted_mass;
        if !(normaliser.is_finite()
            && normaliser >= f64::MIN_POSITIVE
            && total >= f64::MIN_POSITIVE)
        {
            return Err(FilterError::DegenerateBelief {
                total_mass: normaliser,
            });
        }
        self.commit_scratch(total, true)?;
        Ok(normaliser)
    }
}

/// The shape of a belief's grid, copied out so the runs can be enumerated
/// while its buffers are borrowed.
#[derive(Clone, Copy)]
struct Layout {
    n_loc: usize,
    n_id: usize,
    n_axes: usize,
    classes: [usize; MAX_AXES],
    strides: [usize; MAX_AXES],
    /// The uniform prior value `1/N` of classes shifted in from outside the grid.
    fill: f64,
}

impl Layout {
    fn of(belief: &Belief) -> Self {
        Self {
            n_loc: belief.n_loc,
            n_id: belief.n_id,
            n_axes: belief.n_axes,
            classes: belief.classes,
            strides: belief.strides,
            fill: 1.0 / belief.probs.len() as f64,
        }
    }

    /// Writes the belief `src` shifted by the non-zero move `d` [P000 Eq. 10]
    /// into `dst`, every entry: `dst` at target class `c` is `src` at `c - d`,
    /// or the fill `1/N` where `c - d` lies outside the grid (not yet
    /// renormalised).
    ///
    /// [P000 Eq. 10] is a translation: every copied entry moves by one offset,
    /// so the copies are one `copy_from_slice` from the first copied entry to
    /// the end of the last; then the fills are written over it. The grid is
    /// walked in slabs of the innermost moved axis `k` (one per combination of
    /// the axes before it: a single slab for a move along the outermost axis,
    /// one per row for a move along the last): a slab inside the copied box
    /// gets a fill before and after its copy, a slab outside it one fill.
    #[inline(always)]
    fn translate(&self, d: &[i64], src: &[f64], dst: &mut [f64]) {
        let n_id = self.n_id;
        // Target classes on axis `a` whose source `c - d[a]` lies inside it: `lo[a]..hi[a]`.
        let (mut lo, mut hi) = ([0usize; MAX_AXES], [0usize; MAX_AXES]);
        for a in 0..self.n_axes {
            lo[a] = clamp_class(i128::from(d[a]), self.classes[a]);
            hi[a] = clamp_class(self.classes[a] as i128 + i128::from(d[a]), self.classes[a]);
        }
        let k = (0..self.n_axes).rev().find(|&a| d[a] != 0).unwrap_or(0);
        if (0..=k).any(|a| lo[a] >= hi[a]) {
            // Every source lies outside the grid.
            dst.fill(self.fill);
            return;
        }
        // Flat target location of the first class inside the box on axis `k`
        // in the slab of outer classes `outer`.
        let first_in = |outer: &[usize]| {
            (0..k).map(|a| outer[a] * self.strides[a]).sum::<usize>() + lo[k] * self.strides[k]
        };
        // The copies: from the first slab inside the box to the end of the last.
        let from: usize = (0..=k)
            .map(|a| source_class(lo[a], d[a]) * self.strides[a])
            .sum();
        let last: [usize; MAX_AXES] = std::array::from_fn(|a| hi[a].saturating_sub(1));
        let start = first_in(&lo) * n_id;
        let end = (first_in(&last) + (hi[k] - lo[k]) * self.strides[k]) * n_id;
        dst[start..end].copy_from_slice(&src[from * n_id..from * n_id + (end - start)]);
        // Entries per step on axis `k`, per slab, and the number of slabs.
        let step = self.strides[k] * n_id;
        let slab = self.classes[k] * step;
        let slabs = self.n_loc * n_id / slab;
        let (head, tail) = (lo[k] * step, hi[k] * step);
        let mut outer = [0usize; MAX_AXES];
        for o in 0..slabs {
            let at = o * slab;
            if (0..k).all(|a| (lo[a]..hi[a]).contains(&outer[a])) {
                dst[at..at + head].fill(self.fill);
                dst[at + tail..at + slab].fill(self.fill);
            } else {
                dst[at..at + slab].fill(self.fill);
            }
            for a in (0..k).rev() {
                outer[a] += 1;
                if outer[a] < self.classes[a] {
                    break;
                }
                outer[a] = 0;
            }
        }
    }
}

/// The source class `c - d` of the target class `c`, which must have one
/// (`c` in `lo..hi` of [`Layout::translate`], so `|d|` is below the axis length).
#[inline(always)]
fn source_class(c: usize, d: i64) -> usize {
    (c as i128 - i128::from(d)) as usize
}

/// `x` clamped into `0..=classes`.
fn clamp_class(x: i128, classes: usize) -> usize {
    x.clamp(0, classes as i128) as usize
}

#[cfg(test)]
mod tests {
    use abp_core::{ClassMove, ClassSpace, Identity, LocationAxis};

    use proptest::prelude::*;

    use super::Layout;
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

    fn grid(classes: &[usize], n_id: usize) -> ClassSpace {
        let axes = classes
            .iter()
            .enumerate()
            .map(|(a, &c)| LocationAxis::new(format!("a{a}"), "mm", 0.0, 1.0, c).unwrap())
            .collect();
        let labels: Vec<String> = (0..n_id).map(|i| format!("w{i}")).collect();
        ClassSpace::new(axes, Identity::labelled("rod", labels).unwrap()).unwrap()
    }

    proptest! {
        /// The translation of any non-zero move writes every entry from the
        /// source [P000 Eq. 10] names (`c - d` on every axis) or with the fill
        /// when that lies outside the grid, exactly, entry by entry.
        #[test]
        fn translate_writes_every_entry_from_its_eq_10_source(
            classes in prop::collection::vec(1usize..6, 1..=4),
            n_id in 1usize..4,
            raw in prop::collection::vec(-7i64..=7, 4),
            huge in prop::option::of(0usize..4),
        ) {
            let s = grid(&classes, n_id);
            let mut d = raw[..classes.len()].to_vec();
            if let Some(a) = huge.filter(|&a| a < d.len()) {
                d[a] = if a % 2 == 0 { i64::MAX } else { i64::MIN };
            }
            prop_assume!(d.iter().any(|&x| x != 0));
            let layout = Layout::of(&Belief::uniform(&s));
            // Distinct integers: each entry names its source.
            let src: Vec<f64> = (1..=s.len()).map(|j| j as f64).collect();
            let mut dst = vec![f64::NAN; s.len()];
            layout.translate(&d, &src, &mut dst);
            let grid = s.location();
            for l in 0..grid.len() {
                let mut source = Some(0usize);
                for a in 0..classes.len() {
                    let c = (l / grid.stride(a)) % classes[a];
                    let from = c as i128 - i128::from(d[a]);
                    source = source
                        .filter(|_| (0..classes[a] as i128).contains(&from))
                        .map(|base| base + from as usize * grid.stride(a));
                }
                for i in 0..n_id {
                    let want = source.map_or(layout.fill, |f| src[f * n_id + i]);
                    prop_assert_eq!(dst[l * n_id + i].to_bits(), want.to_bits(), "location {} identity {}", l, i);
                }
            }
        }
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
