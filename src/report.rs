//! The short text report `heft design` prints.

use crate::design::StageTimings;
use crate::document::Design;
use std::fmt::Write;

/// Renders the report of a design.
pub fn render(d: &Design, timings: Option<&StageTimings>) -> String {
    let mut s = String::new();
    let (Some(c), Some(r), Some(target)) = (&d.result.costs, &d.result.reachable, d.target())
    else {
        return format!(
            "heft controller — {} in {}, {} {}s; mass {:.1} g; perceived {:.1} x {:.1} mm (not optimized)\n",
            d.controller.name, d.controller.material.name, d.cut.balls.len(), d.controller.weight.weight().noun(), d.mass_properties.mass_g, d.result.predicted.length_mm, d.result.predicted.width_mm
        );
    };
    sizes(&mut s, d, target);
    make_up(&mut s, d);
    costs(&mut s, d, c);
    reach(&mut s, d, r);
    structure(&mut s, d);
    if let Some(t) = timings {
        time(&mut s, t);
    }
    s
}

/// The heading, the target and the prediction, the model's error and the
/// model.
fn sizes(s: &mut String, d: &Design, target: crate::outline::ShapeSize) {
    let _ = writeln!(
        s,
        "heft design — outline {} in {}, {} {}s",
        d.controller.name,
        d.controller.material.name,
        d.controller.weight.name,
        d.controller.weight.weight().noun()
    );
    let _ = writeln!(
        s,
        "  target     length {:8.1} mm   width {:8.1} mm",
        target.length_mm, target.width_mm
    );
    let _ = writeln!(
        s,
        "  predicted  length {:8.1} mm   width {:8.1} mm   (off by {:+.2} / {:+.2} mm)",
        d.result.predicted.length_mm,
        d.result.predicted.width_mm,
        d.result.predicted.length_mm - target.length_mm,
        d.result.predicted.width_mm - target.width_mm
    );
    if let (Some(t), Some(o)) = (d.request.target_offset_mm, d.result.predicted_offset_mm) {
        let _ = writeln!(
            s,
            "  offset     target {t:+.1} mm   predicted {o:+.1} mm (off by {:+.2} mm): the centre of mass felt beside the handle axis (+x)",
            o - t
        );
    }
    if let Some([ul, uw]) = d.result.predicted_uncertainty_mm {
        let _ = writeln!(
            s,
            "  error      ± {ul:.1} mm in length, ± {uw:.1} mm in width: the model's own error (a person may feel that much off)"
        );
    }
    let _ = writeln!(
        s,
        "  model      {} [{}]{}",
        d.request.model.name,
        d.request.model.family,
        match d.request.model.basis() {
            crate::document::ModelBasis::Prior => format!(
                " — a PRIOR {}, not measured on people",
                d.request.model.prior_origin()
            ),
            crate::document::ModelBasis::Synthetic =>
                " — fitted to SYNTHETIC data (simulated participants), not to people".into(),
            crate::document::ModelBasis::Measured => String::new(),
        }
    );
}

/// Mass and mass properties, the balls, the carvings.
fn make_up(s: &mut String, d: &Design) {
    let carved_area: f64 = d
        .cut
        .holes
        .iter()
        .map(|h| h.side_mm * h.side_mm)
        .sum::<f64>()
        .abs();
    let _ = writeln!(
        s,
        "  mass       {:.1} g (limit {} g)   Ix {:.4e} g·mm²   Iy {:.4e} g·mm²   My {:.4e} g·mm",
        d.mass_properties.mass_g,
        d.request.options.max_mass_g,
        d.mass_properties.ix_g_mm2,
        d.mass_properties.iy_g_mm2,
        d.mass_properties.my_g_mm
    );
    if d.request.target_offset_mm.is_some() {
        let _ = writeln!(
            s,
            "  asymmetry  Mx {:.4e} g·mm   Ixy {:.4e} g·mm²   centre of mass {:+.1} mm beside the axis",
            d.mass_properties.mx_g_mm,
            d.mass_properties.ixy_g_mm2,
            d.mass_properties.mx_g_mm / d.mass_properties.mass_g
        );
    }
    let _ = writeln!(
        s,
        "  {:<11}{} × {} ({:.2} g each)",
        format!("{}s", d.controller.weight.weight().noun()),
        d.cut.balls.len(),
        d.controller.weight.name,
        d.controller.weight.mass_g
    );
    let _ = writeln!(
        s,
        "  carvings   {} squares, {:.0} mm² in all; {} cells in the grid",
        d.cut.holes.len(),
        carved_area,
        d.controller.cells.len()
    );
    if let Some(p) = d.part().printed {
        let _ = writeln!(
            s,
            "  print      {}; pause at {:.2} mm (before layer {}) to {} (controller.3mf carries both)",
            heft_formats::print_settings::summary(&p),
            p.pause_z_mm,
            p.pause_layer,
            match d.controller.weight.weight().noun() {
                "shot fill" => "fill the cavities with shot".to_owned(),
                noun => format!("drop the {noun}s in"),
            }
        );
    }
}

