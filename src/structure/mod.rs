//! Strength, deflection and vibration of the plate as cut, swung flat.
//!
//! # The load case
//! The plate is clamped over the handle rectangle (the hand) and swung
//! flat: it turns about the handle frame's `x` axis through the origin at
//! angular acceleration `α` and angular velocity `ω`. A point at `y` then
//! accelerates `α y` out of the plane and `ω² y` toward the axis; with
//! gravity `g` acting out of the plane in the same sense (the worst of the
//! plate's orientations), the inertial load is
//!
//! - out of plane, `ρ t (α y + g)` per unit area on the plate and
//!   `m (α y + g)` on each ball;
//! - in plane, `ρ t ω² y` along `+y` (centripetal), and `m ω² y` per ball.
//!
//! # The analysis
//! Kirchhoff plate bending on Morley triangles ([`morley`]) for the
//! out-of-plane load and plane stress on linear triangles (constant strain)
//! for the in-plane one, on a refined constrained Delaunay mesh of the face
//! ([`mesh`]); every degree of freedom over the handle fixed; the systems
//! factorized by QDLDL (`system`). A mirror-symmetric plate is solved on
//! its half, with the symmetric and antisymmetric conditions on the axis
//! (`mirror`; the steps and their schedule: `analysis`). A laser-cut
//! plate's ball sits in a through socket, glued or pressed to its rim: its
//! mass is spread evenly along the rim. A printed plate's ball is sealed in a cavity: the
//! triangles over it lose the cavity's share of the section
//! (`1 − (c³ + 12 c e²)/t³` in bending and `1 − c/t` in plane, cavity
//! height `c` at offset `e` from the mid-plane) and carry the ball's mass
//! spread over their area.
//!
//! The surface stress is `σ = 6 M / t² ± N / t`, the larger principal
//! stress magnitude of the top and bottom faces on each triangle. At the
//! square holes' corners and the clamp's ends the plate-theory stress is
//! singular and grows as the mesh is refined, while plate theory itself
//! does not hold over lengths below the thickness; the stress the plate is
//! judged by is therefore the stress averaged over a disc of radius the
//! plate's thickness around each triangle (the area method of the theory
//! of critical distances, Taylor 2007, "The Theory of Critical Distances",
//! Elsevier, ch. 2), which converges. The raw largest triangle stress and
//! the area's 99th percentile are reported beside it.
//!
//! The first natural frequency of the plate with its balls (the handle
//! clamped) comes from subspace iteration (`modes`) on the consistent
//! mass matrix.
//!
//! # Units
//! mm, N, tonnes inside (N = t·mm/s²), MPa; reported lengths in mm,
//! stresses in MPa, frequencies in Hz, accelerations in rad/s² and rad/s.

mod analysis;
pub(crate) mod bending;
pub(crate) mod loads;
pub(crate) mod membrane;
pub mod mesh;
pub(crate) mod mirror;
pub(crate) mod modes;
pub mod morley;
pub(crate) mod ordering;
pub(crate) mod stress;
pub(crate) mod system;

use crate::error::{Field, Result};
pub use analysis::{analyse, analyse_mesh};
use heft_formats::Point;
use mesh::{MeshOptions, PlateMesh};
use serde::{Deserialize, Serialize};
use std::time::Duration;

/// Default angular acceleration of the swing, rad/s².
pub const DEFAULT_SWING_ALPHA_RAD_PER_S2: f64 = 300.0;
/// Default angular velocity of the swing, rad/s.
pub const DEFAULT_SWING_OMEGA_RAD_PER_S: f64 = 20.0;
/// Standard gravity, mm/s².
pub const STANDARD_GRAVITY_MM_PER_S2: f64 = 9_806.65;

/// The swing the plate is analysed under.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SwingLoad {
    /// Angular acceleration about the handle's `x` axis, rad/s²; default
    /// [`DEFAULT_SWING_ALPHA_RAD_PER_S2`].
    pub alpha_rad_per_s2: f64,
    /// Angular velocity, rad/s; default [`DEFAULT_SWING_OMEGA_RAD_PER_S`].
    pub omega_rad_per_s: f64,
    /// Gravity out of the plane, mm/s²; default [`STANDARD_GRAVITY_MM_PER_S2`].
    pub gravity_mm_per_s2: f64,
}

impl Default for SwingLoad {
    fn default() -> Self {
        Self {
            alpha_rad_per_s2: DEFAULT_SWING_ALPHA_RAD_PER_S2,
            omega_rad_per_s: DEFAULT_SWING_OMEGA_RAD_PER_S,
            gravity_mm_per_s2: STANDARD_GRAVITY_MM_PER_S2,
        }
    }
}

impl SwingLoad {
    /// The load, refused when a value is out of its range
    /// (`limits`).
    pub fn validate(&self) -> Result<()> {
        crate::limits::check(
            Field::SwingAlpha,
            self.alpha_rad_per_s2,
            crate::limits::SWING_ALPHA_RAD_PER_S2,
        )?;
        crate::limits::check(
            Field::SwingOmega,
            self.omega_rad_per_s,
            crate::limits::SWING_OMEGA_RAD_PER_S,
        )?;
        Ok(())
    }
}

/// Safety factors under this are warned of on the assembly sheet.
pub const SHEET_WARNING_SAFETY: f64 = 3.0;
/// Default least safety factor against the bending strength.
pub const DEFAULT_MIN_SAFETY: f64 = 2.0;
/// Default largest deflection under the swing, mm.
pub const DEFAULT_MAX_DEFLECTION_MM: f64 = 40.0;
/// Default least first natural frequency, Hz.
pub const DEFAULT_MIN_FREQUENCY_HZ: f64 = 8.0;

