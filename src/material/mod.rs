//! Plate materials and ball weights as data: the built-ins of
//! `templates/materials.toml` plus any from a user's TOML file.
//!
//! A material is laser cut (its sockets are through holes the balls are
//! glued or pressed into) or, with a `[material.print]` profile, printed:
//! each ball is sealed in a closed cavity, dropped in when the print pauses.
//! The printed plate's thickness follows from the ball ([`Material::for_weight`]):
//! layer boundaries sit at `z_k = first_layer_height + k · layer_height`
//! from the bed; the cavity's floor is the first boundary at or above
//! `shell_mm`, its top the first boundary at or above the floor plus the
//! ball's diameter and the profile's `headroom_mm`, and the plate's top the
//! first boundary at or above the cavity's top plus `shell_mm` (and at or
//! above `thickness_mm`). The cavity is open to the top and at full depth
//! when the layer ending at its top is done: the print pauses before the
//! next layer, the first to bridge it. With no headroom that layer closes
//! onto the ball's top (less than a layer above it): the ball is held
//! between the floor and the bridge, without glue, and cannot rattle up and
//! down; across, the cavity is the ball plus `socket_clearance_mm`.
//!
//! # Units
//! `thickness_mm`, `diameter_mm`, `socket_clearance_mm`, `shell_mm`, layer
//! heights in mm; `density_g_per_cm3` in g/cm³ (1 g/cm³ = 10⁻³ g/mm³).

mod catalog;
mod weight;

pub(crate) use catalog::{validate_material, validate_weight};
pub use catalog::{
    Catalog, MAX_DENSITY_G_PER_CM3, MAX_THICKNESS_MM, MIN_BALL_DIAMETER_MM, MIN_DENSITY_G_PER_CM3,
    MIN_THICKNESS_MM,
};

use crate::error::Field;
use serde::{Deserialize, Serialize};
pub use weight::{HexNut, ShotFill, Weight, WeightShape};

/// The built-in materials, embedded at compile time.
pub const BUILTIN_MATERIALS_TOML: &str = include_str!("../../templates/materials.toml");
/// The built-in weights, embedded at compile time.
pub const BUILTIN_WEIGHTS_TOML: &str = include_str!("../../templates/weights.toml");
/// The web a ball's cell keeps around it by the default cell rule
/// ([`Weight::cell_size_mm`]), mm.
pub const CELL_WEB_MM: f64 = 1.0;
/// Least room between a ball and its cell's side a weight file may leave,
/// mm per side (a socket's clearance and a web must fit).
pub const MIN_CELL_ROOM_MM: f64 = 0.25;

/// Default plate material: the paper's 5.5 mm MDF.
pub const DEFAULT_MATERIAL: &str = "mdf-5.5";
/// Default weight: the paper's 9 mm lead ball.
pub const DEFAULT_WEIGHT: &str = "lead-9";
/// Default socket fit clearance when a material file gives none, mm.
pub const DEFAULT_SOCKET_CLEARANCE_MM: f64 = 0.1;
/// Least Young's modulus a material file may give, MPa (a soft foam).
pub const MIN_YOUNGS_MODULUS_MPA: f64 = 1.0;
/// Largest Young's modulus a material file may give, MPa (above steel's).
pub const MAX_YOUNGS_MODULUS_MPA: f64 = 500_000.0;
/// Least bending strength a material file may give, MPa.
pub const MIN_BENDING_STRENGTH_MPA: f64 = 0.1;
/// Largest bending strength a material file may give, MPa.
pub const MAX_BENDING_STRENGTH_MPA: f64 = 5_000.0;
/// Largest material file heft reads, bytes.
const MAX_FILE_BYTES: u64 = 1 << 20;

/// A plate material: a sheet of constant thickness and density.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Material {
    /// Name used on the command line, e.g. `mdf-5.5`.
    pub name: String,
    /// Sheet thickness, mm.
    pub thickness_mm: f64,
    /// Density, g/cm³.
    pub density_g_per_cm3: f64,
    /// Diameter added to a ball's for its socket, mm; default 0.1.
    #[serde(default = "default_clearance")]
    pub socket_clearance_mm: f64,
    /// Free text.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub description: String,
    /// The print profile of a printed material; `None` for a laser-cut one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub print: Option<PrintProfile>,
    /// Diameter added to a ball's for a press-fit socket, mm (negative: the
    /// socket is smaller than the ball); `None` when the material takes no
    /// press fit (brittle, or printed); default none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub press_fit_clearance_mm: Option<f64>,
    /// How the balls are held: glued into sockets with the glue clearance
    /// (the default), or pressed into press-fit sockets.
    #[serde(default, skip_serializing_if = "Fit::is_glue")]
    pub fit: Fit,
    /// What the structural analysis needs of the material; `None` when the
    /// material file gives none (then the plate is not analysed); default none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mechanics: Option<Mechanics>,
}

