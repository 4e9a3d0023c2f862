//! The triangle soup every model reader makes ([`Model3`]: positions in
//! millimetres, triangles, named parts) and its limits, at the bottom of
//! `import`: the readers (`obj`, `stl`, `gltf_file`), the clean-up (`soup`)
//! and the loader (`mesh`) use it; it uses none of them.
//!
//! A part instanced several times with one linear part (a glTF mesh under
//! nodes that only move it) is stored once, at its first place, with the
//! translations to its other places ([`MeshPart::copies_mm`]): the work of
//! reading, cleaning and projecting it is that of one copy, and whatever
//! reads the model as a whole (`Model3::span`, `Model3::part_points`,
//! [`Model3::placed_triangles`]) counts every copy.
//!
//! # Units
//! Positions and copies mm.

use crate::error::{Error, Result};
use nalgebra::{Matrix3, Vector3};
use std::path::Path;

/// Largest model file heft reads, bytes.
pub const MAX_FILE_BYTES: u64 = 1 << 30;
/// Most triangles heft takes.
pub const MAX_TRIANGLES: usize = 10_000_000;

/// Refuses a model file of `bytes` over [`MAX_FILE_BYTES`].
pub(super) fn too_large(path: &Path, bytes: u64) -> Result<()> {
    if bytes > MAX_FILE_BYTES {
        return Err(Error::bad_file(
            path,
            format!("file is {bytes} bytes, more than the {MAX_FILE_BYTES} heft reads"),
        ));
    }
    Ok(())
}

/// A named part of a model: an OBJ object or group, a glTF node or mesh.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshPart {
    /// Its name (glTF: the node's name and, after a `/`, the mesh's).
    pub names: Vec<String>,
    /// Its triangles, indices into [`Model3::triangles`].
    pub triangles: Vec<usize>,
    /// The translations that place the part again beyond where its
    /// triangles are, mm (none for a part placed once): `#copies`, each
    /// distinct and none zero once the model is cleaned.
    pub copies_mm: Vec<[f64; 3]>,
}

impl MeshPart {
    /// A part placed once.
    pub fn new(names: Vec<String>, triangles: Vec<usize>) -> Self {
        Self {
            names,
            triangles,
            copies_mm: Vec::new(),
        }
    }

    /// How many times the part stands in the model: its own place and its
    /// copies.
    pub fn places(&self) -> usize {
        1 + self.copies_mm.len()
    }
}

/// Points standing at several places: pieces of points, each moved by
/// every one of its offsets. A part's vertices with its copies are one
/// piece; reading them this way costs the part's vertices plus its copies,
/// not their product.
///
/// # Units
/// mm.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PointSet {
    /// Every point of a piece at every one of its offsets.
    pieces: Vec<Piece>,
}

/// Points and the offsets each of them stands at, mm.
type Piece = (Vec<[f64; 3]>, Vec<[f64; 3]>);

impl PointSet {
    /// `points` where they are.
    pub fn at_place(points: Vec<[f64; 3]>) -> Self {
        let mut set = Self::default();
        set.push(points, vec![[0.0; 3]]);
        set
    }

    /// Adds every point of `points` at every offset of `offsets`.
    pub fn push(&mut self, points: Vec<[f64; 3]>, offsets: Vec<[f64; 3]>) {
        if !points.is_empty() && !offsets.is_empty() {
            self.pieces.push((points, offsets));
        }
    }

    /// Whether the set has no point.
    pub fn is_empty(&self) -> bool {
        self.pieces.is_empty()
    }

    /// The least and greatest of the points along `axis`, mm.
    pub fn span(&self, axis: &Vector3<f64>) -> (f64, f64) {
        self.pieces
            .iter()
            .fold((f64::MAX, f64::MIN), |(lo, hi), (points, offsets)| {
                let (p_lo, p_hi) = span_of(points, axis);
                let (d_lo, d_hi) = span_of(offsets, axis);
                (lo.min(p_lo + d_lo), hi.max(p_hi + d_hi))
            })
    }

    /// The mean of the points and their covariance (over their count), mm
    /// and mm²: a piece of `P` points at `D` offsets is the sum `p + d`
    /// over every pair, whose moments follow from each side's own.
    pub fn mean_covariance(&self) -> (Vector3<f64>, Matrix3<f64>) {
        let (mut n, mut first, mut second) = (0.0, Vector3::zeros(), Matrix3::zeros());
        for (points, offsets) in &self.pieces {
            let (np, sp, qp) = moments(points);
            let (nd, sd, qd) = moments(offsets);
            n += np * nd;
            first += sp * nd + sd * np;
            second += qp * nd + sp * sd.transpose() + sd * sp.transpose() + qd * np;
        }
        let n = n.max(1.0);
        let mean = first / n;
        (mean, second / n - mean * mean.transpose())
    }
}

