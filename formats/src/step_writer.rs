//! STEP (ISO 10303-21, AP214 `automotive_design`, the protocol truck's
//! writer declares) of the plate as a B-rep solid, its topology built here
//! face by face and written by truck-stepio: the bottom and top faces
//! bounded by the outline and, as inner wires, every square hole and (for a
//! laser-cut plate) every socket; a planar side face per outline and hole
//! edge; a socket's wall as two half-cylinder faces (`CYLINDRICAL_SURFACE`)
//! between `CIRCLE` edges — the circles CAD shows as arcs, not splines — or
//! a hex nut's socket as six planar faces. No
//! boolean operations, so hundreds of holes cost milliseconds.
//!
//! A printed plate's sockets are sealed cavities: each is a void of the
//! solid (`BREP_WITH_VOIDS`), a closed shell of a floor, a roof and the
//! socket's walls, faces turned into the void.
//!
//! truck's writer leaves the header's `FILE_NAME` malformed (author and
//! organization as nested lists, which OpenCASCADE reports as unresolved
//! references) and names `ISO-10303-042` as the `FILE_SCHEMA`, which is no
//! schema of a protocol; heft writes both lines itself, the schema as
//! AP214's `AUTOMOTIVE_DESIGN { 1 0 10303 214 1 1 1 1 }`.
//!
//! # Units
//! mm (`SI_UNIT(.MILLI.,.METRE.)`), handle frame; the plate spans
//! `z ∈ [−t/2, t/2]`.

use crate::{ExportOptions, Exporter, FormatError, Part, Point, Socket, SocketShape};
use std::fmt::{Formatter, Result as FmtResult};
use std::io::Write;
use truck_modeling::{Line, Plane, Point3, Vector3};
use truck_stepio::out::{
    self, ConstStepLength, DisplayByStep, FloatDisplay, StepCurve, StepLength, StepSurface,
    VectorAsDirection,
};

/// The STEP exporter.
pub struct Step;

/// The `FILE_SCHEMA` of AP214, the protocol the file declares.
pub const FILE_SCHEMA: &str = "FILE_SCHEMA(('AUTOMOTIVE_DESIGN { 1 0 10303 214 1 1 1 1 }'));";

/// Consecutive outline points closer than this are merged, mm.
const MERGE_MM: f64 = 1e-6;

/// An edge's geometry.
#[derive(Clone, Debug)]
pub enum Curve {
    /// A straight edge.
    Line(Line<Point3>),
    /// A circle about a `z`-parallel axis, counter-clockwise seen from `+z`
    /// (`CIRCLE`, its reference direction `+x`); an edge on it is the arc
    /// from its front vertex to its back vertex in that sense.
    Circle {
        /// Centre, mm.
        centre: Point3,
        /// Radius, mm.
        radius_mm: f64,
    },
}

/// A face's geometry.
#[derive(Clone, Debug)]
pub enum Surface {
    /// A plane (its normal the face's).
    Plane(Plane),
    /// A cylinder about a `z`-parallel axis (`CYLINDRICAL_SURFACE`, whose
    /// normal points away from the axis); `inward` faces point toward the
    /// axis (a hole's or a cavity's wall).
    Cylinder {
        /// A point of the axis, mm.
        centre: Point3,
        /// Radius, mm.
        radius_mm: f64,
        /// Whether the face's normal points toward the axis.
        inward: bool,
    },
}

/// `AXIS2_PLACEMENT_3D` at `centre` with axis `+z` and reference `+x`, and
/// its point and directions: four lines from `idx`.
fn z_placement(idx: usize, centre: Point3, f: &mut Formatter<'_>) -> FmtResult {
    let (loc, axis, reference) = (idx + 1, idx + 2, idx + 3);
    writeln!(
        f,
        "#{idx} = AXIS2_PLACEMENT_3D('', #{loc}, #{axis}, #{reference});"
    )?;
    DisplayByStep::fmt(&centre, loc, f)?;
    DisplayByStep::fmt(&VectorAsDirection(Vector3::unit_z()), axis, f)?;
    DisplayByStep::fmt(&VectorAsDirection(Vector3::unit_x()), reference, f)
}

