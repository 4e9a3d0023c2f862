//! Cage deformation of a target outline into the user's bound Ω
//! (Fujinawa et al. 2017, Sec. 5.2 and 5.5.1) with bounded biharmonic
//! weights (Jacobson et al. 2011).
//!
//! The outline is triangulated (`trimesh`); one control holds every vertex
//! of the handle and, when the bound holds it, everything beyond its far end
//! (so the handle, and e.g. a guitar's head, stay exactly where they are;
//! a far end the bound cuts into is squeezed like the rest, with a
//! warning); [`DEFAULT_CAGE_POINTS`] cage
//! controls sit on the rest of the outline in mirror pairs, spread by arc
//! length. Each control carries an affine transform and every vertex follows
//! by linear blend skinning with the normalized weights,
//! `v' = Σ_j ŵ_j(v) T_j v` (`skinning`; Jacobson et al. 2011, Eq. 1). The
//! handle's transform is the identity; the cage's are fitted by least squares
//! so that the skinned shape follows the `squeeze` map, a ramped
//! anisotropic scale that is the identity on the handle, brings the outline
//! into Ω, and never folds. Affine controls, not bare translations, are what
//! keep the outline's curvature: translations blended by weights without
//! linear precision dent an edge between cage points. Where a fit flips a
//! triangle, its vertices weigh more and the fit repeats; where the result
//! still overshoots Ω, the map aims that much further inside and the pass
//! repeats.
//! The deformed outline must lie in Ω, keep the handle, have no flipped
//! triangle and no self-intersection; it is made exactly mirror-symmetric
//! from its `x ≥ 0` half (an asymmetric target's, for a design of symmetry
//! none, is kept as it is: the squeeze map and the cage's weights take any
//! outline; Ω stays symmetric about the axis).
//!
//! `--deform scale` applies a plain anisotropic scale beyond the handle's ends
//! to the outline directly (an affine fit, for comparison); `--deform none`
//! leaves the controller's outline to the user.
//!
//! # Units
//! mm, handle frame.

pub(crate) mod bbw;
mod cage;
pub(crate) mod laplacian;
mod scale;
pub(crate) mod skinning;
pub(crate) mod squeeze;
pub(crate) mod trimesh;

use crate::error::{Error, Field, Result};
use crate::geometry::polygon::{bbox, first_self_intersection};
use crate::geometry::{Point, Ring};
use crate::outline::Bound;
use crate::outline::{Outline, Symmetry};
use clipper2::{FillRule, Milli, Paths};
use serde::Serialize;
use skinning::Affine;
use squeeze::Squeeze;
pub use squeeze::DEFAULT_RAMP_MM;

/// Default cage controls on the outline.
pub const DEFAULT_CAGE_POINTS: usize = 24;
/// Default passes to bring the outline into Ω.
pub const DEFAULT_MAX_PASSES: usize = 25;
/// Overshoot of Ω at which the methods' iterations stop, mm; what remains is
/// projected onto Ω.
pub const BOUND_TOLERANCE_MM: f64 = 0.01;
/// The most the final projection onto Ω may move a vertex, mm: an outline
/// that overshoots more is a failure of the method.
pub const MAX_PROJECTION_MM: f64 = 0.1;
/// How the target outline becomes the controller's.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// Bounded biharmonic weights.
    Bbw,
    /// Plain anisotropic scale about the handle's top edge.
    Scale,
}

impl std::fmt::Display for Method {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Method::Bbw => "bbw",
            Method::Scale => "scale",
        })
    }
}

/// The deformed outline and how it was found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Deformed {
    /// The controller outline (CCW, symmetric), mm.
    #[serde(skip)]
    pub ring: Ring,
    /// Method.
    pub method: Method,
    /// Far-field scale factors `[s_x, s_y]`, across and beyond the handle's
    /// top edge.
    pub scale: [f64; 2],
    /// Whether everything beyond the handle's far end (a guitar's head) was
    /// kept as it is; otherwise the bound cut into it and it was squeezed
    /// toward the handle too.
    pub kept_beyond_far_end: bool,
    /// Passes made.
    pub passes: usize,
    /// Mesh size.
    pub vertices: usize,
    /// Mesh triangles.
    pub triangles: usize,
    /// Cage controls.
    pub cage_points: usize,
    /// Smallest deformed triangle area, mm² (positive: nothing flipped).
    pub min_triangle_area_mm2: f64,
    /// Largest displacement of a handle vertex, mm (0).
    pub handle_displacement_mm: f64,
    /// Largest distance on the outline between the skinned result and the
    /// squeeze map that moved the cage, mm (BBW only).
    pub map_deviation_mm: f64,
    /// Largest move of a vertex by the final projection onto Ω, mm (at most
    /// [`MAX_PROJECTION_MM`]).
    pub projection_mm: f64,
    /// Why the outline is the squeeze map's image rather than the cage's
    /// (the cage could not follow the map into Ω); `None` when it is the
    /// cage's (BBW only).
    pub map_image: Option<String>,
    /// The squeeze map the cage's transforms were fitted to (BBW only).
    pub map: Option<Squeeze>,
    /// The mesh, controls and weights (BBW only), for inspection.
    #[serde(skip)]
    pub rig: Option<Rig>,
}

