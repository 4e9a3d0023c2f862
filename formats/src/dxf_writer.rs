//! DXF for laser cutters (the `dxf` crate). R2000 by default — R12 has no
//! LWPOLYLINE and would silently drop it, so R12 writes POLYLINEs — with
//! `$INSUNITS` = millimetres, `$EXTMIN`/`$EXTMAX` the part's extents and the
//! layers of [`crate::layers`] with their colours: `MARK` (ball numbers),
//! `MARK_SCALE` (the scale bar on the handle), `CUT_INNER` (square holes as
//! closed polylines, sockets as CIRCLEs), `CUT_OUTER` (the outline).
//! Entities take their lineweight from their layer (-1); every coordinate is
//! rounded to 0.001 mm. Dates and GUIDs in the header are fixed so the file
//! is reproducible.
//!
//! Two defects of the `dxf` crate's writer (0.6) are mended on its ASCII
//! output, as ezdxf's audit showed them: table heads are written without a
//! handle (R2000+: each gets a fresh handle and owner 0, `$HANDSEED` moves
//! past them), and R12 files carry R2000 subclass markers (group 100), which
//! R12 readers do not expect (removed).

use crate::kerf::compensate;
use crate::layers::{micrometre as um, CUT_INNER, CUT_OUTER, LASER_LAYERS, MARK, MARK_SCALE};
use crate::marks::{self, Label};
use crate::{
    DxfVersion, ExportOptions, Exporter, FormatError, LabelStyle, Part, Point, SocketShape,
};
use dxf::entities::{Circle, Entity, EntityType, LwPolyline, Polyline, Text, Vertex};
use dxf::enums::{AcadVersion, Units};
use dxf::tables::Layer;
use dxf::{Color, Drawing, LwPolylineVertex};
use std::io::Write;

/// Layer of the holes and sockets.
pub const LAYER_CUT_INNER: &str = CUT_INNER.name;
/// Layer of the outline.
pub const LAYER_CUT_OUTER: &str = CUT_OUTER.name;
/// Layer of the ball numbers.
pub const LAYER_MARK: &str = MARK.name;
/// Layer of the scale bar.
pub const LAYER_MARK_SCALE: &str = MARK_SCALE.name;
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

fn point(p: Point) -> dxf::Point {
    dxf::Point::new(um(p[0]), um(p[1]), 0.0)
}

/// A polyline on `layer`, closed or open.
fn polyline(drawing: &mut Drawing, version: DxfVersion, layer: &str, ring: &[Point], closed: bool) {
    if version == DxfVersion::R12 {
        let mut poly = Polyline::default();
        poly.set_is_closed(closed);
        for p in ring {
            poly.add_vertex(drawing, Vertex::new(point(*p)));
        }
        drawing.add_entity(entity(layer, EntityType::Polyline(poly)));
    } else {
        let mut poly = LwPolyline::default();
        poly.set_is_closed(closed);
        poly.vertices = ring
            .iter()
            .map(|p| LwPolylineVertex {
                x: um(p[0]),
                y: um(p[1]),
                ..Default::default()
            })
            .collect();
        drawing.add_entity(entity(layer, EntityType::LwPolyline(poly)));
    }
}

/// A label on `layer` as polylines or a TEXT entity.
fn label(drawing: &mut Drawing, version: DxfVersion, style: LabelStyle, layer: &str, l: &Label) {
    match style {
        LabelStyle::Paths => {
            for stroke in l.strokes() {
                polyline(drawing, version, layer, &stroke, false);
            }
        }
        LabelStyle::Text => {
            let t = Text {
                location: point(l.origin_mm),
                text_height: um(l.height_mm),
                value: l.text.clone(),
                ..Default::default()
            };
            drawing.add_entity(entity(layer, EntityType::Text(t)));
        }
        LabelStyle::Off => {}
    }
}

