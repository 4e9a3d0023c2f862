//! DXF for laser cutters (the `dxf` crate). R2000 by default — R12 has no
//! LWPOLYLINE and would silently drop it, so R12 writes POLYLINEs — with
//! `$INSUNITS` = millimetres, three layers of distinct colours:
//! `CUT_INNER` (square holes as closed LWPOLYLINEs, sockets as CIRCLEs; cut
//! first), `CUT_OUTER` (the outline), `MARK` (ball numbers and a 50 mm scale
//! bar, engraved). Entities take their lineweight from their layer (-1).
//! Dates and GUIDs in the header are fixed so the file is reproducible.
//!
//! Two defects of the `dxf` crate's writer (0.6) are mended on its ASCII
//! output, as ezdxf's audit showed them: table heads are written without a
//! handle (R2000+: each gets a fresh handle and owner 0, `$HANDSEED` moves
//! past them), and R12 files carry R2000 subclass markers (group 100), which
//! R12 readers do not expect (removed).

use crate::kerf::compensate;
use crate::{DxfVersion, ExportOptions, Exporter, FormatError, Part, Point};
use dxf::entities::{Circle, Entity, EntityType, Line, LwPolyline, Polyline, Text, Vertex};
use dxf::enums::{AcadVersion, Units};
use dxf::tables::Layer;
use dxf::{Color, Drawing, LwPolylineVertex};
use std::io::Write;

/// Layer of the holes and sockets.
pub const LAYER_CUT_INNER: &str = "CUT_INNER";
/// Layer of the outline.
pub const LAYER_CUT_OUTER: &str = "CUT_OUTER";
/// Layer of the engraved marks.
pub const LAYER_MARK: &str = "MARK";
/// Length of the scale bar, mm.
pub const SCALE_BAR_MM: f64 = 50.0;
/// Height of mark text, mm.
const TEXT_HEIGHT_MM: f64 = 2.0;
/// DXF lineweight code for "by layer".
const LINEWEIGHT_BY_LAYER: i16 = -1;

/// The DXF exporter.
pub struct Dxf;

fn entity(layer: &str, specific: EntityType) -> Entity {
    let mut e = Entity::new(specific);
    e.common.layer = layer.to_string();
    e.common.color = Color::by_layer();
    e.common.lineweight_enum_value = LINEWEIGHT_BY_LAYER;
    e
}

fn closed_ring(drawing: &mut Drawing, version: DxfVersion, layer: &str, ring: &[Point]) {
    if version == DxfVersion::R12 {
        let mut poly = Polyline::default();
        poly.set_is_closed(true);
        for p in ring {
            poly.add_vertex(drawing, Vertex::new(dxf::Point::new(p[0], p[1], 0.0)));
        }
        drawing.add_entity(entity(layer, EntityType::Polyline(poly)));
    } else {
        let mut poly = LwPolyline::default();
        poly.set_is_closed(true);
        poly.vertices = ring
            .iter()
            .map(|p| LwPolylineVertex {
                x: p[0],
                y: p[1],
                ..Default::default()
            })
            .collect();
        drawing.add_entity(entity(layer, EntityType::LwPolyline(poly)));
    }
}

fn text(drawing: &mut Drawing, at: Point, value: String) {
    let t = Text {
        location: dxf::Point::new(at[0], at[1], 0.0),
        text_height: TEXT_HEIGHT_MM,
        value,
        ..Default::default()
    };
    drawing.add_entity(entity(LAYER_MARK, EntityType::Text(t)));
}

fn line(drawing: &mut Drawing, a: Point, b: Point) {
    let l = Line::new(
        dxf::Point::new(a[0], a[1], 0.0),
        dxf::Point::new(b[0], b[1], 0.0),
    );
    drawing.add_entity(entity(LAYER_MARK, EntityType::Line(l)));
}

/// The drawing of a part (after kerf compensation).
pub fn drawing(part: &Part, options: &ExportOptions) -> Result<Drawing, FormatError> {
    let part = compensate(part, options.kerf_mm)?;
    let mut d = Drawing::new();
    d.header.version = match options.dxf_version {
        DxfVersion::R12 => AcadVersion::R12,
        DxfVersion::R2000 => AcadVersion::R2000,
        DxfVersion::R2007 => AcadVersion::R2007,
    };
    d.header.default_drawing_units = Units::Millimeters;
    let epoch = chrono::DateTime::<chrono::Utc>::UNIX_EPOCH;
    d.header.creation_date = epoch.with_timezone(&chrono::Local);
    d.header.creation_date_universal = epoch;
    d.header.update_date = epoch.with_timezone(&chrono::Local);
    d.header.update_date_universal = epoch;
    d.header.fingerprint_guid = uuid::Uuid::from_u128(0x6865_6674_0000_0000_0000_0000_0000_0001);
    d.header.version_guid = uuid::Uuid::from_u128(0x6865_6674_0000_0000_0000_0000_0000_0002);
    for (name, colour) in [
        (LAYER_CUT_INNER, 1u8),
        (LAYER_CUT_OUTER, 5),
        (LAYER_MARK, 3),
    ] {
        d.add_layer(Layer {
            name: name.into(),
            color: Color::from_index(colour),
            ..Default::default()
        });
    }
    for h in &part.holes {
        let (c, s) = (h.center_mm, h.side_mm / 2.0);
        closed_ring(
            &mut d,
            options.dxf_version,
            LAYER_CUT_INNER,
            &[
                [c[0] - s, c[1] - s],
                [c[0] + s, c[1] - s],
                [c[0] + s, c[1] + s],
                [c[0] - s, c[1] + s],
            ],
        );
    }
    for s in &part.sockets {
        let c = Circle::new(
            dxf::Point::new(s.center_mm[0], s.center_mm[1], 0.0),
            s.diameter_mm / 2.0,
        );
        d.add_entity(entity(LAYER_CUT_INNER, EntityType::Circle(c)));
    }
    closed_ring(&mut d, options.dxf_version, LAYER_CUT_OUTER, &part.outline);
    for b in &part.balls {
        text(
            &mut d,
            [b.center_mm[0] - 4.6, b.center_mm[1] + 2.9],
            b.number.to_string(),
        );
    }
    let bb = part.bbox();
    let (x0, y) = (bb[0], bb[1] - 10.0);
    line(&mut d, [x0, y], [x0 + SCALE_BAR_MM, y]);
    for x in [x0, x0 + SCALE_BAR_MM / 2.0, x0 + SCALE_BAR_MM] {
        line(&mut d, [x, y - 2.0], [x, y + 2.0]);
    }
    text(
        &mut d,
        [x0 + SCALE_BAR_MM + 3.0, y - 1.0],
        format!("{SCALE_BAR_MM:.0} mm"),
    );
    Ok(d)
}

