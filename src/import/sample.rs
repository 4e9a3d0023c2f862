//! A generated scan-like model for benchmarks and tests: a spoon as a phone
//! scan gives it. A closed surface (a tube along `y` whose elliptical
//! cross-section follows a handle-and-bowl profile, closed at both ends),
//! tessellated into about the triangles asked, its vertices jittered (by a
//! fraction of the mesh's spacing), round
//! patches of triangles cut out (the scanner's holes), a fraction of the
//! triangles wound the other way, and optionally a random fraction of the
//! rest missing.
//!
//! The handle is the tube's part `y ∈ [-50, 50]` mm, centred on the origin,
//! the plate's normal is `z`; the whole spoon spans `y ∈ [-60, 240]` mm.
//!
//! # Units
//! mm, handle frame.

use super::model::{MeshPart, Model3};
use crate::num::{to_u32, to_usize};

/// What to generate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScanOptions {
    /// About how many triangles the closed surface has before any is cut.
    /// Default 100,000.
    pub triangles: usize,
    /// Round holes cut out of the surface. Default 40.
    pub holes: usize,
    /// Fraction of the triangles wound the other way. Default 0.01.
    pub flipped: f64,
    /// Fraction of the triangles left after the holes that are dropped at
    /// random. Default 0.
    pub missing: f64,
    /// Largest displacement of a vertex along each axis, as a fraction of
    /// the spacing of the rings along the spoon (a scanner's noise stays
    /// under its resolution). Default 0.25.
    pub jitter: f64,
    /// Seed of the generator. Default 1.
    pub seed: u64,
}

/// Default [`ScanOptions::triangles`].
pub const DEFAULT_SCAN_TRIANGLES: usize = 100_000;

impl Default for ScanOptions {
    fn default() -> Self {
        ScanOptions {
            triangles: DEFAULT_SCAN_TRIANGLES,
            holes: 40,
            flipped: 0.01,
            missing: 0.0,
            jitter: 0.25,
            seed: 1,
        }
    }
}

/// Half-width (`x`) and half-thickness (`z`) of the spoon at `y`, mm.
fn profile(y: f64) -> (f64, f64) {
    if y < 140.0 {
        (12.0, 6.0)
    } else {
        // The bowl: an ellipse 70 mm wide over y 140..240.
        let t = ((y - 190.0) / 50.0).clamp(-1.0, 1.0);
        let bowl = (1.0 - t * t).sqrt();
        (
            (35.0 * bowl)
                .max(12.0 * (1.0 - (y - 140.0) / 100.0))
                .max(0.0),
            6.0 + 4.0 * bowl,
        )
    }
}

/// A small deterministic generator (SplitMix64).
struct Mix(u64);

impl Mix {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// The scan of `options`, one part named `spoon`, positions in mm.
pub fn spoon(options: &ScanOptions) -> Model3 {
    let mut rng = Mix(options.seed);
    // Rings along y × points around: 2 · rings · around triangles.
    let around = to_usize((options.triangles.max(64) as f64 / 16.0).sqrt().round()).max(8);
    let rings = 8 * around;
    let (y0, y1) = (-60.0, 240.0);
    let jitter_mm = options.jitter * (y1 - y0) / rings as f64;
    let mut positions = Vec::with_capacity(rings * around + 2);
    for r in 0..rings {
        let y = y0 + (y1 - y0) * (r as f64 + 0.5) / rings as f64;
        let (a, b) = profile(y);
        for k in 0..around {
            let phi = std::f64::consts::TAU * k as f64 / around as f64;
            let mut d = || jitter_mm * (2.0 * rng.unit() - 1.0);
            positions.push([a * phi.cos() + d(), y + d(), b * phi.sin() + d()]);
        }
    }
    let (south, north) = (positions.len(), positions.len() + 1);
    positions.push([0.0, y0, 0.0]);
    positions.push([0.0, y1, 0.0]);
    let id = |r: usize, k: usize| to_u32(r * around + k % around);
    let mut triangles: Vec<[u32; 3]> = Vec::with_capacity(2 * rings * around);
    let mut at: Vec<[f64; 2]> = Vec::with_capacity(2 * rings * around);
    for r in 0..rings - 1 {
        for k in 0..around {
            let (a, b, c, d) = (id(r, k), id(r, k + 1), id(r + 1, k + 1), id(r + 1, k));
            triangles.push([a, b, c]);
            triangles.push([a, c, d]);
            let uv = [r as f64 / rings as f64, k as f64 / around as f64];
            at.extend([uv, uv]);
        }
    }
    for k in 0..around {
        triangles.push([to_u32(south), id(0, k + 1), id(0, k)]);
        triangles.push([to_u32(north), id(rings - 1, k), id(rings - 1, k + 1)]);
        at.extend([[0.0, 0.0], [1.0, 0.0]]);
    }
    // Holes: round patches in (along, around), away from the handle.
    let centres: Vec<[f64; 2]> = (0..options.holes)
        .map(|_| [0.4 + 0.55 * rng.unit(), rng.unit()])
        .collect();
    let radius = 0.006;
    let mut kept = Vec::with_capacity(triangles.len());
    for (t, uv) in triangles.into_iter().zip(at) {
        let in_hole = centres.iter().any(|c| {
            let du = uv[0] - c[0];
            let dv = ((uv[1] - c[1] + 0.5).rem_euclid(1.0) - 0.5) / 8.0;
            du * du + dv * dv < radius * radius
        });
        if in_hole || rng.unit() < options.missing {
            continue;
        }
        let mut t = t;
        if rng.unit() < options.flipped {
            t.swap(1, 2);
        }
        kept.push(t);
    }
    let n = kept.len();
    Model3 {
        positions,
        triangles: kept,
        parts: vec![MeshPart::new(vec!["spoon".into()], (0..n).collect())],
        mm_per_unit: 1.0,
        warnings: vec![],
    }
}

/// `model` as a binary STL.
pub fn to_binary_stl(model: &Model3) -> Vec<u8> {
    let mut out = Vec::with_capacity(84 + 50 * model.triangles.len());
    out.extend_from_slice(&[0u8; 80]);
    out.extend_from_slice(&to_u32(model.triangles.len()).to_le_bytes());
    for t in &model.triangles {
        out.extend_from_slice(&[0u8; 12]);
        for &i in t {
            for v in model.positions[i as usize] {
                #[expect(
                    clippy::cast_possible_truncation,
                    reason = "STL stores single-precision coordinates"
                )]
                out.extend_from_slice(&(v as f32).to_le_bytes());
            }
        }
        out.extend_from_slice(&[0u8; 2]);
    }
    out
}

