//! The perceived lateral offset of a wielded object's centre of mass from
//! the handle axis (`+x`), the third output of a shape perception model for
//! asymmetric objects (Fujinawa et al. 2017, Sec. 7: "the distance of the
//! center of mass from the handle axis").
//!
//! Family `com-ratio`: `O = (M_x / M_y) · d(I_x, I_y, M_y)`. A plate's
//! centre of mass lies at `(M_x, M_y) / m`, so its lateral offset is exactly
//! `x_c = y_c · M_x / M_y`; the *distance law* `d` stands for the distance
//! `y_c` of the centre of mass along the axis, which the mass-free features
//! `(I_x, I_y, M_y)` give only through a law like the shape outputs'. `O` is
//! odd in `M_x` (a mirrored object is felt mirrored) and zero on the axis.
//! The distance law is one of the shape families' one-output forms
//! ([`DistanceLaw`]): `power` (`exp(c0) I_x^a I_y^b M_y^c`, the prior's),
//! `linear` or `quadratic`.
//!
//! The embedded prior ([`derive_prior`]) is fitted the way the true-size
//! prior is ([`super::prior`]): homogeneous reference plates of mdf-5.5 with
//! the 30 × 100 mm handle, their blade shifted sideways, **assumed** to be
//! felt with their centre of mass where it is; `ln y_c = c0 + a ln I_x +
//! b ln I_y + c ln M_y` by least squares. It is a prior, not a measurement.
//! It predicts no tilt of the principal axes (`I_xy`).
//!
//! Fitted to responses: [`super::offset_fit`].
//!
//! # Parameters (JSON)
//! `{"distance_family": "power", "ln_intercept", "ix_exponent",
//! "iy_exponent", "my_exponent"}` (`exp(ln_intercept)` in mm for features in
//! g·mm², g·mm², g·mm; a file without `distance_family` is `power`);
//! `{"distance_family": "linear", "intercept_mm", "ix_mm_per_g_mm2",
//! "iy_mm_per_g_mm2", "my_mm_per_g_mm"}`; `{"distance_family": "quadratic",
//! "standardization", "terms", "coefficients_mm"}` (the quadratic shape
//! family's ten terms of the standardized features).
//!
//! # Units
//! `offset_mm` in mm; gradients in mm per g·mm² (`I_x`, `I_y`) and per g·mm
//! (`M_y`, `M_x`).

use super::linear::LinearOutput;
use super::power::PowerOutput;
use super::prior::{HANDLE_LENGTH_MM, HANDLE_WIDTH_MM, LENGTHS_MM, WIDTHS_MM};
use super::quadratic;
use super::standardize::Standardizer;
use crate::error::{Error, Result};
use crate::geometry::polygon::rectangle_ring;
use crate::geometry::AreaMoments;
use crate::mass::MassProperties;
use crate::material::{Catalog, DEFAULT_MATERIAL};
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

/// The one family of offset models.
pub const FAMILY: &str = "com-ratio";

/// Lateral shifts of the reference plates' blades, as fractions of their
/// width: on the axis, a quarter and half a width to the side (the blade's
/// edge then on the axis, still joined to the handle).
pub const SHIFTS_OF_WIDTH: [f64; 3] = [0.0, 0.25, 0.5];

/// The `offset` object of a model file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OffsetFile {
    /// Always [`FAMILY`].
    pub family: String,
    /// The family's parameters.
    pub parameters: serde_json::Value,
    /// Where it comes from: free-form, with `source` and `description`.
    pub provenance: serde_json::Value,
}

/// A perceived offset and its gradient.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PerceivedOffset {
    /// Perceived lateral offset of the centre of mass, mm (`+x`).
    pub offset_mm: f64,
    /// `∂O/∂(I_x, I_y, M_y, M_x)`.
    pub gradient: [f64; 4],
}

