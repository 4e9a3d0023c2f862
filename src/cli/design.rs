//! `heft design`.

use crate::deform::{deform_with, Bound, DeformOptions, Method};

/// Most cage points `--cage-points` accepts.
const MAX_CAGE_POINTS: usize = 400;
use crate::design::document::TargetSource;
use crate::design::grid::GridOptions;
use crate::design::{self, DesignOptions, DesignRequest, DesignRun, Rounding};
use crate::error::{Error, Result};
use crate::material::{Catalog, DEFAULT_MATERIAL, DEFAULT_WEIGHT};
use crate::perception::Model;
use crate::target::from_model::{target_from_model, HandleSpec};
use crate::target::mesh::{Model3, Units};
use crate::target::templates;
use crate::target::{parse_pair, Handle, Outline, ShapeSize};
use clap::{Args, ValueEnum};
use std::path::PathBuf;

/// Rounding of weight placement on the command line.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum RoundingArg {
    /// The paper's threshold at 0.5.
    Threshold,
    /// Threshold, then local search over flips.
    LocalSearch,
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
    #[arg(long, value_name = "WxL")]
    pub max_size: Option<String>,
    /// How a target's outline becomes the controller's: bbw (cage deformation), scale, or none (give --outline).
    #[arg(long, value_enum)]
    pub deform: Option<DeformArg>,
    /// Cage points of the bbw deformation (each costs one QP).
    #[arg(long, value_name = "N", default_value_t = crate::deform::DEFAULT_CAGE_POINTS)]
    pub cage_points: usize,
    /// Length of the ramps over which the cage's squeeze map grows from the
    /// fixed handle, mm.
    #[arg(long, value_name = "MM", default_value_t = crate::deform::squeeze::DEFAULT_RAMP_MM)]
    pub ramp: f64,
    /// Controller outline: a built-in name (paper-frame, paper-sample) or a .json/.svg file
    /// (default paper-frame with --target-size).
    #[arg(long, value_name = "NAME|FILE")]
    pub outline: Option<String>,
    /// Handle size WxL in mm, overriding the outline's.
    #[arg(long, value_name = "WxL")]
    pub handle_size: Option<String>,
    /// Plate material.
    #[arg(long, default_value = DEFAULT_MATERIAL)]
    pub material: String,
    /// Ball weight.
    #[arg(long, default_value = DEFAULT_WEIGHT)]
    pub weight: String,
    /// TOML file of extra materials and weights.
    #[arg(long, value_name = "FILE")]
    pub materials: Option<PathBuf>,
    /// Perception model JSON file (default: the embedded dynamic-touch prior).
    #[arg(long, value_name = "FILE")]
    pub model: Option<PathBuf>,
    /// Shape weight w_S of the cost, 1/mm².
    #[arg(long, allow_negative_numbers = true, default_value_t = crate::design::cost::DEFAULT_W_SHAPE)]
    pub w_shape: f64,
    /// Mass weight w_m of the cost, 1/g.
    #[arg(long, allow_negative_numbers = true, default_value_t = crate::design::cost::DEFAULT_W_MASS)]
    pub w_mass: f64,
    /// Mass limit in g (a constraint of the optimization).
    #[arg(long, allow_negative_numbers = true, default_value_t = crate::design::pipeline::DEFAULT_MAX_MASS_G)]
    pub max_mass: f64,
    /// Smallest carved square that is cut, mm.
    #[arg(long, allow_negative_numbers = true, default_value_t = crate::design::pipeline::DEFAULT_MIN_FEATURE_MM)]
    pub min_feature: f64,
    /// Margin from the outline and the handle to every cell, mm.
    #[arg(long, allow_negative_numbers = true, default_value_t = crate::design::grid::DEFAULT_MARGIN_MM)]
    pub margin: f64,
    /// How the continuous weight placement becomes balls.
    #[arg(long, value_enum, default_value = "local-search")]
    pub rounding: RoundingArg,
}

