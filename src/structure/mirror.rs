//! A mirror-symmetric plate analysed on its half: the face clipped to
//! `x ≤ 0` and meshed ([`super::mesh`]), the whole mesh made by mirroring
//! that half about the handle axis `x = 0`, and the half's conditions on
//! the axis (Zienkiewicz & Taylor, "The Finite Element Method", vol. 1,
//! 6th ed., Sec. 9.3, symmetry and antisymmetry).
//!
//! On a mesh that is its own mirror image, under loads that are, the
//! solution is symmetric: on the axis the slope across it vanishes
//! (Morley's normal slope on the edges along the axis, `∂w/∂x = 0`) and
//! so does the in-plane displacement across it (`u = 0`); the half with
//! those degrees of freedom fixed, carrying half of what sits on the axis
//! (a socket centred on it), has the whole's solution restricted to it.
//! The whole's vibration modes are symmetric or antisymmetric; the
//! antisymmetric ones are the half's with the deflection fixed on the
//! axis instead (`w = 0`, the slope across free), so the first frequency
//! is the lower of the two halves' first ones.
//!
//! A part is taken as mirror-symmetric when its outline, square holes,
//! sockets and handle are their own mirror images to within
//! [`MIRROR_TOLERANCE_MM`]; the half is clipped from its own rings, with
//! coordinates that close to the axis put on it.
//!
//! # Units
//! mm, handle frame.

use super::mesh::{clamp_points, inside_face, inside_odd, jittered, MeshOptions, PlateMesh};
use crate::geometry::buckets::Buckets;
use heft_formats::{mesh::face_rings, Part, Point};
use rustc_hash::FxHashMap;
use spade::Point2;

/// How far a point of the part may lie from its mirror image's
/// counterpart for the part to be analysed on its half, mm (the order of
/// the mesh's own [`super::mesh::JITTER_MM`]).
pub const MIRROR_TOLERANCE_MM: f64 = 1e-9;

/// Which of the whole's solutions a half carries.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Parity {
    /// Mirror-symmetric: the slope and the in-plane displacement across
    /// the axis fixed.
    Symmetric,
    /// Antisymmetric: the deflection on the axis fixed.
    Antisymmetric,
}

/// The half a mirror-symmetric plate is analysed on, and the whole.
///
/// `on_axis`: #half vertices; `vertex_of`: #whole vertices, the half's
/// vertex each is or mirrors; `triangle_of`: #whole triangles, the half's
/// triangle each is or mirrors. The whole's first vertices and triangles
/// are the half's, in order.
#[derive(Debug, Clone)]
pub(crate) struct Mirrored {
    /// The half, `x ≤ 0`.
    pub half: PlateMesh,
    /// The half and its mirror image.
    pub whole: PlateMesh,
    /// Per vertex of the half: on the axis.
    pub on_axis: Vec<bool>,
    /// Per vertex of the whole: its half's vertex.
    pub vertex_of: Vec<usize>,
    /// Per triangle of the whole: its half's triangle.
    pub triangle_of: Vec<usize>,
}

impl Mirrored {
    /// The half mesh of `part` and its mirrored whole, `None` when the
    /// part is not mirror-symmetric (or a ring runs along the axis, or the
    /// half cannot be meshed on its side of it).
    pub fn of_part(part: &Part, options: &MeshOptions) -> Option<Self> {
        if !symmetric(part) {
            return None;
        }
        let input = half_face(part, options)?;
        // A half that cannot be meshed, or whose mesh reaches past its
        // axis, leaves the plate to be meshed whole (where a face that
        // cannot be meshed is an error).
        let half = PlateMesh::refined(input.points, input.constraints, options).ok()?;
        if half.vertices.iter().any(|p| p[0] > 0.0) {
            return None;
        }
        Some(Self::of_half(half))
    }

