//! The catalogue of plate materials and weights: the built-ins of
//! `templates/materials.toml` and `templates/weights.toml`, a user's TOML
//! file over them, and the ranges every entry is checked against (each
//! message names its field).
//!
//! # Units
//! mm, g/cm³, MPa.

use super::*;
use crate::error::{Error, Result};
use serde::Deserialize;
use std::path::Path;

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct CatalogFile {
    #[serde(default)]
    material: Vec<Material>,
    #[serde(default)]
    weight: Vec<Weight>,
}

/// Materials and weights known to a run.
#[derive(Debug, Clone)]
pub struct Catalog {
    /// Plate materials, built-ins first.
    pub materials: Vec<Material>,
    /// Weights, built-ins first.
    pub weights: Vec<Weight>,
}

impl Catalog {
    /// The built-in catalogue.
    #[expect(
        clippy::expect_used,
        reason = "the embedded catalogue is parsed by a unit test"
    )]
    pub fn builtin() -> Self {
        let materials: CatalogFile = toml::from_str(BUILTIN_MATERIALS_TOML)
            .expect("templates/materials.toml is valid (tested)");
        let weights: CatalogFile =
            toml::from_str(BUILTIN_WEIGHTS_TOML).expect("templates/weights.toml is valid (tested)");
        Catalog {
            materials: materials.material,
            weights: weights.weight,
        }
    }

    /// The built-ins plus the entries of a user TOML file, which replace
    /// built-ins of the same name.
    pub fn with_user_file(path: &Path) -> Result<Self> {
        let text = crate::io::read_user_file(path, MAX_FILE_BYTES)?;
        let mut cat = Self::builtin();
        cat.merge_toml(&text, path)?;
        Ok(cat)
    }

    pub(crate) fn merge_toml(&mut self, text: &str, path: &Path) -> Result<()> {
        let file: CatalogFile =
            toml::from_str(text).map_err(|e| Error::bad_file(path, e.to_string()))?;
        for (i, m) in file.material.iter().enumerate() {
            validate_material(m).map_err(|msg| {
                Error::bad_file(path, format!("material[{i}] '{}': {msg}", m.name))
            })?;
        }
        for (i, w) in file.weight.iter().enumerate() {
            validate_weight(w)
                .map_err(|msg| Error::bad_file(path, format!("weight[{i}] '{}': {msg}", w.name)))?;
        }
        for m in file.material {
            self.materials.retain(|x| x.name != m.name);
            self.materials.push(m);
        }
        for w in file.weight {
            self.weights.retain(|x| x.name != w.name);
            self.weights.push(w);
        }
        Ok(())
    }

    /// The material called `name`.
    pub fn material(&self, name: &str) -> Result<&Material> {
        self.materials
            .iter()
            .find(|m| m.name == name)
            .ok_or_else(|| Error::UnknownName {
                kind: "material",
                name: name.to_owned(),
                known: self
                    .materials
                    .iter()
                    .map(|m| m.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", "),
            })
    }

    /// The material called `material` as a plate holding balls of the
    /// weight called `weight` by `fit` ([`Material::with_fit`],
    /// [`Material::for_weight`]), and that weight.
    pub fn plate(&self, material: &str, weight: &str, fit: Fit) -> Result<(Material, Weight)> {
        let w = self.weight(weight)?.clone();
        let m = self.material(material)?;
        m.holds(&w).map_err(|m| Error::invalid(Field::Weight, m))?;
        let m = m.with_fit(fit).map_err(|m| Error::invalid(Field::Fit, m))?;
        Ok((m.for_weight(&w), w))
    }

    /// The weight called `name`.
    pub fn weight(&self, name: &str) -> Result<&Weight> {
        self.weights
            .iter()
            .find(|w| w.name == name)
            .ok_or_else(|| Error::UnknownName {
                kind: "weight",
                name: name.to_owned(),
                known: self
                    .weights
                    .iter()
                    .map(|w| w.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", "),
            })
    }
}

/// Thinnest plate accepted, mm.
pub const MIN_THICKNESS_MM: f64 = 0.5;
/// Thickest plate accepted, mm.
pub const MAX_THICKNESS_MM: f64 = 100.0;
/// Lightest material accepted (rigid foams are about 0.03), g/cm³.
pub const MIN_DENSITY_G_PER_CM3: f64 = 0.01;
/// Densest material accepted (above tungsten's 19.3), g/cm³.
pub const MAX_DENSITY_G_PER_CM3: f64 = 25.0;
/// Smallest ball accepted, mm.
pub const MIN_BALL_DIAMETER_MM: f64 = 1.0;

fn in_range(field: &str, v: f64, lo: f64, hi: f64, unit: &str) -> std::result::Result<(), String> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        Err(format!(
            "{field} = {} {unit}, expected {lo} to {hi}",
            crate::parse::show(v)
        ))
    }
}

