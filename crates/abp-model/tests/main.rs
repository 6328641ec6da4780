//! The integration tests of abp-model, one binary (`autotests = false`: a new test file is a module here).

mod io;
mod kernel;
mod model;
