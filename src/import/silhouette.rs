//! The filled outline a triangle soup projects to on the handle plane
//! (Fujinawa et al. 2017, Sec. 5.1: the target is the object's silhouette).
//!
//! The outline is the union `U` of the projected triangles with its holes
//! filled, `fill(U)`. Two facts make it exact and linear in the triangles:
//!
//! 1. **Only rim triangles matter.** An edge whose triangles put their third
//!    corners on both sides of it (in projection) lies inside `U` along its
//!    whole length. The boundary of the outside of `U` therefore lies on the
//!    other edges, the *rim* edges (mesh boundaries, folds of the surface
//!    where it turns away from the plane, non-manifold edges with every
//!    triangle on one side), and the outside of `U` is the outside of the
//!    union of the triangles that have a rim edge:
//!    `fill(U) = fill(∪ rim triangles)`. On a closed scan these are the
//!    triangles along its silhouette; winding plays no part, so flipped
//!    triangles change nothing. Edges are found by vertex index: the mesh
//!    must be welded (`Model3::load` welds every model it reads); an
//!    unwelded soup is still exact, only every edge is a rim edge.
//! 2. **Holes can be dropped early.** `fill(A ∪ B) = fill(fill A ∪ fill B)`,
//!    so the rim triangles are unioned in a cascade: sorted along a Morton
//!    curve of their centroids, unioned in leaves of [`LEAF`], then merged
//!    pairwise up a balanced tree, every partial union keeping only its outer
//!    rings. Each Clipper2 call sees two neighbouring pieces' boundaries,
//!    never every edge of the model at once.
//!
//! Rim triangles often touch only at a corner (a border row of a grid, a
//! scan with triangles missing), and a polygon library sees a ring of
//! pieces touching at points as separate pieces, not as a ring around a
//! hole. So each triangle is grown first, to its Minkowski sum with the
//! square of half-side [`CLOSING_MM`] (a convex polygon of at most seven
//! corners, made here; a triangle too thin for Clipper2's grid grows as
//! well as any), and the filled union is shrunk by [`CLOSING_MM`] at the
//! end (mitred joins, so concave corners come back sharp): a closing. It
//! fills gaps narrower than twice [`CLOSING_MM`] and otherwise stays within
//! twice it of the exact filled union: an edge not along an axis stands out
//! by up to 0.42 × [`CLOSING_MM`] (the square reaches √2 times as far along
//! a diagonal as the shrink takes back), a concave corner sharper than 60°
//! is cut square at twice it; all up to Clipper2's grid ([`Milli`],
//! 0.001 mm).
//!
//! # Units
//! mm, handle frame.

use super::buckets::bucketed;
use crate::error::{Error, Result};
use crate::geometry::offset::{from_paths, to_paths};
use crate::geometry::polygon::orient;
use crate::geometry::{Point, Ring};
use crate::outline::MAX_EXTENT_MM;
use clipper2::{EndType, FillRule, JoinType, Milli, Paths};

/// Rim triangles unioned in one Clipper2 call at the cascade's leaves.
pub const LEAF: usize = 256;
/// Fewest polygons a leaf is halved down to where they overlap.
pub const MIN_LEAF: usize = 16;
/// Cover depth (the polygons' summed area over their bounding box's) above
/// which a leaf is halved.
pub const MAX_LEAF_OVERLAP: f64 = 2.5;
/// Radius of the closing: each triangle is grown by the square of this
/// half-side before the union and the union shrunk by it after, mm.
pub const CLOSING_MM: f64 = 0.01;
/// The shrink's miter limit, 2 (a corner sharper than that is cut square at
/// twice [`CLOSING_MM`]), as `clipper2` 0.6 takes it: it scales the limit
/// like a length, by the [`Milli`] factor 1000.
const MITER_LIMIT_SCALED: f64 = 2.0 / 1000.0;
/// A projected triangle of less than this twice-signed-area is a segment
/// or a point and covers nothing, mm².
pub const MIN_PROJECTED_AREA2_MM2: f64 = 1e-9;

/// The filled projection of a soup.
#[derive(Debug, Clone, PartialEq)]
pub struct Silhouette {
    /// Disjoint filled rings, counter-clockwise, the largest area first.
    pub rings: Vec<Ring>,
    /// Triangles that project to a region (not to a segment or a point).
    pub projected: usize,
    /// Of those, the triangles around the rim: the ones unioned.
    pub rim: usize,
}

