//! Target models from 3D files: OBJ (tobj), STL binary and ASCII (stl_io),
//! glTF 2.0 `.gltf` and `.glb` (gltf) — into one triangle soup with named
//! parts, scaled to millimetres.
//!
//! ModelUnits: glTF is in metres by its specification; OBJ and STL carry no unit
//! and default to millimetres; `--units mm|cm|m` overrides either.
//!
//! Safety: files over [`MAX_FILE_BYTES`] or with more than [`MAX_TRIANGLES`]
//! triangles are refused before anything large is allocated, a binary STL's
//! claimed triangle count must match its size, and every index is bounds
//! checked.

use crate::error::{Error, Result};
use crate::num::{to_i64, to_u32};
use std::collections::HashMap;
use std::path::Path;

/// Largest model file heft reads, bytes.
pub const MAX_FILE_BYTES: u64 = 1 << 30;
/// Most triangles heft takes.
pub const MAX_TRIANGLES: usize = 10_000_000;

/// A named part of a model: an OBJ object or group, a glTF node or mesh.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshPart {
    /// Its name (glTF: the node's name and, after a `/`, the mesh's).
    pub names: Vec<String>,
    /// Its triangles, indices into [`Model3::triangles`].
    pub triangles: Vec<usize>,
}

/// A triangle soup in millimetres.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Model3 {
    /// Vertex positions, mm.
    pub positions: Vec<[f64; 3]>,
    /// Triangles as vertex indices.
    pub triangles: Vec<[u32; 3]>,
    /// Named parts.
    pub parts: Vec<MeshPart>,
    /// Millimetres per unit of the file the positions were scaled from.
    pub mm_per_unit: f64,
}

/// Length units of a model file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModelUnits {
    /// Millimetres.
    Mm,
    /// Centimetres.
    Cm,
    /// Metres.
    M,
}

impl ModelUnits {
    /// Millimetres per unit.
    pub fn mm(self) -> f64 {
        match self {
            ModelUnits::Mm => 1.0,
            ModelUnits::Cm => 10.0,
            ModelUnits::M => 1000.0,
        }
    }
}

impl Model3 {
    /// Reads a model by its extension (`.obj`, `.stl`, `.gltf`, `.glb`).
    pub fn load(path: &Path, units: Option<ModelUnits>) -> Result<Self> {
        let meta = std::fs::metadata(path)
            .map_err(|e| Error::bad_file(path, format!("cannot read: {e}")))?;
        if meta.len() > MAX_FILE_BYTES {
            return Err(Error::bad_file(
                path,
                format!(
                    "file is {} bytes, more than the {MAX_FILE_BYTES} heft reads",
                    meta.len()
                ),
            ));
        }
        let bytes =
            std::fs::read(path).map_err(|e| Error::bad_file(path, format!("cannot read: {e}")))?;
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .unwrap_or_default();
        let (mut model, native) = match ext.as_str() {
            "obj" => (read_obj(&bytes, path)?, ModelUnits::Mm),
            "stl" => (read_stl(&bytes, path)?, ModelUnits::Mm),
            "gltf" | "glb" => (read_gltf(&bytes, path)?, ModelUnits::M),
            other => {
                return Err(Error::bad_file(
                    path,
                    format!("unknown model format '.{other}': expected .obj, .stl, .gltf or .glb"),
                ))
            }
        };
        if model.triangles.is_empty() {
            return Err(Error::bad_file(path, "the model has no triangles"));
        }
        let s = units.unwrap_or(native).mm();
        model.mm_per_unit = s;
        for p in &mut model.positions {
            *p = p.map(|v| v * s);
        }
        if let Some(i) = model
            .positions
            .iter()
            .position(|p| p.iter().any(|v| !v.is_finite()))
        {
            return Err(Error::bad_file(path, format!("vertex {i} is not finite")));
        }
        model.check_manifold(path)?;
        Ok(model)
    }