/// The distance law `d` of [`ComRatio`]: the felt distance of the centre of
/// mass along the handle axis, mm, from `[I_x, I_y, M_y]`; one output of a
/// shape family.
#[derive(Debug, Clone, PartialEq)]
pub enum DistanceLaw {
    /// `exp(ln_intercept) · I_x^a · I_y^b · M_y^c`.
    Power(PowerOutput),
    /// `intercept_mm + coef · [I_x, I_y, M_y]`.
    Linear(LinearOutput),
    /// The quadratic family's ten terms of the standardized features.
    Quadratic {
        /// Feature standardization.
        standardization: Standardizer,
        /// Coefficients of the quadratic family's ten terms (1, the three
        /// standardized features, their squares and products), mm.
        coefficients_mm: [f64; 10],
    },
}

/// The distance laws' names, as `distance_family` spells them.
pub const DISTANCE_FAMILIES: [&str; 3] = ["power", "linear", "quadratic"];

impl DistanceLaw {
    /// Its `distance_family`.
    pub fn family(&self) -> &'static str {
        match self {
            DistanceLaw::Power(_) => DISTANCE_FAMILIES[0],
            DistanceLaw::Linear(_) => DISTANCE_FAMILIES[1],
            DistanceLaw::Quadratic { .. } => DISTANCE_FAMILIES[2],
        }
    }

    /// The law times `k` (a fitted scale of it).
    pub fn scaled(&self, k: f64) -> DistanceLaw {
        match self.clone() {
            DistanceLaw::Power(p) => DistanceLaw::Power(PowerOutput {
                ln_intercept: p.ln_intercept + k.ln(),
                ..p
            }),
            DistanceLaw::Linear(l) => DistanceLaw::Linear(LinearOutput {
                intercept_mm: k * l.intercept_mm,
                coef: l.coef.map(|c| k * c),
            }),
            DistanceLaw::Quadratic {
                standardization,
                coefficients_mm,
            } => DistanceLaw::Quadratic {
                standardization,
                coefficients_mm: coefficients_mm.map(|c| k * c),
            },
        }
    }

    /// `d` and `∂d/∂[I_x, I_y, M_y]` (power: the features must be positive).
    pub fn eval(&self, f: [f64; 3]) -> (f64, [f64; 3]) {
        match self {
            DistanceLaw::Power(p) => p.eval(f),
            DistanceLaw::Linear(l) => (l.eval(f), l.coef),
            DistanceLaw::Quadratic {
                standardization,
                coefficients_mm,
            } => quadratic::eval(standardization, coefficients_mm, f),
        }
    }

    fn from_json(v: &serde_json::Value) -> std::result::Result<Self, String> {
        let p = "parameters";
        let family = match v.get("distance_family") {
            None => "power",
            Some(f) => f.as_str().ok_or(format!(
                "{p}.distance_family is not a string (expected one of {})",
                DISTANCE_FAMILIES.join(", ")
            ))?,
        };
        match family {
            "power" => Ok(DistanceLaw::Power(PowerOutput::read(v, p)?)),
            "linear" => Ok(DistanceLaw::Linear(LinearOutput::read(v, p)?)),
            "quadratic" => Ok(DistanceLaw::Quadratic {
                standardization: Standardizer::from_json(v).map_err(|e| format!("{p}.{e}"))?,
                coefficients_mm: quadratic::coefficients(v, "").map_err(|e| format!("{p}.{e}"))?,
            }),
            other => Err(format!(
                "{p}.distance_family is '{other}', expected one of {}",
                DISTANCE_FAMILIES.join(", ")
            )),
        }
    }

    fn to_json(&self) -> serde_json::Value {
        let mut v = match self {
            DistanceLaw::Power(p) => p.to_json(),
            DistanceLaw::Linear(l) => l.to_json(),
            DistanceLaw::Quadratic {
                standardization,
                coefficients_mm,
            } => serde_json::json!({
                "standardization": standardization.to_json(),
                "terms": quadratic::TERMS,
                "coefficients_mm": coefficients_mm,
            }),
        };
        v["distance_family"] = self.family().into();
        v
    }
}

