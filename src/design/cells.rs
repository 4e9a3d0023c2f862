//! Mass properties of one grid cell in each of its states, relative to the
//! solid plate: carved by a centred square, or holding a ball in a socket
//! (Fujinawa et al. 2017, Sec. 5.5.2–5.5.3, Fig. 9).
//!
//! # Units
//! g, g·mm, g·mm²; mm for sizes.

use super::grid::Grid;
use crate::geometry::{AreaMoments, Point};
use crate::mass::MassProperties;
use crate::material::{Material, Weight};

pub(crate) use crate::mass::square_side_mm;

/// Per-cell mass properties of the states of a grid.
#[derive(Debug, Clone)]
pub struct CellStates {
    /// Plate material removed by the largest carving (side `c √β_max`), per cell.
    pub carved_max: Vec<MassProperties>,
    /// Ball minus the plate material of its socket, per cell.
    pub ball_in_socket: Vec<MassProperties>,
    /// Socket diameter, mm.
    pub socket_diameter_mm: f64,
    /// Side of the largest carving, mm.
    pub max_side_mm: f64,
}

impl CellStates {
    /// Computes the states of every cell of `grid`.
    pub fn new(grid: &Grid, material: &Material, weight: &Weight, max_carve_ratio: f64) -> Self {
        let socket_diameter_mm = material.socket_diameter_mm(weight);
        let max_side_mm = square_side_mm(grid.options.cell_size_mm, max_carve_ratio);
        let carved =
            |c: Point| MassProperties::plate(&AreaMoments::square(c, max_side_mm), material);
        let ball = |c: Point| MassProperties::ball_in_socket(c, material, weight);
        CellStates {
            carved_max: grid.centers.iter().map(|&c| carved(c)).collect(),
            ball_in_socket: grid.centers.iter().map(|&c| ball(c)).collect(),
            socket_diameter_mm,
            max_side_mm,
        }
    }

    /// Mass properties of a layout: `plate` (the solid outline) with balls
    /// in the pairs flagged in `balls` and the others carved by `beta`.
    pub(crate) fn layout_properties(
        &self,
        plate: MassProperties,
        grid: &Grid,
        material: &Material,
        balls: &[bool],
        beta: &[f64],
    ) -> MassProperties {
        let c = grid.options.cell_size_mm;
        (0..grid.pairs.len()).fold(plate, |acc, p| {
            if balls[p] {
                acc + Self::sum(&self.ball_in_socket, &grid.pairs[p])
            } else if beta[p] > 0.0 {
                let side = square_side_mm(c, beta[p]);
                acc - grid.pairs[p]
                    .iter()
                    .map(|&i| {
                        MassProperties::plate(&AreaMoments::square(grid.centers[i], side), material)
                    })
                    .sum::<MassProperties>()
            } else {
                acc
            }
        })
    }

    /// Sum over the cells of a pair.
    pub fn sum(values: &[MassProperties], pair: &[usize]) -> MassProperties {
        pair.iter().map(|&i| values[i]).sum()
    }
}
