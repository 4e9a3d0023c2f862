//! Checking a design for manufacturability and rendering its fabrication
//! files: the options of the checks from the user's values and the design's
//! own, the reports, and the files in memory (the caller writes them).
//!
//! # Units
//! mm, g, handle frame.

use crate::document::Design;
use crate::error::{Field, Result};
use crate::fabricate::checks::{self, CheckOptions, CheckReport};
use crate::fabricate::render;
use crate::outline::Bound;
use crate::parse::in_range;
use heft_formats::ExportOptions;

/// Default machine bed of a laser-cut plate, mm.
pub const DEFAULT_BED_MM: [f64; 2] = checks::DEFAULT_BED_MM;

/// The bed the part must fit.
#[derive(Debug, Clone, PartialEq, Default)]
pub enum BedChoice {
    /// The material's default: a 600 × 400 mm laser bed for a cut plate,
    /// [`crate::printer::DEFAULT_PRINTER`] for a printed one.
    #[default]
    Default,
    /// A bed `[width, height]` in mm (`--bed`).
    Size([f64; 2]),
    /// A printer's bed (`--printer`).
    Printer(crate::printer::Printer),
}

/// What the user set for the checks; `None` takes the design's value.
#[derive(Debug, Clone, PartialEq)]
pub struct CheckSpec {
    /// Smallest distance from a cut to the outline, mm; default the design's margin.
    pub margin_mm: Option<f64>,
    /// Mass limit, g; default the design's.
    pub max_mass_g: Option<f64>,
    /// Smallest web between neighbouring cuts, mm; default the design's.
    pub min_web_mm: Option<f64>,
    /// Laser kerf, mm; default 0.
    pub kerf_mm: f64,
    /// The bed the part must fit; default the material's.
    pub bed: BedChoice,
    /// The user's bound; default the design's, if any.
    pub bound: Option<Bound>,
    /// The swing's angular acceleration, rad/s²; default the design's
    /// analysis's, else 300.
    pub swing_alpha_rad_per_s2: Option<f64>,
    /// The swing's angular velocity, rad/s; default the design's, else 20.
    pub swing_omega_rad_per_s: Option<f64>,
    /// What the swung plate must keep to; default
    /// [`crate::structure::Requirements::default`].
    pub structure: crate::structure::Requirements,
}

impl Default for CheckSpec {
    fn default() -> Self {
        CheckSpec {
            margin_mm: None,
            max_mass_g: None,
            min_web_mm: None,
            kerf_mm: 0.0,
            bed: BedChoice::Default,
            bound: None,
            swing_alpha_rad_per_s2: None,
            swing_omega_rad_per_s: None,
            structure: crate::structure::Requirements::default(),
        }
    }
}

/// Smallest machine bed side taken, mm.
pub const MIN_BED_MM: f64 = 1.0;

impl CheckSpec {
    /// Range-checks the values given, before any design exists (so that a
    /// bad flag is refused before anything is computed or written).
    pub fn validate(&self) -> Result<()> {
        if let Some(v) = self.margin_mm {
            crate::limits::check(Field::Margin, v, crate::limits::MARGIN_MM)?;
        }
        if let Some(v) = self.max_mass_g {
            in_range(Field::MaxMass, v, 0.0, 1e6)?;
        }
        if let Some(v) = self.min_web_mm {
            in_range(Field::MinWeb, v, 0.0, 10.0)?;
        }
        in_range(
            Field::Kerf,
            self.kerf_mm,
            0.0,
            heft_formats::kerf::MAX_KERF_MM,
        )?;
        if let BedChoice::Size(bed) = self.bed {
            for v in bed {
                in_range(Field::Bed, v, MIN_BED_MM, crate::printer::MAX_BED_MM)?;
            }
        }
        self.swing(crate::structure::SwingLoad::default())?;
        self.structure.validate()
    }

    /// The swing of these values over `base`, range-checked.
    pub fn swing(&self, base: crate::structure::SwingLoad) -> Result<crate::structure::SwingLoad> {
        let load = crate::structure::SwingLoad {
            alpha_rad_per_s2: self.swing_alpha_rad_per_s2.unwrap_or(base.alpha_rad_per_s2),
            omega_rad_per_s: self.swing_omega_rad_per_s.unwrap_or(base.omega_rad_per_s),
            ..base
        };
        load.validate()?;
        Ok(load)
    }