/// A plate material's elastic constants and strength, isotropic, at room
/// temperature and moisture. For a printed material, the values within a
/// layer (the plate bends in its plane's layers).
///
/// # Units
/// `youngs_modulus_mpa`, `bending_strength_mpa` in MPa (N/mm²).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Mechanics {
    /// Young's modulus in bending (flexural modulus), MPa.
    pub youngs_modulus_mpa: f64,
    /// Bending strength (modulus of rupture, flexural strength), MPa.
    pub bending_strength_mpa: f64,
    /// Poisson's ratio.
    pub poisson_ratio: f64,
}

/// How a laser-cut plate holds its balls.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Fit {
    /// Sockets `socket_clearance_mm` wider than the ball; each ball glued.
    #[default]
    Glue,
    /// Sockets of `press_fit_clearance_mm`; each ball pressed in.
    Press,
}

impl Fit {
    /// Whether this is the default, glue.
    pub fn is_glue(&self) -> bool {
        *self == Fit::Glue
    }
}

fn default_clearance() -> f64 {
    DEFAULT_SOCKET_CLEARANCE_MM
}

/// Default shell of material above and below a ball's cavity, mm.
pub const DEFAULT_SHELL_MM: f64 = 1.2;
/// Default layer height of a printed plate, mm.
pub const DEFAULT_LAYER_HEIGHT_MM: f64 = 0.2;
/// Slack when a height is compared with a layer boundary, mm.
const LAYER_EPS_MM: f64 = 1e-6;

/// How a printed plate is sliced: the settings heft's geometry and mass
/// assume. The density of the material is that of a print at 100 % infill.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PrintProfile {
    /// Solid material below and above each ball's cavity, mm; default 1.2.
    #[serde(default = "default_shell")]
    pub shell_mm: f64,
    /// Layer height, mm; default 0.2.
    #[serde(default = "default_layer")]
    pub layer_height_mm: f64,
    /// First layer height, mm; default 0.2.
    #[serde(default = "default_layer")]
    pub first_layer_height_mm: f64,
    /// Height left above the ball before the cavity's top is rounded up to
    /// a layer boundary, mm: 0 (the built-ins) lets the first bridging layer
    /// close onto the ball and hold it; default, when a file gives none,
    /// the material's `socket_clearance_mm` (the rule before the field
    /// existed, so an older design keeps its cavities).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub headroom_mm: Option<f64>,
}

fn default_shell() -> f64 {
    DEFAULT_SHELL_MM
}

fn default_layer() -> f64 {
    DEFAULT_LAYER_HEIGHT_MM
}

impl PrintProfile {
    /// The first layer boundary at or above `z_mm` (from the bed), mm.
    pub fn boundary_at_or_above(&self, z_mm: f64) -> f64 {
        let first = self.first_layer_height_mm;
        if z_mm <= first + LAYER_EPS_MM {
            return first;
        }
        let k = ((z_mm - first - LAYER_EPS_MM) / self.layer_height_mm).ceil();
        first + k * self.layer_height_mm
    }

    /// The 1-based number of the layer whose top is at `top_mm`.
    pub fn layer_number(&self, top_mm: f64) -> u32 {
        let k = ((top_mm - self.first_layer_height_mm) / self.layer_height_mm).round();
        crate::num::to_u32(crate::num::to_usize(k.max(0.0))).saturating_add(1)
    }
}

/// The cavity of a printed plate that seals a ball, heights from the bed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cavity {
    /// Floor of the cavity (the ball rests on it), mm from the bed.
    pub floor_mm: f64,
    /// Top of the cavity (the last layer before the pause ends here), mm.
    pub top_mm: f64,
    /// Plate thickness, mm.
    pub plate_mm: f64,
    /// Cavity diameter (the socket's: across corners for a nut's
    /// hexagon), mm.
    pub diameter_mm: f64,
    /// Height of the weight it holds (a ball's diameter, a nut's
    /// thickness), mm.
    pub weight_height_mm: f64,
    /// The print profile the heights come from.
    pub profile: PrintProfile,
}

