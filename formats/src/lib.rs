//! heft-formats: the neutral fabrication model of a controller plate.
//!
//! A [`Part`] is what a laser cutter or a printer needs and nothing more: the
//! outline, the square holes, the circular ball sockets, the balls, the
//! thickness, the names of the material and the weight, and labels. It knows
//! nothing of perception or optimization; the heft crate builds it from a
//! design.
//!
//! # Units
//! Millimetres, in the handle frame of heft's ARCHITECTURE.md (origin at the
//! handle's centre on the mid-plane, `y` toward the tip, `z` normal).

#![warn(missing_docs)]

pub mod dxf_writer;
pub mod kerf;
pub mod layers;
pub mod marks;
pub mod mesh;
pub mod pdf_sheet;
pub mod placement;
pub mod plane;
pub mod print_settings;
pub mod step_writer;
pub mod stl_writer;
pub mod stroke_font;
pub mod svg_writer;
pub mod threemf_writer;

use serde::{Deserialize, Serialize};
use std::io::Write;

/// A coordinate as the `f32` that STL and PDF store: the nearest `f32`
/// (relative error ≤ 6e-8, far below a laser's or printer's resolution).
#[expect(
    clippy::cast_possible_truncation,
    reason = "the formats store f32; rounding to the nearest is the intent"
)]
pub(crate) fn single(x: f64) -> f32 {
    x as f32
}

/// Errors of the writers.
#[derive(Debug, thiserror::Error)]
pub enum FormatError {
    /// The underlying writer failed.
    #[error("I/O: {0}")]
    Io(#[from] std::io::Error),
    /// A format library refused the data.
    #[error("{format}: {message}")]
    Encode {
        /// The format.
        format: &'static str,
        /// What went wrong.
        message: String,
    },
    /// The part cannot be written (e.g. kerf compensation consumed a hole).
    #[error("invalid part: {0}")]
    InvalidPart(String),
}

/// DXF versions the DXF writer can target.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum DxfVersion {
    /// AutoCAD R12: POLYLINE entities, for old cutters.
    R12,
    /// AutoCAD 2000: LWPOLYLINE; the default.
    #[default]
    R2000,
    /// AutoCAD 2007.
    R2007,
}

/// Paper sizes of the assembly sheet.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Paper {
    /// ISO A4, 210 × 297 mm; the default.
    #[default]
    A4,
    /// US Letter, 215.9 × 279.4 mm.
    Letter,
}

impl Paper {
    /// `(width_mm, height_mm)`, portrait.
    pub fn size_mm(self) -> (f64, f64) {
        match self {
            Paper::A4 => (210.0, 297.0),
            Paper::Letter => (215.9, 279.4),
        }
    }
}

/// How the laser files write the ball numbers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum LabelStyle {
    /// Single-stroke polylines (no font needed); the default.
    #[default]
    Paths,
    /// Text entities (DXF `TEXT`, SVG `<text>`).
    Text,
    /// No numbers on the plate.
    Off,
}

impl LabelStyle {
    /// The style of a text that is always written (the scale bar's length):
    /// paths when the ball numbers are off.
    pub fn written(self) -> Self {
        match self {
            LabelStyle::Off => LabelStyle::Paths,
            style => style,
        }
    }
}

/// Default segments of a socket circle in meshes.
pub const DEFAULT_CIRCLE_SEGMENTS: usize = 48;

/// Options of the writers.
#[derive(Debug, Clone, PartialEq)]
pub struct ExportOptions {
    /// Laser kerf, mm: cut formats (DXF, SVG) grow the outline and shrink the
    /// holes by half of it; default 0 (no compensation).
    pub kerf_mm: f64,
    /// DXF version; default R2000.
    pub dxf_version: DxfVersion,
    /// Paper of the assembly sheet; default A4.
    pub paper: Paper,
    /// Segments of a socket circle in STL and 3MF meshes; default 48.
    pub circle_segments: usize,
    /// How the laser files write the ball numbers; default paths.
    pub labels: LabelStyle,
    /// Whether the laser files score a scale bar on the handle; default true.
    pub scale_bar: bool,
    /// When the files say they were written, seconds since 1970 UTC (for
    /// reproducible files, e.g. from `SOURCE_DATE_EPOCH`); default none:
    /// the time of writing.
    pub written_at_unix_s: Option<i64>,
    /// The printer's bed the 3MF's build item is placed on (turned and
    /// centred by [`placement::place`]) and the sheet names; default none:
    /// the part as drawn, its handle at the origin.
    pub bed: Option<placement::Bed>,
}

