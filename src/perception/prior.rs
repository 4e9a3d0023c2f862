//! The embedded default model: a documented prior from the dynamic-touch
//! literature, **not a measurement on people**.
//!
//! The paper's fitted coefficients are not public. In their place heft
//! assumes that a homogeneous plate of the reference material (mdf-5.5) with
//! the standard 30 × 100 mm handle is perceived at its true size, and that
//! perceived length grows with the cube root of `I_x` and perceived width with
//! the cube root of `I_y` (the cube-root law of Solomon & Turvey 1988, Pagano
//! et al. 1993). Over reference plates of length 150–700 mm and width
//! 60–450 mm (the range the paper studied), a [`super::power`] model is fitted
//! by linear least squares in log space with those two exponents fixed:
//!
//! `ln L − ⅓ ln I_x = c0 + b ln I_y + c ln M_y`,
//! `ln W − ⅓ ln I_y = d0 + a ln I_x + e ln M_y`.
//!
//! A reference plate is the handle rectangle `|x| ≤ 15, |y| ≤ 50` joined to
//! the rectangle `|x| ≤ W/2, 50 ≤ y ≤ L`: its length from the handle centre is
//! `L` and its width `W`, as ARCHITECTURE.md defines them.
//!
//! # Units
//! Lengths in mm, features in g·mm² and g·mm.

use super::power::{Power, PowerOutput};
use super::{FeatureUnits, ModelFile, PerceptionModel, MODEL_FORMAT, MODEL_VERSION};
use crate::error::Result;
use crate::geometry::{AreaMoments, Point, Ring};
use crate::mass::MassProperties;
use crate::material::{Catalog, DEFAULT_MATERIAL};
use nalgebra::{DMatrix, DVector};

/// The embedded prior, as `templates/models/default-prior.json` (regenerated
/// by `UPDATE_GOLDEN=1 cargo test`).
pub const EMBEDDED_PRIOR_JSON: &str = include_str!("../../templates/models/default-prior.json");

/// Reference handle width, mm.
pub const HANDLE_WIDTH_MM: f64 = 30.0;
/// Reference handle length, mm.
pub const HANDLE_LENGTH_MM: f64 = 100.0;
/// Cube-root law exponent fixed for `I_x` in `L` and `I_y` in `W`.
pub const CUBE_ROOT_EXPONENT: f64 = 1.0 / 3.0;
/// Reference lengths: 150 to 700 mm in steps of 25 mm.
pub const LENGTHS_MM: (f64, f64, f64) = (150.0, 700.0, 25.0);
/// Reference widths: 60 to 450 mm in steps of 15 mm.
pub const WIDTHS_MM: (f64, f64, f64) = (60.0, 450.0, 15.0);

/// The outline of the reference plate of length `length_mm` and width `width_mm`.
pub(crate) fn reference_plate(length_mm: f64, width_mm: f64) -> Ring {
    crate::geometry::polygon::handle_plate_ring(
        HANDLE_WIDTH_MM,
        HANDLE_LENGTH_MM,
        length_mm,
        width_mm,
    )
}

fn steps((lo, hi, step): (f64, f64, f64)) -> Vec<f64> {
    let n = crate::num::to_usize(((hi - lo) / step).round());
    (0..=n).map(|i| lo + step * i as f64).collect()
}

/// One reference sample: the true size and the plate's mass properties.
#[derive(Debug, Clone, Copy)]
pub struct Sample {
    /// True `(length_mm, width_mm)`.
    pub size_mm: [f64; 2],
    /// Mass properties of the plate.
    pub mass: MassProperties,
}

/// The reference samples of the derivation.
pub fn samples() -> Result<Vec<Sample>> {
    let mat = Catalog::builtin().material(DEFAULT_MATERIAL)?.clone();
    let mut out = Vec::new();
    for &l in &steps(LENGTHS_MM) {
        for &w in &steps(WIDTHS_MM) {
            let ring: Vec<Point> = reference_plate(l, w);
            out.push(Sample {
                size_mm: [l, w],
                mass: MassProperties::plate(&AreaMoments::of_ring(&ring), &mat),
            });
        }
    }
    Ok(out)
}

/// Fits one output: `ln v − ⅓ ln f_fixed = c0 + e1 ln f_a + e2 ln f_b`.
fn fit_output(samples: &[Sample], output: usize, fixed: usize) -> Result<PowerOutput> {
    let free: Vec<usize> = (0..3).filter(|&k| k != fixed).collect();
    let n = samples.len();
    let x = DMatrix::from_fn(n, 3, |i, j| {
        if j == 0 {
            1.0
        } else {
            samples[i].mass.features()[free[j - 1]].ln()
        }
    });
    let y = DVector::from_fn(n, |i, _| {
        samples[i].size_mm[output].ln()
            - CUBE_ROOT_EXPONENT * samples[i].mass.features()[fixed].ln()
    });
    let beta = super::fit::lstsq(&x, &y)?;
    let mut exponents = [0.0; 3];
    exponents[fixed] = CUBE_ROOT_EXPONENT;
    exponents[free[0]] = beta[1];
    exponents[free[1]] = beta[2];
    Ok(PowerOutput {
        ln_intercept: beta[0],
        exponents,
    })
}

