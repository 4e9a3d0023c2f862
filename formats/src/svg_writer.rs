//! SVG for laser software (LightBurn, xTool, Glowforge, Inkscape): sized in
//! millimetres (`width="…mm"`, viewBox in mm, so it imports at true scale),
//! the DXF's layers as groups, red hairline strokes for cuts and blue for
//! marks, no fills. SVG's `y` points down: the handle frame's `y` is drawn as
//! `-y`. Kerf compensation as in the DXF.

use crate::dxf_writer::{LAYER_CUT_INNER, LAYER_CUT_OUTER, LAYER_MARK, SCALE_BAR_MM};
use crate::kerf::compensate;
use crate::{ExportOptions, Exporter, FormatError, Part};
use std::io::Write;
use svg::node::element::path::Data;
use svg::node::element::{Circle, Group, Line, Path, Rectangle, Text};
use svg::Document;

/// Stroke width of a hairline, mm.
pub const HAIRLINE_MM: f64 = 0.01;
/// Margin around the part, mm.
const MARGIN_MM: f64 = 5.0;

/// The SVG exporter.
pub struct Svg;

fn group(id: &str, colour: &str) -> Group {
    Group::new()
        .set("id", id)
        .set("fill", "none")
        .set("stroke", colour)
        .set("stroke-width", HAIRLINE_MM)
}

/// The SVG document of a part.
pub fn document(part: &Part, options: &ExportOptions) -> Result<Document, FormatError> {
    let part = compensate(part, options.kerf_mm)?;
    let bb = part.bbox();
    let bar_y = bb[1] - 10.0;
    let (x0, y0, x1, y1) = (
        bb[0] - MARGIN_MM,
        bar_y - 4.0 - MARGIN_MM,
        bb[2] + MARGIN_MM,
        bb[3] + MARGIN_MM,
    );
    let (w, h) = (x1 - x0, y1 - y0);
    let mut inner = group(LAYER_CUT_INNER, "#ff0000");
    for hole in &part.holes {
        let (c, s) = (hole.center_mm, hole.side_mm);
        inner = inner.add(
            Rectangle::new()
                .set("x", c[0] - s / 2.0)
                .set("y", -c[1] - s / 2.0)
                .set("width", s)
                .set("height", s),
        );
    }
    for s in &part.sockets {
        inner = inner.add(
            Circle::new()
                .set("cx", s.center_mm[0])
                .set("cy", -s.center_mm[1])
                .set("r", s.diameter_mm / 2.0),
        );
    }
    let mut data = Data::new();
    for (i, p) in part.outline.iter().enumerate() {
        data = if i == 0 {
            data.move_to((p[0], -p[1]))
        } else {
            data.line_to((p[0], -p[1]))
        };
    }
    let outer = group(LAYER_CUT_OUTER, "#ff0000").add(Path::new().set("d", data.close()));
    let mut mark = group(LAYER_MARK, "#0000ff");
    for b in &part.balls {
        mark = mark.add(
            Text::new(b.number.to_string())
                .set("x", b.center_mm[0] - 4.6)
                .set("y", -(b.center_mm[1] + 2.9))
                .set("font-family", "sans-serif")
                .set("font-size", 2.0),
        );
    }
    let bx = bb[0];
    mark = mark.add(
        Line::new()
            .set("x1", bx)
            .set("y1", -bar_y)
            .set("x2", bx + SCALE_BAR_MM)
            .set("y2", -bar_y),
    );
    for x in [bx, bx + SCALE_BAR_MM / 2.0, bx + SCALE_BAR_MM] {
        mark = mark.add(
            Line::new()
                .set("x1", x)
                .set("y1", -bar_y - 2.0)
                .set("x2", x)
                .set("y2", -bar_y + 2.0),
        );
    }
    mark = mark.add(
        Text::new(format!("{SCALE_BAR_MM:.0} mm"))
            .set("x", bx + SCALE_BAR_MM + 3.0)
            .set("y", -bar_y + 1.0)
            .set("font-family", "sans-serif")
            .set("font-size", 3.0),
    );
    Ok(Document::new()
        .set("width", format!("{w:.3}mm"))
        .set("height", format!("{h:.3}mm"))
        .set("viewBox", (x0, -y1, w, h))
        .add(inner)
        .add(outer)
        .add(mark))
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
