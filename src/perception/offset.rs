//! The perceived lateral offset of a wielded object's centre of mass from
//! the handle axis (`+x`), the third output of a shape perception model for
//! asymmetric objects (Fujinawa et al. 2017, Sec. 7: "the distance of the
//! center of mass from the handle axis").
//!
//! Family `com-ratio`: `O = (M_x / M_y) · exp(c0) · I_x^a · I_y^b · M_y^c`.
//! A plate's centre of mass lies at `(M_x, M_y) / m`, so its lateral offset
//! is exactly `x_c = y_c · M_x / M_y`; the power law stands for the distance
//! `y_c` of the centre of mass along the axis, which the mass-free features
//! `(I_x, I_y, M_y)` give only through a law like the shape outputs'. `O` is
//! odd in `M_x` (a mirrored object is felt mirrored) and zero on the axis.
//!
//! The embedded prior ([`derive_prior`]) is fitted the way the true-size
//! prior is ([`super::prior`]): homogeneous reference plates of mdf-5.5 with
//! the 30 × 100 mm handle, their blade shifted sideways, **assumed** to be
//! felt with their centre of mass where it is; `ln y_c = c0 + a ln I_x +
//! b ln I_y + c ln M_y` by least squares. It is a prior, not a measurement.
//! It predicts no tilt of the principal axes (`I_xy`).
//!
//! Fitted to responses ([`fit_to`]): the prior's exponents are held and its
//! scale `exp(c0)` is fitted by least squares, `k = Σ o_i p_i / Σ p_i²` over
//! the trials' felt offsets `o_i` and the prior's predictions `p_i`, with a
//! leave-one-controller-out error. Four exponents from the few off-axis
//! controllers of a kit would follow its noise; one scale does not.
//!
//! # Parameters (JSON)
//! `{"ln_intercept", "ix_exponent", "iy_exponent", "my_exponent"}`;
//! `exp(ln_intercept)` is in mm for features in g·mm², g·mm², g·mm.
//!
//! # Units
//! `offset_mm` in mm; gradients in mm per g·mm² (`I_x`, `I_y`) and per g·mm
//! (`M_y`, `M_x`).

use super::number;
use super::prior::{HANDLE_LENGTH_MM, HANDLE_WIDTH_MM, LENGTHS_MM, WIDTHS_MM};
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

/// The `com-ratio` model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ComRatio {
    /// `c0`, natural log of mm.
    pub ln_intercept: f64,
    /// Exponents of `[I_x, I_y, M_y]` in the centre of mass's distance.
    pub exponents: [f64; 3],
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
        let v = &file.parameters;
        let m = ComRatio {
            ln_intercept: number(v, "parameters", "ln_intercept")?,
            exponents: [
                number(v, "parameters", "ix_exponent")?,
                number(v, "parameters", "iy_exponent")?,
                number(v, "parameters", "my_exponent")?,
            ],
        };
        // The distance it gives a reference plate must be a length, not an
        // overflow: exponents no fit of plates gives.
        for s in samples().map_err(|e| e.to_string())? {
            let d = m.distance_mm(&s.mass);
            if !(d.is_finite() && d > 0.0 && d <= super::MAX_PREDICTED_MM) {
                return Err(format!(
                    "parameters give a centre of mass {d:.4e} mm along the axis for a {} × {} mm reference plate; expected a positive distance of at most {} mm",
                    s.size_mm[0],
                    s.size_mm[1],
                    super::MAX_PREDICTED_MM
                ));
            }
        }
        Ok(m)
    }

    /// The `parameters` object.
    pub fn parameters(&self) -> serde_json::Value {
        serde_json::json!({
            "ln_intercept": self.ln_intercept,
            "ix_exponent": self.exponents[0],
            "iy_exponent": self.exponents[1],
            "my_exponent": self.exponents[2],
        })
    }

    /// `exp(c0) I_x^a I_y^b M_y^c`, mm (the features must be positive).
    fn distance_mm(&self, p: &MassProperties) -> f64 {
        let f = p.features();
        (self.ln_intercept
            + self
                .exponents
                .iter()
                .zip(f)
                .map(|(e, x)| e * x.ln())
                .sum::<f64>())
        .exp()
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
        let d = self.distance_mm(p);
        let ratio = p.mx_g_mm / f[2];
        let o = ratio * d;
        let [a, b, c] = self.exponents;
        Ok(PerceivedOffset {
            offset_mm: o,
            gradient: [o * a / f[0], o * b / f[1], o * (c - 1.0) / f[2], d / f[2]],
        })
    }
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
        ln_intercept: beta[0],
        exponents: [beta[1], beta[2], beta[3]],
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

/// Fewest controllers off the handle axis an offset fit takes.
pub const MIN_OFF_AXIS_CONTROLLERS: usize = 3;

