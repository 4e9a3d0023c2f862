//! Resolving what to design for: a target size, a built-in template or a 3D
//! model with its handle; the user's bound Ω; and the controller outline
//! (given, or the target's own outline deformed into Ω).
//!
//! # Units
//! mm in the handle frame; a model's own coordinates in its units.

use crate::deform::{deform_cached, DeformOptions, Method, RigCache};
use crate::document::TargetSource;
use crate::error::{Error, Field, Result};
use crate::import::from_model::{target_from_model_for, Frame, HandleSpec};
use crate::import::model::{Model3, ModelUnits};
use crate::import::templates;
use crate::outline::{Bound, Handle, Outline, ShapeSize, Symmetry};
use std::path::{Path, PathBuf};

/// The default controller outline for a target size.
pub const DEFAULT_OUTLINE: &str = "paper-frame";

/// What the controller should feel like.
#[derive(Debug, Clone, PartialEq)]
pub enum TargetSpec {
    /// A perceived size (`--target-size`); the controller's outline is given.
    Size(ShapeSize),
    /// A built-in target by name (`heft templates`).
    Template(String),
    /// A 3D model (OBJ, STL, glTF, GLB) with its handle.
    Model {
        /// The model file.
        path: PathBuf,
        /// Units of an OBJ or STL (glTF is metres); `None`: the format's default.
        units: Option<ModelUnits>,
        /// Which part is the handle, or where it is.
        handle: HandleSpec,
    },
    /// A model already read (an upload to `heft serve`), with its handle.
    Loaded {
        /// The model, in mm.
        model: std::sync::Arc<Model3>,
        /// Its name, for messages and `design.json`.
        name: String,
        /// Which part is the handle, or where it is.
        handle: HandleSpec,
    },
}

/// The user's bound Ω.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BoundSpec {
    /// A rectangle of the handle frame.
    Box(Bound),
    /// `width_mm` centred on the axis, `length_mm` from the target's lowest
    /// point. When the target reaches so far below the handle that this
    /// would not hold the handle (a guitar held by its neck), the length
    /// holds the handle and the rest is shared below and above it as the
    /// target's extents below and above the handle are.
    Size {
        /// Full width, mm.
        width_mm: f64,
        /// Length from the target's lowest point, mm.
        length_mm: f64,
    },
}

impl BoundSpec {
    /// The rectangle, for a target spanning `y_mm = [lowest, highest]`
    /// whose handle is `handle_length_mm` long (centred on the origin).
    pub fn resolve(self, y_mm: [f64; 2], handle_length_mm: f64) -> Bound {
        match self {
            BoundSpec::Box(b) => b,
            BoundSpec::Size {
                width_mm,
                length_mm,
            } => {
                let half = handle_length_mm / 2.0;
                let (below, above) = ((-half - y_mm[0]).max(0.0), (y_mm[1] - half).max(0.0));
                let y_min = if y_mm[0] + length_mm < half && length_mm > handle_length_mm {
                    let spare = length_mm - handle_length_mm;
                    -half - spare * below / (below + above).max(f64::MIN_POSITIVE)
                } else {
                    y_mm[0]
                };
                Bound {
                    x_min: -width_mm / 2.0,
                    x_max: width_mm / 2.0,
                    y_min,
                    y_max: y_min + length_mm,
                }
            }
        }
    }
}

/// How a target's outline becomes the controller's.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DeformKind {
    /// A cage deformation (bounded biharmonic weights) or a plain scale.
    Deform(Method),
    /// None: the controller's outline is given.
    None,
}

/// A resolved target: its outline and where it came from.
#[derive(Debug, Clone)]
pub struct ResolvedTarget {
    /// `template` or `model`.
    pub kind: &'static str,
    /// The template's name or the model's path.
    pub name: String,
    /// The target's own outline with its handle.
    pub outline: Outline,
    /// Offset of a model's centre of area from the handle axis, mm.
    pub asymmetry_mm: Option<f64>,
    /// A model's handle frame (origin and axes in model coordinates, mm).
    pub frame: Option<Frame>,
    /// Warnings to show the user.
    pub warnings: Vec<String>,
}

