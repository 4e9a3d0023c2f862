//! glTF 2.0 models, `.gltf` and `.glb` (Khronos glTF 2.0 specification,
//! Sec. 3.6 buffers, 3.7 accessors, 3.5 nodes): the gltf crate parses and
//! validates the JSON; heft resolves the buffers and reads the accessors'
//! bytes itself, after checking them, so a hostile file cannot make it read
//! outside the model's folder, allocate without bound, loop or panic.
//!
//! - A buffer is the GLB binary chunk, a base64 `data:` URI, or a relative
//!   file name inside the model's folder: percent-decoded, no scheme, no
//!   absolute path, no `..`, a regular file whose real path (symbolic links
//!   followed) stays in the folder; at most its declared `byteLength` is read.
//! - Nodes are walked from the scene's roots: a node that is its own
//!   ancestor is refused, and at most [`MAX_NODE_VISITS`] instances are
//!   visited (the triangle limit counts every instance).
//! - `POSITION` must be `FLOAT` `VEC3`, indices unsigned `SCALAR`s, neither
//!   sparse, each inside its buffer view with a stride that holds an element.
//!
//! # Units
//! metres by the specification, unless `--units` says otherwise.

use super::model::{check_count, MeshPart, Model3, MAX_FILE_BYTES, MAX_TRIANGLES};
use crate::error::{Error, Result};
use crate::num::to_u32;
use gltf::accessor::{DataType, Dimensions};
use std::io::Read;
use std::path::{Path, PathBuf};

/// Most node instances visited in a scene.
pub const MAX_NODE_VISITS: usize = 100_000;
/// Deepest node hierarchy followed.
pub const MAX_DEPTH: usize = 256;
/// Most vertices heft takes from a glTF, over every instance.
pub const MAX_VERTICES: usize = 3 * MAX_TRIANGLES;

/// Reads a glTF or GLB; a panic inside the gltf crate on a file its
/// validation let through is caught here and reported as a bad file.
pub(super) fn read(bytes: &[u8], path: &Path, folder: Option<&Path>) -> Result<Model3> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        read_checked(bytes, path, folder)
    }))
    .unwrap_or_else(|_| {
        Err(Error::bad_file(
            path,
            "the glTF could not be read (the gltf library failed on it)",
        ))
    })
}

/// A GLB's header gives the file's length: refused when it is not.
fn check_glb_length(bytes: &[u8]) -> std::result::Result<(), String> {
    if let (Some(b"glTF"), Some(total)) = (bytes.get(..4), bytes.get(8..12)) {
        let total = u32::from_le_bytes([total[0], total[1], total[2], total[3]]);
        if u64::from(total) != bytes.len() as u64 {
            return Err(format!(
                "the GLB header gives a length of {total} bytes, the file has {}",
                bytes.len()
            ));
        }
    }
    Ok(())
}

/// The glTF JSON of a `.gltf` file or a GLB's first chunk, when it parses.
fn json_of(bytes: &[u8]) -> Option<serde_json::Value> {
    let text = if bytes.starts_with(b"glTF") {
        let len = u32::from_le_bytes(bytes.get(12..16)?.try_into().ok()?) as usize;
        bytes.get(20..20usize.checked_add(len)?)?
    } else {
        bytes
    };
    serde_json::from_slice(text).ok()
}

