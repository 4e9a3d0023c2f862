//! From a 3D model to a target (Fujinawa et al. 2017, Sec. 5.1): the handle
//! frame, the projected outline, and the target's length and width.
//!
//! The handle frame, when the handle is a named part: `z` (the plate's
//! normal) is the object's thinnest direction — the smallest principal axis
//! of its area-weighted triangle centroids; `y` is the long axis of the
//! handle's vertices in the plane normal to `z`, pointing from the handle
//! toward the rest of the object (its tip); `x = y × z`; the origin is the
//! centre of the handle's extent. The handle's width and length are its
//! extents along `x` and `y`. Given explicitly (`--handle POINT:AXIS
//! --normal N`), the frame is taken as is.
//!
//! The outline is the union of all triangles projected onto the plane
//! (clipper2), holes filled, the handle rectangle added, then made
//! mirror-symmetric about the handle axis (union with its mirror image);
//! when the object is far from symmetric a warning with the word
//! "asymmetric" gives the offset of its centre of area from the axis. For an
//! asymmetric design (symmetry none) the projection is kept as it is.
//!
//! # Units
//! mm, handle frame.

use super::model::{MeshPart, Model3};
use super::silhouette::{filled_outline, filled_rings, Copies, CLOSING_MM};
use crate::error::{Error, Field, Result};
use crate::geometry::offset::{from_paths, to_paths};
use crate::geometry::polygon::{bbox, mirror_x, point_in_ring, rectangle_ring};
use crate::geometry::{AreaMoments, Point, Ring};
use crate::outline::ShapeSize;
use crate::outline::{Handle, Outline, Symmetry, DEFAULT_HANDLE};
use nalgebra::{Matrix3, Vector3};
use std::path::Path;

/// Offset of the centre of area from the axis that counts as asymmetric:
/// the larger of this and [`ASYMMETRY_FRACTION`] of the width, mm.
pub const ASYMMETRY_MM: f64 = 1.0;
/// Fraction of the width that counts as asymmetric.
pub const ASYMMETRY_FRACTION: f64 = 0.01;
/// Simplification tolerance of the projected outline, mm.
pub const SIMPLIFY_MM: f64 = 0.05;
/// A named handle part whose length over width in the plate's plane is
/// under this gives a frame that is a guess, and a warning.
pub const MIN_HANDLE_ELONGATION: f64 = 1.5;
/// Pieces of the projection apart from the designed one at least this large
/// are named in a warning, mm².
pub const MIN_DROPPED_MM2: f64 = 1.0;

/// How the handle is given.
#[derive(Debug, Clone, PartialEq)]
pub enum HandleSpec {
    /// A part of the model by name.
    Named(String),
    /// A point, the handle axis (+y) and the plate normal (+z), in model units.
    Explicit {
        /// Handle centre.
        point: [f64; 3],
        /// Direction of +y.
        axis: [f64; 3],
        /// Direction of +z.
        normal: [f64; 3],
    },
}

impl HandleSpec {
    /// The model's own frame as the handle frame: the handle centred on the
    /// origin along +y, the plate's normal +z (a model already placed so).
    pub fn model_frame() -> Self {
        HandleSpec::Explicit {
            point: [0.0, 0.0, 0.0],
            axis: [0.0, 1.0, 0.0],
            normal: [0.0, 0.0, 1.0],
        }
    }
}

/// An orthonormal frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    /// Origin, mm in model coordinates.
    pub origin: [f64; 3],
    /// Axes `[x, y, z]` as unit vectors in model coordinates.
    pub axes: [[f64; 3]; 3],
}

impl Frame {
    /// Model coordinates to the handle frame.
    pub(crate) fn to_local(self, p: [f64; 3]) -> [f64; 3] {
        let d = [
            p[0] - self.origin[0],
            p[1] - self.origin[1],
            p[2] - self.origin[2],
        ];
        self.axes.map(|a| a[0] * d[0] + a[1] * d[1] + a[2] * d[2])
    }
}

/// A target from a model.
#[derive(Debug, Clone)]
pub struct ModelTarget {
    /// The symmetric target outline with its handle.
    pub outline: Outline,
    /// Its size.
    pub size: ShapeSize,
    /// The handle frame.
    pub frame: Frame,
    /// Offset of the projected outline's centre of area from the axis, mm.
    pub asymmetry_mm: f64,
    /// Warnings for the user.
    pub warnings: Vec<String>,
    /// Triangles that project to a region.
    pub projected_triangles: usize,
    /// Of those, the ones along the projection's rim that were unioned.
    pub unioned_triangles: usize,
}

fn v3(a: [f64; 3]) -> Vector3<f64> {
    Vector3::new(a[0], a[1], a[2])
}