/// The cost's terms after each stage, the objective, the rounding starts.
fn costs(s: &mut String, d: &Design, c: &crate::document::StageCosts) {
    let asymmetric = d.request.target_offset_mm.is_some();
    let _ = writeln!(
        s,
        "  cost E = w_S (E_L + E_W{}) + w_m m   (w_S {} /mm², w_m {} /g)",
        if asymmetric { " + E_O" } else { "" },
        d.request.options.w_shape,
        d.request.options.w_mass
    );
    for (name, t) in [
        ("placement, continuous", &c.placement_continuous),
        ("placement, threshold 0.5", &c.placement_threshold),
        ("placement, + local search", &c.placement_local_search),
        ("after inner carving", &c.carving),
        ("after flip refinement", &c.refined),
    ] {
        let offset = match t.e_offset_mm2 {
            Some(e) => format!("   E_O {e:10.3} mm²"),
            None => String::new(),
        };
        let _ = writeln!(
            s,
            "    {name:<27} E {:12.4}   E_L {:10.3} mm²   E_W {:10.3} mm²{offset}   m {:6.1} g",
            t.total, t.e_length_mm2, t.e_width_mm2, t.e_mass_g
        );
    }
    if let crate::document::run::ObjectiveRecord::Lightest { tolerance_mm } =
        d.request.options.objective
    {
        let aim = c.aim.map_or_else(
            || "the target".to_string(),
            |a| format!("{:.1} x {:.1} mm", a.length_mm, a.width_mm),
        );
        let _ = writeln!(
            s,
            "  objective  the lightest within {tolerance_mm} mm in length and width: aimed at {aim}"
        );
        if !c.skipped_aims.is_empty() {
            let _ = writeln!(
                s,
                "  skipped    {} aim points failed and were left out: {}",
                c.skipped_aims.len(),
                c.skipped_aims.join("; ")
            );
        }
    }
    let failed: usize = c.starts.iter().map(|o| o.failed_carvings).sum();
    if failed > 0 {
        let first = c
            .starts
            .iter()
            .find_map(|o| o.carving_failure.as_deref())
            .unwrap_or("no message");
        let _ = writeln!(
            s,
            "  skipped    {failed} refinement candidates whose carving failed in a solver were left out (first: {first})"
        );
    }
    if c.starts.len() > 1 {
        let kept = c
            .starts
            .iter()
            .min_by(|a, b| a.cost.total_cmp(&b.cost))
            .map_or("", |o| o.start.as_str());
        let each: Vec<String> = c
            .starts
            .iter()
            .map(|o| {
                format!(
                    "{}: E {:.4}, {} balls, {:.1} g",
                    o.start, o.cost, o.balls, o.mass_g
                )
            })
            .collect();
        let _ = writeln!(
            s,
            "  rounding   starts refined: {}; kept {kept}",
            each.join(", ")
        );
    }
}

/// The reachable region, its hint, the solves short of converged.
fn reach(s: &mut String, d: &Design, r: &crate::document::Reachability) {
    let below = r.length_mm[0] < 0.0 || r.width_mm[0] < 0.0;
    let offset = match r.offset_mm {
        Some([lo, hi]) => format!(", offset {lo:+.0} to {hi:+.0} mm"),
        None => String::new(),
    };
    let _ = writeln!(
        s,
        "  reachable  {}   this outline within {} g feels {} mm long, {} mm wide{offset}{}",
        if r.reachable { "yes" } else { "NO" },
        d.request.options.max_mass_g,
        perceived_range(r.length_mm),
        perceived_range(r.width_mm),
        if below {
            " (the model's prediction falls under 0 mm at the light end: it extrapolates there)"
        } else {
            ""
        }
    );
    if let Some(h) = &r.hint {
        let _ = writeln!(s, "  hint       {h}");
    }
    if let Some(line) = d.result.solver.as_ref().and_then(unconverged) {
        let _ = writeln!(s, "  solver     {line}");
    }
}

/// A perceived range `[lo, hi]`, mm, as the report shows it: a length or
/// width is not negative, so a prediction under 0 shows as 0.
fn perceived_range([lo, hi]: [f64; 2]) -> String {
    format!("{:.0}–{:.0}", lo.max(0.0), hi.max(0.0))
}

/// The swung plate's strength, deflection and first mode, and what
/// keeping its strength took.
fn structure(s: &mut String, d: &Design) {
    let Some(st) = &d.result.structure else {
        return;
    };
    let _ = writeln!(
        s,
        "  structure  safety {:.1} ({}, {:.0} MPa), tip {:.1} mm at {:.0} rad/s², first mode {:.1} Hz",
        st.safety_factor,
        st.material,
        st.bending_strength_mpa,
        st.tip_deflection_mm,
        st.load.alpha_rad_per_s2,
        st.first_frequency_hz
    );
    if let Some(k) = &d.result.strengthening {
        let _ = writeln!(
            s,
            "  strength   carving capped in {} {} over {} re-optimization{}: safety {:.2} → {:.2}, mass {:.1} → {:.1} g",
            k.capped_pairs,
            if d.request.options.grid.symmetry.is_mirror() {
                "pairs of cells"
            } else {
                "cells"
            },
            k.rounds,
            if k.rounds == 1 { "" } else { "s" },
            k.first_safety,
            st.safety_factor,
            k.first_mass_g,
            d.mass_properties.mass_g
        );
    }
}

