//! STEP (ISO 10303-21) of the plate as a B-rep solid, through truck: one
//! planar face bounded by the outline and, as inner wires, every square
//! hole and (for a laser-cut plate) every socket, swept along `z` to the
//! thickness — no boolean operations, so hundreds of holes cost
//! milliseconds. Sockets are exact circles (two arcs each), not polygons.
//!
//! A printed plate's sockets are sealed cavities: each is a void of the
//! solid (`BREP_WITH_VOIDS`), the closed shell of a disc swept from the
//! cavity's floor to its top, faces turned into the void.
//!
//! truck's writer leaves the header's `FILE_NAME` malformed (author and
//! organization as nested lists, which OpenCASCADE reports as unresolved
//! references); heft writes that line itself.
//!
//! # Units
//! mm (`SI_UNIT(.MILLI.,.METRE.)`), handle frame; the plate spans
//! `z ∈ [−t/2, t/2]`.

use crate::{ExportOptions, Exporter, FormatError, Part, Point};
use std::io::Write;
use truck_modeling::{builder, Point3, Shell, Solid, Vector3, Vertex, Wire};
use truck_stepio::out;

/// The STEP exporter.
pub struct Step;

/// Consecutive outline points closer than this are merged, mm.
const MERGE_MM: f64 = 1e-6;

fn vertex(p: Point, z: f64) -> Vertex {
    builder::vertex(Point3::new(p[0], p[1], z))
}

/// The closed polygon through `points` at height `z`.
fn polygon(points: &[Point], z: f64) -> Wire {
    let v: Vec<Vertex> = points.iter().map(|p| vertex(*p, z)).collect();
    (0..v.len())
        .map(|i| builder::line(&v[i], &v[(i + 1) % v.len()]))
        .collect()
}

/// The circle of radius `r` about `c` at height `z`, counter-clockwise,
/// as two half arcs.
fn circle(c: Point, r: f64, z: f64) -> Wire {
    let v0 = vertex([c[0] + r, c[1]], z);
    let v1 = vertex([c[0] - r, c[1]], z);
    vec![
        builder::circle_arc(&v0, &v1, Point3::new(c[0], c[1] + r, z)),
        builder::circle_arc(&v1, &v0, Point3::new(c[0], c[1] - r, z)),
    ]
    .into()
}

/// The outline with near-duplicate consecutive points merged, CCW.
fn outline_ring(part: &Part) -> Vec<Point> {
    let mut ring: Vec<Point> = Vec::with_capacity(part.outline.len());
    for p in &part.outline {
        if ring
            .last()
            .is_none_or(|q| (p[0] - q[0]).hypot(p[1] - q[1]) > MERGE_MM)
        {
            ring.push(*p);
        }
    }
    while ring.len() > 1
        && (ring[0][0] - ring[ring.len() - 1][0]).hypot(ring[0][1] - ring[ring.len() - 1][1])
            <= MERGE_MM
    {
        ring.pop();
    }
    let area: f64 = (0..ring.len())
        .map(|i| {
            let (a, b) = (ring[i], ring[(i + 1) % ring.len()]);
            a[0] * b[1] - b[0] * a[1]
        })
        .sum();
    if area < 0.0 {
        ring.reverse();
    }
    ring
}

/// The plate's solid.
pub fn solid(part: &Part) -> Result<Solid, FormatError> {
    fn invalid(what: &str, e: impl std::fmt::Display) -> FormatError {
        FormatError::InvalidPart(format!("STEP: {what}: {e}"))
    }
    let ring = outline_ring(part);
    if ring.len() < 3 {
        return Err(FormatError::InvalidPart(
            "STEP: the outline has fewer than 3 distinct points".into(),
        ));
    }
    let t = part.thickness_mm;
    let z0 = -t / 2.0;
    let mut wires = vec![polygon(&ring, z0)];
    for h in &part.holes {
        // Clockwise: an inner boundary.
        let mut corners = h.corners();
        corners.reverse();
        wires.push(polygon(&corners, z0));
    }
    if part.printed.is_none() {
        for s in &part.sockets {
            wires.push(circle(s.center_mm, s.diameter_mm / 2.0, z0).inverse());
        }
    }
    let face = builder::try_attach_plane(&wires).map_err(|e| invalid("the plate's face", e))?;
    let plate = builder::tsweep(&face, Vector3::new(0.0, 0.0, t));
    let Some(p) = &part.printed else {
        return Ok(plate);
    };
    let mut shells: Vec<Shell> = plate.into_boundaries();
    let (floor, height) = (z0 + p.cavity_floor_mm, p.cavity_top_mm - p.cavity_floor_mm);
    for s in &part.sockets {
        let disc = builder::try_attach_plane(&[circle(s.center_mm, s.diameter_mm / 2.0, floor)])
            .map_err(|e| invalid("a cavity's floor", e))?;
        let cavity = builder::tsweep(&disc, Vector3::new(0.0, 0.0, height));
        for mut shell in cavity.into_boundaries() {
            shell.face_iter_mut().for_each(|f| {
                f.invert();
            });
            shells.push(shell);
        }
    }
    Solid::try_new(shells).map_err(|e| invalid("the plate with its cavities", e))
}

/// The STEP text of the plate, stamped as written at `options.written_at()`.
pub fn step_text(part: &Part, options: &ExportOptions) -> Result<String, FormatError> {
    let solid = solid(part)?;
    let text = out::CompleteStepDisplay::new(
        out::StepModel::from(&solid.compress()),
        out::StepHeaderDescriptor {
            organization_system: "heft".into(),
            time_stamp: String::new(),
            ..Default::default()
        },
    )
    .to_string();
    let stamp = options.written_at().format("%Y-%m-%dT%H:%M:%S");
    let name = format!(
        "FILE_NAME('controller.step', '{stamp}', (''), (''), 'heft {}', 'heft', '');",
        env!("CARGO_PKG_VERSION")
    );
    let mut out = String::with_capacity(text.len() + 64);
    for line in text.lines() {
        out.push_str(if line.starts_with("FILE_NAME(") {
            &name
        } else {
            line
        });
        out.push('\n');
    }
    Ok(out)
}

impl Exporter for Step {
    fn name(&self) -> &'static str {
        "step"
    }
    fn file_name(&self) -> &'static str {
        "controller.step"
    }
    fn write(
        &self,
        part: &Part,
        options: &ExportOptions,
        w: &mut dyn Write,
    ) -> Result<(), FormatError> {
        w.write_all(step_text(part, options)?.as_bytes())?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tests::sample_part;

    #[test]
    fn the_plate_has_a_face_wire_per_cut_and_a_header_readers_accept() {
        let part = sample_part();
        let s = solid(&part).unwrap();
        let shells = s.boundaries();
        assert_eq!(shells.len(), 1);
        let most_wires = shells[0]
            .face_iter()
            .map(|f| f.boundaries().len())
            .max()
            .unwrap();
        assert_eq!(most_wires, 1 + part.holes.len() + part.sockets.len());
        let text = step_text(&part, &ExportOptions::default()).unwrap();
        assert!(text.starts_with("ISO-10303-21;"));
        assert!(text.contains("MANIFOLD_SOLID_BREP"));
        assert!(!text.contains("((''))"), "the FILE_NAME line is mended");
    }

    #[test]
    fn a_printed_plate_seals_each_socket_as_a_void() {
        let part = crate::tests::printed_sample_part();
        let s = solid(&part).unwrap();
        assert_eq!(s.boundaries().len(), 1 + part.sockets.len());
        assert!(step_text(&part, &ExportOptions::default())
            .unwrap()
            .contains("BREP_WITH_VOIDS"));
    }
}
