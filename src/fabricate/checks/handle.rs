//! Handle: nothing is cut into the handle; every cut keeps its distance from
//! the handle rectangle (measured; at least 0 mm is required).

use super::{Check, CheckInput, CheckReport, Cut, Finding, Requirement};

/// The handle check.
pub struct HandleFree;

impl Check for HandleFree {
    fn name(&self) -> &'static str {
        "handle"
    }
    fn description(&self) -> &'static str {
        "nothing cut into the handle"
    }
    fn run(&self, input: &CheckInput) -> CheckReport {
        let h = input.part.handle_rect_mm;
        let findings = Cut::all(input.part)
            .into_iter()
            .map(|cut| {
                let b = cut.bbox();
                // Gap between the cut and the handle rectangle (0 if they overlap).
                let gap = match cut {
                    Cut::Square { .. } => {
                        let dx = (h[0] - b[2]).max(b[0] - h[2]).max(0.0);
                        let dy = (h[1] - b[3]).max(b[1] - h[3]).max(0.0);
                        (dx * dx + dy * dy).sqrt()
                    }
                    Cut::Circle { center, r } => {
                        let dx = (h[0] - center[0]).max(center[0] - h[2]).max(0.0);
                        let dy = (h[1] - center[1]).max(center[1] - h[3]).max(0.0);
                        ((dx * dx + dy * dy).sqrt() - r).max(0.0)
                    }
                    Cut::Hexagon { .. } => cut.distance_to_rect(h),
                };
                let overlaps =
                    gap == 0.0 && b[0] < h[2] && h[0] < b[2] && b[1] < h[3] && h[1] < b[3];
                Finding {
                    cell: super::cell_at(input, cut.center()),
                    at_mm: Some(cut.center()),
                    measured: if overlaps { -1.0 } else { gap },
                    required: 0.0,
                    requirement: Requirement::AtLeast,
                    unit: "mm",
                    what: "gap between the cut and the handle (−1: cut into it)".into(),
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
    fn a_hole_in_the_handle_fails() {
        let d = design();
        let mut part = build_part(d);
        assert!(run_check("handle", d, &part, CheckOptions::for_design(d)).passed);
        part.holes.push(heft_formats::SquareHole {
            center_mm: [0.0, 0.0],
            side_mm: 5.0,
        });
        let r = run_check("handle", d, &part, CheckOptions::for_design(d));
        assert_eq!(r.failures.len(), 1);
        assert_eq!(r.failures[0].at_mm, Some([0.0, 0.0]));
    }
}