impl ExportOptions {
    /// The time the files say they were written: [`Self::written_at_unix_s`]
    /// or now.
    pub fn written_at(&self) -> chrono::DateTime<chrono::Utc> {
        self.written_at_unix_s
            .and_then(|s| chrono::DateTime::from_timestamp(s, 0))
            .unwrap_or_else(chrono::Utc::now)
    }
}

impl Default for ExportOptions {
    fn default() -> Self {
        ExportOptions {
            kerf_mm: 0.0,
            dxf_version: DxfVersion::default(),
            paper: Paper::default(),
            circle_segments: DEFAULT_CIRCLE_SEGMENTS,
            labels: LabelStyle::default(),
            scale_bar: true,
            written_at_unix_s: None,
            bed: None,
        }
    }
}

/// A file format heft can write.
pub trait Exporter: Sync {
    /// Name on the command line, e.g. `dxf`.
    fn name(&self) -> &'static str;
    /// File name it writes, e.g. `controller.dxf`.
    fn file_name(&self) -> &'static str;
    /// Writes `part` to `w`.
    fn write(
        &self,
        part: &Part,
        options: &ExportOptions,
        w: &mut dyn Write,
    ) -> Result<(), FormatError>;
}

/// The registry of exporters, in the order they are written.
pub const EXPORTERS: &[&dyn Exporter] = &[
    &dxf_writer::Dxf,
    &svg_writer::Svg,
    &stl_writer::Stl,
    &threemf_writer::ThreeMf,
    &pdf_sheet::Pdf,
    &step_writer::Step,
];

/// The exporter called `name`.
pub fn exporter(name: &str) -> Option<&'static dyn Exporter> {
    EXPORTERS.iter().copied().find(|e| e.name() == name)
}

/// A point `[x_mm, y_mm]`.
pub type Point = [f64; 2];

/// A square hole, axis-aligned.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SquareHole {
    /// Centre, mm.
    pub center_mm: Point,
    /// Side, mm.
    pub side_mm: f64,
}

impl SquareHole {
    /// The corners, counter-clockwise from the lower left, mm.
    pub fn corners(&self) -> [Point; 4] {
        let (c, s) = (self.center_mm, self.side_mm / 2.0);
        [
            [c[0] - s, c[1] - s],
            [c[0] + s, c[1] - s],
            [c[0] + s, c[1] + s],
            [c[0] - s, c[1] + s],
        ]
    }

    /// The box `[x0, y0, x1, y1]`, mm.
    pub fn bbox(&self) -> [f64; 4] {
        let (c, s) = (self.center_mm, self.side_mm / 2.0);
        [c[0] - s, c[1] - s, c[0] + s, c[1] + s]
    }
}

/// The shape of a socket.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SocketShape {
    /// A circle of the socket's diameter: it holds a ball.
    #[default]
    Circle,
    /// A regular hexagon whose corners lie on the circle of the socket's
    /// diameter, two of them on the line through its centre parallel to `x`
    /// (its flats parallel to `x`): it holds a hex nut.
    Hexagon,
}

impl SocketShape {
    /// Whether this is the circle (the default, not written to JSON).
    pub fn is_circle(&self) -> bool {
        *self == SocketShape::Circle
    }
}

/// A through hole (or a printed plate's sealed cavity) that holds a ball or
/// a hex nut.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Socket {
    /// Centre, mm.
    pub center_mm: Point,
    /// Diameter of the circle, or of the hexagon's corners (across
    /// corners), mm.
    pub diameter_mm: f64,
    /// Circle or hexagon; default circle.
    #[serde(default, skip_serializing_if = "SocketShape::is_circle")]
    pub shape: SocketShape,
}

impl Socket {
    /// A circular socket.
    pub fn circle(center_mm: Point, diameter_mm: f64) -> Self {
        Socket {
            center_mm,
            diameter_mm,
            shape: SocketShape::Circle,
        }
    }

    /// The socket's width across flats, mm: a hexagon's `d √3 / 2`, a
    /// circle's diameter.
    pub fn across_flats_mm(&self) -> f64 {
        match self.shape {
            SocketShape::Circle => self.diameter_mm,
            SocketShape::Hexagon => self.diameter_mm * 3f64.sqrt() / 2.0,
        }
    }

    /// Area, mm²: `π d² / 4`, or the hexagon's `3 √3 d² / 8`.
    pub fn area_mm2(&self) -> f64 {
        match self.shape {
            SocketShape::Circle => std::f64::consts::PI * self.diameter_mm * self.diameter_mm / 4.0,
            SocketShape::Hexagon => 3.0 * 3f64.sqrt() * self.diameter_mm * self.diameter_mm / 8.0,
        }
    }

