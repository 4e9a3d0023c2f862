//! Designs that keep their strength: the optimized plate is analysed under
//! the swing ([`crate::structure`]) and, while its safety factor is under
//! the requirement, the carving is limited where the plate is over-stressed
//! and the design optimized again under those limits.
//!
//! A carved cell's square of side `s` in a cell of side `c` leaves webs of
//! `w = c − s` around it; the bending moment the rest of the plate puts
//! through a row of cells is carried by those webs, so their stress goes
//! as `1 / w`. A cell whose neighbourhood (the triangles within `¾ c` of its
//! centre) is stressed `k` times the allowed stress `f / (S · m)` (bending
//! strength `f`, required safety `S`, margin `m` = [`STRENGTH_MARGIN`])
//! gets its webs widened to `kᵍ w` (`g` = [`WEB_GAIN`]): its carving is
//! capped at `((c − kᵍ w) / c)²`, none when that square is under the
//! minimum feature. The `1 / w` law alone (`g` = 1) under-corrects: the
//! peak sits at the clamp's end, a cell or two from the webs that relieve
//! it, and each round closed about half of what was missing.
//! An over-stressed place with no carved cell that near (the clamp's
//! corners, beyond the handle's solid margin) is answered for by the carved
//! cells within two cells: more material there spreads the moment that
//! the clamp's corner concentrates.
//! The first round's caps aim a further [`FIRST_ROUND_MARGIN`] under
//! (that round, from a plate with no caps, otherwise lands short).
//! The optimizer then places the balls and carves again within the caps;
//! the analysis confirms, and the caps tighten further where it still
//! fails, for at most [`MAX_STRENGTH_ROUNDS`] rounds. Where the stress does
//! not come from carving (at the clamp's end of a plate too heavy for its
//! material), no cap helps: the design is kept with the safety it has, and
//! the check says so; so it is when the caps leave too little carving for
//! the mass limit (the capped request is infeasible): the best run so far
//! is kept.

use crate::assemble::assemble;
use crate::design::{DesignOptions, DesignRequest, Optimized};
use crate::document::{CellState, Design};
use crate::error::Result;
use crate::geometry::buckets::Buckets;
use crate::structure::{Analysis, Requirements, Strengthening, Structure, SwingLoad};
use std::time::{Duration, Instant};

/// Most re-optimizations under tightened caps.
pub const MAX_STRENGTH_ROUNDS: usize = 4;
/// The stress the caps aim under, as a share of the allowed stress.
pub const STRENGTH_MARGIN: f64 = 1.05;
/// The further share the first round's caps aim under. The first round
/// widens the webs of a plate with no caps and lands short: at
/// [`STRENGTH_MARGIN`] alone its safety was 0.93–0.97 of the required 2
/// on the paper frame (`heft design --outline paper-frame`: 640 × 180,
/// 480 × 380 and 480 × 180 under the default model, 300 × 160, 280 × 150,
/// 260 × 170 under `true-size`), so every one took a second
/// re-optimization and a third analysis. With 1.05, five of those eight
/// designs meet it in one (300 × 160: 2.03, 123.94 g against 2.02,
/// 123.89 g in two; 640 × 180: 2.03, 124.81 g, 0.06 mm off in width
/// against 2.04, 124.71 g, 0.003 mm); 1.08 met it in all eight but left
/// the 640 × 180 design 0.16 mm off in width.
pub const FIRST_ROUND_MARGIN: f64 = 1.05;
/// A cell's neighbourhood for its stress, in cells from its centre.
const NEIGHBOURHOOD_CELLS: f64 = 0.75;
/// How far the carved cells answer for an over-stressed place with no
/// carved cell in its neighbourhood (the clamp's corners, beyond the
/// handle's solid margin), in cells.
const FAR_CELLS: f64 = 2.0;
/// The power of a cell's over-stress its webs are widened by. Measured on
/// the paper frame (`heft design --outline paper-frame`): at
/// 640 × 180 mm under the default model, 1 (the `1 / w` law) met the
/// safety of 2 in four re-optimizations (124.7 g), 1.5 in two (124.8 g),
/// 2 in one (124.9 g, 0.24 mm off in width where the others are within
/// 0.03 mm); at 300 × 160 under `true-size`, 1 fell short after four
/// (1.99), 1.5 met it in two. Higher powers overshoot stricter limits
/// and lose accuracy there (`--min-safety 3`: 3.00 at 1, 3.07 at 1.5,
/// 3.10 at 2; 2.7, 3.3 and 4.4 mm off in width).
pub const WEB_GAIN: f64 = 1.5;

