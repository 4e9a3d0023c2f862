//! Mass: the part with its balls, from its geometry, weighs at most the
//! limit (default 150 g; the paper kept its controllers at or below 124 g
//! for safety when swinging).

use super::{Check, CheckInput, CheckReport, Finding, Requirement};
use crate::document::part_mass_properties;

/// The mass check.
pub struct Mass;

impl Check for Mass {
    fn name(&self) -> &'static str {
        "mass"
    }
    fn description(&self) -> &'static str {
        "mass of plate and weights within the limit"
    }
    fn run(&self, input: &CheckInput) -> CheckReport {
        let p = part_mass_properties(input.part, &input.design.controller.weight.weight());
        let f = Finding {
            cell: None,
            at_mm: None,
            measured: p.mass_g,
            required: input.options.max_mass_g,
            requirement: Requirement::AtMost,
            unit: "g",
            what: "plate and weights".into(),
        };
        CheckReport::from_findings(self.name(), self.description(), vec![f])
    }
}

#[cfg(test)]
mod tests {
    use super::super::tests::{design, run_check};
    use super::super::CheckOptions;
    use crate::fabricate::build_part;

    #[test]
    fn lower_limit_fails_and_mass_matches_design() {
        let d = design();
        let part = build_part(d);
        let o = CheckOptions::for_design(d);
        let r = run_check("mass", d, &part, o.clone());
        assert!(r.passed);
        assert!((r.worst.as_ref().unwrap().measured - d.mass_properties.mass_g).abs() < 1e-9);
        let r = run_check(
            "mass",
            d,
            &part,
            CheckOptions {
                max_mass_g: 100.0,
                ..o
            },
        );
        assert!(!r.passed);
    }
}
