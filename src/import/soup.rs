//! Triangle soups as real models come: heft projects a model's triangles onto
//! the handle plane and unions them (see [`super::from_model`]), so it needs
//! no manifold. Bodies that touch along an edge or a face, open shells,
//! intersecting parts and triangles wound either way are all fine; what is
//! dropped here is what projects to nothing or to the same thing twice:
//! degenerate triangles (two corners within [`MERGE_MM`], or an area under
//! [`MIN_AREA_MM2`]) and duplicates within a part (the same three corners, in
//! any order or winding).
//!
//! # Units
//! mm (the model is scaled before it is cleaned).

use super::model::Model3;
use crate::num::{to_i64, to_u32};
use std::collections::{HashMap, HashSet};

/// Corners closer than this are one point, mm.
pub const MERGE_MM: f64 = 1e-3;
/// Triangles of less area are degenerate, mm².
pub const MIN_AREA_MM2: f64 = 1e-9;

/// What [`clean`] dropped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub(crate) struct Repairs {
    /// Triangles of the model before cleaning.
    pub(crate) total: usize,
    /// Degenerate triangles dropped.
    pub(crate) degenerate: usize,
    /// Duplicate triangles dropped.
    pub(crate) duplicate: usize,
}

impl Repairs {
    /// Whether anything was dropped.
    pub(crate) fn any(&self) -> bool {
        self.degenerate + self.duplicate > 0
    }
}

impl std::fmt::Display for Repairs {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} degenerate and {} duplicate of its {} triangles",
            self.degenerate, self.duplicate, self.total
        )
    }
}

/// Drops the degenerate and duplicate triangles of `model`, part by part,
/// and renumbers the parts' triangle lists; positions are kept as they are.
pub(crate) fn clean(model: &mut Model3) -> Repairs {
    let key = |p: [f64; 3]| p.map(|v| to_i64((v / MERGE_MM).round()));
    let mut ids: HashMap<[i64; 3], u32> = HashMap::with_capacity(model.positions.len());
    let canon: Vec<u32> = model
        .positions
        .iter()
        .map(|&p| {
            let n = to_u32(ids.len());
            *ids.entry(key(p)).or_insert(n)
        })
        .collect();
    let mut repairs = Repairs {
        total: model.triangles.len(),
        ..Repairs::default()
    };
    let mut kept: Vec<[u32; 3]> = Vec::with_capacity(model.triangles.len());
    let mut parts = std::mem::take(&mut model.parts);
    for part in &mut parts {
        let mut seen: HashSet<[u32; 3]> = HashSet::with_capacity(part.triangles.len());
        let mut renumbered = Vec::with_capacity(part.triangles.len());
        for &t in &part.triangles {
            let tri = model.triangles[t];
            let mut c = tri.map(|i| canon[i as usize]);
            if c[0] == c[1] || c[1] == c[2] || c[0] == c[2] || area_mm2(model, tri) < MIN_AREA_MM2 {
                repairs.degenerate += 1;
                continue;
            }
            c.sort_unstable();
            if !seen.insert(c) {
                repairs.duplicate += 1;
                continue;
            }
            renumbered.push(kept.len());
            kept.push(tri);
        }
        part.triangles = renumbered;
    }
    model.parts = parts;
    model.triangles = kept;
    repairs
}

/// Area of triangle `t` of `model`, mm².
fn area_mm2(model: &Model3, t: [u32; 3]) -> f64 {
    let [a, b, c] = t.map(|i| model.positions[i as usize]);
    let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let v = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
    let n = [
        u[1] * v[2] - u[2] * v[1],
        u[2] * v[0] - u[0] * v[2],
        u[0] * v[1] - u[1] * v[0],
    ];
    0.5 * (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::import::model::MeshPart;

    fn model(positions: Vec<[f64; 3]>, triangles: Vec<[u32; 3]>) -> Model3 {
        let n = triangles.len();
        Model3 {
            positions,
            triangles,
            parts: vec![MeshPart {
                names: vec!["p".into()],
                triangles: (0..n).collect(),
            }],
            mm_per_unit: 1.0,
            warnings: vec![],
        }
    }

    #[test]
    fn duplicates_and_degenerates_are_dropped_and_counted() {
        let p = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [2.0, 0.0, 0.0],
            [1.0, 0.0, 1e-7],
        ];
        // A triangle, the same reversed, a collinear one, one with two
        // corners within MERGE_MM, and a real second one.
        let mut m = model(
            p,
            vec![[0, 1, 2], [0, 2, 1], [0, 1, 3], [0, 1, 4], [1, 3, 2]],
        );
        let r = clean(&mut m);
        assert_eq!((r.total, r.degenerate, r.duplicate), (5, 2, 1));
        assert_eq!(m.triangles, vec![[0, 1, 2], [1, 3, 2]]);
        assert_eq!(m.parts[0].triangles, vec![0, 1]);
    }

    #[test]
    fn a_clean_mesh_is_left_as_it_is() {
        let mut m = model(
            vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            vec![[0, 1, 2]],
        );
        let before = m.clone();
        assert!(!clean(&mut m).any());
        assert_eq!(m, before);
    }
}
