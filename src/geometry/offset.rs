//! Polygon offsets and boolean operations through clipper2 (Angus Johnson's
//! Clipper2), at the `Milli` scale (1 µm resolution; the default `Centi`
//! rounds to 0.01 mm).
//!
//! # Units
//! Millimetres.

use super::polygon::{Point, Ring};
use clipper2::{EndType, FillRule, JoinType, Milli, Paths};

/// Rings as clipper2 paths at the `Milli` scale.
pub(crate) fn to_paths(rings: &[Ring]) -> Paths<Milli> {
    let v: Vec<Vec<(f64, f64)>> = rings
        .iter()
        .map(|r| r.iter().map(|p| (p[0], p[1])).collect())
        .collect();
    Paths::<Milli>::from(v)
}

/// Clipper2 paths as rings, those of fewer than 3 points dropped.
pub(crate) fn from_paths(paths: &Paths<Milli>) -> Vec<Ring> {
    paths
        .iter()
        .map(|path| path.iter().map(|p| [p.x(), p.y()]).collect::<Ring>())
        .filter(|r: &Ring| r.len() >= 3)
        .collect()
}

/// The region `ring` inset by `margin_mm` (the Minkowski erosion by a disc:
/// round joins), as outer rings and holes (even–odd). Empty when the margin
/// consumes the region.
pub(crate) fn inset(ring: &[Point], margin_mm: f64) -> Vec<Ring> {
    let paths = to_paths(&[ring.to_vec()]);
    let out = paths.inflate(-margin_mm, JoinType::Round, EndType::Polygon, 2.0);
    from_paths(&out)
}

/// Area of `a` minus `b` (each a set of rings, non-zero fill), mm².
pub(crate) fn difference_area(a: &[Ring], b: &[Ring]) -> f64 {
    if b.is_empty() {
        return a
            .iter()
            .map(|r| crate::geometry::AreaMoments::of_ring(r).area_mm2)
            .sum();
    }
    match to_paths(a)
        .to_clipper_subject()
        .add_clip(to_paths(b))
        .difference(FillRule::NonZero)
    {
        Ok(paths) => paths.iter().map(|p| p.signed_area()).sum::<f64>().abs(),
        Err(_) => f64::INFINITY,
    }
}

/// Area of the symmetric difference of two rings, mm².
pub(crate) fn xor_area(a: &[Point], b: &[Point]) -> f64 {
    let result = to_paths(&[a.to_vec()])
        .to_clipper_subject()
        .add_clip(to_paths(&[b.to_vec()]))
        .xor(FillRule::NonZero);
    match result {
        Ok(paths) => paths.iter().map(|p| p.signed_area().abs()).sum(),
        Err(_) => f64::INFINITY,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::polygon::{mirror_x, rectangle_ring};
    use crate::geometry::AreaMoments;

    #[test]
    fn inset_of_rectangle_is_smaller_rectangle() {
        let r = rectangle_ring(-100.0, 40.0, 100.0, 300.0);
        let ins = inset(&r, 5.0);
        assert_eq!(ins.len(), 1);
        let a = AreaMoments::of_ring(&ins[0]).area_mm2;
        assert!((a - 190.0 * 250.0).abs() < 0.5, "area {a}");
    }

    #[test]
    fn xor_of_symmetric_ring_with_mirror_is_zero() {
        let r = rectangle_ring(-10.0, 0.0, 10.0, 50.0);
        assert!(xor_area(&r, &mirror_x(&r)) < 1e-6);
        let off = rectangle_ring(-8.0, 0.0, 12.0, 50.0);
        assert!((xor_area(&off, &mirror_x(&off)) - 2.0 * 4.0 * 50.0).abs() < 1e-3);
    }
}
