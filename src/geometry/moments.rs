//! Area moments of plane regions by Green's theorem.
//!
//! For a simple polygon with vertices `p_i = (x_i, y_i)`, `c_i = x_i y_{i+1} - x_{i+1} y_i`:
//! `A = ½ Σ c_i`, `∫x dA = ⅙ Σ (x_i + x_{i+1}) c_i`, `∫y dA = ⅙ Σ (y_i + y_{i+1}) c_i`,
//! `∫x² dA = 1/12 Σ (x_i² + x_i x_{i+1} + x_{i+1}²) c_i`, and likewise `∫y² dA`,
//! `∫xy dA = 1/24 Σ (x_i y_{i+1} + 2 x_i y_i + 2 x_{i+1} y_{i+1} + x_{i+1} y_i) c_i`
//! (Steger, "On the calculation of arbitrary moments of polygons", 1996).
//! Discs and centred squares have closed forms here so that sockets are exact,
//! not polygonal approximations.
//!
//! # Units
//! `area_mm2` in mm², `sx_mm3 = ∫x dA`, `sy_mm3 = ∫y dA` in mm³,
//! `jxx_mm4 = ∫x² dA`, `jyy_mm4 = ∫y² dA`, `jxy_mm4 = ∫xy dA` in mm⁴.

use super::polygon::Point;
use std::ops::{Add, Mul, Neg, Sub};

/// Zeroth, first and second area moments of a plane region about the origin.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct AreaMoments {
    /// `∫ dA`, mm².
    pub area_mm2: f64,
    /// `∫ x dA`, mm³.
    pub sx_mm3: f64,
    /// `∫ y dA`, mm³.
    pub sy_mm3: f64,
    /// `∫ x² dA`, mm⁴.
    pub jxx_mm4: f64,
    /// `∫ y² dA`, mm⁴.
    pub jyy_mm4: f64,
    /// `∫ x y dA`, mm⁴ (zero for a region mirror-symmetric about either axis).
    pub jxy_mm4: f64,
}

impl AreaMoments {
    /// Signed moments of a closed ring (positive when counter-clockwise).
    pub(crate) fn of_ring_signed(ring: &[Point]) -> Self {
        let n = ring.len();
        let mut m = AreaMoments::default();
        if n < 3 {
            return m;
        }
        for i in 0..n {
            let [x0, y0] = ring[i];
            let [x1, y1] = ring[(i + 1) % n];
            let c = x0 * y1 - x1 * y0;
            m.area_mm2 += c;
            m.sx_mm3 += (x0 + x1) * c;
            m.sy_mm3 += (y0 + y1) * c;
            m.jxx_mm4 += (x0 * x0 + x0 * x1 + x1 * x1) * c;
            m.jyy_mm4 += (y0 * y0 + y0 * y1 + y1 * y1) * c;
            m.jxy_mm4 += (x0 * y1 + 2.0 * x0 * y0 + 2.0 * x1 * y1 + x1 * y0) * c;
        }
        AreaMoments {
            area_mm2: m.area_mm2 / 2.0,
            sx_mm3: m.sx_mm3 / 6.0,
            sy_mm3: m.sy_mm3 / 6.0,
            jxx_mm4: m.jxx_mm4 / 12.0,
            jyy_mm4: m.jyy_mm4 / 12.0,
            jxy_mm4: m.jxy_mm4 / 24.0,
        }
    }

    /// Moments of the region a ring bounds, whatever its orientation.
    pub fn of_ring(ring: &[Point]) -> Self {
        let m = Self::of_ring_signed(ring);
        if m.area_mm2 < 0.0 {
            -m
        } else {
            m
        }
    }

    #[cfg(test)]
    /// Moments of a polygon with holes: outer region minus the holes.
    pub(crate) fn of_polygon(polygon: &super::polygon::Polygon) -> Self {
        polygon
            .holes
            .iter()
            .fold(Self::of_ring(&polygon.outer), |acc, h| {
                acc - Self::of_ring(h)
            })
    }

    /// Exact moments of a disc of radius `radius_mm` centred at `center`.
    pub fn disc(center: Point, radius_mm: f64) -> Self {
        let a = std::f64::consts::PI * radius_mm * radius_mm;
        let r2 = radius_mm * radius_mm / 4.0;
        Self::centred(center, a, r2, r2)
    }

    /// Exact moments of an axis-aligned square of side `side_mm` centred at `center`.
    pub fn square(center: Point, side_mm: f64) -> Self {
        let a = side_mm * side_mm;
        let k = side_mm * side_mm / 12.0;
        Self::centred(center, a, k, k)
    }

    /// Moments of a region of area `a` with its centroid at `c` and central
    /// second moments per unit area `kxx = ∫(x-cx)²dA / A`, `kyy` likewise,
    /// and no central product moment (a disc, a square).
    fn centred(c: Point, a: f64, kxx: f64, kyy: f64) -> Self {
        AreaMoments {
            area_mm2: a,
            sx_mm3: a * c[0],
            sy_mm3: a * c[1],
            jxx_mm4: a * (c[0] * c[0] + kxx),
            jyy_mm4: a * (c[1] * c[1] + kyy),
            jxy_mm4: a * c[0] * c[1],
        }
    }
}

impl Add for AreaMoments {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        AreaMoments {
            area_mm2: self.area_mm2 + o.area_mm2,
            sx_mm3: self.sx_mm3 + o.sx_mm3,
            sy_mm3: self.sy_mm3 + o.sy_mm3,
            jxx_mm4: self.jxx_mm4 + o.jxx_mm4,
            jyy_mm4: self.jyy_mm4 + o.jyy_mm4,
            jxy_mm4: self.jxy_mm4 + o.jxy_mm4,
        }
    }
}

