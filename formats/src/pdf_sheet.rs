//! The PDF assembly sheet (printpdf, built-in Helvetica: real, extractable
//! text). Page 1: the summary, the steps for the material (cut and glue, or
//! print with a pause), an overview of the whole plate with its numbered
//! balls, and the table of every ball with its position from the handle's
//! centre and from the plate's lower-left corner (continued on further
//! pages when long); for a printed plate, the print settings and where the
//! 3MF stands on the bed. Then, for a cut plate, a 1:1 template of the plate
//! with numbered sockets, tiled over as many pages as it needs — the tiles
//! spread evenly over the part with at least 10 mm of overlap, a dashed line
//! on every shared edge, no page for a tile with no part on it, the plate
//! turned a quarter when that takes fewer pages — and a 50 mm scale bar on
//! every page to check that it printed at 100 %. A printed plate has no
//! template (nothing is laid over a print: the balls go into the cavities
//! the print leaves open). Every number is at least 7 pt. The document
//! information states when and by what it was written.
//!
//! # Units
//! mm on paper and in the part; printpdf converts to points.

use crate::{ExportOptions, Exporter, FormatError, Part, Point};
use printpdf::{
    BuiltinFont, Color, Line, LineDashPattern, LinePoint, Mm, Op, PaintMode, PdfDocument,
    PdfFontHandle, PdfPage, PdfSaveOptions, Point as PdfPoint, Polygon, PolygonRing, Pt, Rgb,
    TextItem, WindingOrder,
};
use std::io::Write;

/// Page margin, mm.
pub const MARGIN_MM: f64 = 12.0;
/// Band at the top of a template page for its title, mm.
pub const HEADER_MM: f64 = 14.0;
/// Band at the bottom of a template page for the scale bar, mm.
pub const FOOTER_MM: f64 = 16.0;
/// Overlap between template tiles, mm.
pub const OVERLAP_MM: f64 = 10.0;
/// Scale bar length, mm.
pub const SCALE_BAR_MM: f64 = 50.0;
/// Most pages a sheet may have (a part over a few square metres is refused).
pub const MAX_PAGES: usize = 200;
/// Ball rows on continuation pages (the first page takes what is left
/// below its overview).
const ROWS_MORE: usize = 58;
/// Height of the overview picture on page 1, mm.
pub const OVERVIEW_MM: f64 = 80.0;
const ROW_MM: f64 = 4.2;
/// Size of the ball numbers in the overview, pt: readable at 100 %.
pub const OVERVIEW_NUMBER_PT: f32 = 7.0;

/// The PDF exporter.
pub struct Pdf;

fn black() -> Color {
    Color::Rgb(Rgb {
        r: 0.0,
        g: 0.0,
        b: 0.0,
        icc_profile: None,
    })
}

fn rgb(r: f32, g: f32, b: f32) -> Color {
    Color::Rgb(Rgb {
        r,
        g,
        b,
        icc_profile: None,
    })
}

fn pt(x: f64, y: f64) -> LinePoint {
    LinePoint {
        p: PdfPoint::new(Mm(crate::single(x)), Mm(crate::single(y))),
        bezier: false,
    }
}

struct Page {
    ops: Vec<Op>,
}

impl Page {
    fn new() -> Self {
        Page { ops: Vec::new() }
    }

    fn text(&mut self, x: f64, y: f64, size: f32, bold: bool, s: impl Into<String>) {
        let font = if bold {
            BuiltinFont::HelveticaBold
        } else {
            BuiltinFont::Helvetica
        };
        self.ops.extend([
            Op::SetFillColor { col: black() },
            Op::StartTextSection,
            Op::SetTextCursor {
                pos: PdfPoint::new(Mm(crate::single(x)), Mm(crate::single(y))),
            },
            Op::SetFont {
                font: PdfFontHandle::Builtin(font),
                size: Pt(size),
            },
            Op::ShowText {
                items: vec![TextItem::Text(s.into())],
            },
            Op::EndTextSection,
        ]);
    }

