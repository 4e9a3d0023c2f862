//! The flags of a design request (`heft design`, `heft deform` and the
//! benches of `heft-bench`), turned into the application API's
//! [`DesignSpec`].

use clap::{Args, ValueEnum};
use heft::app::design::GridSpec;
use heft::app::structure::StructureSpec;
use heft::app::{BoundSpec, DeformKind, DesignSpec, Designed, TargetSpec};
use heft::deform::{DeformOptions, Method};

use heft::design::{DesignObjective, DesignOptions, Rounding};
use heft::error::{Error, Result};
use heft::import::from_model::HandleSpec;
use heft::import::model::ModelUnits;
use heft::material::{DEFAULT_MATERIAL, DEFAULT_WEIGHT};
use heft::outline::Bound;
use heft::outline::{Handle, ShapeSize};
use heft::parse::{numbers, pair};
use std::path::PathBuf;

/// Most cage points `--cage-points` accepts.
const MAX_CAGE_POINTS: usize = 400;

/// How a laser-cut plate holds its balls, on the command line.
#[derive(Debug, Clone, Copy, ValueEnum, Default)]
pub enum FitArg {
    /// Glued into sockets a little wider than the balls.
    #[default]
    Glue,
    /// Pressed into press-fit sockets.
    Press,
}

/// Symmetry of the design on the command line.
#[derive(Debug, Clone, Copy, ValueEnum, Default)]
pub enum SymmetryArg {
    /// Mirrored about the handle axis: the centre of mass on the axis.
    #[default]
    Mirror,
    /// Every cell on its own: the design feels --target-offset to the side.
    None,
}

/// Rounding of weight placement on the command line.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum RoundingArg {
    /// The paper's threshold at 0.5.
    Threshold,
    /// Threshold, then local search over flips and swaps of the placement.
    LocalSearch,
    /// Threshold and local search as starts, each carved and refined; the best kept.
    MultiStart,
}

/// The objective on the command line.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum ObjectiveArg {
    /// The paper's cost E = w_S (E_L + E_W) + w_m m.
    Cost,
    /// The lightest design predicted within --tolerance-mm of the target.
    Lightest,
}

/// Model units on the command line.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum UnitsArg {
    /// Millimetres.
    Mm,
    /// Centimetres.
    Cm,
    /// Metres.
    M,
}

/// Deformation on the command line.
#[derive(Debug, Clone, Copy, ValueEnum, PartialEq, Eq)]
pub enum DeformArg {
    /// Bounded biharmonic weights cage deformation.
    Bbw,
    /// Plain anisotropic scale about the handle's top.
    Scale,
    /// None: the controller's outline is --outline.
    None,
}

