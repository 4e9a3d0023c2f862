//! `heft check`: the manufacturability report of a design.

use crate::design::Design;
use crate::error::{Error, Result};
use crate::fabricate::build_part;
use crate::fabricate::checks::{self, CheckOptions, CheckReport};
use crate::target::parse_pair;
use clap::Args;
use std::path::PathBuf;

/// Flags of the checks (shared by `check`, `export` and `design --formats`).
#[derive(Debug, Clone, Default, Args)]
pub struct CheckFlags {
    /// Laser kerf in mm: cut paths are compensated by half of it and the
    /// required web is reduced by it.
    #[arg(long, default_value_t = 0.0)]
    pub kerf: f64,
    /// Machine bed WxH in mm.
    #[arg(long, value_name = "WxH", default_value = "600x400")]
    pub bed: String,
    /// Smallest web between neighbouring cuts, mm (default: the design's, 1).
    #[arg(long, allow_negative_numbers = true)]
    pub min_web: Option<f64>,
}

/// Arguments of `heft check`.
#[derive(Debug, Args)]
pub struct CheckArgs {
    /// The design.json to check.
    pub design: PathBuf,
    /// Check flags.
    #[command(flatten)]
    pub flags: CheckFlags,
    /// Smallest distance from a cut to the outline, mm (default: the design's, 5).
    #[arg(long, allow_negative_numbers = true)]
    pub margin: Option<f64>,
    /// Mass limit in g (default: the design's, 150).
    #[arg(long, allow_negative_numbers = true)]
    pub max_mass: Option<f64>,
    /// Print the report as JSON.
    #[arg(long)]
    pub json: bool,
    /// The user's bound XMIN,XMAX,YMIN,YMAX in mm, handle frame (default: the design's, if any).
    #[arg(long, value_name = "XMIN,XMAX,YMIN,YMAX", allow_hyphen_values = true)]
    pub bound: Option<String>,
}

/// Check failures: the report was printed; the binary exits with code 1.
#[derive(Debug, thiserror::Error)]
#[error("{failed} of {total} manufacturability checks failed")]
pub struct ChecksFailed {
    /// Checks that failed.
    pub failed: usize,
    /// Checks run.
    pub total: usize,
}

fn positive(flag: &str, v: f64, hi: f64) -> Result<f64> {
    if v.is_finite() && v >= 0.0 && v <= hi {
        Ok(v)
    } else {
        Err(Error::invalid(flag, format!("{v}: expected 0 to {hi}")))
    }
}

/// The check options for a design with these flags.
pub fn options(
    d: &Design,
    flags: &CheckFlags,
    margin: Option<f64>,
    max_mass: Option<f64>,
    bound: Option<&str>,
) -> Result<CheckOptions> {
    let mut o = CheckOptions::for_design(d);
    o.margin_mm = positive(
        "--margin",
        margin.unwrap_or(d.options.grid.margin_mm),
        100.0,
    )?;
    o.max_mass_g = positive("--max-mass", max_mass.unwrap_or(d.options.max_mass_g), 1e6)?;
    o.min_web_mm = positive(
        "--min-web",
        flags.min_web.unwrap_or(d.options.min_web_mm),
        10.0,
    )?;
    o.kerf_mm = positive("--kerf", flags.kerf, heft_formats::kerf::MAX_KERF_MM)?;
    let (bw, bh) = parse_pair(&flags.bed, "--bed", "WxH in mm, e.g. 600x400")?;
    o.bed_mm = [positive("--bed", bw, 1e5)?, positive("--bed", bh, 1e5)?];
    o.bound_mm = d.target_source.as_ref().and_then(|s| s.bound_mm);
    if let Some(b) = bound {
        let v: Vec<f64> = b
            .split(',')
            .map(|s| s.trim().parse::<f64>())
            .collect::<std::result::Result<_, _>>()
            .map_err(|_| {
                Error::invalid(
                    "--bound",
                    format!("'{b}': expected XMIN,XMAX,YMIN,YMAX in mm"),
                )
            })?;
        if v.len() != 4 || v.iter().any(|x| !x.is_finite()) || v[0] >= v[1] || v[2] >= v[3] {
            return Err(Error::invalid("--bound", format!("'{b}': expected four numbers XMIN,XMAX,YMIN,YMAX with XMIN < XMAX and YMIN < YMAX")));
        }
        o.bound_mm = Some([v[0], v[1], v[2], v[3]]);
    }
    Ok(o)
}

/// Runs the checks and prints them; returns the reports.
pub fn report(
    d: &Design,
    o: CheckOptions,
    json: bool,
    out: &mut dyn std::io::Write,
) -> anyhow::Result<Vec<CheckReport>> {
    let part = build_part(d);
    let reports = checks::run_all(d, &part, o);
    if json {
        let v = serde_json::json!({"passed": checks::all_passed(&reports), "options": o, "checks": reports});
        writeln!(out, "{}", serde_json::to_string_pretty(&v)?)?;
    } else {
        write!(out, "{}", checks::table(&reports))?;
    }
    Ok(reports)
}

/// The error for failed checks, if any.
pub fn failures(reports: &[CheckReport]) -> Option<ChecksFailed> {
    let failed = reports.iter().filter(|r| !r.passed).count();
    (failed > 0).then_some(ChecksFailed {
        failed,
        total: reports.len(),
    })
}

/// Runs `heft check`.
pub fn run(args: &CheckArgs, out: &mut dyn std::io::Write) -> anyhow::Result<()> {
    let d = Design::load(&args.design)?;
    let o = options(
        &d,
        &args.flags,
        args.margin,
        args.max_mass,
        args.bound.as_deref(),
    )?;
    let reports = report(&d, o, args.json, out)?;
    match failures(&reports) {
        Some(f) => Err(f.into()),
        None => Ok(()),
    }
}