    fn stroke(&mut self, points: &[Point], closed: bool, width_pt: f32, colour: Color) {
        self.ops.push(Op::SetOutlineColor { col: colour });
        self.ops.push(Op::SetOutlineThickness { pt: Pt(width_pt) });
        self.ops.push(Op::DrawLine {
            line: Line {
                points: points.iter().map(|p| pt(p[0], p[1])).collect(),
                is_closed: closed,
            },
        });
    }

    fn dashed(&mut self, on: bool) {
        let dash = if on {
            LineDashPattern::new(0.0, &[3.0, 2.0])
        } else {
            LineDashPattern::solid()
        };
        self.ops.push(Op::SetLineDashPattern { dash });
    }

    fn clip(&mut self, r: [f64; 4]) {
        let ring = [[r[0], r[1]], [r[2], r[1]], [r[2], r[3]], [r[0], r[3]]];
        self.ops.push(Op::DrawPolygon {
            polygon: Polygon {
                rings: vec![PolygonRing {
                    points: ring.iter().map(|p| pt(p[0], p[1])).collect(),
                }],
                mode: PaintMode::Clip,
                winding_order: WindingOrder::NonZero,
            },
        });
    }

    /// The 50 mm scale bar with its label, left end at `(x, y)`.
    fn scale_bar(&mut self, x: f64, y: f64) {
        self.dashed(false);
        self.stroke(&[[x, y], [x + SCALE_BAR_MM, y]], false, 1.0, black());
        for k in 0..=5 {
            let xx = x + SCALE_BAR_MM * k as f64 / 5.0;
            let h = if k % 5 == 0 { 2.5 } else { 1.2 };
            self.stroke(&[[xx, y - h], [xx, y + h]], false, 0.6, black());
        }
        self.text(x + SCALE_BAR_MM + 3.0, y - 1.2, 8.0, false, format!("{SCALE_BAR_MM:.0} mm scale bar: it must measure {SCALE_BAR_MM:.0} mm (print at 100 %)"));
    }
}

/// One line of the table of weights, each a `noun` ("ball" or "nut").
pub fn weight_row(noun: &str, number: usize, from_handle: Point, from_corner: Point) -> String {
    format!(
        "{noun} {number:>3}    x {:>8.1}   y {:>8.1}    |    x {:>8.1}   y {:>8.1}",
        from_handle[0], from_handle[1], from_corner[0], from_corner[1]
    )
}

/// `word` with its first letter in upper case.
fn title_case(word: &str) -> String {
    let mut c = word.chars();
    c.next()
        .map(|f| f.to_uppercase().chain(c).collect())
        .unwrap_or_default()
}

/// The pages of the sheet: the summary with the steps and the ball table,
/// then the 1:1 template in tiles.
fn pages(part: &Part, options: &ExportOptions) -> Result<Vec<Page>, FormatError> {
    let mut out = summary_pages(part, options);
    if part.printed.is_some() {
        return Ok(out);
    }
    let tiles = Tiles::new(part, options);
    if out.len() + tiles.count() > MAX_PAGES {
        return Err(FormatError::InvalidPart(format!(
            "the template would need {} pages (at most {MAX_PAGES})",
            tiles.count()
        )));
    }
    for row in 0..tiles.ys.len() {
        for col in 0..tiles.xs.len() {
            if tiles.holds_part(part, row, col) {
                out.push(tile_page(part, options, &tiles, row, col));
            }
        }
    }
    Ok(out)
}

/// The overview of the whole plate on page 1, scaled into `frame`
/// `[x0, y0, x1, y1]` (mm on the page) under its title: outline, squares,
/// sockets with their ball numbers and the handle. Returns the page `y`
/// below it.
fn overview(p: &mut Page, part: &Part, frame: [f64; 4]) -> f64 {
    let bb = part.bbox();
    let (w, h) = (bb[2] - bb[0], bb[3] - bb[1]);
    let top = frame[3] - 6.0;
    let k = ((frame[2] - frame[0]) / w)
        .min((top - frame[1]) / h)
        .min(1.0);
    p.text(
        frame[0],
        frame[3] - 3.0,
        11.0,
        true,
        if part.printed.is_some() {
            format!("Overview, scale 1:{:.1}", 1.0 / k)
        } else {
            format!(
                "Overview, scale 1:{:.1} (the template pages are 1:1)",
                1.0 / k
            )
        },
    );
    let x0 = frame[0] + ((frame[2] - frame[0]) - w * k) / 2.0;
    let y0 = top - h * k;
    let map = |q: Point| [x0 + (q[0] - bb[0]) * k, y0 + (q[1] - bb[1]) * k];
    draw_plate(p, part, map, k.min(0.999), None);
    y0
}

