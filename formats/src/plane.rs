//! Plane geometry of boxes, segments and rings for placing marks and tiles:
//! box separation, point–box, point–segment and segment–box distance
//! (Liang–Barsky clipping for the crossing test), and the even–odd
//! point-in-ring test. The orientation, the point–segment distance and the
//! point-in-ring test are heft's own too (`heft::geometry::polygon`
//! re-exports them).
//!
//! # Units
//! mm; a box is `[x0, y0, x1, y1]`.

use crate::Point;

/// Whether boxes `a` and `b` are at least `gap` apart.
pub(crate) fn apart(a: [f64; 4], b: [f64; 4], gap: f64) -> bool {
    a[2] + gap <= b[0] || b[2] + gap <= a[0] || a[3] + gap <= b[1] || b[3] + gap <= a[1]
}

/// Distance from `p` to the box `b` (0 inside).
pub(crate) fn box_distance(b: [f64; 4], p: Point) -> f64 {
    let dx = (b[0] - p[0]).max(p[0] - b[2]).max(0.0);
    let dy = (b[1] - p[1]).max(p[1] - b[3]).max(0.0);
    dx.hypot(dy)
}

/// Twice the signed area of the triangle `a b c`, mm²: positive when it is
/// counter-clockwise.
pub fn orient(a: Point, b: Point, c: Point) -> f64 {
    (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
}

/// The point of the segment `a`–`b` nearest to `p`.
pub fn nearest_on_segment(p: Point, a: Point, b: Point) -> Point {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let len2 = dx * dx + dy * dy;
    let t = if len2 > 0.0 {
        (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    [a[0] + t * dx, a[1] + t * dy]
}

/// Distance from `p` to the segment `a`–`b`, mm.
pub fn point_segment_distance(p: Point, a: Point, b: Point) -> f64 {
    let q = nearest_on_segment(p, a, b);
    ((q[0] - p[0]).powi(2) + (q[1] - p[1]).powi(2)).sqrt()
}

/// Whether the segment `a`–`b` meets the box `bb` (Liang–Barsky clipping
/// leaves part of it).
pub(crate) fn crosses_box(a: Point, b: Point, bb: [f64; 4]) -> bool {
    let d = [b[0] - a[0], b[1] - a[1]];
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [
        (-d[0], a[0] - bb[0]),
        (d[0], bb[2] - a[0]),
        (-d[1], a[1] - bb[1]),
        (d[1], bb[3] - a[1]),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return false;
            }
        } else if p < 0.0 {
            t0 = t0.max(q / p);
        } else {
            t1 = t1.min(q / p);
        }
    }
    t0 <= t1
}

/// Distance from the segment `a`–`b` to the box `bb` (0 when they meet):
/// for disjoint convex shapes it is reached at an end of one of them.
pub(crate) fn segment_box_distance(a: Point, b: Point, bb: [f64; 4]) -> f64 {
    if crosses_box(a, b, bb) {
        return 0.0;
    }
    let corners = [
        [bb[0], bb[1]],
        [bb[2], bb[1]],
        [bb[2], bb[3]],
        [bb[0], bb[3]],
    ];
    corners
        .iter()
        .map(|&c| point_segment_distance(c, a, b))
        .fold(box_distance(bb, a).min(box_distance(bb, b)), f64::min)
}

/// Whether `p` is strictly inside the ring (even–odd crossing number;
/// points on an edge may fall either way, which the callers allow for).
pub fn point_in_ring(p: Point, ring: &[Point]) -> bool {
    let n = ring.len();
    let mut inside = false;
    let mut j = n.wrapping_sub(1);
    for i in 0..n {
        let (a, b) = (ring[i], ring[j]);
        if (a[1] > p[1]) != (b[1] > p[1]) {
            let x = a[0] + (p[1] - a[1]) * (b[0] - a[0]) / (b[1] - a[1]);
            if p[0] < x {
                inside = !inside;
            }
        }
        j = i;
    }
    inside
}

/// Whether the region inside `ring` meets the box `bb`: an edge crosses the
/// box, or the box lies inside the ring.
pub(crate) fn ring_meets_box(ring: &[Point], bb: [f64; 4]) -> bool {
    let n = ring.len();
    (0..n).any(|i| crosses_box(ring[i], ring[(i + 1) % n], bb))
        || point_in_ring([bb[0], bb[1]], ring)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distances_and_crossings() {
        let bb = [0.0, 0.0, 2.0, 1.0];
        assert_eq!(box_distance(bb, [1.0, 0.5]), 0.0);
        assert!((box_distance(bb, [5.0, 5.0]) - 5.0).abs() < 1e-12);
        assert!(crosses_box([-1.0, 0.5], [3.0, 0.5], bb));
        assert!(!crosses_box([-1.0, 2.0], [3.0, 2.0], bb));
        assert!((segment_box_distance([-1.0, 2.0], [3.0, 2.0], bb) - 1.0).abs() < 1e-12);
        assert!(apart(bb, [3.0, 0.0, 4.0, 1.0], 1.0) && !apart(bb, [3.0, 0.0, 4.0, 1.0], 1.5));
        let tri = [[0.0, 0.0], [10.0, 0.0], [0.0, 10.0]];
        assert!(point_in_ring([1.0, 1.0], &tri) && !point_in_ring([6.0, 6.0], &tri));
        assert!(ring_meets_box(&tri, [1.0, 1.0, 2.0, 2.0]));
        assert!(ring_meets_box(&tri, [-5.0, -5.0, 20.0, 20.0]));
        assert!(!ring_meets_box(&tri, [8.0, 8.0, 9.0, 9.0]));
    }
}
