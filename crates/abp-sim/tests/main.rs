//! The integration tests of abp-sim, one binary (`autotests = false`: a new test file is a module here).

mod calibration;
mod conformance;
mod physics;
mod recipe;
mod replay;