impl Cavity {
    /// Height of the cavity, mm.
    pub fn height_mm(&self) -> f64 {
        self.top_mm - self.floor_mm
    }

    /// Centre of the cavity above the plate's mid-plane (handle frame `z`), mm.
    pub fn center_z_mm(&self) -> f64 {
        (self.floor_mm + self.top_mm - self.plate_mm) / 2.0
    }

    /// Centre of a weight resting on the floor, handle frame `z`, mm.
    pub fn ball_z_mm(&self) -> f64 {
        self.floor_mm + self.weight_height_mm / 2.0 - self.plate_mm / 2.0
    }

    /// Height of the pause, mm from the bed: the top of the first layer
    /// that bridges the cavity (slicers key a pause by this `print_z`).
    pub fn pause_z_mm(&self) -> f64 {
        self.top_mm + self.profile.layer_height_mm
    }

    /// The 1-based number of the layer the print pauses before.
    pub fn pause_layer(&self) -> u32 {
        self.profile.layer_number(self.pause_z_mm())
    }
}
impl Material {
    /// Density in g/mm³.
    pub(crate) fn density_g_per_mm3(&self) -> f64 {
        self.density_g_per_cm3 * 1e-3
    }

    /// Diameter of the socket `weight` sits in, mm: a ball's plus this
    /// material's fit clearance; for a hex nut, the corners' circle of a
    /// hexagon the clearance wider across flats than the nut,
    /// `(s + clearance) · 2 / √3`.
    pub fn socket_diameter_mm(&self, weight: &Weight) -> f64 {
        match weight.shape {
            WeightShape::Ball { diameter_mm, .. } => diameter_mm + self.socket_clearance_mm,
            WeightShape::HexNut(n) => {
                (n.across_flats_mm + self.socket_clearance_mm) * 2.0 / 3f64.sqrt()
            }
            // Shot fills its cavity: no fit to allow for.
            WeightShape::Shot(f) => f.pocket_diameter_mm,
        }
    }

    /// Whether this plate can hold `weight`; the message says why not: shot
    /// needs a printed plate's sealed cavity, filled to its top (its fill
    /// height a whole number of layers above the cavity's floor).
    pub fn holds(&self, weight: &Weight) -> std::result::Result<(), String> {
        let Some(f) = weight.shot() else {
            return Ok(());
        };
        let Some(c) = self.cavity(weight) else {
            return Err(format!(
                "{} is shot, which needs a sealed cavity: {} is laser cut; choose a printed material (e.g. pla-100)",
                weight.name, self.name
            ));
        };
        if (c.height_mm() - f.fill_height_mm).abs() > LAYER_EPS_MM {
            let layer = c.profile.layer_height_mm;
            let below = (c.height_mm() - layer).max(layer);
            return Err(format!(
                "{}'s fill_height_mm {} mm is not a whole number of {}'s {layer} mm layers above its cavity floor \
                 (the layer after the pause must close onto the shot): use {} or {} mm",
                weight.name,
                crate::parse::show(f.fill_height_mm),
                self.name,
                crate::parse::show((below * 1e6).round() / 1e6),
                crate::parse::show((c.height_mm() * 1e6).round() / 1e6)
            ));
        }
        Ok(())
    }

    /// The shape of the socket `weight` sits in: a hexagon for a nut, else
    /// a circle.
    pub fn socket_shape(weight: &Weight) -> heft_formats::SocketShape {
        if weight.hex_nut().is_some() {
            heft_formats::SocketShape::Hexagon
        } else {
            heft_formats::SocketShape::Circle
        }
    }

    /// Checks every field's range; the message names the field.
    pub fn validate(&self) -> std::result::Result<(), String> {
        validate_material(self)
    }

    /// The material's mechanics; for a material recorded without them (a
    /// `design.json` from before materials carried them), those of the
    /// built-in material of the same name and density.
    pub fn mechanics_or_builtin(&self) -> Option<Mechanics> {
        self.mechanics.or_else(|| {
            Catalog::builtin()
                .material(&self.name)
                .ok()
                .filter(|m| m.density_g_per_cm3 == self.density_g_per_cm3)
                .and_then(|m| m.mechanics)
        })
    }