/// A part standing at several places: its triangles and, for each copy,
/// the move on the plane that places it.
///
/// # Units
/// mm, handle frame.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Copies {
    /// The part's triangles, indices into the soup's triangles.
    pub triangles: Vec<u32>,
    /// The moves of its copies, `#copies`.
    pub offsets: Vec<Point>,
}

/// The filled union of `triangles` (indices into `points`, the corners
/// projected on the plane), of each of `copies` at every one of its moves
/// (beyond its triangles where they are, which `triangles` holds) and of
/// the rings in `extra` (counter-clockwise).
///
/// A copied part is unioned once, grown, and its union placed at each move:
/// the union of the grown copies is the union of the grown triangles at
/// every place (up to Clipper2's grid), at the cost of one copy's triangles
/// and a union of the copies' outlines.
///
/// Errors when a projected corner lies beyond ±[`MAX_EXTENT_MM`] (before any
/// union is made) or nothing projects to a region.
pub fn filled_outline(
    points: &[Point],
    triangles: &[[u32; 3]],
    copies: &[Copies],
    extra: &[Ring],
) -> Result<Silhouette> {
    let all: Vec<u32> = (0..crate::num::to_u32(triangles.len())).collect();
    let kept = projecting(points, triangles, &all, &[[0.0; 2]])?;
    let copied: Vec<(Vec<u32>, &Copies)> = copies
        .iter()
        .map(|c| Ok((projecting(points, triangles, &c.triangles, &c.offsets)?, c)))
        .collect::<Result<_>>()?;
    let mut projected = kept.len();
    for (k, c) in &copied {
        projected += k.len() * c.offsets.len();
    }
    if projected == 0 {
        return Err(Error::invalid(
            "target",
            "the model projects to nothing on the handle plane (is the handle plane's normal along the handle?)",
        ));
    }
    let rim = rim_triangles(points, triangles, &kept);
    let mut rim_count = rim.len();
    let mut pieces: Vec<Paths<Milli>> = leaves(points, triangles, rim)?;
    for (kept, c) in copied {
        let rim = rim_triangles(points, triangles, &kept);
        rim_count += rim.len() * c.offsets.len();
        let one = cascade(leaves(points, triangles, rim)?)?;
        pieces.extend(placed(&one, &c.offsets)?);
    }
    let mut root = cascade(pieces)?;
    root.push(grown(to_paths(extra), CLOSING_MM));
    let mut rings = disjoint(root, CLOSING_MM)?;
    rings.sort_by(|a, b| ring_area(b).total_cmp(&ring_area(a)));
    Ok(Silhouette {
        rings,
        projected,
        rim: rim_count,
    })
}

/// The triangles of `of` that project to a region, refused when a corner
/// at any of `moves` lies beyond ±[`MAX_EXTENT_MM`].
fn projecting(
    points: &[Point],
    triangles: &[[u32; 3]],
    of: &[u32],
    moves: &[Point],
) -> Result<Vec<u32>> {
    let (mut lo, mut hi) = ([f64::MAX; 2], [f64::MIN; 2]);
    for d in moves {
        for k in 0..2 {
            lo[k] = lo[k].min(d[k]);
            hi[k] = hi[k].max(d[k]);
        }
    }
    let mut kept: Vec<u32> = Vec::with_capacity(of.len());
    for &t in of {
        let [a, b, c] = triangles[t as usize].map(|i| points[i as usize]);
        if orient(a, b, c).abs() < MIN_PROJECTED_AREA2_MM2 {
            continue;
        }
        for p in [a, b, c] {
            let reach = [0, 1].map(|k| (p[k] + lo[k]).abs().max((p[k] + hi[k]).abs()));
            if !(reach[0] <= MAX_EXTENT_MM && reach[1] <= MAX_EXTENT_MM) {
                let far = [0, 1].map(|k| {
                    if (p[k] + lo[k]).abs() > (p[k] + hi[k]).abs() {
                        p[k] + lo[k]
                    } else {
                        p[k] + hi[k]
                    }
                });
                return Err(Error::invalid(
                    "target",
                    format!(
                        "the model projects to ({:.0}, {:.0}) mm from the handle, beyond ±{MAX_EXTENT_MM} mm (are the model's units right?)",
                        far[0], far[1]
                    ),
                ));
            }
        }
        kept.push(t);
    }
    Ok(kept)
}