/// The drawing of a part (after kerf compensation).
pub fn drawing(part: &Part, options: &ExportOptions) -> Result<Drawing, FormatError> {
    let marks = marks::place(part, options.labels != LabelStyle::Off, options.scale_bar);
    let part = compensate(part, options.kerf_mm)?;
    let version = options.dxf_version;
    let mut d = Drawing::new();
    d.header.version = match version {
        DxfVersion::R12 => AcadVersion::R12,
        DxfVersion::R2000 => AcadVersion::R2000,
        DxfVersion::R2007 => AcadVersion::R2007,
    };
    d.header.default_drawing_units = Units::Millimeters;
    let bb = part.bbox();
    d.header.minimum_drawing_extents = point([bb[0], bb[1]]);
    d.header.maximum_drawing_extents = point([bb[2], bb[3]]);
    let epoch = chrono::DateTime::<chrono::Utc>::UNIX_EPOCH;
    d.header.creation_date = epoch.with_timezone(&chrono::Local);
    d.header.creation_date_universal = epoch;
    d.header.update_date = epoch.with_timezone(&chrono::Local);
    d.header.update_date_universal = epoch;
    d.header.fingerprint_guid = uuid::Uuid::from_u128(0x6865_6674_0000_0000_0000_0000_0000_0001);
    d.header.version_guid = uuid::Uuid::from_u128(0x6865_6674_0000_0000_0000_0000_0000_0002);
    for layer in LASER_LAYERS {
        d.add_layer(Layer {
            name: layer.name.into(),
            color: Color::from_index(layer.aci),
            ..Default::default()
        });
    }
    for l in &marks.labels {
        label(&mut d, version, options.labels, LAYER_MARK, l);
    }
    if let Some(bar) = &marks.scale_bar {
        for line in bar.lines() {
            polyline(&mut d, version, LAYER_MARK_SCALE, &line, false);
        }
        label(
            &mut d,
            version,
            options.labels.written(),
            LAYER_MARK_SCALE,
            &bar.text,
        );
    }
    for h in &part.holes {
        polyline(&mut d, version, LAYER_CUT_INNER, &h.corners(), true);
    }
    for s in &part.sockets {
        match s.shape {
            SocketShape::Circle => {
                let c = Circle::new(point(s.center_mm), um(s.diameter_mm / 2.0));
                d.add_entity(entity(LAYER_CUT_INNER, EntityType::Circle(c)));
            }
            SocketShape::Hexagon => polyline(&mut d, version, LAYER_CUT_INNER, &s.ring(6), true),
        }
    }
    polyline(&mut d, version, LAYER_CUT_OUTER, &part.outline, true);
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
        // Every ball's number as strokes, a scale bar with four lines.
        assert!(on(LAYER_MARK) >= part.balls.len());
        assert!(on(LAYER_MARK_SCALE) >= 4);
        let bb = part.bbox();
        assert_eq!(d.header.minimum_drawing_extents.x, bb[0]);
        assert_eq!(d.header.maximum_drawing_extents.y, bb[3]);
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

    #[test]
    fn a_nut_socket_is_a_closed_hexagon() {
        let part = crate::tests::nut_sample_part();
        let mut buf = Vec::new();
        Dxf.write(&part, &ExportOptions::default(), &mut buf)
            .unwrap();
        let d = Drawing::load(&mut buf.as_slice()).unwrap();
        let inner: Vec<&Entity> = d
            .entities()
            .filter(|e| e.common.layer == LAYER_CUT_INNER)
            .collect();
        assert!(!inner
            .iter()
            .any(|e| matches!(e.specific, EntityType::Circle(_))));
        let hexagons: Vec<&LwPolyline> = inner
            .iter()
            .filter_map(|e| match &e.specific {
                EntityType::LwPolyline(p) if p.vertices.len() == 6 => Some(p),
                _ => None,
            })
            .collect();
        assert_eq!(hexagons.len(), part.sockets.len());
        for h in hexagons {
            assert!(h.is_closed());
            let ys: Vec<f64> = h.vertices.iter().map(|v| v.y).collect();
            let xs: Vec<f64> = h.vertices.iter().map(|v| v.x).collect();
            let span = |v: &[f64]| {
                v.iter().copied().fold(f64::MIN, f64::max)
                    - v.iter().copied().fold(f64::MAX, f64::min)
            };
            // 10.1 mm across flats (along y), 11.66 across corners (x), to the file's 0.001 mm.
            assert!((span(&ys) - 10.1).abs() < 2e-3, "{}", span(&ys));
            assert!((span(&xs) - 10.1 * 2.0 / 3f64.sqrt()).abs() < 2e-3);
        }
    }
}
