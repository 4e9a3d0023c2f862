//! A design session, for a designer who changes the target again and again
//! (the browser designer follows a drag): the outline, material, weight,
//! model and options are held, what does not depend on the target — the
//! grid, the cells' states, the web rules and the reachable region — is
//! computed once, and each re-design starts weight placement and the convex
//! relaxation from the last layout's optima (scaled within the mass limit),
//! with the interior-point solvers of the last solves (their ordering and
//! symbolic factorization kept). The stages after placement run as in
//! [`super::run`], so a re-design is the same design as a cold run up to
//! where the placement's solver stops.
//!
//! # Units
//! mm, g.

use super::layout::{Prepared, QpCaches, Warm};
use super::pipeline::lay_out_for_objective;
use super::request::{DesignOptions, DesignRequest, Optimized, StageTimings};
use super::stages::reach::{self, Ranges};
use crate::error::Result;
use crate::material::{Material, Weight};
use crate::outline::{Outline, ShapeSize};
use crate::perception::Model;
use std::time::Instant;

/// A design session over one outline, material, weight, model and options.
#[derive(Debug)]
pub struct Session {
    outline: Outline,
    material: Material,
    weight: Weight,
    model: Model,
    options: DesignOptions,
    prepared: Prepared,
    ranges: Ranges,
    /// What the session's set-up took: the grid and the reachable region.
    setup: StageTimings,
    /// The last layout's continuous optima, the next one's start.
    warm: Option<Warm>,
    /// The continuous solves' interior-point solvers, set up once.
    caches: QpCaches,
}

impl Session {
    /// Opens a session: checks the options, builds the grid and computes
    /// the reachable region.
    pub fn new(
        outline: Outline,
        material: Material,
        weight: Weight,
        model: Model,
        options: DesignOptions,
    ) -> Result<Self> {
        options.validate()?;
        let probe = ShapeSize {
            length_mm: 1.0,
            width_mm: 1.0,
        };
        let mut setup = StageTimings::default();
        let (prepared, ranges) = {
            let req = DesignRequest {
                target: probe,
                target_offset_mm: None,
                outline: &outline,
                material: &material,
                weight: &weight,
                model: &model,
                options,
                carve_caps: None,
            };
            let t = Instant::now();
            let prepared = Prepared::new(&req)?;
            setup.grid = t.elapsed();
            let t = Instant::now();
            let ranges = reach::ranges(&prepared.input(&req))?;
            setup.reach = t.elapsed();
            (prepared, ranges)
        };
        Ok(Session {
            outline,
            material,
            weight,
            model,
            options,
            prepared,
            ranges,
            setup,
            warm: None,
            caches: QpCaches::default(),
        })
    }

    /// The reachable region and ranges of the session's outline.
    pub fn ranges(&self) -> &Ranges {
        &self.ranges
    }

    /// What opening the session took (grid and reachable region).
    pub fn setup_timings(&self) -> StageTimings {
        self.setup
    }

    /// The request for `target` over the session's inputs.
    pub fn request(&self, target: ShapeSize) -> DesignRequest<'_> {
        self.request_offset(target, None)
    }

    /// The request for `target` and, for an asymmetric session, its
    /// lateral offset `offset_mm`.
    pub fn request_offset(&self, target: ShapeSize, offset_mm: Option<f64>) -> DesignRequest<'_> {
        DesignRequest {
            target,
            target_offset_mm: offset_mm,
            outline: &self.outline,
            material: &self.material,
            weight: &self.weight,
            model: &self.model,
            options: self.options,
            carve_caps: None,
        }
    }

    /// Designs for `target`, warm-started from the last design; the timings
    /// are those of this design alone (grid and region 0: they are cached).
    pub fn design(&mut self, target: ShapeSize) -> Result<Optimized> {
        self.design_offset(target, None)
    }

    /// [`Session::design`] for `target` and, for an asymmetric session, its
    /// lateral offset `offset_mm`.
    pub fn design_offset(
        &mut self,
        target: ShapeSize,
        offset_mm: Option<f64>,
    ) -> Result<Optimized> {
        target.validate("target")?;
        self.request_offset(target, offset_mm).validate_symmetry()?;
        let mut timings = StageTimings::default();
        let mut caches = std::mem::take(&mut self.caches);
        let laid_out = lay_out_for_objective(
            &self.request_offset(target, offset_mm),
            &self.prepared,
            self.warm.as_ref(),
            &mut caches,
            &mut timings,
        );
        self.caches = caches;
        let (layout, aim) = laid_out?;
        self.warm = Some(layout.warm.clone());
        let mut o = layout.into_optimized(self.prepared.grid.clone(), self.ranges.clone(), timings);
        o.aim = aim;
        Ok(o)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::design::testing::PaperFrame;

    /// Re-designs in a session over target changes, small and large, are
    /// the designs of cold runs: the same mass within 0.5 g, the same error
    /// within 0.1 mm.
    #[test]
    fn re_designs_match_cold_runs() {
        let paper = PaperFrame::new();
        let mut session = Session::new(
            paper.outline.clone(),
            paper.request(1.0, 1.0).material.clone(),
            paper.request(1.0, 1.0).weight.clone(),
            Model::true_size_prior(),
            DesignOptions::default(),
        )
        .unwrap();
        let cold_ranges = super::super::run(&paper.request(300.0, 160.0))
            .unwrap()
            .ranges;
        assert_eq!(session.ranges(), &cold_ranges);
        for (l, w) in [
            (300.0, 160.0),
            (302.0, 160.0),
            (304.0, 162.0),
            (220.0, 150.0),
            (330.0, 200.0),
            (260.0, 190.0),
        ] {
            let target = ShapeSize {
                length_mm: l,
                width_mm: w,
            };
            let warm = session.design(target).unwrap();
            let cold = super::super::run(&paper.request(l, w)).unwrap();
            let err = |o: &Optimized| {
                (o.refined_terms.length_mm - l)
                    .abs()
                    .max((o.refined_terms.width_mm - w).abs())
            };
            assert!(
                (warm.refined_terms.e_mass_g - cold.refined_terms.e_mass_g).abs() <= 0.5,
                "{l}x{w}: {} g in the session, {} g cold",
                warm.refined_terms.e_mass_g,
                cold.refined_terms.e_mass_g
            );
            assert!((err(&warm) - err(&cold)).abs() <= 0.1, "{l}x{w}");
            assert_eq!(warm.timings.reach, std::time::Duration::ZERO);
        }
    }
}
