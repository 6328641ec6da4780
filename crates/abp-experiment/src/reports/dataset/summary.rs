//! The returned [`DatasetReport`]: its terminal summary (`Display`) and the
//! `dataset_report.html` page that shows the figures.

use std::fmt::{self, Write as _};
use std::path::PathBuf;

use abp_core::ClassSpace;
use abp_data::Manifest;

use super::accuracy::{Accuracy, Tally};
use super::plots::first_two_axes;
use super::{TapSummary, pretty};
use crate::reports::html::Report;

/// What [`write_dataset_report`](super::write_dataset_report) found and wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct DatasetReport {
    /// The dataset folder.
    pub dataset_dir: PathBuf,
    /// The output folder.
    pub out_dir: PathBuf,
    /// The dataset's manifest.
    pub manifest: Manifest,
    /// Its class space.
    pub space: ClassSpace,
    /// Training taps.
    pub train_taps: usize,
    /// Test taps.
    pub test_taps: usize,
    /// Identity of the sweep figure.
    pub identity: usize,
    /// Per-tap value plotted in the sweep figures.
    pub summary: TapSummary,
    /// Location axis whose changes are ticked in the tap overview, if any changes.
    pub tick_axis: Option<usize>,
    /// Single-contact accuracy (`None` when the test split is empty).
    pub accuracy: Option<Accuracy>,
    /// Every file written, the HTML page last.
    pub files: Vec<PathBuf>,
}

fn pct(v: Option<f64>) -> String {
    v.map_or_else(|| "-".into(), |v| format!("{:.1}%", 100.0 * v))
}

fn num(v: Option<f64>) -> String {
    v.map_or_else(|| "-".into(), |v| format!("{v:.3}"))
}

impl DatasetReport {
    fn shape(&self) -> String {
        let m = &self.manifest;
        let axes: Vec<String> = self
            .space
            .location()
            .axes()
            .iter()
            .map(|a| format!("{}: {} x {} {}", a.name, a.classes, pretty(a.step), a.unit))
            .collect();
        let loc = if axes.is_empty() {
            "no location axes".to_string()
        } else {
            format!("{} locations ({})", self.space.n_loc(), axes.join(", "))
        };
        format!(
            "{} channels x {} samples at {} Hz; {} identities ({}) x {loc} = {} joint classes; {} train + {} test taps",
            m.channels,
            m.samples,
            m.sample_rate_hz,
            self.space.n_id(),
            self.space.identity().name,
            self.space.len(),
            self.train_taps,
            self.test_taps
        )
    }

    fn identity_unit(&self) -> String {
        match (
            &self.space.identity().unit,
            self.space.identity().has_values(),
        ) {
            (Some(u), true) => format!(" {u}"),
            _ => String::new(),
        }
    }

