//! The boxes of the preview: the target's and the predicted perceived
//! size, and an asymmetric design's lateral offsets.
//!
//! # Units
//! mm in the handle frame (the SVG's `y` is `−y`).

use super::{rect, PREDICTED_COLOUR, TARGET_COLOUR};
use svg::node::element::path::Data;
use svg::node::element::{Group, Path, Rectangle, Text};

/// The rectangle of a perceived size: from the handle's centre to its
/// length, as wide as its width, unfilled.
fn size_box(s: crate::outline::ShapeSize) -> Rectangle {
    rect(-s.width_mm / 2.0, 0.0, s.width_mm / 2.0, s.length_mm).set("fill", "none")
}

/// A label of a size's rectangle at `(x, y)` (handle frame).
fn box_label(s: String, x: f64, y: f64, anchor: &str, colour: &str) -> Text {
    Text::new(s)
        .set("x", x)
        .set("y", -y)
        .set("text-anchor", anchor.to_string())
        .set("fill", colour.to_string())
        .set("font-family", "sans-serif")
        .set("font-size", 3.5)
}

/// The target's rectangle, a broad translucent green band, and its label.
pub(super) fn target_box(t: crate::outline::ShapeSize) -> Group {
    Group::new()
        .add(
            size_box(t)
                .set("id", "target")
                .set("stroke", TARGET_COLOUR)
                .set("stroke-opacity", 0.55)
                .set("stroke-width", 2.0),
        )
        .add(
            box_label(
                format!("target {:.0} x {:.0} mm", t.length_mm, t.width_mm),
                -t.width_mm / 2.0,
                t.length_mm + 2.0,
                "start",
                TARGET_COLOUR,
            )
            .set("id", "target-label"),
        )
}

/// An asymmetric design's lateral offsets of the felt centre of mass: the
/// target's a broad translucent green line at `x = target_mm`, the
/// prediction's a thin dashed orange one, each `length_mm` long from the
/// handle's centre, with a label.
pub(super) fn offset_lines(target_mm: f64, predicted_mm: f64, length_mm: f64) -> Group {
    let line = |x: f64| {
        Path::new()
            .set("d", Data::new().move_to((x, 0.0)).line_to((x, -length_mm)))
            .set("fill", "none")
    };
    Group::new()
        .add(
            line(target_mm)
                .set("id", "target-offset")
                .set("stroke", TARGET_COLOUR)
                .set("stroke-opacity", 0.55)
                .set("stroke-width", 2.0),
        )
        .add(
            line(predicted_mm)
                .set("id", "predicted-offset")
                .set("stroke", PREDICTED_COLOUR)
                .set("stroke-width", 0.6)
                .set("stroke-dasharray", "2 1"),
        )
        .add(
            box_label(
                format!("offset {target_mm:+.0} mm (felt {predicted_mm:+.1})"),
                target_mm + 1.5,
                length_mm / 2.0,
                "start",
                TARGET_COLOUR,
            )
            .set("id", "offset-label"),
        )
}

/// The predicted rectangle, thin dashed orange, and its label.
pub(super) fn predicted_box(p: crate::outline::ShapeSize) -> (Rectangle, Text) {
    (
        size_box(p)
            .set("id", "predicted")
            .set("stroke", PREDICTED_COLOUR)
            .set("stroke-width", 0.6)
            .set("stroke-dasharray", "2 1"),
        box_label(
            format!("predicted {:.1} x {:.1} mm", p.length_mm, p.width_mm),
            p.width_mm / 2.0,
            p.length_mm - 4.5,
            "end",
            PREDICTED_COLOUR,
        )
        .set("id", "predicted-label"),
    )
}