    /// The structural side of a design request of these values.
    pub fn structure_spec(&self) -> Result<super::structure::StructureSpec> {
        let spec = super::structure::StructureSpec {
            load: self.swing(crate::structure::SwingLoad::default())?,
            requirements: self.structure,
        };
        spec.validate()?;
        Ok(spec)
    }

    /// The check options for design `d`, every value range-checked and
    /// named by its flag.
    pub fn options(&self, d: &Design) -> Result<CheckOptions> {
        let o = &d.request.options;
        let mut c = CheckOptions::for_design(d);
        c.margin_mm = crate::limits::check(
            Field::Margin,
            self.margin_mm.unwrap_or(o.grid.margin_mm),
            crate::limits::MARGIN_MM,
        )?;
        c.max_mass_g = in_range(
            Field::MaxMass,
            self.max_mass_g.unwrap_or(o.max_mass_g),
            0.0,
            1e6,
        )?;
        c.min_web_mm = in_range(
            Field::MinWeb,
            self.min_web_mm.unwrap_or(o.min_web_mm),
            0.0,
            10.0,
        )?;
        c.kerf_mm = in_range(
            Field::Kerf,
            self.kerf_mm,
            0.0,
            heft_formats::kerf::MAX_KERF_MM,
        )?;
        match &self.bed {
            BedChoice::Default => {}
            BedChoice::Size(bed) => {
                c.bed_mm = [
                    in_range(Field::Bed, bed[0], MIN_BED_MM, crate::printer::MAX_BED_MM)?,
                    in_range(Field::Bed, bed[1], MIN_BED_MM, crate::printer::MAX_BED_MM)?,
                ];
                c.bed_name = format!("bed {} × {} mm", bed[0], bed[1]);
            }
            BedChoice::Printer(p) => {
                c.bed_mm = p.bed_mm;
                c.bed_name = checks::printer_bed_name(p);
                c.printer_bed = true;
            }
        }
        c.swing = self.swing(c.swing)?;
        self.structure.validate()?;
        c.structure = self.structure;
        c.bound_mm = match self.bound {
            Some(b) => Some([b.x_min, b.x_max, b.y_min, b.y_max]),
            None => d.request.target_source.as_ref().and_then(|s| s.bound_mm),
        };
        Ok(c)
    }
}

/// The checks of a design.
#[derive(Debug, Clone)]
pub struct Checked {
    /// The options they ran with.
    pub options: CheckOptions,
    /// One report per check, in registry order.
    pub reports: Vec<CheckReport>,
    /// What the files to be written leave to the user (e.g. a printed
    /// plate's STL without its 3MF: the print settings).
    pub warnings: Vec<String>,
}

impl Checked {
    /// Whether every check passed.
    pub fn passed(&self) -> bool {
        checks::all_passed(&self.reports)
    }

    /// How many checks failed.
    pub fn failed(&self) -> usize {
        self.reports.iter().filter(|r| !r.passed).count()
    }
}

/// Runs every manufacturability check on a design.
pub fn check(d: &Design, spec: &CheckSpec) -> Result<Checked> {
    let options = spec.options(d)?;
    let part = d.part();
    let reports = checks::run_all(d, &part, options.clone());
    Ok(Checked {
        options,
        reports,
        warnings: Vec::new(),
    })
}

/// The warning of a printed plate (`part`) whose files (`files`, by file name, e.g.
/// `controller.stl`) include a mesh for the slicer but not the 3MF: the
/// mesh carries no print settings, and a slicer's own profile (often 15 %
/// infill) prints a plate lighter than designed and without the pause.
pub fn print_settings_warning(part: &heft_formats::Part, files: &[&str]) -> Option<String> {
    let printed = part.printed.as_ref()?;
    let file = |format: &str| heft_formats::exporter(format).map(|e| e.file_name());
    let three = file("3mf")?;
    if files.contains(&three) {
        return None;
    }
    let meshes: Vec<&str> = ["stl", "step"]
        .into_iter()
        .filter_map(file)
        .filter(|f| files.contains(f))
        .collect();
    if meshes.is_empty() {
        return None;
    }
    Some(format!(
        "{} carr{} no print settings: the design's mass holds only when it is sliced with {} and \
         paused at {:.2} mm (before layer {}) to put the {}s in; {three} carries them \
         (export it too)",
        meshes.join(" and "),
        if meshes.len() == 1 { "ies" } else { "y" },
        heft_formats::print_settings::summary(printed),
        printed.pause_z_mm,
        printed.pause_layer,
        part.weight_noun()
    ))
}

