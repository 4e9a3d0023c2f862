//! A generated instanced scene for benchmarks and tests: the worst case of
//! the instanced models marketplaces ship, copies of one mesh stacked on
//! each other. A GLB (glTF 2.0 binary) of a grip box and a node DAG: one
//! node holding `n` nodes, each moved along `x` and holding the same `n`
//! leaves, each moved along `y` and placing one UV sphere; so `n²`
//! instances of the sphere on a grid of [`STEP_MM`], nearly all of each
//! covered by its neighbours, from `2n + 2` nodes.
//!
//! The grip is a 30 × 100 × 25 mm box centred on the origin along `y`, the
//! plate's normal `z` (the model's frame is the handle frame); the spheres
//! of radius [`SPHERE_RADIUS_MM`] stand from `y =` [`SPHERE_Y_MM`] on, over
//! the grip's end.
//!
//! # Units
//! mm in the handle frame; the file is in metres, as glTF is.

use serde_json::json;

/// Grid step of the instances, mm.
pub const STEP_MM: f64 = 0.1;
/// Radius of the sphere, mm.
pub const SPHERE_RADIUS_MM: f64 = 40.0;
/// Where the first sphere's centre stands along `y`, mm.
pub const SPHERE_Y_MM: f64 = 80.0;
/// Segments of the sphere around its axis and along it: `2 × 10 × 5`
/// triangles (those at the poles degenerate).
const SPHERE_SEGMENTS: [usize; 2] = [10, 5];

/// A box `lo`–`hi` as its 8 corners and 12 triangles.
fn cuboid(lo: [f64; 3], hi: [f64; 3]) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let v = (0..8)
        .map(|k| {
            let pick = |axis: usize, bit: usize| {
                if k >> bit & 1 == 1 {
                    hi[axis]
                } else {
                    lo[axis]
                }
            };
            [pick(0, 0), pick(1, 1), pick(2, 2)]
        })
        .collect();
    let faces = [
        [0, 2, 1],
        [1, 2, 3],
        [4, 5, 6],
        [5, 7, 6],
        [0, 1, 4],
        [1, 5, 4],
        [2, 6, 3],
        [3, 6, 7],
        [0, 4, 2],
        [2, 4, 6],
        [1, 3, 5],
        [3, 7, 5],
    ];
    (v, faces.to_vec())
}

/// A UV sphere of `radius` about `centre`.
fn sphere(centre: [f64; 3], radius: f64) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let [around, along] = SPHERE_SEGMENTS;
    let mut v = Vec::new();
    for i in 0..=along {
        let theta = std::f64::consts::PI * i as f64 / along as f64;
        for j in 0..around {
            let phi = std::f64::consts::TAU * j as f64 / around as f64;
            v.push([
                centre[0] + radius * theta.sin() * phi.cos(),
                centre[1] + radius * theta.sin() * phi.sin(),
                centre[2] + radius * theta.cos(),
            ]);
        }
    }
    let id = |i: usize, j: usize| crate::num::to_u32(i * around + j % around);
    let mut t = Vec::new();
    for i in 0..along {
        for j in 0..around {
            t.push([id(i, j), id(i + 1, j), id(i, j + 1)]);
            t.push([id(i, j + 1), id(i + 1, j), id(i + 1, j + 1)]);
        }
    }
    (v, t)
}

