//! Property: every design heft makes — over random targets, outlines,
//! templates deformed into random bounds, materials and weights — round-trips
//! through design.json, passes `heft check`, and exports every format.

#![allow(clippy::unwrap_used, clippy::expect_used)] // tests fail loudly

use heft::app::{self, BoundSpec, CheckSpec, DesignSpec, TargetSpec};
use heft::document::Design;
use heft::outline::{Bound, ShapeSize};
use proptest::prelude::*;
use std::path::Path;

/// A request: either a target size on a built-in outline, or a template
/// deformed into a bound that is a fraction of its extent beyond the handle.
fn request() -> impl Strategy<Value = DesignSpec> {
    let materials = prop::sample::select(vec!["mdf-5.5", "plywood-3", "acrylic-5", "pla-100"]);
    let weights = prop::sample::select(vec!["lead-9", "steel-9", "nut-m6"]);
    let sized = (
        150.0..700.0f64,
        60.0..450.0f64,
        prop::sample::select(vec!["paper-frame", "paper-sample"]),
    )
        .prop_map(|(l, w, outline)| {
            let mut s = DesignSpec::new(TargetSpec::Size(ShapeSize {
                length_mm: l,
                width_mm: w,
            }));
            s.outline = Some(outline.into());
            s
        });
    let deformed = (
        prop::sample::select(vec!["sword", "racket", "guitar"]),
        0.3..1.0f64,
        0.3..1.0f64,
    )
        .prop_map(|(name, across, along)| {
            let t = heft::import::templates::target(name).unwrap();
            let (b, h) = (t.bbox(), t.handle.rect());
            let half = (b[2].max(-b[0]) * across).max(h[2] + 5.0);
            let bound = Bound {
                x_min: -half,
                x_max: half,
                y_min: b[1].min(h[1]),
                y_max: h[3] + (b[3] - h[3]) * along,
            };
            let mut s = DesignSpec::new(TargetSpec::Template(name.into()));
            s.bound = Some(BoundSpec::Box(bound));
            s
        });
    (prop_oneof![sized, deformed], materials, weights).prop_map(|(mut s, m, w)| {
        s.material = m.into();
        s.weight = w.into();
        s
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn every_design_round_trips_passes_its_checks_and_exports(spec in request()) {
        // A request heft answers as a user's mistake (exit 2) makes no design.
        let run = match app::design(&spec) {
            Ok(run) => run,
            Err(e) if e.is_user_error() => {
                prop_assume!(false, "refused: {}", e);
                unreachable!()
            }
            Err(e) => panic!("{:?}: {e}", spec.target),
        };
        let json = run.design.to_json().unwrap();
        let back = Design::from_json(&json, Path::new("design.json")).unwrap();
        prop_assert_eq!(back.to_json().unwrap(), json, "design.json does not round-trip");
        // A bed no part of these sizes outgrows: the other checks must pass.
        let spec_checks = CheckSpec { bed: heft::app::export::BedChoice::Size([2000.0, 2000.0]), ..CheckSpec::default() };
        let checked = app::check(&back, &spec_checks).unwrap();
        // A structural check fails only where heft said why (the plate too
        // weak or soft for its material whatever its carving).
        let warned = |word: &str| run.warnings.iter().any(|w| w.contains(word));
        let failed: Vec<_> = checked
            .reports
            .iter()
            .filter(|r| !r.passed)
            .filter(|r| {
                let excused = (r.check == "strength" && warned("safety factor"))
                    || (r.check == "stiffness" && warned("soft"));
                !excused
            })
            .map(|r| format!("{r:?}"))
            .collect();
        prop_assert!(failed.is_empty(), "{:?}: failed checks {:?} (warnings {:?})", spec.target, failed, run.warnings);
        let formats = heft::fabricate::parse_formats("all").unwrap();
        let files = app::render_checked(&back, &formats, &heft_formats::ExportOptions::default()).unwrap();
        prop_assert_eq!(files.len(), formats.len());
        for (name, bytes) in files {
            prop_assert!(bytes.len() > 100, "{} is {} bytes", name, bytes.len());
        }
    }
}
