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
//! at the one kept. A part's copies in one weld cell of each other or of its
//! own place are one copy; the counts are of triangles at every place they
//! stand (a copied part's triangle counts once per place). A copy that
//! lands on another part's triangles is kept and not counted: finding it
//! would cost the written-out soup the copies spare, and it changes no
//! outline.
//!
//! # Units
//! mm (the model is scaled before it is cleaned).

use super::buckets::bucketed;
use super::model::Model3;
use crate::num::{round_to_i64, to_u32};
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
/// renumbers the parts' triangle lists. The positions left are those the
/// kept triangles use, the first position of each weld cell, in the order
/// the triangles first use them.
pub(crate) fn clean(model: &mut Model3) -> Repairs {
    // Positions no triangle uses (an OBJ may list millions it never
    // references) are dropped first, so the weld hashes only the used.
    drop_unused(model);
    // The positions become the weld cells' first ones at once, so that
    // every array indexed by vertex below is as long as the welded model's.
    let (weld, cells) = weld(&model.positions);
    model.positions = cells;
    let mut repairs = Repairs {
        total: model.placed_triangle_count(),
        ..Repairs::default()
    };
    // Every listing of a triangle by a part that is not degenerate, in
    // order: (part, welded corners).
    let mut listings: Vec<(usize, [u32; 3])> = Vec::with_capacity(model.triangles.len());
    for (p, part) in model.parts.iter().enumerate() {
        for &t in &part.triangles {
            let tri = model.triangles[t].map(|i| weld[i as usize]);
            if tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2] || sliver(model, tri) {
                repairs.degenerate += part.places();
                continue;
            }
            listings.push((p, tri));
        }
    }
    drop(weld);
    // The first listing of each triangle stands for all of them: listings
    // grouped by their lowest corner (`bucketed`), then by the other two.
    let sorted = listings.iter().enumerate().map(|(l, &(_, tri))| {
        let mut c = tri;
        c.sort_unstable();
        (c[0] as usize, (c[1], c[2], to_u32(l)))
    });
    let lowest = listings
        .iter()
        .map(|(_, tri)| tri[0].min(tri[1]).min(tri[2]) as usize);
    let (mut keys, start) = bucketed(model.positions.len(), lowest, sorted);
    let mut first_of: Vec<u32> = vec![0; listings.len()];
    for w in start.windows(2) {
        let group = &mut keys[w[0] as usize..w[1] as usize];
        group.sort_unstable();
        for same in group.chunk_by(|a, b| (a.0, a.1) == (b.0, b.1)) {
            for k in same {
                first_of[k.2 as usize] = same[0].2;
            }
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
        // A part's own duplicate stands at each of its places; another
        // part's, at the one place they share.
        repairs.duplicate += if listings[first].0 == p {
            model.parts[p].places()
        } else {
            1
        };
        let k = kept_of[first];
        kept_of[l] = k;
        if last_part[k] != p {
            last_part[k] = p;
            lists[p].push(k);
        }
    }
    for (part, list) in model.parts.iter_mut().zip(lists) {
        part.triangles = list;
        let copies = distinct_copies(&part.copies_mm);
        repairs.duplicate += (part.copies_mm.len() - copies.len()) * part.triangles.len();
        part.copies_mm = copies;
    }
    model.triangles = kept;
    compact(model);
    repairs
}

/// Drops the positions no triangle uses, keeping the others in their
/// order (so the weld meets them as before), renumbering the triangles;
/// nothing when every position is used.
fn drop_unused(model: &mut Model3) {
    let mut new_of = vec![u32::MAX; model.positions.len()];
    for t in &model.triangles {
        for &i in t {
            new_of[i as usize] = 0;
        }
    }
    let used = new_of.iter().filter(|&&k| k == 0).count();
    if used == model.positions.len() {
        return;
    }
    let mut positions = Vec::with_capacity(used);
    for (k, p) in new_of.iter_mut().zip(&model.positions) {
        if *k == 0 {
            *k = to_u32(positions.len());
            positions.push(*p);
        }
    }
    for t in &mut model.triangles {
        for i in t {
            *i = new_of[*i as usize];
        }
    }
    model.positions = positions;
}

