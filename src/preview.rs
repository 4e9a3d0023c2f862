//! `preview.svg`: the plate drawn to scale (1 user unit = 1 mm, width and
//! height in mm): outline, handle, carved squares and balls, with the target
//! and the predicted perceived rectangles overlaid (each from the handle's
//! centre to its length, as wide as its width, centred on the axis: the
//! length of ARCHITECTURE.md), each labelled with its size. The target is a
//! broad translucent green band under the thin dashed orange prediction, so
//! both show when they coincide. Below: the captions, a legend of every
//! mark drawn and a 50 mm scale bar.
//!
//! Beside the plate, when the design records its reachable region, an inset
//! chart in (width, length) space: the region shaded, the target as a green
//! cross and the prediction as an orange dot.
//!
//! SVG's `y` points down; the handle frame's `y` is drawn as `-y`.

use crate::document::Design;
use svg::node::element::path::Data;
use svg::node::element::{Circle, Group, Path, Rectangle, Text};
use svg::Document;

mod boxes;
use boxes::{offset_lines, predicted_box, target_box};

/// Margin around the drawing, mm.
const PAD_MM: f64 = 15.0;
/// Height of the captions, legend and scale bar below the drawing, mm.
const LEGEND_MM: f64 = 50.0;
/// Length of the preview's scale bar, mm.
pub const SCALE_BAR_MM: f64 = 50.0;
/// Side of the reachable-region chart, mm.
const INSET_MM: f64 = 90.0;

/// The square a reachable-region chart maps onto its frame: its low
/// corner `(length_mm, width_mm)` and its side, mm.
struct ChartSpan {
    l0: f64,
    w0: f64,
    span: f64,
}

