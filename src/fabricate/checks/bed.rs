//! Bed: the part fits the machine bed (`--bed WxH`, default 600 × 400 mm) in
//! either orientation.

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
        let b = input.part.bbox();
        let (w, h) = (b[2] - b[0], b[3] - b[1]);
        let [bw, bh] = input.options.bed_mm;
        // The better orientation: the larger of the two overshoot ratios, minimized.
        let upright = (w / bw).max(h / bh);
        let turned = (h / bw).max(w / bh);
        let (pw, ph, how) = if upright <= turned {
            (w, h, "as drawn")
        } else {
            (h, w, "turned 90°")
        };
        let findings = vec![
            Finding {
                cell: None,
                at_mm: None,
                measured: pw,
                required: bw,
                requirement: Requirement::AtMost,
                unit: "mm",
                what: format!("part width on the bed ({how})"),
            },
            Finding {
                cell: None,
                at_mm: None,
                measured: ph,
                required: bh,
                requirement: Requirement::AtMost,
                unit: "mm",
                what: format!("part height on the bed ({how})"),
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
        assert!(run_check("bed", d, &part, o).passed);
        // The part is 200 × 340 mm: a 350 × 210 bed takes it turned.
        o.bed_mm = [350.0, 210.0];
        assert!(run_check("bed", d, &part, o).passed);
        o.bed_mm = [300.0, 300.0];
        let r = run_check("bed", d, &part, o);
        assert!(!r.passed);
        assert_eq!(r.failures[0].measured, 340.0);
    }
}
