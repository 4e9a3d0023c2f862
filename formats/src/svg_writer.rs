//! SVG for laser software (LightBurn, xTool, Glowforge, Inkscape): sized in
//! millimetres (`width="…mm"`, viewBox in mm, so it imports at true scale),
//! the layers of [`crate::layers`] as groups with their colours, strokes
//! [`STROKE_MM`] wide, no fills, every number rounded to 0.001 mm. SVG's `y` points
//! down: the handle frame's `y` is drawn as `-y`. Kerf compensation as in
//! the DXF; the marks are placed by [`crate::marks`].

use crate::kerf::compensate;
use crate::layers::{micrometre as um, LaserLayer, CUT_INNER, CUT_OUTER, MARK, MARK_SCALE};
use crate::marks::{self, Label};
use crate::{ExportOptions, Exporter, FormatError, LabelStyle, Part, Point, SocketShape};
use std::io::Write;
use svg::node::element::path::Data;
use svg::node::element::{Circle, Group, Path, Rectangle, Text};
use svg::Document;

/// Stroke width, mm: about a laser's kerf, so the file looks in a browser
/// or viewer as it will be cut (a 0.01 mm hairline draws no pixel at
/// 96 dpi). Laser software (LightBurn, xTool Creative Space, Glowforge)
/// takes the paths and their colours and ignores the width; a print-driver
/// cutter that takes only hairlines as vectors (Epilog, Trotec, ULS) needs
/// the strokes set to hairline after import, or the DXF. Not
/// `vector-effect: non-scaling-stroke`: librsvg (2.54) and other viewers
/// ignore it and draw the width in the viewBox's millimetres.
pub const STROKE_MM: f64 = 0.2;
/// Margin around the part, mm.
const MARGIN_MM: f64 = 5.0;

/// The SVG exporter.
pub struct Svg;

fn group(layer: LaserLayer) -> Group {
    Group::new()
        .set("id", layer.name)
        .set("fill", "none")
        .set("stroke", layer.rgb)
        .set("stroke-width", STROKE_MM)
}

/// Polylines as one path, `y` flipped; `closed` closes each.
fn polylines(lines: &[Vec<Point>], closed: bool) -> Path {
    let mut data = Data::new();
    for line in lines {
        for (i, p) in line.iter().enumerate() {
            let q = (um(p[0]), um(-p[1]));
            data = if i == 0 {
                data.move_to(q)
            } else {
                data.line_to(q)
            };
        }
        if closed {
            data = data.close();
        }
    }
    Path::new().set("d", data)
}

/// A label as paths or as text.
fn label(style: LabelStyle, l: &Label) -> Option<Box<dyn svg::Node>> {
    match style {
        LabelStyle::Paths => Some(Box::new(polylines(&l.strokes(), false))),
        LabelStyle::Text => Some(Box::new(
            Text::new(l.text.clone())
                .set("x", um(l.origin_mm[0]))
                .set("y", um(-l.origin_mm[1]))
                .set("font-family", "sans-serif")
                .set("font-size", um(l.height_mm / 0.72))
                .set("stroke", "none")
                .set("fill", MARK.rgb),
        )),
        LabelStyle::Off => None,
    }
}

/// The SVG document of a part.
pub fn document(part: &Part, options: &ExportOptions) -> Result<Document, FormatError> {
    let marks = marks::place(part, options.labels != LabelStyle::Off, options.scale_bar);
    let part = compensate(part, options.kerf_mm)?;
    let bb = part.bbox();
    let (x0, y0, x1, y1) = (
        um(bb[0] - MARGIN_MM),
        um(bb[1] - MARGIN_MM),
        um(bb[2] + MARGIN_MM),
        um(bb[3] + MARGIN_MM),
    );
    let (w, h) = (um(x1 - x0), um(y1 - y0));
    let mut inner = group(CUT_INNER);
    for hole in &part.holes {
        let (c, s) = (hole.center_mm, hole.side_mm);
        inner = inner.add(
            Rectangle::new()
                .set("x", um(c[0] - s / 2.0))
                .set("y", um(-c[1] - s / 2.0))
                .set("width", um(s))
                .set("height", um(s)),
        );
    }
    for s in &part.sockets {
        inner = match s.shape {
            SocketShape::Circle => inner.add(
                Circle::new()
                    .set("cx", um(s.center_mm[0]))
                    .set("cy", um(-s.center_mm[1]))
                    .set("r", um(s.diameter_mm / 2.0)),
            ),
            SocketShape::Hexagon => inner.add(polylines(std::slice::from_ref(&s.ring(6)), true)),
        };
    }
    let outer = group(CUT_OUTER).add(polylines(std::slice::from_ref(&part.outline), true));
    let mut mark = group(MARK);
    for l in &marks.labels {
        if let Some(node) = label(options.labels, l) {
            mark = mark.add(node);
        }
    }
    let mut doc = Document::new()
        .set("width", format!("{w}mm"))
        .set("height", format!("{h}mm"))
        .set("viewBox", (x0, -y1, w, h))
        .add(mark);
    if let Some(bar) = &marks.scale_bar {
        let lines: Vec<Vec<Point>> = bar.lines().iter().map(|l| l.to_vec()).collect();
        let mut scale = group(MARK_SCALE).add(polylines(&lines, false));
        if let Some(node) = label(options.labels.written(), &bar.text) {
            scale = scale.add(node);
        }
        doc = doc.add(scale);
    }
    Ok(doc.add(inner).add(outer))
}

impl Exporter for Svg {
    fn name(&self) -> &'static str {
        "svg"
    }
    fn file_name(&self) -> &'static str {
        "controller.svg"
    }
    fn write(
        &self,
        part: &Part,
        options: &ExportOptions,
        w: &mut dyn Write,
    ) -> Result<(), FormatError> {
        let doc = document(part, options)?;
        writeln!(w, "{doc}")?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_nut_socket_is_a_closed_hexagonal_path_on_cut_inner() {
        let part = crate::tests::nut_sample_part();
        let mut buf = Vec::new();
        Svg.write(&part, &ExportOptions::default(), &mut buf)
            .unwrap();
        let text = String::from_utf8(buf).unwrap();
        let inner = text
            .split("id=\"CUT_INNER\"")
            .nth(1)
            .and_then(|t| t.split("</g>").next())
            .unwrap();
        assert_eq!(inner.matches("<circle").count(), 0);
        assert_eq!(inner.matches("<rect").count(), part.holes.len());
        let paths: Vec<&str> = inner.split("<path").skip(1).collect();
        assert_eq!(paths.len(), part.sockets.len());
        for p in paths {
            // A move, five lines and a close: six corners.
            assert_eq!(p.matches('L').count(), 5, "{p}");
            assert!(p.contains('z') || p.contains('Z'), "{p}");
        }
    }
}
