//! Closed triangle meshes of the plate.
//!
//! The plate's face (outline minus square holes and sockets) is triangulated
//! by constrained Delaunay triangulation (spade) under a shear that breaks
//! the cocircular corners of the squares' lattice ([`DEFAULT_SHEAR`]), the
//! triangles inside the part kept by flooding from the outside across the
//! constraint edges (even–odd), and extruded to the thickness: top and
//! bottom faces plus a wall on every boundary edge. Every edge is then
//! shared by exactly two triangles with opposite orientations, outward
//! normals.
//!
//! Sockets become regular polygons whose area equals the circle's (radius
//! scaled by `√(2π / (n sin(2π/n)))`), so the mesh volume matches the exact
//! volume of the part.
//!
//! A printed plate ([`Part::printed`]) has no through sockets: its face is
//! the outline minus the squares, and each socket is a sealed cavity, a
//! closed prism of the socket's polygon between the cavity's floor and top
//! whose triangles face into the void (outward from the material). The mesh
//! is then several closed shells, the plate's and one per cavity; its
//! volume is the plate's less the cavities'.
//!
//! # Units
//! mm, handle frame; the plate spans `z ∈ [−t/2, t/2]`.

use crate::plane::orient;
use crate::{FormatError, Part, Point, Socket, SocketShape};
use spade::{ConstrainedDelaunayTriangulation, Point2, Triangulation};

/// A triangle mesh.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Mesh {
    /// Vertex positions `[x, y, z]`, mm.
    pub vertices: Vec<[f64; 3]>,
    /// Triangles as vertex indices, counter-clockwise seen from outside.
    pub triangles: Vec<[u32; 3]>,
}

impl Mesh {
    /// Enclosed volume (divergence theorem), mm³; positive for outward normals.
    pub fn volume_mm3(&self) -> f64 {
        self.triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| self.vertices[i as usize]);
                (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0])
                    + a[2] * (b[0] * c[1] - b[1] * c[0]))
                    / 6.0
            })
            .sum()
    }

    /// Whether every directed edge appears once and its reverse once: closed,
    /// manifold and consistently oriented.
    pub fn is_closed_and_oriented(&self) -> bool {
        let mut edges = std::collections::HashMap::<(u32, u32), i32>::new();
        for t in &self.triangles {
            for k in 0..3 {
                *edges.entry((t[k], t[(k + 1) % 3])).or_default() += 1;
            }
        }
        edges
            .iter()
            .all(|(&(a, b), &n)| n == 1 && edges.get(&(b, a)) == Some(&1))
    }
}

/// The regular `n`-gon with the area of the circle of radius `r` (CCW).
pub fn equal_area_polygon(center: Point, r: f64, n: usize) -> Vec<Point> {
    let theta = std::f64::consts::TAU / n as f64;
    let rp = r * (theta / theta.sin()).sqrt();
    (0..n)
        .map(|i| {
            let a = theta * i as f64;
            [center[0] + rp * a.cos(), center[1] + rp * a.sin()]
        })
        .collect()
}

/// Smallest square hole that is a ring of the face, mm.
pub const MIN_HOLE_MM: f64 = 1e-6;

/// The rings of the part's face: outline first, then squares of at least
/// [`MIN_HOLE_MM`] and (for a laser-cut part, whose sockets go through)
/// sockets.
pub fn face_rings(part: &Part, circle_segments: usize) -> Vec<Vec<Point>> {
    let mut rings = vec![part.outline.clone()];
    // A square under MIN_HOLE_MM cuts nothing (its corners may even round to
    // one point) and is not a ring of the face.
    rings.extend(
        part.holes
            .iter()
            .filter(|h| h.side_mm >= MIN_HOLE_MM)
            .map(|h| h.corners().to_vec()),
    );
    if part.printed.is_none() {
        for s in &part.sockets {
            rings.push(socket_ring(s, circle_segments));
        }
    }
    rings
}

/// A socket's ring in a mesh: a circle's polygon of equal area, a
/// hexagon's own six corners.
fn socket_ring(s: &Socket, circle_segments: usize) -> Vec<Point> {
    match s.shape {
        SocketShape::Circle => {
            equal_area_polygon(s.center_mm, s.diameter_mm / 2.0, circle_segments)
        }
        SocketShape::Hexagon => s.ring(6),
    }
}

/// The 2D triangulation of the part's face: vertices and CCW triangles.
pub fn triangulate_face(
    part: &Part,
    circle_segments: usize,
) -> Result<(Vec<Point>, Vec<[u32; 3]>), FormatError> {
    let face = Face::triangulate(part, circle_segments)?;
    Ok((face.vertices, face.triangles))
}