/// What defines a design (shared by `design` and `bench`).
#[derive(Debug, Clone, Args)]
pub struct DesignInputs {
    /// Target perceived size LxW in mm (length from the handle centre along +y, full width).
    #[arg(long, value_name = "LxW", allow_hyphen_values = true, conflicts_with_all = ["target", "template"])]
    pub target_size: Option<String>,
    /// Mirror-symmetric design (mirror) or one whose centre of mass may lie off the handle axis (none).
    #[arg(long, value_enum, default_value_t = SymmetryArg::Mirror)]
    pub symmetry: SymmetryArg,
    /// The target's perceived lateral offset of its centre of mass from the handle axis, mm (+x); needs --symmetry none.
    #[arg(long, value_name = "MM", allow_negative_numbers = true)]
    pub target_offset: Option<f64>,
    /// Target 3D model: .obj, .stl, .gltf or .glb.
    #[arg(long, value_name = "FILE", conflicts_with = "template")]
    pub target: Option<PathBuf>,
    /// Built-in target (see `heft templates`).
    #[arg(long, value_name = "NAME")]
    pub template: Option<String>,
    /// The model's part (OBJ object/group, glTF node or mesh) that is the handle.
    #[arg(long, value_name = "NAME", conflicts_with = "handle")]
    pub handle_node: Option<String>,
    /// The handle given explicitly: its centre and its axis (+y), in model units, e.g. 0,0,0:0,1,0.
    #[arg(
        long,
        value_name = "POINT:AXIS",
        allow_hyphen_values = true,
        requires = "normal"
    )]
    pub handle: Option<String>,
    /// With --handle: the plate's normal (+z), e.g. 0,0,1.
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true)]
    pub normal: Option<String>,
    /// Units of an OBJ or STL model (glTF is metres): mm, cm or m.
    #[arg(long, value_enum)]
    pub units: Option<UnitsArg>,
    /// The user's bound Ω in the handle frame, XMIN,XMAX,YMIN,YMAX in mm.
    #[arg(
        long,
        value_name = "XMIN,XMAX,YMIN,YMAX",
        allow_hyphen_values = true,
        conflicts_with = "max_size"
    )]
    pub bound: Option<String>,
    /// The bound as a size WxL in mm: W centred on the axis, L from the target's lowest point.
    #[arg(long, value_name = "WxL", allow_hyphen_values = true)]
    pub max_size: Option<String>,
    /// How a target's outline becomes the controller's: bbw (cage deformation), scale, or none (give --outline).
    #[arg(long, value_enum)]
    pub deform: Option<DeformArg>,
    /// Cage points of the bbw deformation (each costs one QP).
    #[arg(long, value_name = "N", default_value_t = heft::deform::DEFAULT_CAGE_POINTS, allow_negative_numbers = true)]
    pub cage_points: usize,
    /// Length of the ramps over which the cage's squeeze map grows from the
    /// fixed handle, mm.
    #[arg(long, value_name = "MM", default_value_t = heft::deform::DEFAULT_RAMP_MM, allow_negative_numbers = true)]
    pub ramp: f64,
    /// Controller outline: a built-in name (paper-frame, paper-sample) or a .json/.svg file
    /// (default paper-frame with --target-size).
    #[arg(long, value_name = "NAME|FILE")]
    pub outline: Option<String>,
    /// Handle size WxL in mm, overriding the outline's.
    #[arg(long, value_name = "WxL", allow_hyphen_values = true)]
    pub handle_size: Option<String>,
    /// Plate material.
    #[arg(long, default_value = DEFAULT_MATERIAL)]
    pub material: String,
    /// Ball weight.
    #[arg(long, default_value = DEFAULT_WEIGHT)]
    pub weight: String,
    /// How a laser-cut plate holds its balls: glue (sockets a little wider than the balls) or press (press-fit sockets, for materials that take one).
    #[arg(long, value_enum, default_value = "glue")]
    pub fit: FitArg,
    /// TOML file of extra materials and weights.
    #[arg(long, value_name = "FILE")]
    pub materials: Option<PathBuf>,
    /// Perception model: a built-in name, paper-consistent (the default: the
    /// prior inferred from the paper's results) or true-size (homogeneous
    /// plates felt at their true size), or a model JSON file.
    #[arg(long, value_name = "NAME|FILE")]
    pub model: Option<PathBuf>,
    /// Shape weight w_S of the cost, 1/mm².
    #[arg(long, allow_negative_numbers = true, default_value_t = heft::design::cost::DEFAULT_W_SHAPE)]
    pub w_shape: f64,
    /// Mass weight w_m of the cost, 1/g.
    #[arg(long, allow_negative_numbers = true, default_value_t = heft::design::cost::DEFAULT_W_MASS)]
    pub w_mass: f64,
    /// Mass limit in g (a constraint of the optimization).
    #[arg(long, allow_negative_numbers = true, default_value_t = heft::design::pipeline::DEFAULT_MAX_MASS_G)]
    pub max_mass: f64,
    /// Smallest carved square that is cut, mm.
    #[arg(long, allow_negative_numbers = true, default_value_t = heft::design::pipeline::DEFAULT_MIN_FEATURE_MM)]
    pub min_feature: f64,
    /// Margin from the outline and the handle to every cell, mm (default: half the cell, 5 mm for 10 mm cells).
    #[arg(long, allow_negative_numbers = true)]
    pub margin: Option<f64>,
    /// Grid cell the balls and squares sit on, mm (default: the weight's, 10 mm for the paper's 9 mm balls).
    #[arg(long, allow_negative_numbers = true)]
    pub cell_size: Option<f64>,
    /// How the continuous weight placement becomes balls.
    #[arg(long, value_enum, default_value = "multi-start")]
    pub rounding: RoundingArg,
    /// What is optimized: the paper's cost, or the lightest design within --tolerance-mm.
    #[arg(long, value_enum, default_value = "cost")]
    pub objective: ObjectiveArg,
    /// With --objective lightest: the tolerance in length and in width, mm.
    #[arg(long, allow_negative_numbers = true, default_value_t = heft::design::pipeline::REACH_TOLERANCE_MM)]
    pub tolerance_mm: f64,
}