impl ChartSpan {
    /// A square holding `pts` (`(length, width)`, mm) with a margin of 8 % of
    /// its larger extent.
    fn around(pts: &[[f64; 2]]) -> Self {
        let (mut l0, mut l1, mut w0, mut w1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for p in pts {
            (l0, l1, w0, w1) = (l0.min(p[0]), l1.max(p[0]), w0.min(p[1]), w1.max(p[1]));
        }
        let pad = 0.08 * (l1 - l0).max(w1 - w0).max(1.0);
        let span = (l1 - l0).max(w1 - w0) + 2.0 * pad;
        ChartSpan {
            l0: 0.5 * (l0 + l1) - span / 2.0,
            w0: 0.5 * (w0 + w1) - span / 2.0,
            span,
        }
    }
}

/// Side of the chart's frame inside the inset, mm.
const CHART_INNER_MM: f64 = INSET_MM - 16.0;

/// The chart of the reachable region with its top-left corner at
/// `(left, top)` (SVG coordinates): `region` as `(length, width)` points,
/// mm, the target and the prediction.
fn region_chart(
    left: f64,
    top: f64,
    region: &[[f64; 2]],
    target: Option<crate::outline::ShapeSize>,
    predicted: crate::outline::ShapeSize,
) -> Group {
    let mut pts: Vec<[f64; 2]> = region.to_vec();
    pts.extend(target.map(|t| [t.length_mm, t.width_mm]));
    pts.push([predicted.length_mm, predicted.width_mm]);
    let scale = ChartSpan::around(&pts);
    let (l0, w0, span, inner) = (scale.l0, scale.w0, scale.span, CHART_INNER_MM);
    let (ox, oy) = (left + 12.0, top + 8.0);
    // Width across, length up.
    let at = |length_mm: f64, width_mm: f64| {
        (
            ox + (width_mm - w0) / span * inner,
            oy + inner - (length_mm - l0) / span * inner,
        )
    };
    let mut shape = Data::new();
    for (i, p) in region.iter().enumerate() {
        shape = if i == 0 {
            shape.move_to(at(p[0], p[1]))
        } else {
            shape.line_to(at(p[0], p[1]))
        };
    }
    let mut g = chart_frame(left, top)
        .add(
            Path::new()
                .set("d", shape.close())
                .set("fill", "#cfe3f7")
                .set("stroke", "#3a78c2")
                .set("stroke-width", 0.5),
        )
        .add(chart_label(
            left,
            top + 4.0,
            "reachable region (shaded): length up, width across".into(),
            "start",
        ))
        .add(chart_label(
            ox,
            oy + inner + 4.5,
            format!("{w0:.0}"),
            "middle",
        ))
        .add(chart_label(
            ox + inner,
            oy + inner + 4.5,
            format!("{:.0} mm wide", w0 + span),
            "end",
        ))
        .add(chart_label(ox - 1.0, oy + inner, format!("{l0:.0}"), "end"))
        .add(chart_label(
            ox - 1.0,
            oy + 3.0,
            format!("{:.0}", l0 + span),
            "end",
        ));
    if let Some(t) = target {
        let (x, y) = at(t.length_mm, t.width_mm);
        let cross = Data::new()
            .move_to((x - 2.0, y - 2.0))
            .line_to((x + 2.0, y + 2.0))
            .move_to((x - 2.0, y + 2.0))
            .line_to((x + 2.0, y - 2.0));
        g = g.add(
            Path::new()
                .set("id", "region-target")
                .set("d", cross)
                .set("stroke", "#1a9c3a")
                .set("stroke-width", 0.8),
        );
    }
    let (x, y) = at(predicted.length_mm, predicted.width_mm);
    g.add(
        Circle::new()
            .set("id", "region-predicted")
            .set("cx", x)
            .set("cy", y)
            .set("r", 1.2)
            .set("fill", "#e07000"),
    )
}

/// The chart's group with its white frame, the inset's top-left corner at
/// `(left, top)`.
fn chart_frame(left: f64, top: f64) -> Group {
    Group::new().set("id", "reachable-region").add(
        Rectangle::new()
            .set("x", left + 12.0)
            .set("y", top + 8.0)
            .set("width", CHART_INNER_MM)
            .set("height", CHART_INNER_MM)
            .set("fill", "#ffffff")
            .set("stroke", "#777")
            .set("stroke-width", 0.3),
    )
}

/// A label of the chart at `(x, y)` (SVG coordinates).
fn chart_label(x: f64, y: f64, s: String, anchor: &str) -> Text {
    Text::new(s)
        .set("x", x)
        .set("y", y)
        .set("text-anchor", anchor.to_string())
        .set("font-family", "sans-serif")
        .set("font-size", 3.5)
}

fn rect(x0: f64, y0: f64, x1: f64, y1: f64) -> Rectangle {
    Rectangle::new()
        .set("x", x0)
        .set("y", -y1)
        .set("width", x1 - x0)
        .set("height", y1 - y0)
}

/// What a preview may draw beyond the design itself: the target's own
/// outline (a template's or a model's, before deformation) and the user's
/// bound Ω, for a front end that lets the bound be dragged over the target.
///
/// # Units
/// mm, handle frame.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Overlay {
    /// The target's outline, `#vertices × 2`; default none.
    pub target_outline_mm: Option<Vec<[f64; 2]>>,
    /// The bound `[x_min, x_max, y_min, y_max]`; default none.
    pub bound_mm: Option<[f64; 4]>,
    /// The swung plate's stress over its mesh; default none.
    pub stress: Option<StressMap>,
}

/// The swung plate's stress to draw: each triangle of the analysis's mesh
/// filled by its averaged stress over the allowed one (the bending
/// strength over the required safety), pale at none, red at the allowed
/// and over it.
///
/// # Units
/// mm, MPa.
#[derive(Debug, Clone, PartialEq)]
pub struct StressMap {
    /// The triangles, `#triangles × 3` corners.
    pub triangles_mm: Vec<[[f64; 2]; 3]>,
    /// Each triangle's averaged stress, `#triangles`.
    pub stress_mpa: Vec<f64>,
    /// The stress drawn full red.
    pub allowed_mpa: f64,
}

