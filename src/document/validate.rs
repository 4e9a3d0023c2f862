//! Validation of a design file on load: every range, id and unit, and the
//! derived lists against the controller they come from. A file that fails
//! is refused with an error naming the field (`controller.cells[12].pair`)
//! and what was expected; the binary exits with code 2.
//!
//! # Limits
//! At most [`MAX_CELLS`] cells; coordinates within ±[`MAX_EXTENT_MM`];
//! cell sides from 1 to 100 mm; the material and weight ranges of the
//! materials catalogue; the options' ranges of [`DesignOptions::validate`].
//!
//! [`DesignOptions::validate`]: crate::design::DesignOptions::validate

use super::{CellState, CutGeometry, Design, UnitsRecord};
use crate::error::{Error, Result};
use crate::geometry::buckets::Buckets;
use crate::outline::Outline;
use std::path::Path;

/// Most cells a design may have.
pub const MAX_CELLS: usize = 1_000_000;
/// Largest absolute coordinate, mm.
pub const MAX_EXTENT_MM: f64 = crate::outline::MAX_EXTENT_MM;
/// Largest relative difference of the recorded mass properties from the
/// ones the controller gives.
pub const MASS_PROPERTIES_TOLERANCE: f64 = 1e-9;

/// Checks a parsed design; `origin` names the file in errors.
pub fn validate(d: &Design, origin: &Path) -> Result<()> {
    let bad = |field: &str, m: String| Error::bad_file(origin, format!("{field}: {m}"));
    let units = UnitsRecord::default();
    if d.units != units {
        return Err(bad(
            "units",
            format!("{:?}, expected {units:?}", d.units).replace("UnitsRecord ", ""),
        ));
    }
    let c = &d.controller;
    c.material
        .validate()
        .map_err(|m| bad("controller.material", m))?;
    let weight = c
        .weight
        .checked()
        .map_err(|m| bad("controller.weight", m))?;
    crate::material::validate_weight(&weight).map_err(|m| bad("controller.weight", m))?;
    let mass_g = weight.mass_g();
    if (c.weight.mass_g - mass_g).abs() > 1e-9 * mass_g {
        return Err(bad(
            "controller.weight.mass_g",
            format!(
                "{} g, but {} weighs {mass_g} g",
                c.weight.mass_g,
                match weight.shape {
                    crate::material::WeightShape::Ball {
                        diameter_mm,
                        density_g_per_cm3,
                    } => format!("a ball of {diameter_mm} mm and {density_g_per_cm3} g/cm³"),
                    crate::material::WeightShape::HexNut(_) => "its hex_nut".to_owned(),
                    crate::material::WeightShape::Shot(_) => "its shot_fill".to_owned(),
                }
            ),
        ));
    }
    let symmetry = d.request.options.grid.symmetry;
    Outline::new_for(
        c.name.clone(),
        c.outline.clone(),
        c.handle,
        origin,
        symmetry,
    )
    .map_err(|e| match e {
        Error::BadFile { message, .. } => bad("controller.outline", message),
        other => other,
    })?;
    let o = &d.request.options;
    o.validate()
        .map_err(|e| bad("request.options", e.to_string()))?;
    if let Some(t) = d.request.target {
        t.validate("request.target")
            .map_err(|e| bad("request.target", e.to_string()))?;
    }
    let p = d.result.predicted;
    if !(p.length_mm.is_finite() && p.width_mm.is_finite()) {
        return Err(bad(
            "result.predicted",
            format!("{p:?}: expected finite sizes in mm"),
        ));
    }
    validate_cells(d, &bad)?;
    validate_cut(&d.cut, &c.cut(), &bad)?;
    let derived = c.mass_properties();
    let diff = d.mass_properties.max_rel_diff(&derived);
    if diff.is_nan() || diff > MASS_PROPERTIES_TOLERANCE {
        return Err(bad(
            "mass_properties",
            format!(
                "recorded mass {} g, I_x {} g·mm², I_y {} g·mm², M_y {} g·mm differ from the \
                 controller's cells (mass {} g, I_x {} g·mm², I_y {} g·mm², M_y {} g·mm); \
                 they are derived from controller.cells: edit the cells, not the mass properties",
                d.mass_properties.mass_g,
                d.mass_properties.ix_g_mm2,
                d.mass_properties.iy_g_mm2,
                d.mass_properties.my_g_mm,
                derived.mass_g,
                derived.ix_g_mm2,
                derived.iy_g_mm2,
                derived.my_g_mm
            ),
        ));
    }
    Ok(())
}

