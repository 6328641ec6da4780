//! The readable text form of an [`InspectReport`].

use std::fmt;

use abp_core::ClassSpace;

use crate::validate::describe;
use crate::{ChannelStats, InspectReport, SplitReport};

/// Empty classes named at most per split.
const MAX_EMPTY_LISTED: usize = 20;

impl fmt::Display for InspectReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "dataset {}", self.dir.display())?;
        if let Some(m) = &self.manifest {
            writeln!(f, "  name: {}", m.name)?;
            for (key, value) in [
                ("description", &m.description),
                ("sensor", &m.sensor),
                ("provenance", &m.provenance),
            ] {
                if let Some(v) = value {
                    writeln!(f, "  {key}: {v}")?;
                }
            }
            writeln!(
                f,
                "  contacts: {} samples x {} channels at {} Hz",
                m.samples, m.channels, m.sample_rate_hz
            )?;
        }
        if let Some(sum) = &self.checksum {
            writeln!(f, "  checksum: {sum}")?;
        }
        if let Some(space) = &self.space {
            write_space(f, space)?;
        }
        for split in &self.splits {
            write_split(f, split, self.space.as_ref())?;
        }
        if self.is_ok() {
            writeln!(f, "OK: no problems found")
        } else {
            writeln!(f, "{} problem(s):", self.problem_count())?;
            for p in &self.problems {
                writeln!(f, "  - {p}")?;
            }
            if self.problems_not_listed > 0 {
                writeln!(f, "  ... and {} more not listed", self.problems_not_listed)?;
            }
            Ok(())
        }
    }
}

fn write_space(f: &mut fmt::Formatter<'_>, space: &ClassSpace) -> fmt::Result {
    writeln!(
        f,
        "  classes: {} joint = {} location(s) x {} identit{}",
        space.len(),
        space.n_loc(),
        space.n_id(),
        if space.n_id() == 1 { "y" } else { "ies" }
    )?;
    if space.location().n_axes() == 0 {
        writeln!(f, "    location: none (pure identity task)")?;
    }
    for axis in space.location().axes() {
        writeln!(
            f,
            "    axis {}: {} classes, origin {} {unit}, step {} {unit}",
            axis.name,
            axis.classes,
            axis.origin,
            axis.step,
            unit = axis.unit
        )?;
    }
    let id = space.identity();
    let labels: Vec<String> = id.labels.iter().map(|l| format!("{l:?}")).collect();
    write!(f, "    identity {}: {}", id.name, labels.join(", "))?;
    if let Some(values) = &id.values {
        let values: Vec<String> = values.iter().map(f64::to_string).collect();
        write!(f, " (values {}", values.join(", "))?;
        if let Some(unit) = &id.unit {
            write!(f, " {unit}")?;
        }
        write!(f, ")")?;
    }
    writeln!(f)
}

fn write_split(
    f: &mut fmt::Formatter<'_>,
    s: &SplitReport,
    space: Option<&ClassSpace>,
) -> fmt::Result {
    let or_unknown = |v: &Option<String>| v.clone().unwrap_or_else(|| "unreadable".into());
    match s.n_taps {
        Some(n) => write!(f, "  {}: {n} taps", s.split)?,
        None => write!(f, "  {}: taps unreadable", s.split)?,
    }
    writeln!(
        f,
        " (taps dtype {}, labels dtype {})",
        or_unknown(&s.taps_dtype),
        or_unknown(&s.labels_dtype)
    )?;
    if let Some(c) = s.count_stats() {
        writeln!(
            f,
            "    taps per class: min {}, max {}, mean {:.2}",
            c.min, c.max, c.mean
        )?;
        let empty = s.empty_classes();
        if empty.is_empty() {
            writeln!(f, "    classes with zero taps: none")?;
        } else if let Some(space) = space {
            writeln!(f, "    classes with zero taps ({}):", empty.len())?;
            for &n in empty.iter().take(MAX_EMPTY_LISTED) {
                let (location, identity) = describe(space, n);
                let sep = if location.is_empty() { "" } else { "; " };
                writeln!(
                    f,
                    "      {n:>6}: {location}{sep}{} {identity}",
                    space.identity().name,
                    n = n.0
                )?;
            }
            if empty.len() > MAX_EMPTY_LISTED {
                writeln!(f, "      ... and {} more", empty.len() - MAX_EMPTY_LISTED)?;
            }
        }
    }
    if !s.channels.is_empty() {
        writeln!(f, "    value range per channel (finite values):")?;
        for (k, c) in s.channels.iter().enumerate() {
            write_channel(f, k, c)?;
        }
    }
    if s.non_finite > 0 {
        writeln!(f, "    non-finite values: {}", s.non_finite)?;
    }
    Ok(())
}

fn write_channel(f: &mut fmt::Formatter<'_>, k: usize, c: &ChannelStats) -> fmt::Result {
    if c.count == 0 {
        writeln!(f, "      ch {k:>3}: no finite values")
    } else {
        writeln!(
            f,
            "      ch {k:>3}: min {:>12.6}  max {:>12.6}  mean {:>12.6}",
            c.min, c.max, c.mean
        )
    }
}