/// The `com-ratio` model: `O = (M_x / M_y) · d`.
#[derive(Debug, Clone, PartialEq)]
pub struct ComRatio {
    /// The centre of mass's felt distance along the axis.
    pub distance: DistanceLaw,
}

impl ComRatio {
    /// Reads an `offset` object; the error names the field below `offset`.
    pub fn from_file(file: &OffsetFile) -> std::result::Result<Self, String> {
        if file.family != FAMILY {
            return Err(format!("family is '{}', expected '{FAMILY}'", file.family));
        }
        for key in ["source", "description"] {
            if file.provenance.get(key).and_then(|v| v.as_str()).is_none() {
                return Err(format!(
                    "provenance.{key} is missing (a string is expected)"
                ));
            }
        }
        let m = ComRatio {
            distance: DistanceLaw::from_json(&file.parameters)?,
        };
        let domain =
            super::domain_of(&file.provenance).map_err(|e| format!("provenance.domain: {e}"))?;
        m.check_within(domain)?;
        Ok(m)
    }

    /// Refuses a law that, at a reference plate within `domain` (all of
    /// them without one, [`check_points`]), gives no length: an overflow or
    /// a centre of mass behind the handle, parameters no fit of plates or
    /// people gives.
    pub(crate) fn check_within(
        &self,
        domain: Option<[[f64; 2]; 3]>,
    ) -> std::result::Result<(), String> {
        for (f, what) in check_points(domain).map_err(|e| e.to_string())? {
            let d = self.distance.eval(f).0;
            if !(d.is_finite() && d > 0.0 && d <= super::MAX_PREDICTED_MM) {
                return Err(format!(
                    "parameters give a centre of mass {d:.4e} mm along the axis for {what}; expected a positive distance of at most {} mm",
                    super::MAX_PREDICTED_MM
                ));
            }
        }
        Ok(())
    }

    /// The `parameters` object.
    pub fn parameters(&self) -> serde_json::Value {
        self.distance.to_json()
    }

    /// The centre of mass's felt distance along the axis `d`, mm.
    pub fn distance_mm(&self, p: &MassProperties) -> f64 {
        self.distance.eval(p.features()).0
    }

    /// The perceived offset of mass properties `p`; a domain error where
    /// `I_x`, `I_y` or `M_y` is not positive.
    pub fn predict(&self, p: &MassProperties) -> Result<PerceivedOffset> {
        let f = p.features();
        if !(f.iter().all(|&x| x.is_finite() && x > 0.0) && p.mx_g_mm.is_finite()) {
            return Err(Error::ModelDomain {
                model: FAMILY.into(),
                message: format!(
                    "the offset needs I_x, I_y, M_y > 0 and a finite M_x, got I_x = {:.4e} g·mm², I_y = {:.4e} g·mm², M_y = {:.4e} g·mm, M_x = {:.4e} g·mm",
                    f[0], f[1], f[2], p.mx_g_mm
                ),
            });
        }
        let (d, dd) = self.distance.eval(f);
        if !(d.is_finite() && d > 0.0) {
            return Err(Error::ModelDomain {
                model: format!("{FAMILY} ({})", self.distance.family()),
                message: format!(
                    "its {} law puts the centre of mass {d:.4e} mm along the axis at I_x = {:.4e} g·mm², I_y = {:.4e} g·mm², M_y = {:.4e} g·mm (behind the handle: far outside the controllers it was fitted to)",
                    self.distance.family(), f[0], f[1], f[2]
                ),
            });
        }
        let ratio = p.mx_g_mm / f[2];
        let o = ratio * d;
        Ok(PerceivedOffset {
            offset_mm: o,
            gradient: [
                ratio * dd[0],
                ratio * dd[1],
                ratio * dd[2] - o / f[2],
                d / f[2],
            ],
        })
    }
}

