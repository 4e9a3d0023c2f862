//! The fabrication layer: a [`Design`] becomes a neutral [`Part`]
//! (heft-formats), is checked for manufacturability ([`checks`]) and written
//! in the formats the user asks for.

pub mod checks;
pub mod structure;

use crate::document::Design;
use crate::error::{Error, Field, Result};
use heft_formats::{ExportOptions, Part, EXPORTERS};

/// Names of every format, in the order they are written.
pub(crate) fn format_names() -> Vec<&'static str> {
    EXPORTERS.iter().map(|e| e.name()).collect()
}

/// Parses a comma-separated list of formats (`all` for every one).
pub fn parse_formats(list: &str) -> Result<Vec<&'static str>> {
    let mut out = Vec::new();
    for name in list.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        if name == "all" {
            return Ok(format_names());
        }
        let e = heft_formats::exporter(name).ok_or_else(|| Error::UnknownName {
            kind: "format",
            name: name.into(),
            known: format_names().join(", "),
        })?;
        if !out.contains(&e.name()) {
            out.push(e.name());
        }
    }
    if out.is_empty() {
        return Err(Error::invalid(
            Field::Formats,
            "no format given; expected e.g. dxf,svg,stl,3mf,pdf",
        ));
    }
    Ok(out)
}

/// Builds the part of a design ([`Design::part`]: derived from its cells).
pub fn build_part(d: &Design) -> Part {
    d.part()
}

/// Renders the part in each format: `(file name, bytes)`. Nothing is written.
pub fn render(
    part: &Part,
    formats: &[&str],
    options: &ExportOptions,
) -> Result<Vec<(&'static str, Vec<u8>)>> {
    formats
        .iter()
        .map(|name| render_one(part, name, options))
        .collect()
}

/// Renders the part in format `name`: `(file name, bytes)`.
pub fn render_one(
    part: &Part,
    name: &str,
    options: &ExportOptions,
) -> Result<(&'static str, Vec<u8>)> {
    let e = heft_formats::exporter(name)
        .ok_or_else(|| Error::Internal(format!("format {name} vanished")))?;
    let mut buf = Vec::new();
    e.write(part, options, &mut buf).map_err(|err| match err {
        heft_formats::FormatError::InvalidPart(m) => Error::invalid(Field::Kerf, m),
        other => Error::Internal(format!("{name}: {other}")),
    })?;
    Ok((e.file_name(), buf))
}

/// The formats by how long they take to render, longest first, so that
/// two threads taking them from a [`Queue`] end close together: on the
/// paper frame at 300 × 160 mm (`heft-bench design --formats
/// dxf,svg,stl,3mf,pdf,step`, medians of 7 runs) STEP 14.8 ms, 3MF 7.7,
/// PDF 5.1, DXF 2.6, STL 1.8 and SVG 0.7 ms. A format not listed comes
/// last.
pub const RENDER_ORDER: &[&str] = &["step", "3mf", "pdf", "dxf", "stl", "svg"];

/// The formats still to render, taken one at a time by whichever thread
/// is free ([`Queue::take_all`]), the longest first ([`RENDER_ORDER`]),
/// so that a thread that finishes other work first joins in on what is
/// left.
pub struct Queue<'a> {
    part: &'a Part,
    formats: &'a [&'a str],
    options: &'a ExportOptions,
    /// The places in `formats` in the order they are taken.
    order: Vec<usize>,
    next: std::sync::atomic::AtomicUsize,
}

/// A format's place in the queue and its rendering.
pub type Rendered = (usize, Result<(&'static str, Vec<u8>)>);

impl<'a> Queue<'a> {
    /// The queue of `formats` of `part`.
    pub fn new(part: &'a Part, formats: &'a [&'a str], options: &'a ExportOptions) -> Self {
        let rank = |name: &str| {
            RENDER_ORDER
                .iter()
                .position(|n| *n == name)
                .unwrap_or(RENDER_ORDER.len())
        };
        let mut order: Vec<usize> = (0..formats.len()).collect();
        order.sort_by_key(|&i| rank(formats[i]));
        Self {
            part,
            formats,
            options,
            order,
            next: std::sync::atomic::AtomicUsize::new(0),
        }
    }

    /// Renders formats from the queue until it is empty: each with its
    /// place in the queue.
    pub fn take_all(&self) -> Vec<Rendered> {
        let mut out = Vec::new();
        loop {
            let taken = self.next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            let Some(&i) = self.order.get(taken) else {
                return out;
            };
            out.push((i, render_one(self.part, self.formats[i], self.options)));
        }
    }

    /// The renderings of every format, in the queue's order, from the
    /// threads' `parts` (the first error in that order if any failed).
    pub fn gather(
        &self,
        parts: impl IntoIterator<Item = Vec<Rendered>>,
    ) -> Result<Vec<(&'static str, Vec<u8>)>> {
        let mut all: Vec<Rendered> = parts.into_iter().flatten().collect();
        all.sort_by_key(|(i, _)| *i);
        if all.len() != self.formats.len() {
            return Err(Error::Internal(format!(
                "{} of {} formats rendered",
                all.len(),
                self.formats.len()
            )));
        }
        all.into_iter().map(|(_, r)| r).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A plain rectangular plate held over its handle.
    fn plate() -> Part {
        crate::structure::mesh::test_part(
            vec![[-40.0, -20.0], [40.0, -20.0], [40.0, 100.0], [-40.0, 100.0]],
            [-10.0, -20.0, 10.0, 20.0],
        )
    }

    #[test]
    fn a_queue_taken_by_two_threads_renders_each_format_once_in_order() {
        let part = plate();
        let formats = ["dxf", "svg", "stl", "3mf", "pdf"];
        let options = ExportOptions::default();
        let queue = Queue::new(&part, &formats, &options);
        let (a, b) = std::thread::scope(|s| {
            let other = s.spawn(|| queue.take_all());
            let mine = queue.take_all();
            (mine, other.join().unwrap())
        });
        let got = queue.gather([a, b]).unwrap();
        let want = render(&part, &formats, &options).unwrap();
        assert_eq!(got.len(), want.len());
        for ((n, bytes), (m, expected)) in got.iter().zip(&want) {
            assert_eq!(n, m);
            // The PDF carries no clock, the 3MF a fixed one: the same bytes.
            assert_eq!(bytes, expected, "{n}");
        }
        // A missing rendering is an internal error, not a short list.
        assert!(queue.gather([Vec::new()]).is_err());
    }

    #[test]
    fn a_queue_hands_out_the_longest_format_first() {
        let part = plate();
        let formats = ["svg", "dxf", "3mf", "stl", "pdf"];
        let options = ExportOptions::default();
        let queue = Queue::new(&part, &formats, &options);
        let taken: Vec<&str> = queue.order.iter().map(|&i| formats[i]).collect();
        assert_eq!(taken, ["3mf", "pdf", "dxf", "stl", "svg"]);
        // One thread takes them all, longest first; gathered in the asked order.
        let one = queue.take_all();
        assert_eq!(
            one.iter().map(|(i, _)| formats[*i]).collect::<Vec<_>>(),
            taken
        );
        let names: Vec<&str> = queue
            .gather([one])
            .unwrap()
            .into_iter()
            .map(|(n, _)| n)
            .collect();
        assert_eq!(
            names,
            [
                "controller.svg",
                "controller.dxf",
                "controller.3mf",
                "controller.stl",
                "assembly.pdf"
            ]
        );
    }
}