/// The shear `x' = x + k·y` under which the face is triangulated, `k`.
///
/// The corners of the squares lie on a lattice, where every rectangle of
/// four corners is cocircular: the Delaunay in-circle test is exactly zero
/// there, and its adaptive predicate falls through to exact arithmetic
/// (~2,300 instructions a call, over half the time of a mesh). Under a shear
/// the rectangles become parallelograms, which are not cocircular. A shear
/// is affine with determinant 1, so the constrained triangulation of the
/// sheared rings, read with the original coordinates, is one of the
/// original rings with the same orientations; only which diagonal a
/// cocircular quadrilateral takes differs.
pub const DEFAULT_SHEAR: f64 = 0.375;

/// A vertex of the face: its coordinates, mm, and the sheared position the
/// triangulation sees.
#[derive(Debug, Clone, Copy)]
struct ShearedVertex {
    original: Point,
    sheared: Point2<f64>,
}

impl ShearedVertex {
    fn new(p: Point, shear: f64) -> Self {
        Self {
            original: p,
            sheared: Point2::new(p[0] + shear * p[1], p[1]),
        }
    }
}

impl spade::HasPosition for ShearedVertex {
    type Scalar = f64;
    fn position(&self) -> Point2<f64> {
        self.sheared
    }
}

/// The triangulated face with its boundary: vertices, CCW triangles, and
/// the directed boundary edges `a → b` with the material on their left.
struct Face {
    vertices: Vec<Point>,
    triangles: Vec<[u32; 3]>,
    boundary: Vec<[u32; 2]>,
}

impl Face {
    /// The face of the part triangulated under [`DEFAULT_SHEAR`], or
    /// without a shear when a triangle of the sheared one is not positive
    /// in the original coordinates (the rounding of the sheared
    /// coordinates can bend three collinear points of an outline).
    fn triangulate(part: &Part, circle_segments: usize) -> Result<Self, FormatError> {
        let rings = face_rings(part, circle_segments);
        let face = Self::from_rings(&rings, DEFAULT_SHEAR)?;
        if face.all_positive() {
            return Ok(face);
        }
        Self::from_rings(&rings, 0.0)
    }

    /// Whether every triangle is counter-clockwise with a positive area.
    fn all_positive(&self) -> bool {
        self.triangles.iter().all(|t| {
            let [a, b, c] = t.map(|i| self.vertices[i as usize]);
            orient(a, b, c) > 0.0
        })
    }

    /// The constrained Delaunay triangulation of `rings` (spade) under the
    /// shear `x' = x + shear·y`, its material faces those inside an odd
    /// number of rings: a flood from the convex hull inward, each
    /// constraint edge crossed flipping inside and outside.
    fn from_rings(rings: &[Vec<Point>], shear: f64) -> Result<Self, FormatError> {
        let mut points = Vec::new();
        let mut edges = Vec::new();
        for ring in rings {
            let start = points.len();
            for (k, p) in ring.iter().enumerate() {
                points.push(ShearedVertex::new(*p, shear));
                edges.push([start + k, start + (k + 1) % ring.len()]);
            }
        }
        let cdt = ConstrainedDelaunayTriangulation::<ShearedVertex>::bulk_load_cdt(points, edges)
            .map_err(|e| FormatError::InvalidPart(format!("triangulation failed: {e:?}")))?;
        // Depth of every face (−1: not reached); the outer face is 0.
        let mut depth: Vec<i64> = vec![-1; cdt.num_all_faces()];
        depth[cdt.outer_face().fix().index()] = 0;
        let mut queue = std::collections::VecDeque::new();
        for e in cdt.convex_hull() {
            // A hull edge has the outer face on its left, an inner one right.
            if let Some(inner) = e.rev().face().as_inner() {
                let i = inner.fix().index();
                if depth[i] < 0 {
                    depth[i] = i64::from(cdt.is_constraint_edge(e.as_undirected().fix()));
                    queue.push_back(inner);
                }
            }
        }
        while let Some(f) = queue.pop_front() {
            let d = depth[f.fix().index()];
            for e in f.adjacent_edges() {
                if let Some(g) = e.rev().face().as_inner() {
                    let i = g.fix().index();
                    if depth[i] < 0 {
                        depth[i] = d + i64::from(cdt.is_constraint_edge(e.as_undirected().fix()));
                        queue.push_back(g);
                    }
                }
            }
        }
        let material = |d: i64| d % 2 == 1;
        let vertices: Vec<Point> = cdt.vertices().map(|v| v.data().original).collect();
        let mut triangles = Vec::with_capacity(cdt.num_inner_faces());
        let mut boundary = Vec::new();
        for f in cdt.inner_faces() {
            if !material(depth[f.fix().index()]) {
                continue;
            }
            let [a, b, c] = f.vertices().map(|v| v.fix().index());
            triangles.push([vertex_index(a)?, vertex_index(b)?, vertex_index(c)?]);
            // An edge whose other side is not material is on the boundary.
            for e in f.adjacent_edges() {
                if !material(depth[e.rev().face().fix().index()]) {
                    boundary.push([
                        vertex_index(e.from().fix().index())?,
                        vertex_index(e.to().fix().index())?,
                    ]);
                }
            }
        }
        Ok(Face {
            vertices,
            triangles,
            boundary,
        })
    }
}

