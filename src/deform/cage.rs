//! The cage deformation (`--deform bbw`, the default): bounded biharmonic
//! weights on a triangulation of the outline (Jacobson et al. 2011), one
//! control holding the handle (and what lies beyond its far end when the
//! bound holds it), cage controls in mirror pairs on the rest, each with an
//! affine transform fitted to the [`Squeeze`] map; vertices follow by linear
//! blend skinning, `v' = Σ_j ŵ_j(v) T_j v` (Jacobson et al. 2011, Eq. 1;
//! Fujinawa et al. 2017, Sec. 5.2). Where a fit flips a triangle, its
//! vertices weigh more and the fit repeats; where the skinned outline still
//! overshoots Ω, the map aims that much further inside and the pass repeats.
//!
//! # Units
//! mm, handle frame.

use super::skinning::{self, skin, Affine, Normal, IDENTITY};
use super::squeeze::Squeeze;
use super::trimesh::TriMesh;
use super::{bbw, overshoot, DeformOptions, Deformed, Method, Rig};
use super::{BOUND_TOLERANCE_MM, MAX_PROJECTION_MM};
use crate::error::{Error, Result};
use crate::geometry::{Point, Ring};
use crate::outline::{Bound, Outline};

/// Fits made at most per pass to unfold flipped triangles.
const MAX_UNFOLD_ROUNDS: usize = 12;
/// How much more a flipped triangle's vertices weigh in the next fit.
const UNFOLD_FACTOR: f64 = 10.0;
/// The most a vertex weighs in the fit (outline vertices start at 1).
const MAX_UNFOLD_WEIGHT: f64 = 1e3;
/// The squeeze map aims at most this fraction of Ω's room beyond the handle
/// inside Ω.
const MAX_AIM_INSIDE: f64 = 0.25;
/// The fixed region holds every vertex within this distance of it, and a
/// handle corner this close to an outline vertex is that vertex, mm: the
/// resolution of outlines (a model's is simplified to 0.05 mm), so an outline
/// that runs a hair outside the handle makes no sliver triangles.
const FIXED_SNAP_MM: f64 = 0.05;
/// Edges of the outline are split to at most this length before the squeeze
/// map's image is taken, mm.
const MAP_IMAGE_EDGE_MM: f64 = 1.0;
/// Cage points keep this far from the fixed region, mm.
const CAGE_CLEARANCE_MM: f64 = 1.0;
/// Cage points are this many times denser by arc length where the squeeze
/// map bends (within [`bend_zone`]) than where it is affine: there one
/// affine transform per point must follow a curved map. Measured on the
/// templates: 1 leaves the skinned outline 0.64 mm and 0.19 rad from the map,
/// 4 leaves 0.23 mm and 0.07 rad.
const CAGE_DENSITY_WHERE_MAP_BENDS: f64 = 4.0;

/// One pass of the cage: its worst overshoot of Ω (mm), the squeeze map, the
/// cage's transforms, the skinned vertices and the outline ring.
type Pass = (f64, Squeeze, Vec<Affine>, Vec<Point>, Ring);

/// A target outline rigged for the cage: its mesh, fixed region, boundary,
/// cage points and bounded biharmonic weights. It depends on the outline,
/// on whether the part beyond the handle's far end is kept and on the
/// options, not on the bound, so one rig serves every bound.
#[derive(Debug, Clone)]
pub struct CageRig {
    mesh: TriMesh,
    fixed: Vec<usize>,
    boundary: Vec<usize>,
    cage: Vec<usize>,
    controls: Vec<Vec<usize>>,
    w: bbw::Weights,
}

