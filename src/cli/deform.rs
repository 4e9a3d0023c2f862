//! `heft deform`: the application's deformation ([`heft::app::deform`]) of a
//! target's outline into the bound; writes the controller outline (usable
//! with `--outline`), optionally with the mesh, controls and bounded
//! biharmonic weights for inspection.

use super::inputs::DesignInputs;
use clap::Args;
use heft::app::deform::{deform, DeformSpec};
use heft::deform::Method;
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
    let i = &args.inputs;
    let done = deform(&DeformSpec {
        target: i.target_spec()?,
        handle: i.handle()?,
        bound: i.bound()?,
        method: i.deform_method()?,
        options: i.deform_options()?,
    })?;
    for w in &done.warnings {
        eprintln!("heft: warning: {w}");
    }
    let json = &done.outline_json;
    heft::io::write_atomic(&args.out, |w| {
        w.write_all((serde_json::to_string_pretty(json)? + "\n").as_bytes())
    })?;
    let d = &done.deformed;
    if let (Some(p), Some(rig)) = (&args.weights, &d.rig) {
        let text = serde_json::to_string(rig)? + "\n";
        heft::io::write_atomic(p, |w| w.write_all(text.as_bytes()))?;
    }
    let (target, bound, method) = (&done.target, done.bound, d.method);
    writeln!(out, "heft deform: {} into {bound} by {method}: scale {:.3} x {:.3}, {} passes, {} triangles, {} cage points, {:.1} ms", target.name, d.scale[0], d.scale[1], d.passes, d.triangles, d.cage_points, done.elapsed.as_secs_f64() * 1e3)?;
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