/// Refuses a reference to an accessor, buffer view or buffer the file does
/// not have, naming the field (gltf 1.4's own validation indexes by them
/// and panics). A file whose JSON does not parse is left to gltf's message.
fn check_references(bytes: &[u8]) -> std::result::Result<(), String> {
    let Some(json) = json_of(bytes) else {
        return Ok(());
    };
    let list = |key: &str| {
        json.get(key)
            .and_then(|v| v.as_array())
            .map_or(&[][..], Vec::as_slice)
    };
    let (accessors, views, buffers) = (
        list("accessors").len(),
        list("bufferViews").len(),
        list("buffers").len(),
    );
    let check = |path: String, v: &serde_json::Value, n: usize, what: &str| match v.as_u64() {
        Some(i) if usize::try_from(i).is_ok_and(|i| i < n) => Ok(()),
        _ => Err(format!("{path} is {v}, but the file has {n} {what}")),
    };
    for (m, mesh) in list("meshes").iter().enumerate() {
        let prims = mesh
            .get("primitives")
            .and_then(|p| p.as_array())
            .map_or(&[][..], Vec::as_slice);
        for (k, prim) in prims.iter().enumerate() {
            let at = format!("meshes[{m}].primitives[{k}]");
            if let Some(attrs) = prim.get("attributes").and_then(|a| a.as_object()) {
                for (name, v) in attrs {
                    check(format!("{at}.attributes.{name}"), v, accessors, "accessors")?;
                }
            }
            if let Some(v) = prim.get("indices") {
                check(format!("{at}.indices"), v, accessors, "accessors")?;
            }
        }
    }
    for (a, acc) in list("accessors").iter().enumerate() {
        if let Some(v) = acc.get("bufferView") {
            check(
                format!("accessors[{a}].bufferView"),
                v,
                views,
                "buffer views",
            )?;
        }
    }
    for (b, view) in list("bufferViews").iter().enumerate() {
        if let Some(v) = view.get("buffer") {
            check(format!("bufferViews[{b}].buffer"), v, buffers, "buffers")?;
        }
    }
    Ok(())
}

fn read_checked(bytes: &[u8], path: &Path, folder: Option<&Path>) -> Result<Model3> {
    let bad = |m: String| Error::bad_file(path, m);
    check_glb_length(bytes).map_err(bad)?;
    check_references(bytes).map_err(bad)?;
    let g = gltf::Gltf::from_slice(bytes).map_err(|e| bad(format!("not a valid glTF: {e}")))?;
    let buffers: Vec<Vec<u8>> = g
        .buffers()
        .map(|b| buffer_data(&g, &b, folder).map_err(|m| bad(format!("buffer {}: {m}", b.index()))))
        .collect::<Result<_>>()?;
    let mut out = Model3::default();
    let scene = g
        .default_scene()
        .or_else(|| g.scenes().next())
        .ok_or_else(|| bad("the glTF has no scene".into()))?;
    // (node, its world transform, its ancestors' indices)
    let mut stack: Vec<(gltf::Node, [[f64; 4]; 4], Vec<usize>)> =
        scene.nodes().map(|n| (n, identity(), Vec::new())).collect();
    let mut visits = 0usize;
    let mut placed = Placed::default();
    while let Some((node, parent, ancestors)) = stack.pop() {
        visits += 1;
        if visits > MAX_NODE_VISITS {
            return Err(bad(format!(
                "the scene instances more than {MAX_NODE_VISITS} nodes"
            )));
        }
        let local = node.transform().matrix().map(|c| c.map(f64::from));
        let world = mul(parent, local);
        if let Some(mesh) = node.mesh() {
            placed.add(&mut out, &node, &mesh, world, &buffers, path)?;
        }
        if node.children().len() > 0 {
            // The children are at level `ancestors.len() + 2` (a root is 1).
            if ancestors.len() + 2 > MAX_DEPTH {
                return Err(bad(format!(
                    "the node hierarchy is deeper than {MAX_DEPTH}"
                )));
            }
            let mut line = ancestors;
            line.push(node.index());
            for child in node.children() {
                if line.contains(&child.index()) {
                    return Err(bad(format!(
                        "node {} is its own ancestor (the node hierarchy has a cycle)",
                        child.index()
                    )));
                }
                stack.push((child, world, line.clone()));
            }
        }
    }
    Ok(out)
}

/// The mesh instances a scene walk has placed: each part by its mesh, the
/// linear part of its world transform (bit for bit) and its names, with the
/// translation of its first place; and the triangles and vertices over
/// every instance, which the limits count.
#[derive(Default)]
struct Placed {
    parts: rustc_hash::FxHashMap<(usize, [u64; 9], Vec<String>), Instance>,
    triangles: usize,
    vertices: usize,
}

