//! Weights a maker can buy, one per socket: solid balls, and hex nuts laid
//! flat in hexagonal sockets.
//!
//! A ball of diameter `d` and density `ρ` weighs `ρ π d³ / 6`; about its
//! centre `∫(y² + z²) dm = m · 2 r² / 5`.
//!
//! A hex nut (ISO 4032) is a regular hexagonal prism of width `s` across
//! flats (corners on a circle of radius `R = s / √3`), thickness `t`, with a
//! round hole of diameter `h` through it; its mass is the catalogue's (or
//! a scale's). Taken as a uniform prism (the thread and chamfers ignored),
//! about its centre `∫ y² dm = m k²` with the regular hexagon's
//! `I = 5 √3 R⁴ / 16` and area `3 √3 R² / 2` less the hole's `π h⁴ / 64`
//! and `π h² / 4`: `k² = (I − π h⁴/64) / (A − π h²/4)`, the same about
//! every in-plane axis (a regular hexagon's inertia is isotropic), and
//! `∫ z² dm = m t² / 12`. It lies with its flats parallel to the grid's
//! `x` axis.
//!
//! Shot (lead-free: bismuth, steel, tungsten; sold 2-5 mm) is a fill: it is
//! poured level into a round sealed cavity of a printed plate, `D` across
//! and `h` high, which the first layer after the pause closes onto, so it
//! cannot shift. Its mass is `φ ρ π D² h / 4` with `φ` the packing fraction
//! (an estimate until a filled cavity is weighed: `mass_g`), and about its
//! centre a uniform cylinder's `∫ y² dm = m D² / 16`, `∫ z² dm = m h² / 12`.
//!
//! # Units
//! `diameter_mm`, `across_flats_mm`, `thickness_mm`, `hole_mm`,
//! `cell_size_mm` in mm; `density_g_per_cm3` in g/cm³; `mass_g` in g.

use super::{CELL_WEB_MM, MIN_CELL_ROOM_MM};
use serde::{Deserialize, Serialize};

/// What a weight is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum WeightShape {
    /// A solid ball.
    Ball {
        /// Diameter, mm.
        diameter_mm: f64,
        /// Density, g/cm³.
        density_g_per_cm3: f64,
    },
    /// A hex nut laid flat.
    HexNut(HexNut),
    /// Shot poured into a sealed cavity.
    Shot(ShotFill),
}

/// A cavity's fill of shot.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ShotFill {
    /// Diameter of the round cavity it fills, mm.
    pub pocket_diameter_mm: f64,
    /// Height of the fill, the cavity's, mm.
    pub fill_height_mm: f64,
    /// Density of the shot's metal, g/cm³.
    pub shot_density_g_per_cm3: f64,
    /// Diameter of one pellet, mm.
    pub shot_diameter_mm: f64,
    /// Share of the cavity's volume the pellets fill.
    pub packing_fraction: f64,
    /// Mass of one cavity's fill, g, when weighed; none: the estimate
    /// `φ ρ π D² h / 4`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass_g: Option<f64>,
}

impl ShotFill {
    /// Mass of one cavity's fill, g: the weighed one, else `φ ρ π D² h / 4`.
    pub fn mass_g(&self) -> f64 {
        self.mass_g.unwrap_or_else(|| {
            self.packing_fraction
                * self.shot_density_g_per_cm3
                * 1e-3
                * std::f64::consts::PI
                * self.pocket_diameter_mm.powi(2)
                / 4.0
                * self.fill_height_mm
        })
    }
}

/// A hex nut's size and mass.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct HexNut {
    /// Width across flats (the spanner size), mm.
    pub across_flats_mm: f64,
    /// Thickness (height), mm.
    pub thickness_mm: f64,
    /// Diameter of the threaded hole (the thread's nominal size), mm.
    pub hole_mm: f64,
    /// Mass of one nut, g.
    pub mass_g: f64,
}

impl HexNut {
    /// Width across corners, `s · 2 / √3`, mm.
    pub fn across_corners_mm(&self) -> f64 {
        self.across_flats_mm * 2.0 / 3f64.sqrt()
    }