/// The deformation rig: mesh, controls and their weights.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Rig {
    /// Mesh vertices, mm.
    pub vertices: Vec<Point>,
    /// Mesh triangles.
    pub triangles: Vec<[usize; 3]>,
    /// Vertex indices of each control (the first is the handle).
    pub controls: Vec<Vec<usize>>,
    /// Unnormalized weights, #vertices × #controls.
    pub weights: Vec<Vec<f64>>,
    /// Each control's affine transform `[[a, b, tx], [c, d, ty]]`: the
    /// handle's is the identity, the cage points' are fitted by least
    /// squares to the squeeze map (pulled toward its linearization at each
    /// point). A vertex moves to `Σ_j ŵ_j T_j v` with the normalized
    /// weights `ŵ`.
    pub transforms: Vec<Affine>,
}

/// Options of the cage deformation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DeformOptions {
    /// Cage controls on the outline. Default [`DEFAULT_CAGE_POINTS`].
    pub cage_points: usize,
    /// Length of the squeeze map's ramps from the fixed region, mm. Default
    /// [`squeeze::DEFAULT_RAMP_MM`].
    pub ramp_mm: f64,
    /// Passes to bring the outline into Ω. Default [`DEFAULT_MAX_PASSES`].
    pub max_passes: usize,
    /// Whether the result is made exactly mirror-symmetric from its `x ≥ 0`
    /// half ([`Symmetry::Mirror`]) or kept as the method gives it, for an
    /// asymmetric design. Default mirror.
    pub symmetry: Symmetry,
}

impl Default for DeformOptions {
    fn default() -> Self {
        DeformOptions {
            cage_points: DEFAULT_CAGE_POINTS,
            ramp_mm: squeeze::DEFAULT_RAMP_MM,
            max_passes: DEFAULT_MAX_PASSES,
            symmetry: Symmetry::Mirror,
        }
    }
}

impl Deformed {
    /// A result without a mesh or cage (the scale method, the squeeze map's
    /// image): the ring, the far-field scale and how it was found; the mesh
    /// diagnostics are zero and the minimum triangle area is NaN.
    pub(crate) fn unrigged(
        ring: Ring,
        method: Method,
        scale: [f64; 2],
        kept_beyond_far_end: bool,
        passes: usize,
        map: Option<Squeeze>,
    ) -> Self {
        Deformed {
            ring,
            method,
            scale,
            kept_beyond_far_end,
            passes,
            vertices: 0,
            triangles: 0,
            cage_points: 0,
            min_triangle_area_mm2: f64::NAN,
            handle_displacement_mm: 0.0,
            map_deviation_mm: 0.0,
            projection_mm: 0.0,
            map_image: None,
            map,
            rig: None,
        }
    }

    /// The warnings to show: the far end squeezed ([`Self::far_end_warning`])
    /// and the squeeze map's image used instead of the cage's.
    pub fn warnings(&self, target: &Outline, bound: Bound) -> Vec<String> {
        let mut out: Vec<String> = self.far_end_warning(target, bound).into_iter().collect();
        if let Some(why) = &self.map_image {
            out.push(format!(
                "the cage deformation could not follow the squeeze map into the bound ({why}); the outline is the map's image instead (the handle kept, nothing folded, sharper bends where the map ramps)"
            ));
        }
        out
    }