fn unit(v: Vector3<f64>, what: impl Into<Field>) -> Result<Vector3<f64>> {
    let n = v.norm();
    if !(n.is_finite() && n > 1e-12) {
        return Err(Error::invalid(what, "is the zero vector"));
    }
    Ok(v / n)
}

/// The area and the first and second moments of area of a surface: each
/// triangle contributes its exact second moment of area,
/// `A/12 (Σ v vᵀ + (Σ v)(Σ v)ᵀ)`, so symmetric meshes give axes aligned
/// with their symmetry.
#[derive(Debug, Clone, Copy)]
struct SurfaceMoments {
    area: f64,
    first: Vector3<f64>,
    second: Matrix3<f64>,
}

impl SurfaceMoments {
    /// The moments of `tris`.
    fn of(tris: impl IntoIterator<Item = [Vector3<f64>; 3]>) -> Self {
        let mut m = Self {
            area: 0.0,
            first: Vector3::zeros(),
            second: Matrix3::zeros(),
        };
        for [a, b, c] in tris {
            let ar = (b - a).cross(&(c - a)).norm() / 2.0;
            let s = a + b + c;
            m.area += ar;
            m.first += s * (ar / 3.0);
            m.second +=
                (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose())
                    * (ar / 12.0);
        }
        m
    }

    /// Adds the surface `other` moved by each of `offsets`: a move by `d`
    /// adds `A d` to the first moment and `f dᵀ + d fᵀ + A d dᵀ` to the
    /// second.
    fn add_moved(&mut self, other: &Self, offsets: impl IntoIterator<Item = Vector3<f64>>) {
        for d in offsets {
            self.area += other.area;
            self.first += other.first + d * other.area;
            self.second += other.second
                + other.first * d.transpose()
                + d * other.first.transpose()
                + d * d.transpose() * other.area;
        }
    }

    /// Centroid and covariance.
    fn centroid_covariance(&self) -> (Vector3<f64>, Matrix3<f64>) {
        let area = self.area.max(1e-300);
        let centroid = self.first / area;
        (
            centroid,
            self.second / area - centroid * centroid.transpose(),
        )
    }
}

/// The moments of the triangles `tris` of `model` with every copy of the
/// parts `copied` (those that list `tris`' triangles), each triangle mapped
/// by `map` (a linear map: the copies' moves are mapped by it too).
fn moments_with_copies<'m>(
    model: &Model3,
    tris: impl IntoIterator<Item = usize>,
    copied: impl IntoIterator<Item = &'m MeshPart>,
    map: impl Fn(Vector3<f64>) -> Vector3<f64>,
) -> SurfaceMoments {
    let tri = |t: usize| model.triangles[t].map(|i| map(v3(model.positions[i as usize])));
    let mut m = SurfaceMoments::of(tris.into_iter().map(tri));
    for part in copied {
        let own = SurfaceMoments::of(part.triangles.iter().map(|&t| tri(t)));
        m.add_moved(&own, part.copies_mm.iter().map(|&d| map(v3(d))));
    }
    m
}

/// The handle frame and size, and a warning when the frame is a guess (a
/// named part not elongated in the plate's plane).
pub(crate) fn handle_frame(
    model: &Model3,
    spec: &HandleSpec,
    mm_per_unit: f64,
    size: Option<Handle>,
) -> Result<(Frame, Handle, Vec<String>)> {
    match spec {
        HandleSpec::Explicit {
            point,
            axis,
            normal,
        } => {
            let y = unit(v3(*axis), Field::Handle)?;
            let z0 = unit(v3(*normal), Field::Normal)?;
            let z = unit(z0 - y * y.dot(&z0), Field::Normal)
                .map_err(|_| Error::invalid(Field::Normal, "is parallel to the handle axis"))?;
            let x = y.cross(&z);
            let origin = point.map(|v| v * mm_per_unit);
            Ok((
                Frame {
                    origin,
                    axes: [x.into(), y.into(), z.into()],
                },
                size.unwrap_or(DEFAULT_HANDLE),
                vec![],
            ))
        }
        HandleSpec::Named(name) => named_frame(model, name, size),
    }
}

