//! Designing a controller: resolve the request (target, outline, material,
//! weight, model), run the optimizer and assemble `design.json`.

use super::structure::StructureSpec;
use super::target::{target_and_outline, BoundSpec, DeformKind, TargetSpec};
use crate::assemble::assemble;
use crate::deform::DeformOptions;
use crate::design::grid::GridOptions;
use crate::design::{self, DesignOptions, DesignRequest, Optimized, StageTimings};
use crate::document::{Design, TargetSource};
use crate::error::Result;
use crate::material::{Catalog, DEFAULT_MATERIAL, DEFAULT_WEIGHT};
use crate::outline::Handle;
use crate::perception::Model;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// Everything a design run needs, typed and in mm.
#[derive(Debug, Clone)]
pub struct DesignSpec {
    /// What the controller should feel like.
    pub target: TargetSpec,
    /// The user's bound Ω; default none.
    pub bound: Option<BoundSpec>,
    /// How a target's outline becomes the controller's; default `bbw` with a
    /// bound, none without.
    pub deform: Option<DeformKind>,
    /// Options of the cage deformation; default [`DeformOptions::default`].
    pub deform_options: DeformOptions,
    /// The controller outline, a built-in name or a file; default
    /// `paper-frame` for a target size.
    pub outline: Option<String>,
    /// Handle size overriding the outline's; default none.
    pub handle: Option<Handle>,
    /// Plate material; default [`DEFAULT_MATERIAL`].
    pub material: String,
    /// Ball weight; default [`DEFAULT_WEIGHT`].
    pub weight: String,
    /// How the balls are held in a laser-cut plate; default glue.
    pub fit: crate::material::Fit,
    /// A TOML file of extra materials and weights; default none.
    pub materials_file: Option<PathBuf>,
    /// A perception model: a built-in name (`paper-consistent`,
    /// `true-size`) or a file; default none (the default model,
    /// [`crate::perception::DEFAULT_MODEL`]).
    pub model: Option<PathBuf>,
    /// Options of the optimization; default [`DesignOptions::default`]. Its
    /// `grid` is the one [`Self::grid`] resolves for the weight.
    pub options: DesignOptions,
    /// The grid's cell and margin; default the weight's cell and half of it.
    pub grid: GridSpec,
    /// The target's perceived lateral offset of its centre of mass, mm
    /// (`+x`), for an asymmetric design (`grid.symmetry` none); default
    /// none (0 for an asymmetric design).
    pub target_offset_mm: Option<f64>,
    /// The swing the plate is analysed under and the safety the optimizer
    /// keeps; default [`StructureSpec::default`].
    pub structure: StructureSpec,
}

impl DesignSpec {
    /// A request for `target` with every other field at its default.
    pub fn new(target: TargetSpec) -> Self {
        DesignSpec {
            target,
            bound: None,
            deform: None,
            deform_options: DeformOptions::default(),
            outline: None,
            handle: None,
            material: DEFAULT_MATERIAL.into(),
            weight: DEFAULT_WEIGHT.into(),
            fit: crate::material::Fit::Glue,
            materials_file: None,
            model: None,
            options: DesignOptions::default(),
            grid: GridSpec::default(),
            target_offset_mm: None,
            structure: StructureSpec::default(),
        }
    }
}

/// The grid a user asks for; what is not given follows the weight.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct GridSpec {
    /// Cell size, mm; default the weight's ([`crate::material::Weight::cell_size_mm`]:
    /// 10 mm for the paper's 9 mm balls).
    pub cell_size_mm: Option<f64>,
    /// Margin from the outline and the handle to every cell, mm; default
    /// half the cell (5 mm in 10 mm cells).
    pub margin_mm: Option<f64>,
    /// Mirrored pairs of cells, or each cell alone for an asymmetric
    /// design; default mirror.
    pub symmetry: crate::outline::Symmetry,
}

impl GridSpec {
    /// The grid of a design with balls of `weight`, range-checked: the cell
    /// must hold the ball with [`crate::material::MIN_CELL_ROOM_MM`] on each
    /// side.
    pub fn resolve(&self, weight: &crate::material::Weight) -> Result<GridOptions> {
        use crate::error::Field;
        let cell_size_mm = match self.cell_size_mm {
            Some(c) => {
                crate::limits::check(Field::CellSize, c, crate::limits::CELL_SIZE_MM)?;
                let least = weight.least_cell_mm();
                if c < least {
                    return Err(crate::error::Error::invalid(
                        Field::CellSize,
                        format!(
                            "{c} mm does not hold the {} mm {}s of {} with a web: at least {least} mm",
                            crate::parse::show(weight.footprint_mm()),
                            weight.noun(),
                            weight.name
                        ),
                    ));
                }
                c
            }
            None => weight.cell_size_mm(),
        };
        let margin_mm = self.margin_mm.unwrap_or(cell_size_mm / 2.0);
        crate::limits::check(Field::Margin, margin_mm, crate::limits::MARGIN_MM)?;
        Ok(GridOptions {
            cell_size_mm,
            margin_mm,
            symmetry: self.symmetry,
        })
    }
}

/// A finished design run.
#[derive(Debug)]
pub struct Designed {
    /// The design.
    pub design: Design,
    /// Wall-clock time of each stage.
    pub timings: StageTimings,
    /// Warnings to show the user (also recorded in the design's target source).
    pub warnings: Vec<String>,
    /// The analysis of the design's plate, with its fields on the mesh
    /// (`None`: its material has no mechanics).
    pub analysis: Option<crate::structure::Analysis>,
    /// The files asked for with the design ([`design_with_files`]),
    /// rendered from the part the optimizer made first while its
    /// structure was analysed; [`super::check_and_render`] takes them when
    /// the design kept that part.
    pub prerendered: Option<super::export::Prerendered>,
}

