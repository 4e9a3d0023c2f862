//! The analysis's steps and their schedule on two cores: the mesh (of the
//! half of a mirror-symmetric plate, [`super::mirror`]), the bending and
//! plane-stress systems side by side, then the surface stresses beside
//! the first mode.
//!
//! # Units
//! mm, N, tonnes inside (N = t·mm/s²), MPa; reported lengths in mm,
//! stresses in MPa, frequencies in Hz.

use super::bending::{Bending, Restriction};
use super::loads::Loading;
use super::membrane::{self, Membrane};
use super::mesh::{MeshError, PlateMesh};
use super::mirror::{Mirrored, Parity};
use super::stress::{area_quantile, argmax, averaged, averaged_first, principal, tip_deflection};
use super::{modes, ordering, system, Analysis, Structure, StructureOptions, StructureTimings};
use crate::error::{Error, Result};
use crate::material::Mechanics;
use heft_formats::Part;
use nalgebra::Matrix3;
use std::borrow::Cow;
use std::sync::mpsc::{sync_channel, Receiver, SyncSender};
use std::time::{Duration, Instant};

/// Analyses `part` under `options.load`: its material's `mechanics`, each
/// ball of `ball_mass_g`. A mirror-symmetric part is solved on its half.
pub fn analyse(
    part: &Part,
    mechanics: &Mechanics,
    ball_mass_g: f64,
    options: &StructureOptions,
) -> Result<Analysis> {
    let t = Instant::now();
    let meshed = |e: MeshError| Error::Internal(format!("structure: {}", e.0));
    let plate = match Mirrored::of_part(part, &options.mesh) {
        Some(m) => Plate::Half(m),
        None => Plate::Whole(PlateMesh::of_part(part, &options.mesh).map_err(meshed)?),
    };
    let meshing = t.elapsed();
    let mut a = analyse_plate(part, mechanics, ball_mass_g, options, plate)?;
    a.timings.mesh = meshing;
    a.timings.wall = t.elapsed();
    Ok(a)
}

/// The analysis on a given mesh of the part's whole face.
pub fn analyse_mesh(
    part: &Part,
    mechanics: &Mechanics,
    ball_mass_g: f64,
    options: &StructureOptions,
    mesh: PlateMesh,
) -> Result<Analysis> {
    analyse_plate(part, mechanics, ball_mass_g, options, Plate::Whole(mesh))
}

/// What the systems are solved on: the whole face, or a mirror-symmetric
/// one's half.
pub(crate) enum Plate {
    Whole(PlateMesh),
    Half(Mirrored),
}

impl Plate {
    /// The mesh the systems are assembled on.
    fn solved(&self) -> &PlateMesh {
        match self {
            Plate::Whole(m) => m,
            Plate::Half(h) => &h.half,
        }
    }

    /// A field on the solved mesh's vertices on the whole's.
    fn on_vertices(&self, v: Vec<f64>) -> Vec<f64> {
        match self {
            Plate::Whole(_) => v,
            Plate::Half(h) => h.vertex_field(&v),
        }
    }

    /// A field on the solved mesh's triangles on the whole's.
    fn on_triangles(&self, v: Vec<f64>) -> Vec<f64> {
        match self {
            Plate::Whole(_) => v,
            Plate::Half(h) => h.triangle_field(&v),
        }
    }

    /// Each solved triangle's `value` averaged over the disc of
    /// `radius_mm` about it ([`averaged_first`]), on the whole's
    /// triangles.
    fn averaged(&self, value: &[f64], radius_mm: f64) -> Vec<f64> {
        match self {
            Plate::Whole(m) => averaged(m, value, radius_mm),
            Plate::Half(h) => {
                let whole = h.triangle_field(value);
                let first = averaged_first(&h.whole, &whole, radius_mm, value.len());
                h.triangle_field(&first)
            }
        }
    }

    /// The largest of [`Plate::averaged`].
    fn averaged_max(&self, value: &[f64], radius_mm: f64) -> f64 {
        argmax(&self.averaged(value, radius_mm)).1
    }