/// The structural side of a design request.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StructureSpec {
    /// The swing; default [`SwingLoad::default`].
    pub load: SwingLoad,
    /// What the plate must keep to; the optimizer keeps `min_safety`
    /// (0 turns the limit off); default [`Requirements::default`].
    pub requirements: Requirements,
}

impl StructureSpec {
    /// The spec, refused when a value is out of range.
    pub fn validate(&self) -> Result<()> {
        self.load.validate()?;
        self.requirements.validate()
    }
}

/// Whether `s` keeps to `r`.
pub fn meets(s: &Structure, r: &Requirements) -> bool {
    s.safety_factor >= r.min_safety
        && s.max_deflection_mm <= r.max_deflection_mm
        && s.first_frequency_hz >= r.min_frequency_hz
}

/// The stress the caps aim under for `s` to meet `r`, MPa: the bending
/// strength over the required safety; lower when the plate is too soft,
/// by the factor its deflection or (squared) its first frequency misses
/// by (a plate's curvature, and so its deflection and the inverse square
/// of its frequency, goes with its stress where it bends most).
pub fn allowed_stress_mpa(s: &Structure, r: &Requirements) -> f64 {
    let strength = s.bending_strength_mpa / (r.min_safety.max(1e-9) * STRENGTH_MARGIN);
    let soft = (s.max_deflection_mm / r.max_deflection_mm)
        .max((r.min_frequency_hz / s.first_frequency_hz.max(1e-9)).powi(2));
    if soft > 1.0 {
        strength.min(s.max_stress_mpa / (soft * STRENGTH_MARGIN))
    } else {
        strength
    }
}

/// The carving cap of every pair (#pairs) that widens the webs where
/// `analysis` of `design` is stressed over `allowed_mpa`, tightening
/// `caps`; whether any cap changed.
pub(crate) fn tighten(
    design: &Design,
    analysis: &Analysis,
    allowed_mpa: f64,
    caps: &mut [f64],
) -> bool {
    let options = &design.request.options;
    let c = options.grid.cell_size_mm;
    let near = NEIGHBOURHOOD_CELLS * c;
    let far = FAR_CELLS * c;
    let carved: Vec<&crate::document::Cell> = design
        .controller
        .cells
        .iter()
        .filter(|cell| cell.state == CellState::Carved && cell.pair < caps.len())
        .collect();
    // Carved cells by buckets of the two reaches (each at least its reach).
    let centres = || carved.iter().map(|cell| cell.center_mm);
    let near_cells = Buckets::new(centres(), c);
    let far_cells = Buckets::new(centres(), far);
    // The largest over-stress each carved cell answers for: the
    // triangles of its neighbourhood, and the over-stressed triangles with
    // no carved cell that near, which the carved cells within FAR_CELLS
    // answer for.
    let mut stress = vec![0.0_f64; carved.len()];
    for k in 0..analysis.mesh.triangles.len() {
        let sigma = analysis.averaged_stress_mpa[k];
        if sigma <= allowed_mpa {
            continue;
        }
        let p = analysis.mesh.centroid(k);
        let mut covered = false;
        for n in near_cells.near(p) {
            let q = carved[n].center_mm;
            if (p[0] - q[0]).abs() <= near && (p[1] - q[1]).abs() <= near {
                stress[n] = stress[n].max(sigma);
                covered = true;
            }
        }
        if !covered {
            for n in far_cells.near(p) {
                let q = carved[n].center_mm;
                if (p[0] - q[0]).hypot(p[1] - q[1]) <= far {
                    stress[n] = stress[n].max(sigma);
                }
            }
        }
    }
    let mut changed = false;
    for (cell, sigma) in carved.iter().zip(stress) {
        let over = sigma / allowed_mpa;
        if over <= 1.0 {
            continue;
        }
        let side = c * cell.carve_ratio.sqrt();
        let web = (c - side).max(options.min_web_mm.max(1e-3));
        let wider = c - over.powf(WEB_GAIN) * web;
        let cap = if wider >= options.min_feature_mm && wider > 0.0 {
            (wider / c).powi(2)
        } else {
            0.0
        };
        if cap < caps[cell.pair] - 1e-12 {
            caps[cell.pair] = cap;
            changed = true;
        }
    }
    changed
}

/// A run kept strong enough.
pub(crate) struct Kept {
    /// The run.
    pub run: Optimized,
    /// The carving caps it was made under, if any.
    pub caps: Option<Vec<f64>>,
    /// Its analysis (`None`: its material has no mechanics).
    pub analysis: Option<Analysis>,
    /// What keeping the strength took, when it took anything.
    pub strengthening: Option<Strengthening>,
    /// Wall-clock time of the analyses.
    pub time: Duration,
}

