//! Sockets: every socket is the weight's shape (a circle for a ball, a
//! hexagon for a hex nut) and size (the ball's diameter, or the nut's width
//! across flats, plus the material's fit clearance), lies inside its grid
//! cell, and holds exactly one weight at its centre.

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
        "socket shape and diameter = weight + clearance, inside its cell, one weight each"
    }
    fn run(&self, input: &CheckInput) -> CheckReport {
        let d = input.design;
        let want = d.controller.socket_diameter_mm();
        let weight = d.controller.weight.weight();
        let shape = weight.socket_shape();
        let mut findings = Vec::new();
        for s in &input.part.sockets {
            let cell = super::cell_at(input, s.center_mm);
            findings.push(Finding {
                cell,
                at_mm: Some(s.center_mm),
                measured: f64::from(u8::from(s.shape == shape)),
                required: 1.0,
                requirement: Requirement::AtLeast,
                unit: "",
                what: format!("socket of the {}'s shape ({shape:?})", weight.noun()).to_lowercase(),
            });
            findings.push(Finding {
                cell,
                at_mm: Some(s.center_mm),
                measured: (s.diameter_mm - want).abs(),
                required: DIAMETER_TOLERANCE_MM,
                requirement: Requirement::AtMost,
                unit: "mm",
                what: format!("|diameter − {want:.2} mm ({} + clearance)|", weight.noun()),
            });
            // Room left between the socket and its cell's edge (negative: it pokes out).
            let room = match cell.map(|i| &d.controller.cells[i]) {
                Some(c) => {
                    // Half extents: a circle's radius; a hexagon's corners
                    // along x, its flats along y.
                    let r = s.diameter_mm / 2.0;
                    let (ex, ey) = match s.shape {
                        heft_formats::SocketShape::Circle => (r, r),
                        heft_formats::SocketShape::Hexagon => (r, r * 3f64.sqrt() / 2.0),
                    };
                    (c.size_mm / 2.0 - (s.center_mm[0] - c.center_mm[0]).abs() - ex)
                        .min(c.size_mm / 2.0 - (s.center_mm[1] - c.center_mm[1]).abs() - ey)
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
                what: format!("{}s in the socket", weight.noun()),
            });
        }
        findings.push(Finding {
            cell: None,
            at_mm: None,
            measured: input.part.balls.len() as f64,
            required: input.part.sockets.len() as f64,
            requirement: Requirement::AtMost,
            unit: "",
            what: format!("{}s (one per socket)", weight.noun()),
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

    #[test]
    fn a_socket_of_another_shape_fails() {
        let d = design();
        let mut part = build_part(d);
        part.sockets[0].shape = heft_formats::SocketShape::Hexagon;
        let r = run_check("sockets", d, &part, CheckOptions::for_design(d));
        assert!(!r.passed);
        assert!(
            r.failures
                .iter()
                .any(|f| f.what == "socket of the ball's shape (circle)" && f.measured == 0.0),
            "{r:?}"
        );
    }
}
