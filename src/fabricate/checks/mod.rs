//! Manufacturability checks, one per file, as fornjot's validation checks:
//! each returns structured findings — where (cell or coordinate), what was
//! measured and what is required — and the tests make each fail on purpose.
//!
//! # Units
//! mm, g, g·mm, handle frame.

pub mod bed;
pub mod bound;
pub mod carving_size;
pub mod cut;
pub mod handle;
pub mod margin;
pub mod mass;
pub mod sockets;
pub mod stiffness;
pub mod strength;
pub mod symmetry;
pub mod web;

pub use cut::Cut;

use crate::document::Design;
use crate::structure::{Requirements, Structure, SwingLoad};
use heft_formats::{Part, Point};
use serde::Serialize;
use std::fmt::Write as _;

pub use crate::design::grid::DEFAULT_MARGIN_MM;
pub use crate::design::pipeline::DEFAULT_MAX_MASS_G;
pub use crate::design::webs::DEFAULT_MIN_WEB_MM;
/// Default machine bed of a laser-cut plate (a common laser's), mm.
pub const DEFAULT_BED_MM: [f64; 2] = [600.0, 400.0];
/// Default largest offset of the centre of mass from the axis, mm.
pub const DEFAULT_SYMMETRY_TOLERANCE_MM: f64 = 0.05;
/// Slack for rounding in comparisons, mm.
pub const EPS_MM: f64 = 1e-6;

/// How a printer's bed is named in findings.
pub fn printer_bed_name(p: &crate::printer::Printer) -> String {
    format!(
        "{} bed ({}, {} × {} mm)",
        p.name, p.description, p.bed_mm[0], p.bed_mm[1]
    )
}

/// Options of the checks.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CheckOptions {
    /// Smallest distance from a hole or socket to the outline, mm; default 5.
    pub margin_mm: f64,
    /// Smallest web between neighbouring cuts of the finished part, mm; default 1.
    pub min_web_mm: f64,
    /// Laser kerf, mm, compensated in the cut paths (the webs stay as
    /// designed); default 0.
    pub kerf_mm: f64,
    /// Machine bed `[width, height]`, mm; default 600 × 400 for a laser-cut
    /// plate, the default printer's (250 × 210) for a printed one.
    pub bed_mm: [f64; 2],
    /// What the bed is, for the findings; default the material's default bed.
    pub bed_name: String,
    /// Whether the bed is a printer's: it keeps
    /// [`heft_formats::placement::PRINT_BED_MARGIN_MM`] free around the
    /// part for the skirt, and the 3MF is placed on it; default whether the
    /// material is printed.
    pub printer_bed: bool,
    /// Mass limit, g; default 150.
    pub max_mass_g: f64,
    /// Largest offset of the centre of mass from the `y` axis, mm; default 0.05.
    pub symmetry_tolerance_mm: f64,
    /// The user's bound `[x_min, x_max, y_min, y_max]`, mm; default none.
    pub bound_mm: Option<[f64; 4]>,
    /// Smallest square that is cut, mm; default the design's.
    pub min_feature_mm: f64,
    /// Largest square, mm; default the design's (10 · √0.81 = 9).
    pub max_square_mm: f64,
    /// The swing the plate is analysed under; default
    /// [`SwingLoad::default`] (300 rad/s², 20 rad/s, gravity).
    pub swing: SwingLoad,
    /// What the swung plate must keep to; default
    /// [`Requirements::default`] (safety 2, 40 mm, 8 Hz).
    pub structure: Requirements,
}

