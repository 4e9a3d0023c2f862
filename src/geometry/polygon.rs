//! Polygons with holes and the predicates the grid and the checks need:
//! point in ring (crossing number), segment–rectangle intersection
//! (Liang–Barsky clipping), simplicity (pairwise edge intersection). The
//! orientation, the point-in-ring test and the point–segment distance are
//! the writers' own ([`heft_formats::plane`]), one copy for the part's
//! marks, its mesh and heft's checks.
//!
//! # Units
//! Millimetres in the handle frame.

use heft_formats::plane::nearest_on_segment;
pub(crate) use heft_formats::plane::{orient, point_in_ring, point_segment_distance};

/// A point `[x_mm, y_mm]`.
pub type Point = [f64; 2];

/// A closed ring of points; the last point is joined to the first (not repeated).
pub type Ring = Vec<Point>;

/// A polygon: one outer ring and any number of holes.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Polygon {
    /// The outer boundary.
    pub outer: Ring,
    /// Holes, each inside `outer` and disjoint from each other.
    pub holes: Vec<Ring>,
}

/// Axis-aligned bounding box `[x_min, y_min, x_max, y_max]` in mm.
pub type Bbox = [f64; 4];

/// The CCW ring of the rectangle `[x0, x1] × [y0, y1]`.
pub(crate) fn rectangle_ring(x0: f64, y0: f64, x1: f64, y1: f64) -> Ring {
    vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]]
}

/// The CCW ring of a handle `handle_w × handle_l` centred on the origin
/// under a plate `width_mm` wide reaching `length_mm` along `+y` (the
/// reference plates of the prior and the kit's blanks).
pub(crate) fn handle_plate_ring(
    handle_w: f64,
    handle_l: f64,
    length_mm: f64,
    width_mm: f64,
) -> Ring {
    let (hw, hl, w) = (handle_w / 2.0, handle_l / 2.0, width_mm / 2.0);
    vec![
        [-hw, -hl],
        [hw, -hl],
        [hw, hl],
        [w, hl],
        [w, length_mm],
        [-w, length_mm],
        [-w, hl],
        [-hw, hl],
    ]
}

#[cfg(test)]
/// A CCW regular polygon with `n` vertices on the circle (for tests and drawings).
pub(crate) fn circle_ring(center: Point, radius_mm: f64, n: usize) -> Ring {
    (0..n)
        .map(|i| {
            let t = std::f64::consts::TAU * i as f64 / n as f64;
            [
                center[0] + radius_mm * t.cos(),
                center[1] + radius_mm * t.sin(),
            ]
        })
        .collect()
}

/// Twice the signed area (positive when counter-clockwise).
pub(crate) fn signed_area2(ring: &[Point]) -> f64 {
    let n = ring.len();
    (0..n)
        .map(|i| {
            let [x0, y0] = ring[i];
            let [x1, y1] = ring[(i + 1) % n];
            x0 * y1 - x1 * y0
        })
        .sum()
}

/// The ring in counter-clockwise order.
pub(crate) fn ccw(mut ring: Ring) -> Ring {
    if signed_area2(&ring) < 0.0 {
        ring.reverse();
    }
    ring
}

/// Bounding box of a ring; `None` when it is empty.
pub fn bbox(ring: &[Point]) -> Option<Bbox> {
    let first = ring.first()?;
    Some(ring.iter().fold(
        [first[0], first[1], first[0], first[1]],
        |[x0, y0, x1, y1], p| [x0.min(p[0]), y0.min(p[1]), x1.max(p[0]), y1.max(p[1])],
    ))
}

/// Whether the segment `a`–`b` passes through the open rectangle `r`
/// (Liang–Barsky clipping against the box shrunk by `eps`).
pub(crate) fn segment_crosses_open_rect(a: Point, b: Point, r: Bbox, eps: f64) -> bool {
    let (x0, y0, x1, y1) = (r[0] + eps, r[1] + eps, r[2] - eps, r[3] - eps);
    if x0 >= x1 || y0 >= y1 {
        return false;
    }
    let d = [b[0] - a[0], b[1] - a[1]];
    let mut t0: f64 = 0.0;
    let mut t1: f64 = 1.0;
    for (p, q) in [
        (-d[0], a[0] - x0),
        (d[0], x1 - a[0]),
        (-d[1], a[1] - y0),
        (d[1], y1 - a[1]),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return false;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
            if t0 > t1 {
                return false;
            }
        }
    }
    true
}

/// Whether the closed rectangle `r` lies inside the region bounded by
/// `rings` (even–odd rule: an outer ring and the holes of the region), with
/// no boundary passing through its interior.
pub(crate) fn rect_inside_region(r: Bbox, rings: &[Ring]) -> bool {
    let center = [(r[0] + r[2]) / 2.0, (r[1] + r[3]) / 2.0];
    let inside = rings
        .iter()
        .filter(|ring| point_in_ring(center, ring))
        .count()
        % 2
        == 1;
    inside
        && !rings.iter().any(|ring| {
            (0..ring.len())
                .any(|i| segment_crosses_open_rect(ring[i], ring[(i + 1) % ring.len()], r, 1e-9))
        })
}

