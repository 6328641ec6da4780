//! Terminal progress for sweeps (indicatif) behind the library's observer hooks.

use abp_experiment::SweepObserver;
use indicatif::{ProgressBar, ProgressStyle};

/// A progress bar over every trial of a sweep, with a log line per configuration.
pub(crate) struct Progress {
    bar: ProgressBar,
}

impl Progress {
    pub(crate) fn new() -> Self {
        let bar = ProgressBar::new(0);
        bar.set_style(
            ProgressStyle::with_template(
                "{spinner} [{elapsed_precise}] {bar:40} {pos}/{len} trials ({eta}) {msg}",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        Self { bar }
    }

    pub(crate) fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

impl SweepObserver for Progress {
    fn planned(&self, configs: usize, trials: usize) {
        self.bar.set_length((configs * trials) as u64);
    }

    fn skipped(&self, _index: usize, label: &str) {
        self.bar.println(format!("skip  {label} (already done)"));
    }

    fn started(&self, _index: usize, label: &str) {
        self.bar.set_message(label.to_string());
    }

    fn trial_done(&self) {
        self.bar.inc(1);
    }

    fn finished(&self, _index: usize, label: &str, seconds: f64) {
        self.bar.println(format!("done  {label} in {seconds:.2} s"));
    }
}