/// The least and greatest of `points` along `axis`.
fn span_of(points: &[[f64; 3]], axis: &Vector3<f64>) -> (f64, f64) {
    points.iter().fold((f64::MAX, f64::MIN), |(lo, hi), p| {
        let t = axis.dot(&Vector3::from(*p));
        (lo.min(t), hi.max(t))
    })
}

/// The count, sum and sum of outer products of `points`.
fn moments(points: &[[f64; 3]]) -> (f64, Vector3<f64>, Matrix3<f64>) {
    points
        .iter()
        .fold((0.0, Vector3::zeros(), Matrix3::zeros()), |(n, s, q), p| {
            let v = Vector3::from(*p);
            (n + 1.0, s + v, q + v * v.transpose())
        })
}

/// A triangle soup in millimetres.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Model3 {
    /// Vertex positions, mm (once the model is cleaned, those its
    /// triangles use, welded).
    pub positions: Vec<[f64; 3]>,
    /// Triangles as vertex indices.
    pub triangles: Vec<[u32; 3]>,
    /// Named parts.
    pub parts: Vec<MeshPart>,
    /// Millimetres per unit of the file the positions were scaled from.
    pub mm_per_unit: f64,
    /// What was repaired or ignored on reading, for the user.
    pub warnings: Vec<String>,
}

/// Length units of a model file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModelUnits {
    /// Millimetres.
    Mm,
    /// Centimetres.
    Cm,
    /// Metres.
    M,
}

impl ModelUnits {
    /// Millimetres per unit.
    pub fn mm(self) -> f64 {
        match self {
            ModelUnits::Mm => 1.0,
            ModelUnits::Cm => 10.0,
            ModelUnits::M => 1000.0,
        }
    }
}

impl Model3 {
    /// Every part's names, for error messages.
    pub fn part_names(&self) -> Vec<String> {
        let mut v: Vec<String> = self
            .parts
            .iter()
            .flat_map(|p| p.names.iter().cloned())
            .collect();
        v.sort();
        v.dedup();
        v
    }

    /// The triangles of the parts named `name`.
    pub(crate) fn part_triangles(&self, name: &str) -> Vec<usize> {
        self.parts
            .iter()
            .filter(|p| p.names.iter().any(|n| n == name))
            .flat_map(|p| p.triangles.iter().copied())
            .collect()
    }

    /// The vertices of the part named `name` at every place it stands
    /// (its copies included), or `None` when it has no triangle.
    pub(crate) fn part_points(&self, name: &str) -> Option<PointSet> {
        let tris = self.part_triangles(name);
        if tris.is_empty() {
            return None;
        }
        let mut set = PointSet::at_place(self.vertices_of(&tris));
        for part in &self.parts {
            if !part.copies_mm.is_empty() && part.names.iter().any(|n| n == name) {
                set.push(self.vertices_of(&part.triangles), part.copies_mm.clone());
            }
        }
        Some(set)
    }

    /// The distinct vertices of `triangles`.
    fn vertices_of(&self, triangles: &[usize]) -> Vec<[f64; 3]> {
        let mut idx: Vec<u32> = triangles.iter().flat_map(|&t| self.triangles[t]).collect();
        idx.sort_unstable();
        idx.dedup();
        idx.into_iter()
            .map(|i| self.positions[i as usize])
            .collect()
    }

    /// The least and greatest of the model's positions along `axis`, its
    /// parts' copies included, mm.
    pub(crate) fn span(&self, axis: &Vector3<f64>) -> (f64, f64) {
        let mut copies = PointSet::default();
        for part in self.parts.iter().filter(|p| !p.copies_mm.is_empty()) {
            copies.push(self.vertices_of(&part.triangles), part.copies_mm.clone());
        }
        let (lo, hi) = span_of(&self.positions, axis);
        let (c_lo, c_hi) = copies.span(axis);
        (lo.min(c_lo), hi.max(c_hi))
    }