    /// The boundary, counter-clockwise: the hexagon's 6 corners (from the
    /// one on `+x`), or a circle of `circle_segments` corners on it.
    pub fn ring(&self, circle_segments: usize) -> Vec<Point> {
        let n = match self.shape {
            SocketShape::Circle => circle_segments.max(3),
            SocketShape::Hexagon => 6,
        };
        let (c, r) = (self.center_mm, self.diameter_mm / 2.0);
        (0..n)
            .map(|i| {
                let a = std::f64::consts::TAU * i as f64 / n as f64;
                [c[0] + r * a.cos(), c[1] + r * a.sin()]
            })
            .collect()
    }
}

/// A ball (or a hex nut, in a hexagonal socket) pressed into a socket,
/// centred on the mid-plane.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Ball {
    /// Number on the assembly sheet, from 1.
    pub number: usize,
    /// Centre, mm.
    pub center_mm: Point,
    /// Diameter of a ball, or a nut's width across flats, mm.
    pub diameter_mm: f64,
}

/// A printed plate's sealed ball cavities and the pause that fills them.
/// Heights are from the bed (the plate's bottom face); the plate spans
/// `z ∈ [−t/2, t/2]` in the handle frame, so a height `h` is `z = h − t/2`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Printed {
    /// Floor of every cavity, mm from the bed.
    pub cavity_floor_mm: f64,
    /// Top of every cavity, mm from the bed.
    pub cavity_top_mm: f64,
    /// Top of the first layer that bridges the cavities, mm from the bed:
    /// the print pauses before it (the slicers' `print_z`).
    pub pause_z_mm: f64,
    /// The 1-based number of that layer.
    pub pause_layer: u32,
    /// Layer height, mm.
    pub layer_height_mm: f64,
    /// First layer height, mm.
    pub first_layer_height_mm: f64,
}

/// A flat part to cut or print.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Part {
    /// Outer boundary, counter-clockwise, mm.
    pub outline: Vec<Point>,
    /// Square holes.
    pub holes: Vec<SquareHole>,
    /// Ball sockets.
    pub sockets: Vec<Socket>,
    /// Balls.
    pub balls: Vec<Ball>,
    /// Plate thickness, mm.
    pub thickness_mm: f64,
    /// Plate material name.
    pub material: String,
    /// Ball weight name.
    pub weight: String,
    /// Summary lines (title, target, predicted, mass, model) for the writers to print.
    pub labels: Vec<String>,
    /// Plate material density, g/cm³ (for mass properties in the sheet and tests).
    pub density_g_per_cm3: f64,
    /// The handle, `[x0, y0, x1, y1]` mm: nothing is cut there; it is taped.
    pub handle_rect_mm: [f64; 4],
    /// For a printed plate, its sealed cavities: the sockets are closed
    /// cylinders between these heights instead of through holes.
    #[serde(default)]
    pub printed: Option<Printed>,
    /// Whether the balls are pressed into press-fit sockets (else glued).
    #[serde(default)]
    pub press_fit: bool,
    /// The hex nut every socket holds, when the weights are nuts; none for
    /// balls.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub nut: Option<NutSize>,
    /// The shot every (printed) cavity is filled with, when the weights are
    /// shot; none otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shot: Option<ShotSize>,
}

/// A cavity's fill of shot, as the sheet needs it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ShotSize {
    /// Height of the fill, mm.
    pub fill_height_mm: f64,
    /// Mass of one cavity's fill, g.
    pub mass_g: f64,
    /// Whether that mass was weighed (else estimated from a packing).
    pub weighed: bool,
}

/// A hex nut's size, as the writers and the sheet need it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct NutSize {
    /// Width across flats, mm.
    pub across_flats_mm: f64,
    /// Thickness, mm.
    pub thickness_mm: f64,
}

