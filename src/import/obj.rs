//! OBJ models: objects and groups are the parts, read as a stream of lines.
//!
//! Only the geometry is read: `v` (with an optional `w` that divides the
//! coordinates, or a vertex colour, ignored), `f` (a vertex index, with or
//! without `/vt` and `/vn`; negative indices count back from the last `v`;
//! polygons are fanned from their first corner into triangles), `o` and `g`
//! (a new part, named by the rest of the line, once the current one has
//! faces). Lines (`l`), points (`p`), texture coordinates, normals,
//! materials and curves are ignored, as is anything after `#`.
//!
//! The file is read twice, to count (the limits are checked before anything
//! is kept) and to parse into vectors of that exact size, a line at a time:
//! a 10 M-triangle scan's corners are held once, as the model's triangles.
//! A general-purpose OBJ crate (tobj) keeps every face's index triples as
//! an enum and hashes every corner to renumber each object's vertices,
//! several times the model's size and time at that count; it reads the same
//! models (the tests compare the two).
//!
//! # Units
//! none in the file; millimetres unless `--units` says otherwise.

use super::model::{check_count, MeshPart, Model3, MAX_TRIANGLES};
use crate::error::{Error, Result};
use crate::num::to_u32;
use std::io::BufRead;
use std::path::Path;

/// Most vertices heft takes from an OBJ.
pub const MAX_VERTICES: usize = 3 * MAX_TRIANGLES;

/// The name of the part before any `o` or `g` line, or of one whose line
/// names nothing.
const UNNAMED: &str = "unnamed_object";

/// Bytes read from the file at a time.
const READ_BUFFER_BYTES: usize = 1 << 20;

/// A line's words: what stands before any `#`, split at ASCII whitespace.
fn words(line: &[u8]) -> impl Iterator<Item = &[u8]> {
    let end = line.iter().position(|&b| b == b'#').unwrap_or(line.len());
    line[..end]
        .split(|b| b.is_ascii_whitespace())
        .filter(|w| !w.is_empty())
}

/// The triangles a face of `corners` corners fans into: a face of one or
/// two corners is one triangle with no area (counted as degenerate when the
/// model is cleaned).
fn fanned(corners: usize) -> usize {
    match corners {
        0 => 0,
        1 | 2 => 1,
        n => n - 2,
    }
}

