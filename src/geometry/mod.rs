//! Planar geometry in the handle frame: polygons with holes, their area
//! moments by Green's theorem, containment tests, offsets (clipper2).
//!
//! # Units
//! Millimetres throughout; points are `[x_mm, y_mm]` in the handle frame.

pub(crate) mod bands;
pub mod buckets;
pub mod moments;
pub mod offset;
pub mod polygon;

pub use moments::AreaMoments;
pub use polygon::{Point, Polygon, Ring};
