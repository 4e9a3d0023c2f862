//! A single-stroke font for engraved marks: the digits, `m` and space as
//! open polylines, so a laser scores each mark as one pass of lines and a
//! program that cannot read text entities (or lacks the font) still gets
//! them. Glyphs are drawn on segment lines, as a seven-segment display.
//!
//! # Units
//! Glyph coordinates are in units of the text height: a glyph is
//! [`GLYPH_WIDTH`] wide and 1 high, its origin the lower-left corner; the
//! advance from one glyph to the next is [`ADVANCE`]. Placed strokes are in
//! mm.

use crate::Point;

/// Width of a glyph, in text heights.
pub const GLYPH_WIDTH: f64 = 0.6;
/// Advance from one glyph's origin to the next, in text heights.
pub const ADVANCE: f64 = 0.85;

type Stroke = &'static [(f64, f64)];

/// The strokes of `c`, or `None` for a character the font does not have.
fn glyph(c: char) -> Option<&'static [Stroke]> {
    const W: f64 = GLYPH_WIDTH;
    Some(match c {
        '0' => &[&[(0.0, 0.0), (W, 0.0), (W, 1.0), (0.0, 1.0), (0.0, 0.0)]],
        '1' => &[
            &[(0.15, 0.8), (0.35, 1.0), (0.35, 0.0)],
            &[(0.1, 0.0), (0.55, 0.0)],
        ],
        '2' => &[&[
            (0.0, 1.0),
            (W, 1.0),
            (W, 0.5),
            (0.0, 0.5),
            (0.0, 0.0),
            (W, 0.0),
        ]],
        '3' => &[
            &[(0.0, 1.0), (W, 1.0), (W, 0.0), (0.0, 0.0)],
            &[(0.1, 0.5), (W, 0.5)],
        ],
        '4' => &[&[(0.0, 1.0), (0.0, 0.5), (W, 0.5)], &[(W, 1.0), (W, 0.0)]],
        '5' => &[&[
            (W, 1.0),
            (0.0, 1.0),
            (0.0, 0.5),
            (W, 0.5),
            (W, 0.0),
            (0.0, 0.0),
        ]],
        '6' => &[&[
            (W, 1.0),
            (0.0, 1.0),
            (0.0, 0.0),
            (W, 0.0),
            (W, 0.5),
            (0.0, 0.5),
        ]],
        '7' => &[&[(0.0, 1.0), (W, 1.0), (0.2, 0.0)]],
        '8' => &[
            &[(0.0, 0.0), (W, 0.0), (W, 1.0), (0.0, 1.0), (0.0, 0.0)],
            &[(0.0, 0.5), (W, 0.5)],
        ],
        '9' => &[&[
            (0.0, 0.0),
            (W, 0.0),
            (W, 1.0),
            (0.0, 1.0),
            (0.0, 0.5),
            (W, 0.5),
        ]],
        'm' => &[
            &[(0.0, 0.0), (0.0, 0.6), (W, 0.6), (W, 0.0)],
            &[(W / 2.0, 0.6), (W / 2.0, 0.0)],
        ],
        ' ' => &[],
        _ => return None,
    })
}

/// Whether the font draws every character of `text`.
pub fn covers(text: &str) -> bool {
    text.chars().all(|c| glyph(c).is_some())
}

/// Width of `text` at `height_mm`, mm (the last glyph without its gap).
pub fn width_mm(text: &str, height_mm: f64) -> f64 {
    let n = text.chars().count();
    if n == 0 {
        return 0.0;
    }
    height_mm * (ADVANCE * (n - 1) as f64 + GLYPH_WIDTH)
}

/// The strokes of `text` with its lower-left corner at `origin_mm`, each an
/// open polyline in mm. Characters the font lacks are skipped.
pub fn strokes(text: &str, origin_mm: Point, height_mm: f64) -> Vec<Vec<Point>> {
    let mut out = Vec::new();
    for (k, c) in text.chars().enumerate() {
        let x0 = origin_mm[0] + height_mm * ADVANCE * k as f64;
        for stroke in glyph(c).unwrap_or(&[]) {
            out.push(
                stroke
                    .iter()
                    .map(|&(x, y)| [x0 + height_mm * x, origin_mm[1] + height_mm * y])
                    .collect(),
            );
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn digits_stay_in_their_box() {
        for n in 0..100 {
            let text = n.to_string();
            assert!(covers(&text));
            let w = width_mm(&text, 2.0);
            for s in strokes(&text, [10.0, 20.0], 2.0) {
                assert!(s.len() >= 2);
                for p in s {
                    assert!(
                        (10.0 - 1e-12..=10.0 + w + 1e-12).contains(&p[0]),
                        "{text}: {p:?}"
                    );
                    assert!(
                        (20.0 - 1e-12..=22.0 + 1e-12).contains(&p[1]),
                        "{text}: {p:?}"
                    );
                }
            }
        }
        assert!(covers("50 mm"));
        assert!(!covers("x"));
    }
}