/// The handle frame of the part named `name`, as the module doc says.
fn named_frame(
    model: &Model3,
    name: &str,
    size: Option<Handle>,
) -> Result<(Frame, Handle, Vec<String>)> {
    let handle_tris = model.part_triangles(name);
    let handle = model.part_points(name).ok_or_else(|| {
        let names = model.part_names();
        let message = if names.iter().any(|n| n == name) {
            format!(
                "part '{name}' has no usable triangles (every one is degenerate: a zero scale or matrix on its node?)"
            )
        } else {
            format!("no part named '{name}' in the model (it has: {})", names.join(", "))
        };
        Error::invalid(Field::HandleNode, message)
    })?;
    let all = 0..model.triangles.len();
    let copied = || model.parts.iter().filter(|p| !p.copies_mm.is_empty());
    let (obj_c, obj_m) = moments_with_copies(model, all, copied(), |p| p).centroid_covariance();
    let eig = obj_m.symmetric_eigen();
    let zi = eig.eigenvalues.imin();
    let z = unit(eig.eigenvectors.column(zi).into(), "object normal")?;
    let named = || copied().filter(|p| p.names.iter().any(|n| n == name));
    let handle_tris = || handle_tris.iter().copied();
    let (h_c, _) = moments_with_copies(model, handle_tris(), named(), |p| p).centroid_covariance();
    let (_, hm) = moments_with_copies(model, handle_tris(), named(), |p| p - z * z.dot(&p))
        .centroid_covariance();
    let he = hm.symmetric_eigen();
    let yi = he.eigenvalues.imax();
    let mut y = unit(he.eigenvectors.column(yi).into(), "handle axis")?;
    y = unit(y - z * z.dot(&y), "handle axis")?;
    if (obj_c - h_c).dot(&y) < 0.0 {
        y = -y;
    }
    let x = y.cross(&z);
    let mut frame = Frame {
        origin: h_c.into(),
        axes: [x.into(), y.into(), z.into()],
    };
    let ext = |k: usize| {
        let along = v3(frame.axes[k]).dot(&v3(frame.origin));
        let (lo, hi) = handle.span(&v3(frame.axes[k]));
        (lo - along, hi - along)
    };
    let (ex, ey, ez) = (ext(0), ext(1), ext(2));
    let centre = [
        (ex.0 + ex.1) / 2.0,
        (ey.0 + ey.1) / 2.0,
        (ez.0 + ez.1) / 2.0,
    ];
    frame.origin = [0, 1, 2].map(|r| {
        frame.origin[r]
            + centre[0] * frame.axes[0][r]
            + centre[1] * frame.axes[1][r]
            + centre[2] * frame.axes[2][r]
    });
    let measured = Handle {
        width_mm: ex.1 - ex.0,
        length_mm: ey.1 - ey.0,
    };
    if measured.width_mm <= 0.0 || measured.length_mm <= 0.0 {
        return Err(Error::invalid(
            Field::HandleNode,
            format!("part '{name}' is flat in the plate's plane"),
        ));
    }
    let elongation = measured.length_mm / measured.width_mm;
    let warning = if elongation < MIN_HANDLE_ELONGATION {
        vec![format!(
            "part '{name}' is not elongated ({:.1} × {:.1} mm in the plate's plane, ratio {elongation:.2}, under {MIN_HANDLE_ELONGATION}): the handle axis heft took along it is a guess; give the handle explicitly (a point on it, its axis and the plate's normal)",
            measured.length_mm, measured.width_mm
        )]
    } else {
        vec![]
    };
    Ok((frame, size.unwrap_or(measured), warning))
}

/// The target of a model.
pub fn target_from_model(
    model: &Model3,
    spec: &HandleSpec,
    mm_per_unit: f64,
    handle_size: Option<Handle>,
    name: &str,
) -> Result<ModelTarget> {
    target_from_model_for(
        model,
        spec,
        mm_per_unit,
        handle_size,
        name,
        Symmetry::Mirror,
    )
}

