//! Symmetry: the part is mirror-symmetric about the `y` axis, measured as the
//! offset of its centre of mass from the axis, `|M_x| / m` (plate, holes,
//! sockets and balls), against a tolerance (default 0.05 mm).

use super::{Check, CheckInput, CheckReport, Finding, Requirement};
use crate::mass::MassProperties;

/// The symmetry check.
pub struct Symmetry;

/// Mass properties of a part, from its geometry.
pub fn part_mass_properties(input: &CheckInput) -> MassProperties {
    let (d, part) = (input.design, input.part);
    MassProperties::cut_plate(
        &part.outline,
        part.holes.iter().map(|h| (h.center_mm, h.side_mm)),
        part.sockets.iter().map(|s| (s.center_mm, s.diameter_mm)),
        part.thickness_mm,
        part.density_g_per_cm3 * 1e-3,
        part.balls.iter().map(|b| b.center_mm),
        &d.weight.ball(),
    )
}

impl Check for Symmetry {
    fn name(&self) -> &'static str {
        "symmetry"
    }
    fn description(&self) -> &'static str {
        "centre of mass on the handle axis (mirror symmetry)"
    }
    fn run(&self, input: &CheckInput) -> CheckReport {
        let p = part_mass_properties(input);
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