    /// In-plane squared radius of gyration about the nut's centre,
    /// `k² = (I − π h⁴/64) / (A − π h²/4)` (module doc), mm².
    pub fn in_plane_gyration_mm2(&self) -> f64 {
        let r = self.across_corners_mm() / 2.0;
        let sqrt3 = 3f64.sqrt();
        let (area, second) = (1.5 * sqrt3 * r * r, 5.0 * sqrt3 / 16.0 * r.powi(4));
        let h = self.hole_mm;
        let pi = std::f64::consts::PI;
        (second - pi * h.powi(4) / 64.0) / (area - pi * h * h / 4.0)
    }
}

/// A weight: what one socket holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "WeightEntry", into = "WeightEntry")]
pub struct Weight {
    /// Name used on the command line, e.g. `lead-9`.
    pub name: String,
    /// Ball or hex nut, and its size.
    pub shape: WeightShape,
    /// The grid cell the weights sit on, mm; default (none given) the
    /// smallest whole millimetre at least the weight's footprint plus
    /// [`CELL_WEB_MM`].
    pub cell_size_mm: Option<f64>,
    /// Free text.
    pub description: String,
    /// Where the size and mass come from.
    pub source: String,
}

/// A weight as a TOML or JSON entry: a ball gives `diameter_mm` and
/// `density_g_per_cm3`; a hex nut `shape = "hex-nut"` and the fields of
/// [`HexNut`]; shot `shape = "shot-fill"`, `density_g_per_cm3` (the
/// metal's) and the other fields of [`ShotFill`].
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct WeightEntry {
    name: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    shape: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    diameter_mm: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    density_g_per_cm3: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    across_flats_mm: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    thickness_mm: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    hole_mm: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    mass_g: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pocket_diameter_mm: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    fill_height_mm: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    shot_diameter_mm: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    packing_fraction: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    cell_size_mm: Option<f64>,
    #[serde(default, skip_serializing_if = "String::is_empty")]
    description: String,
    #[serde(default, skip_serializing_if = "String::is_empty")]
    source: String,
}

/// The name of the hex nut shape in a weights file.
pub const HEX_NUT: &str = "hex-nut";
/// The name of the ball shape in a weights file (the default).
pub const BALL: &str = "ball";
/// The name of the shot fill in a weights file.
pub const SHOT_FILL: &str = "shot-fill";

impl TryFrom<WeightEntry> for Weight {
    type Error = String;

    fn try_from(e: WeightEntry) -> Result<Self, String> {
        let fields = [
            ("diameter_mm", e.diameter_mm),
            ("density_g_per_cm3", e.density_g_per_cm3),
            ("across_flats_mm", e.across_flats_mm),
            ("thickness_mm", e.thickness_mm),
            ("hole_mm", e.hole_mm),
            ("mass_g", e.mass_g),
            ("pocket_diameter_mm", e.pocket_diameter_mm),
            ("fill_height_mm", e.fill_height_mm),
            ("shot_diameter_mm", e.shot_diameter_mm),
            ("packing_fraction", e.packing_fraction),
        ];
        let value = |n: &str| fields.iter().find(|(f, _)| *f == n).and_then(|(_, v)| *v);
        // The fields a shape needs and the ones it may give; any other is
        // another shape's.
        let take = |what: &str, needs: &[&str], may: &[&str]| -> Result<(), String> {
            if let Some((name, _)) = fields
                .iter()
                .find(|(n, v)| v.is_some() && !needs.contains(n) && !may.contains(n))
            {
                return Err(format!(
                    "weight '{}': {name} is not a field of a {what}",
                    e.name
                ));
            }
            let missing: Vec<&str> = needs
                .iter()
                .copied()
                .filter(|n| value(n).is_none())
                .collect();
            if missing.is_empty() {
                Ok(())
            } else {
                Err(format!(
                    "weight '{}': a {what} needs {}",
                    e.name,
                    missing.join(", ")
                ))
            }
        };
        let v = |n: &str| value(n).unwrap_or(0.0);
        let shape = match e.shape.as_deref().unwrap_or(BALL) {
            BALL => {
                take("ball", &["diameter_mm", "density_g_per_cm3"], &[])?;
                WeightShape::Ball {
                    diameter_mm: v("diameter_mm"),
                    density_g_per_cm3: v("density_g_per_cm3"),
                }
            }
            HEX_NUT => {
                take(
                    "hex nut",
                    &["across_flats_mm", "thickness_mm", "hole_mm", "mass_g"],
                    &[],
                )?;
                WeightShape::HexNut(HexNut {
                    across_flats_mm: v("across_flats_mm"),
                    thickness_mm: v("thickness_mm"),
                    hole_mm: v("hole_mm"),
                    mass_g: v("mass_g"),
                })
            }
            SHOT_FILL => {
                take(
                    "shot fill",
                    &[
                        "pocket_diameter_mm",
                        "fill_height_mm",
                        "density_g_per_cm3",
                        "shot_diameter_mm",
                        "packing_fraction",
                    ],
                    &["mass_g"],
                )?;
                WeightShape::Shot(ShotFill {
                    pocket_diameter_mm: v("pocket_diameter_mm"),
                    fill_height_mm: v("fill_height_mm"),
                    shot_density_g_per_cm3: v("density_g_per_cm3"),
                    shot_diameter_mm: v("shot_diameter_mm"),
                    packing_fraction: v("packing_fraction"),
                    mass_g: value("mass_g"),
                })
            }
            other => {
                return Err(format!(
                    "weight '{}': shape '{other}', expected '{BALL}', '{HEX_NUT}' or '{SHOT_FILL}'",
                    e.name
                ))
            }
        };
        Ok(Weight {
            name: e.name,
            shape,
            cell_size_mm: e.cell_size_mm,
            description: e.description,
            source: e.source,
        })
    }
}

