//! `heft check`: the manufacturability report of a design.

use clap::Args;
use heft::app::export::{BedChoice, CheckSpec};
use heft::app::Checked;
use heft::document::Design;
use heft::error::Result;
use heft::fabricate::checks;
use heft::outline::Bound;
use heft::parse::pair;
use heft::printer::Printers;
use std::path::PathBuf;

/// Flags of the checks (shared by `check`, `export` and `design --formats`).
#[derive(Debug, Clone, Args)]
pub struct CheckFlags {
    /// Laser kerf in mm: cut paths are compensated by half of it, so the
    /// finished part has the designed webs.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub kerf: f64,
    /// Machine bed WxH in mm (default: a 600x400 laser bed for a cut plate, --printer's for a printed one).
    #[arg(
        long,
        value_name = "WxH",
        allow_hyphen_values = true,
        conflicts_with = "printer"
    )]
    pub bed: Option<String>,
    /// Printer whose bed a printed plate must fit: prusa-mk4 (default), prusa-core-one, prusa-mini, prusa-xl, bambu-x1, bambu-a1, creality-ender-3, or one of --printers.
    #[arg(long, value_name = "NAME")]
    pub printer: Option<String>,
    /// TOML file of extra printers ([[printer]] name, bed_mm = [x, y], height_mm).
    #[arg(long, value_name = "FILE")]
    pub printers: Option<PathBuf>,
    /// Smallest web between neighbouring cuts, mm (default: the design's, 1).
    #[arg(long, allow_negative_numbers = true)]
    pub min_web: Option<f64>,
    /// Angular acceleration of the swing the plate is analysed under, rad/s² (default: the design's, 300).
    #[arg(long, value_name = "RAD_PER_S2", allow_negative_numbers = true)]
    pub swing_alpha: Option<f64>,
    /// Angular velocity of the swing, rad/s (default: the design's, 20).
    #[arg(long, value_name = "RAD_PER_S", allow_negative_numbers = true)]
    pub swing_omega: Option<f64>,
    /// Least safety factor of the swung plate against its bending strength; a design keeps it by limiting its carving (0: no limit).
    #[arg(long, allow_negative_numbers = true, default_value_t = heft::structure::DEFAULT_MIN_SAFETY)]
    pub min_safety: f64,
    /// Largest deflection of the swung plate, mm.
    #[arg(long, value_name = "MM", allow_negative_numbers = true, default_value_t = heft::structure::DEFAULT_MAX_DEFLECTION_MM)]
    pub max_deflection: f64,
    /// Least first natural frequency of the plate with its balls, handle clamped, Hz.
    #[arg(long, value_name = "HZ", allow_negative_numbers = true, default_value_t = heft::structure::DEFAULT_MIN_FREQUENCY_HZ)]
    pub min_frequency: f64,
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

impl Default for CheckFlags {
    /// The flags' defaults, as the command line has them.
    fn default() -> Self {
        CheckFlags {
            kerf: 0.0,
            bed: None,
            printer: None,
            printers: None,
            min_web: None,
            swing_alpha: None,
            swing_omega: None,
            min_safety: heft::structure::DEFAULT_MIN_SAFETY,
            max_deflection: heft::structure::DEFAULT_MAX_DEFLECTION_MM,
            min_frequency: heft::structure::DEFAULT_MIN_FREQUENCY_HZ,
        }
    }
}

impl CheckFlags {
    /// The check request of these flags.
    pub fn spec(
        &self,
        margin: Option<f64>,
        max_mass: Option<f64>,
        bound: Option<&str>,
    ) -> Result<CheckSpec> {
        let bed = match (&self.bed, &self.printer) {
            (Some(b), _) => {
                let (bw, bh) = pair(b, "--bed", "WxH in mm, e.g. 600x400")?;
                BedChoice::Size([bw, bh])
            }
            (None, Some(name)) => {
                let printers = match &self.printers {
                    Some(f) => Printers::with_user_file(f)?,
                    None => Printers::builtin(),
                };
                BedChoice::Printer(printers.get(name)?.clone())
            }
            (None, None) => BedChoice::Default,
        };
        Ok(CheckSpec {
            margin_mm: margin,
            max_mass_g: max_mass,
            min_web_mm: self.min_web,
            kerf_mm: self.kerf,
            bed,
            bound: bound.map(|b| Bound::parse(b, "--bound")).transpose()?,
            swing_alpha_rad_per_s2: self.swing_alpha,
            swing_omega_rad_per_s: self.swing_omega,
            structure: heft::structure::Requirements {
                min_safety: self.min_safety,
                max_deflection_mm: self.max_deflection,
                min_frequency_hz: self.min_frequency,
            },
        })
    }
}

/// Prints the checks, as a table or as JSON.
pub fn print(checked: &Checked, json: bool, out: &mut dyn std::io::Write) -> anyhow::Result<()> {
    if json {
        let v = serde_json::json!({"passed": checked.passed(), "options": checked.options, "checks": checked.reports, "warnings": checked.warnings});
        writeln!(out, "{}", serde_json::to_string_pretty(&v)?)?;
    } else {
        write!(out, "{}", checks::table(&checked.reports))?;
        for w in &checked.warnings {
            writeln!(out, "warning: {w}")?;
        }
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
    let mut checked = heft::app::check(&d, &spec)?;
    // The files exported beside the design, for what they leave to the user.
    let dir = heft::app::files::folder_of(&args.design);
    let beside: Vec<String> = std::fs::read_dir(dir)
        .ok()
        .map(|entries| {
            entries
                .filter_map(|e| e.ok()?.file_name().into_string().ok())
                .collect()
        })
        .unwrap_or_default();
    let beside: Vec<&str> = beside.iter().map(String::as_str).collect();
    checked
        .warnings
        .extend(heft::app::export::print_settings_warning(
            &d.part(),
            &beside,
        ));
    // Whether they are the sets heft wrote, whole.
    let files = heft::app::files::check_files(&args.design, &beside)?;
    checked.reports.extend(files.report);
    checked.warnings.extend(files.warning);
    print(&checked, args.json, out)?;
    match failures(&checked) {
        Some(f) => Err(f.into()),
        None => Ok(()),
    }
}
