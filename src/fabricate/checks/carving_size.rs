//! Carving size: every square hole is at most the largest carving (9 mm, a
//! carving ratio of 0.81 in a 10 mm cell) and at least the minimum feature.

use super::{Check, CheckInput, CheckReport, Finding, Requirement};

/// The carving size check.
pub struct CarvingSize;

impl Check for CarvingSize {
    fn name(&self) -> &'static str {
        "carving-size"
    }
    fn description(&self) -> &'static str {
        "square holes between the minimum feature and the largest carving"
    }
    fn run(&self, input: &CheckInput) -> CheckReport {
        let o = &input.options;
        let mut findings = Vec::new();
        for h in &input.part.holes {
            let cell = super::cell_at(input, h.center_mm);
            for (required, requirement, what) in [
                (
                    o.max_square_mm,
                    Requirement::AtMost,
                    "square side (largest carving)",
                ),
                (
                    o.min_feature_mm,
                    Requirement::AtLeast,
                    "square side (minimum feature)",
                ),
            ] {
                findings.push(Finding {
                    cell,
                    at_mm: Some(h.center_mm),
                    measured: h.side_mm,
                    required,
                    requirement,
                    unit: "mm",
                    what: what.into(),
                });
            }
        }
        CheckReport::from_findings(self.name(), self.description(), findings)
    }
}

#[cfg(test)]
mod tests {
    use super::super::tests::{design, run_check};
    use super::super::CheckOptions;
    use crate::fabricate::build_part;

    #[test]
    fn oversized_and_tiny_squares_fail() {
        let d = design();
        let mut part = build_part(d);
        assert!(run_check("carving-size", d, &part, CheckOptions::for_design(d)).passed);
        part.holes[0].side_mm = 9.5;
        part.holes[1].side_mm = 1.0;
        let r = run_check("carving-size", d, &part, CheckOptions::for_design(d));
        assert_eq!(r.failures.len(), 2, "{r:?}");
        assert!(r
            .failures
            .iter()
            .any(|f| f.measured == 9.5 && f.required == 9.0));
        assert!(r
            .failures
            .iter()
            .any(|f| f.measured == 1.0 && f.required == 2.0));
    }
}