    /// Every part's names, for error messages.
    pub fn part_names(&self) -> Vec<String> {
        let mut v: Vec<String> = self
            .parts
            .iter()
            .flat_map(|p| p.names.iter().cloned())
            .collect();
        v.sort();
        v.dedup();
        v
    }

    /// The triangles of the parts named `name`.
    pub(crate) fn part_triangles(&self, name: &str) -> Vec<usize> {
        self.parts
            .iter()
            .filter(|p| p.names.iter().any(|n| n == name))
            .flat_map(|p| p.triangles.iter().copied())
            .collect()
    }

    /// The vertices of the part named `name`.
    pub(crate) fn part_vertices(&self, name: &str) -> Option<Vec<[f64; 3]>> {
        let tris: Vec<usize> = self
            .parts
            .iter()
            .filter(|p| p.names.iter().any(|n| n == name))
            .flat_map(|p| p.triangles.iter().copied())
            .collect();
        if tris.is_empty() {
            return None;
        }
        let mut idx: Vec<u32> = tris.iter().flat_map(|&t| self.triangles[t]).collect();
        idx.sort_unstable();
        idx.dedup();
        Some(
            idx.into_iter()
                .map(|i| self.positions[i as usize])
                .collect(),
        )
    }

    /// Refuses parts with an edge shared by more than two of their triangles
    /// (positions merged to 1 µm first); separate parts may touch.
    fn check_manifold(&self, path: &Path) -> Result<()> {
        let key = |p: [f64; 3]| p.map(|v| to_i64((v * 1000.0).round()));
        let mut ids: HashMap<[i64; 3], u32> = HashMap::new();
        let canon: Vec<u32> = self
            .positions
            .iter()
            .map(|&p| {
                let n = to_u32(ids.len());
                *ids.entry(key(p)).or_insert(n)
            })
            .collect();
        // Parts may touch each other; within a part, an edge joins at most two triangles.
        let mut part_of = vec![0u32; self.triangles.len()];
        for (k, p) in self.parts.iter().enumerate() {
            for &t in &p.triangles {
                part_of[t] = to_u32(k);
            }
        }
        let mut edges: HashMap<(u32, u32, u32), u32> =
            HashMap::with_capacity(self.triangles.len() * 3);
        for (ti, t) in self.triangles.iter().enumerate() {
            let v = t.map(|i| canon[i as usize]);
            for k in 0..3 {
                let (a, b) = (v[k], v[(k + 1) % 3]);
                if a == b {
                    continue;
                }
                let e = edges.entry((part_of[ti], a.min(b), a.max(b))).or_default();
                *e += 1;
                if *e > 2 {
                    return Err(Error::bad_file(path, format!(
                        "non-manifold mesh: an edge is shared by more than two triangles (near {:?} mm); fix the model or export its parts separately",
                        self.positions[t[k] as usize]
                    )));
                }
            }
        }
        Ok(())
    }
}

fn check_count(n: usize, path: &Path) -> Result<()> {
    if n > MAX_TRIANGLES {
        return Err(Error::bad_file(
            path,
            format!("{n} triangles, more than the {MAX_TRIANGLES} heft takes"),
        ));
    }
    Ok(())
}