impl StressMap {
    /// The map of `analysis` for a required safety of `min_safety`.
    pub fn of(analysis: &crate::structure::Analysis, min_safety: f64) -> Self {
        let m = &analysis.mesh;
        Self {
            triangles_mm: (0..m.triangles.len()).map(|k| m.corners(k)).collect(),
            stress_mpa: analysis.averaged_stress_mpa.clone(),
            allowed_mpa: analysis.structure.bending_strength_mpa / min_safety.max(1.0),
        }
    }
}

/// The stress map as a group (`id="stress-map"`) of one path per colour
/// step: the triangles of a step together, [`STRESS_STEPS`] steps from pale
/// yellow to red.
fn stress_map(map: &StressMap) -> Group {
    let mut paths: Vec<Data> = vec![Data::new(); STRESS_STEPS];
    let mut drawn = [0usize; STRESS_STEPS];
    for (t, &s) in map.triangles_mm.iter().zip(&map.stress_mpa) {
        let share = (s / map.allowed_mpa.max(1e-9)).clamp(0.0, 1.0);
        let step =
            crate::num::to_usize((share * (STRESS_STEPS - 1) as f64).round()).min(STRESS_STEPS - 1);
        drawn[step] += 1;
        let d = std::mem::take(&mut paths[step]);
        paths[step] = d
            .move_to((t[0][0], -t[0][1]))
            .line_to((t[1][0], -t[1][1]))
            .line_to((t[2][0], -t[2][1]))
            .close();
    }
    let mut g = Group::new().set("id", "stress-map");
    for (step, d) in paths.into_iter().enumerate() {
        if drawn[step] == 0 {
            continue;
        }
        let u = step as f64 / (STRESS_STEPS - 1) as f64;
        // Pale yellow (255, 245, 200) to red (215, 25, 28).
        let mix = |a: f64, b: f64| crate::num::to_usize((a + (b - a) * u).round());
        let colour = format!(
            "rgb({},{},{})",
            mix(255.0, 215.0),
            mix(245.0, 25.0),
            mix(200.0, 28.0)
        );
        g = g.add(
            Path::new()
                .set("d", d)
                .set("fill", colour)
                .set("stroke", "none")
                .set("data-share", format!("{u:.2}")),
        );
    }
    g
}

/// Colour steps of the stress map.
pub const STRESS_STEPS: usize = 8;

/// Renders the preview of a design as an SVG document.
pub fn render(d: &Design) -> String {
    render_with(d, &Overlay::default())
}

