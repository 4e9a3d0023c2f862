//! Mass properties about the handle frame's origin, exactly, from area
//! moments (Green's theorem) and closed forms for balls.
//!
//! A prism of plane region `R`, thickness `t`, density `ρ`, mid-plane `z = 0`:
//! `m = ρ t A`, `M_y = ρ t ∫y dA`, `I_x = ρ (t ∫y² dA + A t³/12)`,
//! `I_y = ρ (t ∫x² dA + A t³/12)` — the `t³/12` term is `∫z² dV` —,
//! `M_x = ρ t ∫x dA` and the product of inertia `I_xy = ρ t ∫xy dA`.
//! A solid ball of radius `r` at `(cx, cy, cz)`: `m = ρ 4/3 π r³`,
//! `I_x = m (cy² + cz² + 2r²/5)`, `I_y = m (cx² + cz² + 2r²/5)`, `M_y = m cy`,
//! `I_xy = m cx cy`.
//! A hex nut (a hexagonal prism with a hole) at the same place: the same
//! with its own `∫(y² + z²) dm / m` ([`Weight::gyration_mm2`]) for `2r²/5`;
//! its socket is a regular hexagon, whose area moments are its ring's.
//! A prism of height `h` centred at `z = zc` (a printed plate's sealed
//! cavity) adds `A h zc²` to `∫z² dV`.
//!
//! # Units
//! `mass_g` in g, `mx_g_mm`, `my_g_mm` in g·mm, `ix_g_mm2`, `iy_g_mm2`,
//! `ixy_g_mm2` in g·mm².

use crate::geometry::{AreaMoments, Point};
use crate::material::{Material, Weight};
use heft_formats::SocketShape;
use serde::{Deserialize, Serialize};
use std::ops::{Add, Mul, Neg, Sub};

/// How deep a part's sockets go.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum SocketDepth {
    /// Through the plate; the balls on the mid-plane.
    Through,
    /// Sealed cavities of a printed plate.
    Sealed {
        /// Cavity height, mm.
        height_mm: f64,
        /// Cavity centre above the mid-plane, mm.
        center_z_mm: f64,
        /// Ball centre above the mid-plane, mm.
        ball_z_mm: f64,
    },
}

/// Rows of a design Jacobian: mass, `I_x`, `I_y`, `M_y`, `M_x`
/// ([`MassProperties::as_array`]).
pub const JACOBIAN_ROWS: usize = 5;

/// Mass, static moments and moments of inertia about the handle frame's origin.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct MassProperties {
    /// Mass, g.
    pub mass_g: f64,
    /// `I_x = ∫ρ(y² + z²) dV`, g·mm².
    pub ix_g_mm2: f64,
    /// `I_y = ∫ρ(x² + z²) dV`, g·mm².
    pub iy_g_mm2: f64,
    /// Static moment `M_y = ∫ρ y dV`, g·mm.
    pub my_g_mm: f64,
    /// Static moment `M_x = ∫ρ x dV`, g·mm (zero for a symmetric design).
    pub mx_g_mm: f64,
    /// Product of inertia `I_xy = ∫ρ x y dV`, g·mm² (zero for a symmetric
    /// design; the inertia tensor's off-diagonal entry is its negative).
    #[serde(default)]
    pub ixy_g_mm2: f64,
}

impl MassProperties {
    /// A plate of the region with area moments `m`, cut from `material`.
    pub fn plate(m: &AreaMoments, material: &Material) -> Self {
        Self::prism(m, material.thickness_mm, material.density_g_per_mm3())
    }

    /// A prism of plane region with moments `m`, thickness `t_mm`, density
    /// `rho_g_per_mm3`, centred on `z = 0`.
    pub(crate) fn prism(m: &AreaMoments, t_mm: f64, rho_g_per_mm3: f64) -> Self {
        Self::prism_at(m, t_mm, 0.0, rho_g_per_mm3)
    }