/// Rigs `outline`: triangulates it, fixes the handle (and, with `kept`,
/// what lies beyond its far end), places the cage points and solves their
/// weights.
pub(super) fn rig(outline: &Outline, kept: bool, options: &DeformOptions) -> Result<CageRig> {
    let h = outline.handle.rect();
    // Where the outline runs along the handle's sides, its corners become
    // vertices, so the fixed handle region reaches the outline exactly there.
    let corners = [[h[0], h[1]], [h[2], h[1]], [h[2], h[3]], [h[0], h[3]]];
    let mesh = TriMesh::of_outline(&insert_on_edges(&outline.ring, &corners))?;
    let eps = FIXED_SNAP_MM;
    // The fixed region: the handle, and what lies beyond its far end when
    // that is kept; `near_fixed(p, d)`: within `d` of it.
    let near_fixed = |p: Point, d: f64| {
        (p[0] >= h[0] - d && p[0] <= h[2] + d && p[1] >= h[1] - d && p[1] <= h[3] + d)
            || (kept && p[1] < h[1] + d)
    };
    let fixed: Vec<usize> = (0..mesh.vertices.len())
        .filter(|&i| near_fixed(mesh.vertices[i], eps))
        .collect();
    let boundary = mesh.boundary()?;
    let eligible: Vec<usize> = boundary
        .iter()
        .copied()
        .filter(|&i| !near_fixed(mesh.vertices[i], CAGE_CLEARANCE_MM))
        .collect();
    if eligible.len() < 2 {
        return Err(Error::invalid(
            "target",
            "the outline has nothing beside or beyond the handle to deform",
        ));
    }
    let zone = bend_zone(h, options.ramp_mm);
    let cage = cage_points(&mesh.vertices, &eligible, options.cage_points, |a, c| {
        let y = 0.5 * (a[1] + c[1]);
        if y > zone[0] && y < zone[1] {
            CAGE_DENSITY_WHERE_MAP_BENDS
        } else {
            1.0
        }
    });
    let mut controls = vec![fixed.clone()];
    controls.extend(cage.iter().map(|&v| vec![v]));
    let w = bbw::bbw(&mesh, &controls)?;
    Ok(CageRig {
        mesh,
        fixed,
        boundary,
        cage,
        controls,
        w,
    })
}

/// Deforms `outline` into the symmetric bound `b` by the cage of `rig`
/// (made by [`rig`] for this outline, `kept` and options); `kept`: the
/// part beyond the handle's far end stays as it is. The ring is not yet
/// symmetrized or projected onto Ω (see [`super::deform_with`]).
pub(super) fn deform(
    outline: &Outline,
    b: Bound,
    kept: bool,
    options: &DeformOptions,
    rig: &CageRig,
) -> Result<Deformed> {
    let CageRig {
        mesh,
        fixed,
        boundary,
        cage,
        controls,
        w,
    } = rig;
    let (best, passes) = squeeze_passes(outline, b, kept, options, rig)?;
    let Some((worst, map, transforms, deformed, ring)) = best else {
        return Err(Error::Internal("cage deformation made no pass".into()));
    };
    let min_area = (0..mesh.triangles.len())
        .map(|t| mesh.area(t, &deformed))
        .fold(f64::INFINITY, f64::min);
    if min_area <= 0.0 || worst > MAX_PROJECTION_MM {
        let why = if min_area <= 0.0 {
            "a triangle of the cage's mesh flipped".to_string()
        } else {
            format!("the skinned outline overshot the bound by {worst:.3} mm")
        };
        return map_image(outline, b, kept, options, passes, why);
    }
    let distance = |p: Point, q: Point| ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt();
    let handle_displacement_mm = fixed
        .iter()
        .map(|&v| distance(deformed[v], mesh.vertices[v]))
        .fold(0.0, f64::max);
    let map_deviation_mm = boundary
        .iter()
        .map(|&v| distance(deformed[v], map.apply(mesh.vertices[v])))
        .fold(0.0, f64::max);
    Ok(Deformed {
        ring,
        method: Method::Bbw,
        scale: map.far_scale(),
        passes,
        vertices: mesh.vertices.len(),
        triangles: mesh.triangles.len(),
        cage_points: cage.len(),
        min_triangle_area_mm2: min_area,
        handle_displacement_mm,
        map_deviation_mm,
        projection_mm: 0.0,
        map_image: None,
        kept_beyond_far_end: kept,
        map: Some(map),
        rig: Some(Rig {
            vertices: mesh.vertices.clone(),
            triangles: mesh.triangles.clone(),
            controls: controls.clone(),
            weights: w.raw.clone(),
            transforms,
        }),
    })
}

