//! The cuts of a part as the checks measure them: squares and circles, with
//! exact distances to points, segments and each other.
//!
//! # Units
//! mm, handle frame.

use crate::geometry::polygon::point_segment_distance;
use heft_formats::{Part, Point};

/// A cut in the plate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Cut {
    /// Axis-aligned square.
    Square {
        /// Centre, mm.
        center: Point,
        /// Side, mm.
        side: f64,
    },
    /// Circle.
    Circle {
        /// Centre, mm.
        center: Point,
        /// Radius, mm.
        r: f64,
    },
}

impl Cut {
    /// Every cut of a part: squares then sockets.
    pub fn all(part: &Part) -> Vec<Cut> {
        part.holes
            .iter()
            .map(|h| Cut::Square {
                center: h.center_mm,
                side: h.side_mm,
            })
            .chain(part.sockets.iter().map(|s| Cut::Circle {
                center: s.center_mm,
                r: s.diameter_mm / 2.0,
            }))
            .collect()
    }

    /// Centre, mm.
    pub(crate) fn center(&self) -> Point {
        match *self {
            Cut::Square { center, .. } | Cut::Circle { center, .. } => center,
        }
    }

    /// A polygon of the cut (circles by 96 segments, circumscribed).
    pub fn ring(&self) -> Vec<Point> {
        match *self {
            Cut::Square { center: c, side } => {
                let h = side / 2.0;
                vec![
                    [c[0] - h, c[1] - h],
                    [c[0] + h, c[1] - h],
                    [c[0] + h, c[1] + h],
                    [c[0] - h, c[1] + h],
                ]
            }
            Cut::Circle { center: c, r } => {
                let n = 96;
                let rr = r / (std::f64::consts::PI / n as f64).cos();
                (0..n)
                    .map(|i| {
                        let a = std::f64::consts::TAU * i as f64 / n as f64;
                        [c[0] + rr * a.cos(), c[1] + rr * a.sin()]
                    })
                    .collect()
            }
        }
    }

    /// Distance from a point to the cut (0 inside).
    pub(crate) fn distance_to_point(&self, p: Point) -> f64 {
        match *self {
            Cut::Square { center: c, side } => {
                let dx = ((p[0] - c[0]).abs() - side / 2.0).max(0.0);
                let dy = ((p[1] - c[1]).abs() - side / 2.0).max(0.0);
                (dx * dx + dy * dy).sqrt()
            }
            Cut::Circle { center: c, r } => {
                (((p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2)).sqrt() - r).max(0.0)
            }
        }
    }

    /// Distance between two cuts (0 when they touch or overlap).
    pub(crate) fn distance_to(&self, other: &Cut) -> f64 {
        match (*self, *other) {
            (
                Cut::Square {
                    center: a,
                    side: sa,
                },
                Cut::Square {
                    center: b,
                    side: sb,
                },
            ) => {
                let dx = ((a[0] - b[0]).abs() - (sa + sb) / 2.0).max(0.0);
                let dy = ((a[1] - b[1]).abs() - (sa + sb) / 2.0).max(0.0);
                (dx * dx + dy * dy).sqrt()
            }
            (Cut::Circle { center, r }, sq @ Cut::Square { .. })
            | (sq @ Cut::Square { .. }, Cut::Circle { center, r }) => {
                (sq.distance_to_point(center) - r).max(0.0)
            }
            (Cut::Circle { center: a, r: ra }, Cut::Circle { center: b, r: rb }) => {
                (((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt() - ra - rb).max(0.0)
            }
        }
    }

    /// Distance from the cut to the segment `a`–`b`.
    pub(crate) fn distance_to_segment(&self, a: Point, b: Point) -> f64 {
        match *self {
            Cut::Circle { center, r } => (point_segment_distance(center, a, b) - r).max(0.0),
            Cut::Square { .. } => {
                let ring = self.ring();
                let corners = ring.iter().map(|&c| point_segment_distance(c, a, b));
                let ends = [self.distance_to_point(a), self.distance_to_point(b)];
                if crate::geometry::polygon::segment_crosses_open_rect(a, b, self.bbox(), 0.0) {
                    0.0
                } else {
                    corners.chain(ends).fold(f64::INFINITY, f64::min)
                }
            }
        }
    }

    /// Bounding box `[x0, y0, x1, y1]`.
    pub fn bbox(&self) -> [f64; 4] {
        let (c, h) = match *self {
            Cut::Square { center, side } => (center, side / 2.0),
            Cut::Circle { center, r } => (center, r),
        };
        [c[0] - h, c[1] - h, c[0] + h, c[1] + h]
    }
}
