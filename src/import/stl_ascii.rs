//! ASCII STL, read as a stream of lines: `solid name`, then facets of
//! `facet normal nx ny nz`, `outer loop`, three `vertex x y z`, `endloop`,
//! `endfacet`, then `endsolid` (several solids one after the other are one
//! model; the keywords in any case). A facet's normal is not used: its three
//! words are required, not parsed. Coordinates are single precision, as
//! in a binary STL, and corners are merged as they come ([`Corners`]).
//!
//! stl_io reads ASCII STL too, but splits every line into owned strings:
//! at a 1 GiB file's 6.9 M facets (48 M lines) that is most of ten seconds.
//! The tests compare the two. The file is read once, its facets counted as
//! they come (a file over the limit is refused when it passes it).
//!
//! # Units
//! none in the file; millimetres unless `--units` says otherwise.

use super::model::{Model3, MAX_TRIANGLES};
use super::stl::Corners;
use crate::error::{Error, Result};
use std::io::BufRead;
use std::path::Path;

/// The bytes of the shortest facet a file may hold (one-digit numbers, one
/// space between words): a file's size over it bounds its facets.
const SMALLEST_FACET_BYTES: u64 = 100;

/// A line's words, split at ASCII whitespace.
struct Words<'a>(&'a [u8]);

impl<'a> Iterator for Words<'a> {
    type Item = &'a [u8];

    fn next(&mut self) -> Option<&'a [u8]> {
        let rest = self.0.trim_ascii_start();
        if rest.is_empty() {
            return None;
        }
        let end = rest
            .iter()
            .position(u8::is_ascii_whitespace)
            .unwrap_or(rest.len());
        let (word, after) = rest.split_at(end);
        self.0 = after;
        Some(word)
    }
}

/// What the next line of an ASCII STL must be.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Expect {
    /// `solid`, the file's (or the next solid's) first line.
    Solid,
    /// `facet normal nx ny nz`, or `endsolid`.
    Facet,
    /// `outer loop`.
    OuterLoop,
    /// The facet's `vertex x y z` of this index (0, 1 or 2).
    Vertex(usize),
    /// `endloop`.
    EndLoop,
    /// `endfacet`.
    EndFacet,
}

impl Expect {
    /// What this line must be, for a message.
    fn what(self) -> &'static str {
        match self {
            Expect::Solid => "'solid'",
            Expect::Facet => "'facet normal nx ny nz' or 'endsolid'",
            Expect::OuterLoop => "'outer loop'",
            Expect::Vertex(_) => "'vertex x y z'",
            Expect::EndLoop => "'endloop'",
            Expect::EndFacet => "'endfacet'",
        }
    }
}

/// Whether `word` is the keyword `key` (in any case).
fn is(word: Option<&[u8]>, key: &[u8]) -> bool {
    word.is_some_and(|w| w.eq_ignore_ascii_case(key))
}

/// The three numbers of `w`, the rest of a `vertex` line, or what was wrong
/// with them.
fn three<'a>(mut w: impl Iterator<Item = &'a [u8]>) -> std::result::Result<[f32; 3], String> {
    let mut v = [0.0f32; 3];
    for x in &mut v {
        let word = w.next().ok_or("expected three numbers")?;
        *x = std::str::from_utf8(word)
            .ok()
            .and_then(|s| s.parse().ok())
            .ok_or_else(|| format!("'{}' is not a number", String::from_utf8_lossy(word)))?;
    }
    match w.next() {
        Some(extra) => Err(format!(
            "expected three numbers, then '{}'",
            String::from_utf8_lossy(extra)
        )),
        None => Ok(v),
    }
}

/// The model of the ASCII STL `source`, `bytes` long: one part named
/// `stl`. The facets are counted as they come, and the file is refused as
/// soon as they pass the limit (what it holds until then is within the
/// limit's worth of memory).
pub(super) fn read(source: &mut impl BufRead, bytes: u64, path: &Path) -> Result<Model3> {
    read_at_most(source, bytes, MAX_TRIANGLES, path)
}