/// Whether two closed rectangles overlap with positive area.
pub(crate) fn rects_overlap(a: Bbox, b: Bbox) -> bool {
    a[0] < b[2] && b[0] < a[2] && a[1] < b[3] && b[1] < a[3]
}

/// Whether segments `a`–`b` and `c`–`d` intersect (touching counts).
pub(crate) fn segments_intersect(a: Point, b: Point, c: Point, d: Point) -> bool {
    let (o1, o2, o3, o4) = (
        orient(a, b, c),
        orient(a, b, d),
        orient(c, d, a),
        orient(c, d, b),
    );
    if ((o1 > 0.0 && o2 < 0.0) || (o1 < 0.0 && o2 > 0.0))
        && ((o3 > 0.0 && o4 < 0.0) || (o3 < 0.0 && o4 > 0.0))
    {
        return true;
    }
    let on = |p: Point, q: Point, r: Point, o: f64| {
        o == 0.0
            && r[0] >= p[0].min(q[0])
            && r[0] <= p[0].max(q[0])
            && r[1] >= p[1].min(q[1])
            && r[1] <= p[1].max(q[1])
    };
    on(a, b, c, o1) || on(a, b, d, o2) || on(c, d, a, o3) || on(c, d, b, o4)
}

/// The first pair of non-adjacent edges `(i, j)` of the ring that intersect,
/// or `None` when the ring is simple. Edge `i` joins vertex `i` to `i + 1`.
pub(crate) fn first_self_intersection(ring: &[Point]) -> Option<(usize, usize)> {
    let n = ring.len();
    for i in 0..n {
        let (a, b) = (ring[i], ring[(i + 1) % n]);
        for j in (i + 1)..n {
            if j == i + 1 || (i == 0 && j == n - 1) {
                continue;
            }
            if segments_intersect(a, b, ring[j], ring[(j + 1) % n]) {
                return Some((i, j));
            }
        }
    }
    None
}

/// The point of the closed ring's boundary nearest to `p` and its distance;
/// `None` for an empty ring.
pub(crate) fn nearest_on_ring(p: Point, ring: &[Point]) -> Option<(Point, f64)> {
    (0..ring.len())
        .map(|i| {
            let q = nearest_on_segment(p, ring[i], ring[(i + 1) % ring.len()]);
            (q, ((q[0] - p[0]).powi(2) + (q[1] - p[1]).powi(2)).sqrt())
        })
        .min_by(|a, b| a.1.total_cmp(&b.1))
}

/// The ring mirrored about the `y` axis (`x → -x`), kept counter-clockwise.
pub(crate) fn mirror_x(ring: &[Point]) -> Ring {
    ring.iter().rev().map(|p| [-p[0], p[1]]).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn point_in_l_shape() {
        let l = vec![
            [0.0, 0.0],
            [20.0, 0.0],
            [20.0, 10.0],
            [10.0, 10.0],
            [10.0, 20.0],
            [0.0, 20.0],
        ];
        assert!(point_in_ring([5.0, 15.0], &l));
        assert!(!point_in_ring([15.0, 15.0], &l));
        assert!(!point_in_ring([-1.0, 5.0], &l));
    }

    #[test]
    fn rect_inside_detects_notch() {
        let l = vec![
            [0.0, 0.0],
            [20.0, 0.0],
            [20.0, 10.0],
            [10.0, 10.0],
            [10.0, 20.0],
            [0.0, 20.0],
        ];
        assert!(rect_inside_region(
            [1.0, 1.0, 9.0, 19.0],
            std::slice::from_ref(&l)
        ));
        // Corners all inside the bounding box but the reflex corner pokes in.
        assert!(!rect_inside_region(
            [5.0, 5.0, 15.0, 15.0],
            std::slice::from_ref(&l)
        ));
        // Touching the boundary from inside is allowed.
        assert!(rect_inside_region([0.0, 0.0, 10.0, 20.0], &[l]));
    }

    #[test]
    fn rect_inside_respects_holes() {
        let outer = rectangle_ring(0.0, 0.0, 100.0, 100.0);
        let hole = rectangle_ring(40.0, 40.0, 60.0, 60.0);
        let rings = vec![outer, hole];
        assert!(rect_inside_region([5.0, 5.0, 15.0, 15.0], &rings));
        assert!(!rect_inside_region([45.0, 45.0, 55.0, 55.0], &rings));
        assert!(!rect_inside_region([35.0, 35.0, 45.0, 45.0], &rings));
    }

    #[test]
    fn bowtie_is_not_simple() {
        let bowtie = vec![[0.0, 0.0], [10.0, 10.0], [10.0, 0.0], [0.0, 10.0]];
        assert!(first_self_intersection(&bowtie).is_some());
        assert!(first_self_intersection(&rectangle_ring(0.0, 0.0, 1.0, 1.0)).is_none());
    }

    #[test]
    fn mirror_keeps_orientation() {
        let r = vec![[1.0, 0.0], [5.0, 0.0], [5.0, 3.0]];
        assert!(signed_area2(&r) > 0.0);
        assert!(signed_area2(&mirror_x(&r)) > 0.0);
    }
}
