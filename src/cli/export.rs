//! `heft export`: writes the fabrication files of a design, after the
//! checks (refused, with the report, when one fails, unless `--force`).

use super::check::{failures, print, CheckFlags};
use clap::{Args, ValueEnum};
use heft::document::Design;
use heft::fabricate::parse_formats;
use heft_formats::{DxfVersion, ExportOptions, LabelStyle, Paper};
use std::path::PathBuf;

/// DXF version on the command line.
#[derive(Debug, Clone, Copy, ValueEnum, Default)]
pub enum DxfVersionArg {
    /// AutoCAD R12 (POLYLINE), for old cutters.
    R12,
    /// AutoCAD 2000 (LWPOLYLINE).
    #[default]
    R2000,
    /// AutoCAD 2007.
    R2007,
}

/// Paper on the command line.
#[derive(Debug, Clone, Copy, ValueEnum, Default)]
pub enum PaperArg {
    /// ISO A4.
    #[default]
    A4,
    /// US Letter.
    Letter,
}

/// How the laser files write ball numbers, on the command line.
#[derive(Debug, Clone, Copy, ValueEnum, Default)]
pub enum LabelsArg {
    /// Single-stroke polylines, no font needed.
    #[default]
    Paths,
    /// Text entities (DXF TEXT, SVG text).
    Text,
    /// No numbers on the plate.
    Off,
}

/// Export flags (shared by `export` and `design --formats`).
#[derive(Debug, Clone, Args)]
pub struct ExportFlags {
    /// Check flags.
    #[command(flatten)]
    pub check: CheckFlags,
    /// DXF version.
    #[arg(long, value_enum, default_value = "r2000")]
    pub dxf_version: DxfVersionArg,
    /// Paper of the assembly sheet.
    #[arg(long, value_enum, default_value = "a4")]
    pub paper: PaperArg,
    /// Ball numbers in the laser files, scored beside each socket clear of every cut.
    #[arg(long, value_enum, default_value = "paths")]
    pub labels: LabelsArg,
    /// Leave out the scale bar the laser files score on the handle.
    #[arg(long)]
    pub no_scale_bar: bool,
    /// Write the files even when a check fails.
    #[arg(long)]
    pub force: bool,
}

/// Arguments of `heft export`.
#[derive(Debug, Args)]
pub struct ExportArgs {
    /// The design.json to export.
    pub design: PathBuf,
    /// Formats, comma separated: dxf, svg, stl, 3mf, pdf, step, or all.
    #[arg(long, default_value = "all")]
    pub formats: String,
    /// Output folder.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// The user's bound XMIN,XMAX,YMIN,YMAX in mm, handle frame (default: the design's, if any).
    #[arg(long, value_name = "XMIN,XMAX,YMIN,YMAX", allow_hyphen_values = true)]
    pub bound: Option<String>,
    /// Export flags.
    #[command(flatten)]
    pub flags: ExportFlags,
}

/// The writers' options from the flags.
pub fn export_options(flags: &ExportFlags) -> ExportOptions {
    ExportOptions {
        kerf_mm: flags.check.kerf,
        dxf_version: match flags.dxf_version {
            DxfVersionArg::R12 => DxfVersion::R12,
            DxfVersionArg::R2000 => DxfVersion::R2000,
            DxfVersionArg::R2007 => DxfVersion::R2007,
        },
        paper: match flags.paper {
            PaperArg::A4 => Paper::A4,
            PaperArg::Letter => Paper::Letter,
        },
        labels: match flags.labels {
            LabelsArg::Paths => LabelStyle::Paths,
            LabelsArg::Text => LabelStyle::Text,
            LabelsArg::Off => LabelStyle::Off,
        },
        scale_bar: !flags.no_scale_bar,
        written_at_unix_s: std::env::var("SOURCE_DATE_EPOCH")
            .ok()
            .and_then(|s| s.trim().parse().ok()),
        ..ExportOptions::default()
    }
}

/// Checks `d` and renders `formats` of it; the check table is printed, and
/// failed checks refuse the export unless `--force`. Nothing is written.
/// `known`: the analysis the design run that made `d` left; `ahead`: the
/// files it rendered while it was analysed.
pub fn check_and_render(
    d: &Design,
    formats: &[&str],
    flags: &ExportFlags,
    bound: Option<&str>,
    known: Option<&heft::structure::Structure>,
    ahead: Option<heft::app::Prerendered>,
    out: &mut dyn std::io::Write,
) -> anyhow::Result<Vec<(&'static str, Vec<u8>)>> {
    let spec = flags.check.spec(None, None, bound)?;
    let (checked, files) =
        heft::app::check_and_render(d, &spec, formats, &export_options(flags), known, ahead)?;
    print(&checked, false, out)?;
    if let Some(f) = failures(&checked) {
        if !flags.force {
            writeln!(out, "export refused: fix the design or pass --force")?;
            return Err(f.into());
        }
        writeln!(out, "checks failed; writing anyway (--force)")?;
    }
    Ok(files?)
}

/// Runs `heft export`.
pub fn run(args: &ExportArgs, out: &mut dyn std::io::Write) -> anyhow::Result<()> {
    let formats = parse_formats(&args.formats)?;
    args.flags
        .check
        .spec(None, None, args.bound.as_deref())?
        .validate()?;
    let (d, digest) = Design::load_with_digest(&args.design)?;
    let files = check_and_render(
        &d,
        &formats,
        &args.flags,
        args.bound.as_deref(),
        None,
        None,
        out,
    )?;
    // Exported into the design's own folder, the files join its manifest.
    for p in heft::io::write_set(&args.out, &files, Some(&digest))? {
        writeln!(out, "  wrote      {}", p.display())?;
    }
    Ok(())
}