/// A mesh placed by a node: its part in the model, where its first place
/// is, and its vertices.
#[derive(Clone, Copy)]
struct Instance {
    part: usize,
    translation: [f64; 3],
    vertices: usize,
}

impl Placed {
    /// Adds `mesh` at `world` to `out`: read as a part when it is the first
    /// instance of its mesh, linear part and names, else a copy of that
    /// part (the translation from its first place).
    fn add(
        &mut self,
        out: &mut Model3,
        node: &gltf::Node,
        mesh: &gltf::Mesh,
        world: [[f64; 4]; 4],
        buffers: &[Vec<u8>],
        path: &Path,
    ) -> Result<()> {
        let bad = |m: String| Error::bad_file(path, m);
        let mut names = Vec::new();
        if let Some(n) = node.name() {
            names.push(n.to_string());
        }
        if let Some(n) = mesh.name() {
            names.push(n.to_string());
        }
        let linear: [u64; 9] = std::array::from_fn(|k| world[k / 3][k % 3].to_bits());
        let translation = [world[3][0], world[3][1], world[3][2]];
        let key = (mesh.index(), linear, names);
        if let Some(&Instance {
            part,
            translation: at,
            vertices,
        }) = self.parts.get(&key)
        {
            self.count(out.parts[part].triangles.len(), vertices, path)?;
            out.parts[part]
                .copies_mm
                .push([0, 1, 2].map(|k| translation[k] - at[k]));
            return Ok(());
        }
        let mesh_name = mesh.name().unwrap_or("?");
        let (first, first_vertex) = (out.triangles.len(), out.positions.len());
        for prim in mesh.primitives() {
            if prim.mode() != gltf::mesh::Mode::Triangles {
                continue;
            }
            let where_ = |m: String| bad(format!("mesh '{mesh_name}': {m}"));
            let pos_acc = prim
                .get(&gltf::Semantic::Positions)
                .ok_or_else(|| where_("a primitive has no POSITION".into()))?;
            let pos = positions(&pos_acc, buffers).map_err(where_)?;
            self.count(0, pos.len(), path)?;
            let base = to_u32(out.positions.len());
            let nv = to_u32(pos.len());
            out.positions
                .extend(pos.iter().map(|p| apply(world, p.map(f64::from))));
            let idx: Vec<u32> = match prim.indices() {
                Some(acc) => indices(&acc, buffers).map_err(where_)?,
                None => (0..nv).collect(),
            };
            self.count(idx.len() / 3, 0, path)?;
            for (k, t) in idx.chunks(3).enumerate() {
                if t.len() < 3 || t.iter().any(|&i| i >= nv) {
                    return Err(where_(format!(
                        "triangle {k} refers to a vertex that does not exist"
                    )));
                }
                out.triangles.push([t[0] + base, t[1] + base, t[2] + base]);
            }
        }
        let triangles = (first..out.triangles.len()).collect();
        out.parts.push(MeshPart::new(key.2.clone(), triangles));
        let vertices = out.positions.len() - first_vertex;
        let part = out.parts.len() - 1;
        self.parts.insert(
            key,
            Instance {
                part,
                translation,
                vertices,
            },
        );
        Ok(())
    }

    /// Counts `triangles` and `vertices` more, refused past the limits.
    fn count(&mut self, triangles: usize, vertices: usize, path: &Path) -> Result<()> {
        self.vertices += vertices;
        if self.vertices > MAX_VERTICES {
            return Err(Error::bad_file(
                path,
                format!("more than {MAX_VERTICES} vertices over every instance"),
            ));
        }
        self.triangles += triangles;
        check_count(self.triangles, path)
    }
}