/// The scene of an `n × n` DAG as GLB bytes.
pub fn stacked_glb(n: usize) -> Vec<u8> {
    let meshes = [
        cuboid([-15.0, -50.0, -12.5], [15.0, 50.0, 12.5]),
        sphere([0.0, SPHERE_Y_MM, 0.0], SPHERE_RADIUS_MM),
    ];
    let (mut bin, mut views, mut accessors, mut gltf_meshes) = (vec![], vec![], vec![], vec![]);
    for (k, (v, t)) in meshes.iter().enumerate() {
        let start = bin.len();
        for p in v {
            for x in p {
                #[expect(clippy::cast_possible_truncation, reason = "glTF stores f32")]
                bin.extend(((x / 1000.0) as f32).to_le_bytes());
            }
        }
        let mid = bin.len();
        for i in t.iter().flatten() {
            bin.extend(i.to_le_bytes());
        }
        let bound = |f: fn(f64, f64) -> f64, init: f64| -> Vec<f64> {
            (0..3)
                .map(|c| v.iter().map(|p| p[c] / 1000.0).fold(init, f))
                .collect()
        };
        views.push(json!({"buffer": 0, "byteOffset": start, "byteLength": mid - start}));
        views.push(json!({"buffer": 0, "byteOffset": mid, "byteLength": bin.len() - mid}));
        accessors.push(
            json!({"bufferView": 2 * k, "componentType": 5126, "count": v.len(),
            "type": "VEC3", "min": bound(f64::min, f64::MAX), "max": bound(f64::max, f64::MIN)}),
        );
        accessors.push(json!({"bufferView": 2 * k + 1, "componentType": 5125,
            "count": 3 * t.len(), "type": "SCALAR"}));
        gltf_meshes.push(
            json!({"primitives": [{"attributes": {"POSITION": 2 * k}, "indices": 2 * k + 1}]}),
        );
    }
    let step_m = STEP_MM / 1000.0;
    let mut nodes = vec![json!({"name": "grip", "mesh": 0})];
    let leaves: Vec<usize> = (0..n).map(|k| 1 + n + k).collect();
    for m in 0..n {
        nodes.push(json!({"translation": [m as f64 * step_m, 0.0, 0.0], "children": leaves}));
    }
    for k in 0..n {
        nodes.push(
            json!({"name": "guard", "mesh": 1, "translation": [0.0, k as f64 * step_m, 0.0]}),
        );
    }
    nodes.push(json!({"children": (1..=n).collect::<Vec<_>>()}));
    let top = nodes.len() - 1;
    let doc = json!({"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0, top]}],
        "nodes": nodes, "meshes": gltf_meshes, "accessors": accessors, "bufferViews": views,
        "buffers": [{"byteLength": bin.len()}]});
    let mut text = doc.to_string().into_bytes();
    text.resize(text.len().next_multiple_of(4), b' ');
    bin.resize(bin.len().next_multiple_of(4), 0);
    let total = 12 + 8 + text.len() + 8 + bin.len();
    let mut glb = Vec::with_capacity(total);
    let u32_le = |x: usize| crate::num::to_u32(x).to_le_bytes();
    glb.extend(b"glTF");
    glb.extend(2u32.to_le_bytes());
    glb.extend(u32_le(total));
    glb.extend(u32_le(text.len()));
    glb.extend(b"JSON");
    glb.extend(text);
    glb.extend(u32_le(bin.len()));
    glb.extend(b"BIN\0");
    glb.extend(bin);
    glb
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::import::model::Model3;

    #[test]
    fn the_scene_reads_as_a_grip_and_a_sphere_with_its_copies() {
        let m = Model3::from_bytes(&stacked_glb(7), std::path::Path::new("s.glb"), None).unwrap();
        let mut copies: Vec<usize> = m.parts.iter().map(|p| p.copies_mm.len()).collect();
        copies.sort_unstable();
        assert_eq!(copies, [0, 48], "{copies:?}");
        // 80 of the sphere's 100 triangles are not at a pole.
        assert_eq!(m.placed_triangle_count(), 12 + 49 * 80);
        let (lo, hi) = m.span(&nalgebra::Vector3::y());
        assert!((lo + 50.0).abs() < 1e-4, "{lo}");
        let top = (std::f64::consts::PI * 0.4).sin();
        let far = SPHERE_Y_MM + SPHERE_RADIUS_MM * top * top + 0.6;
        assert!((hi - far).abs() < 1e-3, "{hi} {far}");
    }
}
