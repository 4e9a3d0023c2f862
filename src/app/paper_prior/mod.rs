//! The paper-consistent prior: a linear shape perception model (the
//! paper's LR, Fujinawa et al. 2017, Sec. 4.2) inferred from the paper's
//! published results, **not a measurement on people**.
//!
//! The paper's coefficients are not public, but its results constrain them.
//! The facts used, each cited:
//!
//! 1. **Signs** (Sec. 4.2, Fig. 7; Turvey 1996): `L` grows with `I_x` and
//!    `M_y` and falls with `I_y`; `W` grows with `I_y` and falls with `I_x`
//!    (the sign of `M_y` in `W` is not stated, so it is free).
//! 2. **The user study's test controllers** (Sec. 6.2.1, Table 2): on the
//!    paper frame (a 260 × 200 mm frame with an 80 × 30 mm handle, 5.5 mm
//!    MDF, 9 mm lead balls) designs exist that are perceived as
//!    640 × 180, 480 × 380, 480 × 180, 320 × 380 and 320 × 180 mm. Their
//!    mass is taken to be at most [`TEST_CONTROLLER_MAX_MASS_G`], the limit of
//!    the sample controllers (Sec. 4.1.1, "so as to avoid danger when
//!    swinging them"): the same participants swung both in the same room.
//! 3. **Figure 10** (Sec. 6.1): the sword, tennis racket and guitar designs
//!    are 57.65 %, 51.61 % and 55.0 % of their objects' lengths and reach
//!    them: heft's templates deformed (bounded biharmonic weights, as
//!    `heft design --template`) into a bound of that share of the length
//!    from the handle centre (the object's own width and lowest point kept)
//!    have designs within the same mass limit perceived at the template's
//!    size.
//! 4. **The trusted range** (Sec. 4.1.1): the sample controllers, MDF, at
//!    most 360 × 290 mm and 124 g, are where the model was measured; Table
//!    1's leave-one-out errors of LR, 117.5 mm in `L` and 99.2 mm in `W`, are
//!    its stated uncertainty.
//!
//! Among the linear models that meet 1–3, the one closest to the
//! true-size prior ([`crate::perception::prior`]) is taken, in this norm:
//! the mean over the 16 sample controllers of heft's calibration kit (the
//! paper's Sec. 4.1.1 design, [`crate::kit`], default options) of the
//! squared difference of the two models' predicted length plus that of
//! their width, mm². So the model departs from "perceived at true size" only
//! as far as the paper's results demand, and on the controllers the paper
//! measured.
//!
//! A fact of kind 2 or 3 holds when the target is in the image of the
//! design space's feature set under the model: with `A` the model's
//! coefficients, some `z` of the set has `A z + b = t`. The feature sets
//! are the hulls of the relaxation's support points
//! ([`crate::design::feature_hull`]), an inner approximation, so a witness
//! is a design of the relaxation. The problem is bilinear in the model and
//! the witnesses `z_i`; it is solved by block coordinate descent on
//! `D(θ) + μ Σ_i |A z_i + b − t_i|²` with `μ` raised until every witness is
//! within [`WITNESS_TOLERANCE_MM`]: for fixed witnesses the model is a
//! least-squares problem (the sign constraints by their active sets), for a
//! fixed model each witness is the lightest point of its set nearest its
//! target (an LP in the hull's weights, residuals in L1).
//!
//! # Units
//! mm, g, g·mm², g·mm.

use super::target::{target_and_outline, BoundSpec, DeformKind, TargetSpec};
use crate::deform::{DeformOptions, Method, RigCache};
use crate::design::feature_hull::{feature_vertices, DEFAULT_DIRECTIONS};
use crate::design::{DesignOptions, DesignRequest};
use crate::error::{Error, Result};
use crate::import::templates;
use crate::kit::{make_kit, KitOptions};
use crate::mass::MassProperties;
use crate::material::{Catalog, DEFAULT_MATERIAL, DEFAULT_WEIGHT};
use crate::outline::{Bound, Outline, ShapeSize};
use crate::perception::linear::Linear;
use crate::perception::{FeatureUnits, Model, ModelFile, PerceptionModel, MODEL_FORMAT};
use penalty::Problem;

mod penalty;

