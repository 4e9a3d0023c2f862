//! `heft-bench structure`: times the structural analysis of a design's
//! swung plate (mesh, assembly, factorization, solves, stresses, first
//! mode, the plane-stress system's thread beside them, and the whole
//! analysis's wall-clock time) over repeated runs, after one warm-up run
//! (the first, a cold process's analysis: its own column).

use crate::design::summary;
use crate::inputs::{design_with_files_from, DesignInputs};
use clap::Args;
use heft::structure::SwingLoad;
use std::time::Duration;

/// Arguments of `heft-bench structure`.
#[derive(Debug, Args)]
pub struct BenchStructureArgs {
    /// What to design (the design is made once; its plate is analysed).
    #[command(flatten)]
    pub inputs: DesignInputs,
    /// Timed runs (after one warm-up run).
    #[arg(long, default_value_t = 15, allow_negative_numbers = true)]
    pub runs: usize,
}

/// Runs `heft-bench structure`.
pub fn run(args: &BenchStructureArgs, out: &mut dyn std::io::Write) -> anyhow::Result<()> {
    anyhow::ensure!(
        (1..=10_000).contains(&args.runs),
        "--runs {}: expected 1 to 10000",
        args.runs
    );
    let design = design_with_files_from(&args.inputs, None, Default::default(), None)?.design;
    let part = design.part();
    let load = design
        .result
        .structure
        .as_ref()
        .map_or_else(SwingLoad::default, |s| s.load);
    let analyse = || -> anyhow::Result<heft::structure::Analysis> {
        heft::fabricate::structure::analyse(&design, &part, load)?
            .ok_or_else(|| anyhow::anyhow!("{} has no mechanics", design.controller.material.name))
    };
    let first = analyse()?;
    let cold = step_times(&first.timings);
    let mut steps: [Vec<Duration>; 8] = Default::default();
    for _ in 0..args.runs {
        let t = step_times(&analyse()?.timings);
        for (k, d) in t.into_iter().enumerate() {
            steps[k].push(d);
        }
    }
    let s = &first.structure;
    writeln!(
        out,
        "heft-bench structure — {} in {}, {} balls, {} triangles; {} runs; load average {}",
        design.controller.name,
        design.controller.material.name,
        design.cut.balls.len(),
        s.mesh_triangles,
        args.runs,
        crate::load_average()
    )?;
    writeln!(
        out,
        "  safety {:.2}, tip {:.1} mm, first mode {:.2} Hz at {:.0} rad/s²",
        s.safety_factor, s.tip_deflection_mm, s.first_frequency_hz, s.load.alpha_rad_per_s2
    )?;
    writeln!(
        out,
        "  {:<10} {:>10} {:>10} {:>10} {:>10}",
        "step", "median ms", "min ms", "max ms", "first ms"
    )?;
    for ((name, v), first) in [
        "mesh", "assemble", "factor", "solve", "stress", "modes", "in-plane", "total",
    ]
    .iter()
    .zip(steps)
    .zip(cold)
    {
        let (median, min, max) = summary(v);
        let first_ms = 1e3 * first.as_secs_f64();
        writeln!(
            out,
            "  {name:<10} {median:>10.1} {min:>10.1} {max:>10.1} {first_ms:>10.1}"
        )?;
    }
    Ok(())
}

/// The steps of `t` in the order of the table.
fn step_times(t: &heft::structure::StructureTimings) -> [Duration; 8] {
    [
        t.mesh,
        t.assemble,
        t.factor,
        t.solve,
        t.stress,
        t.modes,
        t.plane_stress,
        t.wall,
    ]
}
