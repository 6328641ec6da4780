//! Test doubles: a scripted tapper and a scripted hand that replay given contacts
//! in order (cycling), move exactly, and log what they were asked to do.

use abp_core::Contact;

use crate::{
    CartesianTapper, ContactShape, Degrees, HAND_CHANNELS, Hand, HwError, Position, Result,
    Workspace, WristRange,
};

/// One tap a [`ScriptedTapper`] performed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TapRecord {
    /// Where the tap happened.
    pub position: Position,
    /// The object in place at the time.
    pub object: usize,
    /// Index of the scripted contact returned.
    pub script_index: usize,
}

/// A tapper that moves exactly and returns its scripted contacts in order, cycling.
#[derive(Debug, Clone)]
pub struct ScriptedTapper {
    workspace: Workspace,
    shape: ContactShape,
    position: Position,
    script: Vec<Contact>,
    next: usize,
    object: usize,
    log: Vec<TapRecord>,
}

fn check_script(
    script: &[Contact],
    device: &'static str,
    channels: Option<usize>,
) -> Result<ContactShape> {
    let first = script.first().ok_or(HwError::EmptyScript { device })?;
    let shape = ContactShape {
        samples: first.samples(),
        channels: channels.unwrap_or(first.channels()),
    };
    script.iter().try_for_each(|c| shape.check(c))?;
    Ok(shape)
}

impl ScriptedTapper {
    /// A tapper over `workspace` starting at its centre; `script` must be non-empty,
    /// all contacts of one shape.
    pub fn new(workspace: Workspace, script: Vec<Contact>) -> Result<Self> {
        let shape = check_script(&script, "tapper", None)?;
        Ok(Self {
            position: workspace.centre(),
            workspace,
            shape,
            script,
            next: 0,
            object: 0,
            log: Vec::new(),
        })
    }

    /// Puts object `object` under the fingertip (recorded in the tap log).
    pub fn set_object(&mut self, object: usize) {
        self.object = object;
    }

    /// The object in place.
    pub fn object(&self) -> usize {
        self.object
    }

    /// Every tap so far, in order.
    pub fn log(&self) -> &[TapRecord] {
        &self.log
    }
}

impl CartesianTapper for ScriptedTapper {
    fn workspace(&self) -> &Workspace {
        &self.workspace
    }

    fn contact_shape(&self) -> ContactShape {
        self.shape
    }

    fn position(&self) -> Position {
        self.position
    }

    fn move_to(&mut self, target: &Position) -> Result<Position> {
        self.workspace.check_target(target)?;
        self.position = *target;
        Ok(self.position)
    }

    fn tap(&mut self) -> Result<Contact> {
        let i = self.next;
        self.next = (self.next + 1) % self.script.len();
        self.log.push(TapRecord {
            position: self.position,
            object: self.object,
            script_index: i,
        });
        Ok(self.script[i].clone())
    }
}

/// One grasp a [`ScriptedHand`] performed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GraspRecord {
    /// Wrist orientation at the grasp.
    pub orientation: Degrees,
    /// The object in place at the time.
    pub object: usize,
    /// Index of the scripted contact returned.
    pub script_index: usize,
}

/// A hand that rotates exactly and returns its scripted `samples x 5` contacts in order, cycling.
#[derive(Debug, Clone)]
pub struct ScriptedHand {
    wrist: WristRange,
    shape: ContactShape,
    orientation: Degrees,
    script: Vec<Contact>,
    next: usize,
    object: usize,
    closed: bool,
    log: Vec<GraspRecord>,
}

impl ScriptedHand {
    /// A hand with wrist range `wrist`, starting at its minimum; `script` must be
    /// non-empty, all `samples x 5`.
    pub fn new(wrist: WristRange, script: Vec<Contact>) -> Result<Self> {
        let shape = check_script(&script, "hand", Some(HAND_CHANNELS))?;
        Ok(Self {
            orientation: wrist.min,
            wrist,
            shape,
            script,
            next: 0,
            object: 0,
            closed: false,
            log: Vec::new(),
        })
    }

    /// Puts object `object` in the hand (recorded in the grasp log).
    pub fn set_object(&mut self, object: usize) {
        self.object = object;
    }

    /// Whether the fingers are closed.
    pub fn is_closed(&self) -> bool {
        self.closed
    }

    /// Every grasp so far, in order.
    pub fn log(&self) -> &[GraspRecord] {
        &self.log
    }
}

impl Hand for ScriptedHand {
    fn wrist_range(&self) -> WristRange {
        self.wrist
    }

    fn contact_shape(&self) -> ContactShape {
        self.shape
    }

    fn orientation(&self) -> Degrees {
        self.orientation
    }

    fn rotate_wrist(&mut self, to: Degrees) -> Result<Degrees> {
        self.wrist.check_target(to)?;
        self.orientation = to;
        Ok(to)
    }

    fn close_until_contact(&mut self) -> Result<Contact> {
        let i = self.next;
        self.next = (self.next + 1) % self.script.len();
        self.closed = true;
        self.log.push(GraspRecord {
            orientation: self.orientation,
            object: self.object,
            script_index: i,
        });
        Ok(self.script[i].clone())
    }

    fn open(&mut self) -> Result<()> {
        self.closed = false;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{AxisRange, Millimetres};

    #[test]
    fn scripts_cycle_and_are_checked() {
        let ws = Workspace::new(vec![
            AxisRange::new("x", Millimetres(0.0), Millimetres(1.0)).unwrap(),
        ])
        .unwrap();
        let a = Contact::new(1, 2, vec![1.0, 2.0]).unwrap();
        let b = Contact::new(1, 2, vec![3.0, 4.0]).unwrap();
        let mut t = ScriptedTapper::new(ws.clone(), vec![a.clone(), b.clone()]).unwrap();
        assert_eq!(t.tap().unwrap(), a);
        assert_eq!(t.tap().unwrap(), b);
        assert_eq!(t.tap().unwrap(), a);
        assert_eq!(t.log()[2].script_index, 0);
        assert!(ScriptedTapper::new(ws.clone(), vec![]).is_err());
        let c = Contact::new(2, 1, vec![1.0, 2.0]).unwrap();
        assert!(ScriptedTapper::new(ws, vec![a.clone(), c]).is_err());
        let wrist = WristRange::new(Degrees(0.0), Degrees(348.0)).unwrap();
        assert!(ScriptedHand::new(wrist, vec![a]).is_err());
        let g = Contact::new(1, 5, vec![0.0; 5]).unwrap();
        let mut h = ScriptedHand::new(wrist, vec![g]).unwrap();
        h.rotate_wrist(Degrees(12.0)).unwrap();
        h.close_until_contact().unwrap();
        assert!(h.is_closed());
        assert_eq!(h.log()[0].orientation, Degrees(12.0));
    }
}