/// `model` as an ASCII STL: one solid, each facet's normal zero, its
/// corners in single precision in their shortest exact decimals (as the
/// binary STL's).
pub fn to_ascii_stl(model: &Model3) -> Vec<u8> {
    use std::io::Write;
    let mut out = Vec::with_capacity(16 + 160 * model.triangles.len());
    // Writing to a vector does not fail.
    let _ = writeln!(out, "solid spoon");
    for t in &model.triangles {
        let _ = writeln!(out, "facet normal 0 0 0\n outer loop");
        for &i in t {
            #[expect(
                clippy::cast_possible_truncation,
                reason = "STL stores single-precision coordinates"
            )]
            let [x, y, z] = model.positions[i as usize].map(|v| v as f32);
            let _ = writeln!(out, "  vertex {x} {y} {z}");
        }
        let _ = writeln!(out, " endloop\nendfacet");
    }
    let _ = writeln!(out, "endsolid spoon");
    out
}

/// `model` as an OBJ's text: its positions to 0.1 µm, one group per part.
pub fn to_obj(model: &Model3) -> Vec<u8> {
    use std::io::Write;
    let mut out = Vec::with_capacity(40 * model.positions.len() + 30 * model.triangles.len());
    for [x, y, z] in &model.positions {
        // Writing to a vector does not fail.
        let _ = writeln!(out, "v {x:.4} {y:.4} {z:.4}");
    }
    for part in &model.parts {
        let _ = writeln!(out, "g {}", part.names.join("/"));
        for &t in &part.triangles {
            let [a, b, c] = model.triangles[t].map(|i| i + 1);
            let _ = writeln!(out, "f {a} {b} {c}");
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_spoon_has_about_the_triangles_asked_and_its_holes() {
        let whole = spoon(&ScanOptions {
            holes: 0,
            flipped: 0.0,
            ..ScanOptions::default()
        });
        let n = whole.triangles.len();
        assert!((90_000..110_000).contains(&n), "{n}");
        let holey = spoon(&ScanOptions::default());
        assert!(holey.triangles.len() < n);
        let half = spoon(&ScanOptions {
            missing: 0.5,
            ..ScanOptions::default()
        });
        let ratio = half.triangles.len() as f64 / holey.triangles.len() as f64;
        assert!((0.48..0.52).contains(&ratio), "{ratio}");
    }

    #[test]
    fn the_spoon_written_as_obj_reads_back_as_its_triangles() {
        let model = spoon(&ScanOptions {
            triangles: 2_000,
            ..ScanOptions::default()
        });
        let back =
            Model3::from_bytes(&to_obj(&model), std::path::Path::new("s.obj"), None).unwrap();
        let stl = Model3::from_bytes(&to_binary_stl(&model), std::path::Path::new("s.stl"), None)
            .unwrap();
        assert_eq!(back.triangles.len(), stl.triangles.len());
        assert_eq!(back.positions.len(), stl.positions.len());
    }

    #[test]
    fn the_spoon_written_as_ascii_stl_reads_back_as_its_binary_stl() {
        let model = spoon(&ScanOptions {
            triangles: 2_000,
            ..ScanOptions::default()
        });
        let name = std::path::Path::new("s.stl");
        let ascii = Model3::from_bytes(&to_ascii_stl(&model), name, None).unwrap();
        let binary = Model3::from_bytes(&to_binary_stl(&model), name, None).unwrap();
        assert_eq!(ascii.triangles, binary.triangles);
        assert_eq!(ascii.positions, binary.positions);
    }
}
