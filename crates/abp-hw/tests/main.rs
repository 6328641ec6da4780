//! The integration tests of abp-hw, one binary (`autotests = false`: a new test file is a module here).

mod conformance_catches;
mod conformance_doubles;
