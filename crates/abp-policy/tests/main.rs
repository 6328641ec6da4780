//! The integration tests of abp-policy, one binary (`autotests = false`: a new test file is a module here).

mod exploration;
mod info_gain;
mod info_gain_confirmed;
mod info_gain_reliable;
mod info_gain_robust;
mod policies;
mod trusted;
