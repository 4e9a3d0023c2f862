//! Fixture models made by code: a sword of boxes in a rotated frame, written
//! as OBJ, binary and ASCII STL, glTF (data URI) and GLB.

#![allow(clippy::cast_possible_truncation)] // small test meshes
#![allow(dead_code)]

/// A named part: its vertices and triangles.
pub type NamedPart = (String, Vec<[f64; 3]>, Vec<[u32; 3]>);

/// A triangle soup with named parts.
pub struct Soup {
    pub parts: Vec<NamedPart>,
}

/// A closed box from `lo` to `hi` (outward CCW triangles).
pub fn cuboid(lo: [f64; 3], hi: [f64; 3]) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let v: Vec<[f64; 3]> = (0..8)
        .map(|i| {
            [
                if i & 1 == 0 { lo[0] } else { hi[0] },
                if i & 2 == 0 { lo[1] } else { hi[1] },
                if i & 4 == 0 { lo[2] } else { hi[2] },
            ]
        })
        .collect();
    let quads = [
        [0, 2, 3, 1],
        [4, 5, 7, 6],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 4, 6, 2],
        [1, 3, 7, 5],
    ];
    let t = quads
        .iter()
        .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
        .collect();
    (v, t)
}

/// Model coordinates of a handle-frame point: the sword lies along model +X
/// (handle frame y), its thin direction is model Y (frame z), offset.
pub fn to_model(p: [f64; 3]) -> [f64; 3] {
    [p[1] + 100.0, p[2] - 20.0, -p[0] + 5.0]
}

/// The sword (mm, handle frame): a 30 × 100 × 25 grip centred on the
/// origin, a 160 × 16 × 20 crossguard, a 50 × 600 × 6 blade.
pub fn sword(asymmetric: bool) -> Soup {
    let mut parts = Vec::new();
    let boxes: Vec<(&str, [f64; 3], [f64; 3])> = if asymmetric {
        vec![
            ("Grip", [-15.0, -50.0, -12.5], [15.0, 50.0, 12.5]),
            ("Head", [-15.0, 50.0, -3.0], [15.0, 400.0, 3.0]),
            ("Blade", [15.0, 300.0, -3.0], [160.0, 400.0, 3.0]),
        ]
    } else {
        vec![
            ("Grip", [-15.0, -50.0, -12.5], [15.0, 50.0, 12.5]),
            ("Guard", [-80.0, 50.0, -10.0], [80.0, 66.0, 10.0]),
            ("Blade", [-25.0, 66.0, -3.0], [25.0, 666.0, 3.0]),
        ]
    };
    for (name, lo, hi) in boxes {
        let (v, t) = cuboid(lo, hi);
        parts.push((name.to_string(), v.into_iter().map(to_model).collect(), t));
    }
    Soup { parts }
}

pub fn obj(s: &Soup, scale: f64) -> String {
    let mut out = String::new();
    let mut base = 1;
    for (name, v, t) in &s.parts {
        out += &format!("o {name}\n");
        for p in v {
            out += &format!("v {} {} {}\n", p[0] / scale, p[1] / scale, p[2] / scale);
        }
        for f in t {
            out += &format!("f {} {} {}\n", f[0] + base, f[1] + base, f[2] + base);
        }
        base += v.len() as u32;
    }
    out
}

fn flat(s: &Soup) -> Vec<[[f64; 3]; 3]> {
    s.parts
        .iter()
        .flat_map(|(_, v, t)| t.iter().map(move |f| f.map(|i| v[i as usize])))
        .collect()
}

pub fn stl_binary(s: &Soup) -> Vec<u8> {
    let tris = flat(s);
    let mut out = vec![0u8; 80];
    out.extend((tris.len() as u32).to_le_bytes());
    for t in tris {
        out.extend([0f32; 3].iter().flat_map(|x| x.to_le_bytes()));
        for p in t {
            for x in p {
                out.extend((x as f32).to_le_bytes());
            }
        }
        out.extend(0u16.to_le_bytes());
    }
    out
}

pub fn stl_ascii(s: &Soup) -> String {
    let mut out = String::from("solid sword\n");
    for t in flat(s) {
        out += "facet normal 0 0 0\nouter loop\n";
        for p in t {
            out += &format!("vertex {} {} {}\n", p[0], p[1], p[2]);
        }
        out += "endloop\nendfacet\n";
    }
    out + "endsolid sword\n"
}