/// Renders the preview of a design with an overlay: the target's outline
/// (`id="target-outline"`, grey, dashed) under the plate and the bound
/// (`id="bound"`, purple) over it; the view grows to hold both.
pub fn render_with(d: &Design, overlay_of: &Overlay) -> String {
    let target_ring = overlay_of.target_outline_mm.as_deref().unwrap_or(&[]);
    let region = d
        .result
        .reachable
        .as_ref()
        .map(|r| r.region_mm.clone())
        .filter(|r| r.len() >= 3);
    let view = View::of(d, overlay_of, region.is_some());
    let predicted = d.result.predicted;
    let mut doc = Document::new()
        .set("width", format!("{:.1}mm", view.w))
        .set("height", format!("{:.1}mm", view.h))
        .set(
            "viewBox",
            (view.x0 - PAD_MM, -view.y1 - PAD_MM, view.w, view.h),
        );
    if target_ring.len() >= 3 {
        doc = doc.add(
            Path::new()
                .set("id", "target-outline")
                .set("d", ring(target_ring))
                .set("fill", "#eeeeee")
                .set("stroke", "#888")
                .set("stroke-width", 0.4)
                .set("stroke-dasharray", "2 1"),
        );
    }
    doc = doc.add(plate(d));
    if let Some(map) = &overlay_of.stress {
        doc = doc.add(stress_map(map));
    }
    doc = doc.add(handle(d)).add(holes(d)).add(balls(d));
    if let Some(t) = d.target() {
        doc = doc.add(target_box(t));
    }
    if let Some(r) = &region {
        doc = doc.add(region_chart(
            view.x1 + PAD_MM,
            -view.y1,
            r,
            d.target(),
            predicted,
        ));
    }
    let (predicted_rect, predicted_label) = predicted_box(predicted);
    if let (Some(t), Some(o)) = (d.request.target_offset_mm, d.result.predicted_offset_mm) {
        doc = doc.add(offset_lines(t, o, predicted.length_mm));
    }
    doc = doc.add(predicted_rect).add(predicted_label).add(
        Circle::new()
            .set("cx", 0.0)
            .set("cy", 0.0)
            .set("r", 0.8)
            .set("fill", "#000"),
    );
    if let Some(b) = overlay_of.bound_mm {
        doc = doc.add(
            rect(b[0], b[2], b[1], b[3])
                .set("id", "bound")
                .set("fill", "none")
                .set("stroke", BOUND_COLOUR)
                .set("stroke-width", 0.8),
        );
    }
    let legend_y = -view.y0 + PAD_MM * 0.6 + 6.0 * 3.0;
    doc = doc.add(legend(view.x0, legend_y, &legend_items(d, overlay_of)));
    let mut lines = Group::new()
        .set("id", "captions")
        .set("font-family", "sans-serif")
        .set("font-size", 4.5);
    for (line, s) in captions(d).into_iter().enumerate() {
        lines = lines.add(
            Text::new(s)
                .set("x", view.x0)
                .set("y", -view.y0 + PAD_MM * 0.6 + 6.0 * line as f64),
        );
    }
    doc = doc.add(lines);
    let mut s = doc.to_string();
    s.push('\n');
    s
}

/// The extent of a preview's drawing and the size of its view.
///
/// # Units
/// mm, handle frame (`y` up).
struct View {
    x0: f64,
    x1: f64,
    y0: f64,
    y1: f64,
    /// Width of the view: the drawing, its margins and the chart's inset.
    w: f64,
    /// Height of the view: the drawing, its margins and the legend.
    h: f64,
}

impl View {
    /// The box holding the plate, the overlay, the target's and the
    /// predicted rectangles, and the view around it (with room for the
    /// chart when `chart`).
    fn of(d: &Design, overlay_of: &Overlay, chart: bool) -> View {
        let hl = d.controller.handle.length_mm / 2.0;
        let target_ring = overlay_of.target_outline_mm.as_deref().unwrap_or(&[]);
        let bound_pts = overlay_of
            .bound_mm
            .map(|b| vec![[b[0], b[2]], [b[1], b[3]]])
            .unwrap_or_default();
        let all = || {
            d.controller
                .outline
                .iter()
                .chain(target_ring)
                .chain(bound_pts.iter())
        };
        let (mut x0, mut x1) =
            all().fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p[0]), b.max(p[0])));
        let (mut y0, mut y1) =
            all().fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p[1]), b.max(p[1])));
        for s in d.target().into_iter().chain([d.result.predicted]) {
            x0 = x0.min(-s.width_mm / 2.0);
            x1 = x1.max(s.width_mm / 2.0);
            y0 = y0.min(-hl);
            y1 = y1.max(s.length_mm);
        }
        let inset = if chart { INSET_MM + PAD_MM } else { 0.0 };
        View {
            x0,
            x1,
            y0,
            y1,
            w: x1 - x0 + 2.0 * PAD_MM + inset,
            h: (y1 - y0 + 2.0 * PAD_MM + LEGEND_MM).max(INSET_MM + 2.0 * PAD_MM),
        }
    }
}

/// A closed path through `pts` (handle frame, drawn with `-y`).
fn ring(pts: &[[f64; 2]]) -> Data {
    let mut data = Data::new();
    for (i, p) in pts.iter().enumerate() {
        data = if i == 0 {
            data.move_to((p[0], -p[1]))
        } else {
            data.line_to((p[0], -p[1]))
        };
    }
    data.close()
}