/// Where an offset law is checked: the reference plates ([`samples`])
/// whose features lie in `domain` (the off-axis controllers' box, widened
/// by [`super::DOMAIN_SLACK`]), else all of them. Plates, not the box's
/// corners: an offset is only ever asked of a plate, and a corner such as
/// the largest `I_x` with the smallest `M_y` is none.
fn check_points(domain: Option<[[f64; 2]; 3]>) -> Result<Vec<([f64; 3], String)>> {
    let slack = super::DOMAIN_SLACK;
    let inside = |f: &[f64; 3]| match domain {
        None => true,
        Some(d) => {
            (0..3).all(|k| f[k] >= d[k][0] * (1.0 - slack) && f[k] <= d[k][1] * (1.0 + slack))
        }
    };
    Ok(samples()?
        .into_iter()
        .map(|s| (s.mass.features(), s))
        .filter(|(f, _)| inside(f))
        .map(|(f, s)| {
            let shift = if s.shift_mm > 0.0 {
                format!(", blade {:.0} mm to +x", s.shift_mm)
            } else {
                String::new()
            };
            (
                f,
                format!(
                    "a {} × {} mm reference plate{shift}",
                    s.size_mm[0], s.size_mm[1]
                ),
            )
        })
        .collect())
}

/// One reference plate of the prior: its true size, shift and mass properties.
#[derive(Debug, Clone, Copy)]
pub struct Sample {
    /// `(length_mm, width_mm)` of the plate from the handle centre.
    pub size_mm: [f64; 2],
    /// Lateral shift of the blade's centre line, mm.
    pub shift_mm: f64,
    /// Mass properties of the plate.
    pub mass: MassProperties,
}

/// The reference plates: every size of the true-size prior's grid with its
/// blade (`50 ≤ y ≤ L`) shifted by each of [`SHIFTS_OF_WIDTH`] of its width
/// to `+x`, joined to the handle rectangle below it.
pub fn samples() -> Result<Vec<Sample>> {
    let mat = Catalog::builtin().material(DEFAULT_MATERIAL)?.clone();
    let steps = |(lo, hi, step): (f64, f64, f64)| {
        let n = crate::num::to_usize(((hi - lo) / step).round());
        (0..=n).map(move |i| lo + step * i as f64)
    };
    let (hw, hl) = (HANDLE_WIDTH_MM / 2.0, HANDLE_LENGTH_MM / 2.0);
    let handle = AreaMoments::of_ring(&rectangle_ring(-hw, -hl, hw, hl));
    let mut out = Vec::new();
    for l in steps(LENGTHS_MM) {
        for w in steps(WIDTHS_MM) {
            for k in SHIFTS_OF_WIDTH {
                let d = k * w;
                let blade = AreaMoments::of_ring(&rectangle_ring(d - w / 2.0, hl, d + w / 2.0, l));
                out.push(Sample {
                    size_mm: [l, w],
                    shift_mm: d,
                    mass: MassProperties::plate(&(handle + blade), &mat),
                });
            }
        }
    }
    Ok(out)
}

/// Fits the prior: `ln(M_y / m) = c0 + a ln I_x + b ln I_y + c ln M_y` over
/// [`samples`]; returns the model and its relative errors in the offset of
/// the shifted plates (the plates on the axis have none), RMS and largest.
pub fn fit_prior() -> Result<(ComRatio, [f64; 2])> {
    let s = samples()?;
    let n = s.len();
    let x = DMatrix::from_fn(n, 4, |i, j| {
        if j == 0 {
            1.0
        } else {
            s[i].mass.features()[j - 1].ln()
        }
    });
    let y = DVector::from_fn(n, |i, _| (s[i].mass.my_g_mm / s[i].mass.mass_g).ln());
    let beta = super::fit::lstsq(&x, &y)?;
    let model = ComRatio {
        distance: DistanceLaw::Power(PowerOutput {
            ln_intercept: beta[0],
            exponents: [beta[1], beta[2], beta[3]],
        }),
    };
    let (mut sq, mut worst, mut count) = (0.0, 0.0f64, 0usize);
    for sample in s.iter().filter(|s| s.shift_mm > 0.0) {
        let truth = sample.mass.mx_g_mm / sample.mass.mass_g;
        let rel = (model.predict(&sample.mass)?.offset_mm - truth) / truth;
        sq += rel * rel;
        worst = worst.max(rel.abs());
        count += 1;
    }
    Ok((model, [(sq / count.max(1) as f64).sqrt(), worst]))
}

