//! What a run shows: SVG figures (plotters), CSV tables and the offline HTML
//! report of each sweep, drawn from the experiments' results types. Nothing
//! here runs an experiment; `crate::sweeps` calls these writers once a sweep's
//! parts are joined.

pub mod dataset;
pub(crate) mod evidence;
pub mod figures;
pub mod hand;
pub mod html;
pub(crate) mod palpation;
pub(crate) mod rl;
pub(crate) mod solid;
