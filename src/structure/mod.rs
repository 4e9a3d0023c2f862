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
//! factorized by QDLDL (`system`). A laser-cut plate's ball sits in a
//! through socket, glued or pressed to its rim: its mass is spread evenly
//! along the rim. A printed plate's ball is sealed in a cavity: the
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

pub(crate) mod bending;
pub(crate) mod loads;
pub(crate) mod membrane;
pub mod mesh;
pub(crate) mod modes;
pub mod morley;
pub(crate) mod ordering;
pub(crate) mod stress;
pub(crate) mod system;

use crate::error::{Error, Field, Result};
use crate::material::Mechanics;
use bending::{Bending, Inertia};
use heft_formats::{Part, Point};
use loads::Loading;
use membrane::Membrane;
use mesh::{MeshOptions, PlateMesh};
use nalgebra::Matrix3;
use serde::{Deserialize, Serialize};
use std::time::{Duration, Instant};
use stress::{area_quantile, argmax, averaged, principal, tip_deflection};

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
    /// The first natural frequency.
    pub modes: Duration,
    /// The plane-stress system's thread, beside the bending system's
    /// assembly, factorization and solve: its assembly, factorization,
    /// solve and averaged stress.
    pub plane_stress: Duration,
    /// The whole analysis (the mesh included when it made it), from its
    /// start to its result: what the steps above take on two cores.
    pub wall: Duration,
}

/// Analyses `part` under `options.load`: its material's `mechanics`, each
/// ball of `ball_mass_g`.
pub fn analyse(
    part: &Part,
    mechanics: &Mechanics,
    ball_mass_g: f64,
    options: &StructureOptions,
) -> Result<Analysis> {
    let t = Instant::now();
    let mesh = PlateMesh::of_part(part, &options.mesh)
        .map_err(|e| Error::Internal(format!("structure: {}", e.0)))?;
    let meshing = t.elapsed();
    let mut a = analyse_mesh(part, mechanics, ball_mass_g, options, mesh)?;
    a.timings.mesh = meshing;
    a.timings.wall = t.elapsed();
    Ok(a)
}