    /// A prism as [`MassProperties::prism`], centred on `z = zc_mm`.
    pub(crate) fn prism_at(m: &AreaMoments, t_mm: f64, zc_mm: f64, rho_g_per_mm3: f64) -> Self {
        let z2 = m.area_mm2 * (t_mm.powi(3) / 12.0 + t_mm * zc_mm * zc_mm);
        MassProperties {
            mass_g: rho_g_per_mm3 * t_mm * m.area_mm2,
            ix_g_mm2: rho_g_per_mm3 * (t_mm * m.jyy_mm4 + z2),
            iy_g_mm2: rho_g_per_mm3 * (t_mm * m.jxx_mm4 + z2),
            my_g_mm: rho_g_per_mm3 * t_mm * m.sy_mm3,
            mx_g_mm: rho_g_per_mm3 * t_mm * m.sx_mm3,
            ixy_g_mm2: rho_g_per_mm3 * t_mm * m.jxy_mm4,
        }
    }

    /// A solid ball of `weight` centred at `center` on the mid-plane.
    pub fn ball(center: Point, weight: &Weight) -> Self {
        Self::ball_at(center, 0.0, weight)
    }

    /// A weight (a solid ball or a nut) centred at `center`, `z_mm` above
    /// the mid-plane.
    pub fn ball_at(center: Point, z_mm: f64, weight: &Weight) -> Self {
        let m = weight.mass_g();
        let k = weight.gyration_mm2() + z_mm * z_mm;
        MassProperties {
            mass_g: m,
            ix_g_mm2: m * (center[1] * center[1] + k),
            iy_g_mm2: m * (center[0] * center[0] + k),
            my_g_mm: m * center[1],
            mx_g_mm: m * center[0],
            ixy_g_mm2: m * center[0] * center[1],
        }
    }

    /// A ball of `weight` in its socket at `center`, less the plate material
    /// the socket removes: a through hole in a laser-cut plate (the ball on
    /// the mid-plane), a sealed cavity in a printed one (the ball resting on
    /// the cavity's floor). `material` is the plate as it holds the balls
    /// ([`Material::for_weight`]).
    pub fn ball_in_socket(center: Point, material: &Material, weight: &Weight) -> Self {
        let disc = socket_moments(
            center,
            material.socket_diameter_mm(weight),
            weight.socket_shape(),
        );
        let rho = material.density_g_per_mm3();
        match material.cavity(weight) {
            Some(c) => {
                Self::ball_at(center, c.ball_z_mm(), weight)
                    - Self::prism_at(&disc, c.height_mm(), c.center_z_mm(), rho)
            }
            None => Self::ball(center, weight) - Self::prism(&disc, material.thickness_mm, rho),
        }
    }

    /// A plate cut from `outline` with square holes `(centre, side_mm)` and
    /// sockets `(centre, diameter_mm, shape)` of `depth`, `t_mm` thick of
    /// `rho_g_per_mm3`, plus a ball of `weight` in each of `balls`: the part
    /// as made and assembled.
    #[expect(
        clippy::too_many_arguments,
        reason = "the part's geometry, material and weight, each a plain value"
    )]
    pub(crate) fn cut_plate(
        outline: &[Point],
        holes: impl IntoIterator<Item = (Point, f64)>,
        sockets: impl IntoIterator<Item = (Point, f64, SocketShape)>,
        depth: SocketDepth,
        t_mm: f64,
        rho_g_per_mm3: f64,
        balls: impl IntoIterator<Item = Point>,
        weight: &Weight,
    ) -> Self {
        let mut area = AreaMoments::of_ring(outline);
        for (c, side) in holes {
            area = area - AreaMoments::square(c, side);
        }
        let mut voids = Self::default();
        for (c, d, shape) in sockets {
            let disc = socket_moments(c, d, shape);
            match depth {
                SocketDepth::Through => area = area - disc,
                SocketDepth::Sealed {
                    height_mm,
                    center_z_mm,
                    ..
                } => voids = voids + Self::prism_at(&disc, height_mm, center_z_mm, rho_g_per_mm3),
            }
        }
        let ball_z = match depth {
            SocketDepth::Through => 0.0,
            SocketDepth::Sealed { ball_z_mm, .. } => ball_z_mm,
        };
        balls
            .into_iter()
            .map(|c| Self::ball_at(c, ball_z, weight))
            .fold(Self::prism(&area, t_mm, rho_g_per_mm3) - voids, |a, b| {
                a + b
            })
    }

    /// The three features of the shape perception model, `(I_x, I_y, M_y)`.
    pub fn features(&self) -> [f64; 3] {
        [self.ix_g_mm2, self.iy_g_mm2, self.my_g_mm]
    }

    /// The values as `[mass, I_x, I_y, M_y, M_x]`, the row order of design
    /// Jacobians.
    pub fn as_array(&self) -> [f64; JACOBIAN_ROWS] {
        [
            self.mass_g,
            self.ix_g_mm2,
            self.iy_g_mm2,
            self.my_g_mm,
            self.mx_g_mm,
        ]
    }

    /// Largest relative difference of mass, `I_x`, `I_y` and `M_y` to `other`.
    pub fn max_rel_diff(&self, other: &Self) -> f64 {
        self.as_array()[..4]
            .iter()
            .zip(&other.as_array()[..4])
            .map(|(a, b)| (a - b).abs() / b.abs().max(1e-12))
            .fold(0.0, f64::max)
    }
}