/// Drops the positions no triangle uses, renumbering the triangles.
fn compact(model: &mut Model3) {
    let mut new_of = vec![u32::MAX; model.positions.len()];
    let mut positions = Vec::new();
    for t in &mut model.triangles {
        for i in t {
            let k = &mut new_of[*i as usize];
            if *k == u32::MAX {
                *k = to_u32(positions.len());
                positions.push(model.positions[*i as usize]);
            }
            *i = *k;
        }
    }
    model.positions = positions;
}

/// `copies` without the ones in the weld cell of an earlier one or of no
/// move at all, in their order.
fn distinct_copies(copies: &[[f64; 3]]) -> Vec<[f64; 3]> {
    let key = |p: &[f64; 3]| p.map(|v| round_to_i64(v / MERGE_MM));
    let mut seen: rustc_hash::FxHashSet<[i64; 3]> = rustc_hash::FxHashSet::default();
    seen.insert([0; 3]);
    copies
        .iter()
        .filter(|d| seen.insert(key(d)))
        .copied()
        .collect()
}

/// Per position, its weld cell of [`MERGE_MM`] (numbered in the order the
/// cells are first met), and each cell's first position.
fn weld(positions: &[[f64; 3]]) -> (Vec<u32>, Vec<[f64; 3]>) {
    let key = |p: [f64; 3]| p.map(|v| round_to_i64(v / MERGE_MM));
    // Not reserved for every position: a triangle soup repeats each corner
    // about six times, and a table sized for all of them would not fit a cache.
    let mut cell: FxHashMap<[i64; 3], u32> = FxHashMap::default();
    let mut cells = Vec::new();
    let of = positions
        .iter()
        .map(|&p| {
            *cell.entry(key(p)).or_insert_with(|| {
                cells.push(p);
                to_u32(cells.len() - 1)
            })
        })
        .collect();
    (of, cells)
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
            parts: vec![MeshPart::new(vec!["p".into()], (0..n).collect())],
            mm_per_unit: 1.0,
            warnings: vec![],
        }
    }

    /// Regression: an OBJ of 29.5 M vertices and a thousand faces took
    /// 29 s and 4.8 GB, its weld hashing every listed vertex.
    #[test]
    fn regression_positions_no_triangle_uses_are_not_welded() {
        let mut positions: Vec<[f64; 3]> = (0..1000).map(|i| [f64::from(i), 0.5, 0.0]).collect();
        positions.extend([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
        // An unused position within the weld distance of a used one does
        // not stand for it.
        positions.push([1.0, 0.0, 1e-7]);
        let mut m = model(positions, vec![[1000, 1001, 1002]]);
        let r = clean(&mut m);
        assert!(!r.any());
        assert_eq!(
            m.positions,
            vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]
        );
        assert_eq!(m.triangles, vec![[0, 1, 2]]);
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
        // The sliver's far corner is dropped with it.
        assert_eq!(m.triangles, vec![[0, 1, 2]]);
        assert_eq!(m.positions[2], [0.0, 10.0, 0.0]);
        assert_eq!(m.positions.len(), 3);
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
        // Welded to the first corners; the positions left are the four used.
        assert_eq!(m.triangles, vec![[0, 1, 2], [1, 3, 2]]);
        assert_eq!(
            m.positions,
            vec![
                [0.0, 0.0, 0.0],
                [10.0, 0.0, 0.0],
                [0.0, 10.0, 0.0],
                [10.0, 10.0, 0.0]
            ]
        );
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
            .map(|t| MeshPart::new(vec!["grip".into()], t))
            .collect();
        let r = clean(&mut m);
        assert_eq!((r.degenerate, r.duplicate), (0, 3));
        assert_eq!(m.triangles.len(), 1);
        let lists: Vec<&[usize]> = m.parts.iter().map(|p| &p.triangles[..]).collect();
        assert_eq!(lists, vec![&[0][..], &[0][..], &[0][..]]);
    }
}