/// `pieces` unioned pairwise up a balanced tree, holes dropped; each
/// level's pairs on two threads ([`in_halves`]).
fn cascade(mut pieces: Vec<Paths<Milli>>) -> Result<Paths<Milli>> {
    while pieces.len() > 1 {
        let mut pairs = Vec::with_capacity(pieces.len().div_ceil(2));
        let mut it = pieces.into_iter();
        while let Some(a) = it.next() {
            pairs.push((a, it.next()));
        }
        pieces = in_halves(pairs, |(a, b)| match b {
            Some(b) => outer_union(&a, Some(&b)),
            None => Ok(a),
        })?;
    }
    Ok(pieces.pop().unwrap_or_else(|| Paths::new(vec![])))
}

/// Fewest items [`in_halves`] splits between two threads.
const MIN_SPLIT: usize = 8;

/// `f` of each of `items`, in order: the second half on a thread of its own
/// when there are at least [`MIN_SPLIT`] (the unions of the leaves and of
/// each level are independent, and Clipper2 keeps no shared state).
fn in_halves<T: Send, R: Send>(
    mut items: Vec<T>,
    f: impl Fn(T) -> Result<R> + Sync,
) -> Result<Vec<R>> {
    if items.len() < MIN_SPLIT {
        return items.into_iter().map(&f).collect();
    }
    let second = items.split_off(items.len() / 2);
    let f = &f;
    let (a, b) = std::thread::scope(|s| {
        let b = s.spawn(move || second.into_iter().map(f).collect::<Result<Vec<R>>>());
        let a = items.into_iter().map(f).collect::<Result<Vec<R>>>();
        (a, b.join())
    });
    let mut a = a?;
    a.extend(b.map_err(|_| Error::Internal("a union thread panicked".into()))??);
    Ok(a)
}

/// `one` (outer rings) placed at each of `moves`, in Morton order of the
/// moves, unioned [`LEAF`] corners' worth of copies at a time (halved
/// where they stack, as [`leaf_union`] does).
fn placed(one: &Paths<Milli>, moves: &[Point]) -> Result<Vec<Paths<Milli>>> {
    let corners: usize = one.iter().map(|p| p.len()).sum();
    if corners == 0 || moves.is_empty() {
        return Ok(vec![]);
    }
    let per_leaf = (LEAF * 7 / corners).max(1);
    let order = morton_order(moves.iter().copied());
    in_halves(order.chunks(per_leaf).collect(), |chunk| {
        let polygons: Vec<Vec<(f64, f64)>> = chunk
            .iter()
            .flat_map(|&(_, k)| {
                let d = moves[k as usize];
                one.translate(d[0], d[1])
                    .iter()
                    .map(|p| p.clone().into())
                    .collect::<Vec<_>>()
            })
            .collect();
        leaf_union(polygons)
    })
}

/// The filled union of `rings` (any orientation, crossing themselves or not),
/// closed by `closing_mm` as [`filled_outline`]'s is by [`CLOSING_MM`]:
/// disjoint rings, counter-clockwise, the largest first. Rings that touch or
/// nearly touch (closer than twice `closing_mm`) come out fused.
pub fn filled_rings(rings: &[Ring], closing_mm: f64) -> Result<Vec<Ring>> {
    let union = outer_union(&to_paths(rings), None)?;
    let mut rings = disjoint(grown(union, closing_mm), closing_mm)?;
    rings.sort_by(|a, b| ring_area(b).total_cmp(&ring_area(a)));
    Ok(rings)
}

/// Twice the signed area of a ring, mm².
fn ring_area(r: &Ring) -> f64 {
    crate::geometry::polygon::signed_area2(r)
}