impl CheckOptions {
    /// The defaults, with the feature sizes the design was made with.
    pub fn for_design(d: &Design) -> Self {
        let printers = crate::printer::Printers::builtin();
        let printer = printers
            .get(crate::printer::DEFAULT_PRINTER)
            .ok()
            .filter(|_| d.controller.material.is_printed());
        let (bed_mm, bed_name) = match printer {
            Some(p) => (
                p.bed_mm,
                format!("{} (the default printer)", printer_bed_name(p)),
            ),
            None => (
                DEFAULT_BED_MM,
                format!(
                    "laser bed {} × {} mm (the default)",
                    DEFAULT_BED_MM[0], DEFAULT_BED_MM[1]
                ),
            ),
        };
        CheckOptions {
            printer_bed: printer.is_some(),
            bed_mm,
            bed_name,
            margin_mm: DEFAULT_MARGIN_MM,
            min_web_mm: DEFAULT_MIN_WEB_MM,
            kerf_mm: 0.0,
            max_mass_g: DEFAULT_MAX_MASS_G,
            symmetry_tolerance_mm: DEFAULT_SYMMETRY_TOLERANCE_MM,
            bound_mm: None,
            min_feature_mm: d.request.options.min_feature_mm,
            max_square_mm: d.request.options.grid.cell_size_mm
                * d.request.options.max_carve_ratio.sqrt(),
            swing: d
                .result
                .structure
                .as_ref()
                .map_or_else(SwingLoad::default, |s| s.load),
            structure: Requirements::default(),
        }
    }
}

impl CheckOptions {
    /// The bed the part is placed on.
    pub fn bed(&self) -> heft_formats::placement::Bed {
        heft_formats::placement::Bed {
            name: self.bed_name.clone(),
            size_mm: self.bed_mm,
            margin_mm: if self.printer_bed {
                heft_formats::placement::PRINT_BED_MARGIN_MM
            } else {
                0.0
            },
        }
    }
}

/// What a check reads.
pub struct CheckInput<'a> {
    /// The design.
    pub design: &'a Design,
    /// Its part.
    pub part: &'a Part,
    /// Options.
    pub options: CheckOptions,
    /// The design's cells by centre, for `cell_at`.
    pub cells: CellIndex,
    /// The structural analysis of the part under `options.swing`, or why
    /// there is none.
    pub structure: std::result::Result<Structure, String>,
}

/// The structural analysis of the input, or why the structural checks
/// do not apply.
pub(crate) fn structure_of<'a>(
    input: &'a CheckInput,
) -> std::result::Result<&'a Structure, String> {
    input.structure.as_ref().map_err(Clone::clone)
}

/// The analysis of `part` of `design` under `swing`, or why there is none.
pub fn analysed(
    design: &Design,
    part: &Part,
    swing: SwingLoad,
) -> std::result::Result<Structure, String> {
    match crate::fabricate::structure::analyse(design, part, swing) {
        Ok(Some(a)) => Ok(a.structure),
        Ok(None) => Err(format!(
            "{} has no mechanics (Young's modulus, bending strength) in its materials file",
            design.controller.material.name
        )),
        Err(e) => Err(format!("the analysis failed: {e}")),
    }
}

/// The cells of a design by their centre rounded to 1 µm, so that a cut
/// finds its cell in constant time.
#[derive(Debug, Clone, Default)]
pub struct CellIndex(std::collections::HashMap<[i64; 2], usize>);

impl CellIndex {
    /// Indexes the cells of `design`.
    pub fn new(design: &Design) -> Self {
        CellIndex(
            design
                .controller
                .cells
                .iter()
                .map(|c| (Self::key(c.center_mm), c.id))
                .collect(),
        )
    }

    fn key(p: Point) -> [i64; 2] {
        p.map(|v| crate::num::to_i64((v * 1e3).round()))
    }
}

/// How the measured value must compare with the required one.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Requirement {
    /// measured ≥ required.
    AtLeast,
    /// measured ≤ required.
    AtMost,
}

/// One measurement of a check.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Finding {
    /// The grid cell, when the finding is about one.
    pub cell: Option<usize>,
    /// Where, mm.
    pub at_mm: Option<Point>,
    /// What was measured, in `unit`.
    pub measured: f64,
    /// What is required, in `unit`.
    pub required: f64,
    /// How they must compare.
    pub requirement: Requirement,
    /// Unit of both.
    pub unit: &'static str,
    /// What it is about.
    pub what: String,
}