/// The model's name.
pub const NAME: &str = "dynamic-touch-paper-consistent";
/// The user study's test shapes (Table 2), `(length, width)` mm.
pub const TABLE2_SHAPES_MM: [(f64, f64); 5] = [
    (640.0, 180.0),
    (480.0, 380.0),
    (480.0, 180.0),
    (320.0, 380.0),
    (320.0, 180.0),
];
/// The outline of the test controllers (Sec. 6.2.1).
pub const TEST_OUTLINE: &str = "paper-frame";
/// Figure 10's designs: template and the controller's share of its length.
pub const FIGURE10_LENGTH_RATIOS: [(&str, f64); 3] =
    [("sword", 0.5765), ("racket", 0.5161), ("guitar", 0.55)];
/// Mass limit assumed for the paper's designed controllers, g: the sample
/// controllers' (Sec. 4.1.1).
pub const TEST_CONTROLLER_MAX_MASS_G: f64 = 124.0;
/// Mass limit assumed for Figure 10's designs, g.
pub const FIGURE10_MAX_MASS_G: f64 = 200.0;
/// Table 1's leave-one-out errors of LR, `(length, width)` mm.
pub const TABLE1_LOO_ERROR_MM: [f64; 2] = [117.5, 99.2];
/// Every witness ends this close to its target, mm (in L1: length plus width).
pub const WITNESS_TOLERANCE_MM: f64 = 0.01;
/// The mass tie-break of a witness, mm per g: among the points that reach a
/// target, the lightest (a gram is worth a thousandth of a millimetre).
const WITNESS_MASS_MM_PER_G: f64 = 1e-3;
/// Penalty weights tried: from 1 up by this factor.
const PENALTY_GROWTH: f64 = 4.0;
/// Most penalty levels.
const MAX_PENALTY_LEVELS: usize = 40;
/// Most alternations per penalty level.
const MAX_ALTERNATIONS: usize = 60;

/// Where a fact's design space comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum FactSpace {
    /// A built-in outline as it is.
    Outline(&'static str),
    /// A template deformed into a bound.
    Template {
        /// The template.
        name: &'static str,
        /// The bound Ω.
        bound: Bound,
    },
}

/// One fact of kind 2 or 3: a target some design of a space is perceived at.
#[derive(Debug, Clone, PartialEq)]
pub struct Fact {
    /// E.g. `table2 640x180` or `figure10 sword`.
    pub name: String,
    /// Where the paper says so.
    pub source: &'static str,
    /// The perceived size, mm.
    pub target: ShapeSize,
    /// The design space.
    pub space: FactSpace,
    /// The mass limit of its designs, g.
    pub max_mass_g: f64,
}

/// The bound of Figure 10's design of `template`: the template's width and
/// lowest point, and `ratio` of its length from the handle centre.
pub fn figure10_bound(template: &str, ratio: f64) -> Result<(ShapeSize, Bound)> {
    let t = templates::target(template)?;
    let b = t.bbox();
    let size = ShapeSize {
        length_mm: b[3],
        width_mm: b[2] - b[0],
    };
    Ok((
        size,
        Bound {
            x_min: b[0],
            x_max: b[2],
            y_min: b[1],
            y_max: ratio * b[3],
        },
    ))
}

/// The facts of kinds 2 and 3.
pub fn facts() -> Result<Vec<Fact>> {
    let mut out: Vec<Fact> = TABLE2_SHAPES_MM
        .iter()
        .map(|&(l, w)| Fact {
            name: format!("table2 {l}x{w}"),
            source: "Sec. 6.2.1, Table 2: the test controllers on the 260 x 200 mm frame",
            target: ShapeSize {
                length_mm: l,
                width_mm: w,
            },
            space: FactSpace::Outline(TEST_OUTLINE),
            max_mass_g: TEST_CONTROLLER_MAX_MASS_G,
        })
        .collect();
    for (name, ratio) in FIGURE10_LENGTH_RATIOS {
        let (target, bound) = figure10_bound(name, ratio)?;
        out.push(Fact {
            name: format!("figure10 {name}"),
            source: "Sec. 6.1, Fig. 10: designs at 57.65 %, 51.61 % and 55.0 % of the length",
            target,
            space: FactSpace::Template { name, bound },
            max_mass_g: FIGURE10_MAX_MASS_G,
        });
    }
    Ok(out)
}

/// The controller outline of a fact's space.
pub fn fact_outline(space: &FactSpace) -> Result<Outline> {
    match space {
        FactSpace::Outline(name) => Outline::resolve(name, None),
        FactSpace::Template { name, bound } => Ok(target_and_outline(
            &TargetSpec::Template((*name).into()),
            Some(BoundSpec::Box(*bound)),
            Some(DeformKind::Deform(Method::Bbw)),
            &DeformOptions::default(),
            None,
            None,
            crate::outline::Symmetry::Mirror,
            &mut RigCache::default(),
        )?
        .outline),
    }
}