/// Resolves a template or model target (not a size, which has no outline)
/// for a mirror-symmetric design.
pub fn resolve_target(target: &TargetSpec, handle: Option<Handle>) -> Result<ResolvedTarget> {
    resolve_target_for(target, handle, Symmetry::Mirror)
}

/// [`resolve_target`] for a design of `symmetry`: for [`Symmetry::None`] the
/// target's outline is kept as it is, not mirrored.
pub fn resolve_target_for(
    target: &TargetSpec,
    handle: Option<Handle>,
    symmetry: Symmetry,
) -> Result<ResolvedTarget> {
    match target {
        TargetSpec::Size(_) => Err(Error::invalid(
            Field::TargetSize,
            "has no outline to deform: give a target model or a template",
        )),
        TargetSpec::Model {
            path,
            units,
            handle: spec,
        } => {
            let model = Model3::load(path, *units)?;
            model_target(&model, spec, path.display().to_string(), handle, symmetry)
        }
        TargetSpec::Loaded {
            model,
            name,
            handle: spec,
        } => model_target(model, spec, name.clone(), handle, symmetry),
        TargetSpec::Template(name) => {
            let mut t = templates::target_for(name, symmetry)?;
            if let Some(h) = handle {
                t = Outline::new_for(t.name.clone(), t.ring.clone(), h, Path::new(name), symmetry)?;
            }
            Ok(ResolvedTarget {
                kind: "template",
                name: name.clone(),
                outline: t,
                asymmetry_mm: None,
                frame: None,
                warnings: vec![],
            })
        }
    }
}

/// The target outline of a model read, named `origin`.
fn model_target(
    model: &Model3,
    spec: &HandleSpec,
    origin: String,
    handle: Option<Handle>,
    symmetry: Symmetry,
) -> Result<ResolvedTarget> {
    let t = target_from_model_for(model, spec, model.mm_per_unit, handle, &origin, symmetry)?;
    Ok(ResolvedTarget {
        kind: "model",
        name: origin,
        outline: t.outline,
        asymmetry_mm: Some(t.asymmetry_mm),
        frame: Some(t.frame),
        warnings: model.warnings.iter().cloned().chain(t.warnings).collect(),
    })
}

/// The target size, the controller outline and the target record of a
/// request, with the warnings to show.
#[derive(Debug, Clone)]
pub(crate) struct Resolved {
    /// The perceived size to design for.
    pub(crate) target: ShapeSize,
    /// The controller's outline.
    pub(crate) outline: Outline,
    /// Where the target came from, for `design.json`.
    pub(crate) source: Option<TargetSource>,
    /// Warnings to show the user.
    pub(crate) warnings: Vec<String>,
    /// The target's own outline (a template's or a model's), if it has one.
    pub(crate) target_outline: Option<Outline>,
    /// A model's handle frame.
    pub(crate) frame: Option<Frame>,
    /// The lateral offset of a template's or model's centre of mass as a
    /// homogeneous plate of its outline, mm, for an asymmetric design.
    pub(crate) target_offset_mm: Option<f64>,
}

/// A target given by its size alone: the controller's outline as named
/// (or the default), no deformation.
fn size_only(
    size: ShapeSize,
    bound: Option<BoundSpec>,
    deform: Option<DeformKind>,
    outline: Option<&str>,
    handle: Option<Handle>,
    symmetry: Symmetry,
) -> Result<Resolved> {
    if matches!(deform, Some(DeformKind::Deform(_))) {
        return Err(Error::invalid(
            Field::Deform,
            "needs a target outline: give a target model or a template",
        ));
    }
    let outline = Outline::resolve_for(outline.unwrap_or(DEFAULT_OUTLINE), handle, symmetry)?;
    let source = bound.map(|b| {
        let b = b.resolve([0.0, 0.0], 0.0);
        TargetSource {
            kind: "size".into(),
            name: format!("{}x{}", size.length_mm, size.width_mm),
            bound_mm: Some([b.x_min, b.x_max, b.y_min, b.y_max]),
            deformation: None,
            asymmetry_mm: None,
            warnings: vec![],
        }
    });
    Ok(Resolved {
        target: size,
        outline,
        source,
        warnings: vec![],
        target_outline: None,
        frame: None,
        target_offset_mm: None,
    })
}

