//! The finite-element mesh of the plate as cut: its face (outline minus
//! square holes and, for a laser-cut plate, sockets) triangulated by
//! constrained Delaunay refinement (spade; Ruppert 1995, Chew 1993) to a
//! least angle and a largest triangle area, the holes excluded by spade's
//! even–odd flood from the convex hull.
//!
//! The input vertices are moved by at most [`JITTER_MM`] so that no four
//! are exactly cocircular (`jittered`).
//!
//! Sockets are the regular polygons of the exports
//! ([`heft_formats::mesh::equal_area_polygon`]), so the face has the area
//! of the part. Edges are numbered once, each with its two triangles.
//!
//! # Units
//! mm, handle frame.

use heft_formats::{mesh::face_rings, Part, Point};
use rustc_hash::FxHashMap;
use spade::{
    AngleLimit, ConstrainedDelaunayTriangulation, Point2, RefinementParameters, Triangulation,
};

/// Sides of a socket's polygon in the mesh.
pub const DEFAULT_SOCKET_SEGMENTS: usize = 16;
/// Least angle of a refined triangle, degrees (spade reaches about 30°;
/// 20° meshes the paper frame in 10,000 triangles, as accurate as 25° in
/// 14,000 against the reference of `tests/readers/check_structure.py`).
pub const DEFAULT_MIN_ANGLE_DEG: f64 = 20.0;
/// Largest triangle area, mm².
pub const DEFAULT_MAX_AREA_MM2: f64 = 6.0;
/// Spacing of the vertices placed along the handle's edges, mm.
pub const DEFAULT_CLAMP_SPACING_MM: f64 = 1.0;
/// Most Steiner points the refinement may add.
pub const MAX_ADDED_VERTICES: usize = 400_000;

/// How finely the plate is meshed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeshOptions {
    /// Largest triangle area, mm²; default [`DEFAULT_MAX_AREA_MM2`].
    pub max_area_mm2: f64,
    /// Least angle, degrees; default [`DEFAULT_MIN_ANGLE_DEG`].
    pub min_angle_deg: f64,
    /// Sides of a socket's polygon; default [`DEFAULT_SOCKET_SEGMENTS`].
    pub socket_segments: usize,
    /// Spacing of vertices along the handle rectangle's edges, where the
    /// clamp ends and the stress peaks, mm (the refinement grades the mesh
    /// out from them); default [`DEFAULT_CLAMP_SPACING_MM`].
    pub clamp_spacing_mm: f64,
}

impl Default for MeshOptions {
    fn default() -> Self {
        Self {
            max_area_mm2: DEFAULT_MAX_AREA_MM2,
            min_angle_deg: DEFAULT_MIN_ANGLE_DEG,
            socket_segments: DEFAULT_SOCKET_SEGMENTS,
            clamp_spacing_mm: DEFAULT_CLAMP_SPACING_MM,
        }
    }
}

/// A triangle mesh of the plate's face.
///
/// `vertices`: #vertices points; `triangles`: #triangles × 3 vertex indices,
/// counter-clockwise; `edges`: #edges × 2 vertex indices `a < b`;
/// `triangle_edges`: #triangles × 3 edge indices, edge `k` of a triangle
/// joining its vertices `k` and `k + 1`; `edge_triangles`: #edges, the
/// number of triangles on each edge (1 on the boundary).
#[derive(Debug, Clone)]
pub struct PlateMesh {
    /// Vertex positions, mm.
    pub vertices: Vec<Point>,
    /// Triangles, CCW.
    pub triangles: Vec<[usize; 3]>,
    /// Edges, `a < b`.
    pub edges: Vec<[usize; 2]>,
    /// Each triangle's edges.
    pub triangle_edges: Vec<[usize; 3]>,
    /// How many triangles share each edge.
    pub edge_triangles: Vec<u8>,
}

/// Why a plate could not be meshed.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshError(pub String);

impl PlateMesh {
    /// Meshes the face of `part`.
    pub fn of_part(part: &Part, options: &MeshOptions) -> Result<Self, MeshError> {
        let rings = face_rings(part, options.socket_segments.max(3));
        let mut points = Vec::new();
        let mut constraints = Vec::new();
        for ring in &rings {
            let start = points.len();
            for (k, p) in ring.iter().enumerate() {
                points.push(jittered(*p, points.len()));
                constraints.push([start + k, start + (k + 1) % ring.len()]);
            }
        }
        for p in clamp_points(part.handle_rect_mm, options.clamp_spacing_mm) {
            if inside_odd(&rings, p) {
                points.push(jittered(p, points.len()));
            }
        }
        Self::refined(points, constraints, options)
    }