/// What a plate must keep to under the swing: the `strength` and
/// `stiffness` checks, and the optimizer's structural limit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Requirements {
    /// Least safety factor; default [`DEFAULT_MIN_SAFETY`].
    pub min_safety: f64,
    /// Largest deflection, mm; default [`DEFAULT_MAX_DEFLECTION_MM`].
    pub max_deflection_mm: f64,
    /// Least first natural frequency, Hz; default [`DEFAULT_MIN_FREQUENCY_HZ`].
    pub min_frequency_hz: f64,
}

impl Default for Requirements {
    fn default() -> Self {
        Self {
            min_safety: DEFAULT_MIN_SAFETY,
            max_deflection_mm: DEFAULT_MAX_DEFLECTION_MM,
            min_frequency_hz: DEFAULT_MIN_FREQUENCY_HZ,
        }
    }
}

impl Requirements {
    /// The requirements, refused when a value is out of its range.
    pub fn validate(&self) -> Result<()> {
        use crate::limits::{check, MAX_DEFLECTION_MM, MIN_FREQUENCY_HZ, MIN_SAFETY};
        check(Field::MinSafety, self.min_safety, MIN_SAFETY)?;
        check(
            Field::MaxDeflection,
            self.max_deflection_mm,
            MAX_DEFLECTION_MM,
        )?;
        check(Field::MinFrequency, self.min_frequency_hz, MIN_FREQUENCY_HZ)?;
        Ok(())
    }
}

/// How the plate is analysed.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StructureOptions {
    /// The swing; default [`SwingLoad::default`].
    pub load: SwingLoad,
    /// The mesh; default [`MeshOptions::default`].
    pub mesh: MeshOptions,
}

/// What the analysis found, as `design.json` keeps it (`result.structure`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Structure {
    /// The swing analysed.
    pub load: SwingLoad,
    /// The plate material.
    pub material: String,
    /// Its bending strength, MPa.
    pub bending_strength_mpa: f64,
    /// Largest out-of-plane deflection, mm.
    pub max_deflection_mm: f64,
    /// Where, mm.
    pub max_deflection_at_mm: Point,
    /// Deflection at the tip (the plate's point farthest along `+y`), mm.
    pub tip_deflection_mm: f64,
    /// Largest surface stress averaged over a disc of the plate's
    /// thickness (the stress the safety factor is of), MPa.
    pub max_stress_mpa: f64,
    /// Where, mm.
    pub max_stress_at_mm: Point,
    /// Largest stress of one triangle of the mesh (mesh dependent at
    /// corners), MPa.
    pub peak_stress_mpa: f64,
    /// The stress exceeded on 1 % of the plate's area, MPa.
    pub p99_stress_mpa: f64,
    /// Largest in-plane (membrane) stress, averaged as `max_stress_mpa`, MPa.
    pub in_plane_stress_mpa: f64,
    /// Bending strength over the largest averaged stress.
    pub safety_factor: f64,
    /// Lowest natural frequency, handle clamped, Hz.
    pub first_frequency_hz: f64,
    /// Triangles of the mesh.
    pub mesh_triangles: usize,
}

/// What keeping the strength took the optimizer (`design.json`
/// `result.strengthening`): its carving capped where the swung plate was
/// over-stressed, and the design optimized again.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Strengthening {
    /// Re-optimizations under caps.
    pub rounds: usize,
    /// Pairs of cells whose carving was capped.
    pub capped_pairs: usize,
    /// Safety factor of the design before any cap.
    pub first_safety: f64,
    /// Its mass, g.
    pub first_mass_g: f64,
}

/// The analysis with its fields on the mesh, for maps.
#[derive(Debug, Clone)]
pub struct Analysis {
    /// The summary.
    pub structure: Structure,
    /// The mesh.
    pub mesh: PlateMesh,
    /// Deflection at each vertex, mm: #vertices.
    pub deflection_mm: Vec<f64>,
    /// Surface stress of each triangle, MPa: #triangles.
    pub stress_mpa: Vec<f64>,
    /// That stress averaged over the thickness's disc, MPa: #triangles.
    pub averaged_stress_mpa: Vec<f64>,
    /// Wall-clock time of each step.
    pub timings: StructureTimings,
}

/// Wall-clock time of each step of an analysis.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StructureTimings {
    /// Meshing the plate.
    pub mesh: Duration,
    /// The vertices' elimination order and the element stiffnesses of the
    /// bending system (the plane-stress system is assembled, factorized and
    /// solved beside it, on another thread: [`StructureTimings::plane_stress`]).
    pub assemble: Duration,
    /// Factorizing the bending stiffness matrix (its mass and load are
    /// integrated beside it, on another thread).
    pub factor: Duration,
    /// Solving for the deflection.
    pub solve: Duration,
    /// The surface stresses and their average (the first mode is found
    /// beside them, on another thread; the in-plane stress's average beside
    /// the bending system, on the plane-stress system's thread).
    pub stress: Duration,
    /// The first natural frequency (of a half, its symmetric modes').
    pub modes: Duration,
    /// The plane-stress system's thread, beside the bending system's
    /// assembly, factorization and solve: its assembly, factorization,
    /// solve and averaged stress (on a half, the antisymmetric first mode
    /// follows on that thread, beside the stresses and the symmetric one,
    /// and is timed within `wall` only).
    pub plane_stress: Duration,
    /// The whole analysis (the mesh included when it made it), from its
    /// start to its result: what the steps above take on two cores.
    pub wall: Duration,
}

#[cfg(test)]
mod tests;