/// A vertex index as a triangle's `u32`, refused past `u32::MAX`.
fn vertex_index(i: usize) -> Result<u32, FormatError> {
    u32::try_from(i).map_err(|_| {
        FormatError::InvalidPart(format!("the mesh has more than {} vertices", u32::MAX))
    })
}

/// The closed mesh of the plate, `thickness_mm` thick, centred on `z = 0`.
pub fn plate_mesh(part: &Part, circle_segments: usize) -> Result<Mesh, FormatError> {
    let face = Face::triangulate(part, circle_segments)?;
    let (v2, tris) = (&face.vertices, &face.triangles);
    let h = part.thickness_mm / 2.0;
    // The bottom face's indices run up to 2n.
    let n = vertex_index(2 * v2.len())? / 2;
    let mut vertices: Vec<[f64; 3]> = Vec::with_capacity(2 * v2.len());
    vertices.extend(v2.iter().map(|p| [p[0], p[1], h]));
    vertices.extend(v2.iter().map(|p| [p[0], p[1], -h]));
    let mut triangles: Vec<[u32; 3]> = Vec::with_capacity(tris.len() * 2 + 2 * face.boundary.len());
    for t in tris {
        triangles.push(*t);
        triangles.push([t[0] + n, t[2] + n, t[1] + n]);
    }
    // The side wall: two triangles down each boundary edge.
    for &[a, b] in &face.boundary {
        triangles.push([a + n, b + n, b]);
        triangles.push([a + n, b, a]);
    }
    let mut mesh = Mesh {
        vertices,
        triangles,
    };
    if let Some(p) = &part.printed {
        let (z0, z1) = (p.cavity_floor_mm - h, p.cavity_top_mm - h);
        for s in &part.sockets {
            let ring = socket_ring(s, circle_segments);
            add_void_prism(&mut mesh, &ring, z0, z1)?;
        }
    }
    Ok(mesh)
}