/// glTF JSON and its binary buffer (metres), one node and mesh per part.
pub fn gltf_parts(s: &Soup) -> (serde_json::Value, Vec<u8>) {
    let mut bin = Vec::new();
    let (mut nodes, mut meshes, mut accessors, mut views) = (vec![], vec![], vec![], vec![]);
    for (k, (name, v, t)) in s.parts.iter().enumerate() {
        let off = bin.len();
        for p in v {
            for x in p {
                bin.extend(((x / 1000.0) as f32).to_le_bytes());
            }
        }
        let ioff = bin.len();
        for f in t {
            for i in f {
                bin.extend(i.to_le_bytes());
            }
        }
        let lo: Vec<f64> = (0..3)
            .map(|c| v.iter().map(|p| p[c] / 1000.0).fold(f64::MAX, f64::min))
            .collect();
        let hi: Vec<f64> = (0..3)
            .map(|c| v.iter().map(|p| p[c] / 1000.0).fold(f64::MIN, f64::max))
            .collect();
        views.push(serde_json::json!({"buffer": 0, "byteOffset": off, "byteLength": ioff - off}));
        views.push(
            serde_json::json!({"buffer": 0, "byteOffset": ioff, "byteLength": bin.len() - ioff}),
        );
        accessors.push(serde_json::json!({"bufferView": 2 * k, "componentType": 5126, "count": v.len(), "type": "VEC3", "min": lo, "max": hi}));
        accessors.push(serde_json::json!({"bufferView": 2 * k + 1, "componentType": 5125, "count": t.len() * 3, "type": "SCALAR"}));
        meshes.push(serde_json::json!({"name": format!("{name}Mesh"), "primitives": [{"attributes": {"POSITION": 2 * k}, "indices": 2 * k + 1}]}));
        nodes.push(serde_json::json!({"name": name, "mesh": k}));
    }
    let n = nodes.len();
    let json = serde_json::json!({
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": (0..n).collect::<Vec<_>>()}],
        "nodes": nodes, "meshes": meshes, "accessors": accessors, "bufferViews": views,
        "buffers": [{"byteLength": bin.len()}],
    });
    (json, bin)
}

pub fn gltf_embedded(s: &Soup) -> String {
    use base64::Engine as _;
    let (mut json, bin) = gltf_parts(s);
    json["buffers"][0]["uri"] = format!(
        "data:application/octet-stream;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(&bin)
    )
    .into();
    json.to_string()
}

pub fn glb(s: &Soup) -> Vec<u8> {
    let (json, bin) = gltf_parts(s);
    glb_of(&json, bin)
}

/// A GLB of a glTF's JSON and its one binary buffer.
pub fn glb_of(json: &serde_json::Value, mut bin: Vec<u8>) -> Vec<u8> {
    let mut j = json.to_string().into_bytes();
    while !j.len().is_multiple_of(4) {
        j.push(b' ');
    }
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    let total = 12 + 8 + j.len() + 8 + bin.len();
    let mut out = Vec::new();
    out.extend(b"glTF");
    out.extend(2u32.to_le_bytes());
    out.extend((total as u32).to_le_bytes());
    out.extend((j.len() as u32).to_le_bytes());
    out.extend(b"JSON");
    out.extend(j);
    out.extend((bin.len() as u32).to_le_bytes());
    out.extend(b"BIN\0");
    out.extend(bin);
    out
}

/// A prism of the polygon `ring` (handle frame, mm), `half_mm` either side of
/// the mid-plane, its caps triangulated by `caps` (indices into `ring`).
fn prism(ring: &[[f64; 2]], half_mm: f64, caps: &[[u32; 3]]) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let n = ring.len() as u32;
    let mut v: Vec<[f64; 3]> = ring.iter().map(|p| [p[0], p[1], half_mm]).collect();
    v.extend(ring.iter().map(|p| [p[0], p[1], -half_mm]));
    let mut t = Vec::new();
    for c in caps {
        t.push(*c);
        t.push([c[0] + n, c[2] + n, c[1] + n]);
    }
    for i in 0..n {
        let j = (i + 1) % n;
        t.push([i, i + n, j + n]);
        t.push([i, j + n, j]);
    }
    (v, t)
}

/// The built-in `sword` target as a model (handle frame = model frame, mm):
/// a 30 × 100 × 25 mm grip and the crossguard and blade as one 6 mm slab
/// touching it along the grip's top face.
pub fn template_sword() -> Soup {
    let grip = [[-15.0, -50.0], [15.0, -50.0], [15.0, 50.0], [-15.0, 50.0]];
    let blade = [
        [-15.0, 50.0],
        [15.0, 50.0],
        [90.0, 50.0],
        [90.0, 66.0],
        [25.0, 66.0],
        [20.0, 760.0],
        [0.0, 840.0],
        [-20.0, 760.0],
        [-25.0, 66.0],
        [-90.0, 66.0],
        [-90.0, 50.0],
    ];
    let blade_caps = [
        [0, 1, 8],
        [1, 4, 8],
        [1, 2, 3],
        [1, 3, 4],
        [0, 8, 9],
        [0, 9, 10],
        [4, 5, 7],
        [4, 7, 8],
        [5, 6, 7],
    ];
    let (gv, gt) = prism(&grip, 12.5, &[[0, 1, 2], [0, 2, 3]]);
    let (bv, bt) = prism(&blade, 3.0, &blade_caps);
    Soup {
        parts: vec![("Grip".into(), gv, gt), ("Blade".into(), bv, bt)],
    }
}
