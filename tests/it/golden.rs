//! Golden files: every exporter's output for a small, fixed design, so a
//! change to a writer shows up as a diff. Regenerate with
//! `UPDATE_GOLDEN=1 cargo test --test it golden` and review the diff.

#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::cast_possible_truncation
)] // tests fail loudly

use heft::document::Design;
use heft::fabricate::{build_part, render};
use heft_formats::{ExportOptions, EXPORTERS};
use std::path::Path;

fn golden_dir() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/golden")
}

/// The default options with a fixed time of writing (STEP stamps it).
fn stamped() -> ExportOptions {
    ExportOptions {
        written_at_unix_s: Some(1_765_000_000),
        ..ExportOptions::default()
    }
}

#[test]
fn every_format_matches_its_golden_file() {
    let d = Design::load(&golden_dir().join("small-design.json")).unwrap();
    let part = build_part(&d);
    let names: Vec<&str> = EXPORTERS.iter().map(|e| e.name()).collect();
    let files = render(&part, &names, &stamped()).unwrap();
    assert_eq!(files.len(), 6);
    let update = std::env::var_os("UPDATE_GOLDEN").is_some();
    let mut stale = Vec::new();
    for (name, bytes) in files {
        let path = golden_dir().join(name);
        if update {
            std::fs::write(&path, &bytes).unwrap();
            continue;
        }
        let want = std::fs::read(&path).unwrap_or_else(|_| {
            panic!(
                "{} is missing: run UPDATE_GOLDEN=1 cargo test --test it golden",
                path.display()
            )
        });
        if want != bytes {
            let at = want
                .iter()
                .zip(&bytes)
                .position(|(a, b)| a != b)
                .unwrap_or(want.len().min(bytes.len()));
            stale.push(format!(
                "{name}: differs from byte {at} ({} vs {} bytes)",
                bytes.len(),
                want.len()
            ));
        }
    }
    assert!(
        stale.is_empty(),
        "outputs changed (UPDATE_GOLDEN=1 to accept):\n{}",
        stale.join("\n")
    );
}

#[test]
fn outputs_are_reproducible() {
    let d = Design::load(&golden_dir().join("small-design.json")).unwrap();
    let part = build_part(&d);
    let names: Vec<&str> = EXPORTERS.iter().map(|e| e.name()).collect();
    let a = render(&part, &names, &stamped()).unwrap();
    let b = render(&part, &names, &stamped()).unwrap();
    for ((name, x), (_, y)) in a.iter().zip(&b) {
        assert!(x == y, "{name} differs between two writes");
    }
}