/// Resolves the target and the controller's outline: a size with a given
/// outline, or a target outline deformed into the bound (`bbw` by default
/// when a bound is given), or given with [`DeformKind::None`]; a cage's rig
/// is taken from (and kept in) `rigs`. For an asymmetric design
/// ([`Symmetry::None`]) nothing is mirrored: a template's or a model's
/// outline is kept as it is, deformed as it is, and its lateral offset is
/// its outline's centre of area (the object as a homogeneous plate).
#[expect(
    clippy::too_many_arguments,
    reason = "the target, the bound, the outline and how they meet, each a plain value"
)]
pub(crate) fn target_and_outline(
    target: &TargetSpec,
    bound: Option<BoundSpec>,
    deform: Option<DeformKind>,
    deform_options: &DeformOptions,
    outline: Option<&str>,
    handle: Option<Handle>,
    symmetry: Symmetry,
    rigs: &mut RigCache,
) -> Result<Resolved> {
    if let TargetSpec::Size(size) = target {
        return size_only(*size, bound, deform, outline, handle, symmetry);
    }
    let t = resolve_target_for(target, handle, symmetry)?;
    let mut warnings = t.warnings;
    let tgt = t.outline;
    let tb = tgt.bbox();
    let size = ShapeSize {
        length_mm: tb[3],
        width_mm: tb[2] - tb[0],
    };
    let bound = bound.map(|b| b.resolve([tb[1], tb[3]], tgt.handle.length_mm));
    let kind = deform.unwrap_or(if bound.is_some() {
        DeformKind::Deform(Method::Bbw)
    } else {
        DeformKind::None
    });
    let (outline, deformation) = match kind {
        DeformKind::None => {
            let name = outline.ok_or_else(|| {
                Error::invalid(
                    Field::Outline,
                    "a target needs a bound or a largest size to deform it into, or the \
                     controller's own outline with no deformation",
                )
            })?;
            (
                Outline::resolve_for(name, handle, symmetry)?,
                serde_json::json!({"method": "none"}),
            )
        }
        DeformKind::Deform(method) => {
            let b = bound.ok_or_else(|| {
                Error::invalid(
                    Field::Deform,
                    "needs a bound (XMIN,XMAX,YMIN,YMAX) or a largest size (WxL)",
                )
            })?;
            let options = DeformOptions {
                symmetry,
                ..*deform_options
            };
            let d = deform_cached(&tgt, b, method, &options, rigs)?;
            warnings.extend(d.warnings(&tgt, b));
            let outline = Outline::new_for(
                format!("{} deformed into the bound", tgt.name),
                d.ring.clone(),
                tgt.handle,
                Path::new(&tgt.name),
                symmetry,
            )?;
            let record = serde_json::to_value(&d)
                .map_err(|e| Error::Internal(format!("deformation record: {e}")))?;
            (outline, record)
        }
    };
    // The warnings of the model are shown once; the record keeps the
    // deformation's own.
    let source = TargetSource {
        kind: t.kind.into(),
        name: t.name,
        bound_mm: bound.map(|b| [b.x_min, b.x_max, b.y_min, b.y_max]),
        deformation: Some(deformation),
        asymmetry_mm: t.asymmetry_mm,
        warnings: warnings.clone(),
    };
    // The target's offset: its outline's as a homogeneous plate.
    let target_offset_mm = (symmetry == Symmetry::None).then(|| {
        let m = crate::geometry::AreaMoments::of_ring(&tgt.ring);
        m.sx_mm3 / m.area_mm2
    });
    Ok(Resolved {
        target: size,
        outline,
        source: Some(source),
        warnings,
        target_outline: Some(tgt),
        frame: t.frame,
        target_offset_mm,
    })
}
