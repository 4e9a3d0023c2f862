//! `heft-bench takes`: times "what it would take" (the mass limit and the
//! outline's scale at which an unreachable target is reached, each found
//! on the relaxation and confirmed by a design run) for targets an outline
//! cannot reach, over repeated runs after one warm-up run.

use crate::design::summary;
use clap::Args;
use heft::design::{what_it_takes, DesignOptions, DesignRequest};
use heft::material::{Catalog, DEFAULT_MATERIAL, DEFAULT_WEIGHT};
use heft::outline::{Outline, ShapeSize};
use heft::perception::Model;
use std::time::{Duration, Instant};

/// Arguments of `heft-bench takes`.
#[derive(Debug, Args)]
pub struct BenchTakesArgs {
    /// The controller outline, a built-in name or a file.
    #[arg(long, default_value = "paper-frame")]
    pub outline: String,
    /// Timed runs per target (after one warm-up run).
    #[arg(long, default_value_t = 5, allow_negative_numbers = true)]
    pub runs: usize,
}

/// The targets: too long (a heavier limit reaches it), too wide and long
/// (a larger outline), too narrow (nothing within the search does).
pub const TARGETS_MM: [[f64; 2]; 3] = [[900.0, 500.0], [700.0, 620.0], [200.0, 80.0]];

/// Runs `heft-bench takes`.
pub fn run(a: &BenchTakesArgs, out: &mut dyn std::io::Write) -> anyhow::Result<()> {
    anyhow::ensure!(
        (1..=1000).contains(&a.runs),
        heft::error::Error::invalid("--runs", "expected 1 to 1000")
    );
    let catalog = Catalog::builtin();
    let outline = Outline::resolve(&a.outline, None)?;
    let material = catalog.material(DEFAULT_MATERIAL)?;
    let weight = catalog.weight(DEFAULT_WEIGHT)?;
    let model = Model::default_model();
    writeln!(
        out,
        "heft-bench takes — outline {}, model {}, {} runs per target",
        outline.name, model.file.name, a.runs
    )?;
    writeln!(
        out,
        "  {:<12} {:>10} {:>10} {:>10}   answer",
        "target", "median ms", "min ms", "max ms"
    )?;
    for [l, w] in TARGETS_MM {
        let req = DesignRequest {
            target: ShapeSize {
                length_mm: l,
                width_mm: w,
            },
            target_offset_mm: None,
            outline: &outline,
            material,
            weight,
            model: &model,
            options: DesignOptions::default(),
            carve_caps: None,
        };
        let answer = what_it_takes(&req)?;
        let mut times: Vec<Duration> = Vec::with_capacity(a.runs);
        for _ in 0..a.runs {
            let t = Instant::now();
            let again = what_it_takes(&req)?;
            times.push(t.elapsed());
            anyhow::ensure!(
                again.max_mass_g == answer.max_mass_g
                    && again.outline_scale == answer.outline_scale,
                "what it would take for {l} x {w} mm changed between runs"
            );
        }
        let (median, min, max) = summary(times);
        let show =
            |v: Option<f64>, unit: &str| v.map_or("none".into(), |v| format!("{v:.3}{unit}"));
        writeln!(
            out,
            "  {:<12} {median:>10.1} {min:>10.1} {max:>10.1}   mass limit {}, outline scale {}",
            format!("{l:.0}x{w:.0}"),
            show(answer.max_mass_g, " g"),
            show(answer.outline_scale, "")
        )?;
    }
    Ok(())
}
