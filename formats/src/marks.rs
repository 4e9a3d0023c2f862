//! The engraved marks of the laser files, placed once for the DXF and the
//! SVG alike: each ball's number on solid material near its socket, clear
//! of every cut, and a scale bar on the handle.
//!
//! A number is tried at [`LABEL_HEIGHTS_MM`], its centre on rings of radius
//! 5.5 to 12 mm around the ball (16 directions each, nearest first); the
//! first box that keeps [`LABEL_CLEARANCE_MM`] from every square, socket,
//! the outline, the handle and the labels already placed is taken. A number
//! with no such place is left off the plate (the sheet lists every ball).
//! The numbers are positions on a sheet, not different parts: all balls are
//! the same.
//!
//! The scale bar runs along `+y` on the handle, where nothing is cut: the
//! longest of [`SCALE_BAR_LENGTHS_MM`] that fits, with its length written
//! beside it; none when the handle is too small.
//!
//! # Units
//! mm, handle frame (`y` up).

use crate::plane::{apart, box_distance, point_in_ring, segment_box_distance};
use crate::stroke_font;
use crate::{Part, Point};

/// Text heights a ball number is tried at, mm, largest first.
pub const LABEL_HEIGHTS_MM: [f64; 2] = [2.0, 1.5];
/// Least distance from a label's box to a cut or the outline, mm.
pub const LABEL_CLEARANCE_MM: f64 = 0.5;
/// Scale bar lengths tried on the handle, mm, longest first.
pub const SCALE_BAR_LENGTHS_MM: [f64; 3] = [50.0, 20.0, 10.0];
/// Height of the scale bar's text, mm.
pub const SCALE_TEXT_HEIGHT_MM: f64 = 2.5;
/// Half the length of a scale bar's ticks, mm.
pub const SCALE_TICK_MM: f64 = 1.5;

/// Radii of the rings a label centre is tried on, mm.
const RING_RADII_MM: [f64; 8] = [5.5, 6.0, 7.0, 8.0, 9.0, 10.0, 11.0, 12.0];
/// Directions tried on each ring.
const DIRECTIONS: usize = 16;

/// A ball number placed on the plate.
#[derive(Debug, Clone, PartialEq)]
pub struct Label {
    /// The ball's number.
    pub number: usize,
    /// The text.
    pub text: String,
    /// Lower-left corner of the text, mm.
    pub origin_mm: Point,
    /// Text height, mm.
    pub height_mm: f64,
}

impl Label {
    /// The text's box `[x0, y0, x1, y1]`, mm.
    pub fn bbox(&self) -> [f64; 4] {
        let w = stroke_font::width_mm(&self.text, self.height_mm);
        [
            self.origin_mm[0],
            self.origin_mm[1],
            self.origin_mm[0] + w,
            self.origin_mm[1] + self.height_mm,
        ]
    }

    /// The text as open polylines, mm.
    pub fn strokes(&self) -> Vec<Vec<Point>> {
        stroke_font::strokes(&self.text, self.origin_mm, self.height_mm)
    }
}

/// A scale bar along `+y`.
#[derive(Debug, Clone, PartialEq)]
pub struct ScaleBar {
    /// Lower end of the bar, mm.
    pub start_mm: Point,
    /// Length, mm.
    pub length_mm: f64,
    /// Its length written beside it (e.g. `50 mm`).
    pub text: Label,
}

impl ScaleBar {
    /// The bar and its ticks (at both ends and the middle) as line
    /// segments, mm.
    pub fn lines(&self) -> Vec<[Point; 2]> {
        let [x, y] = self.start_mm;
        let mut out = vec![[[x, y], [x, y + self.length_mm]]];
        for k in 0..3 {
            let yk = y + self.length_mm * f64::from(k) / 2.0;
            out.push([[x - SCALE_TICK_MM, yk], [x + SCALE_TICK_MM, yk]]);
        }
        out
    }
}

/// The marks of a part.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Marks {
    /// Ball numbers that found a place.
    pub labels: Vec<Label>,
    /// Numbers of the balls left unlabelled (no place clear of the cuts).
    pub unplaced: Vec<usize>,
    /// The scale bar, when asked for and the handle holds one.
    pub scale_bar: Option<ScaleBar>,
}

