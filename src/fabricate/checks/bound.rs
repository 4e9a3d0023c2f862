//! Bound: the part lies inside the user's bound Ω (`--bound
//! XMIN,XMAX,YMIN,YMAX`, handle frame); skipped when none is given.

use super::{Check, CheckInput, CheckReport, Finding, Requirement};

/// The bound check.
pub struct InsideBound;

impl Check for InsideBound {
    fn name(&self) -> &'static str {
        "bound"
    }
    fn description(&self) -> &'static str {
        "part inside the user's bound"
    }
    fn run(&self, input: &CheckInput) -> CheckReport {
        let Some(b) = input.options.bound_mm else {
            return CheckReport::skipped(self.name(), self.description(), "no bound given");
        };
        let bb = input.part.bbox();
        let findings = [
            (
                bb[0],
                b[0],
                Requirement::AtLeast,
                "x_min of the part",
                [bb[0], (bb[1] + bb[3]) / 2.0],
            ),
            (
                bb[2],
                b[1],
                Requirement::AtMost,
                "x_max of the part",
                [bb[2], (bb[1] + bb[3]) / 2.0],
            ),
            (
                bb[1],
                b[2],
                Requirement::AtLeast,
                "y_min of the part",
                [(bb[0] + bb[2]) / 2.0, bb[1]],
            ),
            (
                bb[3],
                b[3],
                Requirement::AtMost,
                "y_max of the part",
                [(bb[0] + bb[2]) / 2.0, bb[3]],
            ),
        ]
        .into_iter()
        .map(|(measured, required, requirement, what, at)| Finding {
            cell: None,
            at_mm: Some(at),
            measured,
            required,
            requirement,
            unit: "mm",
            what: what.into(),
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
    fn part_beyond_the_bound_fails() {
        let d = design();
        let part = build_part(d);
        let mut o = CheckOptions::for_design(d);
        assert!(run_check("bound", d, &part, o.clone()).skipped.is_some());
        o.bound_mm = Some([-100.0, 100.0, -40.0, 300.0]);
        assert!(run_check("bound", d, &part, o.clone()).passed);
        o.bound_mm = Some([-100.0, 100.0, -40.0, 250.0]);
        let r = run_check("bound", d, &part, o.clone());
        assert_eq!(r.failures.len(), 1);
        assert_eq!(
            (r.failures[0].measured, r.failures[0].required),
            (300.0, 250.0)
        );
    }
}