    /// Whether the plate is printed (else laser cut).
    pub fn is_printed(&self) -> bool {
        self.print.is_some()
    }

    /// The cavity that seals a ball of `weight` in a printed plate (see the
    /// module doc); `None` for a laser-cut material.
    pub fn cavity(&self, weight: &Weight) -> Option<Cavity> {
        let profile = self.print?;
        let diameter_mm = self.socket_diameter_mm(weight);
        let floor_mm = profile.boundary_at_or_above(profile.shell_mm);
        // Shot is poured level to the fill's height: nothing above it.
        let headroom_mm = if weight.shot().is_some() {
            0.0
        } else {
            profile.headroom_mm.unwrap_or(self.socket_clearance_mm)
        };
        let top_mm = profile.boundary_at_or_above(floor_mm + weight.height_mm() + headroom_mm);
        let plate_mm =
            profile.boundary_at_or_above((top_mm + profile.shell_mm).max(self.thickness_mm));
        Some(Cavity {
            floor_mm,
            top_mm,
            plate_mm,
            diameter_mm,
            weight_height_mm: weight.height_mm(),
            profile,
        })
    }

    /// The material with its sockets sized for `fit`: a press fit takes the
    /// material's `press_fit_clearance_mm`. The message says why a material
    /// takes no press fit.
    pub fn with_fit(&self, fit: Fit) -> std::result::Result<Material, String> {
        let mut m = self.clone();
        if fit == Fit::Press {
            if self.is_printed() {
                return Err(format!(
                    "{} is printed: its balls are sealed in cavities, so there is no fit to choose (use the glue fit)",
                    self.name
                ));
            }
            let c = self.press_fit_clearance_mm.ok_or_else(|| {
                format!(
                    "{} takes no press fit (no press_fit_clearance_mm: {}); use the glue fit",
                    self.name,
                    if self.description.is_empty() {
                        "see the materials file"
                    } else {
                        &self.description
                    }
                )
            })?;
            m.socket_clearance_mm = c;
            m.fit = Fit::Press;
        }
        Ok(m)
    }