impl DesignInputs {
    /// The method `heft deform` and `heft-bench deform` use: `--deform`,
    /// `bbw` by default; `none` is an error.
    pub fn deform_method(&self) -> Result<Method> {
        match self.deform {
            Some(DeformArg::Scale) => Ok(Method::Scale),
            Some(DeformArg::None) => Err(Error::invalid(
                "--deform",
                "none does not deform; use bbw or scale",
            )),
            _ => Ok(Method::Bbw),
        }
    }

    /// The deformation options the flags give.
    pub fn deform_options(&self) -> Result<DeformOptions> {
        if !(self.ramp.is_finite() && self.ramp > 0.0 && self.ramp <= 1000.0) {
            return Err(Error::invalid(
                "--ramp",
                format!("{}: expected a length in mm, 0 < MM <= 1000", self.ramp),
            ));
        }
        if !(2..=MAX_CAGE_POINTS).contains(&self.cage_points) {
            return Err(Error::invalid(
                "--cage-points",
                format!(
                    "{}: expected 2 to {MAX_CAGE_POINTS} (each costs one QP)",
                    self.cage_points
                ),
            ));
        }
        Ok(DeformOptions {
            cage_points: self.cage_points,
            ramp_mm: self.ramp,
            ..DeformOptions::default()
        })
    }

    /// The handle size of `--handle-size`, if given.
    pub fn handle(&self) -> Result<Option<Handle>> {
        self.handle_size
            .as_deref()
            .map(|s| Handle::parse(s, "--handle-size"))
            .transpose()
    }

    /// The bound of `--bound` or `--max-size`, if given.
    pub fn bound(&self) -> Result<Option<BoundSpec>> {
        if let Some(b) = &self.bound {
            return Ok(Some(BoundSpec::Box(Bound::parse(b, "--bound")?)));
        }
        if let Some(s) = &self.max_size {
            let (w, l) = pair(s, "--max-size", "WxL in mm, e.g. 200x260")?;
            if !(w > 0.0 && l > 0.0 && w.is_finite() && l.is_finite()) {
                return Err(Error::invalid(
                    "--max-size",
                    format!("'{s}': expected positive sizes"),
                ));
            }
            return Ok(Some(BoundSpec::Size {
                width_mm: w,
                length_mm: l,
            }));
        }
        Ok(None)
    }

