//! Symmetry: the part is mirror-symmetric about the `y` axis, measured as the
//! offset of its centre of mass from the axis, `|M_x| / m` (plate, holes,
//! sockets and balls), against a tolerance (default 0.05 mm).

use super::{Check, CheckInput, CheckReport, Finding, Requirement};
use crate::document::part_mass_properties;

/// The symmetry check.
pub struct Symmetry;

impl Check for Symmetry {
    fn name(&self) -> &'static str {
        "symmetry"
    }
    fn description(&self) -> &'static str {
        "centre of mass on the handle axis (mirror symmetry)"
    }
    fn run(&self, input: &CheckInput) -> CheckReport {
        let p = part_mass_properties(input.part, &input.design.controller.weight.ball());
        let offset = p.mx_g_mm / p.mass_g.max(1e-12);
        let f = Finding {
            cell: None,
            at_mm: Some([offset, p.my_g_mm / p.mass_g.max(1e-12)]),
            measured: offset.abs(),
            required: input.options.symmetry_tolerance_mm,
            requirement: Requirement::AtMost,
            unit: "mm",
            what: format!("|M_x| / m (M_x = {:.3} g·mm)", p.mx_g_mm),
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
    fn one_sided_ball_fails() {
        let d = design();
        let mut part = build_part(d);
        assert!(run_check("symmetry", d, &part, CheckOptions::for_design(d)).passed);
        // Drop one ball of a mirrored pair (and its socket).
        let b = part
            .balls
            .iter()
            .position(|b| b.center_mm[0] > 1.0)
            .unwrap();
        let c = part.balls.remove(b).center_mm;
        part.sockets.retain(|s| s.center_mm != c);
        let r = run_check("symmetry", d, &part, CheckOptions::for_design(d));
        assert!(!r.passed, "{r:?}");
        assert!(r.failures[0].measured > 0.05);
    }
}