fn read_obj(bytes: &[u8], path: &Path) -> Result<Model3> {
    let opts = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ..Default::default()
    };
    let (models, _) = tobj::load_obj_buf(&mut std::io::Cursor::new(bytes), &opts, |_| {
        Err(tobj::LoadError::OpenFileFailed)
    })
    .map_err(|e| Error::bad_file(path, format!("not a valid OBJ: {e}")))?;
    let mut out = Model3::default();
    for m in models {
        let base = to_u32(out.positions.len());
        let pos = &m.mesh.positions;
        if pos.len() % 3 != 0 {
            return Err(Error::bad_file(
                path,
                format!("object '{}' has a truncated vertex list", m.name),
            ));
        }
        let nv = to_u32(pos.len() / 3);
        out.positions.extend(
            pos.chunks(3)
                .map(|c| [c[0] as f64, c[1] as f64, c[2] as f64]),
        );
        let first = out.triangles.len();
        for (k, t) in m.mesh.indices.chunks(3).enumerate() {
            if t.len() < 3 || t.iter().any(|&i| i >= nv) {
                return Err(Error::bad_file(
                    path,
                    format!(
                        "object '{}': face {k} refers to a vertex that does not exist",
                        m.name
                    ),
                ));
            }
            out.triangles.push([t[0] + base, t[1] + base, t[2] + base]);
        }
        check_count(out.triangles.len(), path)?;
        out.parts.push(MeshPart {
            names: vec![m.name.clone()],
            triangles: (first..out.triangles.len()).collect(),
        });
    }
    Ok(out)
}

fn read_stl(bytes: &[u8], path: &Path) -> Result<Model3> {
    let looks_ascii = bytes.trim_ascii_start().starts_with(b"solid")
        && bytes.windows(5).take(4096).any(|w| w == b"facet");
    if !looks_ascii {
        if bytes.len() < 84 {
            return Err(Error::bad_file(
                path,
                format!(
                    "binary STL is {} bytes, shorter than its 84-byte header",
                    bytes.len()
                ),
            ));
        }
        let n = u64::from(u32::from_le_bytes([
            bytes[80], bytes[81], bytes[82], bytes[83],
        ]));
        let want = 84 + 50 * n;
        if want != bytes.len() as u64 {
            return Err(Error::bad_file(path, format!("binary STL header claims {n} triangles ({want} bytes) but the file has {} bytes", bytes.len())));
        }
        check_count(usize::try_from(n).unwrap_or(usize::MAX), path)?;
    }
    let mesh = stl_io::read_stl(&mut std::io::Cursor::new(bytes))
        .map_err(|e| Error::bad_file(path, format!("not a valid STL: {e}")))?;
    check_count(mesh.faces.len(), path)?;
    let nv = mesh.vertices.len();
    let mut out = Model3 {
        positions: mesh
            .vertices
            .iter()
            .map(|v| [v[0] as f64, v[1] as f64, v[2] as f64])
            .collect(),
        ..Default::default()
    };
    for f in &mesh.faces {
        if f.vertices.iter().any(|&i| i >= nv) {
            return Err(Error::bad_file(
                path,
                "a facet refers to a vertex that does not exist",
            ));
        }
        out.triangles.push(f.vertices.map(to_u32));
    }
    out.parts.push(MeshPart {
        names: vec!["stl".into()],
        triangles: (0..out.triangles.len()).collect(),
    });
    Ok(out)
}

