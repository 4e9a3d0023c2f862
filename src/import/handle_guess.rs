//! Which part of a model a person would call the handle: a part named so
//! (`handle`, `grip`, `hilt`, `haft`, `shaft`, or `squeeze`, the WebXR
//! input profiles' name for a controller's grip button) that is long enough
//! to hold (at least 40 mm: the profiles' `squeeze` parts are 12–30 mm
//! buttons), else the part whose
//! vertices spread most along one direction (the largest ratio of the
//! principal extents, from the eigenvectors of the vertex covariance) among
//! those a hand can hold (the long extent 40 to 400 mm) and that the rest of
//! the model reaches past along that direction, else, for a model
//! whose origin lies inside it with room ahead of a handle along `−Z`, the
//! WebXR grip convention the input profiles' controller models follow (WebXR
//! Device API, `gripSpace`: the origin at the centroid of the fist, `−Z`
//! the way a rod held in it points, `+X` out of the palm): a handle at the
//! origin along `−Z`, the plate in the `Y`–`Z` plane. A guess, for the user
//! to confirm; none when nothing qualifies.
//!
//! # Units
//! mm.

use super::model::{Model3, PointSet};
use crate::outline::DEFAULT_HANDLE;
use nalgebra::{SymmetricEigen, Vector3};

/// Words in a part's name that mark it as the handle.
pub const HANDLE_WORDS: [&str; 6] = ["handle", "grip", "hilt", "haft", "shaft", "squeeze"];
/// The long extent of a part a hand can hold, mm: `[least, most]`.
pub const HOLDABLE_LENGTH_MM: [f64; 2] = [40.0, 400.0];
/// Least ratio of the long extent to the next one for a shape guess.
pub const MIN_ELONGATION: f64 = 1.5;

/// Least room ahead of a guessed handle's far end, mm (of the grip
/// convention's handle, or past either end of a part guessed by its shape):
/// a model whose outline ends there would have nothing beyond the handle to
/// design.
pub const MIN_AHEAD_OF_GRIP_MM: f64 = 10.0;

/// What is guessed to be the handle.
#[derive(Debug, Clone, PartialEq)]
pub enum GuessedHandle {
    /// A part, by name.
    Part(String),
    /// A handle frame in the model's coordinates (mm): its centre, its axis
    /// (`+y` of the handle frame, toward the object) and the plate's normal.
    Frame {
        /// The handle's centre, mm.
        point_mm: [f64; 3],
        /// Unit direction from the handle toward the rest of the object.
        axis: [f64; 3],
        /// Unit normal of the plate's plane.
        normal: [f64; 3],
    },
}

/// A guessed handle and why.
#[derive(Debug, Clone, PartialEq)]
pub struct HandleGuess {
    /// The guess.
    pub handle: GuessedHandle,
    /// Why it was chosen, for the user to confirm.
    pub why: String,
}

impl HandleGuess {
    /// The guessed part's name, when a part is guessed.
    pub fn part(&self) -> Option<&str> {
        match &self.handle {
            GuessedHandle::Part(p) => Some(p),
            GuessedHandle::Frame { .. } => None,
        }
    }
}

/// The extents of `points` along their principal axes, longest first, mm,
/// and the longest axis (a unit vector).
fn principal_extents(points: &PointSet) -> ([f64; 3], Vector3<f64>) {
    let (_, cov) = points.mean_covariance();
    let axes = SymmetricEigen::new(cov).eigenvectors;
    let mut ext: Vec<(f64, Vector3<f64>)> = (0..3)
        .map(|k| {
            let a: Vector3<f64> = axes.column(k).into();
            let (lo, hi) = points.span(&a);
            ((hi - lo).max(0.0), a)
        })
        .collect();
    ext.sort_by(|a, b| b.0.total_cmp(&a.0));
    ([ext[0].0, ext[1].0, ext[2].0], ext[0].1)
}

/// How far `model` reaches past either end of `part` along `axis`, mm: the
/// rest of the object a handle is held toward.
fn room_beyond(model: &Model3, part: &PointSet, axis: &Vector3<f64>) -> f64 {
    let (lo, hi) = part.span(axis);
    let (all_lo, all_hi) = model.span(axis);
    (all_hi - hi).max(lo - all_lo)
}

