//! `heft-bench session`: a design session ([`heft::design::session`]) swept
//! over target changes — small steps and big jumps — timing each
//! re-design, against a cold run of the same target in the same process,
//! with how far the two designs differ in mass and prediction.

use crate::design::summary;
use clap::Args;
use heft::design::session::Session;
use heft::design::{run, DesignOptions, DesignRequest};
use heft::material::{Catalog, DEFAULT_MATERIAL, DEFAULT_WEIGHT};
use heft::outline::{Outline, ShapeSize};
use heft::perception::Model;
use std::time::{Duration, Instant};

/// Arguments of `heft-bench session`.
#[derive(Debug, Args)]
pub struct BenchSessionArgs {
    /// The controller outline, a built-in name or a file.
    #[arg(long, default_value = "paper-frame")]
    pub outline: String,
    /// The perception model, a built-in name or a model file.
    #[arg(long, default_value = heft::perception::DEFAULT_MODEL)]
    pub model: std::path::PathBuf,
    /// Times the sweep is repeated (after one warm-up sweep).
    #[arg(long, default_value_t = 3, allow_negative_numbers = true)]
    pub rounds: usize,
    /// Time the re-designs only, without the cold runs to compare with (for a profiler).
    #[arg(long)]
    pub no_cold: bool,
}

/// The sweep: from 300 × 160 mm, ten 2 mm steps in length, ten in width,
/// then jumps across the paper frame's reachable region.
pub fn sweep() -> Vec<ShapeSize> {
    let size = |l: f64, w: f64| ShapeSize {
        length_mm: l,
        width_mm: w,
    };
    let mut v = vec![size(300.0, 160.0)];
    v.extend((1..=10).map(|k| size(300.0 + 2.0 * f64::from(k), 160.0)));
    v.extend((1..=10).map(|k| size(320.0, 160.0 + 2.0 * f64::from(k))));
    for (l, w) in [
        (220.0, 150.0),
        (330.0, 200.0),
        (260.0, 190.0),
        (240.0, 170.0),
        (300.0, 160.0),
        (280.0, 220.0),
        (200.0, 150.0),
        (250.0, 160.0),
    ] {
        v.push(size(l, w));
    }
    v
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

/// Runs `heft-bench session`.
pub fn run_bench(a: &BenchSessionArgs, out: &mut dyn std::io::Write) -> anyhow::Result<()> {
    anyhow::ensure!(
        (1..=100).contains(&a.rounds),
        heft::error::Error::invalid("--rounds", "expected 1 to 100")
    );
    let catalog = Catalog::builtin();
    let outline = Outline::resolve(&a.outline, None)?;
    let material = catalog.material(DEFAULT_MATERIAL)?.clone();
    let weight = catalog.weight(DEFAULT_WEIGHT)?.clone();
    let options = DesignOptions::default();
    // One for the session, one for the cold runs (a model is not cloned).
    let (model, _) = Model::resolve(&a.model)?;
    let (session_model, _) = Model::resolve(&a.model)?;
    let t = Instant::now();
    let mut session = Session::new(
        outline.clone(),
        material.clone(),
        weight.clone(),
        session_model,
        options,
    )?;
    let opened = t.elapsed();
    let targets = sweep();
    let mut warm = Vec::new();
    let mut stages: [Vec<Duration>; 3] = Default::default();
    let mut cold = Vec::new();
    let (mut dm, mut df) = (0.0f64, 0.0f64);
    for round in 0..=a.rounds {
        for &target in &targets {
            let t = Instant::now();
            let s = session.design(target)?;
            let took = t.elapsed();
            if a.no_cold {
                if round > 0 {
                    warm.push(took);
                    stages[0].push(s.timings.placement);
                    stages[1].push(s.timings.carving);
                    stages[2].push(s.timings.refine);
                }
                continue;
            }
            let t = Instant::now();
            let c = run(&DesignRequest {
                target_offset_mm: None,
                target,
                outline: &outline,
                material: &material,
                weight: &weight,
                model: &model,
                options,
                carve_caps: None,
            })?;
            let took_cold = t.elapsed() - c.timings.reach;
            if round > 0 {
                warm.push(took);
                stages[0].push(s.timings.placement);
                stages[1].push(s.timings.carving);
                stages[2].push(s.timings.refine);
                cold.push(took_cold);
            }
            dm = dm.max((s.refined_terms.e_mass_g - c.refined_terms.e_mass_g).abs());
            let err = |o: &heft::design::Optimized| {
                let e = &o.refined_terms;
                (e.length_mm - target.length_mm)
                    .abs()
                    .max((e.width_mm - target.width_mm).abs())
            };
            df = df.max((err(&s) - err(&c)).abs());
        }
    }
    let m = Measured {
        opened,
        warm,
        stages,
        cold,
        mass_diff_g: dm,
        error_diff_mm: df,
    };
    print_summary(a, &session, &targets, m, out)
}

/// What a session bench measured.
struct Measured {
    /// Time to open the session.
    opened: Duration,
    /// Each re-design's time.
    warm: Vec<Duration>,
    /// Each re-design's placement, carving and refinement times.
    stages: [Vec<Duration>; 3],
    /// Each cold run's time without the reachable region.
    cold: Vec<Duration>,
    /// Largest difference in the mass term, session against cold, g.
    mass_diff_g: f64,
    /// Largest difference in the size error, session against cold, mm.
    error_diff_mm: f64,
}

/// Prints the bench's summary lines.
fn print_summary(
    a: &BenchSessionArgs,
    session: &Session,
    targets: &[heft::outline::ShapeSize],
    m: Measured,
    out: &mut dyn std::io::Write,
) -> anyhow::Result<()> {
    let Measured {
        opened,
        warm,
        stages,
        cold,
        mass_diff_g: dm,
        error_diff_mm: df,
    } = m;
    let n = warm.len();
    let mut sorted = warm.clone();
    sorted.sort();
    let p95 = sorted[(n * 95).div_ceil(100).saturating_sub(1)];
    let (wm, wlo, whi) = summary(warm);
    let cm = if cold.is_empty() {
        f64::NAN
    } else {
        summary(cold).0
    };
    let setup = session.setup_timings();
    writeln!(
        out,
        "heft-bench session — {}, --model {}, {} re-designs ({} rounds of {} targets: 2 mm steps and jumps)",
        a.outline,
        a.model.display(),
        n,
        a.rounds,
        targets.len()
    )?;
    writeln!(
        out,
        "  session opened  {:.1} ms (grid {:.1}, reachable region {:.1})",
        ms(opened),
        ms(setup.grid),
        ms(setup.reach)
    )?;
    let [sp, sc, sr] = stages.map(|v| summary(v).0);
    writeln!(
        out,
        "  re-design       median {wm:.1} ms, 95th percentile {:.1} ms, min {wlo:.1}, max {whi:.1} \
         (medians: placement {sp:.1}, carving {sc:.1}, refinement {sr:.1})",
        ms(p95)
    )?;
    if !a.no_cold {
        writeln!(
            out,
            "  cold run        median {cm:.1} ms (grid and stages, without the region); ratio {:.2}",
            cm / wm
        )?;
        writeln!(
            out,
            "  quality         session against cold: mass differs by at most {dm:.3} g, error by at most {df:.3} mm"
        )?;
    }
    Ok(())
}