/// [`read`], refused past `limit` facets.
fn read_at_most(
    source: &mut impl BufRead,
    bytes: u64,
    limit: usize,
    path: &Path,
) -> Result<Model3> {
    let facets = usize::try_from(bytes / SMALLEST_FACET_BYTES).unwrap_or(usize::MAX);
    let mut corners = Corners::with_capacity(facets.min(limit));
    let (mut expect, mut facet) = (Expect::Solid, [[0.0f32; 3]; 3]);
    let mut line = Vec::new();
    let mut number = 0usize;
    loop {
        line.clear();
        number += 1;
        let read = source
            .read_until(b'\n', &mut line)
            .map_err(|e| Error::bad_file(path, format!("cannot read: {e}")))?;
        if read == 0 {
            break;
        }
        let mut w = Words(&line);
        let first = w.next();
        if first.is_none() {
            continue;
        }
        let wrong = |message: String| {
            Error::bad_file(path, format!("not a valid STL: line {number}: {message}"))
        };
        let unexpected = || {
            let got = String::from_utf8_lossy(line.trim_ascii()).into_owned();
            wrong(format!("expected {}, got '{got}'", expect.what()))
        };
        expect = match expect {
            Expect::Solid if is(first, b"solid") => Expect::Facet,
            Expect::Facet if is(first, b"endsolid") => Expect::Solid,
            Expect::Facet if is(first, b"facet") && is(w.next(), b"normal") => {
                // Three words, not parsed: the normal is not used.
                if w.count() != 3 {
                    return Err(wrong("a facet's normal: expected three numbers".to_owned()));
                }
                Expect::OuterLoop
            }
            Expect::OuterLoop if is(first, b"outer") && is(w.next(), b"loop") => Expect::Vertex(0),
            Expect::Vertex(k) if is(first, b"vertex") => {
                let v = three(w).map_err(|m| wrong(format!("a vertex: {m}")))?;
                if v.iter().any(|x| !x.is_finite()) {
                    return Err(wrong(format!("the vertex {v:?} is not finite")));
                }
                facet[k] = v;
                if k == 2 {
                    Expect::EndLoop
                } else {
                    Expect::Vertex(k + 1)
                }
            }
            Expect::EndLoop if is(first, b"endloop") => Expect::EndFacet,
            Expect::EndFacet if is(first, b"endfacet") => {
                corners.push(&facet);
                if corners.len() > limit {
                    return Err(Error::bad_file(
                        path,
                        format!("more than the {limit} triangles heft takes (at line {number})"),
                    ));
                }
                Expect::Facet
            }
            _ => return Err(unexpected()),
        };
    }
    if !matches!(expect, Expect::Solid | Expect::Facet) {
        return Err(Error::bad_file(
            path,
            format!(
                "not a valid STL: the file ends inside a facet (expected {})",
                expect.what()
            ),
        ));
    }
    Ok(corners.into_model())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// heft's reading of `text`.
    fn heft(text: &[u8]) -> Result<Model3> {
        read(&mut &text[..], text.len() as u64, Path::new("a.stl"))
    }

    /// Each triangle's corners as stl_io reads `text`.
    fn stl_io_corners(text: &[u8]) -> Vec<[[f32; 3]; 3]> {
        let mut cursor = std::io::Cursor::new(text);
        stl_io::create_stl_reader(&mut cursor)
            .unwrap()
            .map(|t| t.unwrap().vertices.map(|v| [v[0], v[1], v[2]]))
            .collect()
    }

    /// Each triangle's corners as heft reads `text`.
    fn heft_corners(text: &[u8]) -> Vec<[[f32; 3]; 3]> {
        let m = heft(text).unwrap();
        #[expect(clippy::cast_possible_truncation, reason = "read from f32")]
        let at = |i: u32| m.positions[i as usize].map(|x| x as f32);
        m.triangles.iter().map(|t| t.map(at)).collect()
    }

    /// An ASCII STL of `facets`, written with the given indentation and
    /// number format.
    fn written(facets: &[[[f32; 3]; 3]], indent: &str, exponent: bool) -> Vec<u8> {
        let mut s = String::from("solid test\n");
        let num = |x: f32| {
            if exponent {
                format!("{x:e}")
            } else {
                format!("{x}")
            }
        };
        for f in facets {
            s += &format!("{indent}facet normal 0 0 1\n{indent}{indent}outer loop\n");
            for v in f {
                s += &format!(
                    "{indent}{indent}{indent}vertex {} {} {}\n",
                    num(v[0]),
                    num(v[1]),
                    num(v[2])
                );
            }
            s += &format!("{indent}{indent}endloop\n{indent}endfacet\n");
        }
        s += "endsolid test\n";
        s.into_bytes()
    }

    proptest::proptest! {
        #[test]
        fn generated_ascii_stls_read_as_stl_io_reads_them(
            facets in proptest::collection::vec(
                proptest::array::uniform3(proptest::array::uniform3(-1.0e4f32..1.0e4)),
                1..40,
            ),
            tabs in proptest::bool::ANY,
            exponent in proptest::bool::ANY,
        ) {
            let text = written(&facets, if tabs { "\t" } else { "  " }, exponent);
            proptest::prop_assert_eq!(heft_corners(&text), stl_io_corners(&text));
        }
    }

    #[test]
    fn shared_corners_are_one_position_and_solids_follow_each_other() {
        let one = written(
            &[[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]],
            " ",
            false,
        );
        let two = written(
            &[[[1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]]],
            " ",
            false,
        );
        let text = [one, two].concat();
        let m = heft(&text).unwrap();
        assert_eq!((m.positions.len(), m.triangles.len()), (4, 2));
        let upper = String::from_utf8(written(
            &[[[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]],
            "",
            false,
        ))
        .unwrap()
        .to_uppercase();
        assert_eq!(heft(upper.as_bytes()).unwrap().triangles.len(), 1);
    }

    #[test]
    fn each_malformed_line_is_named_with_what_was_expected() {
        let good = String::from_utf8(written(
            &[[[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]],
            "",
            false,
        ))
        .unwrap();
        let cases = [
            (
                good.replace("outer loop", "outer"),
                "line 3: expected 'outer loop', got 'outer'",
            ),
            (
                good.replace("vertex 1 0 0", "vertex 1 x 0"),
                "line 5: a vertex: 'x' is not a number",
            ),
            (
                good.replace("vertex 1 0 0", "vertex 1 0"),
                "line 5: a vertex: expected three numbers",
            ),
            (
                good.replace("vertex 1 0 0", "vertex 1 0 0 0"),
                "line 5: a vertex: expected three numbers, then '0'",
            ),
            (
                good.replace("vertex 1 0 0", "vertex 1 inf 0"),
                "line 5: the vertex [1.0, inf, 0.0] is not finite",
            ),
            (
                good.replace("normal 0 0 1", "normal 0 0"),
                "line 2: a facet's normal: expected three numbers",
            ),
            (
                good.replace("endloop", "endfacet"),
                "line 7: expected 'endloop', got 'endfacet'",
            ),
            (
                good.replace("solid test\n", ""),
                "line 1: expected 'solid', got 'facet normal 0 0 1'",
            ),
            (
                good.replace("endloop\nendfacet\nendsolid test\n", ""),
                "the file ends inside a facet (expected 'endloop')",
            ),
        ];
        for (text, expected) in cases {
            let e = heft(text.as_bytes()).unwrap_err().to_string();
            assert!(e.contains("a.stl") && e.contains(expected), "{e}");
        }
    }

    #[test]
    fn a_file_is_refused_as_its_facets_pass_the_limit() {
        let facet = [[0.0f32; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
        let text = written(&[facet; 4], "", false);
        let read =
            |limit| read_at_most(&mut &text[..], text.len() as u64, limit, Path::new("b.stl"));
        assert_eq!(read(4).unwrap().triangles.len(), 4);
        let e = read(3).unwrap_err().to_string();
        assert!(
            e.contains("b.stl: more than the 3 triangles heft takes (at line 29)"),
            "{e}"
        );
    }
}
