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
    // The triangles as they come, three corners each: the clean-up welds
    // them (`super::soup::clean`), faster than stl_io's exact indexing.
    let mut cursor = std::io::Cursor::new(bytes);
    let reader = stl_io::create_stl_reader(&mut cursor)
        .map_err(|e| Error::bad_file(path, format!("not a valid STL: {e}")))?;
    let mut out = Model3::default();
    for (k, triangle) in reader.enumerate() {
        let triangle = triangle
            .map_err(|e| Error::bad_file(path, format!("not a valid STL (facet {k}): {e}")))?;
        let first = to_u32(out.positions.len());
        out.positions.extend(
            triangle
                .vertices
                .map(|v| [0, 1, 2].map(|i| f64::from(v[i]))),
        );
        out.triangles.push([first, first + 1, first + 2]);
    }
    check_count(out.triangles.len(), path)?;
    out.parts.push(MeshPart {
        names: vec!["stl".into()],
        triangles: (0..out.triangles.len()).collect(),
    });
    Ok(out)
}
