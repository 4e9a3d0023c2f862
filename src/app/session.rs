//! A design session of the application: what a front end that re-designs
//! many times (the designer of `heft serve`, one per page) keeps between
//! requests — the last resolved target (re-used while the target, bound and
//! outline stay), the cage rigs of the last targets, and the optimizer's
//! [`Session`] (kept while the outline, material, weight, model and options
//! stay: a target change re-uses the grid, web rules and reachable region
//! and warm-starts). The cold design of the command line
//! ([`super::design()`]) and this one finish a run the same way (what it
//! would take, then `design.json`).
//!
//! # Units
//! mm, g, handle frame.

use super::design::finish;
use super::target::{target_and_outline, BoundSpec, Resolved, TargetSpec};
use crate::deform::{DeformOptions, RigCache};
use crate::design::session::Session;
use crate::design::DesignOptions;
use crate::document::Design;
use crate::error::{Error, Result};
use crate::geometry::Point;
use crate::import::from_model::Frame;
use crate::material::{Catalog, Fit};
use crate::outline::{Bound, Outline};
use crate::perception::Model;
use std::time::Instant;

/// The bound of a template or model target when the request gives none:
/// 120 mm wide on the axis, 300 mm from the target's lowest point (as
/// `--max-size 120x300`).
pub const DEFAULT_BOUND: BoundSpec = BoundSpec::Size {
    width_mm: 120.0,
    length_mm: 300.0,
};

/// One re-design: the target and what the controller is made of.
#[derive(Debug, Clone)]
pub struct SessionRequest {
    /// What the controller should feel like.
    pub target: TargetSpec,
    /// Names the target (with its units) for the resolve cache: two requests
    /// of one key resolve to the same target.
    pub target_key: String,
    /// The user's bound Ω; default none ([`DEFAULT_BOUND`] for a template or
    /// model target).
    pub bound: Option<Bound>,
    /// The controller outline, a built-in name; default `paper-frame` for a
    /// target size.
    pub outline: Option<String>,
    /// Plate material.
    pub material: String,
    /// Ball weight.
    pub weight: String,
    /// How the balls are held in a laser-cut plate.
    pub fit: Fit,
    /// Options of the optimization; its `grid` is the one [`Self::grid`]
    /// resolves for the weight.
    pub options: DesignOptions,
    /// The grid's cell and margin; default the weight's.
    pub grid: super::design::GridSpec,
    /// Names the perception model chosen: a session opened for another key
    /// is opened anew.
    pub model_key: String,
    /// Where the model came from, for `design.json`.
    pub model_source: String,
    /// Whether to find what would reach an unreachable target (slower).
    pub explain: bool,
    /// The target's lateral offset, mm, for an asymmetric design
    /// (`grid.symmetry` none); default none: 0 for a size, the outline's
    /// centre of area for a template or model.
    pub target_offset_mm: Option<f64>,
    /// The swing the plate is analysed under and the safety the optimizer
    /// keeps; `None`: no analysis (a re-design while the user drags, whose
    /// answer must come at once; the request when they let go asks for it).
    pub structure: Option<super::structure::StructureSpec>,
}

/// A re-design's answer.
#[derive(Debug, Clone)]
pub struct SessionDesigned {
    /// The design.
    pub design: Design,
    /// Warnings to show the user.
    pub warnings: Vec<String>,
    /// A model target's handle frame.
    pub frame: Option<Frame>,
    /// The target's own outline (a template's or a model's), to draw with
    /// the design; `None` for a target size.
    pub target_outline_mm: Option<Vec<Point>>,
    /// Whether the optimizer's session was re-used (a warm re-design).
    pub session_reused: bool,
    /// Opening the optimizer's session, ms (0 when re-used).
    pub open_ms: f64,
    /// The re-design, ms.
    pub design_ms: f64,
    /// Assembling `design.json`, ms.
    pub assemble_ms: f64,
    /// The analysis of the plate, with its fields on the mesh (`None`:
    /// not asked for, or its material has no mechanics).
    pub analysis: Option<crate::structure::Analysis>,
}

/// The optimizer's session and what it was opened for.
#[derive(Debug)]
struct Cached {
    outline: Outline,
    material: String,
    weight: String,
    model_key: String,
    options: DesignOptions,
    session: Session,
}

/// What a front end keeps per user between re-designs.
#[derive(Debug, Default)]
pub struct DesignSession {
    resolved: Option<(String, Resolved)>,
    rigs: RigCache,
    cached: Option<Cached>,
}

