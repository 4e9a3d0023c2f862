//! Triangulating an outline for deformation: constrained Delaunay
//! triangulation with refinement to well-shaped triangles (spade; angles of
//! at least [`MIN_ANGLE_DEG`], area at most the bounding box's over
//! [`AREA_DIVISOR`]), outside faces excluded.
//!
//! # Units
//! mm.

use crate::error::{Error, Result};
use crate::geometry::polygon::{bbox, signed_area2};
use crate::geometry::Point;
use spade::{
    AngleLimit, ConstrainedDelaunayTriangulation, Point2, RefinementParameters, Triangulation,
};

/// Smallest angle of a refined triangle, degrees.
pub const MIN_ANGLE_DEG: f64 = 25.0;
/// The largest triangle area is the outline's bounding box area over this.
pub const AREA_DIVISOR: f64 = 1500.0;
/// Most vertices refinement may add.
const MAX_ADDED: usize = 40_000;

/// A planar triangle mesh.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TriMesh {
    /// Vertices, mm.
    pub vertices: Vec<Point>,
    /// Counter-clockwise triangles.
    pub triangles: Vec<[usize; 3]>,
}

impl TriMesh {
    /// Triangulates the region bounded by `ring`.
    pub(crate) fn of_outline(ring: &[Point]) -> Result<Self> {
        let n = ring.len();
        let points: Vec<Point2<f64>> = ring.iter().map(|p| Point2::new(p[0], p[1])).collect();
        let edges: Vec<[usize; 2]> = (0..n).map(|i| [i, (i + 1) % n]).collect();
        let mut cdt = ConstrainedDelaunayTriangulation::<Point2<f64>>::bulk_load_cdt(points, edges)
            .map_err(|e| Error::invalid("outline", format!("cannot be triangulated: {e:?}")))?;
        let b = bbox(ring).ok_or_else(|| Error::invalid("outline", "is empty"))?;
        let area = ((b[2] - b[0]) * (b[3] - b[1]) / AREA_DIVISOR).max(1e-6);
        let result = cdt.refine(
            RefinementParameters::default()
                .with_angle_limit(AngleLimit::from_deg(MIN_ANGLE_DEG))
                .with_max_allowed_area(area)
                .with_max_additional_vertices(MAX_ADDED)
                .exclude_outer_faces(true),
        );
        let outer: std::collections::HashSet<usize> =
            result.excluded_faces.iter().map(|f| f.index()).collect();
        let all: Vec<Point> = cdt
            .vertices()
            .map(|v| [v.position().x, v.position().y])
            .collect();
        let mut used = vec![usize::MAX; all.len()];
        let mut vertices = Vec::new();
        let mut triangles = Vec::new();
        for f in cdt.inner_faces() {
            if outer.contains(&f.fix().index()) {
                continue;
            }
            let t = f.vertices().map(|v| {
                let i = v.fix().index();
                if used[i] == usize::MAX {
                    used[i] = vertices.len();
                    vertices.push(all[i]);
                }
                used[i]
            });
            triangles.push(t);
        }
        let mesh = TriMesh {
            vertices,
            triangles,
        };
        if mesh.triangles.is_empty() {
            return Err(Error::invalid("outline", "has no interior to triangulate"));
        }
        Ok(mesh)
    }

    /// Signed area of triangle `t` (positive when counter-clockwise).
    pub fn area(&self, t: usize, at: &[Point]) -> f64 {
        let [a, b, c] = self.triangles[t].map(|i| at[i]);
        signed_area2(&[a, b, c]) / 2.0
    }

    /// The boundary as one closed counter-clockwise ring of vertex indices.
    pub(crate) fn boundary(&self) -> Result<Vec<usize>> {
        let mut directed = std::collections::HashSet::new();
        for t in &self.triangles {
            for k in 0..3 {
                directed.insert((t[k], t[(k + 1) % 3]));
            }
        }
        let mut next = std::collections::HashMap::new();
        for &(a, b) in &directed {
            if !directed.contains(&(b, a)) && next.insert(a, b).is_some() {
                return Err(Error::Internal("outline mesh boundary branches".into()));
            }
        }
        let start = *next
            .keys()
            .min()
            .ok_or_else(|| Error::Internal("outline mesh has no boundary".into()))?;
        let mut ring = vec![start];
        let mut cur = next[&start];
        while cur != start {
            ring.push(cur);
            cur = *next
                .get(&cur)
                .ok_or_else(|| Error::Internal("outline mesh boundary is open".into()))?;
            if ring.len() > next.len() {
                return Err(Error::Internal(
                    "outline mesh boundary has more than one loop".into(),
                ));
            }
        }
        if ring.len() != next.len() {
            return Err(Error::Internal(
                "outline mesh boundary has more than one loop".into(),
            ));
        }
        Ok(ring)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::polygon::rectangle_ring;
    use crate::geometry::AreaMoments;

    #[test]
    fn refined_mesh_covers_the_outline() {
        let ring = rectangle_ring(-50.0, 0.0, 50.0, 200.0);
        let m = TriMesh::of_outline(&ring).unwrap();
        let total: f64 = (0..m.triangles.len()).map(|t| m.area(t, &m.vertices)).sum();
        assert!((total - AreaMoments::of_ring(&ring).area_mm2).abs() < 1e-6);
        assert!(m.triangles.len() > 500, "{}", m.triangles.len());
        assert!((0..m.triangles.len()).all(|t| m.area(t, &m.vertices) > 0.0));
        let b = m.boundary().unwrap();
        assert!(b.len() >= 4);
    }
}
