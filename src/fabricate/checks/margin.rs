//! Margin: every hole and socket lies inside the outline inset by the margin
//! (clipper2 offset with round joins, so concave corners count, not bounding
//! boxes); the measured value is the exact distance from the cut to the
//! outline (negative when the cut is outside the inset region altogether).

use super::{Check, CheckInput, CheckReport, Cut, Finding, Requirement};
use crate::geometry::offset::{difference_area, inset};

/// How far past the margin a cut still has its area clipped against the
/// inset, mm: more than the inset's coordinate rounding (0.001 mm). The
/// inset's round joins are polygons with their vertices on the arcs, so it
/// holds every point at least the margin from the outline; a cut that far
/// from every edge is inside it without clipping.
const INSET_SLACK_MM: f64 = 0.01;

/// The margin check.
pub struct Margin;

impl Check for Margin {
    fn name(&self) -> &'static str {
        "margin"
    }
    fn description(&self) -> &'static str {
        "distance from every hole and socket to the outline"
    }
    fn run(&self, input: &CheckInput) -> CheckReport {
        let (part, m) = (input.part, input.options.margin_mm);
        let region = inset(&part.outline, m);
        let n = part.outline.len();
        let findings = Cut::all(part)
            .into_iter()
            .map(|cut| {
                let exact = (0..n)
                    .map(|k| cut.distance_to_segment(part.outline[k], part.outline[(k + 1) % n]))
                    .fold(f64::INFINITY, f64::min);
                // A cut at least the margin (and the inset's arc error) from
                // every edge is inside the inset: only nearer cuts are clipped.
                let outside =
                    exact < m + INSET_SLACK_MM && difference_area(&[cut.ring()], &region) > 1e-3;
                let inside_outline =
                    crate::geometry::polygon::point_in_ring(cut.center(), &part.outline);
                let measured = if !inside_outline {
                    -exact
                } else if outside {
                    exact.min(m - 1e-3)
                } else {
                    exact
                };
                Finding {
                    cell: super::cell_at(input, cut.center()),
                    at_mm: Some(cut.center()),
                    measured,
                    required: m,
                    requirement: Requirement::AtLeast,
                    unit: "mm",
                    what: "distance from the cut to the outline".into(),
                }
            })
            .collect();
        CheckReport::from_findings(self.name(), self.description(), findings)
    }
}

#[cfg(test)]
mod tests {
    use super::super::tests::{design, run_check};
    use super::super::CheckOptions;
    use crate::fabricate::build_part;

    #[test]
    fn a_hole_near_the_edge_fails() {
        let d = design();
        let mut part = build_part(d);
        assert!(run_check("margin", d, &part, CheckOptions::for_design(d)).passed);
        // Move a square to 2 mm from the right edge (x = 100).
        part.holes[0].center_mm = [100.0 - 4.5 - 2.0, 150.0];
        let r = run_check("margin", d, &part, CheckOptions::for_design(d));
        assert!(!r.passed);
        let f = &r.failures[0];
        assert!((f.measured - 2.0).abs() < 1e-6, "{f:?}");
        assert_eq!(f.required, 5.0);
        // A socket outside the plate altogether.
        let mut part = build_part(d);
        part.sockets
            .push(heft_formats::Socket::circle([150.0, 150.0], 9.1));
        let r = run_check("margin", d, &part, CheckOptions::for_design(d));
        assert!(r.failures.iter().any(|f| f.measured < 0.0), "{r:?}");
    }
}