fn read_gltf(bytes: &[u8], path: &Path) -> Result<Model3> {
    let bad = |m: String| Error::bad_file(path, m);
    let g = gltf::Gltf::from_slice(bytes).map_err(|e| bad(format!("not a valid glTF: {e}")))?;
    // Buffers: the GLB binary chunk, data URIs, or files beside the model.
    let mut buffers: Vec<Vec<u8>> = Vec::new();
    for b in g.buffers() {
        let data = match b.source() {
            gltf::buffer::Source::Bin => g
                .blob
                .clone()
                .ok_or_else(|| bad("buffer refers to a GLB binary chunk that is missing".into()))?,
            gltf::buffer::Source::Uri(uri) => {
                if let Some(rest) = uri.strip_prefix("data:") {
                    let (_, b64) = rest
                        .split_once(";base64,")
                        .ok_or_else(|| bad("a data URI buffer is not base64".into()))?;
                    use base64::Engine as _;
                    base64::engine::general_purpose::STANDARD
                        .decode(b64)
                        .map_err(|e| bad(format!("buffer data URI: {e}")))?
                } else {
                    let p = path.parent().unwrap_or(Path::new(".")).join(uri);
                    let meta = std::fs::metadata(&p)
                        .map_err(|e| bad(format!("buffer {}: {e}", p.display())))?;
                    if meta.len() > MAX_FILE_BYTES {
                        return Err(bad(format!("buffer {} is too large", p.display())));
                    }
                    std::fs::read(&p).map_err(|e| bad(format!("buffer {}: {e}", p.display())))?
                }
            }
        };
        if (data.len() as u64) < b.length() as u64 {
            return Err(bad(format!(
                "buffer {} holds {} bytes, {} declared",
                b.index(),
                data.len(),
                b.length()
            )));
        }
        buffers.push(data);
    }
    let mut out = Model3::default();
    let scene = g
        .default_scene()
        .or_else(|| g.scenes().next())
        .ok_or_else(|| bad("the glTF has no scene".into()))?;
    let mut stack: Vec<(gltf::Node, [[f64; 4]; 4])> =
        scene.nodes().map(|n| (n, identity())).collect();
    while let Some((node, parent)) = stack.pop() {
        let local = node.transform().matrix().map(|c| c.map(|v| v as f64));
        let world = mul(parent, local);
        if let Some(mesh) = node.mesh() {
            let mut names = Vec::new();
            if let Some(n) = node.name() {
                names.push(n.to_string());
            }
            if let Some(n) = mesh.name() {
                names.push(n.to_string());
            }
            let first = out.triangles.len();
            for prim in mesh.primitives() {
                if prim.mode() != gltf::mesh::Mode::Triangles {
                    continue;
                }
                let reader = prim.reader(|b| buffers.get(b.index()).map(|v| v.as_slice()));
                let base = to_u32(out.positions.len());
                let pos: Vec<[f32; 3]> = reader
                    .read_positions()
                    .ok_or_else(|| {
                        bad(format!(
                            "mesh '{}' has no positions",
                            mesh.name().unwrap_or("?")
                        ))
                    })?
                    .collect();
                let nv = to_u32(pos.len());
                out.positions.extend(
                    pos.iter()
                        .map(|p| apply(world, [p[0] as f64, p[1] as f64, p[2] as f64])),
                );
                let idx: Vec<u32> = match reader.read_indices() {
                    Some(i) => i.into_u32().collect(),
                    None => (0..nv).collect(),
                };
                for (k, t) in idx.chunks(3).enumerate() {
                    if t.len() < 3 || t.iter().any(|&i| i >= nv) {
                        return Err(bad(format!(
                            "mesh '{}': triangle {k} refers to a vertex that does not exist",
                            mesh.name().unwrap_or("?")
                        )));
                    }
                    out.triangles.push([t[0] + base, t[1] + base, t[2] + base]);
                }
                check_count(out.triangles.len(), path)?;
            }
            out.parts.push(MeshPart {
                names,
                triangles: (first..out.triangles.len()).collect(),
            });
        }
        for child in node.children() {
            stack.push((child, world));
        }
    }
    Ok(out)
}

fn identity() -> [[f64; 4]; 4] {
    [
        [1.0, 0.0, 0.0, 0.0],
        [0.0, 1.0, 0.0, 0.0],
        [0.0, 0.0, 1.0, 0.0],
        [0.0, 0.0, 0.0, 1.0],
    ]
}

/// Column-major 4 × 4 product `a b`.
fn mul(a: [[f64; 4]; 4], b: [[f64; 4]; 4]) -> [[f64; 4]; 4] {
    let mut c = [[0.0; 4]; 4];
    for col in 0..4 {
        for row in 0..4 {
            c[col][row] = (0..4).map(|k| a[k][row] * b[col][k]).sum();
        }
    }
    c
}

fn apply(m: [[f64; 4]; 4], p: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|r| m[0][r] * p[0] + m[1][r] * p[1] + m[2][r] * p[2] + m[3][r])
}