impl Finding {
    /// Whether the measurement meets the requirement (with [`EPS_MM`] slack).
    pub fn passes(&self) -> bool {
        match self.requirement {
            Requirement::AtLeast => self.measured >= self.required - EPS_MM,
            Requirement::AtMost => self.measured <= self.required + EPS_MM,
        }
    }

    /// How far it is from failing (positive: passes with room).
    fn slack(&self) -> f64 {
        match self.requirement {
            Requirement::AtLeast => self.measured - self.required,
            Requirement::AtMost => self.required - self.measured,
        }
    }
}

/// The outcome of one check.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CheckReport {
    /// Name, e.g. `margin`.
    pub check: &'static str,
    /// What it verifies.
    pub description: &'static str,
    /// Whether every finding passes.
    pub passed: bool,
    /// Set when the check did not apply (e.g. no bound given).
    pub skipped: Option<String>,
    /// The finding closest to failing (or the first failing one).
    pub worst: Option<Finding>,
    /// Every failing finding.
    pub failures: Vec<Finding>,
    /// How many measurements were made.
    pub measured: usize,
}

impl CheckReport {
    /// A report from measurements.
    pub(crate) fn from_findings(
        check: &'static str,
        description: &'static str,
        findings: Vec<Finding>,
    ) -> Self {
        let worst = findings
            .iter()
            .min_by(|a, b| a.slack().total_cmp(&b.slack()))
            .cloned();
        let failures: Vec<Finding> = findings.iter().filter(|f| !f.passes()).cloned().collect();
        CheckReport {
            check,
            description,
            passed: failures.is_empty(),
            skipped: None,
            worst,
            failures,
            measured: findings.len(),
        }
    }

    /// A report of `measured` measurements of which `findings` are the
    /// failures and the one of least slack (the others passed and are not
    /// kept, as [`Self::from_findings`] would not keep them either).
    pub(crate) fn from_some_findings(
        check: &'static str,
        description: &'static str,
        measured: usize,
        findings: Vec<Finding>,
    ) -> Self {
        CheckReport {
            measured,
            ..Self::from_findings(check, description, findings)
        }
    }

    /// A check that did not apply.
    pub fn skipped(check: &'static str, description: &'static str, why: &str) -> Self {
        CheckReport {
            check,
            description,
            passed: true,
            skipped: Some(why.into()),
            worst: None,
            failures: vec![],
            measured: 0,
        }
    }
}

/// A manufacturability check.
pub trait Check: Sync {
    /// Name, e.g. `margin`.
    fn name(&self) -> &'static str;
    /// What it verifies.
    fn description(&self) -> &'static str;
    /// Runs it.
    fn run(&self, input: &CheckInput) -> CheckReport;
}

/// The registry of checks, in report order.
pub const CHECKS: &[&dyn Check] = &[
    &margin::Margin,
    &carving_size::CarvingSize,
    &sockets::Sockets,
    &web::Web,
    &handle::HandleFree,
    &bound::InsideBound,
    &symmetry::Symmetry,
    &bed::Bed,
    &mass::Mass,
    &strength::Strength,
    &stiffness::Stiffness,
];

/// Runs every check.
pub fn run_all(design: &Design, part: &Part, options: CheckOptions) -> Vec<CheckReport> {
    run_all_with(design, part, options, None)
}

/// Runs every check, the structural ones on `known`, the analysis of
/// this very `part` made before (by the design that made it, in this
/// process), when it is of the swing the options ask for; otherwise the
/// part is analysed.
pub fn run_all_with(
    design: &Design,
    part: &Part,
    options: CheckOptions,
    known: Option<&Structure>,
) -> Vec<CheckReport> {
    let structure = match known {
        Some(s) if s.load == options.swing && s.material == part.material => Ok(s.clone()),
        _ => analysed(design, part, options.swing),
    };
    run_all_on(design, part, options, structure)
}

