//! The public filter API of abp-filter against what [P000 Eqs. 3-10] promise.
//! One test binary (`autotests = false`), one module per part of the crate.

mod properties;
