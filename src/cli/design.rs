//! `heft design`: a design request's flags ([`super::inputs`]) designed,
//! reported and written, with the fabrication files when asked.

use super::inputs::{design_with_files_from, DesignInputs};
use clap::Args;
use std::path::PathBuf;

/// Arguments of `heft design`.
#[derive(Debug, Args)]
pub struct DesignArgs {
    /// What to design.
    #[command(flatten)]
    pub inputs: DesignInputs,
    /// Output folder for design.json and preview.svg.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Also write fabrication files, comma separated: dxf, svg, stl, 3mf, pdf, step, or all.
    #[arg(long)]
    pub formats: Option<String>,
    /// Draw the swung plate's stress in preview.svg (red: at the allowed stress, the bending strength over --min-safety).
    #[arg(long)]
    pub stress_map: bool,
    /// Export flags (with --formats).
    #[command(flatten)]
    pub export: super::export::ExportFlags,
}

/// Runs `heft design`.
pub fn run(args: &DesignArgs, out: &mut dyn std::io::Write) -> anyhow::Result<()> {
    let formats = args
        .formats
        .as_deref()
        .map(heft::fabricate::parse_formats)
        .transpose()?;
    // Every flag is checked before anything is computed or written.
    let check = args.export.check.spec(None, None, None)?;
    check.validate()?;
    let options = super::export::export_options(&args.export);
    let mut run = design_with_files_from(
        &args.inputs,
        args.export.check.min_web,
        check.structure_spec()?,
        formats.as_deref().map(|formats| heft::app::FilesRequest {
            formats,
            options: &options,
            checks: &check,
        }),
    )?;
    let mut files = vec![
        ("design.json", run.design.to_json()?.into_bytes()),
        (
            "preview.svg",
            heft::preview::render_with(
                &run.design,
                &heft::preview::Overlay {
                    stress: run
                        .analysis
                        .as_ref()
                        .filter(|_| args.stress_map)
                        .map(|a| heft::preview::StressMap::of(a, args.export.check.min_safety)),
                    ..Default::default()
                },
            )
            .into_bytes(),
        ),
    ];
    write!(
        out,
        "{}",
        heft::report::render(&run.design, Some(&run.timings))
    )?;
    if let Some(formats) = formats {
        // Failed checks refuse the whole set: nothing is written.
        files.extend(super::export::check_and_render(
            &run.design,
            &formats,
            &args.export,
            None,
            run.analysis.as_ref().map(|a| &a.structure),
            run.prerendered.take(),
            out,
        )?);
    }
    for p in heft::io::write_set(&args.out, &files, None)? {
        writeln!(out, "  wrote      {}", p.display())?;
    }
    Ok(())
}