/// Runs every check, the structural ones on `structure`: the analysis of
/// `part` under `options.swing` ([`analysed`]), or why there is none.
pub fn run_all_on(
    design: &Design,
    part: &Part,
    options: CheckOptions,
    structure: std::result::Result<Structure, String>,
) -> Vec<CheckReport> {
    let input = CheckInput {
        design,
        part,
        structure,
        options,
        cells: CellIndex::new(design),
    };
    CHECKS.iter().map(|c| c.run(&input)).collect()
}

/// Whether every check passed.
pub fn all_passed(reports: &[CheckReport]) -> bool {
    reports.iter().all(|r| r.passed)
}

fn place(f: &Finding) -> String {
    match (f.cell, f.at_mm) {
        (Some(c), Some(p)) => format!("cell {c} ({:.1}, {:.1})", p[0], p[1]),
        (None, Some(p)) => format!("({:.1}, {:.1})", p[0], p[1]),
        (Some(c), None) => format!("cell {c}"),
        (None, None) => "part".into(),
    }
}

/// The reports as a table.
pub fn table(reports: &[CheckReport]) -> String {
    let mut s = String::new();
    let row = |s: &mut String, cols: [&str; 6]| {
        let _ = writeln!(
            s,
            "{:<14} {:<6} {:>12} {:>14}  {:<24} {}",
            cols[0], cols[1], cols[2], cols[3], cols[4], cols[5]
        );
    };
    row(
        &mut s,
        ["check", "result", "measured", "required", "where", "what"],
    );
    for r in reports {
        let status = if r.skipped.is_some() {
            "skip"
        } else if r.passed {
            "ok"
        } else {
            "FAIL"
        };
        match (&r.skipped, &r.worst) {
            (Some(why), _) => row(&mut s, [r.check, status, "-", "-", "-", why]),
            (None, None) => row(
                &mut s,
                [r.check, status, "-", "-", "-", "nothing to measure"],
            ),
            (None, Some(_)) => {
                let shown: Vec<&Finding> = if r.failures.is_empty() {
                    r.worst.iter().collect()
                } else {
                    r.failures.iter().take(5).collect()
                };
                for (k, f) in shown.iter().enumerate() {
                    let op = match f.requirement {
                        Requirement::AtLeast => ">=",
                        Requirement::AtMost => "<=",
                    };
                    let (name, st) = if k == 0 { (r.check, status) } else { ("", "") };
                    let _ = writeln!(
                        s,
                        "{:<14} {:<6} {:>9.3} {:<2} {:>2} {:>8.3} {:<3}  {:<24} {}",
                        name,
                        st,
                        f.measured,
                        f.unit,
                        op,
                        f.required,
                        f.unit,
                        place(f),
                        f.what
                    );
                }
                if r.failures.len() > 5 {
                    let _ = writeln!(
                        s,
                        "{:<14} {:<6} … and {} more failures",
                        "",
                        "",
                        r.failures.len() - 5
                    );
                }
            }
        }
    }
    let failed = reports.iter().filter(|r| !r.passed).count();
    let _ = writeln!(
        s,
        "{} checks, {} passed, {} failed",
        reports.len(),
        reports.len() - failed,
        failed
    );
    s
}

