//! Deforming a target's outline into the user's bound as the application
//! does it (`heft deform`; Fujinawa et al. 2017, Sec. 5.5.1 with heft's BBW
//! method, [`crate::deform`]): resolve the target, require a bound, deform,
//! and make the controller outline file and the warnings to show.
//!
//! # Units
//! mm, handle frame.

use super::target::{resolve_target, BoundSpec, TargetSpec};
use crate::deform::{deform_with, DeformOptions, Deformed, Method};
use crate::error::{Error, Field, Result};
use crate::outline::{Bound, Handle, Outline};
use std::time::{Duration, Instant};

/// What to deform, into what.
#[derive(Debug, Clone)]
pub struct DeformSpec {
    /// The target: a template or a model (a size has no outline).
    pub target: TargetSpec,
    /// Handle size overriding the target's; default none.
    pub handle: Option<Handle>,
    /// The bound Ω; required.
    pub bound: Option<BoundSpec>,
    /// The method; default [`Method::Bbw`].
    pub method: Method,
    /// Options of the cage deformation; default [`DeformOptions::default`].
    pub options: DeformOptions,
}

/// A deformed outline.
#[derive(Debug, Clone)]
pub struct DeformedOutline {
    /// The target's own outline.
    pub target: Outline,
    /// The bound it was deformed into.
    pub bound: Bound,
    /// The deformation and its diagnostics.
    pub deformed: Deformed,
    /// The controller outline as an outline file (usable as `outline`).
    pub outline_json: serde_json::Value,
    /// Warnings to show the user: the target's, then the deformation's.
    pub warnings: Vec<String>,
    /// Time of the deformation alone.
    pub elapsed: Duration,
}

/// Deforms the target of `spec` into its bound.
pub fn deform(spec: &DeformSpec) -> Result<DeformedOutline> {
    let t = resolve_target(&spec.target, spec.handle)?;
    let bound = spec
        .bound
        .ok_or_else(|| {
            Error::invalid(
                Field::Bound,
                "deforming needs a bound (XMIN,XMAX,YMIN,YMAX) or a largest size (WxL)",
            )
        })?
        .resolve(
            [t.outline.bbox()[1], t.outline.bbox()[3]],
            t.outline.handle.length_mm,
        );
    let started = Instant::now();
    let deformed = deform_with(&t.outline, bound, spec.method, &spec.options)?;
    let elapsed = started.elapsed();
    let mut warnings = t.warnings;
    warnings.extend(deformed.warnings(&t.outline, bound));
    let outline_json = serde_json::json!({
        "name": format!("{} deformed", t.outline.name),
        "description": format!("{} deformed into {bound} by {}", t.outline.name, spec.method),
        "handle": t.outline.handle,
        "outline": deformed.ring,
    });
    Ok(DeformedOutline {
        target: t.outline,
        bound,
        deformed,
        outline_json,
        warnings,
        elapsed,
    })
}