    /// A warning when the bound cut into the part beyond the handle's far
    /// end, so that it was squeezed rather than kept.
    pub fn far_end_warning(&self, target: &Outline, bound: Bound) -> Option<String> {
        let bottom = target.bbox()[1];
        (!self.kept_beyond_far_end && bottom < target.handle.rect()[1]).then(|| {
            format!(
                "the part beyond the handle's far end (down to y = {bottom:.1} mm) does not fit the bound (x {}..{}, y_min {}) and is squeezed toward the handle too; a bound holding it keeps it as it is",
                bound.x_min, bound.x_max, bound.y_min
            )
        })
    }
}

/// Checks Ω and returns the symmetric bound it allows around the axis.
fn usable(outline: &Outline, b: Bound) -> Result<Bound> {
    let h = outline.handle.rect();
    if !(b.x_min < b.x_max && b.y_min < b.y_max)
        || [b.x_min, b.x_max, b.y_min, b.y_max]
            .iter()
            .any(|v| !v.is_finite())
    {
        return Err(Error::invalid(
            Field::Bound,
            format!("{b}: expected XMIN < XMAX and YMIN < YMAX"),
        ));
    }
    let t = BOUND_TOLERANCE_MM;
    if b.x_min > h[0] + t || b.x_max < h[2] - t || b.y_min > h[1] + t || b.y_max < h[3] - t {
        return Err(Error::invalid(
            Field::Bound,
            format!(
                "{b} does not contain the handle x {}..{}, y {}..{} mm (handle frame)",
                h[0], h[2], h[1], h[3]
            ),
        ));
    }
    let half = b.x_max.min(-b.x_min);
    Ok(Bound {
        x_min: -half,
        x_max: half,
        ..b
    })
}

/// How far `ring` overshoots Ω: across, beyond `y_max`, beyond `y_min`, mm.
fn overshoot(ring: &[Point], b: Bound) -> [f64; 3] {
    let Some(bb) = bbox(ring) else {
        return [0.0; 3];
    };
    [
        (bb[2] - b.x_max).max(b.x_min - bb[0]).max(0.0),
        (bb[3] - b.y_max).max(0.0),
        (b.y_min - bb[1]).max(0.0),
    ]
}

/// The ring made mirror-symmetric from its `x ≥ 0` half.
fn symmetrize(ring: &[Point]) -> Result<Ring> {
    let big = 1e5;
    let half = Paths::<Milli>::from(vec![ring.iter().map(|p| (p[0], p[1])).collect::<Vec<_>>()])
        .to_clipper_subject()
        .add_clip(Paths::<Milli>::from(vec![vec![
            (0.0, -big),
            (big, -big),
            (big, big),
            (0.0, big),
        ]]))
        .intersect(FillRule::NonZero)
        .map_err(|e| Error::Internal(format!("clipper: {e:?}")))?;
    let right: Vec<Vec<(f64, f64)>> = half
        .iter()
        .map(|p| p.iter().map(|q| (q.x(), q.y())).collect())
        .collect();
    let left: Vec<Vec<(f64, f64)>> = right
        .iter()
        .map(|r| r.iter().rev().map(|&(x, y)| (-x, y)).collect())
        .collect();
    let both = Paths::<Milli>::from(right)
        .to_clipper_subject()
        .add_clip(Paths::<Milli>::from(left))
        .union(FillRule::NonZero)
        .map_err(|e| Error::Internal(format!("clipper: {e:?}")))?;
    let best = both
        .iter()
        .max_by(|a, b| a.signed_area().abs().total_cmp(&b.signed_area().abs()))
        .ok_or_else(|| Error::Internal("symmetrized outline is empty".into()))?;
    let mut r: Ring = best.iter().map(|p| [p.x(), p.y()]).collect();
    if crate::geometry::polygon::signed_area2(&r) < 0.0 {
        r.reverse();
    }
    Ok(r)
}

/// Most rigs a [`RigCache`] keeps.
pub const RIG_CACHE_ENTRIES: usize = 4;

/// The cage rigs (mesh, cage and bounded biharmonic weights) of outlines
/// already deformed, for a caller that deforms one outline into many bounds
/// — the designer following a drag of the bound: the weights, which are
/// most of a deformation's time, depend on the outline, on whether its part
/// beyond the handle's far end is kept and on the options, not on the bound.
/// Keeps the last [`RIG_CACHE_ENTRIES`].
#[derive(Debug, Default)]
pub struct RigCache {
    entries: Vec<(String, std::sync::Arc<cage::CageRig>)>,
}

