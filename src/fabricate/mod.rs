//! The fabrication layer: a [`Design`] becomes a neutral [`Part`]
//! (heft-formats), is checked for manufacturability ([`checks`]) and written
//! in the formats the user asks for.

pub mod checks;

use crate::design::document::CellState;
use crate::design::Design;
use crate::error::{Error, Result};
use heft_formats::{Ball, ExportOptions, Part, Socket, SquareHole, EXPORTERS};

/// Names of every format, in the order they are written.
pub fn format_names() -> Vec<&'static str> {
    EXPORTERS.iter().map(|e| e.name()).collect()
}

/// Parses a comma-separated list of formats (`all` for every one).
pub fn parse_formats(list: &str) -> Result<Vec<&'static str>> {
    let mut out = Vec::new();
    for name in list.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        if name == "all" {
            return Ok(format_names());
        }
        let e = heft_formats::exporter(name).ok_or_else(|| Error::UnknownName {
            kind: "format",
            name: name.into(),
            known: format_names().join(", "),
        })?;
        if !out.contains(&e.name()) {
            out.push(e.name());
        }
    }
    if out.is_empty() {
        return Err(Error::invalid(
            "--formats",
            "no format given; expected e.g. dxf,svg,stl,3mf,pdf",
        ));
    }
    Ok(out)
}

/// Builds the part of a design: a ball cell becomes a socket of the ball's
/// diameter plus the material's fit clearance and a ball; a carved cell a
/// centred square of side `size · √β`.
pub fn build_part(d: &Design) -> Part {
    let clearance = d.material.socket_clearance_mm;
    let mut part = Part {
        outline: d.outline.clone(),
        holes: vec![],
        sockets: vec![],
        balls: vec![],
        thickness_mm: d.material.thickness_mm,
        material: d.material.name.clone(),
        weight: d.weight.name.clone(),
        labels: labels(d),
        density_g_per_cm3: d.material.density_g_per_cm3,
        handle_rect_mm: [
            -d.handle.width_mm / 2.0,
            -d.handle.length_mm / 2.0,
            d.handle.width_mm / 2.0,
            d.handle.length_mm / 2.0,
        ],
    };
    for c in &d.cells {
        match c.state {
            CellState::Ball => {
                part.sockets.push(Socket {
                    center_mm: c.center_mm,
                    diameter_mm: d.weight.diameter_mm + clearance,
                });
                part.balls.push(Ball {
                    number: part.balls.len() + 1,
                    center_mm: c.center_mm,
                    diameter_mm: d.weight.diameter_mm,
                });
            }
            CellState::Carved => part.holes.push(SquareHole {
                center_mm: c.center_mm,
                side_mm: c.size_mm * c.carve_ratio.sqrt(),
            }),
            CellState::Solid => {}
        }
    }
    part
}

fn labels(d: &Design) -> Vec<String> {
    vec![
        format!(
            "target: {:.0} x {:.0} mm (length x width)",
            d.target.length_mm, d.target.width_mm
        ),
        format!(
            "predicted perceived: {:.1} x {:.1} mm ({})",
            d.predicted.length_mm,
            d.predicted.width_mm,
            match &d.reachable {
                None => "a calibration controller, not optimized",
                Some(r) if r.reachable => "reachable",
                Some(_) => "NOT reachable with this outline",
            }
        ),
        format!(
            "mass: {:.1} g (limit {:.0} g)",
            d.mass_properties.mass_g, d.options.max_mass_g
        ),
        format!(
            "model: {} [{}]{}",
            d.model.name,
            d.model.family,
            if d.model.is_prior {
                ", a PRIOR from the literature, not measured on people"
            } else {
                ", fitted to measurements"
            }
        ),
    ]
}

/// Renders the part in each format: `(file name, bytes)`. Nothing is written.
pub fn render(
    part: &Part,
    formats: &[&str],
    options: &ExportOptions,
) -> Result<Vec<(&'static str, Vec<u8>)>> {
    formats
        .iter()
        .map(|name| {
            let e = heft_formats::exporter(name)
                .ok_or_else(|| Error::Internal(format!("format {name} vanished")))?;
            let mut buf = Vec::new();
            e.write(part, options, &mut buf).map_err(|err| match err {
                heft_formats::FormatError::InvalidPart(m) => Error::invalid("--kerf", m),
                other => Error::Internal(format!("{name}: {other}")),
            })?;
            Ok((e.file_name(), buf))
        })
        .collect()
}