/// The grid cell of a design whose centre is `p`, if any.
pub(crate) fn cell_at(input: &CheckInput, p: Point) -> Option<usize> {
    input.cells.0.get(&CellIndex::key(p)).copied()
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::design::run;
    use std::sync::OnceLock;

    /// One paper-frame design shared by the check tests.
    pub(crate) fn design() -> &'static Design {
        static D: OnceLock<Design> = OnceLock::new();
        D.get_or_init(|| {
            let paper = crate::design::testing::PaperFrame::new();
            let req = paper.request(300.0, 160.0);
            crate::assemble::assemble(&req, "embedded".into(), None, &run(&req).unwrap()).unwrap()
        })
    }

    /// Runs check `name` on a design and part.
    pub(crate) fn run_check(
        name: &str,
        d: &Design,
        part: &Part,
        options: CheckOptions,
    ) -> CheckReport {
        let c = CHECKS.iter().find(|c| c.name() == name).unwrap();
        c.run(&CheckInput {
            design: d,
            part,
            structure: analysed(d, part, options.swing),
            options,
            cells: CellIndex::new(d),
        })
    }

    /// The design core alone (no structural limit: the application keeps
    /// the strength) makes a design that is manufacturable but carved to
    /// 1 mm webs just beyond the handle, where the swing breaks it.
    #[test]
    fn regression_the_core_design_is_manufacturable_but_its_webs_beyond_the_handle_break() {
        let d = design();
        let part = crate::fabricate::build_part(d);
        let reports = run_all(d, &part, CheckOptions::for_design(d));
        let t = table(&reports);
        for r in &reports {
            assert_eq!(r.passed, r.check != "strength", "{t}");
        }
        assert!(t.contains("11 checks, 10 passed, 1 failed"), "{t}");
        let strength = reports.iter().find(|r| r.check == "strength").unwrap();
        let at = strength.worst.as_ref().unwrap().at_mm.unwrap();
        let handle_end_mm = d.controller.handle.length_mm / 2.0;
        assert!(
            at[1] > handle_end_mm && at[1] < handle_end_mm + 20.0,
            "{at:?}"
        );
        let webs = reports.iter().find(|r| r.check == "web").unwrap();
        assert!((webs.worst.as_ref().unwrap().measured - 1.0).abs() < 1e-6);
    }

    #[test]
    fn cut_distances() {
        let a = Cut::Square {
            center: [0.0, 0.0],
            side: 9.0,
        };
        let b = Cut::Square {
            center: [10.0, 0.0],
            side: 9.0,
        };
        assert!((a.distance_to(&b) - 1.0).abs() < 1e-12);
        let c = Cut::Circle {
            center: [10.0, 0.0],
            r: 4.55,
        };
        assert!((a.distance_to(&c) - 0.95).abs() < 1e-12);
        assert!((a.distance_to_segment([-20.0, 10.0], [20.0, 10.0]) - 5.5).abs() < 1e-12);
        assert_eq!(a.distance_to_segment([-20.0, 0.0], [20.0, 0.0]), 0.0);
        // Hexagons of corners on r = 6 (flats ±3√3): side by side along x
        // corner to corner, along y flat to flat, against a square, a
        // circle, a segment and overlapping.
        let r = 6.0;
        let flat = r * 3f64.sqrt() / 2.0;
        let hex = |x: f64, y: f64| Cut::Hexagon { center: [x, y], r };
        assert!((hex(0.0, 0.0).distance_to(&hex(13.0, 0.0)) - 1.0).abs() < 1e-12);
        assert!((hex(0.0, 0.0).distance_to(&hex(0.0, 13.0)) - (13.0 - 2.0 * flat)).abs() < 1e-12);
        assert!((hex(20.0, 0.0).distance_to(&a) - (20.0 - r - 4.5)).abs() < 1e-12);
        assert!((hex(30.0, 0.0).distance_to(&c) - (14.0 - 4.55)).abs() < 1e-12);
        assert!((hex(0.0, 20.0).distance_to_point([0.0, 30.0]) - (10.0 - flat)).abs() < 1e-12);
        assert!(
            (hex(0.0, 0.0).distance_to_segment([-20.0, 10.0], [20.0, 10.0]) - (10.0 - flat)).abs()
                < 1e-12
        );
        assert_eq!(
            hex(0.0, 0.0).distance_to_segment([-20.0, 1.0], [20.0, 1.0]),
            0.0
        );
        assert_eq!(hex(0.0, 0.0).distance_to(&hex(5.0, 0.0)), 0.0);
        assert_eq!(
            hex(0.0, 0.0).distance_to(&Cut::Square {
                center: [0.0, 0.0],
                side: 1.0
            }),
            0.0
        );
        assert!(
            (hex(0.0, 0.0).distance_to_rect([10.0, -1.0, 20.0, 1.0]) - (10.0 - r)).abs() < 1e-12
        );
    }
}
