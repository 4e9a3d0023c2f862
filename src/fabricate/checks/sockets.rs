//! Sockets: every socket is the ball's diameter plus the material's fit
//! clearance, lies inside its grid cell, and holds exactly one ball at its
//! centre.

use super::{Check, CheckInput, CheckReport, Finding, Requirement};

/// The socket check.
pub struct Sockets;

/// Tolerance on the socket diameter, mm.
const DIAMETER_TOLERANCE_MM: f64 = 1e-3;

impl Check for Sockets {
    fn name(&self) -> &'static str {
        "sockets"
    }
    fn description(&self) -> &'static str {
        "socket diameter = ball + clearance, inside its cell, one ball each"
    }
    fn run(&self, input: &CheckInput) -> CheckReport {
        let d = input.design;
        let want = d.controller.socket_diameter_mm();
        let mut findings = Vec::new();
        for s in &input.part.sockets {
            let cell = super::cell_at(input, s.center_mm);
            findings.push(Finding {
                cell,
                at_mm: Some(s.center_mm),
                measured: (s.diameter_mm - want).abs(),
                required: DIAMETER_TOLERANCE_MM,
                requirement: Requirement::AtMost,
                unit: "mm",
                what: format!("|diameter − {want:.2} mm (ball + clearance)|"),
            });
            // Room left between the socket and its cell's edge (negative: it pokes out).
            let room = match cell.map(|i| &d.controller.cells[i]) {
                Some(c) => {
                    let off = (s.center_mm[0] - c.center_mm[0])
                        .abs()
                        .max((s.center_mm[1] - c.center_mm[1]).abs());
                    c.size_mm / 2.0 - off - s.diameter_mm / 2.0
                }
                None => -s.diameter_mm / 2.0,
            };
            findings.push(Finding {
                cell,
                at_mm: Some(s.center_mm),
                measured: room,
                required: 0.0,
                requirement: Requirement::AtLeast,
                unit: "mm",
                what: "room between socket and cell edge".into(),
            });
            let balls = input
                .part
                .balls
                .iter()
                .filter(|b| {
                    (b.center_mm[0] - s.center_mm[0]).hypot(b.center_mm[1] - s.center_mm[1]) < 1e-6
                })
                .count();
            findings.push(Finding {
                cell,
                at_mm: Some(s.center_mm),
                measured: balls as f64,
                required: 1.0,
                requirement: Requirement::AtLeast,
                unit: "",
                what: "balls in the socket".into(),
            });
        }
        findings.push(Finding {
            cell: None,
            at_mm: None,
            measured: input.part.balls.len() as f64,
            required: input.part.sockets.len() as f64,
            requirement: Requirement::AtMost,
            unit: "",
            what: "balls (one per socket)".into(),
        });
        CheckReport::from_findings(self.name(), self.description(), findings)
    }
}

#[cfg(test)]
mod tests {
    use super::super::tests::{design, run_check};
    use super::super::CheckOptions;
    use crate::fabricate::build_part;

    #[test]
    fn wrong_diameter_and_stray_socket_fail() {
        let d = design();
        let mut part = build_part(d);
        assert!(run_check("sockets", d, &part, CheckOptions::for_design(d)).passed);
        part.sockets[0].diameter_mm = 8.5;
        part.sockets[1].center_mm[0] += 1.0;
        let r = run_check("sockets", d, &part, CheckOptions::for_design(d));
        assert!(!r.passed);
        assert!(
            r.failures.iter().any(|f| (f.measured - 0.6).abs() < 1e-9),
            "{r:?}"
        );
        assert!(
            r.failures
                .iter()
                .any(|f| f.what.contains("cell edge") || f.what.contains("balls in")),
            "{r:?}"
        );
    }
}