    /// The supports and masses on the solved mesh.
    fn loading(&self, part: &Part, ball_mass_g: f64) -> Result<Loading> {
        match self {
            Plate::Whole(m) => Loading::new(part, m, ball_mass_g),
            Plate::Half(h) => Loading::of_half(part, &h.half, ball_mass_g, h.on_axis.clone()),
        }
    }
}

/// The analysis of `plate`. Two threads: the bending system's, and the
/// plane-stress system's beside it; on a half, the latter then also
/// finds the antisymmetric first mode while the former finds the surface
/// stresses and the symmetric one.
fn analyse_plate(
    part: &Part,
    mechanics: &Mechanics,
    ball_mass_g: f64,
    options: &StructureOptions,
    plate: Plate,
) -> Result<Analysis> {
    let wall = Instant::now();
    let t = part.thickness_mm;
    let (e_mpa, nu) = (mechanics.youngs_modulus_mpa, mechanics.poisson_ratio);
    let plate_data = Plated {
        plate: &plate,
        loading: plate.loading(part, ball_mass_g)?,
        options,
        rigidity: e_mpa * t.powi(3) / (12.0 * (1.0 - nu * nu)),
        nu,
        t,
        plane: Matrix3::new(1.0, nu, 0.0, nu, 1.0, 0.0, 0.0, 0.0, (1.0 - nu) / 2.0)
            * (e_mpa / (1.0 - nu * nu)),
    };
    let p = &plate_data;
    // The vertices' elimination order goes to the plane-stress thread, its
    // solution comes back; the antisymmetric system goes to it too.
    let (ranks_sent, ranks_received) = sync_channel::<Vec<Option<usize>>>(1);
    let (stretched_sent, stretched_received) = sync_channel::<Stretched>(1);
    let (twist_sent, twist_received) = sync_channel::<Twist>(1);
    let (twist_mass_sent, twist_mass_received) = sync_channel::<system::SymmetricMatrix>(1);
    let (bent, twisted) = std::thread::scope(|s| {
        let side = s.spawn(move || {
            plane_stress_side(
                p,
                ranks_received,
                stretched_sent,
                (twist_received, twist_mass_received),
            )
        });
        let bent = bending_side(
            p,
            ranks_sent,
            (twist_sent, twist_mass_sent),
            &stretched_received,
        );
        (bent, side.join())
    });
    let twisted = twisted
        .map_err(|_| Error::Internal("structure: the plane-stress thread panicked".into()))?;
    let mut bent = bent?;
    let antisymmetric_hz = twisted?;
    if let Some(f) = antisymmetric_hz {
        bent.first_frequency_hz = bent.first_frequency_hz.min(f);
    }
    Ok(summarize(part, mechanics, options, plate, bent, wall))
}

/// What both threads read: the plate, its loading and section.
struct Plated<'a> {
    plate: &'a Plate,
    loading: Loading,
    options: &'a StructureOptions,
    /// Flexural rigidity, N·mm.
    rigidity: f64,
    nu: f64,
    /// Thickness, mm.
    t: f64,
    /// Plane-stress matrix, MPa.
    plane: Matrix3<f64>,
}

/// The plane-stress system solved: the system, its displacements, the
/// largest in-plane stress averaged (MPa) and the thread's time so far.
struct Stretched {
    membrane: Membrane,
    uv: Vec<f64>,
    in_plane_stress_mpa: f64,
    time: Duration,
}

/// A half's antisymmetric bending system: stiffness, elimination order
/// and the subspace iteration's start vectors, sent as soon as the
/// stiffness is assembled (its mass follows once integrated).
struct Twist {
    stiffness: system::SymmetricMatrix,
    order: Vec<usize>,
    starts: [Vec<f64>; 3],
}

/// The bending side's results, in the whole's fields.
struct Bent {
    deflection: Vec<f64>,
    stress_mpa: Vec<f64>,
    averaged_stress_mpa: Vec<f64>,
    in_plane_stress_mpa: f64,
    first_frequency_hz: f64,
    timings: StructureTimings,
}