/// The triangles of `kept` with a rim edge: an edge that is not crossed
/// (its triangles' third corners all on one side of it, or it has one
/// triangle). Edges are grouped by their lower vertex ([`bucketed`]), then
/// by the higher one within each group.
fn rim_triangles(points: &[Point], triangles: &[[u32; 3]], kept: &[u32]) -> Vec<u32> {
    let Some(first) = kept.iter().flat_map(|&t| triangles[t as usize]).min() else {
        return vec![];
    };
    let last = kept
        .iter()
        .flat_map(|&t| triangles[t as usize])
        .max()
        .unwrap_or(first);
    // Per edge of listing k: (its higher vertex, k, side bit), by its lower
    // vertex; side 1 when the third corner lies left of the edge from its
    // lower to its higher vertex, 2 when right.
    let sides = |tri: [u32; 3]| [(tri[0], tri[1]), (tri[1], tri[2]), (tri[2], tri[0])];
    let lows = kept
        .iter()
        .flat_map(|&t| sides(triangles[t as usize]).map(|(i, j)| (i.min(j) - first) as usize));
    let edges = kept.iter().enumerate().flat_map(|(k, &t)| {
        let tri = triangles[t as usize];
        let [a, b, c] = tri.map(|i| points[i as usize]);
        let left = orient(a, b, c) > 0.0;
        let k = crate::num::to_u32(k);
        sides(tri).map(move |(i, j)| {
            let (lo, hi, side) = if i < j { (i, j, left) } else { (j, i, !left) };
            ((lo - first) as usize, (hi, k, if side { 1u8 } else { 2 }))
        })
    });
    let (mut edges, start) = bucketed((last - first) as usize + 1, lows, edges);
    let mut is_rim = vec![false; kept.len()];
    for w in start.windows(2) {
        let group = &mut edges[w[0] as usize..w[1] as usize];
        group.sort_unstable_by_key(|e| e.0);
        for same in group.chunk_by(|a, b| a.0 == b.0) {
            if same.iter().fold(0u8, |s, e| s | e.2) != 3 {
                for e in same {
                    is_rim[e.1 as usize] = true;
                }
            }
        }
    }
    kept.iter()
        .zip(is_rim)
        .filter_map(|(&t, rim)| rim.then_some(t))
        .collect()
}

/// The rim triangles sorted along a Morton curve of their centroids and
/// unioned [`LEAF`] at a time, outer rings only.
fn leaves(points: &[Point], triangles: &[[u32; 3]], rim: Vec<u32>) -> Result<Vec<Paths<Milli>>> {
    let centroid = |t: u32| {
        let [a, b, c] = triangles[t as usize].map(|i| points[i as usize]);
        [(a[0] + b[0] + c[0]) / 3.0, (a[1] + b[1] + c[1]) / 3.0]
    };
    let order = morton_order(rim.iter().map(|&t| centroid(t)));
    in_halves(order.chunks(LEAF).collect(), |chunk| {
        let grown: Vec<Vec<(f64, f64)>> = chunk
            .iter()
            .map(|&(_, k)| {
                let corners = triangles[rim[k as usize] as usize].map(|i| points[i as usize]);
                square_sum(corners, CLOSING_MM)
                    .iter()
                    .map(|p| (p[0], p[1]))
                    .collect()
            })
            .collect();
        leaf_union(grown)
    })
}

/// The indices of `points` sorted along a Morton curve over their bounding
/// box: `(code, index)`.
fn morton_order(points: impl Iterator<Item = Point> + Clone) -> Vec<(u32, u32)> {
    let (mut lo, mut hi) = ([f64::MAX; 2], [f64::MIN; 2]);
    for c in points.clone() {
        for k in 0..2 {
            lo[k] = lo[k].min(c[k]);
            hi[k] = hi[k].max(c[k]);
        }
    }
    let cell = |k: usize, v: f64| {
        let span = (hi[k] - lo[k]).max(1e-9);
        crate::num::to_u32(crate::num::to_usize(((v - lo[k]) / span * 65535.0).round()))
    };
    let mut order: Vec<(u32, u32)> = points
        .enumerate()
        .map(|(k, c)| (morton(cell(0, c[0]), cell(1, c[1])), crate::num::to_u32(k)))
        .collect();
    order.sort_unstable();
    order
}

/// The union of `polygons` (convex, counter-clockwise, in Morton order),
/// holes dropped. Where they overlap more than [`MAX_LEAF_OVERLAP`] deep
/// (instanced copies stacked on each other), a union costs their many
/// crossings, so the leaf is halved down to [`MIN_LEAF`] and its halves
/// merged.
fn leaf_union(polygons: Vec<Vec<(f64, f64)>>) -> Result<Paths<Milli>> {
    if polygons.len() > MIN_LEAF && overlap(&polygons) > MAX_LEAF_OVERLAP {
        let mut left = polygons;
        let right = left.split_off(left.len() / 2);
        let (a, b) = (leaf_union(left)?, leaf_union(right)?);
        return outer_union(&a, Some(&b));
    }
    outer_union(&Paths::from(polygons), None)
}