/// The part of `model` a person would call the handle, if any.
pub fn guess_handle(model: &Model3) -> Option<HandleGuess> {
    let names = model.part_names();
    // A part named like a handle but too short to hold is a grip button
    // (the WebXR profiles' `squeeze`), not the grip: the shape and the grip
    // convention come first, the button last.
    let mut small = Vec::new();
    for part in names.iter().filter(|n| {
        let n = n.to_ascii_lowercase();
        HANDLE_WORDS.iter().any(|w| n.contains(w))
    }) {
        let long_mm = model
            .part_points(part)
            .map_or(0.0, |points| principal_extents(&points).0[0]);
        if long_mm >= HOLDABLE_LENGTH_MM[0] {
            return Some(HandleGuess {
                handle: GuessedHandle::Part(part.clone()),
                why: format!("its name, '{part}', says so"),
            });
        }
        small.push((part.clone(), long_mm));
    }
    if let Some(mut g) = by_shape(model, &names).or_else(|| grip_convention(model)) {
        if !small.is_empty() {
            let listed: Vec<String> = small
                .iter()
                .map(|(p, l)| format!("'{p}' ({l:.0} mm)"))
                .collect();
            g.why = format!(
                "{}; the parts named like one are shorter than the {:.0} mm a hand holds: {}",
                g.why,
                HOLDABLE_LENGTH_MM[0],
                listed.join(", ")
            );
        }
        return Some(g);
    }
    small.into_iter().next().map(|(part, long_mm)| HandleGuess {
        why: format!(
            "its name, '{part}', says so, but it is {long_mm:.0} mm long (a grip button?) and \
             no other part is named or shaped like a handle: confirm it"
        ),
        handle: GuessedHandle::Part(part),
    })
}

/// The most elongated holdable part that the rest of the model reaches past.
fn by_shape(model: &Model3, names: &[String]) -> Option<HandleGuess> {
    let mut best: Option<(f64, String, [f64; 3])> = None;
    for name in names {
        let Some(points) = model.part_points(name) else {
            continue;
        };
        let (e, axis) = principal_extents(&points);
        if !(HOLDABLE_LENGTH_MM[0]..=HOLDABLE_LENGTH_MM[1]).contains(&e[0])
            || e[1] <= 0.0
            || room_beyond(model, &points, &axis) < MIN_AHEAD_OF_GRIP_MM
        {
            continue;
        }
        let ratio = e[0] / e[1];
        if ratio >= MIN_ELONGATION && best.as_ref().is_none_or(|(r, _, _)| ratio > *r) {
            best = Some((ratio, name.clone(), e));
        }
    }
    best.map(|(_, part, e)| HandleGuess {
        why: format!(
            "no part is named like a handle; '{part}' is the most elongated one a hand can hold \
             ({:.0} × {:.0} mm): confirm it",
            e[0], e[1]
        ),
        handle: GuessedHandle::Part(part),
    })
}