/// The plane-stress system assembled, factorized in `ranks`' order,
/// solved and its stress averaged, sent back; then, on a half, the
/// antisymmetric bending system's first frequency (Hz): its stiffness
/// factorized as it comes, its mass awaited after.
fn plane_stress_side(
    p: &Plated,
    ranks: Receiver<Vec<Option<usize>>>,
    stretched: SyncSender<Stretched>,
    (twist, twist_mass): (Receiver<Twist>, Receiver<system::SymmetricMatrix>),
) -> Result<Option<f64>> {
    let clock = Instant::now();
    let (mesh, load) = (p.plate.solved(), p.options.load);
    let membrane = Membrane::assemble(mesh, &p.loading, &p.plane, p.t, |q| {
        load.omega_rad_per_s.powi(2) * q[1]
    });
    let ranks = ranks
        .recv()
        .map_err(|_| Error::Internal("structure: the vertices' order never came".into()))?;
    let mut factor = membrane
        .stiffness
        .factor(Some(membrane::order(&membrane.dof, &ranks)))
        .map_err(|b| not_held("plane stress", b))?;
    let uv = factor.solve(&membrane.load);
    let membrane_mpa: Vec<f64> = (0..mesh.triangles.len())
        .map(|k| principal(p.plane * membrane.strain(k, &uv)))
        .collect();
    let in_plane_stress_mpa = p.plate.averaged_max(&membrane_mpa, p.t);
    // A bending side that has failed no longer listens: its error is the
    // one reported.
    let _ = stretched.send(Stretched {
        membrane,
        uv,
        in_plane_stress_mpa,
        time: clock.elapsed(),
    });
    if !matches!(p.plate, Plate::Half(_)) {
        return Ok(None);
    }
    let Ok(twist) = twist.recv() else {
        return Ok(None);
    };
    let factor = twist
        .stiffness
        .factor(Some(twist.order))
        .map_err(|b| not_held("bending, antisymmetric", b))?;
    let Ok(mass) = twist_mass.recv() else {
        return Ok(None);
    };
    lowest_hz(&factor, &mass, twist.starts).map(Some)
}

/// The bending system assembled, factorized and solved (on a half, its
/// symmetric part; its antisymmetric part sent to the plane-stress side),
/// then the surface stresses and the first mode.
fn bending_side(
    p: &Plated,
    ranks_sent: SyncSender<Vec<Option<usize>>>,
    (twist_sent, twist_mass_sent): (SyncSender<Twist>, SyncSender<system::SymmetricMatrix>),
    stretched: &Receiver<Stretched>,
) -> Result<Bent> {
    let (mesh, loading, load) = (p.plate.solved(), &p.loading, p.options.load);
    let mut timings = StructureTimings::default();
    let mut clock = Instant::now();
    let mut lap = || {
        let d = clock.elapsed();
        clock = Instant::now();
        d
    };
    let ranks = ordering::vertex_ranks(mesh, &loading.held);
    // A plane-stress side that has failed no longer listens: its error is
    // the one reported.
    let _ = ranks_sent.send(ranks.clone());
    let bending = Bending::assemble(mesh, loading, p.rigidity, p.nu)?;
    // On a half: its symmetric and antisymmetric parts, and the bending
    // system's sort keys both are ordered by.
    let halves = matches!(p.plate, Plate::Half(_)).then(|| {
        let parts = [Parity::Symmetric, Parity::Antisymmetric]
            .map(|parity| Restriction::new(&bending, mesh, loading, parity));
        (parts, bending.keys(mesh, &ranks))
    });
    if let Some(([_, anti], keys)) = &halves {
        // Factorized on the plane-stress side once its own system is
        // solved, beside this side's factorization.
        let _ = twist_sent.send(Twist {
            stiffness: anti.matrix(&bending.stiffness),
            order: anti.order(keys),
            starts: starts(mesh, &bending, Parity::Antisymmetric).map(|v| anti.vector(&v)),
        });
    }
    let (stiffness, order) = match &halves {
        Some(([sym, _], keys)) => (Cow::Owned(sym.matrix(&bending.stiffness)), sym.order(keys)),
        None => (
            Cow::Borrowed(&bending.stiffness),
            bending.order(mesh, &ranks),
        ),
    };
    timings.assemble = lap();
    // The mass and the load are integrated while the stiffness is
    // factorized.
    let (factor, inertia) = std::thread::scope(|s| {
        let inertia = s.spawn(|| {
            bending.inertia(mesh, loading, |q| {
                load.alpha_rad_per_s2 * q[1] + load.gravity_mm_per_s2
            })
        });
        (stiffness.factor(Some(order)), inertia.join())
    });
    let inertia = inertia
        .map_err(|_| Error::Internal("structure: the bending inertia's thread panicked".into()))?;
    let mut factor = factor.map_err(|b| not_held("bending", b))?;
    let mass = match &halves {
        Some(([sym, anti], _)) => {
            let _ = twist_mass_sent.send(anti.matrix(&inertia.mass));
            Cow::Owned(sym.matrix(&inertia.mass))
        }
        None => Cow::Borrowed(&inertia.mass),
    };
    timings.factor = lap();
    let w = match &halves {
        Some(([sym, _], _)) => sym.expand(&factor.solve(&sym.vector(&inertia.load))),
        None => factor.solve(&inertia.load),
    };
    timings.solve = lap();
    let stretched = stretched
        .recv()
        .map_err(|_| Error::Internal("structure: the plane-stress side stopped".into()))?;
    timings.plane_stress = stretched.time;
    let sym = halves.as_ref().map(|([sym, _], _)| sym);
    stresses_and_mode(p, &bending, (&factor, &mass), w, sym, stretched, timings)
}