/// Places the marks of `part`: ball numbers when `labels`, the scale bar
/// when `scale_bar`.
pub fn place(part: &Part, labels: bool, scale_bar: bool) -> Marks {
    let mut marks = Marks {
        scale_bar: if scale_bar {
            place_scale_bar(part)
        } else {
            None
        },
        ..Marks::default()
    };
    if !labels {
        return marks;
    }
    let all = Obstacles::of(part);
    let reach = RING_RADII_MM[RING_RADII_MM.len() - 1] + 2.0 * LABEL_HEIGHTS_MM[0] + 1.0;
    let mut taken: Vec<[f64; 4]> = Vec::new();
    for b in &part.balls {
        let text = b.number.to_string();
        let obstacles = all.near(b.center_mm, reach + stroke_font::width_mm(&text, 2.0));
        let found = candidates(b.center_mm, &text).find(|l| {
            let bb = l.bbox();
            obstacles.clear(bb) && taken.iter().all(|t| apart(*t, bb, LABEL_CLEARANCE_MM))
        });
        match found {
            Some(l) => {
                taken.push(l.bbox());
                marks.labels.push(Label {
                    number: b.number,
                    ..l
                });
            }
            None => marks.unplaced.push(b.number),
        }
    }
    marks
}

/// Labels of `text` around `center`, in the order they are tried.
fn candidates(center: Point, text: &str) -> impl Iterator<Item = Label> + '_ {
    LABEL_HEIGHTS_MM.into_iter().flat_map(move |h| {
        let w = stroke_font::width_mm(text, h);
        RING_RADII_MM.into_iter().flat_map(move |r| {
            (0..DIRECTIONS).map(move |k| {
                // Upper left first, as a reader looks for a number.
                let a = std::f64::consts::FRAC_PI_4 * 3.0
                    - std::f64::consts::TAU * k as f64 / DIRECTIONS as f64;
                let c = [center[0] + r * a.cos(), center[1] + r * a.sin()];
                Label {
                    number: 0,
                    text: text.to_string(),
                    origin_mm: [c[0] - w / 2.0, c[1] - h / 2.0],
                    height_mm: h,
                }
            })
        })
    })
}

/// What a label must keep clear of: boxes (squares, the handle), discs
/// (sockets) and the outline's edges, and the outline to stay inside.
struct Obstacles<'a> {
    outline: &'a [Point],
    boxes: Vec<[f64; 4]>,
    discs: Vec<(Point, f64)>,
    edges: Vec<[Point; 2]>,
}

impl<'a> Obstacles<'a> {
    /// Every obstacle of `part`.
    fn of(part: &'a Part) -> Self {
        let n = part.outline.len();
        Obstacles {
            outline: &part.outline,
            boxes: std::iter::once(part.handle_rect_mm)
                .chain(part.holes.iter().map(crate::SquareHole::bbox))
                .collect(),
            discs: part
                .sockets
                .iter()
                .map(|s| (s.center_mm, s.diameter_mm / 2.0))
                .collect(),
            edges: (0..n)
                .map(|i| [part.outline[i], part.outline[(i + 1) % n]])
                .collect(),
        }
    }

    /// The obstacles that come within `radius` of `center`.
    fn near(&self, center: Point, radius: f64) -> Obstacles<'a> {
        let reach = [
            center[0] - radius,
            center[1] - radius,
            center[0] + radius,
            center[1] + radius,
        ];
        Obstacles {
            outline: self.outline,
            boxes: self
                .boxes
                .iter()
                .copied()
                .filter(|b| !apart(*b, reach, 0.0))
                .collect(),
            discs: self
                .discs
                .iter()
                .copied()
                .filter(|(c, r)| box_distance(reach, *c) <= *r)
                .collect(),
            edges: self
                .edges
                .iter()
                .copied()
                .filter(|[a, b]| segment_box_distance(*a, *b, reach) == 0.0)
                .collect(),
        }
    }

    /// Whether the box `bb` lies inside the outline and keeps
    /// [`LABEL_CLEARANCE_MM`] from every obstacle.
    fn clear(&self, bb: [f64; 4]) -> bool {
        let gap = LABEL_CLEARANCE_MM;
        self.boxes.iter().all(|b| apart(*b, bb, gap))
            && self
                .discs
                .iter()
                .all(|&(c, r)| box_distance(bb, c) >= r + gap)
            && self
                .edges
                .iter()
                .all(|&[a, b]| segment_box_distance(a, b, bb) >= gap)
            && point_in_ring([bb[0], bb[1]], self.outline)
    }
}