/// Records `analysis` and what keeping the strength took (`took`) in
/// `design` (`result.structure`, `result.strengthening`), and says where
/// the plate still misses `r`.
pub(crate) fn record(
    design: &mut Design,
    analysis: Option<&Analysis>,
    took: Option<&Strengthening>,
    r: &Requirements,
) -> Vec<String> {
    design.result.structure = analysis.map(|a| a.structure.clone());
    design.result.strengthening = took.cloned();
    design
        .result
        .structure
        .as_ref()
        .map_or_else(Vec::new, |s| warnings(s, r, took))
}

impl Kept {
    /// `run` as it is, not analysed.
    pub(crate) fn unanalysed(run: Optimized) -> Self {
        Self {
            run,
            caps: None,
            analysis: None,
            strengthening: None,
            time: Duration::ZERO,
        }
    }
}

/// The design of `run` of `req` and its analysis under `spec`'s load.
fn analysed(
    req: &DesignRequest,
    run: &Optimized,
    spec: &StructureSpec,
    model_source: &str,
    time: &mut Duration,
) -> Result<(Design, Option<Analysis>)> {
    let d = assemble(req, model_source.to_string(), None, run)?;
    let t = Instant::now();
    let a = crate::fabricate::structure::analyse(&d, &d.part(), spec.load)?;
    *time += t.elapsed();
    Ok((d, a))
}

/// How near `s` comes to `r`: the least of its safety, deflection and
/// frequency over what each requires (1: just meets them).
fn score(s: &Structure, r: &Requirements) -> f64 {
    (s.safety_factor / r.min_safety.max(1e-9))
        .min(r.max_deflection_mm / s.max_deflection_mm.max(1e-9))
        .min(s.first_frequency_hz / r.min_frequency_hz.max(1e-9))
}

/// The run `first` of `req`, optimized again under carving caps while
/// its plate misses `spec`'s requirements (the module doc); the run
/// nearest to them is kept. `min_safety` 0 turns the limit off.
pub(crate) fn strong(
    req: &DesignRequest,
    first: Optimized,
    spec: &StructureSpec,
    model_source: &str,
) -> Result<Kept> {
    strong_with(req, first, spec, model_source, &|| ())
}

/// [`strong`], calling `reoptimizing` once its first analysis has shown
/// that `first` misses the requirements (so that work done for `first`'s
/// part beside it can stop).
pub(crate) fn strong_with(
    req: &DesignRequest,
    first: Optimized,
    spec: &StructureSpec,
    model_source: &str,
    reoptimizing: &dyn Fn(),
) -> Result<Kept> {
    let mut time = Duration::ZERO;
    let r = &spec.requirements;
    let (design, analysis) = analysed(req, &first, spec, model_source, &mut time)?;
    let first_mass_g = design.mass_properties.mass_g;
    let Some(analysis) = analysis else {
        return Ok(Kept {
            time,
            ..Kept::unanalysed(first)
        });
    };
    if r.min_safety <= 0.0 || meets(&analysis.structure, r) {
        return Ok(Kept {
            analysis: Some(analysis),
            time,
            ..Kept::unanalysed(first)
        });
    }
    reoptimizing();
    let first_safety = analysis.structure.safety_factor;
    let recap = crate::design::pipeline::Recap::of(&first);
    let mut caps = vec![1.0; first.grid.pairs.len()];
    let mut current = (design, analysis.clone());
    let mut best = (first, None::<Vec<f64>>, analysis);
    let mut rounds = 0;
    while rounds < MAX_STRENGTH_ROUNDS
        && !meets(&best.2.structure, r)
        && tighten(
            &current.0,
            &current.1,
            allowed_stress_mpa(&current.1.structure, r)
                / if rounds == 0 { FIRST_ROUND_MARGIN } else { 1.0 },
            &mut caps,
        )
    {
        let capped = DesignRequest {
            carve_caps: Some(&caps),
            ..*req
        };
        // Caps the request cannot meet (the mass limit needs more carving
        // than they leave) end the strengthening with the best run so far.
        let run = match recap.run(&capped) {
            Ok(run) => run,
            Err(e) if e.is_user_error() => break,
            Err(e) => return Err(e),
        };
        rounds += 1;
        let (d, a) = analysed(&capped, &run, spec, model_source, &mut time)?;
        let Some(a) = a else { break };
        if score(&a.structure, r) > score(&best.2.structure, r) {
            best = (run, Some(caps.clone()), a.clone());
        }
        current = (d, a);
    }
    let capped_pairs = best
        .1
        .as_ref()
        .map_or(0, |c| c.iter().filter(|&&v| v < 1.0).count());
    Ok(Kept {
        run: best.0,
        caps: best.1,
        analysis: Some(best.2),
        strengthening: Some(Strengthening {
            rounds,
            capped_pairs,
            first_safety,
            first_mass_g,
        }),
        time,
    })
}

