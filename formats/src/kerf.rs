//! Kerf compensation for laser cutting: the beam removes a strip `kerf` wide
//! centred on the path, so the outline's path is offset outward by `kerf/2`
//! (clipper2, mitred corners, `Milli` scale) and every hole's path inward by
//! `kerf/2`: squares lose `kerf` of side, round sockets `kerf` of diameter,
//! hexagonal ones `kerf` across flats.
//!
//! # Units
//! mm.

use crate::{FormatError, Part, Point, SocketShape};
use clipper2::{EndType, JoinType, Milli, Paths};

/// Largest kerf accepted, mm.
pub const MAX_KERF_MM: f64 = 2.0;

/// The part with its cut paths compensated for `kerf_mm`.
pub fn compensate(part: &Part, kerf_mm: f64) -> Result<Part, FormatError> {
    if !(kerf_mm.is_finite() && (0.0..=MAX_KERF_MM).contains(&kerf_mm)) {
        return Err(FormatError::InvalidPart(format!(
            "kerf {kerf_mm} mm: expected 0 to {MAX_KERF_MM} mm"
        )));
    }
    if kerf_mm == 0.0 {
        return Ok(part.clone());
    }
    let mut out = part.clone();
    let path: Vec<(f64, f64)> = part.outline.iter().map(|p| (p[0], p[1])).collect();
    let grown = Paths::<Milli>::from(vec![path]).inflate(
        kerf_mm / 2.0,
        JoinType::Miter,
        EndType::Polygon,
        4.0,
    );
    let ring: Vec<Point> = grown
        .iter()
        .max_by(|a, b| a.signed_area().abs().total_cmp(&b.signed_area().abs()))
        .ok_or_else(|| FormatError::InvalidPart("kerf offset of the outline is empty".into()))?
        .iter()
        .map(|p| [p.x(), p.y()])
        .collect();
    out.outline = ring;
    for h in &mut out.holes {
        h.side_mm -= kerf_mm;
        if h.side_mm <= 0.0 {
            return Err(FormatError::InvalidPart(format!(
                "a {:.2} mm square at {:?} vanishes with a {kerf_mm} mm kerf",
                h.side_mm + kerf_mm,
                h.center_mm
            )));
        }
    }
    for s in &mut out.sockets {
        // Each side moves in by kerf/2: a circle's diameter and a hexagon's
        // width across flats lose the kerf, its corners' diameter 2/√3 of it.
        s.diameter_mm -= match s.shape {
            SocketShape::Circle => kerf_mm,
            SocketShape::Hexagon => kerf_mm * 2.0 / 3f64.sqrt(),
        };
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tests::sample_part;

    #[test]
    fn outline_grows_and_holes_shrink_by_half_the_kerf() {
        let p = sample_part();
        let k = compensate(&p, 0.2).unwrap();
        let (b0, b1) = (p.bbox(), k.bbox());
        for i in 0..2 {
            assert!((b0[i] - 0.1 - b1[i]).abs() < 1e-3, "{b0:?} {b1:?}");
            assert!((b0[i + 2] + 0.1 - b1[i + 2]).abs() < 1e-3);
        }
        assert!((k.holes[0].side_mm - (p.holes[0].side_mm - 0.2)).abs() < 1e-12);
        assert!((k.sockets[0].diameter_mm - (p.sockets[0].diameter_mm - 0.2)).abs() < 1e-12);
        assert!(compensate(&p, -1.0).is_err());
    }

    #[test]
    fn a_hexagon_loses_the_kerf_across_its_flats() {
        let p = crate::tests::nut_sample_part();
        let k = compensate(&p, 0.2).unwrap();
        assert!(
            (k.sockets[0].across_flats_mm() - (p.sockets[0].across_flats_mm() - 0.2)).abs() < 1e-12
        );
        assert_eq!(k.sockets[0].shape, crate::SocketShape::Hexagon);
    }
}