/// How many times over `polygons` cover their bounding box: the sum of
/// their areas over its area.
fn overlap(polygons: &[Vec<(f64, f64)>]) -> f64 {
    let (mut lo, mut hi) = ([f64::MAX; 2], [f64::MIN; 2]);
    let mut sum = 0.0;
    for poly in polygons {
        let n = poly.len();
        for (k, p) in poly.iter().enumerate() {
            lo = [lo[0].min(p.0), lo[1].min(p.1)];
            hi = [hi[0].max(p.0), hi[1].max(p.1)];
            let q = poly[(k + 1) % n];
            sum += p.0 * q.1 - q.0 * p.1;
        }
    }
    sum / 2.0 / ((hi[0] - lo[0]) * (hi[1] - lo[1])).max(1e-12)
}

/// The Minkowski sum of a triangle (either winding, or degenerate) with the
/// square `[-h, h]²`: the convex hull of its corners moved to the square's
/// corners (Andrew's monotone chain), counter-clockwise, at most 7 points.
fn square_sum(triangle: [Point; 3], h: f64) -> Vec<Point> {
    let mut p: Vec<Point> = triangle
        .iter()
        .flat_map(|c| [[-h, -h], [h, -h], [h, h], [-h, h]].map(|d| [c[0] + d[0], c[1] + d[1]]))
        .collect();
    p.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    let mut hull: Vec<Point> = Vec::with_capacity(8);
    for pass in 0..2 {
        let start = hull.len();
        for &q in &p {
            while hull.len() >= start + 2
                && orient(hull[hull.len() - 2], hull[hull.len() - 1], q) <= 0.0
            {
                hull.pop();
            }
            hull.push(q);
        }
        hull.pop();
        if pass == 0 {
            p.reverse();
        }
    }
    hull
}

/// `paths` grown by `by_mm` (square joins), holes dropped.
fn grown(paths: Paths<Milli>, by_mm: f64) -> Paths<Milli> {
    outer(&paths.inflate(by_mm, JoinType::Square, EndType::Polygon, 2.0))
}

/// Interleaves the bits of two 16-bit cell numbers.
fn morton(x: u32, y: u32) -> u32 {
    let spread = |mut v: u32| {
        v &= 0xffff;
        v = (v | (v << 8)) & 0x00ff_00ff;
        v = (v | (v << 4)) & 0x0f0f_0f0f;
        v = (v | (v << 2)) & 0x3333_3333;
        (v | (v << 1)) & 0x5555_5555
    };
    spread(x) | (spread(y) << 1)
}

/// The union of `a` and `b` (non-zero rule), holes kept.
fn union(a: &Paths<Milli>, b: Option<&Paths<Milli>>) -> Result<Paths<Milli>> {
    let clip = b.cloned().unwrap_or_else(|| Paths::new(vec![]));
    a.to_clipper_subject()
        .add_clip(clip)
        .union(FillRule::NonZero)
        .map_err(|e| Error::Internal(format!("clipper union: {e:?}")))
}

/// The outer (counter-clockwise) rings of `paths`: its holes dropped.
fn outer(paths: &Paths<Milli>) -> Paths<Milli> {
    paths
        .iter()
        .filter(|p| p.signed_area() > 0.0)
        .cloned()
        .collect()
}

/// The union of `a` and `b` (non-zero rule), its holes dropped.
fn outer_union(a: &Paths<Milli>, b: Option<&Paths<Milli>>) -> Result<Paths<Milli>> {
    Ok(outer(&union(a, b)?))
}