/// The prior's `offset` object of a model file.
pub fn derive_prior() -> Result<OffsetFile> {
    let (model, [rms, worst]) = fit_prior()?;
    Ok(OffsetFile {
        family: FAMILY.into(),
        parameters: model.parameters(),
        provenance: serde_json::json!({
            "source": "prior",
            "description": "A PRIOR, not a measurement on people: homogeneous mdf-5.5 plates with a 30 x 100 mm \
                handle and their blade shifted sideways assumed to be felt with their centre of mass where it is; \
                offset = (Mx / My) times a power law of (Ix, Iy, My) for the centre of mass's distance along the \
                axis, fitted by least squares in log space. It predicts no tilt of the principal axes.",
            "derivation": "heft::perception::offset::derive_prior",
            "shifts_of_width": SHIFTS_OF_WIDTH,
            "fit_rms_relative_error": rms,
            "fit_max_relative_error": worst,
        }),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gradient_matches_finite_differences() {
        let p = MassProperties {
            mass_g: 100.0,
            ix_g_mm2: 4e6,
            iy_g_mm2: 6e5,
            my_g_mm: 1.5e4,
            mx_g_mm: 900.0,
            ixy_g_mm2: 0.0,
        };
        for distance in laws() {
            check_gradient(&ComRatio { distance }, p);
        }
    }

    /// One law of each distance family.
    fn laws() -> [DistanceLaw; 3] {
        [
            DistanceLaw::Power(PowerOutput {
                ln_intercept: 0.4,
                exponents: [0.6, -0.1, -0.15],
            }),
            DistanceLaw::Linear(LinearOutput {
                intercept_mm: 40.0,
                coef: [2e-5, 1e-5, 4e-3],
            }),
            DistanceLaw::Quadratic {
                standardization: Standardizer {
                    mean: [3e6, 4e5, 1.5e4],
                    std: [1e6, 1e5, 4e3],
                },
                coefficients_mm: [150.0, 20.0, 5.0, 8.0, 0.01, 0.02, 0.01, 0.0, 0.0, 0.01],
            },
        ]
    }

    fn check_gradient(m: &ComRatio, p: MassProperties) {
        let g = m.predict(&p).unwrap().gradient;
        let fields: [fn(&mut MassProperties) -> &mut f64; 4] = [
            |p| &mut p.ix_g_mm2,
            |p| &mut p.iy_g_mm2,
            |p| &mut p.my_g_mm,
            |p| &mut p.mx_g_mm,
        ];
        for (k, field) in fields.iter().enumerate() {
            let (mut hi, mut lo) = (p, p);
            let h = *field(&mut hi) * 1e-6;
            *field(&mut hi) += h;
            *field(&mut lo) -= h;
            let fd =
                (m.predict(&hi).unwrap().offset_mm - m.predict(&lo).unwrap().offset_mm) / (2.0 * h);
            assert!(
                (fd - g[k]).abs() <= 1e-6 * fd.abs().max(1e-9),
                "{} {k}: {fd} vs {}",
                m.distance.family(),
                g[k]
            );
        }
    }

    #[test]
    fn every_distance_law_reads_back_what_it_writes() {
        for distance in laws() {
            let m = ComRatio { distance };
            let file = OffsetFile {
                family: FAMILY.into(),
                parameters: m.parameters(),
                provenance: serde_json::json!({"source": "test", "description": "a law"}),
            };
            assert_eq!(ComRatio::from_file(&file).unwrap(), m);
            let k = m.distance.scaled(1.5);
            let p = samples().unwrap()[7].mass;
            let (a, b) = (k.eval(p.features()).0, m.distance.eval(p.features()).0);
            assert!((a / b - 1.5).abs() < 1e-12, "{a} {b}");
        }
    }

    #[test]
    fn the_prior_feels_a_homogeneous_plates_centre_of_mass_where_it_is() {
        let (m, [rms, worst]) = fit_prior().unwrap();
        // Largest at the 150 × 60 mm plates, whose handle outweighs the blade.
        assert!(rms < 0.03 && worst < 0.3, "rms {rms}, worst {worst}");
        // Mirrored plates are felt mirrored; a plate on the axis has none.
        for s in samples().unwrap() {
            let o = m.predict(&s.mass).unwrap().offset_mm;
            let mirrored = MassProperties {
                mx_g_mm: -s.mass.mx_g_mm,
                ..s.mass
            };
            assert_eq!(m.predict(&mirrored).unwrap().offset_mm, -o);
            if s.shift_mm == 0.0 {
                assert!(o.abs() < 1e-9, "{o}");
            }
        }
    }

    #[test]
    fn bad_offset_objects_name_the_field() {
        let mut file = derive_prior().unwrap();
        assert!(ComRatio::from_file(&file).is_ok());
        // A file written before the distance families is a power law.
        let mut legacy = file.clone();
        legacy
            .parameters
            .as_object_mut()
            .unwrap()
            .remove("distance_family");
        assert_eq!(
            ComRatio::from_file(&legacy).unwrap(),
            ComRatio::from_file(&file).unwrap()
        );
        file.parameters["ix_exponent"] = serde_json::json!(40.0);
        let e = ComRatio::from_file(&file).unwrap_err();
        assert!(e.contains("reference plate"), "{e}");
        file.parameters["ix_exponent"] = serde_json::json!("a");
        let e = ComRatio::from_file(&file).unwrap_err();
        assert!(e.contains("parameters.ix_exponent"), "{e}");
        file.parameters["distance_family"] = serde_json::json!("cubic");
        let e = ComRatio::from_file(&file).unwrap_err();
        assert!(e.contains("parameters.distance_family is 'cubic'"), "{e}");
        file.family = "tilt".into();
        assert!(ComRatio::from_file(&file).unwrap_err().contains("family"));
        let mut file = derive_prior().unwrap();
        file.provenance = serde_json::json!({"source": "prior"});
        assert!(ComRatio::from_file(&file)
            .unwrap_err()
            .contains("provenance.description"));
    }

    #[test]
    fn a_law_is_checked_where_its_data_lies_and_refused_behind_the_handle() {
        // Positive for small plates, negative for the largest: refused over
        // all reference plates, accepted over a domain of small ones, and
        // a prediction behind the handle is a domain error.
        let m = ComRatio {
            distance: DistanceLaw::Linear(LinearOutput {
                intercept_mm: 200.0,
                coef: [-1e-5, 0.0, 0.0],
            }),
        };
        let small = samples().unwrap()[0].mass;
        let mut file = OffsetFile {
            family: FAMILY.into(),
            parameters: m.parameters(),
            provenance: serde_json::json!({"source": "test", "description": "a law"}),
        };
        let e = ComRatio::from_file(&file).unwrap_err();
        assert!(e.contains("reference plate"), "{e}");
        let f = small.features();
        file.provenance["domain"] = serde_json::json!({
            "ix_g_mm2": [f[0], f[0]], "iy_g_mm2": [f[1], f[1]], "my_g_mm": [f[2], f[2]],
        });
        assert_eq!(ComRatio::from_file(&file).unwrap(), m);
        assert!(m.predict(&small).is_ok());
        let far = MassProperties {
            ix_g_mm2: 1e8,
            mx_g_mm: 100.0,
            ..small
        };
        let e = m.predict(&far).unwrap_err();
        assert!(matches!(e, Error::ModelDomain { .. }), "{e:?}");
        assert!(e.to_string().contains("behind the handle"), "{e}");
    }

    #[test]
    fn a_plate_behind_the_handle_is_outside_the_domain() {
        let (m, _) = fit_prior().unwrap();
        let p = MassProperties {
            my_g_mm: -5.0,
            ..samples().unwrap()[0].mass
        };
        assert!(matches!(m.predict(&p), Err(Error::ModelDomain { .. })));
    }
}