/// Arguments of `heft design`.
#[derive(Debug, Args)]
pub struct DesignArgs {
    /// What to design.
    #[command(flatten)]
    pub inputs: DesignInputs,
    /// Output folder for design.json and preview.svg.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Also write fabrication files, comma separated: dxf, svg, stl, 3mf, pdf, or all.
    #[arg(long)]
    pub formats: Option<String>,
    /// Export flags (with --formats).
    #[command(flatten)]
    pub export: super::export::ExportFlags,
}

impl DesignInputs {
    /// The method `heft deform` and `heft bench-deform` use: `--deform`,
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
}

/// Resolves the inputs and runs the design pipeline.
fn numbers<const N: usize>(text: &str, flag: &str, expected: &str) -> Result<[f64; N]> {
    let v: Vec<f64> = text
        .split(',')
        .map(|s| s.trim().parse::<f64>())
        .collect::<std::result::Result<_, _>>()
        .map_err(|_| Error::invalid(flag, format!("'{text}': expected {expected}")))?;
    let arr: [f64; N] = v
        .try_into()
        .map_err(|_| Error::invalid(flag, format!("'{text}': expected {expected}")))?;
    if arr.iter().any(|x| !x.is_finite()) {
        return Err(Error::invalid(
            flag,
            format!("'{text}': expected finite numbers"),
        ));
    }
    Ok(arr)
}

/// The bound Ω from `--bound` or `--max-size` (relative to the target outline).
pub fn bound_of(inputs: &DesignInputs, target: Option<&Outline>) -> Result<Option<Bound>> {
    if let Some(b) = &inputs.bound {
        let [x_min, x_max, y_min, y_max] = numbers::<4>(b, "--bound", "XMIN,XMAX,YMIN,YMAX in mm")?;
        if x_min >= x_max || y_min >= y_max {
            return Err(Error::invalid(
                "--bound",
                format!("'{b}': expected XMIN < XMAX and YMIN < YMAX"),
            ));
        }
        return Ok(Some(Bound {
            x_min,
            x_max,
            y_min,
            y_max,
        }));
    }
    if let Some(s) = &inputs.max_size {
        let (w, l) = parse_pair(s, "--max-size", "WxL in mm, e.g. 200x260")?;
        if !(w > 0.0 && l > 0.0 && w.is_finite() && l.is_finite()) {
            return Err(Error::invalid(
                "--max-size",
                format!("'{s}': expected positive sizes"),
            ));
        }
        let y0 = target.map(|t| t.bbox()[1]).unwrap_or(0.0);
        return Ok(Some(Bound {
            x_min: -w / 2.0,
            x_max: w / 2.0,
            y_min: y0,
            y_max: y0 + l,
        }));
    }
    Ok(None)
}

fn units_of(u: UnitsArg) -> Units {
    match u {
        UnitsArg::Mm => Units::Mm,
        UnitsArg::Cm => Units::Cm,
        UnitsArg::M => Units::M,
    }
}

/// Resolves a target outline (template or model, with warnings printed) and the bound.
pub fn resolve_target(inputs: &DesignInputs) -> Result<(Outline, Option<Bound>)> {
    let handle = match &inputs.handle_size {
        Some(s) => {
            let (w, l) = parse_pair(s, "--handle-size", "WxL in mm, e.g. 30x100")?;
            Some(Handle {
                width_mm: w,
                length_mm: l,
            })
        }
        None => None,
    };
    if inputs.target_size.is_some() {
        return Err(Error::invalid(
            "--target-size",
            "has no outline to deform: give --target FILE or --template NAME",
        ));
    }
    let (_, _, t, _, _) = model_or_template(inputs, handle)?;
    let b = bound_of(inputs, Some(&t))?;
    Ok((t, b))
}