/// The longest scale bar of [`SCALE_BAR_LENGTHS_MM`] that fits on the
/// handle with its text beside it.
fn place_scale_bar(part: &Part) -> Option<ScaleBar> {
    let [x0, y0, x1, y1] = part.handle_rect_mm;
    let inset = 2.0 + SCALE_TICK_MM;
    let x = x0 + inset;
    SCALE_BAR_LENGTHS_MM.into_iter().find_map(|length_mm| {
        let text = format!("{length_mm:.0} mm");
        let h = SCALE_TEXT_HEIGHT_MM;
        let w = stroke_font::width_mm(&text, h);
        let tx = x + SCALE_TICK_MM + 1.5;
        let fits = length_mm + 2.0 * inset <= y1 - y0 && tx + w + 2.0 <= x1;
        fits.then(|| {
            let start_y = (y0 + y1 - length_mm) / 2.0;
            ScaleBar {
                start_mm: [x, start_y],
                length_mm,
                text: Label {
                    number: 0,
                    text,
                    origin_mm: [tx, start_y + length_mm / 2.0 - h / 2.0],
                    height_mm: h,
                },
            }
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tests::sample_part;

    #[test]
    fn labels_keep_clear_of_every_cut() {
        let part = sample_part();
        let marks = place(&part, true, true);
        assert_eq!(marks.labels.len(), part.balls.len(), "{:?}", marks.unplaced);
        for l in &marks.labels {
            let bb = l.bbox();
            assert!(Obstacles::of(&part).clear(bb));
            for s in &part.sockets {
                assert!(box_distance(bb, s.center_mm) >= s.diameter_mm / 2.0 + 0.5 - 1e-9);
            }
        }
        let bar = marks.scale_bar.unwrap();
        assert_eq!(bar.length_mm, 50.0);
        let [hx0, hy0, hx1, hy1] = part.handle_rect_mm;
        for [a, b] in bar.lines() {
            for p in [a, b] {
                assert!(
                    p[0] > hx0 && p[0] < hx1 && p[1] > hy0 && p[1] < hy1,
                    "{p:?}"
                );
            }
        }
    }

    #[test]
    fn numbers_fit_in_the_corners_of_the_ball_cell() {
        let mut part = sample_part();
        // 9 mm squares on every cell around ball 1 leave only the corners
        // of its own 10 mm cell, where a 1.5 mm number fits.
        let c = part.balls[0].center_mm;
        for i in -2i32..=2 {
            for j in -2i32..=2 {
                if (i, j) != (0, 0) {
                    part.holes.push(crate::SquareHole {
                        center_mm: [c[0] + 10.0 * f64::from(i), c[1] + 10.0 * f64::from(j)],
                        side_mm: 9.0,
                    });
                }
            }
        }
        let marks = place(&part, true, false);
        let one = marks.labels.iter().find(|l| l.number == 1).unwrap();
        assert_eq!(one.height_mm, 1.5);
        assert!(Obstacles::of(&part).clear(one.bbox()));
        assert!(marks.scale_bar.is_none());
    }

    #[test]
    fn a_ball_with_no_room_stays_unlabelled() {
        let mut part = sample_part();
        // The plate is only the ball's 10 mm cell.
        let c = part.balls[0].center_mm;
        part.outline = vec![
            [c[0] - 5.0, c[1] - 5.0],
            [c[0] + 5.0, c[1] - 5.0],
            [c[0] + 5.0, c[1] + 5.0],
            [c[0] - 5.0, c[1] + 5.0],
        ];
        part.balls.truncate(1);
        part.sockets.truncate(1);
        part.holes.clear();
        let marks = place(&part, true, true);
        assert_eq!(marks.unplaced, vec![1]);
        assert!(marks.labels.is_empty());
    }

    #[test]
    fn a_short_handle_takes_a_shorter_bar_or_none() {
        let mut part = sample_part();
        part.handle_rect_mm = [-15.0, -15.0, 15.0, 15.0];
        assert_eq!(place_scale_bar(&part).unwrap().length_mm, 20.0);
        part.handle_rect_mm = [-5.0, -5.0, 5.0, 5.0];
        assert!(place_scale_bar(&part).is_none());
    }
}
