//! The integration tests of abp-data, one binary (`autotests = false`: a new test file is a module here).

mod common;
mod inspect;
mod round_trip;
mod validation;