impl RigCache {
    /// The rig of `outline`, built when it is not kept.
    fn rig(
        &mut self,
        outline: &Outline,
        kept: bool,
        options: &DeformOptions,
    ) -> Result<std::sync::Arc<cage::CageRig>> {
        let key = format!(
            "{:?}",
            (
                &outline.ring,
                outline.handle,
                kept,
                options.cage_points,
                options.ramp_mm
            )
        );
        if let Some((_, r)) = self.entries.iter().find(|(k, _)| *k == key) {
            return Ok(r.clone());
        }
        let r = std::sync::Arc::new(cage::rig(outline, kept, options)?);
        if self.entries.len() >= RIG_CACHE_ENTRIES {
            self.entries.remove(0);
        }
        self.entries.push((key, r.clone()));
        Ok(r)
    }
}

/// Deforms `outline` into `bound` with the default options.
pub fn deform(outline: &Outline, bound: Bound, method: Method) -> Result<Deformed> {
    deform_with(outline, bound, method, &DeformOptions::default())
}

/// Deforms `outline` into `bound`: the method's ring, made mirror-symmetric
/// and projected onto Ω (see `into_bound`), so that it lies inside Ω
/// exactly.
pub fn deform_with(
    outline: &Outline,
    bound: Bound,
    method: Method,
    options: &DeformOptions,
) -> Result<Deformed> {
    deform_cached(outline, bound, method, options, &mut RigCache::default())
}

/// [`deform_with`], taking the cage's rig from `rigs` when it holds the
/// outline's (and keeping it there): the same deformation, without solving
/// the weights again.
pub fn deform_cached(
    outline: &Outline,
    bound: Bound,
    method: Method,
    options: &DeformOptions,
    rigs: &mut RigCache,
) -> Result<Deformed> {
    let b = usable(outline, bound)?;
    // The squeeze map for the bound itself: the user's errors come out here,
    // and it decides whether the part beyond the handle's far end is kept.
    let first = Squeeze::fit(
        outline.handle.rect(),
        options.ramp_mm,
        &outline.ring,
        [b.x_max, b.y_min, b.y_max],
    )?;
    let kept = first.kept_below;
    let mut d = match method {
        Method::Scale => scale::deform(outline, b, kept, options)?,
        Method::Bbw => {
            let rig = rigs.rig(outline, kept, options)?;
            cage::deform(outline, b, kept, options, &rig)?
        }
    };
    let (ring, projection_mm) = into_bound(&d.ring, b, method, d.passes, options.symmetry)?;
    d.ring = ring;
    d.projection_mm = projection_mm;
    Ok(d)
}

/// The method's ring made mirror-symmetric from its `x ≥ 0` half (for
/// [`Symmetry::Mirror`]) and then projected onto Ω (each coordinate clamped to Ω's), so the result lies in
/// Ω exactly whatever the rounding of the methods' iterations; refused when
/// that moves a vertex more than [`MAX_PROJECTION_MM`] or makes the outline
/// intersect itself. Returns the ring and the largest move, mm.
fn into_bound(
    ring: &[Point],
    b: Bound,
    method: Method,
    passes: usize,
    symmetry: Symmetry,
) -> Result<(Ring, f64)> {
    let stage = match method {
        Method::Bbw => "cage deformation",
        Method::Scale => "scale deformation",
    };
    let sym = match symmetry {
        Symmetry::Mirror => symmetrize(ring)?,
        Symmetry::None => ring.to_vec(),
    };
    let o = overshoot(&sym, b);
    let worst = o[0].max(o[1]).max(o[2]);
    if worst > MAX_PROJECTION_MM {
        return Err(Error::Solver {
            stage: stage.into(),
            iterations: passes,
            cost: worst,
            reason: format!("the outline still overshoots the bound by {:.4} mm across, {:.4} mm beyond y_max and {:.4} mm beyond y_min", o[0], o[1], o[2]),
        });
    }
    let mut out: Ring = sym
        .iter()
        .map(|p| [p[0].clamp(b.x_min, b.x_max), p[1].clamp(b.y_min, b.y_max)])
        .collect();
    out.dedup();
    while out.len() > 1 && out.first() == out.last() {
        out.pop();
    }
    if let Some((i, j)) = first_self_intersection(&out) {
        return Err(Error::Solver {
            stage: stage.into(),
            iterations: passes,
            cost: 0.0,
            reason: format!("the deformed outline intersects itself (edges {i}, {j})"),
        });
    }
    Ok((out, worst))
}

#[cfg(test)]
mod tests;
