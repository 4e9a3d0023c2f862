//! Bed: the part fits the machine bed (a laser's, `--bed WxH`, default
//! 600 × 400 mm; or a printer's, `--printer NAME`, default `prusa-mk4` for a
//! printed plate, less the room its skirt takes,
//! [`heft_formats::placement::PRINT_BED_MARGIN_MM`] per side) as drawn,
//! turned 90°, or turned by any whole degree (the diagonal among them), by
//! the rule the 3MF is placed with ([`heft_formats::placement::place`]).
//! The findings are the part's width and height on the bed in the
//! orientation that fits, or, when none fits, in the one that overshoots
//! least, and name the bed and the angle.

use super::{Check, CheckInput, CheckReport, Finding, Requirement};

/// The bed check.
pub struct Bed;

impl Check for Bed {
    fn name(&self) -> &'static str {
        "bed"
    }
    fn description(&self) -> &'static str {
        "part fits the machine bed"
    }
    fn run(&self, input: &CheckInput) -> CheckReport {
        let bed = input.options.bed();
        let placed = heft_formats::placement::place(&input.part.outline, &bed);
        let [pw, ph] = placed.extent_mm;
        let room = bed.room_mm();
        let how = placed.how();
        let kept = if bed.margin_mm > 0.0 {
            format!(", {} mm kept for the skirt", bed.margin_mm)
        } else {
            String::new()
        };
        let tail = if placed.fits {
            String::new()
        } else {
            format!(
                "; {:.1} mm over in the best orientation",
                placed.overshoot_mm
            )
        };
        let name = &bed.name;
        let findings = vec![
            Finding {
                cell: None,
                at_mm: None,
                measured: pw,
                required: room[0],
                requirement: Requirement::AtMost,
                unit: "mm",
                what: format!("part width on the {name} ({how}{kept}){tail}"),
            },
            Finding {
                cell: None,
                at_mm: None,
                measured: ph,
                required: room[1],
                requirement: Requirement::AtMost,
                unit: "mm",
                what: format!("part height on the {name} ({how}{kept}){tail}"),
            },
        ];
        CheckReport::from_findings(self.name(), self.description(), findings)
    }
}

#[cfg(test)]
mod tests {
    use super::super::tests::{design, run_check};
    use super::super::CheckOptions;
    use crate::fabricate::build_part;

    #[test]
    fn small_bed_fails_and_rotation_helps() {
        let d = design();
        let part = build_part(d);
        let mut o = CheckOptions::for_design(d);
        assert!(run_check("bed", d, &part, o.clone()).passed);
        // The part is 200 × 340 mm: a 350 × 210 bed takes it turned.
        o.bed_mm = [350.0, 210.0];
        assert!(run_check("bed", d, &part, o.clone()).passed);
        o.bed_mm = [300.0, 300.0];
        o.bed_name = "test bed".into();
        let r = run_check("bed", d, &part, o.clone());
        assert!(!r.passed);
        // Its diagonal is 394 mm: no turn fits a 300 mm square; the least
        // overshoot is named.
        assert!(r.failures[0].what.contains("test bed"), "{:?}", r.failures);
        assert!(r.failures[0].what.contains("mm over"), "{:?}", r.failures);
    }

    #[test]
    fn a_long_part_fits_a_square_bed_on_its_diagonal() {
        let d = design();
        let mut part = build_part(d);
        // A 20 × 330 mm strip: too long for a 256 mm square either way, but
        // its diagonal is 362 mm.
        part.outline = vec![[-10.0, -30.0], [10.0, -30.0], [10.0, 300.0], [-10.0, 300.0]];
        let mut o = CheckOptions::for_design(d);
        o.bed_mm = [256.0, 256.0];
        let r = run_check("bed", d, &part, o.clone());
        assert!(r.passed, "{:?}", r.worst);
        let what = &r.worst.unwrap().what;
        assert!(what.contains("turned") && !what.contains("90°"), "{what}");
    }
}