impl From<Weight> for WeightEntry {
    fn from(w: Weight) -> Self {
        let mut e = WeightEntry {
            name: w.name,
            cell_size_mm: w.cell_size_mm,
            description: w.description,
            source: w.source,
            ..WeightEntry::default()
        };
        match w.shape {
            WeightShape::Ball {
                diameter_mm,
                density_g_per_cm3,
            } => {
                e.diameter_mm = Some(diameter_mm);
                e.density_g_per_cm3 = Some(density_g_per_cm3);
            }
            WeightShape::HexNut(n) => {
                e.shape = Some(HEX_NUT.into());
                e.across_flats_mm = Some(n.across_flats_mm);
                e.thickness_mm = Some(n.thickness_mm);
                e.hole_mm = Some(n.hole_mm);
                e.mass_g = Some(n.mass_g);
            }
            WeightShape::Shot(f) => {
                e.shape = Some(SHOT_FILL.into());
                e.pocket_diameter_mm = Some(f.pocket_diameter_mm);
                e.fill_height_mm = Some(f.fill_height_mm);
                e.density_g_per_cm3 = Some(f.shot_density_g_per_cm3);
                e.shot_diameter_mm = Some(f.shot_diameter_mm);
                e.packing_fraction = Some(f.packing_fraction);
                e.mass_g = f.mass_g;
            }
        }
        e
    }
}

impl Weight {
    /// A ball weight.
    pub fn ball(name: &str, diameter_mm: f64, density_g_per_cm3: f64) -> Self {
        Weight {
            name: name.to_owned(),
            shape: WeightShape::Ball {
                diameter_mm,
                density_g_per_cm3,
            },
            cell_size_mm: None,
            description: String::new(),
            source: String::new(),
        }
    }

    /// The hex nut, if the weight is one.
    pub fn hex_nut(&self) -> Option<&HexNut> {
        match &self.shape {
            WeightShape::HexNut(n) => Some(n),
            _ => None,
        }
    }

    /// The shot fill, if the weight is one.
    pub fn shot(&self) -> Option<&ShotFill> {
        match &self.shape {
            WeightShape::Shot(f) => Some(f),
            _ => None,
        }
    }

    /// The shape of the socket the weight sits in: a hexagon for a nut,
    /// else a circle.
    pub fn socket_shape(&self) -> heft_formats::SocketShape {
        if self.hex_nut().is_some() {
            heft_formats::SocketShape::Hexagon
        } else {
            heft_formats::SocketShape::Circle
        }
    }

    /// Whether the weight is a ball.
    pub fn is_ball(&self) -> bool {
        matches!(self.shape, WeightShape::Ball { .. })
    }

    /// The weight's size as its socket is sized: a ball's diameter, a nut's
    /// width across flats, a fill's cavity, mm.
    pub fn width_mm(&self) -> f64 {
        match self.shape {
            WeightShape::Ball { diameter_mm, .. } => diameter_mm,
            WeightShape::HexNut(n) => n.across_flats_mm,
            WeightShape::Shot(f) => f.pocket_diameter_mm,
        }
    }