impl DisplayByStep for Curve {
    fn fmt(&self, idx: usize, f: &mut Formatter<'_>) -> FmtResult {
        match self {
            Curve::Line(l) => DisplayByStep::fmt(l, idx, f),
            Curve::Circle { centre, radius_mm } => {
                writeln!(
                    f,
                    "#{idx} = CIRCLE('', #{}, {});",
                    idx + 1,
                    FloatDisplay(*radius_mm)
                )?;
                z_placement(idx + 1, *centre, f)
            }
        }
    }
}

impl StepLength for Curve {
    fn step_length(&self) -> usize {
        match self {
            Curve::Line(_) => Line::<Point3>::LENGTH,
            Curve::Circle { .. } => 5,
        }
    }
}

impl StepCurve for Curve {}

impl DisplayByStep for Surface {
    fn fmt(&self, idx: usize, f: &mut Formatter<'_>) -> FmtResult {
        match self {
            Surface::Plane(p) => DisplayByStep::fmt(p, idx, f),
            Surface::Cylinder {
                centre, radius_mm, ..
            } => {
                writeln!(
                    f,
                    "#{idx} = CYLINDRICAL_SURFACE('', #{}, {});",
                    idx + 1,
                    FloatDisplay(*radius_mm)
                )?;
                z_placement(idx + 1, *centre, f)
            }
        }
    }
}

impl StepLength for Surface {
    fn step_length(&self) -> usize {
        match self {
            Surface::Plane(_) => Plane::LENGTH,
            Surface::Cylinder { .. } => 5,
        }
    }
}

impl StepSurface for Surface {
    fn same_sense(&self) -> bool {
        !matches!(self, Surface::Cylinder { inward: true, .. })
    }
}

type Vertex = truck_topology::Vertex<Point3>;
type Edge = truck_topology::Edge<Point3, Curve>;
type Wire = truck_topology::Wire<Point3, Curve>;
type Face = truck_topology::Face<Point3, Curve, Surface>;
type Shell = truck_topology::Shell<Point3, Curve, Surface>;
/// The plate as a B-rep of lines, circles, planes and cylinders.
pub type Solid = truck_topology::Solid<Point3, Curve, Surface>;

fn invalid(what: &str, e: impl std::fmt::Display) -> FormatError {
    FormatError::InvalidPart(format!("STEP: {what}: {e}"))
}

fn line(a: &Vertex, b: &Vertex) -> Edge {
    Edge::new(a, b, Curve::Line(Line(a.point(), b.point())))
}

/// The plane through `o` spanned by `u` then `v` (normal `u × v`).
fn plane(o: Point3, u: Vector3, v: Vector3) -> Surface {
    Surface::Plane(Plane::new(o, o + u, o + v))
}

fn face(wires: Vec<Wire>, surface: Surface, what: &str) -> Result<Face, FormatError> {
    Face::try_new(wires, surface).map_err(|e| invalid(what, e))
}

/// A ring swept from `z0` to `z1`: its bottom and top edges (each from
/// point `i` to `i + 1`, counter-clockwise), and its side faces.
struct Prism {
    bottom: Vec<Edge>,
    top: Vec<Edge>,
    sides: Vec<Face>,
}

impl Prism {
    /// The bottom loop, counter-clockwise seen from `+z`.
    fn bottom_ccw(&self) -> Wire {
        self.bottom.iter().cloned().collect()
    }
    /// The bottom loop, clockwise seen from `+z`.
    fn bottom_cw(&self) -> Wire {
        self.bottom.iter().rev().map(Edge::inverse).collect()
    }
    /// The top loop, counter-clockwise seen from `+z`.
    fn top_ccw(&self) -> Wire {
        self.top.iter().cloned().collect()
    }
    /// The top loop, clockwise seen from `+z`.
    fn top_cw(&self) -> Wire {
        self.top.iter().rev().map(Edge::inverse).collect()
    }
}

