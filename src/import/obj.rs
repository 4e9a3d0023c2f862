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
fn count(source: &mut impl std::io::BufRead) -> std::io::Result<(usize, usize)> {
    let (mut vertices, mut triangles) = (0usize, 0usize);
    let mut line = Vec::new();
    loop {
        line.clear();
        if source.read_until(b'\n', &mut line)? == 0 {
            return Ok((vertices, triangles));
        }
        match line.trim_ascii_start() {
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
}

/// Refuses counts over the limits.
fn check_counts(vertices: usize, triangles: usize, path: &Path) -> Result<()> {
    check_count(triangles, path)?;
    if vertices > MAX_VERTICES {
        return Err(Error::bad_file(
            path,
            format!("{vertices} vertices, more than the {MAX_VERTICES} heft takes"),
        ));
    }
    Ok(())
}

/// Reads an OBJ: every object or group a part, polygons fanned into
/// triangles by tobj; counted first so that a file over the limits is
/// refused before it is parsed.
pub(super) fn read(bytes: &[u8], path: &Path) -> Result<Model3> {
    let cannot = |e: std::io::Error| Error::bad_file(path, format!("cannot read: {e}"));
    let (vertices, triangles) = count(&mut std::io::Cursor::new(bytes)).map_err(cannot)?;
    check_counts(vertices, triangles, path)?;
    parse(&mut std::io::Cursor::new(bytes), path)
}

/// [`read`] of the file at `path`, read twice (to count, then to parse),
/// never held whole.
pub(super) fn read_file(path: &Path) -> Result<Model3> {
    let cannot = |e: std::io::Error| Error::bad_file(path, format!("cannot read: {e}"));
    let open = || {
        std::fs::File::open(path)
            .map(std::io::BufReader::new)
            .map_err(cannot)
    };
    let (vertices, triangles) = count(&mut open()?).map_err(cannot)?;
    check_counts(vertices, triangles, path)?;
    parse(&mut open()?, path)
}

/// The model of the OBJ `source`, counted already.
fn parse(source: &mut impl std::io::BufRead, path: &Path) -> Result<Model3> {
    let opts = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ..Default::default()
    };
    let (models, _) = tobj::load_obj_buf(source, &opts, |_| Err(tobj::LoadError::OpenFileFailed))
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
    fn a_file_read_twice_is_the_bytes_read_whole() {
        let dir = std::env::temp_dir().join(format!("heft-obj-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let text =
            b"o a\r\nv 0 0 0\r\nv 1 0 0\r\nv 0 1 0\r\nv 1 1 0\r\nf 1 2 4 3\r\ng b\r\nf 1 2 3";
        let path = dir.join("q.obj");
        std::fs::write(&path, text).unwrap();
        let streamed = read_file(&path).unwrap();
        assert_eq!(streamed, read(text, &path).unwrap());
        assert_eq!(streamed.triangles.len(), 3);
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn counting_sees_vertices_and_fanned_polygons() {
        let text = b"# c\nv 0 0 0\n  v 1 0 0\nvn 0 0 1\nv 0 1 0\nv 1 1 0\nf 1 2 3 4\nf 1 2 3\n";
        assert_eq!(count(&mut &text[..]).unwrap(), (4, 3));
    }
}