    /// Describes location class `l`, e.g. `x = 3 mm, y = 0.8 mm`.
    fn location(&self, l: usize) -> String {
        let grid = self.space.location();
        grid.axes()
            .iter()
            .enumerate()
            .map(|(a, axis)| {
                format!(
                    "{} = {} {}",
                    axis.name,
                    pretty(axis.value(grid.coord(l, a))),
                    axis.unit
                )
            })
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// Summary lines of the accuracy: `(what, single contact, chance)`.
    fn accuracy_rows(&self, acc: &Accuracy) -> Vec<[String; 3]> {
        let o = &acc.overall;
        let ch = &acc.chance;
        let mut rows = vec![[
            "identity accuracy".to_string(),
            pct(o.identity_accuracy()),
            pct(Some(ch.identity_accuracy)),
        ]];
        if self.space.identity().has_values() {
            let unit = self.identity_unit();
            rows.push([
                format!("{} mean |error|", self.space.identity().name),
                format!("{}{unit}", num(o.identity_error())),
                format!("{}{unit}", num(Some(ch.identity_error))),
            ]);
        }
        if self.space.location().n_axes() > 0 {
            rows.push([
                "location class accuracy".into(),
                pct(o.location_accuracy()),
                pct(Some(ch.location_accuracy)),
            ]);
        }
        for (a, axis) in self.space.location().axes().iter().enumerate() {
            rows.push([
                format!("{} mean |error|", axis.name),
                format!("{} {}", num(o.location_mae(a)), axis.unit),
                format!("{} {}", num(Some(ch.location_mae[a])), axis.unit),
            ]);
        }
        rows
    }

    /// Worst and best location by identity accuracy (more than one location class only).
    fn extremes(&self, acc: &Accuracy) -> Option<(usize, usize)> {
        if acc.per_location.len() < 2 {
            return None;
        }
        let scored = || {
            acc.per_location
                .iter()
                .enumerate()
                .filter_map(|(l, t)| t.identity_accuracy().map(|a| (l, a)))
        };
        let worst = scored().min_by(|a, b| a.1.total_cmp(&b.1))?;
        let best = scored().max_by(|a, b| a.1.total_cmp(&b.1))?;
        Some((worst.0, best.0))
    }

    fn model_text(acc: &Accuracy) -> String {
        format!(
            "histogram model: {} bins, epsilon {}, {:?} bin range; maximum-likelihood joint class of each test tap",
            acc.model.bins(),
            acc.model.epsilon(),
            acc.model.range()
        )
    }

    fn file_name(&self, name: &str) -> Option<String> {
        self.files
            .iter()
            .filter_map(|p| p.file_name())
            .map(|n| n.to_string_lossy().into_owned())
            .find(|n| n == name)
    }

    /// The `dataset_report.html` page (figures are the sibling SVG files).
    pub fn html(&self) -> String {
        let m = &self.manifest;
        let mut intro = vec![format!("Folder {}.", self.dataset_dir.display())];
        for (what, text) in [
            ("", &m.description),
            ("Sensor: ", &m.sensor),
            ("Provenance: ", &m.provenance),
        ] {
            if let Some(text) = text {
                intro.push(format!("{what}{text}"));
            }
        }
        let mut r = Report::new(&format!("Dataset {}", m.name), &intro.join(" "));
        r.paragraph(&self.shape());
        let summary = self.summary.name();
        if let Some(f) = self.file_name(super::SWEEP_SVG) {
            r.heading("Sweep (as paper 000 Fig. 3)");
            r.figure(
                &f,
                &format!(
                    "(A) {summary} value of each channel per training tap of {} {} along the first location axis, at the lowest class of the other axes; (B-D) single taps at the start, middle and end of the sweep.",
                    self.space.identity().name,
                    self.space.identity().labels[self.identity]
                ),
            );
        }
        if let Some(f) = self.file_name(super::TAPS_SVG) {
            r.heading("All training taps (as paper 000 Fig. 4)");
            let ticks = match self.tick_axis {
                Some(a) => format!(
                    " Vertical lines mark where {} changes.",
                    self.space.location().axes()[a].name
                ),
                None => String::new(),
            };
            r.figure(&f, &format!("One panel per identity: the {summary} value of each channel per training tap, in recording order.{ticks} Channel colours as in the sweep figure."));
        }
        r.heading("Single-contact classification");
        match &self.accuracy {
            None => r.paragraph("The test split is empty: no accuracy."),
            Some(acc) => {
                r.paragraph(&format!(
                    "{} test taps; {}. Chance: a uniform random guess of the joint class.",
                    acc.overall.taps,
                    Self::model_text(acc)
                ));
                let header = ["measure", "single contact", "chance"]
                    .map(String::from)
                    .to_vec();
                let rows: Vec<Vec<String>> =
                    self.accuracy_rows(acc).into_iter().map(Vec::from).collect();
                r.table(&header, &rows);
                if let Some((worst, best)) = self.extremes(acc) {
                    let t = &acc.per_location;
                    r.paragraph(&format!(
                        "Identity accuracy is lowest at {} ({}, {} taps) and highest at {} ({}, {} taps).",
                        self.location(worst),
                        pct(t[worst].identity_accuracy()),
                        t[worst].taps,
                        self.location(best),
                        pct(t[best].identity_accuracy()),
                        t[best].taps
                    ));
                }
                if let Some(f) = self.file_name(super::ACCURACY_SVG) {
                    let what = if self.space.location().n_axes() == 1 {
                        "Per location class (grey: chance)."
                    } else {
                        "Per cell of the first two location axes (summed over any others); light is small error. Cells without test taps are black."
                    };
                    r.figure(&f, &format!("Single-contact accuracy. {what}"));
                }
                self.grid_table(&mut r, acc);
                self.confusion_table(&mut r, acc);
                r.paragraph(&format!("Per location class: {}.", super::ACCURACY_CSV));
            }
        }
        r.html()
    }

    /// Identity accuracy over the first two axes (rows: second axis), when small.
    fn grid_table(&self, r: &mut Report, acc: &Accuracy) {
        let axes = self.space.location().axes();
        if axes.len() < 2 || axes[0].classes > 40 || axes[1].classes > 40 {
            return;
        }
        let cells = first_two_axes(&self.space, &acc.per_location);
        let (a0, a1) = (&axes[0], &axes[1]);
        let mut header = vec![format!("{} \\ {} ({})", a1.name, a0.name, a0.unit)];
        header.extend((0..a0.classes).map(|c| pretty(a0.value(c))));
        let rows: Vec<Vec<String>> = (0..a1.classes)
            .map(|c1| {
                let mut row = vec![format!("{} {}", pretty(a1.value(c1)), a1.unit)];
                row.extend((0..a0.classes).map(|c0| {
                    let t: &Tally = &cells[c0 * a1.classes + c1];
                    t.identity_accuracy()
                        .map_or_else(|| "-".into(), |v| format!("{:.0}", 100.0 * v))
                }));
                row
            })
            .collect();
        r.paragraph("Identity accuracy (%) per cell:");
        r.table(&header, &rows);
    }

    /// Identity confusion counts (rows: truth), when there are at most 30 identities.
    fn confusion_table(&self, r: &mut Report, acc: &Accuracy) {
        let labels = &self.space.identity().labels;
        let n = labels.len();
        if !(2..=30).contains(&n) {
            return;
        }
        let mut header = vec!["true \\ decided".to_string()];
        header.extend(labels.iter().cloned());
        let rows: Vec<Vec<String>> = (0..n)
            .map(|i| {
                std::iter::once(labels[i].clone())
                    .chain((0..n).map(|j| acc.confusion[i * n + j].to_string()))
                    .collect()
            })
            .collect();
        r.paragraph("Identity confusion (test taps):");
        r.table(&header, &rows);
    }
}

impl fmt::Display for DatasetReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "dataset `{}` ({}): {}",
            self.manifest.name,
            self.dataset_dir.display(),
            self.shape()
        )?;
        match &self.accuracy {
            None => writeln!(f, "no test taps: no single-contact accuracy")?,
            Some(acc) => {
                writeln!(
                    f,
                    "single-contact accuracy on {} test taps ({}):",
                    acc.overall.taps,
                    Self::model_text(acc)
                )?;
                for [what, value, chance] in self.accuracy_rows(acc) {
                    writeln!(f, "  {what}: {value} (chance {chance})")?;
                }
                if let Some((worst, best)) = self.extremes(acc) {
                    let t = &acc.per_location;
                    writeln!(
                        f,
                        "  identity accuracy lowest at {} ({}), highest at {} ({})",
                        self.location(worst),
                        pct(t[worst].identity_accuracy()),
                        self.location(best),
                        pct(t[best].identity_accuracy())
                    )?;
                }
            }
        }
        let mut files = String::new();
        for (k, p) in self.files.iter().enumerate() {
            let _ = write!(files, "{}{}", if k == 0 { "" } else { ", " }, p.display());
        }
        write!(f, "wrote {files}")
    }
}