    /// The refined constrained Delaunay triangulation of `points` with the
    /// `constraints` between them (a face's rings: its triangles are those
    /// an odd number of them enclose).
    pub(crate) fn refined(
        points: Vec<Point2<f64>>,
        constraints: Vec<[usize; 2]>,
        options: &MeshOptions,
    ) -> Result<Self, MeshError> {
        let mut conflicts = 0usize;
        let mut cdt = ConstrainedDelaunayTriangulation::<Point2<f64>>::try_bulk_load_cdt(
            points,
            constraints,
            |_| conflicts += 1,
        )
        .map_err(|e| MeshError(format!("the plate's rings cannot be triangulated: {e:?}")))?;
        if conflicts > 0 {
            return Err(MeshError(format!(
                "{conflicts} edges of the plate's rings cross another ring"
            )));
        }
        let refined = cdt.refine(
            RefinementParameters::new()
                .exclude_outer_faces(true)
                .with_angle_limit(AngleLimit::from_deg(options.min_angle_deg))
                .with_max_allowed_area(options.max_area_mm2)
                .with_max_additional_vertices(MAX_ADDED_VERTICES),
        );
        if !refined.refinement_complete {
            return Err(MeshError(format!(
                "the mesh refinement stopped at {MAX_ADDED_VERTICES} added vertices"
            )));
        }
        let outside: rustc_hash::FxHashSet<_> = refined.excluded_faces.into_iter().collect();
        let vertices: Vec<Point> = cdt
            .vertices()
            .map(|v| [v.position().x, v.position().y])
            .collect();
        let triangles: Vec<[usize; 3]> = cdt
            .inner_faces()
            .filter(|f| !outside.contains(&f.fix()))
            .map(|f| f.vertices().map(|v| v.fix().index()))
            .collect();
        Ok(Self::from_triangles(vertices, triangles))
    }

    /// A mesh of given triangles (CCW); unused vertices are kept.
    pub fn from_triangles(vertices: Vec<Point>, triangles: Vec<[usize; 3]>) -> Self {
        let mut index: FxHashMap<(usize, usize), usize> = FxHashMap::default();
        let mut edges = Vec::new();
        let mut edge_triangles: Vec<u8> = Vec::new();
        let triangle_edges = triangles
            .iter()
            .map(|t| {
                std::array::from_fn(|k| {
                    let (a, b) = (t[k], t[(k + 1) % 3]);
                    let key = (a.min(b), a.max(b));
                    let e = *index.entry(key).or_insert_with(|| {
                        edges.push([key.0, key.1]);
                        edge_triangles.push(0);
                        edges.len() - 1
                    });
                    edge_triangles[e] = edge_triangles[e].saturating_add(1);
                    e
                })
            })
            .collect();
        Self {
            vertices,
            triangles,
            edges,
            triangle_edges,
            edge_triangles,
        }
    }

    /// The corners of triangle `t`, mm.
    pub fn corners(&self, t: usize) -> [Point; 3] {
        self.triangles[t].map(|i| self.vertices[i])
    }

    /// Area of triangle `t`, mm².
    pub fn area(&self, t: usize) -> f64 {
        let [a, b, c] = self.corners(t);
        0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1]))
    }

    /// The centroid of triangle `t`, mm.
    pub fn centroid(&self, t: usize) -> Point {
        let [a, b, c] = self.corners(t);
        [(a[0] + b[0] + c[0]) / 3.0, (a[1] + b[1] + c[1]) / 3.0]
    }

    /// Total area, mm².
    pub fn total_area(&self) -> f64 {
        (0..self.triangles.len()).map(|t| self.area(t)).sum()
    }
}

/// Largest move of an input vertex, mm, along each axis.
pub const JITTER_MM: f64 = 1e-9;

/// Point `p`, the `k`-th vertex given to the triangulation, moved by at
/// most [`JITTER_MM`] along each axis, by the additive recurrence of the
/// plastic number's powers (a low-discrepancy sequence, so that no two
/// neighbours move alike). A carved grid puts four square corners on
/// every circle of its cells: exactly cocircular, they send every
/// incircle test of the triangulation past its floating-point filter to
/// its exact adaptive expansion (Shewchuk 1997), which took half the
/// meshing; moved this little, the filter decides them, and the face's
/// area changes by under a millionth of a square millimetre per metre of
/// boundary.
pub(super) fn jittered(p: Point, k: usize) -> Point2<f64> {
    const STEP: [f64; 2] = [0.754_877_666_246_693, 0.569_840_290_998_053];
    let u = |m: f64| ((k as f64 * m).fract() - 0.5) * 2.0 * JITTER_MM;
    Point2::new(p[0] + u(STEP[0]), p[1] + u(STEP[1]))
}

/// Most vertices placed along the handle's edges.
const MAX_CLAMP_POINTS: usize = 20_000;

/// Points along the rectangle `[x0, y0, x1, y1]`'s edges, about `spacing`
/// apart, corners included.
pub(super) fn clamp_points([x0, y0, x1, y1]: [f64; 4], spacing: f64) -> Vec<Point> {
    let mut out = Vec::new();
    let drawable = spacing > 0.0 && x1 > x0 && y1 > y0;
    if !drawable {
        return out;
    }
    let corners = [[x0, y0], [x1, y0], [x1, y1], [x0, y1]];
    for k in 0..4 {
        let (a, b) = (corners[k], corners[(k + 1) % 4]);
        let len = (b[0] - a[0]).hypot(b[1] - a[1]);
        let n = crate::num::to_usize((len / spacing).ceil()).clamp(1, MAX_CLAMP_POINTS / 4);
        for i in 0..n {
            let u = i as f64 / n as f64;
            out.push([a[0] + u * (b[0] - a[0]), a[1] + u * (b[1] - a[1])]);
        }
    }
    out
}