/// The offset output fitted to the data's felt offsets ([`fit_to`]'s
/// method); `None` when the data has no `offset_mm` column.
pub fn fit_to(d: &super::data::Dataset) -> Result<Option<OffsetFile>> {
    let prior = prior()?;
    let rows: Vec<(&str, f64, f64)> = d
        .trials
        .iter()
        .filter_map(|t| {
            let o = t.offset?;
            let p = MassProperties {
                ix_g_mm2: t.features[0],
                iy_g_mm2: t.features[1],
                my_g_mm: t.features[2],
                mx_g_mm: o.mx_g_mm,
                ..Default::default()
            };
            Some((t.controller.as_str(), o.offset_mm, p))
        })
        .map(|(c, o, p)| Ok((c, o, prior.predict(&p)?.offset_mm)))
        .collect::<Result<_>>()?;
    if rows.is_empty() {
        return Ok(None);
    }
    let off_axis: std::collections::BTreeSet<&str> = rows
        .iter()
        .filter(|r| r.2.abs() > 1e-6)
        .map(|r| r.0)
        .collect();
    if off_axis.len() < MIN_OFF_AXIS_CONTROLLERS {
        return Err(Error::bad_file(
            &d.source,
            format!(
                "the offset_mm column needs controllers whose centre of mass is off the handle axis: {} of them, at least {MIN_OFF_AXIS_CONTROLLERS} (an asymmetric kit has them)",
                off_axis.len()
            ),
        ));
    }
    let scale = |skip: Option<&str>| {
        let (num, den) = rows
            .iter()
            .filter(|r| Some(r.0) != skip)
            .fold((0.0, 0.0), |(n, m), r| (n + r.1 * r.2, m + r.2 * r.2));
        num / den
    };
    let k = scale(None);
    if !(k.is_finite() && k > 0.0) {
        return Err(Error::bad_file(
            &d.source,
            format!("the felt offsets do not follow the controllers' centres of mass (least-squares scale {k:.3} of the prior's, expected positive): check the sign of offset_mm (+x is the side M_x points to)"),
        ));
    }
    let rmse = |k_of: &dyn Fn(&str) -> f64| {
        let se: f64 = rows.iter().map(|r| (r.1 - k_of(r.0) * r.2).powi(2)).sum();
        (se / rows.len() as f64).sqrt()
    };
    let training = rmse(&|_| k);
    let folds: std::collections::BTreeMap<&str, f64> =
        off_axis.iter().map(|&c| (c, scale(Some(c)))).collect();
    let loo = rmse(&|c| folds.get(c).copied().unwrap_or(k));
    let fitted = ComRatio {
        ln_intercept: prior.ln_intercept + k.ln(),
        ..prior
    };
    Ok(Some(OffsetFile {
        family: FAMILY.into(),
        parameters: fitted.parameters(),
        provenance: serde_json::json!({
            "source": if d.synthetic { "fit to SYNTHETIC data" } else { "fit" },
            "description": format!(
                "the prior's offset scaled by {k:.4}, fitted by least squares to {} felt offsets of {} controllers off the axis; exponents held at the prior's",
                rows.len(), off_axis.len()
            ),
            "scale_of_prior": k,
            "exponents": "held at the prior's (heft::perception::offset::derive_prior)",
            "trials": rows.len(),
            "controllers_off_axis": off_axis.len(),
            "training_rmse_offset_mm": training,
            "loo_rmse_offset_mm": loo,
        }),
    }))
}

/// The offset prior ([`fit_prior`]'s model).
fn prior() -> Result<ComRatio> {
    Ok(fit_prior()?.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gradient_matches_finite_differences() {
        let m = ComRatio {
            ln_intercept: 0.4,
            exponents: [0.6, -0.1, -0.15],
        };
        let p = MassProperties {
            mass_g: 100.0,
            ix_g_mm2: 4e6,
            iy_g_mm2: 6e5,
            my_g_mm: 1.5e4,
            mx_g_mm: 900.0,
            ixy_g_mm2: 0.0,
        };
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
                "{k}: {fd} vs {}",
                g[k]
            );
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
        file.parameters["ix_exponent"] = serde_json::json!(40.0);
        let e = ComRatio::from_file(&file).unwrap_err();
        assert!(e.contains("reference plate"), "{e}");
        file.parameters["ix_exponent"] = serde_json::json!("a");
        let e = ComRatio::from_file(&file).unwrap_err();
        assert!(e.contains("parameters.ix_exponent"), "{e}");
        file.family = "tilt".into();
        assert!(ComRatio::from_file(&file).unwrap_err().contains("family"));
        let mut file = derive_prior().unwrap();
        file.provenance = serde_json::json!({"source": "prior"});
        assert!(ComRatio::from_file(&file)
            .unwrap_err()
            .contains("provenance.description"));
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