/// The passes of a cage deformation: the squeeze map fitted to the bound,
/// the cage's transforms fitted to the map, the map's aim moved inside Ω
/// where the skinned outline overshoots; the pass that overshot least
/// (`None` when a later pass's map failed before any succeeded) and the
/// number of passes. A bound no map fits on the first pass is the user's
/// error.
fn squeeze_passes(
    outline: &Outline,
    b: Bound,
    kept: bool,
    options: &DeformOptions,
    rig: &CageRig,
) -> Result<(Option<Pass>, usize)> {
    let h = outline.handle.rect();
    let CageRig {
        mesh,
        boundary,
        cage,
        w,
        ..
    } = rig;
    let original: Ring = boundary.iter().map(|&i| mesh.vertices[i]).collect();
    let mut rho = vec![skinning::DEFAULT_INTERIOR_WEIGHT; mesh.vertices.len()];
    for &v in boundary {
        rho[v] = 1.0;
    }
    let mut passes = 0;
    let mut normal = Normal::new(&mesh.vertices, &w.normalized, cage.len() + 1);
    let (mut x_lim, mut y_min, mut y_max) = (b.x_max, b.y_min, b.y_max);
    // The pass that overshot least.
    let mut best: Option<Pass> = None;
    loop {
        passes += 1;
        let fitted =
            Squeeze::fit_in_mode(h, options.ramp_mm, &original, [x_lim, y_min, y_max], kept);
        let map = match fitted {
            Ok(m) => m,
            // The bound itself is the user's to fix.
            Err(e) if passes == 1 => return Err(e),
            // An aim moved inside the bound that no map reaches: keep the
            // best pass so far.
            Err(_) => break,
        };
        let mut guess = vec![IDENTITY];
        guess.extend(cage.iter().map(|&v| map.linearization(mesh.vertices[v])));
        let targets: Vec<Point> = mesh.vertices.iter().map(|&p| map.apply(p)).collect();
        let (transforms, moved) =
            fit_unfolded(mesh, &mut normal, &w.normalized, &targets, &mut rho, &guess)?;
        let ring: Ring = boundary.iter().map(|&i| moved[i]).collect();
        let o = overshoot(&ring, b);
        let worst = o[0].max(o[1]).max(o[2]);
        if best.as_ref().is_none_or(|x| worst < x.0) {
            best = Some((worst, map, transforms, moved, ring));
        }
        if worst <= BOUND_TOLERANCE_MM || passes >= options.max_passes {
            break;
        }
        // The blend of the cage's transforms reaches a little beyond what
        // the map alone does: aim the map that much inside Ω where the
        // outline overshoots, but never by more than MAX_AIM_INSIDE of the
        // room Ω leaves beyond the handle; what remains is projected onto Ω
        // by the caller.
        let step = |o: f64| {
            if o > BOUND_TOLERANCE_MM {
                o + 0.25 * BOUND_TOLERANCE_MM
            } else {
                0.0
            }
        };
        x_lim -= step(o[0]);
        y_max -= step(o[1]);
        y_min += step(o[2]);
        if b.x_max - x_lim > MAX_AIM_INSIDE * (b.x_max - h[2]).max(0.0)
            || b.y_max - y_max > MAX_AIM_INSIDE * (b.y_max - h[3]).max(0.0)
            || y_min - b.y_min > MAX_AIM_INSIDE * (h[1] - b.y_min).max(0.0)
        {
            break;
        }
    }
    Ok((best, passes))
}

/// The fallback when the cage cannot follow the squeeze map into `b`: the
/// outline's image under the map fitted to `b` itself, which is inside Ω at
/// every vertex, the identity on the handle and never folds (see
/// [`Squeeze`]); edges are first split to at most [`MAP_IMAGE_EDGE_MM`] so
/// the straight edges of the image follow the map's curves.
fn map_image(
    outline: &Outline,
    b: Bound,
    kept: bool,
    options: &DeformOptions,
    passes: usize,
    why: String,
) -> Result<Deformed> {
    let ring = &outline.ring;
    let mut dense: Ring = Vec::with_capacity(ring.len());
    for k in 0..ring.len() {
        let (a, c) = (ring[k], ring[(k + 1) % ring.len()]);
        let len = ((c[0] - a[0]).powi(2) + (c[1] - a[1]).powi(2)).sqrt();
        let pieces = crate::num::to_usize((len / MAP_IMAGE_EDGE_MM).ceil()).clamp(1, 10_000);
        for i in 0..pieces {
            let t = i as f64 / pieces as f64;
            dense.push([a[0] + t * (c[0] - a[0]), a[1] + t * (c[1] - a[1])]);
        }
    }
    let map = Squeeze::fit_in_mode(
        outline.handle.rect(),
        options.ramp_mm,
        &dense,
        [b.x_max, b.y_min, b.y_max],
        kept,
    )?;
    Ok(Deformed {
        map_image: Some(why),
        ..Deformed::unrigged(
            dense.iter().map(|&p| map.apply(p)).collect(),
            Method::Bbw,
            map.far_scale(),
            kept,
            passes,
            Some(map),
        )
    })
}

