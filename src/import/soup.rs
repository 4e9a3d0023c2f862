//! Triangle soups as real models come: heft projects a model's triangles onto
//! the handle plane and unions them (see [`super::silhouette`]), so it needs
//! no manifold. Bodies that touch along an edge or a face, open shells,
//! intersecting parts and triangles wound either way are all fine. Here the
//! soup is welded (corners in one cell of [`MERGE_MM`] become one vertex, at
//! the first such corner's position), and what projects to nothing or to the
//! same thing twice is dropped: degenerate triangles (two corners welded, or
//! a height under [`MERGE_MM`]: a sliver whose far corner is less than the
//! weld tolerance off its longest edge) and duplicates (the same three
//! welded corners, in any order or winding) anywhere in the model. A part
//! whose triangle duplicates another part's keeps it: the part lists point
//! at the one kept.
//!
//! # Units
//! mm (the model is scaled before it is cleaned).

use super::model::Model3;
use crate::num::{to_i64, to_u32};
use rustc_hash::FxHashMap;

/// Corners in one cell of this size are one vertex, and a triangle less
/// high than this is degenerate, mm.
pub const MERGE_MM: f64 = 1e-3;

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

/// Welds `model`, drops its degenerate and duplicate triangles and
/// renumbers the parts' triangle lists. Positions are kept; triangles point
/// at the first position of each weld cell.
pub(crate) fn clean(model: &mut Model3) -> Repairs {
    let weld = weld(&model.positions);
    let mut repairs = Repairs {
        total: model.triangles.len(),
        ..Repairs::default()
    };
    // Every listing of a triangle by a part that is not degenerate, in
    // order: (part, welded corners), and (sorted corners, listing number).
    let mut listings: Vec<(usize, [u32; 3])> = Vec::with_capacity(model.triangles.len());
    let mut keys: Vec<([u32; 3], u32)> = Vec::with_capacity(model.triangles.len());
    for (p, part) in model.parts.iter().enumerate() {
        for &t in &part.triangles {
            let tri = model.triangles[t].map(|i| weld[i as usize]);
            if tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2] || sliver(model, tri) {
                repairs.degenerate += 1;
                continue;
            }
            let mut c = tri;
            c.sort_unstable();
            keys.push((c, to_u32(listings.len())));
            listings.push((p, tri));
        }
    }
    drop(weld);
    // The first listing of each triangle stands for all of them.
    keys.sort_unstable();
    let mut first_of: Vec<u32> = vec![0; listings.len()];
    for group in keys.chunk_by(|a, b| a.0 == b.0) {
        for k in group {
            first_of[k.1 as usize] = group[0].1;
        }
    }
    drop(keys);
    let mut kept: Vec<[u32; 3]> = Vec::with_capacity(listings.len());
    // Per listing, its triangle's index in `kept`; per kept triangle, the
    // last part that lists it.
    let mut kept_of: Vec<usize> = vec![0; listings.len()];
    let mut last_part: Vec<usize> = Vec::with_capacity(listings.len());
    let mut lists: Vec<Vec<usize>> = vec![Vec::new(); model.parts.len()];
    for (l, &(p, tri)) in listings.iter().enumerate() {
        let first = first_of[l] as usize;
        if first == l {
            kept_of[l] = kept.len();
            lists[p].push(kept.len());
            last_part.push(p);
            kept.push(tri);
            continue;
        }
        repairs.duplicate += 1;
        let k = kept_of[first];
        kept_of[l] = k;
        if last_part[k] != p {
            last_part[k] = p;
            lists[p].push(k);
        }
    }
    for (part, list) in model.parts.iter_mut().zip(lists) {
        part.triangles = list;
    }
    model.triangles = kept;
    repairs
}

/// Per position, the first position in its weld cell of [`MERGE_MM`].
fn weld(positions: &[[f64; 3]]) -> Vec<u32> {
    let key = |p: [f64; 3]| p.map(|v| to_i64((v / MERGE_MM).round()));
    // Not reserved for every position: a triangle soup repeats each corner
    // about six times, and a table sized for all of them would not fit a cache.
    let mut first: FxHashMap<[i64; 3], u32> = FxHashMap::default();
    (0..positions.len())
        .map(|i| *first.entry(key(positions[i])).or_insert(to_u32(i)))
        .collect()
}

/// Whether triangle `t` of `model` is less high than [`MERGE_MM`] over its
/// longest edge.
fn sliver(model: &Model3, t: [u32; 3]) -> bool {
    let [a, b, c] = t.map(|i| model.positions[i as usize]);
    let d = |p: [f64; 3], q: [f64; 3]| [q[0] - p[0], q[1] - p[1], q[2] - p[2]];
    let norm = |v: [f64; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    let (u, v) = (d(a, b), d(a, c));
    let twice_area = norm([
        u[1] * v[2] - u[2] * v[1],
        u[2] * v[0] - u[0] * v[2],
        u[0] * v[1] - u[1] * v[0],
    ]);
    let longest = norm(u).max(norm(v)).max(norm(d(b, c)));
    twice_area < MERGE_MM * longest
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

    #[test]
    fn regression_a_long_sliver_is_degenerate_though_its_area_is_not_tiny() {
        // 76 mm long, 2e-6 mm high: area 7.6e-5 mm², far above any
        // absolute threshold, but it projects to a line.
        let mut m = model(
            vec![
                [0.0, 0.0, 0.0],
                [76.0, 0.0, 0.0],
                [38.0, 2e-6, 0.0],
                [0.0, 10.0, 0.0],
            ],
            vec![[0, 1, 2], [0, 1, 3]],
        );
        let r = clean(&mut m);
        assert_eq!(r.degenerate, 1);
        assert_eq!(m.triangles, vec![[0, 1, 3]]);
    }

    #[test]
    fn near_corners_are_welded_to_the_first() {
        let mut m = model(
            vec![
                [0.0, 0.0, 0.0],
                [10.0, 0.0, 0.0],
                [0.0, 10.0, 0.0],
                [10.0, 0.0, 0.0001],
                [0.0001, 10.0, 0.0],
                [10.0, 10.0, 0.0],
            ],
            vec![[0, 1, 2], [3, 5, 4]],
        );
        assert!(!clean(&mut m).any());
        assert_eq!(m.triangles, vec![[0, 1, 2], [1, 5, 2]]);
    }

    #[test]
    fn regression_duplicates_across_parts_are_counted_and_both_parts_keep_them() {
        // Two parts of one name (an OBJ's repeated `g` block) listing the
        // same triangle, and a third listing it twice.
        let mut m = model(
            vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            vec![[0, 1, 2], [1, 2, 0], [0, 2, 1], [0, 1, 2]],
        );
        m.parts = [vec![0], vec![1], vec![2, 3]]
            .into_iter()
            .map(|t| MeshPart {
                names: vec!["grip".into()],
                triangles: t,
            })
            .collect();
        let r = clean(&mut m);
        assert_eq!((r.degenerate, r.duplicate), (0, 3));
        assert_eq!(m.triangles.len(), 1);
        let lists: Vec<&[usize]> = m.parts.iter().map(|p| &p.triangles[..]).collect();
        assert_eq!(lists, vec![&[0][..], &[0][..], &[0][..]]);
    }
}
