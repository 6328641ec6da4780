//! The replay tapper: the "virtual environment" of paper 000 Sec. IV — a tap at a
//! position returns a randomly drawn recorded contact of that (location, identity) class.

use std::sync::Arc;

use abp_core::{ClassSpace, Contact, ContactSet, JointClass, LocationGrid};
use abp_hw::{AxisRange, CartesianTapper, ContactShape, HwError, Millimetres, Position, Workspace};

use super::ReplayIndex;
use super::draw::{ReplayDraw, class_on_axis};
use crate::Result;

/// A tapper replaying a recorded split.
///
/// The workspace of axis `a` is `[origin_a, origin_a + classes_a * step_a]` (the
/// axis unit is taken as mm); a position maps to the location class whose
/// interval holds it (the top edge belongs to the last class). A tap draws one
/// contact of the current (location, object) class uniformly with the
/// backend's own seeded generator ([`reseed`](Self::reseed) per trial).
/// [`tap_index`](Self::tap_index) draws without copying, so a Monte Carlo engine
/// can look up a precomputed likelihood row.
#[derive(Debug, Clone)]
pub struct ReplayTapper {
    draw: ReplayDraw,
    workspace: Workspace,
    position: Position,
    /// Flat location class of `position`, recomputed at each move.
    location: usize,
}

impl ReplayTapper {
    /// A replay tapper over a shared index, at the grid origin, object 0, noise seed `seed`.
    pub fn new(index: Arc<ReplayIndex>, seed: u64) -> Result<Self> {
        let axes = index
            .space()
            .location()
            .axes()
            .iter()
            .map(|a| {
                AxisRange::new(
                    a.name.clone(),
                    Millimetres(a.origin),
                    Millimetres(a.origin + a.span()),
                )
            })
            .collect::<abp_hw::Result<Vec<_>>>()?;
        let workspace = Workspace::new(axes)?;
        let mut position = Position::zeros(workspace.n_axes())?;
        for (p, a) in position.as_mm_mut().iter_mut().zip(workspace.axes()) {
            *p = a.min.0;
        }
        let draw = ReplayDraw::new(index, seed);
        Ok(Self {
            location: location_of(draw.index().space().location(), &position),
            draw,
            workspace,
            position,
        })
    }

    /// Indexes `set` over `space` and builds a replay tapper over it.
    pub fn from_split(space: ClassSpace, set: Arc<ContactSet>, seed: u64) -> Result<Self> {
        Self::new(Arc::new(ReplayIndex::new(space, set)?), seed)
    }

    /// The shared index.
    pub fn index(&self) -> &Arc<ReplayIndex> {
        self.draw.index()
    }

    /// Restarts the generator from `seed` (e.g. one seed per Monte Carlo trial).
    pub fn reseed(&mut self, seed: u64) {
        self.draw.reseed(seed);
    }

    /// Installs object (identity) `object`.
    pub fn set_object(&mut self, object: usize) -> abp_hw::Result<()> {
        self.draw.set_object(object)
    }

    /// The installed object.
    pub fn object(&self) -> usize {
        self.draw.object()
    }

    /// Flat location class of the current position.
    pub fn location(&self) -> usize {
        self.location
    }

    /// Joint class of the current position and object.
    pub fn joint_class(&self) -> JointClass {
        self.draw.joint_class(self.location())
    }

    /// Moves to the representative point of flat location class `l` (`origin + c * step`
    /// on each axis).
    pub fn move_to_location(&mut self, l: usize) -> abp_hw::Result<Position> {
        let grid = self.draw.index().space().location();
        if l >= grid.len() {
            return Err(HwError::Core(abp_core::CoreError::IndexOutOfRange {
                what: "location".into(),
                index: l,
                count: grid.len(),
            }));
        }
        let mut target = self.position;
        for (a, (v, ax)) in target.as_mm_mut().iter_mut().zip(grid.axes()).enumerate() {
            *v = ax.value(grid.coord(l, a));
        }
        self.move_to(&target)
    }

    /// Draws a recorded contact of the current class and returns its index in the split.
    pub fn tap_index(&mut self) -> abp_hw::Result<usize> {
        let n = self.joint_class();
        self.draw.draw(n)
    }

    /// The index the next [`tap_index`](Self::tap_index) returns if the tapper
    /// is neither moved, reseeded nor given another object before it, without
    /// drawing (a copy of the generator draws: the stream is unchanged), so a
    /// caller can fetch that contact's data ahead. `None` for a class without
    /// recordings (the tap is then an error).
    pub fn peek_index(&self) -> Option<usize> {
        self.draw.peek(self.joint_class())
    }

    /// Index of the contact the last tap returned.
    pub fn last_index(&self) -> Option<usize> {
        self.draw.last()
    }
}

/// Flat location class of `position` on `grid` (each axis by [`class_on_axis`]).
fn location_of(grid: &LocationGrid, position: &Position) -> usize {
    grid.axes()
        .iter()
        .zip(position.as_mm())
        .enumerate()
        .map(|(a, (ax, &v))| class_on_axis(v, ax.origin, ax.step, ax.classes) * grid.stride(a))
        .sum()
}

impl CartesianTapper for ReplayTapper {
    fn workspace(&self) -> &Workspace {
        &self.workspace
    }

    fn contact_shape(&self) -> ContactShape {
        let set = self.index().set();
        ContactShape {
            samples: set.samples(),
            channels: set.channels(),
        }
    }

    fn position(&self) -> Position {
        self.position
    }

    fn move_to(&mut self, target: &Position) -> abp_hw::Result<Position> {
        self.workspace.check_target(target)?;
        self.position = *target;
        self.location = location_of(self.draw.index().space().location(), &self.position);
        Ok(self.position)
    }

    fn tap(&mut self) -> abp_hw::Result<Contact> {
        let t = self.tap_index()?;
        Ok(self.draw.contact(t))
    }
}