pub(crate) fn validate_material(m: &Material) -> std::result::Result<(), String> {
    if m.name.trim().is_empty() {
        return Err("name is empty".into());
    }
    in_range(
        "thickness_mm",
        m.thickness_mm,
        MIN_THICKNESS_MM,
        MAX_THICKNESS_MM,
        "mm",
    )?;
    in_range(
        "density_g_per_cm3",
        m.density_g_per_cm3,
        MIN_DENSITY_G_PER_CM3,
        MAX_DENSITY_G_PER_CM3,
        "g/cm³",
    )?;
    in_range("socket_clearance_mm", m.socket_clearance_mm, 0.0, 2.0, "mm")?;
    if let Some(c) = m.press_fit_clearance_mm {
        in_range("press_fit_clearance_mm", c, -0.5, 0.5, "mm")?;
    }
    if let Some(k) = &m.mechanics {
        in_range(
            "mechanics.youngs_modulus_mpa",
            k.youngs_modulus_mpa,
            MIN_YOUNGS_MODULUS_MPA,
            MAX_YOUNGS_MODULUS_MPA,
            "MPa",
        )?;
        in_range(
            "mechanics.bending_strength_mpa",
            k.bending_strength_mpa,
            MIN_BENDING_STRENGTH_MPA,
            MAX_BENDING_STRENGTH_MPA,
            "MPa",
        )?;
        in_range("mechanics.poisson_ratio", k.poisson_ratio, 0.0, 0.49, "")?;
    }
    if let Some(p) = &m.print {
        in_range("print.shell_mm", p.shell_mm, 0.4, 10.0, "mm")?;
        in_range("print.layer_height_mm", p.layer_height_mm, 0.04, 1.0, "mm")?;
        in_range(
            "print.first_layer_height_mm",
            p.first_layer_height_mm,
            0.04,
            1.0,
            "mm",
        )?;
        if let Some(h) = p.headroom_mm {
            in_range("print.headroom_mm", h, 0.0, 5.0, "mm")?;
        }
    }
    Ok(())
}

pub(crate) fn validate_weight(w: &Weight) -> std::result::Result<(), String> {
    if w.name.trim().is_empty() {
        return Err("name is empty".into());
    }
    let most = crate::limits::CELL_SIZE_MM[1] - 2.0 * MIN_CELL_ROOM_MM;
    match w.shape {
        WeightShape::Ball {
            diameter_mm,
            density_g_per_cm3,
        } => {
            in_range("diameter_mm", diameter_mm, MIN_BALL_DIAMETER_MM, most, "mm")?;
            in_range(
                "density_g_per_cm3",
                density_g_per_cm3,
                MIN_DENSITY_G_PER_CM3,
                MAX_DENSITY_G_PER_CM3,
                "g/cm³",
            )?;
        }
        WeightShape::HexNut(n) => validate_nut(w, &n, most)?,
        WeightShape::Shot(f) => validate_shot(w, &f, most)?,
    }
    let cell = w.cell_size_mm();
    in_range(
        "cell_size_mm",
        cell,
        w.least_cell_mm(),
        crate::limits::CELL_SIZE_MM[1],
        "mm (the weight and a web must fit its cell)",
    )
}

/// A hex nut's ranges: its size within a cell, its hole within its flats,
/// its mass a metal's over its volume.
fn validate_nut(w: &Weight, n: &HexNut, most: f64) -> std::result::Result<(), String> {
    in_range(
        "across_flats_mm",
        n.across_flats_mm,
        MIN_BALL_DIAMETER_MM,
        most * 3f64.sqrt() / 2.0,
        "mm",
    )?;
    in_range(
        "thickness_mm",
        n.thickness_mm,
        MIN_BALL_DIAMETER_MM / 2.0,
        most,
        "mm",
    )?;
    in_range(
        "hole_mm",
        n.hole_mm,
        0.0,
        0.9 * n.across_flats_mm,
        "mm (at most 0.9 of the width across flats)",
    )?;
    let rho = w.density_g_per_cm3();
    if !(n.mass_g.is_finite() && (MIN_DENSITY_G_PER_CM3..=MAX_DENSITY_G_PER_CM3).contains(&rho)) {
        return Err(format!(
                "mass_g = {} g is {} g/cm³ over the nut's volume, expected {MIN_DENSITY_G_PER_CM3} to {MAX_DENSITY_G_PER_CM3}",
                crate::parse::show(n.mass_g),
                crate::parse::show(rho)
            ));
    }
    Ok(())
}

/// A shot fill's ranges: its cavity within a cell, at least two pellets
/// across, a packing of spheres, a weighed mass at most the solid metal's.
fn validate_shot(w: &Weight, f: &ShotFill, most: f64) -> std::result::Result<(), String> {
    in_range(
        "pocket_diameter_mm",
        f.pocket_diameter_mm,
        MIN_BALL_DIAMETER_MM,
        most,
        "mm",
    )?;
    in_range("fill_height_mm", f.fill_height_mm, 0.5, 50.0, "mm")?;
    in_range(
        "density_g_per_cm3",
        f.shot_density_g_per_cm3,
        MIN_DENSITY_G_PER_CM3,
        MAX_DENSITY_G_PER_CM3,
        "g/cm³",
    )?;
    in_range(
        "shot_diameter_mm",
        f.shot_diameter_mm,
        0.1,
        f.pocket_diameter_mm / 2.0,
        "mm (at least two pellets across the cavity)",
    )?;
    in_range(
        "packing_fraction",
        f.packing_fraction,
        0.3,
        0.74,
        "(random packings of equal spheres fill 0.55-0.64; 0.74 is the densest)",
    )?;
    if let Some(m) = f.mass_g {
        let rho = w.density_g_per_cm3();
        if !(m.is_finite() && m > 0.0 && rho <= f.shot_density_g_per_cm3) {
            return Err(format!(
                "mass_g = {} g, expected a fill above 0 and at most the cavity full of solid metal",
                crate::parse::show(m)
            ));
        }
    }
    Ok(())
}