    /// The material as a plate holding balls of `weight`: a printed plate
    /// takes the thickness that seals the balls; a cut one is unchanged.
    pub fn for_weight(&self, weight: &Weight) -> Material {
        let mut m = self.clone();
        if let Some(c) = self.cavity(weight) {
            m.thickness_mm = c.plate_mm;
        }
        m
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::Error;
    use std::path::Path;

    #[test]
    fn builtins_are_valid_and_complete() {
        let cat = Catalog::builtin();
        for name in ["mdf-5.5", "plywood-3", "acrylic-5", "pla-100"] {
            let m = cat.material(name).unwrap();
            validate_material(m).unwrap();
        }
        for name in ["lead-9", "steel-9", "steel-3/8in", "steel-8", "steel-10"] {
            let w = cat.weight(name).unwrap();
            validate_weight(w).unwrap();
            assert!(!w.source.is_empty(), "{name} names its source");
            // The built-ins' cells are the rule's.
            let rule = Weight {
                cell_size_mm: None,
                ..w.clone()
            };
            assert_eq!(w.cell_size_mm(), rule.cell_size_mm(), "{name}");
        }
        assert_eq!(cat.weight("lead-9").unwrap().cell_size_mm(), 10.0);
        assert_eq!(cat.weight("steel-3/8in").unwrap().cell_size_mm(), 11.0);
        let mdf = cat.material("mdf-5.5").unwrap();
        assert_eq!((mdf.thickness_mm, mdf.density_g_per_cm3), (5.5, 0.75));
        // A 9 mm lead ball weighs 4.33 g.
        assert!((cat.weight("lead-9").unwrap().mass_g() - 4.3284).abs() < 1e-3);
    }

    #[test]
    fn user_file_adds_and_overrides() {
        let mut cat = Catalog::builtin();
        let text = "[[material]]\nname = \"mdf-5.5\"\nthickness_mm = 6.0\ndensity_g_per_cm3 = 0.8\n\n[[material]]\nname = \"oak-4\"\nthickness_mm = 4.0\ndensity_g_per_cm3 = 0.7\n";
        cat.merge_toml(text, Path::new("m.toml")).unwrap();
        assert_eq!(cat.material("mdf-5.5").unwrap().thickness_mm, 6.0);
        assert_eq!(cat.material("oak-4").unwrap().socket_clearance_mm, 0.1);
    }

    #[test]
    fn bad_user_file_names_field() {
        let mut cat = Catalog::builtin();
        let err = cat
            .merge_toml(
                "[[material]]\nname = \"x\"\nthickness_mm = -1\ndensity_g_per_cm3 = 0.8\n",
                Path::new("m.toml"),
            )
            .unwrap_err();
        let msg = err.to_string();
        assert!(
            msg.contains("m.toml") && msg.contains("thickness_mm"),
            "{msg}"
        );
        assert!(err.is_user_error());
        let err = cat
            .merge_toml("[[material]]\nname = 3\n", Path::new("m.toml"))
            .unwrap_err();
        assert!(err.to_string().contains("m.toml"));
        assert!(matches!(
            cat.material("nope"),
            Err(Error::UnknownName { .. })
        ));
    }

    #[test]
    fn printed_plate_seals_lead_balls_on_layer_boundaries() {
        let cat = Catalog::builtin();
        let (pla, lead) = cat.plate("pla-100", "lead-9", Fit::Glue).unwrap();
        let c = pla.cavity(&lead).unwrap();
        let near = |a: f64, b: f64| (a - b).abs() < 1e-9;
        // Floor on the boundary at the 1.2 mm shell, top at 1.2 + 9 (no
        // headroom: the bridge closes onto the ball), plate at top + 1.2:
        // all on 0.2 mm layers; across, the ball plus 0.3 mm.
        assert!(
            near(c.floor_mm, 1.2) && near(c.top_mm, 10.2) && near(c.plate_mm, 11.4),
            "{c:?}"
        );
        assert!(near(c.diameter_mm, 9.3));
        assert!(near(pla.thickness_mm, 11.4));
        assert!(near(c.pause_z_mm(), 10.4));
        assert_eq!(c.pause_layer(), 52);
        assert!(near(c.ball_z_mm(), 1.2 + 4.5 - 5.7));
        // A profile without headroom_mm (a design.json from before) keeps
        // the old rule: the socket clearance above the ball.
        let old = Material {
            print: pla.print.map(|p| PrintProfile {
                headroom_mm: None,
                ..p
            }),
            socket_clearance_mm: 0.4,
            ..pla.clone()
        };
        let c = old.cavity(&lead).unwrap();
        assert!(near(c.top_mm, 10.6) && near(c.plate_mm, 11.8), "{c:?}");
        // Raising the plate again changes nothing.
        assert_eq!(pla.for_weight(&lead), pla);
        let (mdf, _) = cat.plate("mdf-5.5", "lead-9", Fit::Glue).unwrap();
        assert!(mdf.cavity(&lead).is_none() && mdf.thickness_mm == 5.5);
    }

    #[test]
    fn a_press_fit_narrows_the_sockets_where_the_material_takes_one() {
        let cat = Catalog::builtin();
        let (mdf, lead) = cat.plate("mdf-5.5", "lead-9", Fit::Press).unwrap();
        assert_eq!(mdf.fit, Fit::Press);
        assert!(mdf.socket_diameter_mm(&lead) < lead.width_mm());
        for (name, why) in [("acrylic-5", "no press fit"), ("pla-100", "sealed")] {
            let e = cat
                .plate(name, "lead-9", Fit::Press)
                .unwrap_err()
                .to_string();
            assert!(e.contains("fit") && e.contains(why), "{e}");
        }
    }

    #[test]
    fn layer_boundaries_round_up() {
        let p = PrintProfile {
            shell_mm: 1.0,
            layer_height_mm: 0.15,
            first_layer_height_mm: 0.3,
            headroom_mm: Some(0.0),
        };
        let near = |a: f64, b: f64| (a - b).abs() < 1e-9;
        assert!(near(p.boundary_at_or_above(0.1), 0.3));
        assert!(near(p.boundary_at_or_above(1.0), 1.05));
        assert!(near(p.boundary_at_or_above(1.05), 1.05));
        assert_eq!(p.layer_number(1.05), 6);
        let m = Material {
            print: Some(PrintProfile {
                layer_height_mm: 0.0,
                ..p
            }),
            ..Catalog::builtin().material("pla-100").unwrap().clone()
        };
        assert!(m.validate().unwrap_err().contains("print.layer_height_mm"));
    }
}