/// The model of a derivation and what it found.
#[derive(Debug, Clone)]
pub struct Derived {
    /// The model.
    pub model: Linear,
    /// The norm's value at the model: mean squared difference to the
    /// true-size prior over the kit, mm².
    pub norm_mm2: f64,
    /// Per fact, the witness's mass properties and the size the model gives it.
    pub witnesses: Vec<(MassProperties, [f64; 2])>,
    /// Penalty levels and alternations taken.
    pub levels: usize,
    /// Alternations in all.
    pub alternations: usize,
}

/// Derives the model from the facts of [`facts`].
pub fn derive() -> Result<Derived> {
    derive_from(&facts()?)
}

/// Derives the model from `facts` (fact 1, the signs, always holds).
pub fn derive_from(facts: &[Fact]) -> Result<Derived> {
    let catalog = Catalog::builtin();
    let material = catalog.material(DEFAULT_MATERIAL)?;
    let weight = catalog.weight(DEFAULT_WEIGHT)?;
    let true_size = Model::true_size_prior();
    // The norm's controllers and what the true-size prior perceives them as.
    let kit = make_kit(&KitOptions::default(), material, weight, &true_size)?;
    let reference: Vec<[f64; 3]> = kit
        .iter()
        .map(|c| c.design.controller.mass_properties().features())
        .collect();
    let reference_size: Vec<[f64; 2]> = reference
        .iter()
        .map(|&f| true_size.predict(f).map(|p| [p.length_mm, p.width_mm]))
        .collect::<Result<_>>()?;
    let (spaces, space_of) = fact_spaces(facts, material, weight, &true_size)?;
    let problem = Problem::new(facts, &spaces, space_of, &reference, reference_size);
    let solved = problem.solve()?;
    let model = Linear {
        length: problem.scale.unscale(&solved.c[0]),
        width: problem.scale.unscale(&solved.c[1]),
    };
    let witnesses = solved
        .wit
        .iter()
        .zip(&solved.wit_mass)
        .map(|(z, &m)| {
            let f: [f64; 3] =
                std::array::from_fn(|k| z[k] * problem.scale.std[k] + problem.scale.mean[k]);
            let p = model
                .predict(f)
                .map(|p| [p.length_mm, p.width_mm])
                .unwrap_or([f64::NAN; 2]);
            (
                MassProperties {
                    mass_g: m,
                    ix_g_mm2: f[0],
                    iy_g_mm2: f[1],
                    my_g_mm: f[2],
                    mx_g_mm: 0.0,
                    ixy_g_mm2: 0.0,
                },
                p,
            )
        })
        .collect();
    Ok(Derived {
        model,
        norm_mm2: problem.norm(&solved.c),
        witnesses,
        levels: solved.levels,
        alternations: solved.alternations,
    })
}

/// The design spaces of `facts`: the feature vertices of each distinct
/// space (outline and mass limit), and the index of each fact's space.
fn fact_spaces(
    facts: &[Fact],
    material: &crate::material::Material,
    weight: &crate::material::Weight,
    true_size: &Model,
) -> Result<(Vec<Vec<MassProperties>>, Vec<usize>)> {
    let mut spaces: Vec<(FactSpace, f64, Vec<MassProperties>)> = Vec::new();
    let mut space_of = Vec::with_capacity(facts.len());
    for fact in facts {
        if let Some(i) = spaces
            .iter()
            .position(|(s, m, _)| *s == fact.space && *m == fact.max_mass_g)
        {
            space_of.push(i);
            continue;
        }
        let outline = fact_outline(&fact.space)?;
        let req = DesignRequest {
            target: fact.target,
            target_offset_mm: None,
            outline: &outline,
            material,
            weight,
            model: true_size,
            options: DesignOptions {
                max_mass_g: fact.max_mass_g,
                ..DesignOptions::default()
            },
            carve_caps: None,
        };
        spaces.push((
            fact.space.clone(),
            fact.max_mass_g,
            feature_vertices(&req, DEFAULT_DIRECTIONS)?,
        ));
        space_of.push(spaces.len() - 1);
    }
    Ok((spaces.into_iter().map(|(_, _, v)| v).collect(), space_of))
}