/// Rendered files: `(file name, bytes)`.
pub type Files = Vec<(&'static str, Vec<u8>)>;

/// The files asked for with a design, rendered while its structure is
/// analysed ([`super::design::design_with_files`]).
#[derive(Debug, Clone, Copy)]
pub struct FilesRequest<'a> {
    /// The formats ([`crate::fabricate::parse_formats`]).
    pub formats: &'a [&'a str],
    /// Their options.
    pub options: &'a ExportOptions,
    /// The checks' spec (it places a printed part's 3MF on its bed).
    pub checks: &'a CheckSpec,
}

/// Files rendered ahead of the checks, of a part with its options:
/// [`check_and_render`] takes them when its design's part and options are
/// the same, and renders the files itself otherwise (a design the
/// strength limit optimized again, a warning the sheet gained).
#[derive(Debug)]
pub struct Prerendered {
    part: heft_formats::Part,
    options: ExportOptions,
    formats: Vec<String>,
    files: Result<Files>,
}

impl Prerendered {
    /// `request`'s files of `d`, rendered on this thread one after the
    /// other; `None` when `superseded` is set before the last is done.
    pub(crate) fn render(
        d: &Design,
        request: &FilesRequest,
        superseded: &std::sync::atomic::AtomicBool,
    ) -> Result<Option<Self>> {
        let options = placed(request.options, &request.checks.options(d)?);
        let part = d.part();
        let mut files = Vec::with_capacity(request.formats.len());
        for name in request.formats {
            if superseded.load(std::sync::atomic::Ordering::Relaxed) {
                return Ok(None);
            }
            files.push(crate::fabricate::render_one(&part, name, &options));
        }
        let files = files.into_iter().collect();
        Ok(Some(Self {
            part,
            options,
            formats: request.formats.iter().map(|f| (*f).to_string()).collect(),
            files,
        }))
    }

    /// Whether these are the files of `part` in `formats` with `options`.
    pub(crate) fn is_for(
        &self,
        part: &heft_formats::Part,
        formats: &[&str],
        options: &ExportOptions,
    ) -> bool {
        self.part == *part
            && self.options == *options
            && self
                .formats
                .iter()
                .map(String::as_str)
                .eq(formats.iter().copied())
    }

    /// The files, when they are those of `part` in `formats` with
    /// `options`.
    fn files_for(
        self,
        part: &heft_formats::Part,
        formats: &[&str],
        options: &ExportOptions,
    ) -> Option<Result<Files>> {
        self.is_for(part, formats, options).then_some(self.files)
    }
}

/// Checks a design and renders `formats` of it side by side (two threads,
/// the checks' joining the files' when done: the files are in memory only, so a caller that refuses a failed check
/// writes nothing): the checks, and the files or why they could not be
/// rendered. `known`: the structural analysis of the design's part that
/// the design run in this process made (`Designed::analysis`), used when
/// it is of the swing the checks ask for; `None` for a design read from a
/// file, which is analysed. `ahead`: files rendered while the design was
/// made ([`super::design::Designed::prerendered`]), taken when they are of
/// this part with these options.
pub fn check_and_render(
    d: &Design,
    spec: &CheckSpec,
    formats: &[&str],
    options: &ExportOptions,
    known: Option<&crate::structure::Structure>,
    ahead: Option<Prerendered>,
) -> Result<(Checked, Result<Files>)> {
    let check_options = spec.options(d)?;
    let part = d.part();
    let options = placed(options, &check_options);
    let run_checks = || checks::run_all_with(d, &part, check_options.clone(), known);
    let (reports, files) = match ahead.and_then(|a| a.files_for(&part, formats, &options)) {
        Some(files) => (run_checks(), files),
        // The files from a queue the second thread starts on and this one
        // joins once the checks are done.
        None => {
            let queue = crate::fabricate::Queue::new(&part, formats, &options);
            std::thread::scope(|s| {
                let theirs = s.spawn(|| queue.take_all());
                let reports = run_checks();
                let mine = queue.take_all();
                let files = match theirs.join() {
                    Ok(theirs) => queue.gather([mine, theirs]),
                    Err(_) => Err(crate::error::Error::Internal(
                        "rendering the files panicked".into(),
                    )),
                };
                (reports, files)
            })
        }
    };
    let names: Vec<&str> = formats
        .iter()
        .filter_map(|f| heft_formats::exporter(f).map(|e| e.file_name()))
        .collect();
    Ok((
        Checked {
            options: check_options,
            reports,
            warnings: print_settings_warning(&part, &names).into_iter().collect(),
        },
        files,
    ))
}

