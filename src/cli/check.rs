//! `heft check`: the manufacturability report of a design.

use clap::Args;
use heft::app::export::CheckSpec;
use heft::app::Checked;
use heft::document::Design;
use heft::error::Result;
use heft::fabricate::checks;
use heft::outline::Bound;
use heft::parse::pair;
use std::path::PathBuf;

/// Flags of the checks (shared by `check`, `export` and `design --formats`).
#[derive(Debug, Clone, Default, Args)]
pub struct CheckFlags {
    /// Laser kerf in mm: cut paths are compensated by half of it, so the
    /// finished part has the designed webs.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub kerf: f64,
    /// Machine bed WxH in mm.
    #[arg(
        long,
        value_name = "WxH",
        default_value = "600x400",
        allow_hyphen_values = true
    )]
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

impl CheckFlags {
    /// The check request of these flags.
    pub fn spec(
        &self,
        margin: Option<f64>,
        max_mass: Option<f64>,
        bound: Option<&str>,
    ) -> Result<CheckSpec> {
        let (bw, bh) = pair(&self.bed, "--bed", "WxH in mm, e.g. 600x400")?;
        Ok(CheckSpec {
            margin_mm: margin,
            max_mass_g: max_mass,
            min_web_mm: self.min_web,
            kerf_mm: self.kerf,
            bed_mm: [bw, bh],
            bound: bound.map(|b| Bound::parse(b, "--bound")).transpose()?,
        })
    }
}

/// Prints the checks, as a table or as JSON.
pub fn print(checked: &Checked, json: bool, out: &mut dyn std::io::Write) -> anyhow::Result<()> {
    if json {
        let v = serde_json::json!({"passed": checked.passed(), "options": checked.options, "checks": checked.reports});
        writeln!(out, "{}", serde_json::to_string_pretty(&v)?)?;
    } else {
        write!(out, "{}", checks::table(&checked.reports))?;
    }
    Ok(())
}

/// The error for failed checks, if any.
pub fn failures(checked: &Checked) -> Option<ChecksFailed> {
    let failed = checked.failed();
    (failed > 0).then_some(ChecksFailed {
        failed,
        total: checked.reports.len(),
    })
}

/// Runs `heft check`.
pub fn run(args: &CheckArgs, out: &mut dyn std::io::Write) -> anyhow::Result<()> {
    let d = Design::load(&args.design)?;
    let spec = args
        .flags
        .spec(args.margin, args.max_mass, args.bound.as_deref())?;
    let checked = heft::app::check(&d, &spec)?;
    print(&checked, args.json, out)?;
    match failures(&checked) {
        Some(f) => Err(f.into()),
        None => Ok(()),
    }
}