/// Designs a controller.
pub fn design(spec: &DesignSpec) -> Result<Designed> {
    design_with_files(spec, None)
}

/// Designs a controller and, when `files` asks for them, renders its
/// files on a thread of their own while the plate's structure is
/// analysed ([`Designed::prerendered`]): the two cores the analysis
/// leaves idle in parts (its mesh is made on one) render them. The
/// rendering stops at the next file once the analysis has sent the design
/// back to the optimizer (its part will change).
pub fn design_with_files(
    spec: &DesignSpec,
    files: Option<super::export::FilesRequest>,
) -> Result<Designed> {
    spec.options.validate()?;
    spec.structure.validate()?;
    let catalog = match &spec.materials_file {
        Some(p) => Catalog::with_user_file(p)?,
        None => Catalog::builtin(),
    };
    let (material, weight) = catalog.plate(&spec.material, &spec.weight, spec.fit)?;
    let options = DesignOptions {
        grid: spec.grid.resolve(&weight)?,
        ..spec.options
    };
    options.validate()?;
    let (model, model_source) = match &spec.model {
        Some(p) => Model::resolve(p)?,
        None => (Model::default_model(), "embedded".to_string()),
    };
    let resolved = target_and_outline(
        &spec.target,
        spec.bound,
        spec.deform,
        &spec.deform_options,
        spec.outline.as_deref(),
        spec.handle,
        spec.grid.symmetry,
        &mut crate::deform::RigCache::default(),
    )?;
    let req = DesignRequest {
        target: resolved.target,
        target_offset_mm: spec.target_offset_mm.or(resolved.target_offset_mm),
        outline: &resolved.outline,
        material: &material,
        weight: &weight,
        model: &model,
        options,
        carve_caps: None,
    };
    let first = design::run(&req)?;
    let mut timings = first.timings;
    let (kept, prerendered) = match files {
        None => (
            super::structure::strong(&req, first, &spec.structure, &model_source),
            None,
        ),
        Some(files) => {
            let ahead = assemble(&req, model_source.clone(), resolved.source.clone(), &first)?;
            strong_beside_files(&req, first, &spec.structure, &model_source, (&ahead, files))
        }
    };
    let mut kept = kept?;
    let capped = DesignRequest {
        carve_caps: kept.caps.as_deref(),
        ..req
    };
    if !kept.run.reaches(&req) {
        let mut takes = design::what_it_takes::what_it_takes(&capped)?;
        takes.max_mass_g = super::structure::confirm_strong(
            &req,
            takes.max_mass_g,
            &spec.structure,
            &model_source,
        )?;
        kept.run.takes = Some(takes);
    }
    let (mut design, assemble_time) =
        finish_timed(&capped, kept.run, model_source, resolved.source, false)?;
    timings.assemble = assemble_time;
    timings.structure = kept.time;
    let mut warnings = resolved.warnings;
    warnings.extend(model.domain_warning(design.mass_properties.features()));
    warnings.extend(super::structure::record(
        &mut design,
        kept.analysis.as_ref(),
        kept.strengthening.as_ref(),
        &spec.structure.requirements,
    ));
    Ok(Designed {
        design,
        timings,
        warnings,
        analysis: kept.analysis,
        prerendered,
    })
}

/// [`super::structure::strong`] of `first`, with `files` of the design
/// `ahead` (`first` assembled) rendered on a second thread meanwhile,
/// until the analysis sends `first` back to the optimizer. A rendering
/// that stopped, failed or panicked gives `None` (the files are rendered
/// again with the checks, where an error is reported).
fn strong_beside_files(
    req: &DesignRequest,
    first: Optimized,
    spec: &StructureSpec,
    model_source: &str,
    (ahead, files): (&Design, super::export::FilesRequest),
) -> (
    Result<super::structure::Kept>,
    Option<super::export::Prerendered>,
) {
    let superseded = AtomicBool::new(false);
    std::thread::scope(|s| {
        let render = s.spawn(|| super::export::Prerendered::render(ahead, &files, &superseded));
        let kept = super::structure::strong_with(req, first, spec, model_source, &|| {
            superseded.store(true, Ordering::Relaxed);
        });
        (kept, render.join().ok().and_then(|r| r.ok().flatten()))
    })
}

/// Finishes an optimized run of `req` as every front end does: what would
/// reach an unreachable target (when `explain`; it re-runs the optimizer),
/// then `design.json`.
pub(crate) fn finish(
    req: &DesignRequest,
    run: Optimized,
    model_source: String,
    source: Option<TargetSource>,
    explain: bool,
) -> Result<Design> {
    Ok(finish_timed(req, run, model_source, source, explain)?.0)
}

/// [`finish`], with the time of assembling `design.json`.
fn finish_timed(
    req: &DesignRequest,
    mut run: Optimized,
    model_source: String,
    source: Option<TargetSource>,
    explain: bool,
) -> Result<(Design, Duration)> {
    if explain && !run.reaches(req) {
        run.takes = Some(design::what_it_takes::what_it_takes(req)?);
    }
    let t = Instant::now();
    let design = assemble(req, model_source, source, &run)?;
    Ok((design, t.elapsed()))
}
