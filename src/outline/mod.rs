//! Controller outlines with their handle: built-in templates, JSON and SVG files.
//!
//! An outline is one closed ring in the handle frame (counter-clockwise,
//! mm), mirror-symmetric about the `y` axis (unless read for an asymmetric
//! design, [`Symmetry::None`]), with the handle the rectangle
//! `|x| ≤ width/2, |y| ≤ length/2` inside it.
//!
//! # File formats
//! - JSON: `{"name", "description"?, "handle": {"width_mm", "length_mm"},
//!   "outline": [[x, y], …]}`.
//! - SVG: the first `<polygon>`, `<polyline>` or `<path>` (lines and curves,
//!   curves flattened); one user unit is 1 mm, the origin is the handle's
//!   centre and, SVG's `y` pointing down, the handle frame's `y` is `-y_svg`.
//!   The handle size comes from `--handle-size` (default 30 × 100 mm).

pub mod bound;
pub mod size;
pub mod symmetry;

pub use bound::Bound;
pub use size::{ShapeSize, MAX_TARGET_MM};
pub use symmetry::Symmetry;

use crate::error::{Error, Field, Result};
use crate::geometry::offset::xor_area;
use crate::geometry::polygon::{
    bbox, ccw, first_self_intersection, mirror_x, rect_inside_region, Bbox,
};
use crate::geometry::{AreaMoments, Point, Ring};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Built-in outlines: `(name, JSON)`.
pub const BUILTIN_OUTLINES: &[(&str, &str)] = &[
    (
        "paper-frame",
        include_str!("../../templates/outlines/paper-frame.json"),
    ),
    (
        "paper-sample",
        include_str!("../../templates/outlines/paper-sample.json"),
    ),
    (
        "side-frame",
        include_str!("../../templates/outlines/side-frame.json"),
    ),
];

/// Default handle for outlines that do not give one (the paper's sample
/// controllers: 30 mm wide, 100 mm long).
pub const DEFAULT_HANDLE: Handle = Handle {
    width_mm: 30.0,
    length_mm: 100.0,
};
/// Most vertices an outline may have.
pub const MAX_VERTICES: usize = 20_000;
/// Largest outline extent, mm.
pub const MAX_EXTENT_MM: f64 = 3000.0;
/// Largest relative area of `outline XOR mirror(outline)` accepted as symmetric.
pub const SYMMETRY_TOLERANCE: f64 = 0.005;
/// Slack in the handle's fit, mm: clipper2's resolution (1 µm) after offsets
/// and unions, so a handle as wide as its neck still fits.
pub const HANDLE_FIT_TOLERANCE_MM: f64 = 1e-3;

fn shrink(r: Bbox, d: f64) -> Bbox {
    [r[0] + d, r[1] + d, r[2] - d, r[3] - d]
}

/// Largest outline file heft reads, bytes.
const MAX_FILE_BYTES: u64 = 16 << 20;

/// The handle: a rectangle centred on the origin, long along `y`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Handle {
    /// Extent along `x`, mm.
    pub width_mm: f64,
    /// Extent along `y`, mm.
    pub length_mm: f64,
}

impl Handle {
    /// The handle rectangle `[x0, y0, x1, y1]`.
    pub fn rect(&self) -> Bbox {
        [
            -self.width_mm / 2.0,
            -self.length_mm / 2.0,
            self.width_mm / 2.0,
            self.length_mm / 2.0,
        ]
    }

    /// Parses a handle size `WxL` in mm (e.g. `30x100`), naming `field` in
    /// errors; the outline it is used with checks that it fits.
    pub fn parse(text: &str, field: impl Into<Field>) -> Result<Self> {
        let (w, l) = crate::parse::pair(text, field, "WxL in mm, e.g. 30x100")?;
        Ok(Handle {
            width_mm: w,
            length_mm: l,
        })
    }
}

/// A validated controller outline.
#[derive(Debug, Clone, PartialEq)]
pub struct Outline {
    /// Where it came from (template name or file path).
    pub name: String,
    /// CCW ring, mm.
    pub ring: Ring,
    /// The handle.
    pub handle: Handle,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct OutlineFile {
    name: Option<String>,
    #[serde(default)]
    #[allow(dead_code)]
    description: Option<String>,
    handle: Handle,
    outline: Vec<[f64; 2]>,
}

impl Outline {
    /// Names of the built-in outlines.
    pub(crate) fn builtin_names() -> Vec<&'static str> {
        BUILTIN_OUTLINES.iter().map(|(n, _)| *n).collect()
    }

