//! Built-in targets: the paper's Figure 10 objects (a sword, a tennis racket,
//! a guitar held by its neck), its five user-study shapes (Table 2) and two
//! asymmetric objects (an axe, a hammer: designed with symmetry none), each
//! an outline with its handle in the handle frame (`templates/targets/`).

use crate::error::{Error, Result};
use crate::outline::{Outline, Symmetry, BUILTIN_OUTLINES};
use std::path::Path;

/// Built-in targets: `(name, JSON)`.
pub const BUILTIN_TARGETS: &[(&str, &str)] = &[
    ("sword", include_str!("../../templates/targets/sword.json")),
    (
        "racket",
        include_str!("../../templates/targets/racket.json"),
    ),
    (
        "guitar",
        include_str!("../../templates/targets/guitar.json"),
    ),
    (
        "test-640x180",
        include_str!("../../templates/targets/test-640x180.json"),
    ),
    (
        "test-480x380",
        include_str!("../../templates/targets/test-480x380.json"),
    ),
    (
        "test-480x180",
        include_str!("../../templates/targets/test-480x180.json"),
    ),
    (
        "test-320x380",
        include_str!("../../templates/targets/test-320x380.json"),
    ),
    (
        "test-320x180",
        include_str!("../../templates/targets/test-320x180.json"),
    ),
    ("axe", include_str!("../../templates/targets/axe.json")),
    (
        "hammer",
        include_str!("../../templates/targets/hammer.json"),
    ),
];

/// A built-in target by name, for a mirror-symmetric design.
pub fn target(name: &str) -> Result<Outline> {
    target_for(name, Symmetry::Mirror)
}

/// A built-in target by name, for a design of `symmetry`: an asymmetric
/// target (the axe, the hammer) only for [`Symmetry::None`].
pub fn target_for(name: &str, symmetry: Symmetry) -> Result<Outline> {
    let (_, json) = BUILTIN_TARGETS
        .iter()
        .find(|(n, _)| *n == name)
        .ok_or_else(|| Error::UnknownName {
            kind: "template",
            name: name.into(),
            known: BUILTIN_TARGETS
                .iter()
                .map(|(n, _)| *n)
                .collect::<Vec<_>>()
                .join(", "),
        })?;
    Outline::from_json_for(json, Path::new(name), None, symmetry)
}

/// A built-in template in the listing.
#[derive(Debug, Clone, PartialEq)]
pub struct TemplateInfo {
    /// `target` or `outline`.
    pub kind: &'static str,
    /// Its name.
    pub name: &'static str,
    /// Length from the handle centre, mm.
    pub length_mm: f64,
    /// Full width, mm.
    pub width_mm: f64,
    /// The handle, `W x L` mm.
    pub handle: String,
    /// Description.
    pub description: String,
}

/// Every built-in target and outline.
pub fn listing() -> Result<Vec<TemplateInfo>> {
    let mut out = Vec::new();
    for (kind, list) in [("target", BUILTIN_TARGETS), ("outline", BUILTIN_OUTLINES)] {
        for (name, json) in list {
            let o = Outline::from_json_for(json, Path::new(name), None, Symmetry::None)?;
            let b = o.bbox();
            let description = serde_json::from_str::<serde_json::Value>(json)
                .ok()
                .and_then(|v| v["description"].as_str().map(String::from))
                .unwrap_or_default();
            out.push(TemplateInfo {
                kind,
                name,
                length_mm: b[3],
                width_mm: b[2] - b[0],
                handle: format!("{} x {}", o.handle.width_mm, o.handle.length_mm),
                description,
            });
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_template_loads_with_its_documented_size() {
        for (name, _) in BUILTIN_TARGETS {
            target_for(name, Symmetry::None).unwrap();
        }
        // The asymmetric ones need symmetry none, and say so.
        for name in ["axe", "hammer"] {
            let e = target(name).unwrap_err().to_string();
            assert!(e.contains("symmetry none"), "{e}");
        }
        for (name, l, w) in [
            ("test-640x180", 640.0, 180.0),
            ("test-320x380", 320.0, 380.0),
            ("sword", 840.0, 180.0),
            ("guitar", 625.0, 370.0),
            ("axe", 640.0, 185.0),
            ("hammer", 350.0, 140.0),
        ] {
            let b = target_for(name, Symmetry::None).unwrap().bbox();
            assert!(
                (b[3] - l).abs() < 0.5 && (b[2] - b[0] - w).abs() < 0.5,
                "{name}: {b:?}"
            );
        }
        // The guitar's head lies beyond the handle's far end.
        assert!(target("guitar").unwrap().bbox()[1] < -300.0);
        assert_eq!(
            listing().unwrap().len(),
            BUILTIN_TARGETS.len() + BUILTIN_OUTLINES.len()
        );
    }
}