impl DesignSession {
    /// Designs for `req`: resolves the target (re-used while the target,
    /// bound and outline stay), re-designs in the optimizer's session
    /// (opened anew, with the model `load_model` gives, when its inputs
    /// change) and assembles `design.json`.
    pub fn design(
        &mut self,
        req: &SessionRequest,
        load_model: impl FnOnce() -> Result<Model>,
    ) -> Result<SessionDesigned> {
        let (material, weight) = Catalog::builtin().plate(&req.material, &req.weight, req.fit)?;
        let options = DesignOptions {
            grid: req.grid.resolve(&weight)?,
            ..req.options
        };
        options.validate()?;
        let resolved = self.resolve(req)?;
        let fresh = self.cached.as_ref().is_none_or(|c| {
            c.outline != resolved.outline
                || c.material != material.name
                || c.weight != weight.name
                || c.model_key != req.model_key
                || c.options != options
        });
        let t_open = Instant::now();
        if fresh {
            self.cached = None;
            let session = Session::new(
                resolved.outline.clone(),
                material.clone(),
                weight.clone(),
                load_model()?,
                options,
            )?;
            self.cached = Some(Cached {
                outline: resolved.outline.clone(),
                material: material.name.clone(),
                weight: weight.name.clone(),
                model_key: req.model_key.clone(),
                options,
                session,
            });
        }
        let open_ms = ms(t_open);
        let cached = self
            .cached
            .as_mut()
            .ok_or_else(|| Error::Internal("the design session vanished".into()))?;
        if let Some(s) = &req.structure {
            s.validate()?;
        }
        let t_design = Instant::now();
        let offset = req.target_offset_mm.or(resolved.target_offset_mm);
        let run = cached.session.design_offset(resolved.target, offset)?;
        let base = cached.session.request_offset(resolved.target, offset);
        // Kept strong as a cold design is (its re-optimizations are cold).
        let kept = match &req.structure {
            Some(spec) => super::structure::strong(&base, run, spec, &req.model_source)?,
            None => super::structure::Kept::unanalysed(run),
        };
        let design_ms = ms(t_design);
        let t_assemble = Instant::now();
        let capped = crate::design::DesignRequest {
            carve_caps: kept.caps.as_deref(),
            ..base
        };
        let mut design = finish(
            &capped,
            kept.run,
            req.model_source.clone(),
            resolved.source.clone(),
            req.explain,
        )?;
        let mut warnings = resolved.warnings.clone();
        if let Some(spec) = &req.structure {
            warnings.extend(super::structure::record(
                &mut design,
                kept.analysis.as_ref(),
                kept.strengthening.as_ref(),
                &spec.requirements,
            ));
        }
        warnings.extend(
            cached
                .session
                .request(resolved.target)
                .model
                .domain_warning(design.mass_properties.features()),
        );
        Ok(SessionDesigned {
            design,
            warnings,
            frame: resolved.frame,
            target_outline_mm: resolved.target_outline.as_ref().map(|o| o.ring.clone()),
            session_reused: !fresh,
            open_ms,
            design_ms,
            assemble_ms: ms(t_assemble),
            analysis: kept.analysis,
        })
    }

    /// The resolved target and outline of `req`, from the cache while its
    /// key, bound and outline stay.
    fn resolve(&mut self, req: &SessionRequest) -> Result<Resolved> {
        let key = format!(
            "{}|{:?}|{:?}|{:?}",
            req.target_key, req.bound, req.outline, req.grid.symmetry
        );
        if let Some((k, r)) = &self.resolved {
            if *k == key {
                return Ok(r.clone());
            }
        }
        let bound = match (req.bound, &req.target) {
            (Some(b), _) => Some(BoundSpec::Box(b)),
            (None, TargetSpec::Size(_)) => None,
            (None, _) => Some(DEFAULT_BOUND),
        };
        let r = target_and_outline(
            &req.target,
            bound,
            None,
            &DeformOptions::default(),
            req.outline.as_deref(),
            None,
            req.grid.symmetry,
            &mut self.rigs,
        )?;
        self.resolved = Some((key, r.clone()));
        Ok(r)
    }
}

fn ms(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use crate::outline::ShapeSize;

    fn request(length_mm: f64, material: &str) -> SessionRequest {
        let target = ShapeSize {
            length_mm,
            width_mm: 160.0,
        };
        SessionRequest {
            target: TargetSpec::Size(target),
            target_key: format!("{length_mm}"),
            bound: None,
            outline: None,
            material: material.into(),
            weight: crate::material::DEFAULT_WEIGHT.into(),
            fit: Fit::Glue,
            options: DesignOptions::default(),
            grid: crate::app::design::GridSpec::default(),
            model_key: "true-size".into(),
            model_source: "embedded".into(),
            explain: false,
            structure: None,
            target_offset_mm: None,
        }
    }

    #[test]
    fn a_target_change_re_designs_in_the_open_session_and_a_material_change_opens_anew() {
        let mut s = DesignSession::default();
        let mut loads = 0;
        let mut load = || {
            loads += 1;
            Ok(Model::true_size_prior())
        };
        let first = s.design(&request(300.0, "mdf-5.5"), &mut load).unwrap();
        assert!(!first.session_reused);
        let second = s.design(&request(310.0, "mdf-5.5"), &mut load).unwrap();
        assert!(second.session_reused);
        assert_eq!(second.design.target().map(|t| t.length_mm), Some(310.0));
        let third = s.design(&request(310.0, "plywood-3"), &mut load).unwrap();
        assert!(!third.session_reused);
        assert_eq!(third.design.controller.material.name, "plywood-3");
        assert_eq!(loads, 2, "the model is loaded only for a new session");
    }

    #[test]
    fn a_template_without_a_bound_takes_the_default_bound() {
        let mut s = DesignSession::default();
        let mut req = request(300.0, "mdf-5.5");
        req.target = TargetSpec::Template("sword".into());
        req.target_key = "sword".into();
        let done = s.design(&req, || Ok(Model::true_size_prior())).unwrap();
        let bound = done.design.request.target_source.and_then(|t| t.bound_mm);
        let b = bound.unwrap();
        assert!(
            (b[1] - b[0] - 120.0).abs() < 1e-9 && (b[3] - b[2] - 300.0).abs() < 1e-9,
            "{b:?}"
        );
        assert!(done.target_outline_mm.is_some());
    }
}
