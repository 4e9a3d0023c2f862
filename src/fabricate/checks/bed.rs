//! Bed: the part fits the machine bed (a laser's, `--bed WxH`, default
//! 600 × 400 mm; or a printer's, `--printer NAME`, default `prusa-mk4` for a
//! printed plate) as drawn, turned 90°, or turned by any whole degree (the
//! diagonal among them). The findings are the part's width and height on
//! the bed in the orientation that fits with the most room, or, when none
//! fits, in the one that overshoots least, and name the bed and the angle.

use super::{Check, CheckInput, CheckReport, Finding, Requirement};

/// The bed check.
pub struct Bed;

/// Angles tried, degrees: 0 and 90 first, then every whole degree.
fn angles() -> impl Iterator<Item = u32> {
    [0, 90].into_iter().chain((1..180).filter(|&a| a != 90))
}

/// Width and height of the points turned by `deg` degrees, mm.
fn extent(points: &[[f64; 2]], deg: u32) -> (f64, f64) {
    let (s, c) = f64::from(deg).to_radians().sin_cos();
    let mut b = [f64::MAX, f64::MAX, f64::MIN, f64::MIN];
    for p in points {
        let (x, y) = (c * p[0] - s * p[1], s * p[0] + c * p[1]);
        b = [b[0].min(x), b[1].min(y), b[2].max(x), b[3].max(y)];
    }
    (b[2] - b[0], b[3] - b[1])
}

impl Check for Bed {
    fn name(&self) -> &'static str {
        "bed"
    }
    fn description(&self) -> &'static str {
        "part fits the machine bed"
    }
    fn run(&self, input: &CheckInput) -> CheckReport {
        let [bw, bh] = input.options.bed_mm;
        let outline = &input.part.outline;
        // Overshoot of an orientation: ≤ 0 when it fits (−room).
        let over = |(w, h): (f64, f64)| (w - bw).max(h - bh);
        let turns: Vec<(u32, (f64, f64))> = angles().map(|a| (a, extent(outline, a))).collect();
        let fitting = turns.iter().find(|(_, e)| over(*e) <= super::EPS_MM);
        let &(deg, (pw, ph)) = fitting
            .or_else(|| turns.iter().min_by(|a, b| over(a.1).total_cmp(&over(b.1))))
            .unwrap_or(&(0, (0.0, 0.0)));
        let how = match deg {
            0 => "as drawn".to_string(),
            90 => "turned 90°".to_string(),
            d => format!("turned {d}°"),
        };
        let bed = &input.options.bed_name;
        let excess = over((pw, ph));
        let tail = if fitting.is_some() {
            String::new()
        } else {
            format!("; {excess:.1} mm over in the best orientation")
        };
        let findings = vec![
            Finding {
                cell: None,
                at_mm: None,
                measured: pw,
                required: bw,
                requirement: Requirement::AtMost,
                unit: "mm",
                what: format!("part width on the {bed} ({how}){tail}"),
            },
            Finding {
                cell: None,
                at_mm: None,
                measured: ph,
                required: bh,
                requirement: Requirement::AtMost,
                unit: "mm",
                what: format!("part height on the {bed} ({how}){tail}"),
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
