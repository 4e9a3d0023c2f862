//! Placing a part on a machine bed: the turn about the part's `z` axis that
//! fits the bed with the most room (as drawn first, then 90°, then every
//! whole degree, so the diagonal of a long part on a square bed is found),
//! or the one that overshoots least when none fits, and the translation that
//! centres the turned part on the bed with its bottom face on it.
//!
//! One rule for the `bed` check and the 3MF's build item, so the file is
//! placed the way the check said it fits.
//!
//! # Units
//! mm; bed coordinates from the bed's front-left corner, `x` to the right,
//! `y` to the back, `z` up from the bed.

use crate::Point;

/// Room a printer's bed keeps around a printed part, mm per side: the
/// skirt's distance from the part plus its line and a rounding margin
/// (the 3MF sets the skirt [`crate::print_settings::SKIRT_DISTANCE_MM`]
/// away).
pub const PRINT_BED_MARGIN_MM: f64 = crate::print_settings::SKIRT_DISTANCE_MM + 1.0;

/// A machine bed a part is placed on.
#[derive(Debug, Clone, PartialEq)]
pub struct Bed {
    /// The bed as the findings and the sheet name it, e.g. `prusa-mk4 bed
    /// (Original Prusa MK4 / MK4S, 250 × 210 mm)`.
    pub name: String,
    /// Usable area `[width, depth]`, mm.
    pub size_mm: [f64; 2],
    /// Room kept free around the part on each side, mm (a printer's skirt;
    /// 0 on a laser bed).
    pub margin_mm: f64,
}

impl Bed {
    /// The area a part may take, `[width, depth]`: the bed less its margin
    /// on each side, mm.
    pub fn room_mm(&self) -> [f64; 2] {
        [
            self.size_mm[0] - 2.0 * self.margin_mm,
            self.size_mm[1] - 2.0 * self.margin_mm,
        ]
    }
}

/// Where a part goes on a bed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Placement {
    /// Counter-clockwise turn about the part's `z` axis, whole degrees in
    /// `0..180`.
    pub turn_deg: u32,
    /// The turned part's width and depth, mm.
    pub extent_mm: [f64; 2],
    /// Whether it fits inside the bed less the margin.
    pub fits: bool,
    /// How far the worse side exceeds the bed less the margin, mm (≤ 0
    /// when it fits: minus the room left).
    pub overshoot_mm: f64,
    /// Translation `[x, y]` after the turn that centres the part on the
    /// bed, mm.
    pub offset_mm: [f64; 2],
}

impl Placement {
    /// How the turn reads in a finding or a sheet: `as drawn`, `turned
    /// 90°`, `turned 37°`.
    pub fn how(&self) -> String {
        match self.turn_deg {
            0 => "as drawn".to_string(),
            d => format!("turned {d}°"),
        }
    }

    /// The 3MF build transform of a part whose `z` runs from `z_min_mm`:
    /// the twelve numbers `m00 m01 m02 m10 m11 m12 m20 m21 m22 m30 m31 m32`
    /// of 3MF core §3.4.1 (points are row vectors, `p' = p · M`).
    pub fn transform_3mf(&self, z_min_mm: f64) -> [f64; 12] {
        let (s, c) = f64::from(self.turn_deg).to_radians().sin_cos();
        [
            c,
            s,
            0.0,
            -s,
            c,
            0.0,
            0.0,
            0.0,
            1.0,
            self.offset_mm[0],
            self.offset_mm[1],
            -z_min_mm,
        ]
    }

    /// A point of the part in bed coordinates.
    pub fn apply(&self, p: Point) -> Point {
        let (s, c) = f64::from(self.turn_deg).to_radians().sin_cos();
        [
            c * p[0] - s * p[1] + self.offset_mm[0],
            s * p[0] + c * p[1] + self.offset_mm[1],
        ]
    }
}

/// Angles tried, degrees: 0 and 90 first, then every whole degree.
fn angles() -> impl Iterator<Item = u32> {
    [0, 90].into_iter().chain((1..180).filter(|&a| a != 90))
}

/// The box `[x0, y0, x1, y1]` of the points turned by `deg` degrees, mm.
fn turned_box(points: &[Point], deg: u32) -> [f64; 4] {
    let (s, c) = f64::from(deg).to_radians().sin_cos();
    points
        .iter()
        .fold([f64::MAX, f64::MAX, f64::MIN, f64::MIN], |b, p| {
            let (x, y) = (c * p[0] - s * p[1], s * p[0] + c * p[1]);
            [b[0].min(x), b[1].min(y), b[2].max(x), b[3].max(y)]
        })
}

/// Slack for rounding in the fit, mm.
const EPS_MM: f64 = 1e-6;

