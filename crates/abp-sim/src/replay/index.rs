//! A recorded dataset split prepared for replay: the class space, the contacts
//! (shared, never copied) and the contact indices of each joint class.

use std::sync::Arc;

use abp_core::{ClassSpace, ContactSet, JointClass};

use crate::{Result, SimError};

/// A dataset split indexed by joint class, shareable between replay backends
/// (wrap it in an [`Arc`]; Monte Carlo workers then share one copy).
#[derive(Debug, Clone)]
pub struct ReplayIndex {
    space: ClassSpace,
    set: Arc<ContactSet>,
    /// `order[offsets[n]..offsets[n + 1]]` are the contacts of joint class `n`.
    offsets: Vec<usize>,
    order: Vec<usize>,
}

impl ReplayIndex {
    /// Indexes `set` (labels are joint classes of `space`). Empty classes are allowed;
    /// tapping one is an error ([`abp_hw::HwError::NoRecording`]).
    pub fn new(space: ClassSpace, set: Arc<ContactSet>) -> Result<Self> {
        let n = space.len();
        let mut counts = vec![0usize; n + 1];
        for (t, c) in set.classes().iter().enumerate() {
            if c.0 >= n {
                return Err(SimError::ClassOutOfSpace {
                    contact: t,
                    class: c.0,
                    count: n,
                });
            }
            counts[c.0 + 1] += 1;
        }
        for i in 0..n {
            counts[i + 1] += counts[i];
        }
        let offsets = counts;
        let mut fill = offsets.clone();
        let mut order = vec![0; set.len()];
        for (t, c) in set.classes().iter().enumerate() {
            order[fill[c.0]] = t;
            fill[c.0] += 1;
        }
        Ok(Self {
            space,
            set,
            offsets,
            order,
        })
    }

    /// The class space.
    pub fn space(&self) -> &ClassSpace {
        &self.space
    }

    /// The recorded contacts.
    pub fn set(&self) -> &Arc<ContactSet> {
        &self.set
    }

    /// Indices (into [`set`](Self::set)) of the contacts of joint class `n`.
    pub fn contacts_of(&self, n: JointClass) -> &[usize] {
        match (self.offsets.get(n.0), self.offsets.get(n.0 + 1)) {
            (Some(&a), Some(&b)) => &self.order[a..b],
            _ => &[],
        }
    }

    /// Joint classes with no recorded contact.
    pub fn empty_classes(&self) -> Vec<JointClass> {
        (0..self.space.len())
            .filter(|&n| self.offsets[n] == self.offsets[n + 1])
            .map(JointClass)
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use abp_core::{Identity, LocationAxis};

    #[test]
    fn index_groups_contacts_by_class() {
        let space = ClassSpace::new(
            vec![LocationAxis::new("x", "mm", 0.0, 1.0, 2).unwrap()],
            Identity::labelled("o", ["a", "b"]).unwrap(),
        )
        .unwrap();
        let classes = [3, 0, 3, 1].map(JointClass).to_vec();
        let set = ContactSet::new(1, 1, vec![0.0, 1.0, 2.0, 3.0], classes).unwrap();
        let idx = ReplayIndex::new(space.clone(), Arc::new(set)).unwrap();
        assert_eq!(idx.contacts_of(JointClass(3)), &[0, 2]);
        assert_eq!(idx.contacts_of(JointClass(2)), &[] as &[usize]);
        assert_eq!(idx.contacts_of(JointClass(9)), &[] as &[usize]);
        assert_eq!(idx.empty_classes(), vec![JointClass(2)]);
        let bad = ContactSet::new(1, 1, vec![0.0], vec![JointClass(4)]).unwrap();
        assert!(matches!(
            ReplayIndex::new(space, Arc::new(bad)),
            Err(SimError::ClassOutOfSpace { class: 4, .. })
        ));
    }
}