/// The WebXR grip convention's handle, when the model's origin lies inside
/// its bounds and the model reaches past the handle's far end along `−Z`.
fn grip_convention(model: &Model3) -> Option<HandleGuess> {
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for k in 0..3 {
        (lo[k], hi[k]) = model.span(&Vector3::ith(k, 1.0));
    }
    let inside = (0..3).all(|k| lo[k] < 0.0 && hi[k] > 0.0);
    let half = DEFAULT_HANDLE.length_mm / 2.0;
    if !(inside && -lo[2] >= half + MIN_AHEAD_OF_GRIP_MM) {
        return None;
    }
    Some(HandleGuess {
        handle: GuessedHandle::Frame {
            point_mm: [0.0; 3],
            axis: [0.0, 0.0, -1.0],
            normal: [1.0, 0.0, 0.0],
        },
        why: format!(
            "no part is named or shaped like a handle; the model's origin is inside it, so it is \
             read as a WebXR controller's grip (the fist at the origin, the handle along -Z, the \
             palm facing +X), {:.0} mm of it ahead of the fist: confirm it",
            -lo[2]
        ),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::import::model::MeshPart;

    /// A model of boxes `(name, lo, hi)`, each as its 8 corners (three
    /// triangles through all of them stand for the faces: the guess reads
    /// vertices only).
    fn boxes(parts: &[(&str, [f64; 3], [f64; 3])]) -> Model3 {
        let mut m = Model3::default();
        for (name, lo, hi) in parts {
            let base = u32::try_from(m.positions.len()).unwrap();
            for k in 0..8 {
                m.positions.push([
                    if k & 1 == 0 { lo[0] } else { hi[0] },
                    if k & 2 == 0 { lo[1] } else { hi[1] },
                    if k & 4 == 0 { lo[2] } else { hi[2] },
                ]);
            }
            let t = m.triangles.len();
            m.triangles.push([base, base + 1, base + 2]);
            m.triangles.push([base + 3, base + 4, base + 5]);
            m.triangles.push([base + 6, base + 7, base]);
            m.parts.push(MeshPart::new(
                vec![(*name).to_string()],
                vec![t, t + 1, t + 2],
            ));
        }
        m
    }

    #[test]
    fn a_part_named_a_handle_or_squeeze_is_taken() {
        let m = boxes(&[
            ("Blade", [-20.0, 0.0, -2.0], [20.0, 600.0, 2.0]),
            (
                "xr-standard-squeeze",
                [-15.0, -50.0, -15.0],
                [15.0, 50.0, 15.0],
            ),
        ]);
        let g = guess_handle(&m).unwrap();
        assert_eq!(g.part(), Some("xr-standard-squeeze"));
        assert!(g.why.contains("name"));
    }

    /// The WebXR profiles' `squeeze` is a grip button of 12–30 mm: the
    /// grip convention wins over it, and it is the last resort.
    #[test]
    fn a_part_named_like_a_handle_but_too_short_to_hold_comes_last() {
        let button = ("squeeze", [-6.0, -12.0, -10.0], [6.0, 12.0, 10.0]);
        let m = boxes(&[button, ("body", [-35.0, -33.0, -74.0], [60.0, 41.0, 106.0])]);
        let g = guess_handle(&m).unwrap();
        assert!(matches!(g.handle, GuessedHandle::Frame { .. }), "{g:?}");
        assert!(
            g.why.contains("WebXR") && g.why.contains("'squeeze' (24 mm)"),
            "{}",
            g.why
        );
        // No room ahead of a grip: the button, to confirm.
        let m = boxes(&[button, ("body", [-35.0, -33.0, -40.0], [60.0, 41.0, 106.0])]);
        let g = guess_handle(&m).unwrap();
        assert_eq!(g.part(), Some("squeeze"));
        assert!(
            g.why.contains("24 mm long") && g.why.contains("confirm"),
            "{}",
            g.why
        );
    }

    #[test]
    fn else_the_most_elongated_holdable_part_is_guessed_for_the_user_to_confirm() {
        // A controller's parts: a button (small, round), a tracking ring
        // (wide), a body 120 × 35 × 20 mm turned 30° in the model's axes.
        let mut m = boxes(&[
            ("a_button", [0.0, 0.0, 0.0], [10.0, 10.0, 3.0]),
            ("ring", [-60.0, -60.0, -10.0], [60.0, 60.0, 10.0]),
            ("body", [-17.5, -60.0, -10.0], [17.5, 60.0, 10.0]),
        ]);
        let (s, c) = 30f64.to_radians().sin_cos();
        for p in m.positions.iter_mut().skip(16) {
            *p = [c * p[0] - s * p[1], s * p[0] + c * p[1], p[2]];
        }
        let g = guess_handle(&m).unwrap();
        assert_eq!(g.part(), Some("body"));
        assert!(
            g.why.contains("120 × 35") && g.why.contains("confirm"),
            "{}",
            g.why
        );
        // The elongated part is the whole object (a remote): nothing lies
        // beyond it to design, so it is no handle.
        let m = boxes(&[
            ("button", [-5.0, 20.0, 10.0], [5.0, 30.0, 14.0]),
            ("body", [-20.0, -60.0, -10.0], [20.0, 60.0, 10.0]),
        ]);
        assert_eq!(guess_handle(&m), None);
        // Nothing elongated and holdable, the origin outside: no guess.
        let m = boxes(&[
            ("a", [0.0; 3], [10.0, 10.0, 10.0]),
            ("b", [0.0; 3], [900.0, 100.0, 5.0]),
        ]);
        assert_eq!(guess_handle(&m), None);
    }

    #[test]
    fn a_controller_in_grip_space_gets_the_grip_conventions_handle() {
        // A Valve Index-like body, 185 × 130 × 60 mm (not elongated enough
        // for a shape guess), around the origin, 74 mm of it along -Z.
        let m = boxes(&[("controller", [-35.0, -33.0, -74.0], [89.0, 41.0, 106.0])]);
        let g = guess_handle(&m).unwrap();
        assert_eq!(
            g.handle,
            GuessedHandle::Frame {
                point_mm: [0.0; 3],
                axis: [0.0, 0.0, -1.0],
                normal: [1.0, 0.0, 0.0],
            }
        );
        assert!(
            g.why.contains("WebXR") && g.why.contains("74 mm"),
            "{}",
            g.why
        );
        // Nothing beyond the handle along -Z: no guess.
        let m = boxes(&[("controller", [-35.0, -33.0, -55.0], [89.0, 41.0, 106.0])]);
        assert_eq!(guess_handle(&m), None);
    }
}