/// The bytes of buffer `b`: exactly its declared `byteLength`.
fn buffer_data(
    g: &gltf::Gltf,
    b: &gltf::Buffer,
    folder: Option<&Path>,
) -> std::result::Result<Vec<u8>, String> {
    let declared = b.length();
    if declared as u64 > MAX_FILE_BYTES {
        return Err(format!(
            "declares {declared} bytes, more than the {MAX_FILE_BYTES} heft reads"
        ));
    }
    let mut data = match b.source() {
        gltf::buffer::Source::Bin => g
            .blob
            .as_ref()
            .ok_or("refers to a GLB binary chunk that is missing")?
            .get(..declared)
            .ok_or("the GLB binary chunk is shorter than declared")?
            .to_vec(),
        gltf::buffer::Source::Uri(uri) => {
            if let Some(rest) = uri.strip_prefix("data:") {
                let (_, b64) = rest
                    .split_once(";base64,")
                    .ok_or("a data URI that is not base64")?;
                use base64::Engine as _;
                base64::engine::general_purpose::STANDARD
                    .decode(b64)
                    .map_err(|e| format!("data URI: {e}"))?
            } else {
                let folder = folder.ok_or_else(|| {
                    format!(
                        "uri '{uri}' names a file, and an uploaded glTF is read alone: \
                         upload a .glb or a .gltf with data: URIs"
                    )
                })?;
                let file = resolve_uri(folder, uri)?;
                let f =
                    std::fs::File::open(&file).map_err(|e| format!("{}: {e}", file.display()))?;
                let mut data = Vec::with_capacity(declared.min(1 << 20));
                f.take(declared as u64)
                    .read_to_end(&mut data)
                    .map_err(|e| format!("{}: {e}", file.display()))?;
                data
            }
        }
    };
    if data.len() < declared {
        return Err(format!("holds {} bytes, {declared} declared", data.len()));
    }
    data.truncate(declared);
    Ok(data)
}

/// The file a buffer's relative `uri` names inside `folder`, refused when it
/// could lead anywhere else.
fn resolve_uri(folder: &Path, uri: &str) -> std::result::Result<PathBuf, String> {
    let refuse = |why: &str| {
        Err(format!(
            "uri '{uri}' {why}; a buffer must be a data: URI or a file name relative to the model's folder"
        ))
    };
    let decoded = percent_decode(uri)
        .ok_or_else(|| format!("uri '{uri}' is not valid percent-encoded UTF-8"))?;
    if decoded.is_empty() || decoded.contains('\0') {
        return refuse("is empty or holds a NUL");
    }
    let first = decoded.split(['/', '\\']).next().unwrap_or("");
    if first.contains(':') {
        return refuse("has a scheme or a drive");
    }
    if decoded.starts_with(['/', '\\']) {
        return refuse("is an absolute path");
    }
    let mut p = folder.to_path_buf();
    for part in decoded.split(['/', '\\']) {
        match part {
            "" | "." => {}
            ".." => return refuse("leaves the model's folder (..)"),
            name => p.push(name),
        }
    }
    let real = std::fs::canonicalize(&p).map_err(|e| format!("{}: {e}", p.display()))?;
    let home = std::fs::canonicalize(folder).map_err(|e| format!("{}: {e}", folder.display()))?;
    if !real.starts_with(&home) {
        return refuse("leads outside the model's folder (through a link)");
    }
    let meta = std::fs::metadata(&real).map_err(|e| format!("{}: {e}", real.display()))?;
    if !meta.is_file() {
        return refuse("is not a regular file");
    }
    Ok(real)
}

/// `%XX` sequences decoded; `None` for a bad sequence or bytes that are not
/// UTF-8.
fn percent_decode(s: &str) -> Option<String> {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' {
            let hex = std::str::from_utf8(b.get(i + 1..i + 3)?).ok()?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    String::from_utf8(out).ok()
}