/// The surface stresses and the (symmetric) first mode of the solved
/// bending system `bending` (on a half, `sym` of it: its factor and mass
/// the restricted ones) under the deflection `w` (#free).
fn stresses_and_mode(
    p: &Plated,
    bending: &Bending,
    (factor, mass): (&system::Factor, &system::SymmetricMatrix),
    w: Vec<f64>,
    sym: Option<&Restriction>,
    stretched: Stretched,
    mut timings: StructureTimings,
) -> Result<Bent> {
    let mesh = p.plate.solved();
    let mut mode_starts = starts(mesh, bending, Parity::Symmetric);
    if w.iter().any(|v| *v != 0.0) {
        mode_starts[0] = w.clone();
    }
    if let Some(sym) = sym {
        mode_starts = mode_starts.map(|v| sym.vector(&v));
    }
    let first_mode = || {
        let clock = Instant::now();
        (lowest_hz(factor, mass, mode_starts), clock.elapsed())
    };
    let surface = || {
        let clock = Instant::now();
        let s = surface_stresses(p, bending, &w, &stretched);
        (s, clock.elapsed())
    };
    // Beside the plane-stress side's antisymmetric mode on a half; on a
    // whole plate, beside each other.
    let (surface, mode) = if sym.is_some() {
        (surface(), first_mode())
    } else {
        let (surface, mode) = std::thread::scope(|s| {
            let mode = s.spawn(first_mode);
            (surface(), mode.join())
        });
        let mode = mode
            .map_err(|_| Error::Internal("structure: the first mode's thread panicked".into()))?;
        (surface, mode)
    };
    let ((stress_mpa, averaged_stress_mpa), stress) = surface;
    let (first, modes) = mode;
    (timings.stress, timings.modes) = (stress, modes);
    Ok(Bent {
        deflection: (0..mesh.vertices.len())
            .map(|v| bending.dof[v].map_or(0.0, |d| w[d]))
            .collect(),
        stress_mpa,
        averaged_stress_mpa,
        in_plane_stress_mpa: stretched.in_plane_stress_mpa,
        first_frequency_hz: first?,
        timings,
    })
}

/// Each triangle's surface stress on the whole (MPa, #whole triangles)
/// from the strains at the faces (a cavity's shells included: the strain
/// is the plate's, the section smaller), and its average over the disc
/// of the plate's thickness.
fn surface_stresses(
    p: &Plated,
    bending: &Bending,
    w: &[f64],
    stretched: &Stretched,
) -> (Vec<f64>, Vec<f64>) {
    let mesh = p.plate.solved();
    let stress_mpa: Vec<f64> = (0..mesh.triangles.len())
        .map(|k| {
            let sb = p.plane * bending.curvatures(k, w) * (p.t / 2.0);
            let sm = p.plane * stretched.membrane.strain(k, &stretched.uv);
            principal(sm + sb).max(principal(sm - sb))
        })
        .collect();
    let averaged = p.plate.averaged(&stress_mpa, p.t);
    (p.plate.on_triangles(stress_mpa), averaged)
}