    /// The diameter of the circle the weight stands within in the plane (a
    /// ball's diameter, a nut's width across corners), mm.
    pub fn footprint_mm(&self) -> f64 {
        match self.shape {
            WeightShape::Ball { diameter_mm, .. } => diameter_mm,
            WeightShape::HexNut(n) => n.across_corners_mm(),
            WeightShape::Shot(f) => f.pocket_diameter_mm,
        }
    }

    /// The weight's height through the plate (a ball's diameter, a nut's
    /// thickness), mm.
    pub fn height_mm(&self) -> f64 {
        match self.shape {
            WeightShape::Ball { diameter_mm, .. } => diameter_mm,
            WeightShape::HexNut(n) => n.thickness_mm,
            WeightShape::Shot(f) => f.fill_height_mm,
        }
    }

    /// The grid cell of this weight, mm: the given one, else the smallest
    /// whole millimetre at least the footprint plus [`CELL_WEB_MM`] (10 mm
    /// for 9 mm balls, the paper's; 13 mm for an M6 nut).
    pub fn cell_size_mm(&self) -> f64 {
        self.cell_size_mm
            .unwrap_or_else(|| (self.footprint_mm() + CELL_WEB_MM - 1e-9).ceil())
    }

    /// The least cell that holds this weight with [`MIN_CELL_ROOM_MM`] on
    /// each side of its footprint, mm.
    pub fn least_cell_mm(&self) -> f64 {
        self.footprint_mm() + 2.0 * MIN_CELL_ROOM_MM
    }

    /// Mass of one weight, g: a ball's density times its volume, a nut's
    /// catalogue mass.
    pub fn mass_g(&self) -> f64 {
        match self.shape {
            WeightShape::Ball {
                diameter_mm,
                density_g_per_cm3,
            } => {
                let r = diameter_mm / 2.0;
                density_g_per_cm3 * 1e-3 * 4.0 / 3.0 * std::f64::consts::PI * r * r * r
            }
            WeightShape::HexNut(n) => n.mass_g,
            WeightShape::Shot(f) => f.mass_g(),
        }
    }

    /// `∫ (y² + z²) dm / m` about the weight's centre (the same with `x`
    /// for `y`), mm²: a ball's `2 r² / 5`, a nut's `k² + t² / 12` (module
    /// doc).
    pub fn gyration_mm2(&self) -> f64 {
        match self.shape {
            WeightShape::Ball { diameter_mm, .. } => 0.1 * diameter_mm * diameter_mm,
            WeightShape::HexNut(n) => n.in_plane_gyration_mm2() + n.thickness_mm.powi(2) / 12.0,
            WeightShape::Shot(f) => {
                f.pocket_diameter_mm.powi(2) / 16.0 + f.fill_height_mm.powi(2) / 12.0
            }
        }
    }

    /// A ball's density, g/cm³; for a nut, its mass over its prism's
    /// volume.
    pub fn density_g_per_cm3(&self) -> f64 {
        match self.shape {
            WeightShape::Ball {
                density_g_per_cm3, ..
            } => density_g_per_cm3,
            WeightShape::HexNut(n) => {
                let r = n.across_corners_mm() / 2.0;
                let area =
                    1.5 * 3f64.sqrt() * r * r - std::f64::consts::PI * n.hole_mm * n.hole_mm / 4.0;
                n.mass_g / (area * n.thickness_mm) * 1e3
            }
            WeightShape::Shot(f) => {
                f.mass_g()
                    / (std::f64::consts::PI * f.pocket_diameter_mm.powi(2) / 4.0 * f.fill_height_mm)
                    * 1e3
            }
        }
    }