impl Add for MassProperties {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        MassProperties {
            mass_g: self.mass_g + o.mass_g,
            ix_g_mm2: self.ix_g_mm2 + o.ix_g_mm2,
            iy_g_mm2: self.iy_g_mm2 + o.iy_g_mm2,
            my_g_mm: self.my_g_mm + o.my_g_mm,
            mx_g_mm: self.mx_g_mm + o.mx_g_mm,
            ixy_g_mm2: self.ixy_g_mm2 + o.ixy_g_mm2,
        }
    }
}

impl Mul<f64> for MassProperties {
    type Output = Self;
    fn mul(self, k: f64) -> Self {
        MassProperties {
            mass_g: self.mass_g * k,
            ix_g_mm2: self.ix_g_mm2 * k,
            iy_g_mm2: self.iy_g_mm2 * k,
            my_g_mm: self.my_g_mm * k,
            mx_g_mm: self.mx_g_mm * k,
            ixy_g_mm2: self.ixy_g_mm2 * k,
        }
    }
}

impl Neg for MassProperties {
    type Output = Self;
    fn neg(self) -> Self {
        self * -1.0
    }
}

impl Sub for MassProperties {
    type Output = Self;
    fn sub(self, o: Self) -> Self {
        self + (-o)
    }
}

impl std::iter::Sum for MassProperties {
    fn sum<I: Iterator<Item = Self>>(iter: I) -> Self {
        iter.fold(Self::default(), |a, b| a + b)
    }
}

/// Area moments of a socket of `diameter_mm` (a hexagon's across corners)
/// centred at `center`: a disc's closed form, or the hexagon's ring.
pub(crate) fn socket_moments(center: Point, diameter_mm: f64, shape: SocketShape) -> AreaMoments {
    match shape {
        SocketShape::Circle => AreaMoments::disc(center, diameter_mm / 2.0),
        SocketShape::Hexagon => AreaMoments::of_ring(
            &heft_formats::Socket {
                center_mm: center,
                diameter_mm,
                shape,
            }
            .ring(6),
        ),
    }
}

