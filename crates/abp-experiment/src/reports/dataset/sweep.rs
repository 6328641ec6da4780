//! Which taps the sweep figures show: the Fig. 3-like sweep along the first location
//! axis, and each identity's taps in recording order with the places where a sweep ends.

use abp_core::{ClassSpace, ContactSet};

/// Taps of identity `id` at the lowest class of every location axis but the first,
/// ordered by first-axis class, then by recording order (paper 000 Fig. 3A: one
/// horizontal sweep at the lowest vertical position). Empty without location axes.
pub(super) fn sweep_taps(space: &ClassSpace, set: &ContactSet, id: usize) -> Vec<usize> {
    let grid = space.location();
    if grid.n_axes() == 0 {
        return Vec::new();
    }
    let mut taps: Vec<usize> = (0..set.len())
        .filter(|&t| {
            let n = set.class(t);
            let l = space.loc_of(n);
            space.id_of(n) == id && (1..grid.n_axes()).all(|a| grid.coord(l, a) == 0)
        })
        .collect();
    taps.sort_by_key(|&t| grid.coord(space.loc_of(set.class(t)), 0));
    taps
}

/// Taps of identity `id` in recording (label file) order.
pub(super) fn identity_taps(space: &ClassSpace, set: &ContactSet, id: usize) -> Vec<usize> {
    (0..set.len())
        .filter(|&t| space.id_of(set.class(t)) == id)
        .collect()
}

/// Positions `j > 0` in `taps` where the class along `axis` differs from that of `taps[j - 1]`.
pub(super) fn changes(
    space: &ClassSpace,
    set: &ContactSet,
    taps: &[usize],
    axis: usize,
) -> Vec<usize> {
    let grid = space.location();
    let coord = |t: usize| grid.coord(space.loc_of(set.class(t)), axis);
    (1..taps.len())
        .filter(|&j| coord(taps[j]) != coord(taps[j - 1]))
        .collect()
}

/// The location axis that changes least often (but at least once) along the taps of
/// each group: the axis whose changes end one sweep of the others. For data recorded as
/// in paper 000 (a horizontal sweep, then one vertical step) that is the vertical axis.
pub(super) fn slowest_axis(
    space: &ClassSpace,
    set: &ContactSet,
    groups: &[Vec<usize>],
) -> Option<usize> {
    (0..space.location().n_axes())
        .map(|a| {
            (
                a,
                groups
                    .iter()
                    .map(|g| changes(space, set, g, a).len())
                    .sum::<usize>(),
            )
        })
        .filter(|&(_, n)| n > 0)
        .min_by_key(|&(a, n)| (n, a))
        .map(|(a, _)| a)
}

/// The start, middle and end of `taps` (fewer when it is shorter), as positions in `taps`.
pub(super) fn examples(len: usize) -> Vec<usize> {
    let mut picks = vec![0, len / 2, len.saturating_sub(1)];
    picks.dedup();
    picks.retain(|&j| j < len);
    picks
}

#[cfg(test)]
mod tests {
    use super::*;
    use abp_core::{Identity, JointClass};

    fn space() -> ClassSpace {
        abp_testkit::grid_space(&[3, 2], &["a", "b"])
    }

    /// Recorded as in the paper: for each y, sweep x; identity `b` only at x = 1.
    fn recorded(space: &ClassSpace) -> ContactSet {
        let mut classes = Vec::new();
        for y in 0..2 {
            for x in (0..3).rev() {
                let l = space.location().flat(&[x, y]).unwrap();
                classes.push(space.joint(l, 0));
                if x == 1 {
                    classes.push(space.joint(l, 1));
                }
            }
        }
        let n = classes.len();
        ContactSet::new(1, 1, vec![0.0; n], classes).unwrap()
    }

    #[test]
    fn the_sweep_is_sorted_along_the_first_axis_at_the_lowest_other_classes() {
        let s = space();
        let set = recorded(&s);
        let sweep = sweep_taps(&s, &set, 0);
        let xs: Vec<usize> = sweep
            .iter()
            .map(|&t| s.location().coord(s.loc_of(set.class(t)), 0))
            .collect();
        assert_eq!(xs, vec![0, 1, 2]);
        assert!(
            sweep
                .iter()
                .all(|&t| s.location().coord(s.loc_of(set.class(t)), 1) == 0)
        );
        assert_eq!(sweep_taps(&s, &set, 1).len(), 1);
        let none = ClassSpace::identity_only(Identity::labelled("o", ["a"]).unwrap()).unwrap();
        let set0 = ContactSet::new(1, 1, vec![0.0], vec![JointClass(0)]).unwrap();
        assert!(sweep_taps(&none, &set0, 0).is_empty());
        assert_eq!(identity_taps(&none, &set0, 0), vec![0]);
    }

    #[test]
    fn ticks_follow_the_slowest_axis() {
        let s = space();
        let set = recorded(&s);
        let groups: Vec<Vec<usize>> = (0..2).map(|i| identity_taps(&s, &set, i)).collect();
        assert_eq!(groups[0].len(), 6);
        assert_eq!(changes(&s, &set, &groups[0], 0), vec![1, 2, 3, 4, 5]);
        assert_eq!(changes(&s, &set, &groups[0], 1), vec![3]);
        assert_eq!(slowest_axis(&s, &set, &groups), Some(1));
        // One group that never changes along y: only x changes.
        let first = vec![groups[0][..3].to_vec()];
        assert_eq!(slowest_axis(&s, &set, &first), Some(0));
        assert_eq!(slowest_axis(&s, &set, &[vec![groups[0][0]]]), None);
    }

    #[test]
    fn examples_are_start_middle_end() {
        assert_eq!(examples(0), Vec::<usize>::new());
        assert_eq!(examples(1), vec![0]);
        assert_eq!(examples(2), vec![0, 1]);
        assert_eq!(examples(200), vec![0, 100, 199]);
    }
}