/// The analysis on a given mesh of the part's face.
pub fn analyse_mesh(
    part: &Part,
    mechanics: &Mechanics,
    ball_mass_g: f64,
    options: &StructureOptions,
    mesh: PlateMesh,
) -> Result<Analysis> {
    let wall = Instant::now();
    let load = options.load;
    let t = part.thickness_mm;
    let (e_mpa, nu) = (mechanics.youngs_modulus_mpa, mechanics.poisson_ratio);
    let mut timings = StructureTimings::default();
    let loading = Loading::new(part, &mesh, ball_mass_g)?;
    let rigidity = e_mpa * t.powi(3) / (12.0 * (1.0 - nu * nu));
    let plane = Matrix3::new(1.0, nu, 0.0, nu, 1.0, 0.0, 0.0, 0.0, (1.0 - nu) / 2.0)
        * (e_mpa / (1.0 - nu * nu));
    let Solved {
        bending,
        inertia,
        bending_factor,
        w,
        laps,
        membrane,
        uv,
        in_plane_stress_mpa,
    } = solve_systems(&mesh, &loading, options, [rigidity, nu, t], &plane)?;
    [
        timings.assemble,
        timings.factor,
        timings.solve,
        timings.plane_stress,
    ] = laps;

    let nt = mesh.triangles.len();
    let deflection_mm: Vec<f64> = (0..mesh.vertices.len())
        .map(|v| bending.dof[v].map_or(0.0, |d| w[d]))
        .collect();
    // The first mode (its own thread) beside the surface stresses and
    // their average, from the strains at the faces (a cavity's shells
    // included: the strain is the plate's, the section smaller).
    let (stresses, mode) = std::thread::scope(|s| {
        let mode = s.spawn(|| {
            let clock = Instant::now();
            let f = first_frequency_hz(&mesh, &bending, &inertia.mass, &bending_factor, &w);
            (f, clock.elapsed())
        });
        let clock = Instant::now();
        let stress_mpa: Vec<f64> = (0..nt)
            .map(|k| {
                let sb = plane * bending.curvatures(k, &w) * (t / 2.0);
                let sm = plane * membrane.strain(k, &uv);
                principal(sm + sb).max(principal(sm - sb))
            })
            .collect();
        let averaged_stress_mpa = averaged(&mesh, &stress_mpa, t);
        let stresses = (stress_mpa, averaged_stress_mpa, clock.elapsed());
        (stresses, mode.join())
    });
    let (stress_mpa, averaged_stress_mpa, stress_time) = stresses;
    let (first_frequency_hz, modes_time) =
        mode.map_err(|_| Error::Internal("structure: the first mode's thread panicked".into()))?;
    let first_frequency_hz = first_frequency_hz?;
    timings.stress = stress_time;
    timings.modes = modes_time;
    let (max_k, max_stress_mpa) = argmax(&averaged_stress_mpa);
    let magnitudes: Vec<f64> = deflection_mm.iter().map(|d| d.abs()).collect();
    let (max_v, max_deflection_mm) = argmax(&magnitudes);
    let structure = Structure {
        load,
        material: part.material.clone(),
        bending_strength_mpa: mechanics.bending_strength_mpa,
        max_deflection_mm,
        max_deflection_at_mm: mesh.vertices[max_v],
        tip_deflection_mm: tip_deflection(&mesh, &deflection_mm),
        max_stress_mpa,
        max_stress_at_mm: mesh.centroid(max_k),
        peak_stress_mpa: stress_mpa.iter().copied().fold(0.0, f64::max),
        p99_stress_mpa: area_quantile(&mesh, &stress_mpa, 0.99),
        in_plane_stress_mpa,
        safety_factor: if max_stress_mpa > 0.0 {
            mechanics.bending_strength_mpa / max_stress_mpa
        } else {
            f64::MAX
        },
        first_frequency_hz,
        mesh_triangles: nt,
    };
    timings.wall = wall.elapsed();
    Ok(Analysis {
        structure,
        mesh,
        deflection_mm,
        stress_mpa,
        averaged_stress_mpa,
        timings,
    })
}

/// Both systems assembled, factorized and solved.
struct Solved {
    bending: Bending,
    inertia: Inertia,
    bending_factor: system::Factor,
    w: Vec<f64>,
    /// The bending system's assembly, factorization and solve, and the
    /// plane-stress system's thread.
    laps: [Duration; 4],
    membrane: Membrane,
    uv: Vec<f64>,
    /// The largest in-plane stress averaged over the thickness's disc, MPa.
    in_plane_stress_mpa: f64,
}