/// The byte range of `acc`'s elements of `elem` bytes, checked against its
/// view and buffer: `(buffer, first byte, stride)`.
fn layout<'b>(
    acc: &gltf::Accessor,
    buffers: &'b [Vec<u8>],
    elem: usize,
) -> std::result::Result<(&'b [u8], usize, usize), String> {
    let what = format!("accessor {}", acc.index());
    if acc.sparse().is_some() {
        return Err(format!("{what} is sparse, which heft does not read"));
    }
    let view = acc
        .view()
        .ok_or_else(|| format!("{what} has no bufferView"))?;
    let buffer = buffers
        .get(view.buffer().index())
        .ok_or_else(|| format!("{what}: its buffer is missing"))?;
    let stride = view.stride().unwrap_or(elem);
    if stride < elem || stride % 4 != 0 && stride != elem {
        return Err(format!(
            "{what}: byteStride {stride} does not hold a {elem}-byte element"
        ));
    }
    view.offset()
        .checked_add(view.length())
        .filter(|&e| e <= buffer.len())
        .ok_or_else(|| format!("{what}: its bufferView runs past its buffer"))?;
    let count = acc.count();
    if count > 0 {
        (count - 1)
            .checked_mul(stride)
            .and_then(|v| v.checked_add(elem))
            .and_then(|v| v.checked_add(acc.offset()))
            .filter(|&v| v <= view.length())
            .ok_or_else(|| format!("{what}: {count} elements run past its bufferView"))?;
    }
    Ok((buffer, view.offset() + acc.offset(), stride))
}

/// The `POSITION` accessor's points.
fn positions(
    acc: &gltf::Accessor,
    buffers: &[Vec<u8>],
) -> std::result::Result<Vec<[f32; 3]>, String> {
    if acc.data_type() != DataType::F32 || acc.dimensions() != Dimensions::Vec3 || acc.normalized()
    {
        return Err(format!(
            "POSITION accessor {} is not FLOAT VEC3",
            acc.index()
        ));
    }
    let (buf, start, stride) = layout(acc, buffers, 12)?;
    let f = |at: usize| f32::from_le_bytes([buf[at], buf[at + 1], buf[at + 2], buf[at + 3]]);
    Ok((0..acc.count())
        .map(|i| {
            let at = start + i * stride;
            [f(at), f(at + 4), f(at + 8)]
        })
        .collect())
}

/// The indices accessor's values.
fn indices(acc: &gltf::Accessor, buffers: &[Vec<u8>]) -> std::result::Result<Vec<u32>, String> {
    let size = match acc.data_type() {
        DataType::U8 => 1,
        DataType::U16 => 2,
        DataType::U32 => 4,
        other => {
            return Err(format!(
                "indices accessor {} holds {other:?}, not unsigned integers",
                acc.index()
            ))
        }
    };
    if acc.dimensions() != Dimensions::Scalar {
        return Err(format!("indices accessor {} is not SCALAR", acc.index()));
    }
    let (buf, start, stride) = layout(acc, buffers, size)?;
    Ok((0..acc.count())
        .map(|i| {
            let at = start + i * stride;
            match size {
                1 => u32::from(buf[at]),
                2 => u32::from(u16::from_le_bytes([buf[at], buf[at + 1]])),
                _ => u32::from_le_bytes([buf[at], buf[at + 1], buf[at + 2], buf[at + 3]]),
            }
        })
        .collect())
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uris_stay_in_the_folder() {
        let dir = std::env::temp_dir().join(format!("heft-uri-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("sub")).unwrap();
        std::fs::write(dir.join("sub/a b.bin"), [0u8; 4]).unwrap();
        assert!(resolve_uri(&dir, "sub/a%20b.bin").is_ok());
        for bad in [
            "../../etc/shadow",
            "sub/../../x",
            "%2e%2e/x",
            "/etc/passwd",
            "file:///etc/passwd",
            "C:\\x",
            "sub",
            "%zz",
            "missing.bin",
        ] {
            assert!(resolve_uri(&dir, bad).is_err(), "{bad}");
        }
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn percent_decoding() {
        assert_eq!(percent_decode("a%2Fb%20c").as_deref(), Some("a/b c"));
        assert_eq!(percent_decode("%4"), None);
        assert_eq!(percent_decode("%ff"), None);
    }
}
