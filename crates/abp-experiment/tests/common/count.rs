//! A sweep observer that counts what it is told (planned trials, parts started and
//! skipped, trials done), for the sweep tests.

use std::sync::atomic::{AtomicUsize, Ordering};

use abp_experiment::SweepObserver;

#[derive(Default)]
pub(crate) struct Count {
    pub(crate) planned: AtomicUsize,
    pub(crate) started: AtomicUsize,
    pub(crate) skipped: AtomicUsize,
    pub(crate) trials: AtomicUsize,
}

impl SweepObserver for Count {
    fn planned(&self, configs: usize, trials: usize) {
        self.planned.store(configs * trials, Ordering::SeqCst);
    }
    fn skipped(&self, _: usize, _: &str) {
        self.skipped.fetch_add(1, Ordering::SeqCst);
    }
    fn started(&self, _: usize, _: &str) {
        self.started.fetch_add(1, Ordering::SeqCst);
    }
    fn trial_done(&self) {
        self.trials.fetch_add(1, Ordering::SeqCst);
    }
}