fn validate_cells(d: &Design, bad: &dyn Fn(&str, String) -> Error) -> Result<()> {
    let cells = &d.controller.cells;
    let o = &d.request.options;
    if cells.len() > MAX_CELLS {
        return Err(bad(
            "controller.cells",
            format!("{} cells, at most {MAX_CELLS} are accepted", cells.len()),
        ));
    }
    let max_ratio = o.max_carve_ratio;
    // The smallest square cut, as the optimizer makes it (`carving.rs`).
    let min_ratio = (o.min_feature_mm / o.grid.cell_size_mm)
        .powi(2)
        .min(max_ratio);
    for (i, cell) in cells.iter().enumerate() {
        let field = |f: &str| format!("controller.cells[{i}].{f}");
        if cell.id != i {
            return Err(bad(&field("id"), format!("{}, expected {i}", cell.id)));
        }
        if !cell
            .center_mm
            .iter()
            .all(|v| v.is_finite() && v.abs() <= MAX_EXTENT_MM)
        {
            return Err(bad(
                &field("center_mm"),
                format!(
                    "{:?}: expected finite coordinates within ±{MAX_EXTENT_MM} mm",
                    cell.center_mm
                ),
            ));
        }
        if (cell.size_mm - o.grid.cell_size_mm).abs().is_nan()
            || (cell.size_mm - o.grid.cell_size_mm).abs() > 1e-9
        {
            return Err(bad(
                &field("size_mm"),
                format!(
                    "{} mm, expected the grid's {} mm (request.options.grid.cell_size_mm)",
                    cell.size_mm, o.grid.cell_size_mm
                ),
            ));
        }
        let r = cell.carve_ratio;
        let ratio_ok = match cell.state {
            CellState::Carved => {
                r.is_finite() && r > 0.0 && r >= min_ratio * (1.0 - 1e-9) && r <= max_ratio + 1e-12
            }
            CellState::Ball | CellState::Solid => r == 0.0,
        };
        if !ratio_ok {
            return Err(bad(
                &field("carve_ratio"),
                match cell.state {
                    CellState::Carved => format!(
                        "{}: expected {} (a square of request.options.min_feature_mm \
                         = {} mm) to {max_ratio} (request.options.max_carve_ratio) \
                         for a carved cell",
                        crate::num::show(r),
                        crate::num::show((min_ratio * 1e9).round() / 1e9),
                        o.min_feature_mm
                    ),
                    _ => format!("{r}: expected 0 for a cell that is not carved"),
                },
            ));
        }
    }
    validate_overlaps(cells, o.grid.cell_size_mm, bad)?;
    match o.grid.symmetry {
        crate::outline::Symmetry::Mirror => validate_pairs(cells, bad),
        crate::outline::Symmetry::None => validate_alone(cells, bad),
    }
}

/// Every cell of an asymmetric design is a group of its own: `pair` is its
/// own index.
fn validate_alone(cells: &[super::Cell], bad: &dyn Fn(&str, String) -> Error) -> Result<()> {
    match cells.iter().enumerate().find(|(i, c)| c.pair != *i) {
        Some((i, c)) => Err(bad(
            &format!("controller.cells[{i}].pair"),
            format!(
                "{}: expected {i}, the cell's own index (request.options.grid.symmetry is none: no cells are paired)",
                c.pair
            ),
        )),
        None => Ok(()),
    }
}

