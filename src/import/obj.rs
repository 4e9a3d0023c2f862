//! OBJ models (tobj): objects and groups are the parts.
//!
//! # Units
//! none in the file; millimetres unless `--units` says otherwise.

use super::model::{check_count, MeshPart, Model3, MAX_TRIANGLES};
use crate::error::{Error, Result};
use crate::num::to_u32;
use std::path::Path;

/// Most vertices heft takes from an OBJ.
pub const MAX_VERTICES: usize = 3 * MAX_TRIANGLES;

/// The `v` lines and the triangles the `f` lines fan into, counted without
/// parsing.
fn count(bytes: &[u8]) -> (usize, usize) {
    let (mut vertices, mut triangles) = (0usize, 0usize);
    for line in bytes.split(|&b| b == b'\n') {
        let line = line.trim_ascii_start();
        match line {
            [b'v', b' ' | b'\t', ..] => vertices += 1,
            [b'f', b' ' | b'\t', rest @ ..] => {
                let corners = rest
                    .split(|b| b.is_ascii_whitespace())
                    .filter(|w| !w.is_empty())
                    .count();
                triangles = triangles.saturating_add(corners.saturating_sub(2));
            }
            _ => {}
        }
    }
    (vertices, triangles)
}

/// Reads an OBJ: every object or group a part, polygons fanned into
/// triangles by tobj; counted first so that a file over the limits is
/// refused before it is parsed.
pub(super) fn read(bytes: &[u8], path: &Path) -> Result<Model3> {
    let (vertices, triangles) = count(bytes);
    check_count(triangles, path)?;
    if vertices > MAX_VERTICES {
        return Err(Error::bad_file(
            path,
            format!("{vertices} vertices, more than the {MAX_VERTICES} heft takes"),
        ));
    }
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
        out.parts.push(MeshPart::new(
            vec![m.name.clone()],
            (first..out.triangles.len()).collect(),
        ));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn regression_an_obj_over_the_triangle_limit_is_refused_before_parsing() {
        // One polygon fanning into MAX_TRIANGLES + 1 triangles (20 MB of
        // text; parsed, it would take gigabytes).
        let mut text = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf".to_vec();
        for _ in 0..MAX_TRIANGLES + 3 {
            text.extend_from_slice(b" 1");
        }
        text.push(b'\n');
        let e = read(&text, Path::new("big.obj")).unwrap_err().to_string();
        assert!(e.contains("big.obj") && e.contains("more than the"), "{e}");
    }

    #[test]
    fn counting_sees_vertices_and_fanned_polygons() {
        let text = b"# c\nv 0 0 0\n  v 1 0 0\nvn 0 0 1\nv 0 1 0\nv 1 1 0\nf 1 2 3 4\nf 1 2 3\n";
        assert_eq!(count(text), (4, 3));
    }
}
