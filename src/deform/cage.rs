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

use super::skinning::{self, fit_transforms, skin, Affine, IDENTITY};
use super::squeeze::Squeeze;
use super::trimesh::TriMesh;
use super::BOUND_TOLERANCE_MM;
use super::{bbw, insert_on_edges, overshoot, DeformOptions, Deformed, Method, Rig};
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
/// Cage points keep this far from the fixed region, mm.
const CAGE_CLEARANCE_MM: f64 = 1.0;
/// Cage points are this many times denser by arc length where the squeeze
/// map bends (within [`bend_zone`]) than where it is affine: there one
/// affine transform per point must follow a curved map. Measured on the
/// templates: 1 leaves the skinned outline 0.64 mm and 0.19 rad from the map,
/// 4 leaves 0.23 mm and 0.07 rad.
const CAGE_DENSITY_WHERE_MAP_BENDS: f64 = 4.0;

/// Deforms `outline` into the symmetric bound `b` by the cage; `kept`: the
/// part beyond the handle's far end stays as it is. The ring is not yet
/// symmetrized or projected onto Ω (see [`super::deform_with`]).
pub(super) fn deform(
    outline: &Outline,
    b: Bound,
    kept: bool,
    options: &DeformOptions,
) -> Result<Deformed> {
    let h = outline.handle.rect();
    // Where the outline runs along the handle's sides, its corners become
    // vertices, so the fixed handle region reaches the outline exactly there.
    let corners = [[h[0], h[1]], [h[2], h[1]], [h[2], h[3]], [h[0], h[3]]];
    let mesh = TriMesh::of_outline(&insert_on_edges(&outline.ring, &corners))?;
    let eps = 1e-6;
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
    let original: Ring = boundary.iter().map(|&i| mesh.vertices[i]).collect();
    let mut rho = vec![skinning::DEFAULT_INTERIOR_WEIGHT; mesh.vertices.len()];
    for &v in &boundary {
        rho[v] = 1.0;
    }
    let mut passes = 0;
    let (mut x_lim, mut y_min, mut y_max) = (b.x_max, b.y_min, b.y_max);
    let mut last_overshoot = 0.0;
    let (map, transforms, deformed, ring) = loop {
        passes += 1;
        let fitted =
            Squeeze::fit_in_mode(h, options.ramp_mm, &original, [x_lim, y_min, y_max], kept);
        let map = match fitted {
            Ok(m) => m,
            // The bound itself is the user's to fix; an aim moved inside it
            // that no map reaches is this solver's failure.
            Err(e) if passes == 1 => return Err(e),
            Err(e) => {
                let why = match e {
                    Error::InvalidInput { message, .. } => message,
                    other => other.to_string(),
                };
                return Err(Error::Solver {
                    stage: "cage deformation".into(),
                    iterations: passes,
                    cost: last_overshoot,
                    reason: format!(
                        "the skinned outline overshot the bound by {last_overshoot:.2} mm, and aimed {:.2} mm inside it the bound {why}",
                        (b.x_max - x_lim).max(b.y_max - y_max).max(y_min - b.y_min)
                    ),
                });
            }
        };
        let mut guess = vec![IDENTITY];
        guess.extend(cage.iter().map(|&v| map.linearization(mesh.vertices[v])));
        let targets: Vec<Point> = mesh.vertices.iter().map(|&p| map.apply(p)).collect();
        let (transforms, moved) = fit_unfolded(&mesh, &w.normalized, &targets, &mut rho, &guess)?;
        let ring: Ring = boundary.iter().map(|&i| moved[i]).collect();
        let o = overshoot(&ring, b);
        if o.iter().all(|&v| v <= BOUND_TOLERANCE_MM) || passes >= options.max_passes {
            break (map, transforms, moved, ring);
        }
        last_overshoot = o[0].max(o[1]).max(o[2]);
        // The blend of the cage's transforms reaches a little beyond what
        // the map alone does: aim the map that much inside Ω, but never by
        // more than MAX_AIM_INSIDE of the room Ω leaves beyond the handle.
        x_lim -= o[0] + 0.25 * BOUND_TOLERANCE_MM;
        y_max -= o[1] + 0.25 * BOUND_TOLERANCE_MM;
        y_min += o[2] + 0.25 * BOUND_TOLERANCE_MM;
        if b.x_max - x_lim > MAX_AIM_INSIDE * (b.x_max - h[2]).max(0.0)
            || b.y_max - y_max > MAX_AIM_INSIDE * (b.y_max - h[3]).max(0.0)
            || y_min - b.y_min > MAX_AIM_INSIDE * (h[1] - b.y_min).max(0.0)
        {
            return Err(Error::Solver {
                stage: "cage deformation".into(),
                iterations: passes,
                cost: last_overshoot,
                reason: format!("the skinned outline overshoots the bound by {:.4} mm across, {:.4} mm beyond y_max and {:.4} mm beyond y_min however far inside the squeeze map aims; the bound is too tight for this shape", o[0], o[1], o[2]),
            });
        }
    };
    let min_area = (0..mesh.triangles.len())
        .map(|t| mesh.area(t, &deformed))
        .fold(f64::INFINITY, f64::min);
    if min_area <= 0.0 {
        return Err(Error::Solver {
            stage: "cage deformation".into(),
            iterations: passes,
            cost: min_area,
            reason: "a triangle flipped; the bound is too tight for this shape".into(),
        });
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
        kept_beyond_far_end: kept,
        map: Some(map),
        rig: Some(Rig {
            vertices: mesh.vertices.clone(),
            triangles: mesh.triangles.clone(),
            controls,
            weights: w.raw,
            transforms,
        }),
    })
}

/// The cage transforms fitted to `targets` ([`fit_transforms`]) and the
/// skinned vertices; where a triangle flips, its vertices weigh
/// [`UNFOLD_FACTOR`] times more (up to [`MAX_UNFOLD_WEIGHT`]) and the fit
/// repeats, at most [`MAX_UNFOLD_ROUNDS`] times. `rho` keeps the raised
/// weights for the next pass.
fn fit_unfolded(
    mesh: &TriMesh,
    weights: &[Vec<f64>],
    targets: &[Point],
    rho: &mut [f64],
    guess: &[Affine],
) -> Result<(Vec<Affine>, Vec<Point>)> {
    let mut round = 0;
    loop {
        round += 1;
        let transforms = fit_transforms(&mesh.vertices, weights, targets, rho, guess)?;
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