/// Derives the prior model from scratch.
pub fn derive() -> Result<ModelFile> {
    let s = samples()?;
    let model = Power {
        length: fit_output(&s, 0, 0)?,
        width: fit_output(&s, 1, 1)?,
    };
    let (mut worst, mut sq) = ([0.0f64; 2], [0.0f64; 2]);
    for sample in &s {
        let p = model.predict(sample.mass.features())?;
        for (k, v) in [p.length_mm, p.width_mm].into_iter().enumerate() {
            let rel = (v - sample.size_mm[k]) / sample.size_mm[k];
            worst[k] = worst[k].max(rel.abs());
            sq[k] += rel * rel;
        }
    }
    let rms = sq.map(|v| (v / s.len() as f64).sqrt());
    Ok(ModelFile {
        format: MODEL_FORMAT.into(),
        version: MODEL_VERSION,
        name: "dynamic-touch-prior".into(),
        family: "power".into(),
        is_prior: true,
        features: FeatureUnits::default(),
        parameters: model.parameters(),
        provenance: serde_json::json!({
            "source": "prior",
            "description": "A PRIOR, not a measurement on people: homogeneous mdf-5.5 plates with a 30 x 100 mm \
                handle assumed to be perceived at their true size, with the cube-root law (exponent 1/3 of Ix in L \
                and of Iy in W) from the dynamic-touch literature; fitted by least squares in log space. \
                Calibrate with `heft fit` on your own participants to replace it.",
            "derivation": "heft::perception::prior::derive",
            "reference_material": DEFAULT_MATERIAL,
            "reference_handle_mm": [HANDLE_WIDTH_MM, HANDLE_LENGTH_MM],
            "lengths_mm": [LENGTHS_MM.0, LENGTHS_MM.1, LENGTHS_MM.2],
            "widths_mm": [WIDTHS_MM.0, WIDTHS_MM.1, WIDTHS_MM.2],
            "samples": s.len(),
            "fit_rms_relative_error": {"length": rms[0], "width": rms[1]},
            "fit_max_relative_error": {"length": worst[0], "width": worst[1]},
        }),
    })
}

/// The derived prior as pretty JSON, the content of the embedded file.
pub fn derive_json() -> Result<String> {
    let mut s = serde_json::to_string_pretty(&derive()?)
        .map_err(|e| crate::Error::Internal(format!("prior does not serialize: {e}")))?;
    s.push('\n');
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::perception::power::Power;

    #[test]
    fn embedded_prior_is_reproduced_by_its_derivation() {
        let derived = derive_json().unwrap();
        if std::env::var_os("UPDATE_GOLDEN").is_some() {
            let path = concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/templates/models/default-prior.json"
            );
            std::fs::write(path, &derived).unwrap();
            return;
        }
        let embedded: ModelFile = serde_json::from_str(EMBEDDED_PRIOR_JSON).unwrap();
        let fresh: ModelFile = serde_json::from_str(&derived).unwrap();
        let (a, b) = (
            Power::from_json(&embedded.parameters).unwrap(),
            Power::from_json(&fresh.parameters).unwrap(),
        );
        for (x, y) in [(a.length, b.length), (a.width, b.width)] {
            assert!((x.ln_intercept - y.ln_intercept).abs() < 1e-9);
            for k in 0..3 {
                assert!(
                    (x.exponents[k] - y.exponents[k]).abs() < 1e-9,
                    "{x:?} vs {y:?}"
                );
            }
        }
        assert_eq!(embedded.provenance["source"], "prior");
        assert!(embedded.is_prior);
    }

    #[test]
    fn prior_is_close_to_literature_cross_check() {
        // With these assumptions the fit lands near L ∝ Ix^(1/3) Iy^(-0.14) My^(0.08).
        let m = Power::from_json(&derive().unwrap().parameters).unwrap();
        assert_eq!(m.length.exponents[0], CUBE_ROOT_EXPONENT);
        assert_eq!(m.width.exponents[1], CUBE_ROOT_EXPONENT);
        assert!(
            (m.length.exponents[1] + 0.14).abs() < 0.04,
            "{:?}",
            m.length
        );
        assert!(
            (m.length.exponents[2] - 0.08).abs() < 0.04,
            "{:?}",
            m.length
        );
    }

    #[test]
    fn prior_perceives_reference_plates_near_true_size() {
        let m = Power::from_json(&derive().unwrap().parameters).unwrap();
        for s in samples().unwrap() {
            let p = m.predict(s.mass.features()).unwrap();
            assert!(
                (p.length_mm / s.size_mm[0] - 1.0).abs() < 0.1,
                "{:?} -> {p:?}",
                s.size_mm
            );
            assert!(
                (p.width_mm / s.size_mm[1] - 1.0).abs() < 0.1,
                "{:?} -> {p:?}",
                s.size_mm
            );
        }
    }
}