type Resolved = (&'static str, String, Outline, Option<f64>, Vec<String>);

fn model_or_template(inputs: &DesignInputs, handle: Option<Handle>) -> Result<Resolved> {
    let r: Resolved = match (&inputs.target, &inputs.template) {
        (Some(path), None) => {
            let model = Model3::load(path, inputs.units.map(units_of))?;
            let mm = model.mm_per_unit;
            let spec = match (&inputs.handle_node, &inputs.handle, &inputs.normal) {
                (Some(n), None, _) => HandleSpec::Named(n.clone()),
                (None, Some(h), Some(n)) => {
                    let (p, a) = h.split_once(':').ok_or_else(|| Error::invalid("--handle", format!("'{h}': expected POINT:AXIS, e.g. 0,0,0:0,1,0")))?;
                    HandleSpec::Explicit {
                        point: numbers::<3>(p, "--handle", "POINT:AXIS with three numbers each")?,
                        axis: numbers::<3>(a, "--handle", "POINT:AXIS with three numbers each")?,
                        normal: numbers::<3>(n, "--normal", "three numbers, e.g. 0,0,1")?,
                    }
                }
                _ => return Err(Error::invalid("--target", "needs the handle: --handle-node NAME, or --handle POINT:AXIS with --normal X,Y,Z")),
            };
            let t = target_from_model(&model, &spec, mm, handle, &path.display().to_string())?;
            (
                "model",
                path.display().to_string(),
                t.outline,
                Some(t.asymmetry_mm),
                t.warnings,
            )
        }
        (None, Some(name)) => {
            let mut t = templates::target(name)?;
            if let Some(h) = handle {
                t = Outline::new(
                    t.name.clone(),
                    t.ring.clone(),
                    h,
                    std::path::Path::new(name),
                )?;
            }
            ("template", name.clone(), t, None, vec![])
        }
        _ => {
            return Err(Error::invalid(
                "target",
                "give exactly one of --target-size LxW, --target FILE, --template NAME",
            ))
        }
    };
    for w in &r.4 {
        eprintln!("heft: warning: {w}");
    }
    Ok(r)
}

/// Resolves the target and the controller's outline.
fn target_and_outline(
    inputs: &DesignInputs,
    handle: Option<Handle>,
) -> Result<(ShapeSize, Outline, Option<TargetSource>)> {
    let (kind, name, tgt, asym, mut warnings) =
        match (&inputs.target_size, &inputs.target, &inputs.template) {
            (Some(size), None, None) => {
                if inputs.deform.is_some_and(|d| d != DeformArg::None) {
                    return Err(Error::invalid(
                        "--deform",
                        "needs a target outline: give --target FILE or --template NAME",
                    ));
                }
                let target = ShapeSize::parse(size, "--target-size")?;
                let outline =
                    Outline::resolve(inputs.outline.as_deref().unwrap_or("paper-frame"), handle)?;
                let bound = bound_of(inputs, None)?;
                let src = bound.map(|b| TargetSource {
                    kind: "size".into(),
                    name: size.clone(),
                    bound_mm: Some([b.x_min, b.x_max, b.y_min, b.y_max]),
                    deformation: None,
                    asymmetry_mm: None,
                    warnings: vec![],
                });
                return Ok((target, outline, src));
            }
            (None, _, _) => model_or_template(inputs, handle)?,
            _ => {
                return Err(Error::invalid(
                    "target",
                    "give exactly one of --target-size LxW, --target FILE, --template NAME",
                ))
            }
        };
    let tb = tgt.bbox();
    let size = ShapeSize {
        length_mm: tb[3],
        width_mm: tb[2] - tb[0],
    };
    let bound = bound_of(inputs, Some(&tgt))?;
    let method = inputs.deform.unwrap_or(if bound.is_some() {
        DeformArg::Bbw
    } else {
        DeformArg::None
    });
    let (outline, deformation) = match method {
        DeformArg::None => {
            let name = inputs.outline.as_deref().ok_or_else(|| {
                Error::invalid("--outline", "a target needs --bound or --max-size to deform it into, or the controller's --outline with --deform none")
            })?;
            (
                Outline::resolve(name, handle)?,
                serde_json::json!({"method": "none"}),
            )
        }
        m => {
            let b = bound.ok_or_else(|| {
                Error::invalid(
                    "--deform",
                    "needs --bound XMIN,XMAX,YMIN,YMAX or --max-size WxL",
                )
            })?;
            let d = deform_with(
                &tgt,
                b,
                if m == DeformArg::Bbw {
                    Method::Bbw
                } else {
                    Method::Scale
                },
                &inputs.deform_options()?,
            )?;
            if let Some(w) = d.far_end_warning(&tgt, b) {
                eprintln!("heft: warning: {w}");
                warnings.push(w);
            }
            let outline = Outline::new(
                format!("{} deformed into the bound", tgt.name),
                d.ring.clone(),
                tgt.handle,
                std::path::Path::new(&tgt.name),
            )?;
            (outline, serde_json::to_value(&d).expect("serializable"))
        }
    };
    let src = TargetSource {
        kind: kind.into(),
        name,
        bound_mm: bound.map(|b| [b.x_min, b.x_max, b.y_min, b.y_max]),
        deformation: Some(deformation),
        asymmetry_mm: asym,
        warnings,
    };
    Ok((size, outline, Some(src)))
}

/// Resolves the inputs and runs the design pipeline.
pub fn design_from(inputs: &DesignInputs, min_web_mm: Option<f64>) -> Result<DesignRun> {
    let handle = match &inputs.handle_size {
        Some(s) => {
            let (w, l) = parse_pair(s, "--handle-size", "WxL in mm, e.g. 30x100")?;
            Some(Handle {
                width_mm: w,
                length_mm: l,
            })
        }
        None => None,
    };
    let (target, outline, target_source) = target_and_outline(inputs, handle)?;
    let catalog = match &inputs.materials {
        Some(p) => Catalog::with_user_file(p)?,
        None => Catalog::builtin(),
    };
    let material = catalog.material(&inputs.material)?;
    let weight = catalog.weight(&inputs.weight)?;
    let (model, model_source) = match &inputs.model {
        Some(p) => (Model::load(p)?, p.display().to_string()),
        None => (Model::default_prior(), "embedded".to_string()),
    };
    let options = DesignOptions {
        w_shape: inputs.w_shape,
        w_mass: inputs.w_mass,
        max_mass_g: inputs.max_mass,
        min_feature_mm: inputs.min_feature,
        grid: GridOptions {
            margin_mm: inputs.margin,
            ..GridOptions::default()
        },
        rounding: match inputs.rounding {
            RoundingArg::Threshold => Rounding::Threshold,
            RoundingArg::LocalSearch => Rounding::LocalSearch,
        },
        min_web_mm: min_web_mm.unwrap_or(crate::design::webs::DEFAULT_MIN_WEB_MM),
        ..DesignOptions::default()
    };
    design::run(&DesignRequest {
        target_source,
        target,
        outline: &outline,
        material,
        weight,
        model: &model,
        model_source,
        options,
    })
}

/// Runs `heft design`.
pub fn run(args: &DesignArgs, out: &mut dyn std::io::Write) -> anyhow::Result<()> {
    let formats = args
        .formats
        .as_deref()
        .map(super::export::formats)
        .transpose()?;
    let run = design_from(&args.inputs, args.export.check.min_web)?;
    let json = run.design.to_json();
    let preview = crate::preview::render(&run.design);
    let written = crate::io::write_all(
        &args.out,
        &[
            ("design.json", json.into_bytes()),
            ("preview.svg", preview.into_bytes()),
        ],
    )?;
    write!(
        out,
        "{}",
        crate::report::render(&run.design, Some(&run.timings))
    )?;
    for p in written {
        writeln!(out, "  wrote      {}", p.display())?;
    }
    if let Some(formats) = formats {
        for p in super::export::check_and_write(
            &run.design,
            &formats,
            &args.out,
            &args.export,
            None,
            out,
        )? {
            writeln!(out, "  wrote      {}", p.display())?;
        }
    }
    Ok(())
}