/// How near a ring a placed vertex may lie, mm.
pub(super) const NEAR_RING_MM: f64 = 1e-3;

/// Whether `p` lies inside an odd number of `rings` and at least
/// [`NEAR_RING_MM`] from every ring (a point on a ring is left out: the
/// ring has its own vertices there).
pub(super) fn inside_odd(rings: &[Vec<Point>], p: Point) -> bool {
    use crate::geometry::polygon::point_segment_distance;
    let clear = rings.iter().all(|ring| {
        (0..ring.len())
            .all(|i| point_segment_distance(p, ring[i], ring[(i + 1) % ring.len()]) >= NEAR_RING_MM)
    });
    clear && inside_face(rings, p)
}

/// Whether `p` lies inside an odd number of `rings`: in the face they
/// bound (even–odd).
pub(super) fn inside_face(rings: &[Vec<Point>], p: Point) -> bool {
    use crate::geometry::polygon::point_in_ring;
    rings.iter().filter(|ring| point_in_ring(p, ring)).count() % 2 == 1
}

/// A plain 5.5 mm MDF part of `outline` (no cuts), held over `handle_rect_mm`.
#[cfg(test)]
pub(crate) fn test_part(outline: Vec<Point>, handle_rect_mm: [f64; 4]) -> Part {
    Part {
        outline,
        holes: vec![],
        sockets: vec![],
        balls: vec![],
        thickness_mm: 5.5,
        material: "mdf-5.5".into(),
        weight: "lead-9".into(),
        labels: vec![],
        density_g_per_cm3: 0.75,
        handle_rect_mm,
        printed: None,
        press_fit: false,
        nut: None,
        shot: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn part(outline: Vec<Point>) -> Part {
        test_part(outline, [-10.0, -20.0, 10.0, 20.0])
    }

    #[test]
    fn the_mesh_covers_the_face_minus_its_holes() {
        let mut p = part(vec![
            [-40.0, -20.0],
            [40.0, -20.0],
            [40.0, 100.0],
            [-40.0, 100.0],
        ]);
        p.holes.push(heft_formats::SquareHole {
            center_mm: [0.0, 50.0],
            side_mm: 8.0,
        });
        p.sockets
            .push(heft_formats::Socket::circle([20.0, 70.0], 9.1));
        let m = PlateMesh::of_part(&p, &MeshOptions::default()).unwrap();
        let exact = 80.0 * 120.0 - 64.0 - std::f64::consts::PI * 4.55 * 4.55;
        assert!(
            (m.total_area() - exact).abs() < 1e-6,
            "{} vs {exact}",
            m.total_area()
        );
        assert!((0..m.triangles.len()).all(|t| m.area(t) > 0.0));
        assert!((0..m.triangles.len()).all(|t| m.area(t) <= DEFAULT_MAX_AREA_MM2 * 1.0001));
        // Every edge has one or two triangles; the boundary is closed.
        assert!(m.edge_triangles.iter().all(|&n| n == 1 || n == 2));
    }

    #[test]
    fn jittered_grid_corners_are_not_cocircular() {
        // The corners of a grid's 10 mm squares, as the mesh is given them:
        // each square's four jittered corners' incircle determinant stands
        // clear of the floating-point filter's bound (Shewchuk's
        // `iccerrboundA` ≈ 1.1e-15 of the permanent).
        let mut k = 0;
        let mut corner = |x: f64, y: f64| {
            k += 1;
            let p = jittered([x, y], k);
            assert!((p.x - x).abs() <= JITTER_MM && (p.y - y).abs() <= JITTER_MM);
            [p.x, p.y]
        };
        for i in 0..20 {
            let (x, y) = (
                f64::from(i % 5) * 10.0 - 20.0,
                f64::from(i / 5) * 10.0 + 30.0,
            );
            let q = [
                corner(x, y),
                corner(x + 10.0, y),
                corner(x + 10.0, y + 10.0),
                corner(x, y + 10.0),
            ];
            let d = q.map(|p| [p[0] - q[3][0], p[1] - q[3][1]]);
            let lift = |p: [f64; 2]| p[0] * p[0] + p[1] * p[1];
            let cross = |a: [f64; 2], b: [f64; 2]| a[0] * b[1] - a[1] * b[0];
            let det = lift(d[0]) * cross(d[1], d[2])
                + lift(d[1]) * cross(d[2], d[0])
                + lift(d[2]) * cross(d[0], d[1]);
            let permanent = lift(d[0]) * cross(d[1], d[2]).abs()
                + lift(d[1]) * cross(d[2], d[0]).abs()
                + lift(d[2]) * cross(d[0], d[1]).abs();
            assert!(
                det.abs() > 1e-14 * permanent,
                "square {i}: {det:e} of {permanent:e}"
            );
        }
    }
}