    /// The triangles the model holds at every place they stand: each part's
    /// copies counted.
    pub fn placed_triangle_count(&self) -> usize {
        self.triangles.len()
            + self
                .parts
                .iter()
                .map(|p| p.triangles.len() * p.copies_mm.len())
                .sum::<usize>()
    }

    /// Every triangle at every place it stands, as its three corners, mm:
    /// the model's triangles where they are, then each part's copies.
    pub fn placed_triangles(&self) -> impl Iterator<Item = [[f64; 3]; 3]> + '_ {
        let corners = move |t: usize, d: [f64; 3]| {
            self.triangles[t].map(|i| {
                let p = self.positions[i as usize];
                [p[0] + d[0], p[1] + d[1], p[2] + d[2]]
            })
        };
        let here = (0..self.triangles.len()).map(move |t| corners(t, [0.0; 3]));
        let copies = self.parts.iter().flat_map(move |part| {
            part.copies_mm
                .iter()
                .flat_map(move |&d| part.triangles.iter().map(move |&t| corners(t, d)))
        });
        here.chain(copies)
    }
}

/// Refuses more than [`MAX_TRIANGLES`] triangles.
pub(super) fn check_count(n: usize, path: &Path) -> Result<()> {
    if n > MAX_TRIANGLES {
        return Err(Error::bad_file(
            path,
            format!("{n} triangles, more than the {MAX_TRIANGLES} heft takes"),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every point of `set` at every one of its offsets, written out.
    fn written_out(set: &PointSet) -> Vec<[f64; 3]> {
        set.pieces
            .iter()
            .flat_map(|(points, offsets)| {
                offsets.iter().flat_map(move |d| {
                    points
                        .iter()
                        .map(move |p| [p[0] + d[0], p[1] + d[1], p[2] + d[2]])
                })
            })
            .collect()
    }

    #[test]
    fn a_point_set_with_offsets_has_the_moments_and_spans_of_its_points_written_out() {
        let mut set = PointSet::at_place(vec![[1.0, 2.0, 3.0], [-4.0, 0.5, 2.0], [0.0, 7.0, -1.0]]);
        set.push(
            vec![[10.0, 0.0, 0.0], [12.0, 1.0, -3.0]],
            vec![
                [0.5, 0.0, 0.0],
                [-3.0, 2.0, 1.0],
                [40.0, -9.0, 0.25],
                [0.0, 0.0, 5.0],
            ],
        );
        let flat = written_out(&set);
        assert_eq!(flat.len(), 3 + 8);
        let (mean, cov) = set.mean_covariance();
        let (m_flat, c_flat) = PointSet::at_place(flat.clone()).mean_covariance();
        let n = flat.len() as f64;
        let direct_mean = flat
            .iter()
            .fold(Vector3::zeros(), |m, p| m + Vector3::from(*p))
            / n;
        let direct_cov = flat.iter().fold(Matrix3::zeros(), |c, p| {
            let d = Vector3::from(*p) - direct_mean;
            c + d * d.transpose()
        }) / n;
        assert!((mean - direct_mean).norm() < 1e-12 && (m_flat - direct_mean).norm() < 1e-12);
        assert!((cov - direct_cov).norm() < 1e-9 && (c_flat - direct_cov).norm() < 1e-9);
        for axis in [Vector3::x(), Vector3::new(0.3, -0.5, 0.8).normalize()] {
            let (lo, hi) = set.span(&axis);
            let (flo, fhi) = span_of(&flat, &axis);
            assert!(
                (lo - flo).abs() < 1e-12 && (hi - fhi).abs() < 1e-12,
                "{lo} {flo} {hi} {fhi}"
            );
        }
    }

    #[test]
    fn placed_triangles_list_every_copy() {
        let mut part = MeshPart::new(vec!["p".into()], vec![0]);
        part.copies_mm = vec![[1.0, 0.0, 0.0], [0.0, 2.0, 0.0]];
        let m = Model3 {
            positions: vec![[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            triangles: vec![[0, 1, 2]],
            parts: vec![part],
            mm_per_unit: 1.0,
            warnings: vec![],
        };
        assert_eq!(m.placed_triangle_count(), 3);
        let placed: Vec<[[f64; 3]; 3]> = m.placed_triangles().collect();
        assert_eq!(
            placed[2],
            [[0.0, 2.0, 0.0], [1.0, 2.0, 0.0], [0.0, 3.0, 0.0]]
        );
        let (lo, hi) = m.span(&Vector3::y());
        assert_eq!((lo, hi), (0.0, 3.0));
    }
}