/// Adds the closed prism of the convex CCW `ring` between `z0 < z1`, its
/// triangles facing inward (the boundary of a void in the material).
fn add_void_prism(mesh: &mut Mesh, ring: &[Point], z0: f64, z1: f64) -> Result<(), FormatError> {
    let n = ring.len();
    let base = vertex_index(mesh.vertices.len())?;
    vertex_index(mesh.vertices.len() + 2 * n)?;
    mesh.vertices.extend(ring.iter().map(|p| [p[0], p[1], z0]));
    mesh.vertices.extend(ring.iter().map(|p| [p[0], p[1], z1]));
    // Every index below base + 2n fits a u32 (checked above).
    let at = |k: usize| base + u32::try_from(k).unwrap_or(u32::MAX);
    let (bottom, top) = (|k: usize| at(k), |k: usize| at(n + k));
    // Seen from inside the void: the floor faces up, the ceiling down, the
    // wall toward the axis.
    for k in 1..n - 1 {
        mesh.triangles.push([bottom(0), bottom(k), bottom(k + 1)]);
        mesh.triangles.push([top(0), top(k + 1), top(k)]);
    }
    for k in 0..n {
        let j = (k + 1) % n;
        mesh.triangles.push([bottom(k), top(j), bottom(j)]);
        mesh.triangles.push([bottom(k), top(k), top(j)]);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tests::sample_part;

    #[test]
    fn plate_mesh_is_watertight_with_exact_volume() {
        let part = sample_part();
        let m = plate_mesh(&part, 48).unwrap();
        assert!(m.is_closed_and_oriented());
        let exact = part.net_area_mm2() * part.thickness_mm;
        assert!(
            (m.volume_mm3() - exact).abs() < 1e-6 * exact,
            "{} vs {exact}",
            m.volume_mm3()
        );
    }

    #[test]
    fn a_nut_plate_mesh_has_its_hexagons_exactly() {
        // Through sockets and sealed cavities: the hexagon is its own ring,
        // so the volume is exact whatever the circle segments.
        let mut part = crate::tests::nut_sample_part();
        for segments in [6, 48] {
            let m = plate_mesh(&part, segments).unwrap();
            assert!(m.is_closed_and_oriented());
            let exact = part.net_area_mm2() * part.thickness_mm;
            assert!((m.volume_mm3() - exact).abs() < 1e-6 * exact);
        }
        let printed = crate::tests::printed_sample_part().printed;
        part.thickness_mm = 11.8;
        part.printed = printed;
        let m = plate_mesh(&part, 48).unwrap();
        assert!(m.is_closed_and_oriented());
        assert!((m.volume_mm3() - part.volume_mm3()).abs() < 1e-6 * part.volume_mm3());
    }

    /// Twice the signed area of every triangle of `face`, mm².
    fn doubled_areas(face: &Face) -> Vec<f64> {
        face.triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| face.vertices[i as usize]);
                orient(a, b, c)
            })
            .collect()
    }

    #[test]
    fn the_sheared_triangulation_covers_the_same_face() {
        let mut part = sample_part();
        // A lattice of squares, as a design's holes lie.
        part.holes = (0..5)
            .flat_map(|i| (0..4).map(move |j| (i, j)))
            .map(|(i, j)| crate::SquareHole {
                center_mm: [-20.0 + 10.0 * f64::from(i), 50.0 + 10.0 * f64::from(j)],
                side_mm: 8.0,
            })
            .collect();
        part.sockets.clear();
        let rings = face_rings(&part, 48);
        let sheared = Face::from_rings(&rings, DEFAULT_SHEAR).unwrap();
        let plain = Face::from_rings(&rings, 0.0).unwrap();
        assert!(sheared.all_positive() && plain.all_positive());
        let area = |f: &Face| doubled_areas(f).iter().sum::<f64>() / 2.0;
        let exact = part.net_area_mm2();
        assert!((area(&sheared) - exact).abs() < 1e-9 * exact);
        assert!((area(&plain) - exact).abs() < 1e-9 * exact);
        assert_eq!(sheared.vertices.len(), plain.vertices.len());
        assert_eq!(sheared.triangles.len(), plain.triangles.len());
        assert_eq!(sheared.boundary.len(), plain.boundary.len());
    }

    #[test]
    fn collinear_outline_points_leave_no_flat_triangle() {
        // An outline with 0.1 mm steps up its sides: each side is exactly
        // vertical, but the sheared points `x + k·y` round apart and wander
        // off their line.
        let mut part = sample_part();
        let side = |x: f64, up: bool| {
            (0..1600).map(move |k| {
                let y = if up {
                    -40.0 + 0.1 * f64::from(k)
                } else {
                    120.0 - 0.1 * f64::from(k)
                };
                [x, y]
            })
        };
        part.outline = side(30.7, true).chain(side(-30.1, false)).collect();
        let face = Face::triangulate(&part, 48).unwrap();
        for shear in [DEFAULT_SHEAR, 1.0 / 3.0, 3.3] {
            let sheared = Face::from_rings(&face_rings(&part, 48), shear).unwrap();
            assert!(sheared.all_positive(), "shear {shear}");
        }
        assert!(doubled_areas(&face).iter().all(|&a| a > 0.0));
        let m = plate_mesh(&part, 48).unwrap();
        assert!(m.is_closed_and_oriented());
        let exact = part.net_area_mm2() * part.thickness_mm;
        assert!((m.volume_mm3() - exact).abs() < 1e-6 * exact);
    }

    #[test]
    fn a_flat_or_clockwise_triangle_is_not_positive() {
        let face = |t: [u32; 3]| Face {
            vertices: vec![[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [0.0, 1.0]],
            triangles: vec![[0, 1, 3], t],
            boundary: Vec::new(),
        };
        assert!(face([1, 2, 3]).all_positive());
        assert!(!face([0, 1, 2]).all_positive());
        assert!(!face([1, 3, 2]).all_positive());
    }

    #[test]
    fn printed_plate_seals_its_sockets_as_cavities() {
        let part = crate::tests::printed_sample_part();
        let m = plate_mesh(&part, 48).unwrap();
        assert!(m.is_closed_and_oriented());
        let socket = |s: &crate::Socket| std::f64::consts::PI * s.diameter_mm.powi(2) / 4.0;
        let sockets: f64 = part.sockets.iter().map(socket).sum();
        let exact = (part.net_area_mm2() + sockets) * 11.8 - sockets * 9.4;
        assert!((part.volume_mm3() - exact).abs() < 1e-9 * exact);
        assert!(
            (m.volume_mm3() - exact).abs() < 1e-6 * exact,
            "{} vs {exact}",
            m.volume_mm3()
        );
    }
}
