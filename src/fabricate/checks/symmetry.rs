//! Symmetry: the part is mirror-symmetric about the `y` axis, measured as the
//! offset of its centre of mass from the axis, `|M_x| / m` (plate, holes,
//! sockets and balls), against a tolerance (default 0.05 mm). An asymmetric
//! design (`request.options.grid.symmetry` none) is checked for its centre
//! of mass where the design puts it instead: `|M_x/m − M_x'/m'|` between the
//! part as cut and the design's own mass properties, to the same tolerance.

use super::{Check, CheckInput, CheckReport, Finding, Requirement};
use crate::document::part_mass_properties;

/// The symmetry check.
pub struct Symmetry;

impl Check for Symmetry {
    fn name(&self) -> &'static str {
        "symmetry"
    }
    fn description(&self) -> &'static str {
        "centre of mass on the handle axis (mirror symmetry), or where an asymmetric design puts it"
    }
    fn run(&self, input: &CheckInput) -> CheckReport {
        let p = part_mass_properties(input.part, &input.design.controller.weight.weight());
        let offset = p.mx_g_mm / p.mass_g.max(1e-12);
        let (measured, what) = if input.design.request.options.grid.symmetry.is_mirror() {
            (
                offset.abs(),
                format!("|M_x| / m (M_x = {:.3} g·mm)", p.mx_g_mm),
            )
        } else {
            let d = &input.design.mass_properties;
            let designed = d.mx_g_mm / d.mass_g.max(1e-12);
            (
                (offset - designed).abs(),
                format!(
                    "|M_x/m − designed| (centre of mass {offset:+.3} mm beside the axis, designed {designed:+.3} mm)"
                ),
            )
        };
        let f = Finding {
            cell: None,
            at_mm: Some([offset, p.my_g_mm / p.mass_g.max(1e-12)]),
            measured,
            required: input.options.symmetry_tolerance_mm,
            requirement: Requirement::AtMost,
            unit: "mm",
            what,
        };
        CheckReport::from_findings(self.name(), self.description(), vec![f])
    }
}

#[cfg(test)]
mod tests {
    use super::super::tests::{design, run_check};
    use super::super::CheckOptions;
    use crate::fabricate::build_part;

    /// Drops one ball right of the axis, and its socket, from `part`.
    fn drop_a_ball_right_of_the_axis(part: &mut crate::fabricate::Part) {
        let b = part
            .balls
            .iter()
            .position(|b| b.center_mm[0] > 1.0)
            .unwrap();
        let c = part.balls.remove(b).center_mm;
        part.sockets.retain(|s| s.center_mm != c);
    }

    #[test]
    fn one_sided_ball_fails() {
        let d = design();
        let mut part = build_part(d);
        assert!(run_check("symmetry", d, &part, CheckOptions::for_design(d)).passed);
        drop_a_ball_right_of_the_axis(&mut part);
        let r = run_check("symmetry", d, &part, CheckOptions::for_design(d));
        assert!(!r.passed, "{r:?}");
        assert!(r.failures[0].measured > 0.05);
    }

    /// An asymmetric design is held to its own centre of mass: the part as
    /// designed passes, a part that lost a ball does not.
    #[test]
    fn an_asymmetric_design_is_held_to_its_own_centre_of_mass() {
        let mut d = design().clone();
        d.request.options.grid.symmetry = crate::outline::Symmetry::None;
        let mut part = build_part(&d);
        let ok = run_check("symmetry", &d, &part, CheckOptions::for_design(&d));
        assert!(ok.passed, "{ok:?}");
        drop_a_ball_right_of_the_axis(&mut part);
        let r = run_check("symmetry", &d, &part, CheckOptions::for_design(&d));
        assert!(!r.passed, "{r:?}");
        assert!(r.failures[0].what.contains("designed"), "{r:?}");
    }
}