/// [`target_from_model`] for a design of `symmetry`: for [`Symmetry::None`]
/// the projected outline is kept as it is, not mirrored.
pub fn target_from_model_for(
    model: &Model3,
    spec: &HandleSpec,
    mm_per_unit: f64,
    handle_size: Option<Handle>,
    name: &str,
    symmetry: Symmetry,
) -> Result<ModelTarget> {
    let (frame, handle, handle_warning) = handle_frame(model, spec, mm_per_unit, handle_size)?;
    let local: Vec<Point> = model
        .positions
        .iter()
        .map(|&p| {
            let q = frame.to_local(p);
            [q[0], q[1]]
        })
        .collect();
    let copies: Vec<Copies> = model
        .parts
        .iter()
        .filter(|p| !p.copies_mm.is_empty())
        .map(|p| Copies {
            triangles: p.triangles.iter().map(|&t| crate::num::to_u32(t)).collect(),
            offsets: p
                .copies_mm
                .iter()
                .map(|&d| [0, 1].map(|k| v3(frame.axes[k]).dot(&v3(d))))
                .collect(),
        })
        .collect();
    let h = handle.rect();
    let handle_ring = rectangle_ring(h[0], h[1], h[2], h[3]);
    let mut silhouette = filled_outline(&local, &model.triangles, &copies, &[handle_ring])?;
    let mut pieces = std::mem::take(&mut silhouette.rings);
    let with_handle = pieces
        .iter()
        .position(|r| point_in_ring([0.0, 0.0], r))
        .unwrap_or(0);
    let b = pieces
        .get(with_handle)
        .and_then(|r| bbox(r))
        .ok_or_else(|| Error::invalid("target", "the projected outline is empty"))?;
    let ring = pieces.swap_remove(with_handle);
    let mut warnings = handle_warning;
    warnings.extend(dropped_pieces(&ring, pieces));
    let m = AreaMoments::of_ring(&ring);
    let asymmetry_mm = m.sx_mm3 / m.area_mm2;
    let outline = match symmetry {
        Symmetry::Mirror => {
            if asymmetry_mm.abs() > ASYMMETRY_MM.max(ASYMMETRY_FRACTION * (b[2] - b[0])) {
                warnings.push(format!(
                    "the target is asymmetric: its centre of area is {asymmetry_mm:+.1} mm from the handle axis; heft designs from its mirror-symmetrized outline (symmetry none designs it as it is)"
                ));
            }
            let sym_ring = symmetrized(&ring)?;
            Outline::new(name.to_string(), sym_ring, handle, Path::new(name))?
        }
        Symmetry::None => {
            Outline::new_for(name.to_string(), ring, handle, Path::new(name), symmetry)?
        }
    };
    let bb = outline.bbox();
    Ok(ModelTarget {
        size: ShapeSize {
            length_mm: bb[3],
            width_mm: bb[2] - bb[0],
        },
        outline,
        frame,
        asymmetry_mm,
        warnings,
        projected_triangles: silhouette.projected,
        unioned_triangles: silhouette.rim,
    })
}

/// The union of `ring` with its mirror image about the handle axis,
/// simplified by [`SIMPLIFY_MM`] and filled again
/// ([`super::silhouette::filled_rings`]: simplifying can make a ring cross
/// or touch itself, the closed union undoes it): the largest ring,
/// counter-clockwise.
fn symmetrized(ring: &Ring) -> Result<Ring> {
    let sym = filled_rings(&[ring.clone(), mirror_x(ring)], CLOSING_MM)?;
    let simplified = from_paths(&to_paths(&sym).simplify(SIMPLIFY_MM, false));
    // A closing can leave two lobes touching where its shrink parted them;
    // a wider one (still within the simplification's tolerance) fuses them.
    let mut touching = None;
    for closing_mm in [CLOSING_MM, SIMPLIFY_MM / 2.0, SIMPLIFY_MM] {
        let ring = filled_rings(&simplified, closing_mm)?
            .into_iter()
            .next()
            .ok_or_else(|| {
                Error::Internal("the symmetrized projection of the model is empty".into())
            })?;
        match crate::geometry::polygon::first_self_intersection(&ring) {
            None => return Ok(ring),
            Some(edges) => touching = Some(edges),
        }
    }
    let (i, j) = touching.unwrap_or_default();
    Err(Error::Internal(format!(
        "the model's outline (its projection unioned, mirrored, simplified by {SIMPLIFY_MM} mm and closed by up to {SIMPLIFY_MM} mm) still touches itself at edges {i} and {j}; naming the handle part or exporting fewer parts may avoid it"
    )))
}

/// Warnings for the pieces of the projection apart from the one designed
/// from: each of at least [`MIN_DROPPED_MM2`] (and a thousandth of the
/// kept piece) named with its area and centre, the rest counted.
fn dropped_pieces(kept: &Ring, others: Vec<Ring>) -> Vec<String> {
    let floor = MIN_DROPPED_MM2.max(AreaMoments::of_ring(kept).area_mm2 / 1000.0);
    let (mut named, mut small) = (Vec::new(), 0usize);
    for r in &others {
        let m = AreaMoments::of_ring(r);
        if m.area_mm2 >= floor {
            named.push(format!(
                "{:.0} mm² around ({:.0}, {:.0}) mm",
                m.area_mm2,
                m.sx_mm3 / m.area_mm2,
                m.sy_mm3 / m.area_mm2
            ));
        } else {
            small += 1;
        }
    }
    if named.is_empty() {
        return vec![];
    }
    let rest = if small > 0 {
        format!(" and {small} smaller")
    } else {
        String::new()
    };
    vec![format!(
        "the model's projection has pieces apart from the one with the handle; heft designs from that one only and dropped {}{rest} (handle frame); if a dropped piece belongs to the object, join it in the model",
        named.join(", ")
    )]
}
