//! STL models (stl_io), binary and ASCII: the whole file is one part.
//!
//! # Units
//! none in the file; millimetres unless `--units` says otherwise.

use super::model::{check_count, MeshPart, Model3};
use crate::error::{Error, Result};
use crate::num::to_u32;
use std::path::Path;

/// Reads a binary or ASCII STL as one part named `stl`; the triangles are
/// counted (the binary header's claim, checked against the file's size, or
/// the ASCII `endfacet`s) before it is parsed.
pub(super) fn read(bytes: &[u8], path: &Path) -> Result<Model3> {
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
    } else {
        let facets = bytes
            .windows(8)
            .filter(|w| w.eq_ignore_ascii_case(b"endfacet"))
            .count();
        check_count(facets, path)?;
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