/// Side of the centred square that carves a ratio `beta` of a cell of side
/// `cell_size_mm` (`β` = carved area / cell area), mm.
pub fn square_side_mm(cell_size_mm: f64, beta: f64) -> f64 {
    cell_size_mm * beta.sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::polygon::{circle_ring, rectangle_ring};
    use crate::geometry::Polygon;
    use crate::material::Catalog;
    use proptest::prelude::*;

    fn mdf() -> Material {
        Catalog::builtin().material("mdf-5.5").unwrap().clone()
    }

    #[test]
    fn rectangular_plate_matches_textbook() {
        // A 200 × 260 mm plate whose lower edge is 40 mm above the origin.
        let mat = mdf();
        let (w, h, y0) = (200.0, 260.0, 40.0);
        let p = MassProperties::plate(
            &AreaMoments::of_ring(&rectangle_ring(-w / 2.0, y0, w / 2.0, y0 + h)),
            &mat,
        );
        let (t, rho) = (5.5, 0.75e-3);
        let m = rho * w * h * t;
        let cy = y0 + h / 2.0;
        assert!((p.mass_g - m).abs() < 1e-9);
        assert!((p.mass_g - 214.5).abs() < 1e-9);
        // Parallel axis theorem: I_x = m (cy² + h²/12 + t²/12).
        assert!((p.ix_g_mm2 - m * (cy * cy + h * h / 12.0 + t * t / 12.0)).abs() < 1e-6);
        assert!((p.iy_g_mm2 - m * (w * w / 12.0 + t * t / 12.0)).abs() < 1e-6);
        assert!((p.my_g_mm - m * cy).abs() < 1e-9);
        assert!(p.mx_g_mm.abs() < 1e-9);
    }

    #[test]
    fn disc_plate_matches_textbook() {
        // Solid cylinder (disc) of radius r, thickness t: I about a diameter
        // through its centre = m (r²/4 + t²/12).
        let mat = mdf();
        let (r, c) = (30.0, [0.0, 100.0]);
        let p = MassProperties::plate(&AreaMoments::disc(c, r), &mat);
        let m = 0.75e-3 * std::f64::consts::PI * r * r * 5.5;
        assert!((p.mass_g - m).abs() < 1e-12);
        assert!((p.ix_g_mm2 - m * (c[1] * c[1] + r * r / 4.0 + 5.5 * 5.5 / 12.0)).abs() < 1e-6);
        assert!((p.iy_g_mm2 - m * (r * r / 4.0 + 5.5 * 5.5 / 12.0)).abs() < 1e-6);
    }

    #[test]
    fn ball_matches_sphere_formula() {
        let lead = Catalog::builtin().weight("lead-9").unwrap().clone();
        let b = MassProperties::ball([20.0, 150.0], &lead);
        let m = lead.mass_g();
        assert!((b.ix_g_mm2 - m * (150.0f64.powi(2) + 0.4 * 4.5 * 4.5)).abs() < 1e-9);
        assert!((b.iy_g_mm2 - m * (400.0 + 0.4 * 4.5 * 4.5)).abs() < 1e-9);
    }

    #[test]
    fn plate_with_holes_is_sum_of_parts() {
        let mat = mdf();
        let outer = rectangle_ring(-60.0, 0.0, 60.0, 200.0);
        let sq = rectangle_ring(-24.5, 95.5, -15.5, 104.5);
        let disc = circle_ring([30.0, 150.0], 4.55, 20000);
        let whole = MassProperties::plate(
            &AreaMoments::of_polygon(&Polygon {
                outer: outer.clone(),
                holes: vec![sq.clone(), disc],
            }),
            &mat,
        );
        let parts = MassProperties::plate(&AreaMoments::of_ring(&outer), &mat)
            - MassProperties::plate(&AreaMoments::square([-20.0, 100.0], 9.0), &mat)
            - MassProperties::plate(&AreaMoments::disc([30.0, 150.0], 4.55), &mat);
        assert!(whole.max_rel_diff(&parts) < 1e-7, "{whole:?} vs {parts:?}");
        // The cut and assembled part: the same plate plus a ball in the socket.
        let lead = Catalog::builtin().weight("lead-9").unwrap().clone();
        let cut = MassProperties::cut_plate(
            &outer,
            [([-20.0, 100.0], 9.0)],
            [([30.0, 150.0], 9.1, SocketShape::Circle)],
            SocketDepth::Through,
            mat.thickness_mm,
            mat.density_g_per_mm3(),
            [[30.0, 150.0]],
            &lead,
        );
        let assembled = parts + MassProperties::ball([30.0, 150.0], &lead);
        assert!(
            cut.max_rel_diff(&assembled) < 1e-12,
            "{cut:?} vs {assembled:?}"
        );
    }

    #[test]
    fn a_sealed_cavity_is_the_plate_less_its_void_plus_a_ball_on_the_floor() {
        let cat = Catalog::builtin();
        let (pla, lead) = cat
            .plate("pla-100", "lead-9", crate::material::Fit::Glue)
            .unwrap();
        let c = pla.cavity(&lead).unwrap();
        let at = [20.0, 150.0];
        let outer = rectangle_ring(-60.0, 0.0, 60.0, 200.0);
        let (t, rho) = (pla.thickness_mm, pla.density_g_per_mm3());
        let depth = SocketDepth::Sealed {
            height_mm: c.height_mm(),
            center_z_mm: c.center_z_mm(),
            ball_z_mm: c.ball_z_mm(),
        };
        let sealed = MassProperties::cut_plate(
            &outer,
            [],
            [(at, c.diameter_mm, SocketShape::Circle)],
            depth,
            t,
            rho,
            [at],
            &lead,
        );
        let parts = MassProperties::plate(&AreaMoments::of_ring(&outer), &pla)
            + MassProperties::ball_in_socket(at, &pla, &lead);
        assert!(
            sealed.max_rel_diff(&parts) < 1e-12,
            "{sealed:?} vs {parts:?}"
        );
        // The void is 9.0 of the 11.4 mm: less material goes than a through hole's.
        let through = MassProperties::cut_plate(
            &outer,
            [],
            [(at, c.diameter_mm, SocketShape::Circle)],
            SocketDepth::Through,
            t,
            rho,
            [at],
            &lead,
        );
        let disc = std::f64::consts::PI * c.diameter_mm.powi(2) / 4.0;
        assert!((sealed.mass_g - through.mass_g - rho * disc * (t - c.height_mm())).abs() < 1e-9);
        // The ball 0.2 mm below the mid-plane adds m z² to both inertias.
        let ball =
            MassProperties::ball_at(at, c.ball_z_mm(), &lead) - MassProperties::ball(at, &lead);
        assert!((ball.ix_g_mm2 - lead.mass_g() * c.ball_z_mm().powi(2)).abs() < 1e-9);
    }

    proptest! {
        /// A nut anywhere in its hexagonal socket: the nut's own inertia and
        /// the hexagon's plate, each against a fine polygon's integration.
        #[test]
        fn a_nut_in_its_socket_is_the_nut_less_its_hexagon(x in -80.0f64..80.0, y in 20.0f64..300.0) {
            let cat = Catalog::builtin();
            let (mdf, nut) = cat.plate("mdf-5.5", "nut-m6", crate::material::Fit::Glue).unwrap();
            let got = MassProperties::ball_in_socket([x, y], &mdf, &nut);
            // The hexagon of the socket, 10.1 mm across flats.
            let r = 10.1 / 3f64.sqrt();
            let hex: Vec<Point> = (0..6).map(|k| {
                let a = f64::from(k) * std::f64::consts::PI / 3.0;
                [x + r * a.cos(), y + r * a.sin()]
            }).collect();
            let plate = MassProperties::plate(&AreaMoments::of_ring(&hex), &mdf);
            // The nut: a hexagon 10 mm across flats less a 5.35 mm hole,
            // integrated as rings, at its catalogue mass.
            let rn = 10.0 / 3f64.sqrt();
            let body: Vec<Point> = (0..6).map(|k| {
                let a = f64::from(k) * std::f64::consts::PI / 3.0;
                [x + rn * a.cos(), y + rn * a.sin()]
            }).collect();
            let hole = circle_ring([x, y], 5.35 / 2.0, 20000);
            let ring = AreaMoments::of_polygon(&Polygon { outer: body, holes: vec![hole] });
            let t = 5.2;
            let rho = 2.617 / (ring.area_mm2 * t);
            let own = MassProperties::prism(&ring, t, rho);
            let want = own - plate;
            prop_assert!(got.max_rel_diff(&want) < 1e-6, "{:?} vs {:?}", got, want);
        }

        /// Cutting a rectangle in two at any height: the parts add up to the whole.
        #[test]
        fn mass_properties_add_up(x0 in -200.0f64..0.0, w in 1.0f64..300.0, y0 in -100.0f64..100.0,
                                  h in 1.0f64..500.0, cut in 0.01f64..0.99) {
            let mat = mdf();
            let yc = y0 + cut * h;
            let whole = MassProperties::plate(&AreaMoments::of_ring(&rectangle_ring(x0, y0, x0 + w, y0 + h)), &mat);
            let a = MassProperties::plate(&AreaMoments::of_ring(&rectangle_ring(x0, y0, x0 + w, yc)), &mat);
            let b = MassProperties::plate(&AreaMoments::of_ring(&rectangle_ring(x0, yc, x0 + w, y0 + h)), &mat);
            let sum = a + b;
            prop_assert!((sum.mass_g - whole.mass_g).abs() <= 1e-9 * whole.mass_g);
            prop_assert!((sum.ix_g_mm2 - whole.ix_g_mm2).abs() <= 1e-9 * whole.ix_g_mm2);
            prop_assert!((sum.iy_g_mm2 - whole.iy_g_mm2).abs() <= 1e-9 * whole.iy_g_mm2);
            prop_assert!((sum.my_g_mm - whole.my_g_mm).abs() <= 1e-9 * (whole.my_g_mm.abs() + whole.mass_g * h));
        }
    }
}