    /// `half` (every vertex at `x ≤ 0`) and its mirror image.
    fn of_half(half: PlateMesh) -> Self {
        let nv = half.vertices.len();
        let on_axis: Vec<bool> = half.vertices.iter().map(|p| p[0] == 0.0).collect();
        let mut vertices = half.vertices.clone();
        let mut vertex_of: Vec<usize> = (0..nv).collect();
        let image: Vec<usize> = (0..nv)
            .map(|v| {
                if on_axis[v] {
                    return v;
                }
                let p = half.vertices[v];
                vertices.push([-p[0], p[1]]);
                vertex_of.push(v);
                vertices.len() - 1
            })
            .collect();
        let mut edges = half.edges.clone();
        let mut edge_triangles = half.edge_triangles.clone();
        let edge_image: Vec<usize> = half
            .edges
            .iter()
            .enumerate()
            .map(|(e, &[a, b])| {
                if on_axis[a] && on_axis[b] {
                    edge_triangles[e] = edge_triangles[e].saturating_mul(2);
                    return e;
                }
                let (p, q) = (image[a], image[b]);
                edges.push([p.min(q), p.max(q)]);
                edge_triangles.push(half.edge_triangles[e]);
                edges.len() - 1
            })
            .collect();
        let nt = half.triangles.len();
        let mut triangles = half.triangles.clone();
        let mut triangle_edges = half.triangle_edges.clone();
        for k in 0..nt {
            let [a, b, c] = half.triangles[k];
            let [e0, e1, e2] = half.triangle_edges[k];
            // Mirrored, the triangle turns clockwise: its corners reversed
            // keep it counter-clockwise, and its edge k (corners k, k + 1)
            // is the image of the half's edge 2 − k.
            triangles.push([image[a], image[c], image[b]]);
            triangle_edges.push([edge_image[e2], edge_image[e1], edge_image[e0]]);
        }
        let triangle_of = (0..2 * nt).map(|k| k % nt).collect();
        let whole = PlateMesh {
            vertices,
            triangles,
            edges,
            triangle_edges,
            edge_triangles,
        };
        Self {
            half,
            whole,
            on_axis,
            vertex_of,
            triangle_of,
        }
    }

    /// A field on the half's vertices (#half vertices) on the whole's.
    pub fn vertex_field(&self, half: &[f64]) -> Vec<f64> {
        self.vertex_of.iter().map(|&v| half[v]).collect()
    }

    /// A field on the half's triangles (#half triangles) on the whole's.
    pub fn triangle_field(&self, half: &[f64]) -> Vec<f64> {
        self.triangle_of.iter().map(|&k| half[k]).collect()
    }
}

/// `p` mirrored about the axis.
fn image(p: Point) -> Point {
    [-p[0], p[1]]
}

/// Whether `a` and `b` are within [`MIRROR_TOLERANCE_MM`] of each other.
fn close(a: Point, b: Point) -> bool {
    (a[0] - b[0]).abs() <= MIRROR_TOLERANCE_MM && (a[1] - b[1]).abs() <= MIRROR_TOLERANCE_MM
}

/// Whether `part`'s outline, holes, sockets and handle are their own
/// mirror images.
fn symmetric(part: &Part) -> bool {
    let [x0, _, x1, _] = part.handle_rect_mm;
    (x0 + x1).abs() <= MIRROR_TOLERANCE_MM
        && ring_symmetric(&part.outline)
        && mirrored_set(
            &part.holes.iter().map(|h| h.center_mm).collect::<Vec<_>>(),
            |i, j| (part.holes[i].side_mm - part.holes[j].side_mm).abs() <= MIRROR_TOLERANCE_MM,
        )
        && mirrored_set(
            &part.sockets.iter().map(|s| s.center_mm).collect::<Vec<_>>(),
            |i, j| {
                let (a, b) = (&part.sockets[i], &part.sockets[j]);
                a.shape == b.shape && (a.diameter_mm - b.diameter_mm).abs() <= MIRROR_TOLERANCE_MM
            },
        )
}

/// Whether the ring is its own mirror image, vertex for vertex: vertex
/// `i`'s image is vertex `j − i` for one `j`.
fn ring_symmetric(ring: &[Point]) -> bool {
    let n = ring.len();
    if n < 3 {
        return false;
    }
    let first = image(ring[0]);
    (0..n).any(|j| {
        close(first, ring[j]) && (0..n).all(|i| close(image(ring[i]), ring[(j + n - i) % n]))
    })
}

/// Whether every one of `centers` has one at its mirror image that is
/// `alike` it.
fn mirrored_set(centers: &[Point], alike: impl Fn(usize, usize) -> bool) -> bool {
    let buckets = Buckets::new(centers.iter().copied(), 1.0);
    centers.iter().enumerate().all(|(i, &c)| {
        let m = image(c);
        buckets.near(m).any(|j| close(m, centers[j]) && alike(i, j))
    })
}