    /// The target of `--target-size`, `--target` (with its handle) or `--template`.
    pub fn target_spec(&self) -> Result<TargetSpec> {
        match (&self.target_size, &self.target, &self.template) {
            (Some(size), None, None) => {
                Ok(TargetSpec::Size(ShapeSize::parse(size, "--target-size")?))
            }
            (None, Some(path), None) => {
                let handle = match (&self.handle_node, &self.handle, &self.normal) {
                    (Some(n), None, _) => HandleSpec::Named(n.clone()),
                    (None, Some(h), Some(n)) => {
                        let (p, a) = h.split_once(':').ok_or_else(|| {
                            Error::invalid(
                                "--handle",
                                format!("'{h}': expected POINT:AXIS, e.g. 0,0,0:0,1,0"),
                            )
                        })?;
                        let each = "POINT:AXIS with three numbers each";
                        HandleSpec::Explicit {
                            point: numbers::<3>(p, "--handle", each)?,
                            axis: numbers::<3>(a, "--handle", each)?,
                            normal: numbers::<3>(n, "--normal", "three numbers, e.g. 0,0,1")?,
                        }
                    }
                    _ => {
                        return Err(Error::invalid(
                            "--target",
                            "needs the handle: --handle-node NAME, or --handle POINT:AXIS with --normal X,Y,Z",
                        ))
                    }
                };
                Ok(TargetSpec::Model {
                    path: path.clone(),
                    units: self.units.map(units_of),
                    handle,
                })
            }
            (None, None, Some(name)) => Ok(TargetSpec::Template(name.clone())),
            _ => Err(Error::invalid(
                "target",
                "give exactly one of --target-size LxW, --target FILE, --template NAME",
            )),
        }
    }

    /// The whole request, every flag validated.
    pub fn spec(&self, min_web_mm: Option<f64>, structure: StructureSpec) -> Result<DesignSpec> {
        let options = DesignOptions {
            w_shape: self.w_shape,
            w_mass: self.w_mass,
            max_mass_g: self.max_mass,
            min_feature_mm: self.min_feature,
            rounding: match self.rounding {
                RoundingArg::Threshold => Rounding::Threshold,
                RoundingArg::LocalSearch => Rounding::LocalSearch,
                RoundingArg::MultiStart => Rounding::MultiStart,
            },
            min_web_mm: min_web_mm.unwrap_or(heft::design::webs::DEFAULT_MIN_WEB_MM),
            objective: match self.objective {
                ObjectiveArg::Cost => DesignObjective::Cost,
                ObjectiveArg::Lightest => DesignObjective::Lightest {
                    tolerance_mm: self.tolerance_mm,
                },
            },
            ..DesignOptions::default()
        };
        options.validate()?;
        let target = self.target_spec()?;
        let deform = match self.deform {
            None => None,
            Some(DeformArg::None) => Some(DeformKind::None),
            Some(DeformArg::Bbw) => Some(DeformKind::Deform(Method::Bbw)),
            Some(DeformArg::Scale) => Some(DeformKind::Deform(Method::Scale)),
        };
        Ok(DesignSpec {
            target,
            bound: self.bound()?,
            deform,
            deform_options: self.deform_options()?,
            outline: self.outline.clone(),
            handle: self.handle()?,
            material: self.material.clone(),
            weight: self.weight.clone(),
            fit: match self.fit {
                FitArg::Glue => heft::material::Fit::Glue,
                FitArg::Press => heft::material::Fit::Press,
            },
            materials_file: self.materials.clone(),
            model: self.model.clone(),
            options,
            grid: GridSpec {
                cell_size_mm: self.cell_size,
                margin_mm: self.margin,
                symmetry: match self.symmetry {
                    SymmetryArg::Mirror => heft::outline::Symmetry::Mirror,
                    SymmetryArg::None => heft::outline::Symmetry::None,
                },
            },
            target_offset_mm: self.target_offset,
            structure,
        })
    }
}

fn units_of(u: UnitsArg) -> ModelUnits {
    match u {
        UnitsArg::Mm => ModelUnits::Mm,
        UnitsArg::Cm => ModelUnits::Cm,
        UnitsArg::M => ModelUnits::M,
    }
}

/// Runs the design of the flags, printing its warnings; `files`: the
/// files to render while the design's structure is analysed
/// ([`heft::app::design_with_files`]).
pub fn design_with_files_from(
    inputs: &DesignInputs,
    min_web_mm: Option<f64>,
    structure: StructureSpec,
    files: Option<heft::app::FilesRequest>,
) -> Result<Designed> {
    let run = heft::app::design_with_files(&inputs.spec(min_web_mm, structure)?, files)?;
    for w in &run.warnings {
        eprintln!("heft: warning: {w}");
    }
    Ok(run)
}