/// Outer rings of `paths` unioned until none lies inside another (each pass
/// drops the holes, the next absorbs the islands that lay in them), then
/// shrunk by `by_mm`.
fn disjoint(mut paths: Paths<Milli>, by_mm: f64) -> Result<Vec<Ring>> {
    for _ in 0..64 {
        let all = union(&paths, None)?;
        paths = outer(&all);
        if paths.len() == all.len() {
            let shrunk = paths.inflate(
                -by_mm,
                JoinType::Miter,
                EndType::Polygon,
                MITER_LIMIT_SCALED,
            );
            return Ok(from_paths(&outer(&shrunk)));
        }
    }
    Err(Error::Internal(
        "the projected outline's rings still nest after 64 unions".into(),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn area(r: &Ring) -> f64 {
        ring_area(r) / 2.0
    }

    /// A grid of `n × n` squares, two triangles each, over `[0, size]²`,
    /// welded, with the triangles whose index `skip` accepts missing.
    fn sheet(n: u32, size: f64, skip: impl Fn(usize) -> bool) -> (Vec<Point>, Vec<[u32; 3]>) {
        let id = |i: u32, j: u32| i * (n + 1) + j;
        let points = (0..=n)
            .flat_map(|i| (0..=n).map(move |j| [f64::from(j), f64::from(i)]))
            .map(|p: [f64; 2]| p.map(|v| v * size / f64::from(n)))
            .collect();
        let mut tris = Vec::new();
        for i in 0..n {
            for j in 0..n {
                let (a, b, c, d) = (id(i, j), id(i, j + 1), id(i + 1, j + 1), id(i + 1, j));
                tris.push([a, b, c]);
                tris.push([a, c, d]);
            }
        }
        let tris = tris
            .into_iter()
            .enumerate()
            .filter(|(k, _)| !skip(*k))
            .map(|(_, t)| t)
            .collect();
        (points, tris)
    }

    #[test]
    fn a_welded_sheet_unions_only_its_border_triangles() {
        let (p, t) = sheet(20, 100.0, |_| false);
        let s = filled_outline(&p, &t, &[], &[]).unwrap();
        assert_eq!(s.projected, 800);
        // 4 × 20 border squares, fewer where corners share; each has one or
        // two border triangles.
        assert!(s.rim < 160, "{} rim triangles", s.rim);
        assert_eq!(s.rings.len(), 1);
        assert!((area(&s.rings[0]) - 10_000.0).abs() < 0.05);
    }

    #[test]
    fn holes_are_filled_and_winding_does_not_matter() {
        // Every third triangle inside the border row missing (many meet
        // their neighbours only at corners), every fifth flipped: one
        // filled square.
        let inner = |k: usize| {
            let (i, j) = (k / 2 / 30, k / 2 % 30);
            (1..29).contains(&i) && (1..29).contains(&j)
        };
        let (p, mut t) = sheet(30, 90.0, |k| k % 3 == 1 && inner(k));
        for (k, tri) in t.iter_mut().enumerate() {
            if k % 5 == 0 {
                tri.swap(1, 2);
            }
        }
        let s = filled_outline(&p, &t, &[], &[]).unwrap();
        assert_eq!(s.rings.len(), 1);
        assert!(
            (area(&s.rings[0]) - 8100.0).abs() < 0.05,
            "{}",
            area(&s.rings[0])
        );
    }

    #[test]
    fn islands_in_holes_are_absorbed_and_apart_pieces_kept() {
        // A frame (a square with a square hole), a small square inside its
        // hole, and a square apart: two disjoint filled rings.
        let mut points = Vec::new();
        let mut tris = Vec::new();
        // The frame as four bars.
        for r in [
            [0.0, 0.0, 100.0, 10.0],
            [0.0, 90.0, 100.0, 100.0],
            [0.0, 0.0, 10.0, 100.0],
            [90.0, 0.0, 100.0, 100.0],
            [40.0, 40.0, 60.0, 60.0],
            [200.0, 0.0, 230.0, 30.0],
        ] {
            let k = crate::num::to_u32(points.len());
            points.extend([[r[0], r[1]], [r[2], r[1]], [r[2], r[3]], [r[0], r[3]]]);
            tris.push([k, k + 1, k + 2]);
            tris.push([k, k + 2, k + 3]);
        }
        let s = filled_outline(&points, &tris, &[], &[]).unwrap();
        assert_eq!(s.rings.len(), 2);
        assert!((area(&s.rings[0]) - 10_000.0).abs() < 0.05);
        assert!((area(&s.rings[1]) - 900.0).abs() < 0.05);
    }

    #[test]
    fn far_corners_are_refused_before_any_union() {
        let p = vec![[0.0, 0.0], [1.0, 0.0], [0.0, 4000.0]];
        let e = filled_outline(&p, &[[0, 1, 2]], &[], &[]).unwrap_err();
        assert!(e.is_user_error());
        assert!(e.to_string().contains("beyond ±3000 mm"), "{e}");
    }

    #[test]
    fn the_extra_rings_are_unioned_in() {
        let p = vec![[0.0, 0.0], [10.0, 0.0], [0.0, 10.0]];
        let rect: Ring = vec![[-5.0, -5.0], [5.0, -5.0], [5.0, 5.0], [-5.0, 5.0]];
        let s = filled_outline(&p, &[[0, 1, 2]], &[], &[rect]).unwrap();
        assert_eq!(s.rings.len(), 1);
        // Triangle 50, square 100, overlap the square's quarter 25; the
        // 14 mm of diagonal edge stand out by up to 0.0042 mm.
        assert!(
            (area(&s.rings[0]) - 125.0).abs() < 0.07,
            "{}",
            area(&s.rings[0])
        );
    }
}
