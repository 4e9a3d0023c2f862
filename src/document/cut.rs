//! The cut geometry of a controller, as `design.json` lists it for readers
//! that do not derive it: square holes, sockets and balls. It is derived
//! from the cells by [`super::Controller::cut`]; a file whose lists differ
//! from what its cells give is refused on load.
//!
//! # Units
//! mm, handle frame.

use serde::{Deserialize, Serialize};

/// A square hole as cut.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Hole {
    /// The cell it is in.
    pub cell: usize,
    /// Centre, mm.
    pub center_mm: [f64; 2],
    /// Side, mm.
    pub side_mm: f64,
}

/// A socket as cut (a through hole the ball or nut sits in).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Socket {
    /// The cell it is in.
    pub cell: usize,
    /// Centre, mm.
    pub center_mm: [f64; 2],
    /// Diameter, mm (ball plus clearance; a nut's hexagon across corners).
    pub diameter_mm: f64,
    /// Circle (a ball's, the default) or hexagon (a nut's, flats parallel
    /// to `x`).
    #[serde(default, skip_serializing_if = "heft_formats::SocketShape::is_circle")]
    pub shape: heft_formats::SocketShape,
}

/// A ball, centred on the plate's mid-plane.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Ball {
    /// Number on the assembly sheet, from 1.
    pub number: usize,
    /// The cell it is in.
    pub cell: usize,
    /// Centre, mm.
    pub center_mm: [f64; 2],
    /// Diameter of a ball, or a nut's width across flats, mm.
    pub diameter_mm: f64,
}

/// Every cut of a controller.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CutGeometry {
    /// Square holes, in cell order.
    pub holes: Vec<Hole>,
    /// Ball sockets, in cell order.
    pub sockets: Vec<Socket>,
    /// Balls, in cell order.
    pub balls: Vec<Ball>,
}