    /// A built-in outline by name, or a `.json` / `.svg` file by path.
    /// `handle` overrides the handle size.
    pub fn resolve(name_or_path: &str, handle: Option<Handle>) -> Result<Self> {
        Self::resolve_for(name_or_path, handle, Symmetry::Mirror)
    }

    /// [`Outline::resolve`] for a design of `symmetry`: an outline for
    /// [`Symmetry::None`] need not be mirror-symmetric.
    pub fn resolve_for(
        name_or_path: &str,
        handle: Option<Handle>,
        symmetry: Symmetry,
    ) -> Result<Self> {
        if let Some((_, json)) = BUILTIN_OUTLINES.iter().find(|(n, _)| *n == name_or_path) {
            return Self::from_json_for(json, Path::new(name_or_path), handle, symmetry);
        }
        let path = Path::new(name_or_path);
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("json") | Some("svg") if !path.exists() => {
                Err(Error::bad_file(path, "no such file"))
            }
            Some("json") => Self::from_json_for(
                &crate::io::read_user_file(path, MAX_FILE_BYTES)?,
                path,
                handle,
                symmetry,
            ),
            Some("svg") => Self::from_svg_for(
                &crate::io::read_user_file(path, MAX_FILE_BYTES)?,
                path,
                handle,
                symmetry,
            ),
            _ => Err(Error::UnknownName {
                kind: "outline (a built-in name, or a .json or .svg file)",
                name: name_or_path.into(),
                known: Self::builtin_names().join(", "),
            }),
        }
    }

    /// Parses an outline JSON document; `origin` names it in errors.
    pub fn from_json(text: &str, origin: &Path, handle: Option<Handle>) -> Result<Self> {
        Self::from_json_for(text, origin, handle, Symmetry::Mirror)
    }

    /// [`Outline::from_json`] for a design of `symmetry`.
    pub fn from_json_for(
        text: &str,
        origin: &Path,
        handle: Option<Handle>,
        symmetry: Symmetry,
    ) -> Result<Self> {
        let file: OutlineFile = serde_json::from_str(text).map_err(|e| {
            Error::bad_file(
                origin,
                format!("line {} column {}: {e}", e.line(), e.column()),
            )
        })?;
        let name = file.name.unwrap_or_else(|| origin.display().to_string());
        Self::new_for(
            name,
            file.outline,
            handle.unwrap_or(file.handle),
            origin,
            symmetry,
        )
    }

    /// Parses an outline from the first polygon, polyline or path of an SVG,
    /// for a design of `symmetry`.
    fn from_svg_for(
        text: &str,
        origin: &Path,
        handle: Option<Handle>,
        symmetry: Symmetry,
    ) -> Result<Self> {
        let doc = roxmltree::Document::parse(text)
            .map_err(|e| Error::bad_file(origin, format!("not valid SVG/XML: {e}")))?;
        let node = doc
            .descendants()
            .find(|n| matches!(n.tag_name().name(), "polygon" | "polyline" | "path"))
            .ok_or_else(|| Error::bad_file(origin, "no <polygon>, <polyline> or <path> element"))?;
        let line = doc.text_pos_at(node.range().start).row;
        let at = |msg: String| Error::bad_file(origin, format!("line {line}: {msg}"));
        let svg_points = if node.tag_name().name() == "path" {
            let d = node
                .attribute("d")
                .ok_or_else(|| at("<path> has no d attribute".into()))?;
            path_points(d).map_err(at)?
        } else {
            let pts = node
                .attribute("points")
                .ok_or_else(|| at("no points attribute".into()))?;
            let nums: Vec<f64> = svgtypes::NumberListParser::from(pts)
                .collect::<std::result::Result<_, _>>()
                .map_err(|e| at(format!("points: {e}")))?;
            if !nums.len().is_multiple_of(2) {
                return Err(at("points has an odd count of numbers".into()));
            }
            nums.chunks(2).map(|c| [c[0], c[1]]).collect()
        };
        let points = svg_points.into_iter().map(|[x, y]| [x, -y]).collect();
        Self::new_for(
            origin.display().to_string(),
            points,
            handle.unwrap_or(DEFAULT_HANDLE),
            origin,
            symmetry,
        )
    }

    /// Validates and normalizes a mirror-symmetric outline.
    pub fn new(name: String, points: Vec<Point>, handle: Handle, origin: &Path) -> Result<Self> {
        Self::new_for(name, points, handle, origin, Symmetry::Mirror)
    }

    /// Validates and normalizes an outline for a design of `symmetry`: one
    /// for [`Symmetry::Mirror`] must be mirror-symmetric within
    /// [`SYMMETRY_TOLERANCE`].
    pub fn new_for(
        name: String,
        mut points: Vec<Point>,
        handle: Handle,
        origin: &Path,
        symmetry: Symmetry,
    ) -> Result<Self> {
        let bad = |msg: String| Error::bad_file(origin, msg);
        if points.len() > MAX_VERTICES {
            return Err(bad(format!(
                "outline has {} vertices, at most {MAX_VERTICES} are accepted",
                points.len()
            )));
        }
        if let Some(i) = points
            .iter()
            .position(|p| !(p[0].is_finite() && p[1].is_finite()))
        {
            return Err(bad(format!("outline[{i}] is not a finite point")));
        }
        if points.len() > 1 && points.first() == points.last() {
            points.pop();
        }
        points.dedup();
        if points.len() < 3 {
            return Err(bad(format!(
                "outline has {} distinct points, at least 3 are needed",
                points.len()
            )));
        }
        let ring = ccw(points);
        let Some(b) = bbox(&ring) else {
            return Err(bad("outline has no points".to_string()));
        };
        if (b[2] - b[0]).max(b[3] - b[1]) > MAX_EXTENT_MM
            || b.iter().any(|v| v.abs() > MAX_EXTENT_MM)
        {
            return Err(bad(format!(
                "outline extends to {b:?} mm, beyond ±{MAX_EXTENT_MM} mm"
            )));
        }
        if let Some((i, j)) = first_self_intersection(&ring) {
            return Err(bad(format!(
                "outline intersects itself (edges {i} and {j})"
            )));
        }
        let area = AreaMoments::of_ring(&ring).area_mm2;
        if area < 1.0 {
            return Err(bad(format!(
                "outline area is {area:.3} mm², the outline is degenerate"
            )));
        }
        for (field, v) in [
            ("handle.width_mm", handle.width_mm),
            ("handle.length_mm", handle.length_mm),
        ] {
            if !(v.is_finite() && v > 0.0 && v <= MAX_EXTENT_MM) {
                return Err(bad(format!(
                    "{field} = {v}, expected a positive size in mm"
                )));
            }
        }
        if !rect_inside_region(
            shrink(handle.rect(), HANDLE_FIT_TOLERANCE_MM),
            std::slice::from_ref(&ring),
        ) {
            return Err(bad(format!(
                "the {} × {} mm handle centred at the origin does not fit inside the outline \
                 (outline spans x {:.1}..{:.1}, y {:.1}..{:.1} mm; the origin must be the handle's centre)",
                handle.width_mm, handle.length_mm, b[0], b[2], b[1], b[3]
            )));
        }
        if b[3] <= handle.length_mm / 2.0 {
            return Err(bad(
                "the outline does not extend beyond the handle toward +y".into(),
            ));
        }
        let asym = match symmetry {
            Symmetry::Mirror => xor_area(&ring, &mirror_x(&ring)) / area,
            Symmetry::None => 0.0,
        };
        if asym > SYMMETRY_TOLERANCE {
            return Err(bad(format!(
                "outline is not mirror-symmetric about the y axis: outline XOR mirror is {:.2} % of its area \
                 (at most {:.2} % accepted; an asymmetric design takes it with symmetry none)",
                asym * 100.0,
                SYMMETRY_TOLERANCE * 100.0
            )));
        }
        Ok(Outline { name, ring, handle })
    }

    /// Bounding box `[x0, y0, x1, y1]`, mm; all zero for an empty ring (which
    /// no constructor makes).
    pub fn bbox(&self) -> Bbox {
        bbox(&self.ring).unwrap_or_default()
    }
}

