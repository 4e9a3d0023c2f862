//! `heft-bench deform`: times loading a target (model import, handle frame,
//! projected outline; or a template) and its cage deformation into the
//! bound, over repeated runs.

use crate::design::summary;
use crate::inputs::DesignInputs;
use clap::Args;
use heft::deform::deform_with;
use heft::error::Error;
use heft::error::Result;
use heft::outline::Bound;
use std::time::{Duration, Instant};

/// Arguments of `heft-bench deform`.
#[derive(Debug, Args)]
pub struct BenchDeformArgs {
    /// The target and the bound (only the target, handle, bound and
    /// deformation flags apply).
    #[command(flatten)]
    pub inputs: DesignInputs,
    /// Timed runs (after one warm-up run).
    #[arg(long, default_value_t = 5, allow_negative_numbers = true)]
    pub runs: usize,
}

/// Runs `heft-bench deform`.
pub fn run(args: &BenchDeformArgs, out: &mut dyn std::io::Write) -> anyhow::Result<()> {
    anyhow::ensure!(
        (1..=1000).contains(&args.runs),
        "--runs {}: expected 1 to 1000",
        args.runs
    );
    let method = args.inputs.deform_method()?;
    let options = args.inputs.deform_options()?;
    let once = || -> anyhow::Result<(Duration, Duration, heft::deform::Deformed, usize)> {
        let t = Instant::now();
        let (target, bound) = resolve_target(&args.inputs)?;
        let load = t.elapsed();
        let bound = bound.ok_or_else(|| {
            Error::invalid("--bound", "heft-bench deform needs --bound or --max-size")
        })?;
        let t = Instant::now();
        let d = deform_with(&target, bound, method, &options)?;
        Ok((load, t.elapsed(), d, target.ring.len()))
    };
    let (_, _, d, outline_vertices) = once()?;
    let (mut load, mut deform, mut total) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..args.runs {
        let (l, f, d, _) = once()?;
        std::hint::black_box(d);
        load.push(l);
        deform.push(f);
        total.push(l + f);
    }
    writeln!(
        out,
        "heft-bench deform: {}, {} runs; target outline {} vertices, mesh {} triangles, {} cage points, {} passes",
        method, args.runs, outline_vertices, d.triangles, d.cage_points, d.passes
    )?;
    writeln!(
        out,
        "{:<38} {:>10} {:>10} {:>10}",
        "stage", "median ms", "min ms", "max ms"
    )?;
    for (name, v) in [
        ("load target (import, frame, outline)", load),
        ("cage deformation", deform),
        ("import + deformation", total),
    ] {
        let (med, lo, hi) = summary(v);
        writeln!(out, "{name:<38} {med:>10.2} {lo:>10.2} {hi:>10.2}")?;
    }
    Ok(())
}

/// Resolves the target's outline (printing its warnings) and the bound.
fn resolve_target(inputs: &DesignInputs) -> Result<(heft::outline::Outline, Option<Bound>)> {
    let t = heft::app::resolve_target(&inputs.target_spec()?, inputs.handle()?)?;
    for w in &t.warnings {
        eprintln!("heft: warning: {w}");
    }
    let bb = t.outline.bbox();
    let bound = inputs
        .bound()?
        .map(|b| b.resolve([bb[1], bb[3]], t.outline.handle.length_mm));
    Ok((t.outline, bound))
}