/// The points and constraints of the face's half at `x ≤ 0`: each ring's
/// edges clipped there, and the pieces of the axis inside the face; the
/// handle's edges on that side. `None` when a ring runs along the axis.
fn half_face(part: &Part, options: &MeshOptions) -> Option<HalfInput> {
    let snap = |p: Point| {
        if p[0].abs() <= MIRROR_TOLERANCE_MM {
            [0.0, p[1]]
        } else {
            p
        }
    };
    let rings: Vec<Vec<Point>> = face_rings(part, options.socket_segments.max(3))
        .into_iter()
        .map(|ring| ring.into_iter().map(snap).collect())
        .collect();
    let mut input = HalfInput::default();
    for ring in &rings {
        let n = ring.len();
        let mut index: Vec<Option<usize>> = vec![None; n];
        let mut vertex =
            |input: &mut HalfInput, i: usize| *index[i].get_or_insert_with(|| input.point(ring[i]));
        for i in 0..n {
            let j = (i + 1) % n;
            let (p, q) = (ring[i], ring[j]);
            if p[0] == 0.0 {
                vertex(&mut input, i);
            }
            match (p[0] <= 0.0, q[0] <= 0.0) {
                (true, true) if p[0] == 0.0 && q[0] == 0.0 => return None,
                (true, true) => {
                    let (a, b) = (vertex(&mut input, i), vertex(&mut input, j));
                    input.constraints.push([a, b]);
                }
                (true, false) | (false, true) => {
                    let inner = if p[0] <= 0.0 { i } else { j };
                    if ring[inner][0] < 0.0 {
                        let (p, q) = (ring[inner], ring[i + j - inner]);
                        let y = p[1] + (q[1] - p[1]) * (-p[0] / (q[0] - p[0]));
                        let (a, c) = (vertex(&mut input, inner), input.point([0.0, y]));
                        input.constraints.push([a, c]);
                    }
                }
                (false, false) => {}
            }
        }
    }
    let [_, y0, _, y1] = part.handle_rect_mm;
    for p in clamp_points(part.handle_rect_mm, options.clamp_spacing_mm)
        .into_iter()
        .filter(|p| p[0] <= -super::mesh::NEAR_RING_MM)
        .chain([[0.0, y0], [0.0, y1]])
    {
        if inside_odd(&rings, p) {
            input.point(p);
        }
    }
    input.axis_pieces(&rings);
    Some(input)
}

/// The half face's points and constraints as they are gathered; the
/// points on the axis once each.
#[derive(Default)]
struct HalfInput {
    points: Vec<Point2<f64>>,
    constraints: Vec<[usize; 2]>,
    /// The points on the axis by the bits of their `y`.
    on_axis: FxHashMap<u64, usize>,
}

impl HalfInput {
    /// The index of point `p`, added (jittered; on the axis, along it
    /// only, and once).
    fn point(&mut self, p: Point) -> usize {
        let k = self.points.len();
        if p[0] != 0.0 {
            let q = jittered(p, k);
            // The jitter never carries a point onto or past the axis.
            let x = if q.x < 0.0 { q.x } else { p[0] };
            self.points.push(Point2::new(x, q.y));
            return k;
        }
        if let Some(&i) = self.on_axis.get(&p[1].to_bits()) {
            return i;
        }
        let q = jittered(p, k);
        self.points.push(Point2::new(0.0, q.y));
        self.on_axis.insert(p[1].to_bits(), k);
        k
    }

    /// The axis between consecutive points on it, where the face is, as
    /// constraints.
    fn axis_pieces(&mut self, rings: &[Vec<Point>]) {
        let mut along: Vec<(f64, usize)> = self
            .on_axis
            .iter()
            .map(|(&y, &i)| (f64::from_bits(y), i))
            .collect();
        along.sort_by(|a, b| a.0.total_cmp(&b.0));
        for w in along.windows(2) {
            if inside_face(rings, [0.0, (w[0].0 + w[1].0) / 2.0]) {
                self.constraints.push([w[0].1, w[1].1]);
            }
        }
    }
}