/// What the user is told when `s` misses `r` after `took`: which
/// requirement, by how much, and what would meet it.
pub fn warnings(s: &Structure, r: &Requirements, took: Option<&Strengthening>) -> Vec<String> {
    let mut out = Vec::new();
    let swing = format!("a {:.0} rad/s² swing", s.load.alpha_rad_per_s2);
    let limiting = match took {
        Some(k) if k.rounds >= MAX_STRENGTH_ROUNDS => format!(
            "where {} re-optimizations with the carving capped fell short",
            k.rounds
        ),
        _ => "where limiting the carving does not help".into(),
    };
    if s.safety_factor < r.min_safety {
        out.push(format!(
            "the plate's safety factor is {:.2} under {swing}, under the {} required: it is stressed {:.1} MPa \
             at ({:.0}, {:.0}) mm, {limiting}; a stronger or thicker material, a lighter target or a gentler \
             swing would",
            s.safety_factor,
            crate::num::show(r.min_safety),
            s.max_stress_mpa,
            s.max_stress_at_mm[0],
            s.max_stress_at_mm[1]
        ));
    }
    if s.max_deflection_mm > r.max_deflection_mm || s.first_frequency_hz < r.min_frequency_hz {
        out.push(format!(
            "the plate is soft: it bends {:.1} mm under {swing} (at most {} mm) and rings at {:.1} Hz \
             (at least {} Hz); a stiffer or thicker material or a shorter outline would stiffen it",
            s.max_deflection_mm,
            crate::num::show(r.max_deflection_mm),
            s.first_frequency_hz,
            crate::num::show(r.min_frequency_hz)
        ));
    }
    out
}

/// The mass limit `found` (by the design core, under the caps of the
/// user's limit) confirmed as a user meets it: a design at that limit, kept
/// strong, reaches the target; raised by the core's confirmation step
/// until one does, at most its number of tries; `None` when none does.
pub(crate) fn confirm_strong(
    req: &DesignRequest,
    found: Option<f64>,
    spec: &StructureSpec,
    model_source: &str,
) -> Result<Option<f64>> {
    use crate::design::what_it_takes::{CONFIRM_STEP, CONFIRM_TRIES, MAX_FACTOR};
    let Some(mut m) = found else { return Ok(None) };
    let top = MAX_FACTOR * req.options.max_mass_g;
    for _ in 0..CONFIRM_TRIES {
        let options = DesignOptions {
            max_mass_g: m.min(top),
            ..req.options
        };
        let at = DesignRequest { options, ..*req };
        let reached = match crate::design::run(&at) {
            Ok(run) => strong(&at, run, spec, model_source)?.run.reaches(&at),
            Err(e) if e.is_user_error() => false,
            Err(e) => return Err(e),
        };
        if reached {
            return Ok(Some(options.max_mass_g));
        }
        if m >= top {
            break;
        }
        m *= 1.0 + CONFIRM_STEP;
    }
    Ok(None)
}

#[cfg(test)]
mod tests {
    use crate::app::{check, design, CheckSpec, DesignSpec, TargetSpec};
    use crate::outline::ShapeSize;

    /// The request of the design core's test design (paper frame, 300 ×
    /// 160 mm, the true-size prior), whose webs beyond the handle break
    /// under the swing: the application's design keeps the safety, passes
    /// every check, and says what it cost.
    #[test]
    fn the_application_keeps_the_strength_the_core_design_lacks() {
        let mut spec = DesignSpec::new(TargetSpec::Size(ShapeSize {
            length_mm: 300.0,
            width_mm: 160.0,
        }));
        spec.model = Some("true-size".into());
        let d = design(&spec).unwrap();
        let s = d.design.result.structure.clone().unwrap();
        let took = d.design.result.strengthening.clone().unwrap();
        assert!(
            took.first_safety < 2.0 && took.rounds >= 1 && took.capped_pairs > 0,
            "{took:?}"
        );
        assert!(s.safety_factor >= 2.0, "{s:?}");
        assert!(d.design.mass_properties.mass_g <= 150.0);
        let checked = check(&d.design, &CheckSpec::default()).unwrap();
        assert!(
            checked.passed(),
            "{}",
            crate::fabricate::checks::table(&checked.reports)
        );
        // Turned off, the first design is kept.
        spec.structure.requirements.min_safety = 0.0;
        let weak = design(&spec).unwrap();
        assert!(weak.design.result.strengthening.is_none());
        let w = weak.design.result.structure.unwrap();
        assert!((w.safety_factor - took.first_safety).abs() < 1e-9);
    }
}
