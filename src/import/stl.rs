//! STL models, binary (stl_io) and ASCII (`super::stl_ascii`): the whole
//! file is one part.
//!
//! # Units
//! none in the file; millimetres unless `--units` says otherwise.

use super::model::{check_count, MeshPart, Model3};
use crate::error::{Error, Result};
use crate::num::to_u32;
use rustc_hash::FxHashMap;
use std::io::Read;
use std::path::Path;

/// Bytes at a file's start that tell an ASCII STL from a binary one.
const SNIFF_BYTES: usize = 4096;

/// Bytes read from an ASCII file at a time.
const READ_BUFFER_BYTES: usize = 1 << 20;

/// Whether `start` (a file's first bytes) is an ASCII STL's.
fn looks_ascii(start: &[u8]) -> bool {
    start.trim_ascii_start().starts_with(b"solid")
        && start.windows(5).take(SNIFF_BYTES).any(|w| w == b"facet")
}

/// The triangles a binary STL's header claims, checked against the file's
/// `len` in bytes and the limit.
fn binary_count(header: &[u8], len: u64, path: &Path) -> Result<()> {
    if header.len() < 84 {
        return Err(Error::bad_file(
            path,
            format!("binary STL is {len} bytes, shorter than its 84-byte header"),
        ));
    }
    let n = u64::from(u32::from_le_bytes([
        header[80], header[81], header[82], header[83],
    ]));
    let want = 84 + 50 * n;
    if want != len {
        return Err(Error::bad_file(path, format!("binary STL header claims {n} triangles ({want} bytes) but the file has {len} bytes")));
    }
    check_count(usize::try_from(n).unwrap_or(usize::MAX), path)
}

/// Reads a binary or ASCII STL as one part named `stl`; a binary STL's
/// triangles are counted (its header's claim, checked against the file's
/// size) before it is parsed, an ASCII STL's as they are parsed.
pub(super) fn read(bytes: &[u8], path: &Path) -> Result<Model3> {
    if looks_ascii(bytes) {
        return super::stl_ascii::read(&mut &bytes[..], bytes.len() as u64, path);
    }
    binary_count(bytes, bytes.len() as u64, path)?;
    triangles_of(&mut std::io::Cursor::new(bytes), path)
}

/// [`read`] of the file at `path`, `len` bytes: parsed as it is read,
/// never held whole.
pub(super) fn read_file(path: &Path, len: u64) -> Result<Model3> {
    let cannot = |e: std::io::Error| Error::bad_file(path, format!("cannot read: {e}"));
    let mut file = std::fs::File::open(path).map_err(cannot)?;
    let mut start = Vec::with_capacity(SNIFF_BYTES);
    std::io::Read::by_ref(&mut file)
        .take(SNIFF_BYTES as u64)
        .read_to_end(&mut start)
        .map_err(cannot)?;
    if looks_ascii(&start) {
        std::io::Seek::rewind(&mut file).map_err(cannot)?;
        let mut source = std::io::BufReader::with_capacity(READ_BUFFER_BYTES, file);
        return super::stl_ascii::read(&mut source, len, path);
    }
    binary_count(&start, len, path)?;
    std::io::Seek::rewind(&mut file).map_err(cannot)?;
    triangles_of(&mut std::io::BufReader::new(file), path)
}

/// An STL's triangles as they are read: corners with the same coordinates
/// (bit for bit) are one position, the clean-up welds the rest
/// (`super::soup::clean`).
pub(super) struct Corners {
    /// The model so far, one part named `stl` once it is made.
    model: Model3,
    /// Each position's index, by its coordinates' bits.
    index: FxHashMap<[u32; 3], u32>,
}

impl Corners {
    /// Room for `triangles` triangles.
    pub(super) fn with_capacity(triangles: usize) -> Self {
        let mut model = Model3::default();
        model.triangles.reserve_exact(triangles);
        Self {
            model,
            index: FxHashMap::default(),
        }
    }

    /// The triangles so far.
    pub(super) fn len(&self) -> usize {
        self.model.triangles.len()
    }

    /// Adds a triangle of these corners.
    pub(super) fn push(&mut self, corners: &[[f32; 3]; 3]) {
        let positions = &mut self.model.positions;
        let triangle = corners.map(|v| {
            let next = to_u32(positions.len());
            *self.index.entry(v.map(f32::to_bits)).or_insert_with(|| {
                positions.push(v.map(f64::from));
                next
            })
        });
        self.model.triangles.push(triangle);
    }

    /// The model: every triangle one part named `stl`.
    pub(super) fn into_model(mut self) -> Model3 {
        let all = (0..self.model.triangles.len()).collect();
        self.model
            .parts
            .push(MeshPart::new(vec!["stl".into()], all));
        self.model
    }
}

/// The triangles of the binary STL `source`, counted already.
fn triangles_of<R: std::io::Read + std::io::Seek>(source: &mut R, path: &Path) -> Result<Model3> {
    let reader = stl_io::create_stl_reader(source)
        .map_err(|e| Error::bad_file(path, format!("not a valid STL: {e}")))?;
    let mut corners = Corners::with_capacity(0);
    for (k, triangle) in reader.enumerate() {
        let triangle = triangle
            .map_err(|e| Error::bad_file(path, format!("not a valid STL (facet {k}): {e}")))?;
        corners.push(&triangle.vertices.map(|v| [v[0], v[1], v[2]]));
    }
    let model = corners.into_model();
    check_count(model.triangles.len(), path)?;
    Ok(model)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two triangles sharing an edge, as binary STL bytes.
    fn binary() -> Vec<u8> {
        let tris = [
            [[0.0f32, 0.0, 0.0], [10.0, 0.0, 0.0], [0.0, 10.0, 0.0]],
            [[10.0, 0.0, 0.0], [10.0, 10.0, 0.0], [0.0, 10.0, 0.0]],
        ];
        let mut b = vec![0u8; 80];
        b.extend(2u32.to_le_bytes());
        for t in tris {
            b.extend([0u8; 12]);
            for v in t.iter().flatten() {
                b.extend(v.to_le_bytes());
            }
            b.extend([0u8; 2]);
        }
        b
    }

    #[test]
    fn a_file_read_as_it_is_parsed_is_the_bytes_read_whole() {
        let dir = std::env::temp_dir().join(format!("heft-stl-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let ascii = b"solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid s\n".to_vec();
        for (name, bytes) in [("b.stl", binary()), ("a.stl", ascii)] {
            let path = dir.join(name);
            std::fs::write(&path, &bytes).unwrap();
            let streamed = read_file(&path, bytes.len() as u64).unwrap();
            assert_eq!(streamed, read(&bytes, &path).unwrap(), "{name}");
        }
        // The shared corners are one position each.
        let m = read(&binary(), Path::new("b.stl")).unwrap();
        assert_eq!((m.positions.len(), m.triangles.len()), (4, 2));
        let short = dir.join("short.stl");
        std::fs::write(&short, [0u8; 40]).unwrap();
        let e = read_file(&short, 40).unwrap_err().to_string();
        assert!(
            e.contains("40 bytes, shorter than its 84-byte header"),
            "{e}"
        );
        std::fs::remove_dir_all(&dir).ok();
    }
}