/// The analysis of `plate` from its bending side's results.
fn summarize(
    part: &Part,
    mechanics: &Mechanics,
    options: &StructureOptions,
    plate: Plate,
    bent: Bent,
    wall: Instant,
) -> Analysis {
    let deflection_mm = plate.on_vertices(bent.deflection);
    let mesh = match plate {
        Plate::Whole(m) => m,
        Plate::Half(h) => h.whole,
    };
    let (stress_mpa, averaged_stress_mpa) = (bent.stress_mpa, bent.averaged_stress_mpa);
    let (max_k, max_stress_mpa) = argmax(&averaged_stress_mpa);
    let magnitudes: Vec<f64> = deflection_mm.iter().map(|d| d.abs()).collect();
    let (max_v, max_deflection_mm) = argmax(&magnitudes);
    let structure = Structure {
        load: options.load,
        material: part.material.clone(),
        bending_strength_mpa: mechanics.bending_strength_mpa,
        max_deflection_mm,
        max_deflection_at_mm: mesh.vertices[max_v],
        tip_deflection_mm: tip_deflection(&mesh, &deflection_mm),
        max_stress_mpa,
        max_stress_at_mm: mesh.centroid(max_k),
        peak_stress_mpa: stress_mpa.iter().copied().fold(0.0, f64::max),
        p99_stress_mpa: area_quantile(&mesh, &stress_mpa, 0.99),
        in_plane_stress_mpa: bent.in_plane_stress_mpa,
        safety_factor: if max_stress_mpa > 0.0 {
            mechanics.bending_strength_mpa / max_stress_mpa
        } else {
            f64::MAX
        },
        first_frequency_hz: bent.first_frequency_hz,
        mesh_triangles: mesh.triangles.len(),
    };
    let mut timings = bent.timings;
    timings.wall = wall.elapsed();
    Analysis {
        structure,
        mesh,
        deflection_mm,
        stress_mpa,
        averaged_stress_mpa,
        timings,
    }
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

/// The subspace iteration's start vectors on `bending`'s free degrees of
/// freedom (#free each, the slopes zero): a bend, a twist and a wobble;
/// for the antisymmetric modes, a twist and two wobbles odd in `x`.
fn starts(mesh: &PlateMesh, bending: &Bending, parity: Parity) -> [Vec<f64>; 3] {
    let mut starts = [
        vec![0.0; bending.n],
        vec![0.0; bending.n],
        vec![0.0; bending.n],
    ];
    for (v, p) in mesh.vertices.iter().enumerate() {
        if let Some(d) = bending.dof[v] {
            let [a, b, c] = match parity {
                Parity::Symmetric => [
                    p[1] * p[1],
                    p[0] * p[1],
                    (p[1] * 0.37 + p[0] * 1.31).sin() * p[1],
                ],
                Parity::Antisymmetric => {
                    [p[0] * p[1], p[0] * p[1] * p[1], (p[1] * 0.37).sin() * p[0]]
                }
            };
            (starts[0][d], starts[1][d], starts[2][d]) = (a, b, c);
        }
    }
    starts
}

/// The lowest natural frequency of `K φ = λ M φ`, Hz, by subspace
/// iteration from `starts`, `K` as its `factor`.
pub(super) fn lowest_hz(
    factor: &system::Factor,
    mass: &system::SymmetricMatrix,
    starts: [Vec<f64>; 3],
) -> Result<f64> {
    let (lambda, _) =
        modes::lowest(factor, mass, starts).map_err(|(iterations, change)| Error::Solver {
            stage: "structure (first mode)".into(),
            iterations,
            cost: change,
            reason: "subspace iteration did not converge".into(),
        })?;
    Ok(lambda.max(0.0).sqrt() / std::f64::consts::TAU)
}