/// Assembles, factorizes and solves the bending and plane-stress systems
/// of `mesh` under `options.load`; `[rigidity, nu, t]` of the plate.
fn solve_systems(
    mesh: &PlateMesh,
    loading: &Loading,
    options: &StructureOptions,
    [rigidity, nu, t]: [f64; 3],
    plane: &Matrix3<f64>,
) -> Result<Solved> {
    let load = options.load;
    // The two systems are independent until the surface stresses: the
    // plane-stress one, and the average of its stress, on a thread of its
    // own beside the bending one. Both are eliminated in one order of the
    // vertices (`ordering`), found while the plane-stress system is
    // assembled and sent to it.
    let (ranks_sent, ranks_received) = std::sync::mpsc::sync_channel::<Vec<Option<usize>>>(1);
    let (bent, stretched) = std::thread::scope(|s| {
        let stretched = s.spawn(move || -> Result<_> {
            let clock = Instant::now();
            let membrane = Membrane::assemble(mesh, loading, plane, t, |p| {
                load.omega_rad_per_s.powi(2) * p[1]
            });
            let ranks = ranks_received
                .recv()
                .map_err(|_| Error::Internal("structure: the vertices' order never came".into()))?;
            let mut factor = membrane
                .stiffness
                .factor(Some(membrane::order(&ranks)))
                .map_err(|b| not_held("plane stress", b))?;
            let uv = factor.solve(&membrane.load);
            let membrane_mpa: Vec<f64> = (0..mesh.triangles.len())
                .map(|k| principal(plane * membrane.strain(k, &uv)))
                .collect();
            let in_plane_stress_mpa = argmax(&averaged(mesh, &membrane_mpa, t)).1;
            Ok((membrane, uv, in_plane_stress_mpa, clock.elapsed()))
        });
        let bent = (|| -> Result<_> {
            let mut clock = Instant::now();
            let mut lap = || {
                let d = clock.elapsed();
                clock = Instant::now();
                d
            };
            let ranks = ordering::vertex_ranks(mesh, &loading.held);
            // A plane-stress thread that has failed no longer listens: its
            // error is the one reported.
            let _ = ranks_sent.send(ranks.clone());
            let bending = Bending::assemble(mesh, loading, rigidity, nu)?;
            let order = bending.order(mesh, &ranks);
            let assembled = lap();
            // The mass and the load are integrated while the stiffness is
            // factorized.
            let (factor, inertia) = std::thread::scope(|s| {
                let inertia = s.spawn(|| {
                    bending.inertia(mesh, loading, |p| {
                        load.alpha_rad_per_s2 * p[1] + load.gravity_mm_per_s2
                    })
                });
                let factor = bending.stiffness.factor(Some(order));
                (factor, inertia.join())
            });
            let inertia = inertia.map_err(|_| {
                Error::Internal("structure: the bending inertia's thread panicked".into())
            })?;
            let mut factor = factor.map_err(|b| not_held("bending", b))?;
            let factored = lap();
            let w = factor.solve(&inertia.load);
            Ok((bending, inertia, factor, w, [assembled, factored, lap()]))
        })();
        (bent, stretched.join())
    });
    let (bending, inertia, bending_factor, w, [assembled, factored, solved]) = bent?;
    let (membrane, uv, in_plane_stress_mpa, plane_stress) = stretched.map_err(|_| {
        Error::Internal("structure: the plane-stress system's thread panicked".into())
    })??;
    Ok(Solved {
        bending,
        inertia,
        bending_factor,
        w,
        laps: [assembled, factored, solved, plane_stress],
        membrane,
        uv,
        in_plane_stress_mpa,
    })
}

/// The error of a stiffness matrix with `bad` pivots that are not
/// positive: a piece of the plate the handle does not hold.
fn not_held(what: &str, bad: usize) -> Error {
    Error::Solver {
        stage: format!("structure ({what})"),
        iterations: 0,
        cost: bad as f64,
        reason: format!(
            "the stiffness matrix has {bad} pivots that are not positive: a piece of the plate is not held by the handle"
        ),
    }
}

/// The lowest natural frequency of the bending system, Hz, by subspace
/// iteration from the swing's deflection `w` (the free degrees of
/// freedom; a bend where it is zero), a twist and a wobble.
fn first_frequency_hz(
    mesh: &PlateMesh,
    bending: &Bending,
    mass: &system::SymmetricMatrix,
    factor: &system::Factor,
    w: &[f64],
) -> Result<f64> {
    let mut starts = [
        vec![0.0; bending.n],
        vec![0.0; bending.n],
        vec![0.0; bending.n],
    ];
    for (v, p) in mesh.vertices.iter().enumerate() {
        if let Some(d) = bending.dof[v] {
            starts[0][d] = p[1] * p[1];
            starts[1][d] = p[0] * p[1];
            starts[2][d] = (p[1] * 0.37 + p[0] * 1.31).sin() * p[1];
        }
    }
    if w.iter().any(|v| *v != 0.0) {
        starts[0] = w.to_vec();
    }
    let (lambda, _) =
        modes::lowest(factor, mass, starts).map_err(|(iterations, change)| Error::Solver {
            stage: "structure (first mode)".into(),
            iterations,
            cost: change,
            reason: "subspace iteration did not converge".into(),
        })?;
    Ok(lambda.max(0.0).sqrt() / std::f64::consts::TAU)
}

#[cfg(test)]
mod tests;