/// A printed plate's settings, one per line, and where its 3MF stands on
/// the bed, from page height `y` down; the page `y` below them.
fn print_settings(
    p: &mut Page,
    part: &Part,
    printed: &crate::Printed,
    options: &ExportOptions,
    mut y: f64,
) -> f64 {
    y -= 2.0;
    p.text(
        MARGIN_MM,
        y,
        11.0,
        true,
        "Print settings (carried by controller.3mf)",
    );
    y -= 5.5;
    for s in crate::print_settings::settings(printed) {
        p.text(MARGIN_MM, y, 9.0, false, s.label);
        p.text(MARGIN_MM + 40.0, y, 9.0, true, s.value.clone());
        p.text(
            MARGIN_MM + 62.0,
            y,
            8.0,
            false,
            format!(
                "PrusaSlicer {}; Bambu Studio, OrcaSlicer {}",
                s.prusa_key,
                s.bambu_name()
            ),
        );
        y -= ROW_MM;
    }
    if let Some(bed) = &options.bed {
        let placed = crate::placement::place(&part.outline, bed);
        p.text(
            MARGIN_MM,
            y,
            9.0,
            false,
            format!(
                "placed on the {} {}, centred{}",
                bed.name,
                placed.how(),
                if placed.fits {
                    ""
                } else {
                    ": it does not fit (see the bed check)"
                }
            ),
        );
        y -= ROW_MM;
    }
    y
}

/// The summary, the steps and the ball table (continued on more pages when
/// long), each page with the scale bar.
fn summary_pages(part: &Part, options: &ExportOptions) -> Vec<Page> {
    let (_, ph) = options.paper.size_mm();
    let bb = part.bbox();
    let corner = [bb[0], bb[1]];
    let mut out = Vec::new();
    let mut p = Page::new();
    let mut y = ph - MARGIN_MM - 6.0;
    p.text(MARGIN_MM, y, 16.0, true, "heft assembly sheet");
    y -= 9.0;
    for l in &part.labels {
        p.text(MARGIN_MM, y, 9.5, false, l.clone());
        y -= 5.0;
    }
    p.text(
        MARGIN_MM,
        y,
        9.5,
        false,
        format!(
            "plate: {} ({} mm); {} {}s of {}; outline {:.1} x {:.1} mm",
            part.material,
            part.thickness_mm,
            part.balls.len(),
            part.weight_noun(),
            part.weight,
            bb[2] - bb[0],
            bb[3] - bb[1]
        ),
    );
    y -= 8.0;
    p.text(MARGIN_MM, y, 11.0, true, "Steps");
    y -= 6.0;
    for s in steps(part) {
        p.text(MARGIN_MM, y, 9.5, false, s);
        y -= 5.0;
    }
    if let Some(printed) = &part.printed {
        y = print_settings(&mut p, part, printed, options, y);
    }
    y -= 3.0;
    let (pw, _) = options.paper.size_mm();
    y = overview(
        &mut p,
        part,
        [MARGIN_MM, y - OVERVIEW_MM, pw - MARGIN_MM, y],
    ) - 5.0;
    p.text(
        MARGIN_MM,
        y,
        11.0,
        true,
        format!(
            "{} positions, mm: from the handle centre  |  from the plate's lower-left corner",
            title_case(part.weight_noun())
        ),
    );
    y -= 6.0;
    let mut rows_left = rows_in(y - MARGIN_MM - FOOTER_MM, ROW_MM);
    for b in &part.balls {
        if rows_left == 0 {
            p.scale_bar(MARGIN_MM, MARGIN_MM);
            out.push(p);
            p = Page::new();
            y = ph - MARGIN_MM - 6.0;
            p.text(MARGIN_MM, y, 11.0, true, format!("{} positions (continued), mm: from the handle centre  |  from the plate's lower-left corner", title_case(part.weight_noun())));
            y -= 7.0;
            rows_left = ROWS_MORE;
        }
        let from_corner = [b.center_mm[0] - corner[0], b.center_mm[1] - corner[1]];
        p.text(
            MARGIN_MM,
            y,
            9.0,
            false,
            weight_row(part.weight_noun(), b.number, b.center_mm, from_corner),
        );
        y -= ROW_MM;
        rows_left -= 1;
    }
    if part.balls.is_empty() {
        p.text(
            MARGIN_MM,
            y,
            9.0,
            false,
            format!("no {}s in this design", part.weight_noun()),
        );
    }
    p.scale_bar(MARGIN_MM, MARGIN_MM);
    out.push(p);
    out
}

