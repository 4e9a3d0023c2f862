//! The stages of the design, in the order the pipeline runs them: weight
//! placement (Sec. 5.5.2), inner carving (Sec. 5.5.3), the flip refinement
//! with carving in the loop, and the reachable ranges. Each reads the
//! [`super::problem::StageInput`]; only the refinement calls another stage
//! (the carving it re-solves).

pub mod carving;
pub mod placement;
pub mod reach;
pub mod refine;