/// The plate's outline, filled.
fn plate(d: &Design) -> Path {
    Path::new()
        .set("d", ring(&d.controller.outline))
        .set("fill", "#f3e3c3")
        .set("stroke", "#000")
        .set("stroke-width", 0.5)
}

/// The handle's rectangle, grey.
fn handle(d: &Design) -> Rectangle {
    let (hw, hl) = (
        d.controller.handle.width_mm / 2.0,
        d.controller.handle.length_mm / 2.0,
    );
    rect(-hw, -hl, hw, hl)
        .set("fill", "#9a9a9a")
        .set("fill-opacity", 0.6)
        .set("stroke", "none")
}

/// The carved squares (`id="holes"`).
fn holes(d: &Design) -> Group {
    let mut g = Group::new()
        .set("id", "holes")
        .set("fill", "#ffffff")
        .set("stroke", "#1f4e9c")
        .set("stroke-width", 0.3);
    for hole in &d.cut.holes {
        let (c, s) = (hole.center_mm, hole.side_mm / 2.0);
        g = g.add(rect(c[0] - s, c[1] - s, c[0] + s, c[1] + s));
    }
    g
}

/// The balls, or a nut's hexagons (`id="balls"`).
fn balls(d: &Design) -> Group {
    let mut g = Group::new().set("id", "balls");
    let nut = d.controller.weight.weight().hex_nut().is_some();
    for b in &d.cut.balls {
        g = if nut {
            let corners = heft_formats::Socket {
                center_mm: b.center_mm,
                diameter_mm: b.diameter_mm * 2.0 / 3f64.sqrt(),
                shape: heft_formats::SocketShape::Hexagon,
            }
            .ring(6);
            let points: Vec<String> = corners
                .iter()
                .map(|p| format!("{:.3},{:.3}", p[0], -p[1]))
                .collect();
            g.add(
                svg::node::element::Polygon::new()
                    .set("points", points.join(" "))
                    .set("fill", "#444"),
            )
        } else {
            g.add(
                Circle::new()
                    .set("cx", b.center_mm[0])
                    .set("cy", -b.center_mm[1])
                    .set("r", b.diameter_mm / 2.0)
                    .set("fill", "#444"),
            )
        };
    }
    g
}

/// The legend's entries: label, colour and how each is drawn.
fn legend_items(
    d: &Design,
    overlay_of: &Overlay,
) -> Vec<(&'static str, &'static str, &'static str)> {
    let mut items = vec![
        ("plate", "#f3e3c3", "fill"),
        ("handle (taped)", "#9a9a9a", "fill"),
        ("carved square", "#1f4e9c", "stroke"),
        (
            match d.controller.weight.weight().shape {
                crate::material::WeightShape::Ball { .. } => "ball",
                crate::material::WeightShape::HexNut(_) => "hex nut",
                crate::material::WeightShape::Shot(_) => "shot fill",
            },
            "#444",
            "fill",
        ),
    ];
    if d.target().is_some() {
        items.push(("target size", TARGET_COLOUR, "band"));
    }
    items.push(("predicted size", PREDICTED_COLOUR, "dash"));
    if overlay_of.bound_mm.is_some() {
        items.push(("bound", BOUND_COLOUR, "stroke"));
    }
    if overlay_of
        .target_outline_mm
        .as_ref()
        .is_some_and(|r| r.len() >= 3)
    {
        items.push(("target outline", "#888", "dash"));
    }
    items
}

