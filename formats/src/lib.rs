//! heft-formats: the neutral fabrication model of a controller plate.
//!
//! A [`Part`] is what a laser cutter or a printer needs and nothing more: the
//! outline, the square holes, the circular ball sockets, the balls, the
//! thickness, the names of the material and the weight, and labels. It knows
//! nothing of perception or optimization; the heft crate builds it from a
//! design.
//!
//! # Units
//! Millimetres, in the handle frame of heft's ARCHITECTURE.md (origin at the
//! handle's centre on the mid-plane, `y` toward the tip, `z` normal).

#![warn(missing_docs)]

use serde::{Deserialize, Serialize};

/// A point `[x_mm, y_mm]`.
pub type Point = [f64; 2];

/// A square hole, axis-aligned.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SquareHole {
    /// Centre, mm.
    pub center_mm: Point,
    /// Side, mm.
    pub side_mm: f64,
}

/// A circular through hole that holds a ball.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Socket {
    /// Centre, mm.
    pub center_mm: Point,
    /// Diameter, mm.
    pub diameter_mm: f64,
}

/// A ball pressed into a socket, centred on the mid-plane.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Ball {
    /// Number on the assembly sheet, from 1.
    pub number: usize,
    /// Centre, mm.
    pub center_mm: Point,
    /// Diameter, mm.
    pub diameter_mm: f64,
}

/// A flat part to cut or print.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Part {
    /// Outer boundary, counter-clockwise, mm.
    pub outline: Vec<Point>,
    /// Square holes.
    pub holes: Vec<SquareHole>,
    /// Ball sockets.
    pub sockets: Vec<Socket>,
    /// Balls.
    pub balls: Vec<Ball>,
    /// Plate thickness, mm.
    pub thickness_mm: f64,
    /// Plate material name.
    pub material: String,
    /// Ball weight name.
    pub weight: String,
    /// Free labels (title, target, date) for the writers to print.
    pub labels: Vec<String>,
}

impl Part {
    /// Outline area minus holes and sockets, mm² (shoelace formula; the
    /// holes and sockets lie inside the outline and apart).
    pub fn net_area_mm2(&self) -> f64 {
        let n = self.outline.len();
        let outer: f64 = (0..n)
            .map(|i| {
                let (a, b) = (self.outline[i], self.outline[(i + 1) % n]);
                a[0] * b[1] - b[0] * a[1]
            })
            .sum::<f64>()
            .abs()
            / 2.0;
        let holes: f64 = self.holes.iter().map(|h| h.side_mm * h.side_mm).sum();
        let sockets: f64 = self
            .sockets
            .iter()
            .map(|s| std::f64::consts::PI * s.diameter_mm * s.diameter_mm / 4.0)
            .sum();
        outer - holes - sockets
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn net_area_subtracts_holes_and_sockets() {
        let part = Part {
            outline: vec![[0.0, 0.0], [100.0, 0.0], [100.0, 50.0], [0.0, 50.0]],
            holes: vec![SquareHole {
                center_mm: [20.0, 20.0],
                side_mm: 9.0,
            }],
            sockets: vec![Socket {
                center_mm: [60.0, 20.0],
                diameter_mm: 2.0,
            }],
            balls: vec![],
            thickness_mm: 5.5,
            material: "mdf-5.5".into(),
            weight: "lead-9".into(),
            labels: vec![],
        };
        assert!((part.net_area_mm2() - (5000.0 - 81.0 - std::f64::consts::PI)).abs() < 1e-9);
    }
}
