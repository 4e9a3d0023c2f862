//! The controller as it is made: outline, handle, material, ball weight and
//! the state of every grid cell. It is the one source of truth of a design:
//! the cut geometry ([`Controller::cut`]), the neutral fabrication part
//! ([`Controller::part`]) and the exact mass properties
//! ([`Controller::mass_properties`]) are derived from it here and nowhere else.
//!
//! # Units
//! mm, g, g/cm³, handle frame.

use super::cut::{Ball, CutGeometry, Hole, Socket};
use super::records::WeightRecord;
use crate::mass::square_side_mm;
use crate::mass::{MassProperties, SocketDepth};
use crate::material::{Material, Weight};
use crate::outline::Handle;
use serde::{Deserialize, Serialize};

/// State of a grid cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CellState {
    /// Holds a ball in a socket.
    Ball,
    /// Carved by a centred square.
    Carved,
    /// Left solid.
    Solid,
}

/// One grid cell.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Cell {
    /// Index in `cells`.
    pub id: usize,
    /// Index of its mirrored pair.
    pub pair: usize,
    /// Centre, mm.
    pub center_mm: [f64; 2],
    /// Side, mm (10).
    pub size_mm: f64,
    /// State.
    pub state: CellState,
    /// Carving ratio `β` (carved area / cell area); 0 unless carved.
    pub carve_ratio: f64,
}

/// The controller: what is cut and assembled.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Controller {
    /// Where the outline came from, e.g. `paper-frame`.
    pub name: String,
    /// The outline, counter-clockwise `[x, y]`, mm.
    pub outline: Vec<[f64; 2]>,
    /// The handle, centred on the origin.
    pub handle: Handle,
    /// The plate material.
    pub material: Material,
    /// The ball weight.
    pub weight: WeightRecord,
    /// Every grid cell: #cells, `id` = index, mirrored cells share their state.
    pub cells: Vec<Cell>,
}

impl Controller {
    /// Diameter of every socket: the ball plus the material's clearance
    /// (a nut's hexagon across corners), mm.
    pub(crate) fn socket_diameter_mm(&self) -> f64 {
        self.material.socket_diameter_mm(&self.weight.weight())
    }

    /// The cut geometry: a ball cell becomes a socket and a ball (numbered
    /// from 1 in cell order), a carved cell a centred square of side
    /// `size · √β`.
    pub fn cut(&self) -> CutGeometry {
        let socket_mm = self.socket_diameter_mm();
        let weight = self.weight.weight();
        let shape = weight.socket_shape();
        let mut cut = CutGeometry::default();
        for c in &self.cells {
            match c.state {
                CellState::Ball => {
                    cut.sockets.push(Socket {
                        cell: c.id,
                        center_mm: c.center_mm,
                        diameter_mm: socket_mm,
                        shape,
                    });
                    cut.balls.push(Ball {
                        number: cut.balls.len() + 1,
                        cell: c.id,
                        center_mm: c.center_mm,
                        diameter_mm: weight.width_mm(),
                    });
                }
                CellState::Carved => cut.holes.push(Hole {
                    cell: c.id,
                    center_mm: c.center_mm,
                    side_mm: square_side_mm(c.size_mm, c.carve_ratio),
                }),
                CellState::Solid => {}
            }
        }
        cut
    }

    /// The neutral fabrication part of the controller, with `labels` for the
    /// writers that print them.
    pub fn part(&self, labels: Vec<String>) -> heft_formats::Part {
        let cut = self.cut();
        let weight = self.weight.weight();
        heft_formats::Part {
            outline: self.outline.clone(),
            holes: cut
                .holes
                .iter()
                .map(|h| heft_formats::SquareHole {
                    center_mm: h.center_mm,
                    side_mm: h.side_mm,
                })
                .collect(),
            sockets: cut
                .sockets
                .iter()
                .map(|s| heft_formats::Socket {
                    center_mm: s.center_mm,
                    diameter_mm: s.diameter_mm,
                    shape: s.shape,
                })
                .collect(),
            balls: cut
                .balls
                .iter()
                .map(|b| heft_formats::Ball {
                    number: b.number,
                    center_mm: b.center_mm,
                    diameter_mm: b.diameter_mm,
                })
                .collect(),
            thickness_mm: self.material.thickness_mm,
            material: self.material.name.clone(),
            weight: self.weight.name.clone(),
            labels,
            density_g_per_cm3: self.material.density_g_per_cm3,
            printed: self
                .material
                .cavity(&weight)
                .map(|c| heft_formats::Printed {
                    cavity_floor_mm: c.floor_mm,
                    cavity_top_mm: c.top_mm,
                    pause_z_mm: c.pause_z_mm(),
                    pause_layer: c.pause_layer(),
                    layer_height_mm: c.profile.layer_height_mm,
                    first_layer_height_mm: c.profile.first_layer_height_mm,
                }),
            press_fit: self.material.fit == crate::material::Fit::Press,
            nut: weight.hex_nut().map(|n| heft_formats::NutSize {
                across_flats_mm: n.across_flats_mm,
                thickness_mm: n.thickness_mm,
            }),
            shot: weight.shot().map(|f| heft_formats::ShotSize {
                fill_height_mm: f.fill_height_mm,
                mass_g: f.mass_g(),
                weighed: f.mass_g.is_some(),
            }),
            handle_rect_mm: [
                -self.handle.width_mm / 2.0,
                -self.handle.length_mm / 2.0,
                self.handle.width_mm / 2.0,
                self.handle.length_mm / 2.0,
            ],
        }
    }

    /// Exact mass properties of the cut and assembled controller: the plate
    /// minus its squares and sockets, plus the balls at mid-thickness.
    pub fn mass_properties(&self) -> MassProperties {
        part_mass_properties(&self.part(vec![]), &self.weight.weight())
    }
}

/// Exact mass properties of a fabrication part whose balls are `ball`: the
/// plate minus its squares and sockets, plus the balls at mid-thickness.
pub(crate) fn part_mass_properties(part: &heft_formats::Part, ball: &Weight) -> MassProperties {
    let depth = match &part.printed {
        None => SocketDepth::Through,
        Some(p) => SocketDepth::Sealed {
            height_mm: p.cavity_top_mm - p.cavity_floor_mm,
            center_z_mm: (p.cavity_floor_mm + p.cavity_top_mm - part.thickness_mm) / 2.0,
            ball_z_mm: p.cavity_floor_mm + ball.height_mm() / 2.0 - part.thickness_mm / 2.0,
        },
    };
    MassProperties::cut_plate(
        &part.outline,
        part.holes.iter().map(|h| (h.center_mm, h.side_mm)),
        part.sockets
            .iter()
            .map(|s| (s.center_mm, s.diameter_mm, s.shape)),
        depth,
        part.thickness_mm,
        part.density_g_per_cm3 * 1e-3,
        part.balls.iter().map(|b| b.center_mm),
        ball,
    )
}