/// The ring with each of `points` that lies within [`FIXED_SNAP_MM`] of one
/// of its edges, and farther than that from both of the edge's ends,
/// inserted there (projected onto the edge, so the ring keeps its shape).
fn insert_on_edges(ring: &[Point], points: &[Point]) -> Ring {
    let mut out = Vec::with_capacity(ring.len() + points.len());
    for k in 0..ring.len() {
        let (a, b) = (ring[k], ring[(k + 1) % ring.len()]);
        out.push(a);
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let len = (dx * dx + dy * dy).sqrt();
        if len <= 2.0 * FIXED_SNAP_MM {
            continue;
        }
        let mut on: Vec<(f64, Point)> = points
            .iter()
            .filter_map(|&p| {
                // Distance along the edge from `a`, and from the edge's line.
                let along = ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / len;
                let off = ((p[0] - a[0]) * dy - (p[1] - a[1]) * dx).abs() / len;
                (along > FIXED_SNAP_MM && along < len - FIXED_SNAP_MM && off <= FIXED_SNAP_MM).then(
                    || {
                        let t = along / len;
                        (t, [a[0] + t * dx, a[1] + t * dy])
                    },
                )
            })
            .collect();
        on.sort_by(|x, y| x.0.total_cmp(&y.0));
        out.extend(on.into_iter().map(|(_, p)| p));
    }
    out
}

/// The cage transforms fitted to `targets` ([`Normal::fit`]) and the
/// skinned vertices; where a triangle flips, its vertices weigh
/// [`UNFOLD_FACTOR`] times more (up to [`MAX_UNFOLD_WEIGHT`]) and the fit
/// repeats, at most [`MAX_UNFOLD_ROUNDS`] times. `rho` keeps the raised
/// weights for the next pass.
fn fit_unfolded(
    mesh: &TriMesh,
    normal: &mut Normal,
    weights: &[Vec<f64>],
    targets: &[Point],
    rho: &mut [f64],
    guess: &[Affine],
) -> Result<(Vec<Affine>, Vec<Point>)> {
    let mut round = 0;
    loop {
        round += 1;
        let transforms = normal.fit(targets, rho, guess)?;
        let moved = skin(&mesh.vertices, weights, &transforms);
        let flipped: Vec<usize> = (0..mesh.triangles.len())
            .filter(|&t| mesh.area(t, &moved) <= 0.0)
            .collect();
        if flipped.is_empty() || round >= MAX_UNFOLD_ROUNDS {
            return Ok((transforms, moved));
        }
        for &t in &flipped {
            for &v in &mesh.triangles[t] {
                rho[v] = (rho[v] * UNFOLD_FACTOR).clamp(1.0, MAX_UNFOLD_WEIGHT);
            }
        }
    }
}

/// Where the squeeze map bends, `[y_b − l − r, y_t + l + r]`: beyond it the
/// map is affine.
pub(super) fn bend_zone(handle: [f64; 4], ramp_mm: f64) -> [f64; 2] {
    let l = handle[3] - handle[1];
    [handle[1] - l - ramp_mm, handle[3] + l + ramp_mm]
}

/// About `count` cage vertices among `eligible` (boundary order), in mirror
/// pairs: half spread evenly along the side `x > 0` by arc length times
/// `density(a, c)` of each edge `a`–`c`, each mirrored to the eligible vertex
/// nearest its mirror image.
fn cage_points(
    vertices: &[Point],
    eligible: &[usize],
    count: usize,
    density: impl Fn(Point, Point) -> f64,
) -> Vec<usize> {
    // Start the walk where a run of right-side vertices begins, so no run is
    // cut by the ring's start.
    let n = eligible.len();
    let right = |k: usize| vertices[eligible[k % n]][0] > 1e-9;
    let start = (0..n).find(|&k| right(k) && !right(k + n - 1)).unwrap_or(0);
    let side: Vec<usize> = (0..n)
        .map(|k| (start + k) % n)
        .filter(|&k| right(k))
        .map(|k| eligible[k])
        .collect();
    if side.is_empty() {
        return Vec::new();
    }
    let mut arc = vec![0.0; side.len()];
    for k in 1..side.len() {
        let (a, c) = (vertices[side[k - 1]], vertices[side[k]]);
        arc[k] =
            arc[k - 1] + density(a, c) * ((a[0] - c[0]).powi(2) + (a[1] - c[1]).powi(2)).sqrt();
    }
    let total = arc[side.len() - 1].max(1e-9);
    let half = count.div_ceil(2).min(side.len()).max(1);
    let mut cage = Vec::with_capacity(2 * half);
    for k in 0..half {
        let t = total * (k as f64 + 0.5) / half as f64;
        let v = side[arc.iter().position(|&a| a >= t).unwrap_or(side.len() - 1)];
        let m = [-vertices[v][0], vertices[v][1]];
        let mirror = eligible
            .iter()
            .copied()
            .filter(|&u| vertices[u][0] < -1e-9)
            .min_by(|&i, &j| {
                let d =
                    |u: usize| (vertices[u][0] - m[0]).powi(2) + (vertices[u][1] - m[1]).powi(2);
                d(i).total_cmp(&d(j))
            });
        cage.push(v);
        cage.extend(mirror);
    }
    cage.sort_unstable();
    cage.dedup();
    cage
}
