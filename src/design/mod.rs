//! The design core: from a target shape and an outline to an optimized layout (turned into a
//! [`crate::document::Design`] by the document layer),
//! Fujinawa et al. 2017, Sec. 5.3–5.5 — the grid, the cost (Eq. 3–7),
//! weight placement (5.5.2), inner carving (5.5.3) and the reachable ranges.

pub mod cells;
pub mod cost;
pub(crate) mod curvature;
pub(crate) mod dual_qp;
pub mod feature_hull;
pub mod grid;
pub(crate) mod layout;
pub(crate) mod lightest;
pub(crate) mod packing;
pub mod pipeline;
pub(crate) mod problem;
pub(crate) mod qp;
pub mod request;
pub mod session;
pub(crate) mod simplicial;
pub(crate) mod solver;
pub mod space;
pub(crate) mod stages;
pub(crate) mod starts;
#[cfg(test)]
pub(crate) mod testing;
pub mod webs;
pub(crate) mod what_it_takes;

pub use crate::outline::Symmetry;
pub use pipeline::run;
pub use request::{
    DesignObjective, DesignOptions, DesignRequest, Optimized, Rounding, StageTimings, StartOutcome,
};
pub use stages::reach::REGION_DIRECTIONS;
pub use what_it_takes::what_it_takes;
