//! Web: the material between neighbouring holes and sockets is at least the
//! minimum web (default 1 mm). The web measured is the one of the finished
//! part: a kerf is compensated in the cut paths (each hole's path is inset
//! by half of it, so the beam's edge falls on the hole's edge), so the kerf
//! neither thins nor excuses a web.

use super::{Check, CheckInput, CheckReport, Cut, Finding, Requirement};
use crate::geometry::buckets::Buckets;

/// The web check.
pub struct Web;

impl Check for Web {
    fn name(&self) -> &'static str {
        "web"
    }
    fn description(&self) -> &'static str {
        "material between neighbouring holes and sockets"
    }
    fn run(&self, input: &CheckInput) -> CheckReport {
        let cuts = Cut::all(input.part);
        let required = input.options.min_web_mm;
        // Neighbours by a uniform bucket grid of 20 mm, so this stays linear.
        let buckets = Buckets::new(cuts.iter().map(Cut::center), 20.0);
        // Every pair is measured; a finding (with its text) is made only of
        // the failures and the least slack, which are all a report keeps.
        let mut measured = 0;
        let mut least: Option<(f64, usize, usize)> = None;
        let mut failing = Vec::new();
        for (i, a) in cuts.iter().enumerate() {
            for j in buckets.near(a.center()) {
                if j <= i {
                    continue;
                }
                let web = cuts[j].distance_to(a);
                if web > 5.0 * required.max(1.0) {
                    continue;
                }
                measured += 1;
                if least.is_none_or(|(w, ..)| web < w) {
                    least = Some((web, i, j));
                }
                if web < required - super::EPS_MM {
                    failing.push((web, i, j));
                }
            }
        }
        let finding = |(web, i, j): (f64, usize, usize)| {
            let (ca, cb) = (cuts[i].center(), cuts[j].center());
            Finding {
                cell: super::cell_at(input, ca),
                at_mm: Some([(ca[0] + cb[0]) / 2.0, (ca[1] + cb[1]) / 2.0]),
                measured: web,
                required,
                requirement: Requirement::AtLeast,
                unit: "mm",
                what: format!(
                    "web between cuts at ({:.0}, {:.0}) and ({:.0}, {:.0})",
                    ca[0], ca[1], cb[0], cb[1]
                ),
            }
        };
        let mut findings: Vec<Finding> = failing.into_iter().map(finding).collect();
        if let Some(l) = least.filter(|&(web, ..)| web >= required - super::EPS_MM) {
            findings.push(finding(l));
        }
        CheckReport::from_some_findings(self.name(), self.description(), measured, findings)
    }
}

#[cfg(test)]
mod tests {
    use super::super::tests::{design, run_check};
    use super::super::CheckOptions;
    use crate::fabricate::build_part;

    #[test]
    fn adjacent_sockets_fail_and_kerf_does_not_relax() {
        let d = design();
        let mut part = build_part(d);
        assert!(run_check("web", d, &part, CheckOptions::for_design(d)).passed);
        // Put a socket right next to an existing one: 10 − 9.1 = 0.9 mm web.
        let s = part.sockets[0].clone();
        part.holes.retain(|h| {
            (h.center_mm[0] - s.center_mm[0] - 10.0).abs() > 1e-9
                || (h.center_mm[1] - s.center_mm[1]).abs() > 1e-9
        });
        part.sockets.retain(|o| {
            (o.center_mm[0] - s.center_mm[0] - 10.0).abs() > 1e-9
                || (o.center_mm[1] - s.center_mm[1]).abs() > 1e-9
        });
        part.sockets.push(heft_formats::Socket::circle(
            [s.center_mm[0] + 10.0, s.center_mm[1]],
            9.1,
        ));
        let r = run_check("web", d, &part, CheckOptions::for_design(d));
        assert!(!r.passed);
        assert!(
            r.failures.iter().any(|f| (f.measured - 0.9).abs() < 1e-9),
            "{:?}",
            r.failures
        );
        let kerf = CheckOptions {
            kerf_mm: 0.15,
            ..CheckOptions::for_design(d)
        };
        let r = run_check("web", d, &part, kerf);
        assert!(!r.passed);
        assert!(
            r.failures.iter().all(|f| f.required == 1.0),
            "{:?}",
            r.failures
        );
    }
}