/// The counter-clockwise polygon `ring` swept from `z0` to `z1`; the side
/// faces point away from the ring's inside when `outer`, into it otherwise
/// (a hole's walls).
fn polygon_prism(ring: &[Point], z0: f64, z1: f64, outer: bool) -> Result<Prism, FormatError> {
    let n = ring.len();
    let lo: Vec<Vertex> = ring
        .iter()
        .map(|p| Vertex::new(Point3::new(p[0], p[1], z0)))
        .collect();
    let hi: Vec<Vertex> = ring
        .iter()
        .map(|p| Vertex::new(Point3::new(p[0], p[1], z1)))
        .collect();
    let bottom: Vec<Edge> = (0..n).map(|i| line(&lo[i], &lo[(i + 1) % n])).collect();
    let top: Vec<Edge> = (0..n).map(|i| line(&hi[i], &hi[(i + 1) % n])).collect();
    let up: Vec<Edge> = (0..n).map(|i| line(&lo[i], &hi[i])).collect();
    let mut sides = Vec::with_capacity(n);
    for i in 0..n {
        let j = (i + 1) % n;
        let (a, b) = (lo[i].point(), lo[j].point());
        let along = b - a;
        let height = Vector3::new(0.0, 0.0, z1 - z0);
        let (wire, surface): (Wire, Surface) = if outer {
            (
                vec![
                    bottom[i].clone(),
                    up[j].clone(),
                    top[i].inverse(),
                    up[i].inverse(),
                ]
                .into(),
                plane(a, along, height),
            )
        } else {
            (
                vec![
                    bottom[i].inverse(),
                    up[i].clone(),
                    top[i].clone(),
                    up[j].inverse(),
                ]
                .into(),
                plane(a, height, along),
            )
        };
        sides.push(face(vec![wire], surface, "a side face")?);
    }
    Ok(Prism { bottom, top, sides })
}

/// The circle of radius `r` about `c` swept from `z0` to `z1` as two half
/// cylinders whose faces point toward the axis (a socket's or a cavity's
/// wall); its edges are two half arcs at each end.
fn circle_prism(c: Point, r: f64, z0: f64, z1: f64) -> Result<Prism, FormatError> {
    let at = |x: f64, z: f64| Vertex::new(Point3::new(c[0] + x, c[1], z));
    let (lo, hi) = ([at(r, z0), at(-r, z0)], [at(r, z1), at(-r, z1)]);
    let arc = |a: &Vertex, b: &Vertex, z: f64| {
        Edge::new(
            a,
            b,
            Curve::Circle {
                centre: Point3::new(c[0], c[1], z),
                radius_mm: r,
            },
        )
    };
    let bottom = vec![arc(&lo[0], &lo[1], z0), arc(&lo[1], &lo[0], z0)];
    let top = vec![arc(&hi[0], &hi[1], z1), arc(&hi[1], &hi[0], z1)];
    let up = [line(&lo[0], &hi[0]), line(&lo[1], &hi[1])];
    let wall = Surface::Cylinder {
        centre: Point3::new(c[0], c[1], z0),
        radius_mm: r,
        inward: true,
    };
    let mut sides = Vec::with_capacity(2);
    for i in 0..2 {
        let j = (i + 1) % 2;
        let wire: Wire = vec![
            bottom[i].inverse(),
            up[i].clone(),
            top[i].clone(),
            up[j].inverse(),
        ]
        .into();
        sides.push(face(vec![wire], wall.clone(), "a socket's wall")?);
    }
    Ok(Prism { bottom, top, sides })
}

