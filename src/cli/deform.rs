//! `heft deform`: deforms a target's outline into the bound and writes the
//! controller outline (usable with `--outline`), optionally with the mesh,
//! controls and bounded biharmonic weights for inspection.

use super::inputs::{resolve_target, DesignInputs};
use clap::Args;
use heft::deform::{deform_with, Method};
use heft::error::Error;
use std::path::PathBuf;

/// Arguments of `heft deform`.
#[derive(Debug, Args)]
pub struct DeformArgs {
    /// The target and the bound (only the target, handle and bound flags apply).
    #[command(flatten)]
    pub inputs: DesignInputs,
    /// Where to write the deformed outline (outline JSON).
    #[arg(long, value_name = "FILE")]
    pub out: PathBuf,
    /// Also write the rig as JSON: mesh, controls, unnormalized weights and
    /// each control's affine transform.
    #[arg(long, value_name = "FILE")]
    pub weights: Option<PathBuf>,
}

/// Runs `heft deform`.
pub fn run(args: &DeformArgs, out: &mut dyn std::io::Write) -> anyhow::Result<()> {
    let (target, bound) = resolve_target(&args.inputs)?;
    let bound = bound
        .ok_or_else(|| Error::invalid("--bound", "heft deform needs --bound or --max-size"))?;
    let method = args.inputs.deform_method()?;
    let t = std::time::Instant::now();
    let d = deform_with(&target, bound, method, &args.inputs.deform_options()?)?;
    let elapsed = t.elapsed();
    for w in d.warnings(&target, bound) {
        eprintln!("heft: warning: {w}");
    }
    let json = serde_json::json!({
        "name": format!("{} deformed", target.name),
        "description": format!("{} deformed into {bound} by {method}", target.name),
        "handle": target.handle,
        "outline": d.ring,
    });
    heft::io::write_atomic(&args.out, |w| {
        w.write_all((serde_json::to_string_pretty(&json)? + "\n").as_bytes())
    })?;
    if let (Some(p), Some(rig)) = (&args.weights, &d.rig) {
        let text = serde_json::to_string(rig)? + "\n";
        heft::io::write_atomic(p, |w| w.write_all(text.as_bytes()))?;
    }
    writeln!(out, "heft deform: {} into {bound} by {method}: scale {:.3} x {:.3}, {} passes, {} triangles, {} cage points, {:.1} ms", target.name, d.scale[0], d.scale[1], d.passes, d.triangles, d.cage_points, elapsed.as_secs_f64() * 1e3)?;
    if method == Method::Bbw {
        writeln!(
            out,
            "  outline within {:.3} mm of the cage's squeeze map; smallest triangle {:.2} mm²",
            d.map_deviation_mm, d.min_triangle_area_mm2
        )?;
    }
    writeln!(out, "  wrote      {}", args.out.display())?;
    Ok(())
}