/// Renders `formats` of a design: `(file name, bytes)`, its 3MF placed on
/// the default bed of its material (a printed plate's default printer).
/// Nothing is written.
pub fn render_checked(d: &Design, formats: &[&str], options: &ExportOptions) -> Result<Files> {
    render(
        &d.part(),
        formats,
        &placed(options, &CheckOptions::for_design(d)),
    )
}

/// `options` with the bed the checks placed the part on, when it is a
/// printer's (the 3MF's build item stands on it; a laser's bed places
/// nothing).
fn placed(options: &ExportOptions, checks: &CheckOptions) -> ExportOptions {
    ExportOptions {
        bed: checks.printer_bed.then(|| checks.bed()),
        ..options.clone()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::app::design::{design_with_files, DesignSpec};
    use crate::app::target::TargetSpec;
    use crate::outline::ShapeSize;

    /// Files rendered while the design was analysed are the files of the
    /// design kept: taken when its part is the one they were rendered from
    /// (the default model's paper frame); stopped when the strength limit
    /// sends the design back to the optimizer (the true-size prior's); the
    /// files of another part not taken. The same bytes either way.
    #[test]
    fn files_rendered_during_the_analysis_are_those_of_the_design_kept() {
        let formats = ["dxf", "svg", "stl", "3mf", "pdf"];
        // A fixed clock: the sheet and the package carry the time written.
        let options = ExportOptions {
            written_at_unix_s: Some(1_766_000_000),
            ..ExportOptions::default()
        };
        let checks = CheckSpec::default();
        let request = FilesRequest {
            formats: &formats,
            options: &options,
            checks: &checks,
        };
        let designed = |model: Option<&str>| {
            let mut spec = DesignSpec::new(TargetSpec::Size(ShapeSize {
                length_mm: 300.0,
                width_mm: 160.0,
            }));
            spec.model = model.map(Into::into);
            design_with_files(&spec, Some(request)).unwrap()
        };
        let files = |d: &crate::app::Designed, ahead: Option<Prerendered>| {
            let known = d.analysis.as_ref().map(|a| &a.structure);
            check_and_render(&d.design, &checks, &formats, &options, known, ahead)
                .unwrap()
                .1
                .unwrap()
        };
        let mut kept = designed(None);
        assert!(kept.design.result.strengthening.is_none());
        let ahead = kept.prerendered.take().unwrap();
        let placed_ours = placed(&options, &checks.options(&kept.design).unwrap());
        assert!(ahead.is_for(&kept.design.part(), &formats, &placed_ours));
        let fresh = files(&kept, None);
        let mut strengthened = designed(Some("true-size"));
        assert!(
            strengthened
                .design
                .result
                .strengthening
                .as_ref()
                .unwrap()
                .rounds
                > 0
        );
        // Stopped, or done before the first analysis came back: not taken.
        let placed_theirs = placed(&options, &checks.options(&strengthened.design).unwrap());
        assert!(strengthened.prerendered.take().is_none_or(|a| !a.is_for(
            &strengthened.design.part(),
            &formats,
            &placed_theirs
        )));
        // The first design's files are not the strengthened one's.
        assert!(!ahead.is_for(&strengthened.design.part(), &formats, &placed_ours));
        let theirs = files(&strengthened, None);
        let ahead_copy = Prerendered::render(
            &kept.design,
            &request,
            &std::sync::atomic::AtomicBool::new(false),
        )
        .unwrap()
        .unwrap();
        assert!(files(&strengthened, Some(ahead_copy)) == theirs);
        assert!(files(&kept, Some(ahead)) == fresh);
        // Superseded before it starts, it renders nothing.
        let stopped = Prerendered::render(
            &kept.design,
            &request,
            &std::sync::atomic::AtomicBool::new(true),
        );
        assert!(stopped.unwrap().is_none());
    }
}