/// The outline, holes, sockets, ball numbers and the handle of the part's
/// rectangle `window` (mm), mapped to the page by `map` and clipped to
/// `area`.
fn draw_cuts(
    p: &mut Page,
    part: &Part,
    area: [f64; 4],
    window: [f64; 4],
    map: impl Fn(Point) -> Point + Copy,
) {
    p.ops.push(Op::SaveGraphicsState);
    p.clip(area);
    draw_plate(p, part, map, 1.0, Some(window));
    p.ops.push(Op::RestoreGraphicsState);
}

/// The outline, holes, sockets, ball numbers and the handle mapped to the
/// page by `map`, which scales by `scale`: at 1:1 each number sits inside
/// its socket; smaller, beside it, and the lines are thinner. With a
/// `window` (part mm), only the holes, sockets and numbers that reach into
/// it (so a tile's page holds what it shows, not the whole plate).
fn draw_plate(
    p: &mut Page,
    part: &Part,
    map: impl Fn(Point) -> Point + Copy,
    scale: f64,
    window: Option<[f64; 4]>,
) {
    let w = |pt: f32| if scale < 1.0 { pt * 0.6 } else { pt };
    let shown = |c: Point, r: f64| {
        window.is_none_or(|[x0, y0, x1, y1]| {
            c[0] + r >= x0 && c[0] - r <= x1 && c[1] + r >= y0 && c[1] - r <= y1
        })
    };
    p.dashed(false);
    let outline: Vec<Point> = part.outline.iter().map(|&q| map(q)).collect();
    p.stroke(&outline, true, w(0.8), black());
    for hole in part.holes.iter().filter(|h| shown(h.center_mm, h.side_mm)) {
        p.stroke(
            &hole.corners().map(map),
            true,
            w(0.3),
            rgb(0.45, 0.45, 0.45),
        );
    }
    for s in part
        .sockets
        .iter()
        .filter(|s| shown(s.center_mm, s.diameter_mm))
    {
        let ring: Vec<Point> = s.ring(48).into_iter().map(map).collect();
        p.stroke(&ring, true, w(0.6), rgb(0.8, 0.0, 0.0));
    }
    for b in part
        .balls
        .iter()
        .filter(|b| shown(b.center_mm, b.diameter_mm))
    {
        let c = map(b.center_mm);
        if scale < 1.0 {
            let r = b.diameter_mm / 2.0 * scale;
            p.text(
                c[0] + r + 0.2,
                c[1] + r * 0.2,
                OVERVIEW_NUMBER_PT,
                true,
                b.number.to_string(),
            );
        } else {
            let dx = if b.number >= 100 {
                2.6
            } else if b.number >= 10 {
                1.8
            } else {
                0.9
            };
            p.text(c[0] - dx, c[1] - 1.1, 7.0, true, b.number.to_string());
        }
    }
    let hr = part.handle_rect_mm;
    p.dashed(true);
    p.stroke(
        &[
            [hr[0], hr[1]],
            [hr[2], hr[1]],
            [hr[2], hr[3]],
            [hr[0], hr[3]],
        ]
        .map(map),
        true,
        w(0.6),
        rgb(0.0, 0.3, 0.8),
    );
    p.dashed(false);
}