/// The three caption lines: target and prediction, the plate's make-up,
/// the model.
fn captions(d: &Design) -> [String; 3] {
    let predicted = d.result.predicted;
    let reach = if d.is_reachable() {
        "reachable"
    } else {
        "NOT reachable"
    };
    let sizes = match d.target() {
        Some(t) => format!(
            "target {:.0} x {:.0} mm (green), predicted {:.1} x {:.1} mm (orange): {reach}",
            t.length_mm, t.width_mm, predicted.length_mm, predicted.width_mm
        ),
        None => format!(
            "no target; predicted {:.1} x {:.1} mm (orange)",
            predicted.length_mm, predicted.width_mm
        ),
    };
    let prior = match d.request.model.basis() {
        crate::document::ModelBasis::Prior => " (a prior, not measured on people)",
        crate::document::ModelBasis::Synthetic => " (fitted to SYNTHETIC data, not people)",
        crate::document::ModelBasis::Measured => "",
    };
    [
        sizes,
        format!(
            "{:.1} g, {} {}s ({}), {} carvings, {} {:.1} mm",
            d.mass_properties.mass_g,
            d.cut.balls.len(),
            d.controller.weight.weight().noun(),
            d.controller.weight.name,
            d.cut.holes.len(),
            d.controller.material.name,
            d.controller.material.thickness_mm
        ),
        format!(
            "model {} [{}]{prior}",
            d.request.model.name, d.request.model.family
        ),
    ]
}

/// Colour of the target's box.
const TARGET_COLOUR: &str = "#1a9c3a";
/// Colour of the predicted box.
const PREDICTED_COLOUR: &str = "#e07000";
/// Colour of the bound.
const BOUND_COLOUR: &str = "#7b2fbf";

/// The legend row of `items` (label, colour, how it is drawn: `fill`,
/// `stroke`, `band` or `dash`) from `(x, y)` (SVG coordinates), and the
/// scale bar on the row below, with the handle centre's dot explained.
fn legend(x: f64, y: f64, items: &[(&str, &str, &str)]) -> Group {
    let mut g = Group::new()
        .set("id", "legend")
        .set("font-family", "sans-serif")
        .set("font-size", 3.5);
    let mut cx = x;
    let (mut row_y, row_h) = (y, 6.0);
    for (label, colour, how) in items {
        let width = 8.0 + 1.9 * label.chars().count() as f64;
        if cx + width > x + 190.0 {
            cx = x;
            row_y += row_h;
        }
        let swatch = rect(cx, -row_y, cx + 5.0, -row_y + 3.0);
        let swatch = match *how {
            "fill" => swatch
                .set("fill", colour.to_string())
                .set("stroke", "#000")
                .set("stroke-width", 0.2),
            "band" => swatch
                .set("fill", "none")
                .set("stroke", colour.to_string())
                .set("stroke-opacity", 0.55)
                .set("stroke-width", 1.2),
            "dash" => swatch
                .set("fill", "none")
                .set("stroke", colour.to_string())
                .set("stroke-width", 0.5)
                .set("stroke-dasharray", "1.5 0.8"),
            _ => swatch
                .set("fill", "none")
                .set("stroke", colour.to_string())
                .set("stroke-width", 0.5),
        };
        g = g.add(swatch).add(
            Text::new(label.to_string())
                .set("x", cx + 6.5)
                .set("y", row_y - 0.4),
        );
        cx += width;
    }
    // The scale bar: SCALE_BAR_MM with ticks at both ends and the middle.
    let by = row_y + row_h + 2.0;
    let mut bar = Data::new().move_to((x, by)).line_to((x + SCALE_BAR_MM, by));
    for k in 0..3 {
        let tx = x + SCALE_BAR_MM * f64::from(k) / 2.0;
        bar = bar.move_to((tx, by - 1.5)).line_to((tx, by + 1.5));
    }
    g.add(
        Path::new()
            .set("id", "scale-bar")
            .set("d", bar)
            .set("stroke", "#000")
            .set("stroke-width", 0.4)
            .set("fill", "none"),
    )
    .add(
        Text::new(format!(
            "{SCALE_BAR_MM:.0} mm (1 unit = 1 mm); the dot is the handle centre, where sizes are measured from"
        ))
        .set("x", x + SCALE_BAR_MM + 3.0)
        .set("y", by + 1.2),
    )
}