/// No two cells overlap: their centres are at least a cell size apart
/// across or along (1 µm of slack). Linear: each cell is compared with the
/// earlier cells of the 3 × 3 buckets of the cell size around it.
fn validate_overlaps(
    cells: &[super::Cell],
    size_mm: f64,
    bad: &dyn Fn(&str, String) -> Error,
) -> Result<()> {
    let buckets = Buckets::new(cells.iter().map(|c| c.center_mm), size_mm);
    for (i, c) in cells.iter().enumerate() {
        for j in buckets.near(c.center_mm).filter(|&j| j < i) {
            let o = &cells[j];
            if (c.center_mm[0] - o.center_mm[0]).abs() < size_mm - 1e-3
                && (c.center_mm[1] - o.center_mm[1]).abs() < size_mm - 1e-3
            {
                return Err(bad(
                    &format!("controller.cells[{i}].center_mm"),
                    format!(
                        "({}, {}) overlaps cell {j} at ({}, {}): cells of {size_mm} mm must not overlap",
                        c.center_mm[0], c.center_mm[1], o.center_mm[0], o.center_mm[1]
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// Cells of one mirrored pair (`pair`, an index into the grid's pairs) are
/// one cell on the axis or two mirror images about it, in one state.
fn validate_pairs(cells: &[super::Cell], bad: &dyn Fn(&str, String) -> Error) -> Result<()> {
    let mut members: Vec<Vec<usize>> = vec![Vec::new(); cells.len()];
    for (i, cell) in cells.iter().enumerate() {
        if cell.pair >= cells.len() || members[cell.pair].len() == 2 {
            return Err(bad(
                &format!("controller.cells[{i}].pair"),
                format!(
                    "{}: expected the index of its mirrored pair, shared by at most two cells",
                    cell.pair
                ),
            ));
        }
        members[cell.pair].push(i);
    }
    for m in members.iter().filter(|m| !m.is_empty()) {
        let a = &cells[m[0]];
        let b = &cells[*m.last().unwrap_or(&m[0])];
        let field = format!("controller.cells[{}]", b.id);
        if (a.center_mm[0] + b.center_mm[0]).abs() > 1e-6
            || (a.center_mm[1] - b.center_mm[1]).abs() > 1e-6
        {
            return Err(bad(
                &format!("{field}.center_mm"),
                format!(
                    "{:?} is not the mirror image about the y axis of cell {}'s {:?} (pair {})",
                    b.center_mm, a.id, a.center_mm, a.pair
                ),
            ));
        }
        if a.state != b.state || a.carve_ratio != b.carve_ratio {
            return Err(bad(
                &format!("{field}.state"),
                format!(
                    "{:?} with ratio {}, but cell {} of the same mirrored pair is {:?} with \
                     ratio {}: mirrored cells share their state",
                    b.state, b.carve_ratio, a.id, a.state, a.carve_ratio
                ),
            ));
        }
    }
    Ok(())
}

fn validate_cut(
    recorded: &CutGeometry,
    derived: &CutGeometry,
    bad: &dyn Fn(&str, String) -> Error,
) -> Result<()> {
    const FROM: &str = "the cut geometry is derived from controller.cells: \
                        edit the cells (state, carve_ratio), not the cut lists";
    fn compare<T: PartialEq + std::fmt::Debug>(
        name: &str,
        recorded: &[T],
        derived: &[T],
        bad: &dyn Fn(&str, String) -> Error,
    ) -> Result<()> {
        if let Some(i) = (0..recorded.len().min(derived.len())).find(|&i| recorded[i] != derived[i])
        {
            return Err(bad(
                &format!("cut.{name}[{i}]"),
                format!(
                    "{:?} differs from {:?}, which the cells give; {FROM}",
                    recorded[i], derived[i]
                ),
            ));
        }
        if recorded.len() != derived.len() {
            return Err(bad(
                &format!("cut.{name}"),
                format!(
                    "{} entries, but the cells give {}; {FROM}",
                    recorded.len(),
                    derived.len()
                ),
            ));
        }
        Ok(())
    }
    compare("holes", &recorded.holes, &derived.holes, bad)?;
    compare("sockets", &recorded.sockets, &derived.sockets, bad)?;
    compare("balls", &recorded.balls, &derived.balls, bad)
}