/// The placement of the part bounded by `outline` on `bed`: the first
/// orientation of as drawn, 90° and every whole degree that fits inside the
/// bed less its margin, else the one that overshoots least; centred.
/// An empty outline is placed as drawn at the bed's centre.
pub fn place(outline: &[Point], bed: &Bed) -> Placement {
    let room = bed.room_mm();
    let centre = [bed.size_mm[0] / 2.0, bed.size_mm[1] / 2.0];
    if outline.is_empty() {
        return Placement {
            turn_deg: 0,
            extent_mm: [0.0, 0.0],
            fits: room[0] >= 0.0 && room[1] >= 0.0,
            overshoot_mm: -room[0].min(room[1]),
            offset_mm: centre,
        };
    }
    let over = |b: &[f64; 4]| (b[2] - b[0] - room[0]).max(b[3] - b[1] - room[1]);
    let mut best: Option<(u32, [f64; 4], f64)> = None;
    for deg in angles() {
        let b = turned_box(outline, deg);
        let o = over(&b);
        if o <= EPS_MM {
            best = Some((deg, b, o));
            break;
        }
        if best.is_none_or(|(_, _, bo)| o < bo) {
            best = Some((deg, b, o));
        }
    }
    let (turn_deg, b, overshoot_mm) = best.unwrap_or((0, [0.0; 4], 0.0));
    Placement {
        turn_deg,
        extent_mm: [b[2] - b[0], b[3] - b[1]],
        fits: overshoot_mm <= EPS_MM,
        overshoot_mm,
        offset_mm: [
            centre[0] - (b[0] + b[2]) / 2.0,
            centre[1] - (b[1] + b[3]) / 2.0,
        ],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bed(w: f64, h: f64, margin_mm: f64) -> Bed {
        Bed {
            name: "test bed".into(),
            size_mm: [w, h],
            margin_mm,
        }
    }

    fn rect(x0: f64, y0: f64, x1: f64, y1: f64) -> Vec<Point> {
        vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]]
    }

    #[test]
    fn a_part_that_fits_as_drawn_is_centred_as_drawn() {
        let part = rect(-75.0, -50.0, 75.0, 190.0);
        let p = place(&part, &bed(360.0, 360.0, 3.0));
        assert_eq!(p.turn_deg, 0);
        assert!(p.fits);
        let [a, b] = [p.apply([-75.0, -50.0]), p.apply([75.0, 190.0])];
        assert!((a[0] - 105.0).abs() < 1e-9 && (b[0] - 255.0).abs() < 1e-9);
        assert!((a[1] - 60.0).abs() < 1e-9 && (b[1] - 300.0).abs() < 1e-9);
    }

    #[test]
    fn a_tall_part_is_turned_a_quarter_and_keeps_the_margin() {
        // 150 × 240 on a 250 × 210 bed: only turned, 240 of 244 usable.
        let part = rect(-75.0, -50.0, 75.0, 190.0);
        let p = place(&part, &bed(250.0, 210.0, 3.0));
        assert_eq!(p.turn_deg, 90);
        assert!(p.fits && (p.overshoot_mm + 4.0).abs() < 1e-9, "{p:?}");
        for q in &part {
            let [x, y] = p.apply(*q);
            assert!((5.0 - 1e-9..=245.0 + 1e-9).contains(&x), "{x}");
            assert!((30.0 - 1e-9..=180.0 + 1e-9).contains(&y), "{y}");
        }
        // The 3MF transform moves the points the same way.
        let m = p.transform_3mf(-2.0);
        let q = [75.0, 190.0, -2.0];
        let x = q[0] * m[0] + q[1] * m[3] + q[2] * m[6] + m[9];
        let y = q[0] * m[1] + q[1] * m[4] + q[2] * m[7] + m[10];
        let z = q[0] * m[2] + q[1] * m[5] + q[2] * m[8] + m[11];
        let want = p.apply([75.0, 190.0]);
        assert!((x - want[0]).abs() < 1e-9 && (y - want[1]).abs() < 1e-9 && z.abs() < 1e-12);
    }

    #[test]
    fn the_margin_can_refuse_what_the_bare_bed_takes() {
        let part = rect(-75.0, -50.0, 75.0, 190.0);
        assert!(place(&part, &bed(250.0, 210.0, 0.0)).fits);
        let p = place(&part, &bed(250.0, 210.0, 6.0));
        assert!(!p.fits && (p.overshoot_mm - 2.0).abs() < 1e-9, "{p:?}");
    }

    #[test]
    fn a_strip_too_long_for_either_side_takes_the_diagonal() {
        let part = rect(-10.0, -30.0, 10.0, 300.0);
        let p = place(&part, &bed(256.0, 256.0, 0.0));
        assert!(p.fits && p.turn_deg != 0 && p.turn_deg != 90, "{p:?}");
        assert!(p.how().starts_with("turned"));
    }
}