impl Exporter for Pdf {
    fn name(&self) -> &'static str {
        "pdf"
    }
    fn file_name(&self) -> &'static str {
        "assembly.pdf"
    }
    fn write(
        &self,
        part: &Part,
        options: &ExportOptions,
        w: &mut dyn Write,
    ) -> Result<(), FormatError> {
        let (pw, ph) = options.paper.size_mm();
        let pages: Vec<PdfPage> = pages(part, options)?
            .into_iter()
            .map(|p| PdfPage::new(Mm(crate::single(pw)), Mm(crate::single(ph)), p.ops))
            .collect();
        let mut doc = PdfDocument::new("heft assembly sheet");
        let written =
            printpdf::date::OffsetDateTime::from_unix_timestamp(options.written_at().timestamp())
                .map_err(|e| FormatError::Encode {
                format: "pdf",
                message: e.to_string(),
            })?;
        let info = &mut doc.metadata.info;
        info.creation_date = written;
        info.modification_date = written;
        info.metadata_date = written;
        info.creator = "heft".into();
        info.producer = format!("heft {} (printpdf)", env!("CARGO_PKG_VERSION"));
        info.subject = format!("assembly of a {} controller", part.material);
        let mut warnings = Vec::new();
        let mut bytes = doc
            .with_pages(pages)
            .save(&PdfSaveOptions::default(), &mut warnings);
        fix_document_id(&mut bytes);
        drop_pdfx_claim(&mut bytes);
        w.write_all(&bytes)?;
        Ok(())
    }
}

/// The whole rows of `row_mm` that fit in `space_mm` (none when negative).
#[expect(
    clippy::cast_possible_truncation,
    reason = "the value is floored and clamped to 0..=1000 first"
)]
fn rows_in(space_mm: f64, row_mm: f64) -> usize {
    (space_mm / row_mm).floor().clamp(0.0, 1000.0) as usize
}

/// printpdf writes an empty `/GTS_PDFXVersion` into the document info,
/// which readers take for a PDF/X claim the sheet does not meet; the key is
/// blanked with spaces (same length, so the xref offsets stay valid).
fn drop_pdfx_claim(bytes: &mut [u8]) {
    const KEY: &[u8] = b"/GTS_PDFXVersion()";
    if let Some(at) = bytes.windows(KEY.len()).position(|w| w == KEY) {
        bytes[at..at + KEY.len()].fill(b' ');
    }
}

/// printpdf draws the trailer's two 32-character `/ID` strings at random;
/// they become a hash of the document instead (same length, so the xref
/// offsets stay valid), which makes the sheet reproducible.
fn fix_document_id(bytes: &mut [u8]) {
    const ID_LEN: usize = 32;
    let Some(at) = bytes.windows(5).rposition(|w| w == b"/ID[(") else {
        return;
    };
    let (a, b) = (at + 5, at + 5 + ID_LEN + 2);
    if bytes.len() < b + ID_LEN + 2
        || &bytes[a + ID_LEN..a + ID_LEN + 2] != b")("
        || &bytes[b + ID_LEN..b + ID_LEN + 2] != b")]"
    {
        return;
    }
    // FNV-1a over everything but the two strings.
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for (i, &byte) in bytes.iter().enumerate() {
        if (a..a + ID_LEN).contains(&i) || (b..b + ID_LEN).contains(&i) {
            continue;
        }
        h = (h ^ byte as u64).wrapping_mul(0x0100_0000_01b3);
    }
    for (k, shift) in (0..ID_LEN).zip((0u32..).step_by(4)) {
        let digit = b'A' + ((h.rotate_left(shift % 64) & 0xF) as u8);
        bytes[a + k] = digit;
        bytes[b + k] = digit;
    }
}

mod steps;
mod tiles;

pub use steps::steps;
use tiles::{tile_page, Tiles};

#[cfg(test)]
mod tests;