/// A socket's wall from `z0` to `z1`, facing into the socket: a circle's
/// two half cylinders, or a hexagon's six planes.
fn socket_prism(s: &Socket, z0: f64, z1: f64) -> Result<Prism, FormatError> {
    match s.shape {
        SocketShape::Circle => circle_prism(s.center_mm, s.diameter_mm / 2.0, z0, z1),
        SocketShape::Hexagon => polygon_prism(&s.ring(6), z0, z1, false),
    }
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
    let ring = outline_ring(part);
    if ring.len() < 3 {
        return Err(FormatError::InvalidPart(
            "STEP: the outline has fewer than 3 distinct points".into(),
        ));
    }
    let t = part.thickness_mm;
    let (z0, z1) = (-t / 2.0, t / 2.0);
    let outer = polygon_prism(&ring, z0, z1, true)?;
    let mut holes = Vec::with_capacity(part.holes.len() + part.sockets.len());
    for h in &part.holes {
        holes.push(polygon_prism(&h.corners(), z0, z1, false)?);
    }
    if part.printed.is_none() {
        for s in &part.sockets {
            holes.push(socket_prism(s, z0, z1)?);
        }
    }
    // Bottom (normal −z): the outline clockwise, the holes counter-clockwise.
    let mut bottom = vec![outer.bottom_cw()];
    bottom.extend(holes.iter().map(Prism::bottom_ccw));
    // Top (normal +z): the outline counter-clockwise, the holes clockwise.
    let mut top = vec![outer.top_ccw()];
    top.extend(holes.iter().map(Prism::top_cw));
    let mut faces = vec![
        face(
            bottom,
            plane(
                Point3::new(0.0, 0.0, z0),
                Vector3::unit_x(),
                -Vector3::unit_y(),
            ),
            "the plate's bottom face",
        )?,
        face(
            top,
            plane(
                Point3::new(0.0, 0.0, z1),
                Vector3::unit_x(),
                Vector3::unit_y(),
            ),
            "the plate's top face",
        )?,
    ];
    faces.extend(outer.sides);
    for h in holes {
        faces.extend(h.sides);
    }
    let mut shells = vec![Shell::from(faces)];
    if let Some(p) = &part.printed {
        let (floor, roof) = (z0 + p.cavity_floor_mm, z0 + p.cavity_top_mm);
        for s in &part.sockets {
            let c = s.center_mm;
            let cavity = socket_prism(s, floor, roof)?;
            // Facing into the void: the floor up, the roof down.
            let mut void = vec![
                face(
                    vec![cavity.bottom_ccw()],
                    plane(
                        Point3::new(c[0], c[1], floor),
                        Vector3::unit_x(),
                        Vector3::unit_y(),
                    ),
                    "a cavity's floor",
                )?,
                face(
                    vec![cavity.top_cw()],
                    plane(
                        Point3::new(c[0], c[1], roof),
                        Vector3::unit_x(),
                        -Vector3::unit_y(),
                    ),
                    "a cavity's roof",
                )?,
            ];
            void.extend(cavity.sides);
            shells.push(Shell::from(void));
        }
    }
    Solid::try_new(shells).map_err(|e| invalid("the plate", e))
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
        } else if line.starts_with("FILE_SCHEMA(") {
            FILE_SCHEMA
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
        assert!(
            text.lines().any(|l| l == FILE_SCHEMA),
            "the protocol's schema"
        );
        assert!(!text.contains("ISO-10303-042"));
        // Each socket: two half circles at each end, two half cylinders.
        assert_eq!(text.matches("= CIRCLE(").count(), 4 * part.sockets.len());
        assert_eq!(
            text.matches("= CYLINDRICAL_SURFACE(").count(),
            2 * part.sockets.len()
        );
        assert!(!text.contains("B_SPLINE"), "no spline");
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

    #[test]
    fn a_nut_socket_is_six_planar_walls() {
        let part = crate::tests::nut_sample_part();
        let s = solid(&part).unwrap();
        let faces = s.boundaries()[0].len();
        // Top and bottom, a wall per outline edge, 4 per square, 6 per hexagon.
        assert_eq!(
            faces,
            2 + part.outline.len() + 4 * part.holes.len() + 6 * part.sockets.len()
        );
        let text = step_text(&part, &ExportOptions::default()).unwrap();
        assert!(!text.contains("= CIRCLE("));
        assert!(!text.contains("CYLINDRICAL_SURFACE"));
    }
}