/// Flattens an SVG path's `d` into points (absolute; curves by 16 segments).
fn path_points(d: &str) -> std::result::Result<Vec<Point>, String> {
    use svgtypes::SimplePathSegment as S;
    const STEPS: usize = 16;
    let mut out: Vec<Point> = Vec::new();
    let mut cur = [0.0, 0.0];
    let mut subpaths = 0;
    for seg in svgtypes::SimplifyingPathParser::from(d) {
        let seg = seg.map_err(|e| format!("path d: {e}"))?;
        match seg {
            S::MoveTo { x, y } => {
                subpaths += 1;
                if subpaths > 1 {
                    return Err(
                        "path has more than one subpath; give the outline as one closed path"
                            .into(),
                    );
                }
                cur = [x, y];
                out.push(cur);
            }
            S::LineTo { x, y } => {
                cur = [x, y];
                out.push(cur);
            }
            S::CurveTo {
                x1,
                y1,
                x2,
                y2,
                x,
                y,
            } => {
                let p0 = cur;
                for i in 1..=STEPS {
                    let t = i as f64 / STEPS as f64;
                    let u = 1.0 - t;
                    let f = |a: f64, b: f64, c: f64, e: f64| {
                        u * u * u * a + 3.0 * u * u * t * b + 3.0 * u * t * t * c + t * t * t * e
                    };
                    out.push([f(p0[0], x1, x2, x), f(p0[1], y1, y2, y)]);
                }
                cur = [x, y];
            }
            S::Quadratic { x1, y1, x, y } => {
                let p0 = cur;
                for i in 1..=STEPS {
                    let t = i as f64 / STEPS as f64;
                    let u = 1.0 - t;
                    let f = |a: f64, b: f64, e: f64| u * u * a + 2.0 * u * t * b + t * t * e;
                    out.push([f(p0[0], x1, x), f(p0[1], y1, y)]);
                }
                cur = [x, y];
            }
            S::ClosePath => {}
        }
        if out.len() > MAX_VERTICES {
            return Err(format!("path has more than {MAX_VERTICES} points"));
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::polygon::rectangle_ring;

    #[test]
    fn builtins_load() {
        for name in Outline::builtin_names() {
            let o = Outline::resolve_for(name, None, Symmetry::None).unwrap();
            assert!(o.ring.len() >= 4);
        }
        // The asymmetric one is refused for a mirrored design, and says how
        // to use it.
        let e = Outline::resolve("side-frame", None)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("not mirror-symmetric") && e.contains("symmetry none"),
            "{e}"
        );
        let f = Outline::resolve("paper-frame", None).unwrap();
        assert_eq!(f.bbox(), [-100.0, -40.0, 100.0, 300.0]);
        assert_eq!(
            f.handle,
            Handle {
                width_mm: 30.0,
                length_mm: 80.0
            }
        );
    }

    #[test]
    fn svg_path_and_polygon_agree() {
        let poly = r#"<svg xmlns="http://www.w3.org/2000/svg"><polygon points="-15,40 15,40 15,-40 100,-40 100,-300 -100,-300 -100,-40 -15,-40"/></svg>"#;
        let path = r#"<svg xmlns="http://www.w3.org/2000/svg"><path d="M -15 40 L 15 40 V -40 H 100 V -300 H -100 V -40 H -15 Z"/></svg>"#;
        let h = Some(Handle {
            width_mm: 30.0,
            length_mm: 80.0,
        });
        let a = Outline::from_svg_for(poly, Path::new("a.svg"), h, Symmetry::Mirror).unwrap();
        let b = Outline::from_svg_for(path, Path::new("b.svg"), h, Symmetry::Mirror).unwrap();
        assert_eq!(a.bbox(), [-100.0, -40.0, 100.0, 300.0]);
        assert!(
            (AreaMoments::of_ring(&a.ring).area_mm2 - AreaMoments::of_ring(&b.ring).area_mm2).abs()
                < 1e-9
        );
    }

    #[test]
    fn rejects_bad_outlines_with_reasons() {
        let h = DEFAULT_HANDLE;
        let p = Path::new("o.json");
        let cases: Vec<(Vec<Point>, &str)> = vec![
            (vec![[0.0, 0.0], [1.0, 1.0]], "at least 3"),
            (
                vec![[-15.0, -50.0], [15.0, -50.0], [-15.0, 200.0], [15.0, 200.0]],
                "intersects itself",
            ),
            (rectangle_ring(-10.0, -50.0, 10.0, 200.0), "does not fit"),
            (
                rectangle_ring(-50.0, -60.0, 80.0, 300.0),
                "mirror-symmetric",
            ),
            (vec![[f64::NAN, 0.0], [1.0, 0.0], [0.0, 1.0]], "finite"),
        ];
        for (pts, want) in cases {
            let e = Outline::new("x".into(), pts, h, p).unwrap_err();
            assert!(e.to_string().contains(want), "{e} lacks {want}");
            assert!(e.to_string().contains("o.json"));
        }
        let e = Outline::resolve("nope", None).unwrap_err();
        assert!(e.to_string().contains("paper-frame"), "{e}");
    }
}