impl Exporter for Dxf {
    fn name(&self) -> &'static str {
        "dxf"
    }
    fn file_name(&self) -> &'static str {
        "controller.dxf"
    }
    fn write(
        &self,
        part: &Part,
        options: &ExportOptions,
        w: &mut dyn Write,
    ) -> Result<(), FormatError> {
        let d = drawing(part, options)?;
        let mut buf = Vec::new();
        d.save(&mut buf).map_err(|e| FormatError::Encode {
            format: "dxf",
            message: e.to_string(),
        })?;
        let text = String::from_utf8(buf).map_err(|e| FormatError::Encode {
            format: "dxf",
            message: e.to_string(),
        })?;
        w.write_all(mend(&text, options.dxf_version)?.as_bytes())?;
        Ok(())
    }
}

/// Mends the crate's ASCII output (see the module doc).
fn mend(text: &str, version: DxfVersion) -> Result<String, FormatError> {
    let lines: Vec<&str> = text.lines().collect();
    if !lines.len().is_multiple_of(2) {
        return Err(FormatError::Encode {
            format: "dxf",
            message: "odd number of lines in the DXF writer's output".into(),
        });
    }
    let pairs: Vec<(&str, &str)> = lines.chunks(2).map(|c| (c[0], c[1])).collect();
    let code = |c: &str| c.trim().parse::<i32>().unwrap_or(-1);
    let mut out: Vec<(String, String)> = Vec::with_capacity(pairs.len() + 64);
    if version == DxfVersion::R12 {
        out.extend(
            pairs
                .iter()
                .filter(|(c, _)| code(c) != 100)
                .map(|(c, v)| (c.to_string(), v.to_string())),
        );
    } else {
        let mut next = pairs
            .iter()
            .filter(|(c, _)| matches!(code(c), 5 | 105))
            .filter_map(|(_, v)| u64::from_str_radix(v.trim(), 16).ok())
            .max()
            .unwrap_or(0)
            + 1;
        let mut k = 0;
        while k < pairs.len() {
            let (c, v) = pairs[k];
            out.push((c.to_string(), v.to_string()));
            if code(c) == 0
                && v.trim() == "TABLE"
                && k + 1 < pairs.len()
                && code(pairs[k + 1].0) == 2
            {
                out.push((pairs[k + 1].0.to_string(), pairs[k + 1].1.to_string()));
                out.push(("  5".into(), format!("{next:X}")));
                out.push(("330".into(), "0".into()));
                next += 1;
                k += 1;
            }
            k += 1;
        }
        // $HANDSEED: the next free handle.
        for i in 0..out.len().saturating_sub(1) {
            if code(&out[i].0) == 9 && out[i].1.trim() == "$HANDSEED" {
                out[i + 1].1 = format!("{next:X}");
            }
        }
    }
    let mut s = String::with_capacity(text.len() + 512);
    for (c, v) in out {
        s.push_str(&c);
        s.push_str("\r\n");
        s.push_str(&v);
        s.push_str("\r\n");
    }
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tests::sample_part;

    #[test]
    fn round_trips_through_the_dxf_reader() {
        let part = sample_part();
        let mut buf = Vec::new();
        Dxf.write(&part, &ExportOptions::default(), &mut buf)
            .unwrap();
        let d = Drawing::load(&mut buf.as_slice()).unwrap();
        assert_eq!(d.header.version, AcadVersion::R2000);
        assert_eq!(d.header.default_drawing_units, Units::Millimeters);
        let on = |layer: &str| d.entities().filter(|e| e.common.layer == layer).count();
        assert_eq!(on(LAYER_CUT_INNER), part.holes.len() + part.sockets.len());
        assert_eq!(on(LAYER_CUT_OUTER), 1);
        assert!(on(LAYER_MARK) >= part.balls.len() + 4);
    }

    #[test]
    fn r12_keeps_the_outline_as_polyline() {
        let mut buf = Vec::new();
        let opts = ExportOptions {
            dxf_version: DxfVersion::R12,
            ..Default::default()
        };
        Dxf.write(&sample_part(), &opts, &mut buf).unwrap();
        let d = Drawing::load(&mut buf.as_slice()).unwrap();
        assert!(d
            .entities()
            .any(|e| e.common.layer == LAYER_CUT_OUTER
                && matches!(e.specific, EntityType::Polyline(_))));
    }
}