/// The derived model as a model file, with its derivation in the provenance.
pub fn derive_file() -> Result<ModelFile> {
    let facts = facts()?;
    let d = derive_from(&facts)?;
    let fact_records: Vec<serde_json::Value> = facts
        .iter()
        .zip(&d.witnesses)
        .map(|(f, (w, p))| {
            let space = match &f.space {
                FactSpace::Outline(n) => serde_json::json!({"outline": n}),
                FactSpace::Template { name, bound } => serde_json::json!({
                    "template": name,
                    "bound_mm": [bound.x_min, bound.x_max, bound.y_min, bound.y_max],
                    "deformation": "bbw",
                }),
            };
            serde_json::json!({
                "name": f.name,
                "source": f.source,
                "target_mm": [f.target.length_mm, f.target.width_mm],
                "space": space,
                "witness": {
                    "mass_g": w.mass_g,
                    "ix_g_mm2": w.ix_g_mm2,
                    "iy_g_mm2": w.iy_g_mm2,
                    "my_g_mm": w.my_g_mm,
                    "predicted_mm": p,
                },
            })
        })
        .collect();
    Ok(ModelFile {
        format: MODEL_FORMAT.into(),
        version: crate::perception::MODEL_VERSION,
        name: NAME.into(),
        family: "linear".into(),
        is_prior: true,
        features: FeatureUnits::default(),
        parameters: d.model.parameters(),
        provenance: serde_json::json!({
            "source": "prior",
            "description": "A PRIOR, not a measurement on people: the linear model (the paper's LR) closest to the \
                true-size prior that agrees with the paper's published results: the signs of Sec. 4.2 / Turvey 1996, \
                the five Table 2 test shapes reachable on the paper frame and Figure 10's sword, racket and guitar \
                reachable at 57.65 %, 51.61 % and 55.0 % of their lengths, each within 124 g. Its uncertainty is \
                Table 1's leave-one-out error of LR. Calibrate with `heft fit` on your own participants to replace it.",
            "derivation": "heft::app::paper_prior::derive",
            "signs": "L: +Ix, -Iy, +My; W: -Ix, +Iy (Sec. 4.2, Fig. 7; Turvey 1996)",
            "test_controller_max_mass_g": TEST_CONTROLLER_MAX_MASS_G,
            "facts": fact_records,
            "norm": "mean over the 16 controllers of `heft kit` (default options) of the squared differences of \
                predicted length and width to the true-size prior, mm^2",
            "norm_mm2": d.norm_mm2,
            "trusted_range": {
                "source": "Sec. 4.1.1: the sample controllers",
                "material": DEFAULT_MATERIAL,
                "max_size_mm": [crate::kit::DEFAULT_MAX_LENGTH_MM, crate::kit::DEFAULT_MAX_WIDTH_MM],
                "max_mass_g": crate::kit::DEFAULT_MAX_MASS_G,
            },
            "uncertainty_mm": {
                "length": TABLE1_LOO_ERROR_MM[0],
                "width": TABLE1_LOO_ERROR_MM[1],
                "source": "Table 1: leave-one-out errors of LR",
            },
            "witness_tolerance_mm": WITNESS_TOLERANCE_MM,
            "penalty_levels": d.levels,
        }),
        offset: Some(crate::perception::offset::derive_prior()?),
    })
}

/// The derived model as pretty JSON, the content of the embedded file.
pub fn derive_json() -> Result<String> {
    let mut s = serde_json::to_string_pretty(&derive_file()?)
        .map_err(|e| Error::Internal(format!("prior does not serialize: {e}")))?;
    s.push('\n');
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::perception::linear::Linear;

    #[test]
    fn embedded_paper_prior_is_reproduced_by_its_derivation() {
        let derived = derive_json().unwrap();
        if std::env::var_os("UPDATE_GOLDEN").is_some() {
            let path = concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/templates/models/paper-consistent-prior.json"
            );
            std::fs::write(path, &derived).unwrap();
            return;
        }
        let embedded: ModelFile =
            serde_json::from_str(crate::perception::prior::PAPER_CONSISTENT_JSON).unwrap();
        let fresh: ModelFile = serde_json::from_str(&derived).unwrap();
        let (a, b) = (
            Linear::from_json(&embedded.parameters).unwrap(),
            Linear::from_json(&fresh.parameters).unwrap(),
        );
        for (x, y) in [(a.length, b.length), (a.width, b.width)] {
            assert!(
                (x.intercept_mm - y.intercept_mm).abs() < 1e-6 * (1.0 + x.intercept_mm.abs()),
                "{x:?} vs {y:?}"
            );
            for k in 0..3 {
                assert!(
                    (x.coef[k] - y.coef[k]).abs() <= 1e-6 * x.coef[k].abs().max(1e-12),
                    "{x:?} vs {y:?}"
                );
            }
        }
        assert_eq!(embedded.name, NAME);
        assert!(embedded.is_prior);
        crate::perception::prior::tests::assert_offsets_agree(&embedded, &fresh);
    }
}