/// A mirror-symmetric carved plate beyond a 30 mm handle: square holes on
/// the axis and beside it, sockets on the axis and beside it with their
/// balls; `printed`: a printed plate whose balls are sealed in cavities.
#[cfg(test)]
pub(crate) fn test_symmetric_part(printed: bool) -> Part {
    let mut part = super::mesh::test_part(
        vec![
            [-45.0, -40.0],
            [45.0, -40.0],
            [45.0, 130.0],
            [0.0, 170.0],
            [-45.0, 130.0],
        ],
        [-15.0, -40.0, 15.0, 40.0],
    );
    for (x, y, side) in [
        (0.0, 60.0, 8.0),
        (-20.0, 60.0, 8.5),
        (20.0, 60.0, 8.5),
        (0.0, 100.0, 6.0),
        (-30.0, 110.0, 7.0),
        (30.0, 110.0, 7.0),
    ] {
        part.holes.push(heft_formats::SquareHole {
            center_mm: [x, y],
            side_mm: side,
        });
    }
    for (x, y) in [(0.0, 140.0), (-25.0, 85.0), (25.0, 85.0)] {
        part.sockets.push(heft_formats::Socket::circle([x, y], 9.1));
    }
    if printed {
        part.material = "pla-100".into();
        part.density_g_per_cm3 = 1.24;
        part.printed = Some(heft_formats::Printed {
            cavity_floor_mm: 0.6,
            cavity_top_mm: 4.9,
            pause_z_mm: 4.9,
            pause_layer: 24,
            layer_height_mm: 0.2,
            first_layer_height_mm: 0.2,
        });
    }
    part
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_mirrored_half_covers_the_face_and_closes_on_the_axis() {
        let p = test_symmetric_part(false);
        let options = MeshOptions::default();
        let m = Mirrored::of_part(&p, &options).expect("symmetric");
        let full = PlateMesh::of_part(&p, &options).unwrap();
        let whole = m.whole.total_area();
        assert!(
            (whole - full.total_area()).abs() < 1e-5,
            "{whole} vs {}",
            full.total_area()
        );
        assert!((2.0 * m.half.total_area() - whole).abs() < 1e-9 * whole);
        assert!((0..m.whole.triangles.len()).all(|t| m.whole.area(t) > 0.0));
        // Every edge of the whole on one or two triangles, the axis's
        // inside the face on two: the whole is one conforming mesh.
        let rebuilt =
            PlateMesh::from_triangles(m.whole.vertices.clone(), m.whole.triangles.clone());
        let count = |mesh: &PlateMesh| {
            let mut e: Vec<([usize; 2], u8)> = mesh
                .edges
                .iter()
                .copied()
                .zip(mesh.edge_triangles.iter().copied())
                .collect();
            e.sort_unstable();
            e
        };
        assert_eq!(count(&rebuilt), count(&m.whole));
        assert!(m.whole.edge_triangles.iter().all(|&n| n == 1 || n == 2));
        let boundary_on_axis = m
            .whole
            .edges
            .iter()
            .zip(&m.whole.edge_triangles)
            .filter(|(&[a, b], &n)| {
                n == 1 && m.whole.vertices[a][0] == 0.0 && m.whole.vertices[b][0] == 0.0
            })
            .count();
        assert_eq!(boundary_on_axis, 0, "an edge on the axis bounds the whole");
        for t in 0..m.whole.triangles.len() {
            let [a, b, c] = m.whole.triangles[t];
            let e = m.whole.triangle_edges[t];
            for (k, (u, v)) in [(a, b), (b, c), (c, a)].into_iter().enumerate() {
                assert_eq!(m.whole.edges[e[k]], [u.min(v), u.max(v)]);
            }
        }
    }

    #[test]
    fn an_asymmetric_part_is_not_halved() {
        let mut p = test_symmetric_part(false);
        p.holes[1].center_mm[1] += 1e-6;
        assert!(Mirrored::of_part(&p, &MeshOptions::default()).is_none());
        let mut q = test_symmetric_part(false);
        q.outline[3][0] = 0.5;
        assert!(!symmetric(&q));
        let mut r = test_symmetric_part(false);
        r.handle_rect_mm[0] = -16.0;
        assert!(!symmetric(&r));
        assert!(symmetric(&test_symmetric_part(false)));
    }
}