impl Part {
    /// What one weight is called: "ball", "nut" or "shot fill".
    pub fn weight_noun(&self) -> &'static str {
        if self.nut.is_some() {
            "nut"
        } else if self.shot.is_some() {
            "shot fill"
        } else {
            "ball"
        }
    }

    /// A weight's height through the plate: a ball's diameter, a nut's
    /// thickness, a fill's height, mm (0 without weights).
    pub fn weight_height_mm(&self) -> f64 {
        match (self.nut, self.shot) {
            (Some(n), _) => n.thickness_mm,
            (None, Some(s)) => s.fill_height_mm,
            (None, None) => self.balls.first().map_or(0.0, |b| b.diameter_mm),
        }
    }

    /// Bounding box `[x0, y0, x1, y1]` of the outline, mm.
    pub fn bbox(&self) -> [f64; 4] {
        self.outline
            .iter()
            .fold([f64::MAX, f64::MAX, f64::MIN, f64::MIN], |b, p| {
                [
                    b[0].min(p[0]),
                    b[1].min(p[1]),
                    b[2].max(p[0]),
                    b[3].max(p[1]),
                ]
            })
    }

    /// Outline area minus holes and sockets, mm² (shoelace formula; the
    /// holes and sockets lie inside the outline and apart).
    pub fn net_area_mm2(&self) -> f64 {
        let n = self.outline.len();
        let outer: f64 = (0..n)
            .map(|i| {
                let (a, b) = (self.outline[i], self.outline[(i + 1) % n]);
                a[0] * b[1] - b[0] * a[1]
            })
            .sum::<f64>()
            .abs()
            / 2.0;
        let holes: f64 = self.holes.iter().map(|h| h.side_mm * h.side_mm).sum();
        let sockets: f64 = self.sockets.iter().map(Socket::area_mm2).sum();
        outer - holes - sockets
    }

    /// Volume of the plate's material, mm³: the net area through the
    /// thickness, less (for a printed plate) the sealed cavities instead of
    /// through sockets.
    pub fn volume_mm3(&self) -> f64 {
        let net = self.net_area_mm2() * self.thickness_mm;
        match &self.printed {
            None => net,
            Some(p) => {
                let sockets: f64 = self.sockets.iter().map(Socket::area_mm2).sum();
                net + sockets * (self.thickness_mm - (p.cavity_top_mm - p.cavity_floor_mm))
            }
        }
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A small part: a 60 × 120 mm plate with a handle, two squares, two balls.
    pub(crate) fn sample_part() -> Part {
        Part {
            outline: vec![
                [-15.0, -40.0],
                [15.0, -40.0],
                [15.0, 40.0],
                [30.0, 40.0],
                [30.0, 120.0],
                [-30.0, 120.0],
                [-30.0, 40.0],
                [-15.0, 40.0],
            ],
            holes: vec![
                SquareHole {
                    center_mm: [-15.0, 60.0],
                    side_mm: 9.0,
                },
                SquareHole {
                    center_mm: [15.0, 60.0],
                    side_mm: 9.0,
                },
            ],
            sockets: vec![
                Socket::circle([-15.0, 100.0], 9.1),
                Socket::circle([15.0, 100.0], 9.1),
            ],
            balls: vec![
                Ball {
                    number: 1,
                    center_mm: [-15.0, 100.0],
                    diameter_mm: 9.0,
                },
                Ball {
                    number: 2,
                    center_mm: [15.0, 100.0],
                    diameter_mm: 9.0,
                },
            ],
            thickness_mm: 5.5,
            material: "mdf-5.5".into(),
            weight: "lead-9".into(),
            labels: vec!["target 200 x 100 mm".into()],
            density_g_per_cm3: 0.75,
            handle_rect_mm: [-15.0, -40.0, 15.0, 40.0],
            printed: None,
            press_fit: false,
            nut: None,
            shot: None,
        }
    }

    /// [`sample_part`] with M6 nuts (10 mm across flats, 5.2 mm thick) in
    /// hexagonal sockets 10.1 mm across flats.
    pub(crate) fn nut_sample_part() -> Part {
        let mut part = sample_part();
        for s in &mut part.sockets {
            s.shape = SocketShape::Hexagon;
            s.diameter_mm = 10.1 * 2.0 / 3f64.sqrt();
        }
        for b in &mut part.balls {
            b.diameter_mm = 10.0;
        }
        part.weight = "nut-m6".into();
        part.nut = Some(NutSize {
            across_flats_mm: 10.0,
            thickness_mm: 5.2,
        });
        part
    }

    /// [`sample_part`] printed: 11.8 mm thick, its sockets sealed cavities
    /// from 1.2 to 10.6 mm, the pause before layer 54 at 10.8 mm.
    pub(crate) fn printed_sample_part() -> Part {
        Part {
            thickness_mm: 11.8,
            printed: Some(Printed {
                cavity_floor_mm: 1.2,
                cavity_top_mm: 10.6,
                pause_z_mm: 10.8,
                pause_layer: 54,
                layer_height_mm: 0.2,
                first_layer_height_mm: 0.2,
            }),
            ..sample_part()
        }
    }

    #[test]
    fn net_area_subtracts_holes_and_sockets() {
        let part = sample_part();
        let expected =
            30.0 * 80.0 + 60.0 * 80.0 - 2.0 * 81.0 - 2.0 * std::f64::consts::PI * 4.55 * 4.55;
        assert!((part.net_area_mm2() - expected).abs() < 1e-9);
    }

    #[test]
    fn registry_names_are_unique_and_found() {
        for e in EXPORTERS {
            assert_eq!(exporter(e.name()).unwrap().file_name(), e.file_name());
        }
        assert!(exporter("step").is_some());
        assert!(exporter("iges").is_none());
    }
}
