//! The integration tests of abp-bandit, one binary (`autotests = false`: a new test file is a module here).

mod conformance;
mod properties;
mod regret;
mod support;