    /// What one of these is called in the sheet's steps: "ball", "nut" or
    /// "shot fill".
    pub fn noun(&self) -> &'static str {
        match self.shape {
            WeightShape::Ball { .. } => "ball",
            WeightShape::HexNut(_) => "nut",
            WeightShape::Shot(_) => "shot fill",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn m6() -> Weight {
        crate::material::Catalog::builtin()
            .weight("nut-m6")
            .unwrap()
            .clone()
    }

    #[test]
    fn a_nut_without_its_hole_is_a_regular_hexagon() {
        // A hexagonal prism's radius of gyration against a fine polygon's:
        // the hexagon of corners on radius R is its own 6-gon.
        let n = HexNut {
            across_flats_mm: 10.0,
            thickness_mm: 5.0,
            hole_mm: 0.0,
            mass_g: 1.0,
        };
        let r = n.across_corners_mm() / 2.0;
        let ring: Vec<[f64; 2]> = (0..6)
            .map(|i| {
                let a = std::f64::consts::TAU * f64::from(i) / 6.0;
                [r * a.cos(), r * a.sin()]
            })
            .collect();
        let m = crate::geometry::AreaMoments::of_ring(&ring);
        assert!((m.jyy_mm4 / m.area_mm2 - n.in_plane_gyration_mm2()).abs() < 1e-9);
        assert!((m.jxx_mm4 / m.area_mm2 - n.in_plane_gyration_mm2()).abs() < 1e-9);
        assert!((m.area_mm2 - 10.0 * 10.0 * 3f64.sqrt() / 2.0).abs() < 1e-9);
    }

    #[test]
    fn an_m6_nut_takes_a_13_mm_cell_and_its_catalogue_mass() {
        let w = m6();
        assert!(!w.is_ball());
        assert_eq!(w.cell_size_mm(), 13.0);
        assert!((w.footprint_mm() - 11.547).abs() < 1e-3);
        assert_eq!(w.width_mm(), 10.0);
        assert_eq!(w.noun(), "nut");
        // Steel's density within its range: the catalogue mass is a steel nut's.
        assert!(
            (7.0..8.2).contains(&w.density_g_per_cm3()),
            "{}",
            w.density_g_per_cm3()
        );
    }

    #[test]
    fn a_shot_fill_is_a_cylinder_of_its_packing() {
        let w = crate::material::Catalog::builtin()
            .weight("shot-bismuth")
            .unwrap()
            .clone();
        let f = *w.shot().unwrap();
        let volume_mm3 = std::f64::consts::PI * 25.0 * 6.0;
        assert!((w.mass_g() - 0.6 * 9.6e-3 * volume_mm3).abs() < 1e-12);
        assert!((w.density_g_per_cm3() - 0.6 * 9.6).abs() < 1e-12);
        // A uniform cylinder about a diameter through its centre: D²/16 + h²/12.
        assert!((w.gyration_mm2() - (100.0 / 16.0 + 36.0 / 12.0)).abs() < 1e-12);
        assert_eq!(
            (w.width_mm(), w.height_mm(), w.cell_size_mm()),
            (10.0, 6.0, 11.0)
        );
        let weighed = Weight {
            shape: WeightShape::Shot(ShotFill {
                mass_g: Some(2.5),
                ..f
            }),
            ..w
        };
        assert_eq!(weighed.mass_g(), 2.5);
    }

    #[test]
    fn an_entry_with_the_wrong_fields_for_its_shape_is_refused_by_name() {
        let parse = |t: &str| toml::from_str::<Weight>(t).map_err(|e| e.to_string());
        let e = parse("name = \"n\"\nshape = \"hex-nut\"\nacross_flats_mm = 10.0\nthickness_mm = 5.0\nhole_mm = 6.0\n").unwrap_err();
        assert!(e.contains("a hex nut needs mass_g"), "{e}");
        let e = parse("name = \"n\"\ndiameter_mm = 9.0\ndensity_g_per_cm3 = 7.8\nmass_g = 3.0\n")
            .unwrap_err();
        assert!(e.contains("mass_g is not a field of a ball"), "{e}");
        let e = parse("name = \"n\"\nshape = \"cube\"\n").unwrap_err();
        assert!(
            e.contains("shape 'cube', expected 'ball', 'hex-nut' or 'shot-fill'"),
            "{e}"
        );
        let e = parse("name = \"n\"\nshape = \"shot-fill\"\npocket_diameter_mm = 10.0\nfill_height_mm = 6.0\ndensity_g_per_cm3 = 9.6\nshot_diameter_mm = 3.8\n").unwrap_err();
        assert!(e.contains("a shot fill needs packing_fraction"), "{e}");
        // A nut's entry round-trips through JSON.
        let w = m6();
        let back: Weight = serde_json::from_str(&serde_json::to_string(&w).unwrap()).unwrap();
        assert_eq!(back, w);
    }
}