/// The stages' times.
fn time(s: &mut String, t: &StageTimings) {
    let ms = |d: std::time::Duration| d.as_secs_f64() * 1e3;
    let _ = writeln!(
        s,
        "  time       {:.1} ms (grid {:.1}, placement {:.1}, carving {:.1}, refinement {:.1}, ranges {:.1}, assemble {:.1}, structure {:.1})",
        ms(t.total()),
        ms(t.grid),
        ms(t.placement),
        ms(t.carving),
        ms(t.refine),
        ms(t.reach),
        ms(t.assemble),
        ms(t.structure)
    );
}

/// The solves that did not converge, in words (`None` when all did): a
/// stalled or stopped solve may leave its result (the design, or a bound of
/// the reachable region) short of its optimum.
pub fn unconverged(r: &crate::document::SolverRecord) -> Option<String> {
    use crate::document::run::{DiagnosticsRecord, SolveStatusRecord};
    let n = r.reach.len();
    let mut solves: Vec<(String, &DiagnosticsRecord)> = vec![
        ("weight placement".into(), &r.placement),
        ("inner carving".into(), &r.carving),
    ];
    for (i, d) in r.reach.iter().enumerate() {
        solves.push((format!("reachable region (direction {} of {n})", i + 1), d));
    }
    let each: Vec<String> = solves
        .into_iter()
        .filter(|(_, d)| d.status != SolveStatusRecord::Converged)
        .map(|(name, d)| {
            format!(
                "{name} {} after {} iterations",
                d.status.describe(),
                d.iterations
            )
        })
        .collect();
    (!each.is_empty()).then(|| format!("{}: short of its optimum", each.join(", ")))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::document::run::{DiagnosticsRecord, SolveStatusRecord};
    use crate::document::SolverRecord;

    fn solve(status: SolveStatusRecord, iterations: usize) -> DiagnosticsRecord {
        DiagnosticsRecord {
            cost: 1.0,
            iterations,
            qp_solves: iterations,
            status,
            last_predicted_decrease: None,
            mass_g: 100.0,
        }
    }

    /// The golden small design.
    fn small_design() -> Design {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("fixtures/golden/small-design.json");
        Design::load(&path).unwrap()
    }

    /// A linear model's width range can reach under 0 mm for a narrow
    /// bound (the guitar in 120 × 300); the report shows 0 and says why.
    #[test]
    fn regression_a_range_under_zero_shows_as_zero_with_the_reason() {
        let mut d = small_design();
        let plain = render(&d, None);
        assert!(!plain.contains("extrapolates"), "{plain}");
        let r = d.result.reachable.as_mut().unwrap();
        r.width_mm = [-224.4, 220.2];
        let text = render(&d, None);
        assert!(
            text.contains(", 0–220 mm wide (the model's prediction falls under 0 mm"),
            "{text}"
        );
        assert!(!text.contains("-224"), "{text}");
    }

    #[test]
    fn failed_carvings_of_the_refinement_are_shown() {
        let mut d = small_design();
        let plain = render(&d, None);
        assert!(!plain.contains("skipped"), "{plain}");
        let costs = d.result.costs.as_mut().unwrap();
        costs.starts = vec![crate::document::run::StartRecord {
            start: "threshold".into(),
            cost: 1.0,
            mass_g: 100.0,
            balls: 4,
            failed_carvings: 3,
            carving_failure: Some("inner carving failed after 7 iterations".into()),
        }];
        let text = render(&d, None);
        assert!(
            text.contains(
                "skipped    3 refinement candidates whose carving failed in a solver were left out \
                 (first: inner carving failed after 7 iterations)"
            ),
            "{text}"
        );
    }

    #[test]
    fn every_solve_short_of_converged_is_named() {
        let ok = || solve(SolveStatusRecord::Converged, 5);
        let mut r = SolverRecord {
            placement: ok(),
            carving: ok(),
            carving_rounds: 1,
            reach: vec![ok(), ok()],
        };
        assert_eq!(unconverged(&r), None);
        r.carving = solve(SolveStatusRecord::Stalled, 7);
        r.reach[1] = solve(SolveStatusRecord::MaxIterations, 200);
        let line = unconverged(&r).unwrap_or_default();
        assert!(line.contains("inner carving stalled"), "{line}");
        assert!(
            line.contains(
                "reachable region (direction 2 of 2) stopped at its iteration limit after 200"
            ),
            "{line}"
        );
        assert!(!line.contains("placement"), "{line}");
    }
}