/// The `v` lines and the triangles the `f` lines fan into, counted without
/// parsing.
fn count(source: &mut impl BufRead) -> std::io::Result<(usize, usize)> {
    let (mut vertices, mut triangles) = (0usize, 0usize);
    let mut line = Vec::new();
    loop {
        line.clear();
        if source.read_until(b'\n', &mut line)? == 0 {
            return Ok((vertices, triangles));
        }
        let mut w = words(&line);
        match w.next() {
            Some(b"v") => vertices += 1,
            Some(b"f") => triangles = triangles.saturating_add(fanned(w.count())),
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

/// Reads an OBJ held in memory: counted first so that a file over the
/// limits is refused before it is parsed.
pub(super) fn read(bytes: &[u8], path: &Path) -> Result<Model3> {
    let cannot = |e: std::io::Error| Error::bad_file(path, format!("cannot read: {e}"));
    let (vertices, triangles) = count(&mut std::io::Cursor::new(bytes)).map_err(cannot)?;
    check_counts(vertices, triangles, path)?;
    parse(
        &mut std::io::Cursor::new(bytes),
        (vertices, triangles),
        path,
    )
}

/// [`read`] of the file at `path`, read twice (to count, then to parse),
/// never held whole.
pub(super) fn read_file(path: &Path) -> Result<Model3> {
    let cannot = |e: std::io::Error| Error::bad_file(path, format!("cannot read: {e}"));
    let open = || {
        std::fs::File::open(path)
            .map(|f| std::io::BufReader::with_capacity(READ_BUFFER_BYTES, f))
            .map_err(cannot)
    };
    let (vertices, triangles) = count(&mut open()?).map_err(cannot)?;
    check_counts(vertices, triangles, path)?;
    parse(&mut open()?, (vertices, triangles), path)
}

/// The parts of an OBJ as its lines come: the current part's name and its
/// first triangle.
struct Parts {
    /// The name of the part the next faces belong to.
    name: String,
    /// Its first triangle, an index into [`Model3::triangles`].
    first: usize,
}

impl Parts {
    /// Ends the current part at the model's last triangle if it has faces;
    /// the next faces belong to `name`.
    fn start(&mut self, name: String, model: &mut Model3) {
        let end = model.triangles.len();
        let name = std::mem::replace(&mut self.name, name);
        if end > self.first {
            model
                .parts
                .push(MeshPart::new(vec![name], (self.first..end).collect()));
            self.first = end;
        }
    }
}

/// The model of the OBJ `source`, whose `counts` (its vertices and the
/// triangles its faces fan into) are known and within the limits.
fn parse(source: &mut impl BufRead, counts: (usize, usize), path: &Path) -> Result<Model3> {
    let (vertices, triangles) = counts;
    let mut model = Model3 {
        positions: Vec::with_capacity(vertices),
        triangles: Vec::with_capacity(triangles),
        ..Model3::default()
    };
    let mut parts = Parts {
        name: UNNAMED.to_owned(),
        first: 0,
    };
    let mut corners: Vec<u32> = Vec::new();
    let mut line = Vec::new();
    for number in 1usize.. {
        line.clear();
        let read = source
            .read_until(b'\n', &mut line)
            .map_err(|e| Error::bad_file(path, format!("cannot read: {e}")))?;
        if read == 0 {
            break;
        }
        let at = |message: String| Error::bad_file(path, format!("line {number}: {message}"));
        let mut w = words(&line);
        match w.next() {
            Some(b"v") => model.positions.push(vertex(w).map_err(at)?),
            Some(b"f") => {
                corners.clear();
                for word in w {
                    corners.push(corner(word, model.positions.len(), vertices).map_err(at)?);
                }
                fan(&corners, &mut model.triangles).map_err(at)?;
            }
            Some(b"o" | b"g") => {
                let name = String::from_utf8_lossy(name_of(&line)).into_owned();
                let name = if name.is_empty() {
                    UNNAMED.to_owned()
                } else {
                    name
                };
                parts.start(name, &mut model);
            }
            _ => {}
        }
    }
    parts.start(String::new(), &mut model);
    check_count(model.triangles.len(), path)?;
    Ok(model)
}

/// What follows an `o` or `g` keyword on its line, trimmed.
fn name_of(line: &[u8]) -> &[u8] {
    let end = line.iter().position(|&b| b == b'#').unwrap_or(line.len());
    let line = line[..end].trim_ascii();
    line.get(1..).unwrap_or_default().trim_ascii()
}

/// A number of a line, or what was expected of it.
fn number<T: std::str::FromStr>(word: &[u8], what: &str) -> std::result::Result<T, String> {
    std::str::from_utf8(word)
        .ok()
        .and_then(|s| s.parse().ok())
        .ok_or_else(|| format!("{what} '{}' is not a number", String::from_utf8_lossy(word)))
}

/// The position of a `v` line's words after the keyword: `x y z`, then
/// nothing, a `w` (which divides them) or a colour `r g b`.
fn vertex<'a>(mut w: impl Iterator<Item = &'a [u8]>) -> std::result::Result<[f64; 3], String> {
    let mut p = [0.0f64; 3];
    for (axis, v) in ["x", "y", "z"].into_iter().zip(&mut p) {
        let word = w
            .next()
            .ok_or_else(|| "a vertex needs three coordinates (v x y z)".to_owned())?;
        *v = number(word, axis)?;
    }
    let rest: Vec<&[u8]> = w.take(4).collect();
    match rest.len() {
        0 | 3 => {}
        1 => {
            let weight: f64 = number(rest[0], "w")?;
            if weight == 0.0 || !weight.is_finite() {
                return Err(format!(
                    "the vertex's w is {weight}, expected a finite non-zero number"
                ));
            }
            p = p.map(|v| v / weight);
        }
        n => {
            return Err(format!(
                "a vertex has 3 + {n} numbers, expected x y z, then nothing, w, or r g b"
            ))
        }
    }
    if p.iter().any(|v| !v.is_finite()) {
        return Err(format!("the vertex {p:?} is not finite"));
    }
    Ok(p)
}

/// The vertex a face's corner word (`v`, `v/vt`, `v//vn`, `v/vt/vn`)
/// refers to, as an index into the positions: `seen` vertices have been
/// read so far (a negative index counts back from them), `total` stand in
/// the file.
fn corner(word: &[u8], seen: usize, total: usize) -> std::result::Result<u32, String> {
    let mut fields = word.split(|&b| b == b'/');
    let v: i64 = number(fields.next().unwrap_or_default(), "a face's vertex index")?;
    for field in fields.take(3) {
        if !field.is_empty() {
            number::<i64>(field, "a face's texture or normal index")?;
        }
    }
    let seen = i64::try_from(seen).unwrap_or(i64::MAX);
    let total = i64::try_from(total).unwrap_or(i64::MAX);
    let index = if v < 0 { seen + v } else { v - 1 };
    if v == 0 || index < 0 || index >= total {
        return Err(format!(
            "a face refers to vertex {v}, which does not exist ({total} vertices in the file, {seen} before this line)"
        ));
    }
    Ok(to_u32(usize::try_from(index).unwrap_or(0)))
}

/// Appends the triangles a face of `corners` fans into, from its first
/// corner ([`fanned`]).
fn fan(corners: &[u32], triangles: &mut Vec<[u32; 3]>) -> std::result::Result<(), String> {
    match *corners {
        [] => return Err("a face has no vertex".to_owned()),
        [a] => triangles.push([a, a, a]),
        [a, b] => triangles.push([a, b, b]),
        [a, ref rest @ ..] => triangles.extend(rest.windows(2).map(|bc| [a, bc[0], bc[1]])),
    }
    Ok(())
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
        assert_eq!(streamed.parts.len(), 2);
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn counting_sees_vertices_and_fanned_polygons() {
        let text = b"# c\nv 0 0 0\n  v 1 0 0\nvn 0 0 1\nv 0 1 0\nv 1 1 0\nf 1 2 3 4\nf 1 2 3\nf 1 2 # line\n";
        assert_eq!(count(&mut &text[..]).unwrap(), (4, 4));
    }

    #[test]
    fn corners_take_every_index_form_and_count_back_from_the_last_vertex() {
        let text = b"v 0 0 0\nv 2 0 0 2\nv 0 1 0 0.5 0.5 0.5\nvt 0 0\nvn 0 0 1\n\
            f 1/1 2/1/1 -1//1\nv 1 1 1\nf -4 -3 -1 # a comment\n";
        let m = read(text, Path::new("i.obj")).unwrap();
        assert_eq!(m.positions[1], [1.0, 0.0, 0.0], "w divides");
        assert_eq!(m.triangles, vec![[0, 1, 2], [0, 1, 3]]);
        assert_eq!(m.parts[0].names, vec![UNNAMED.to_owned()]);
    }

    #[test]
    fn forward_references_within_the_file_are_kept() {
        let m = read(b"f 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0\n", Path::new("f.obj")).unwrap();
        assert_eq!(m.triangles, vec![[0, 1, 2]]);
    }

    #[test]
    fn a_group_without_faces_names_the_next_faces() {
        let text =
            b"v 0 0 0\nv 1 0 0\nv 0 1 0\ng empty\ng   grip  \nf 1 2 3\ng\nf 3 2 1\nl 1 2 3\n";
        let m = read(text, Path::new("g.obj")).unwrap();
        let names: Vec<_> = m.parts.iter().map(|p| p.names[0].as_str()).collect();
        assert_eq!(names, ["grip", UNNAMED]);
        assert_eq!(m.parts[1].triangles, vec![1], "a line is not a face");
    }

    #[test]
    fn each_malformed_line_is_named_with_what_was_expected() {
        let cases: [(&[u8], &str); 8] = [
            (b"v 0 0\n", "line 1: a vertex needs three coordinates"),
            (b"v 0 x 0\n", "line 1: y 'x' is not a number"),
            (b"v 0 0 0 1 2\n", "line 1: a vertex has 3 + 2 numbers"),
            (b"v 0 0 0 0\n", "line 1: the vertex's w is 0"),
            (
                b"v 0 0 nan\n",
                "line 1: the vertex [0.0, 0.0, NaN] is not finite",
            ),
            (
                b"v 0 0 0\n\nf 1 1 4\n",
                "line 3: a face refers to vertex 4, which does not exist",
            ),
            (b"v 0 0 0\nf 1 -2 1\n", "line 2: a face refers to vertex -2"),
            (
                b"v 0 0 0\nf 1/a 1 1\n",
                "line 2: a face's texture or normal index 'a'",
            ),
        ];
        for (text, expected) in cases {
            let e = read(text, Path::new("bad.obj")).unwrap_err().to_string();
            assert!(e.contains("bad.obj") && e.contains(expected), "{e}");
        }
        let e = read(b"v 0 0 0\nf 0 1 1\n", Path::new("z.obj"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("line 2: a face refers to vertex 0"), "{e}");
    }

    /// Each part's name and triangles as coordinates.
    type Parts = Vec<(String, Vec<[[f64; 3]; 3]>)>;

    /// The parts heft reads from `text`.
    fn heft_parts(text: &[u8]) -> Parts {
        let m = read(text, Path::new("t.obj")).unwrap();
        let at = |i: u32| m.positions[i as usize];
        m.parts
            .iter()
            .map(|p| {
                let tris = p
                    .triangles
                    .iter()
                    .map(|&t| m.triangles[t].map(at))
                    .collect();
                (p.names[0].clone(), tris)
            })
            .collect()
    }

    /// The parts tobj reads from `text`, polygons fanned.
    fn tobj_parts(text: &[u8]) -> Parts {
        let opts = tobj::LoadOptions {
            triangulate: true,
            single_index: true,
            ..Default::default()
        };
        let (models, _) = tobj::load_obj_buf(&mut &text[..], &opts, |_| {
            Err(tobj::LoadError::OpenFileFailed)
        })
        .unwrap();
        models
            .iter()
            .map(|m| {
                let p = &m.mesh.positions;
                let at = |i: u32| {
                    let i = i as usize * 3;
                    [p[i], p[i + 1], p[i + 2]].map(f64::from)
                };
                let tris = m
                    .mesh
                    .indices
                    .chunks(3)
                    .map(|t| [t[0], t[1], t[2]].map(at))
                    .collect();
                (m.name.clone(), tris)
            })
            .collect()
    }

    /// Whether two readings agree: names and triangles, coordinates within
    /// tobj's `f32`.
    fn agree(heft: &Parts, tobj: &Parts) -> bool {
        heft.len() == tobj.len()
            && heft.iter().zip(tobj).all(|((na, ta), (nb, tb))| {
                na == nb
                    && ta.len() == tb.len()
                    && ta
                        .iter()
                        .flatten()
                        .flatten()
                        .zip(tb.iter().flatten().flatten())
                        .all(|(a, b)| (a - b).abs() <= 1e-6 * a.abs().max(1.0))
            })
    }

    #[test]
    fn the_sword_fixture_reads_as_tobj_reads_it() {
        let text = std::fs::read("fixtures/models/sword.obj").unwrap();
        let (heft, tobj) = (heft_parts(&text), tobj_parts(&text));
        assert_eq!(heft.len(), 3);
        assert!(agree(&heft, &tobj), "{heft:?}\n{tobj:?}");
    }

    /// An OBJ of `vertices` (eighths of a millimetre, exact in `f32`), the
    /// faces given as `(group, corners)` with corners by `(vertex, form)`:
    /// a group change before a face, each corner written in one of the four
    /// index forms, positively or counted back from the last vertex.
    fn generated(vertices: &[[i16; 3]], faces: &[(u8, Vec<(usize, u8)>)]) -> Vec<u8> {
        let mut text = String::from("# generated\nvt 0 0\nvn 0 0 1\n");
        for v in vertices {
            let [x, y, z] = v.map(|c| f64::from(c) / 8.0);
            text += &format!("v {x} {y} {z}\n");
        }
        let n = vertices.len();
        let mut group = u8::MAX;
        for (g, corners) in faces {
            if *g != group {
                text += &format!("{} part{g}\n", if g % 2 == 0 { "g" } else { "o" });
                group = *g;
            }
            text += "f";
            for &(v, form) in corners {
                let v = v % n;
                let index = if form >= 4 {
                    v as i64 - n as i64
                } else {
                    v as i64 + 1
                };
                text += &match form % 4 {
                    0 => format!(" {index}"),
                    1 => format!(" {index}/1"),
                    2 => format!(" {index}//1"),
                    _ => format!(" {index}/1/1"),
                };
            }
            text += "\n";
        }
        text.into_bytes()
    }

    proptest::proptest! {
        #[test]
        fn generated_objs_read_as_tobj_reads_them(
            vertices in proptest::collection::vec(proptest::array::uniform3(-800i16..800), 3..40),
            faces in proptest::collection::vec(
                (0u8..4, proptest::collection::vec((0usize..1000, 0u8..8), 3..7)),
                1..30,
            ),
        ) {
            let text = generated(&vertices, &faces);
            let (heft, tobj) = (heft_parts(&text), tobj_parts(&text));
            proptest::prop_assert!(agree(&heft, &tobj), "{}\n{heft:?}\n{tobj:?}", String::from_utf8_lossy(&text));
        }
    }
}
