//! The cuts of a part as the checks measure them: squares, circles and a
//! nut's hexagons, with exact distances to points, segments and each other
//! (a hexagon's, and a square's to a hexagon, as convex polygons: 0 when
//! they meet, else the least distance from a corner of one to an edge of
//! the other).
//!
//! # Units
//! mm, handle frame.

use crate::geometry::polygon::{point_segment_distance, segments_intersect};
use heft_formats::{Part, Point, SocketShape};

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
    /// Regular hexagon, flats parallel to `x` (a nut's socket).
    Hexagon {
        /// Centre, mm.
        center: Point,
        /// Radius of its corners, mm.
        r: f64,
    },
}

/// Distance from `p` to the convex CCW `ring` (0 inside).
fn point_to_convex(p: Point, ring: &[Point]) -> f64 {
    let n = ring.len();
    let inside = (0..n).all(|i| {
        let (a, b) = (ring[i], ring[(i + 1) % n]);
        (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]) >= 0.0
    });
    if inside {
        return 0.0;
    }
    (0..n)
        .map(|i| point_segment_distance(p, ring[i], ring[(i + 1) % n]))
        .fold(f64::INFINITY, f64::min)
}

/// Distance from the segment `a`–`b` to the convex CCW `ring` (0 when they
/// meet).
fn segment_to_convex(a: Point, b: Point, ring: &[Point]) -> f64 {
    let n = ring.len();
    let crosses = (0..n).any(|i| segments_intersect(a, b, ring[i], ring[(i + 1) % n]));
    if crosses || point_to_convex(a, ring) == 0.0 {
        return 0.0;
    }
    ring.iter()
        .map(|&c| point_segment_distance(c, a, b))
        .chain([point_to_convex(a, ring), point_to_convex(b, ring)])
        .fold(f64::INFINITY, f64::min)
}

/// Distance between two convex CCW rings (0 when they meet).
fn convex_to_convex(p: &[Point], q: &[Point]) -> f64 {
    let n = p.len();
    (0..n)
        .map(|i| segment_to_convex(p[i], p[(i + 1) % n], q))
        .fold(f64::INFINITY, f64::min)
        .min(point_to_convex(q[0], p))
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
            .chain(part.sockets.iter().map(|s| match s.shape {
                SocketShape::Circle => Cut::Circle {
                    center: s.center_mm,
                    r: s.diameter_mm / 2.0,
                },
                SocketShape::Hexagon => Cut::Hexagon {
                    center: s.center_mm,
                    r: s.diameter_mm / 2.0,
                },
            }))
            .collect()
    }

    /// Centre, mm.
    pub(crate) fn center(&self) -> Point {
        match *self {
            Cut::Square { center, .. }
            | Cut::Circle { center, .. }
            | Cut::Hexagon { center, .. } => center,
        }
    }

    /// A polygon of the cut (circles by 96 segments, circumscribed; a
    /// hexagon its own corners).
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
            Cut::Hexagon { center, r } => heft_formats::Socket {
                center_mm: center,
                diameter_mm: 2.0 * r,
                shape: SocketShape::Hexagon,
            }
            .ring(6),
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
            Cut::Hexagon { .. } => point_to_convex(p, &self.ring()),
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
            (Cut::Circle { center, r }, hex @ Cut::Hexagon { .. })
            | (hex @ Cut::Hexagon { .. }, Cut::Circle { center, r }) => {
                (hex.distance_to_point(center) - r).max(0.0)
            }
            (a, b) => convex_to_convex(&a.ring(), &b.ring()),
        }
    }

    /// Distance from the cut's polygon ([`Cut::ring`]) to the rectangle
    /// `[x0, y0, x1, y1]` (0 when they meet).
    pub(crate) fn distance_to_rect(&self, r: [f64; 4]) -> f64 {
        let rect = [[r[0], r[1]], [r[2], r[1]], [r[2], r[3]], [r[0], r[3]]];
        convex_to_convex(&self.ring(), &rect)
    }

    /// Distance from the cut to the segment `a`–`b`.
    pub(crate) fn distance_to_segment(&self, a: Point, b: Point) -> f64 {
        match *self {
            Cut::Circle { center, r } => (point_segment_distance(center, a, b) - r).max(0.0),
            Cut::Hexagon { .. } => segment_to_convex(a, b, &self.ring()),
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
            Cut::Hexagon { center, r } => {
                let b = [center[0] - r, center[1] - r * 3f64.sqrt() / 2.0];
                return [b[0], b[1], 2.0 * center[0] - b[0], 2.0 * center[1] - b[1]];
            }
        };
        [c[0] - h, c[1] - h, c[0] + h, c[1] + h]
    }
}
