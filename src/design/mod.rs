//! The design core: from a target shape and an outline to a [`Design`],
//! Fujinawa et al. 2017, Sec. 5.3–5.5 — the grid, the cost (Eq. 3–7),
//! weight placement (5.5.2), inner carving (5.5.3) and the reachable ranges.

pub mod carving;
pub mod cells;
pub mod cost;
pub mod document;
pub mod grid;
pub mod pipeline;
pub mod placement;
pub mod reach;
pub mod refine;
pub mod solver;
pub mod space;
pub mod webs;

pub use document::Design;
pub use pipeline::{run, DesignOptions, DesignRequest, DesignRun, Rounding, StageTimings};