impl Neg for AreaMoments {
    type Output = Self;
    fn neg(self) -> Self {
        self * -1.0
    }
}

impl Sub for AreaMoments {
    type Output = Self;
    fn sub(self, o: Self) -> Self {
        self + (-o)
    }
}

impl Mul<f64> for AreaMoments {
    type Output = Self;
    fn mul(self, k: f64) -> Self {
        AreaMoments {
            area_mm2: self.area_mm2 * k,
            sx_mm3: self.sx_mm3 * k,
            sy_mm3: self.sy_mm3 * k,
            jxx_mm4: self.jxx_mm4 * k,
            jyy_mm4: self.jyy_mm4 * k,
            jxy_mm4: self.jxy_mm4 * k,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::polygon::{circle_ring, rectangle_ring, Polygon};

    fn close(a: f64, b: f64, rel: f64) -> bool {
        (a - b).abs() <= rel * (1.0 + a.abs().max(b.abs()))
    }

    #[test]
    fn rectangle_matches_closed_form() {
        // w × h rectangle centred at (cx, cy).
        let (w, h, cx, cy) = (40.0, 70.0, 3.0, 120.0);
        let m = AreaMoments::of_ring(&rectangle_ring(
            cx - w / 2.0,
            cy - h / 2.0,
            cx + w / 2.0,
            cy + h / 2.0,
        ));
        let a = w * h;
        assert!(close(m.area_mm2, a, 1e-12));
        assert!(close(m.sx_mm3, a * cx, 1e-12));
        assert!(close(m.sy_mm3, a * cy, 1e-12));
        assert!(close(m.jxx_mm4, a * (cx * cx + w * w / 12.0), 1e-12));
        assert!(close(m.jyy_mm4, a * (cy * cy + h * h / 12.0), 1e-12));
        assert!(close(m.jxy_mm4, a * cx * cy, 1e-12));
        assert_eq!(
            m,
            AreaMoments::of_ring(
                &rectangle_ring(cx - w / 2.0, cy - h / 2.0, cx + w / 2.0, cy + h / 2.0)
                    .into_iter()
                    .rev()
                    .collect::<Vec<_>>()
            )
        );
    }

    #[test]
    fn square_closed_form_equals_polygon() {
        let c = [-12.5, 47.0];
        let s = 9.0;
        let poly = AreaMoments::of_ring(&rectangle_ring(
            c[0] - s / 2.0,
            c[1] - s / 2.0,
            c[0] + s / 2.0,
            c[1] + s / 2.0,
        ));
        let exact = AreaMoments::square(c, s);
        assert!(close(poly.jyy_mm4, exact.jyy_mm4, 1e-12));
        assert!(close(poly.jxx_mm4, exact.jxx_mm4, 1e-12));
        assert!(close(poly.jxy_mm4, exact.jxy_mm4, 1e-12));
    }

    /// `∫xy dA` of a right triangle with legs on the axes, `a²b²/24`, and
    /// of the same triangle moved: the parallel-axis rule `+ A cx cy`.
    #[test]
    fn product_moment_of_a_triangle_is_the_closed_form() {
        let (a, b) = (30.0, 50.0);
        let m = AreaMoments::of_ring(&[[0.0, 0.0], [a, 0.0], [0.0, b]]);
        assert!(close(m.jxy_mm4, a * a * b * b / 24.0, 1e-12));
        let (dx, dy) = (-7.0, 11.0);
        let moved = AreaMoments::of_ring(&[[dx, dy], [a + dx, dy], [dx, b + dy]]);
        let (cx, cy, area) = (a / 3.0, b / 3.0, a * b / 2.0);
        // Central product moment of the triangle: −a²b²/72.
        let central = a * a * b * b / 24.0 - area * cx * cy;
        assert!(close(central, -a * a * b * b / 72.0, 1e-12));
        assert!(close(
            moved.jxy_mm4,
            central + area * (cx + dx) * (cy + dy),
            1e-12
        ));
    }

    #[test]
    fn fine_polygon_converges_to_disc() {
        let c = [10.0, -30.0];
        let r = 4.55;
        let exact = AreaMoments::disc(c, r);
        let poly = AreaMoments::of_ring(&circle_ring(c, r, 4096));
        assert!(close(poly.area_mm2, exact.area_mm2, 1e-5));
        assert!(close(poly.jyy_mm4, exact.jyy_mm4, 1e-5));
        assert!(close(poly.jxx_mm4, exact.jxx_mm4, 1e-5));
    }

    #[test]
    fn ring_is_outer_disc_minus_inner_disc() {
        let c = [0.0, 50.0];
        let ring = Polygon {
            outer: circle_ring(c, 20.0, 8192),
            holes: vec![circle_ring(c, 8.0, 8192)],
        };
        let m = AreaMoments::of_polygon(&ring);
        let exact = AreaMoments::disc(c, 20.0) - AreaMoments::disc(c, 8.0);
        // Annulus closed form: A = π(R²-r²), ∫y² = A(cy² + (R²+r²)/4).
        let a = std::f64::consts::PI * (400.0 - 64.0);
        assert!(close(exact.area_mm2, a, 1e-12));
        assert!(close(
            exact.jyy_mm4,
            a * (2500.0 + (400.0 + 64.0) / 4.0),
            1e-12
        ));
        assert!(close(m.jyy_mm4, exact.jyy_mm4, 1e-5));
    }
}
