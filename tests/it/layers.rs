//! The layering rule of ARCHITECTURE.md, checked on the source: every module
//! of the library uses only itself and the layers below it (`crate::X` paths
//! outside comments), the library never names the binary's command line,
//! and no stage of the design core imports another stage except the
//! refinement, which re-solves the carving.

#![allow(clippy::unwrap_used, clippy::expect_used)] // tests fail loudly

use std::path::{Path, PathBuf};

/// The library's top-level modules, bottom layer first; modules in one row
/// do not use each other.
const LAYERS: &[&[&str]] = &[
    &["error", "Error", "Field", "Result", "num"],
    &["io", "parse", "rng", "sparse", "limits"],
    &["geometry"],
    &["material", "printer"],
    &["mass", "structure"],
    &["outline"],
    &["document"],
    &["perception"],
    &["import"],
    &["deform"],
    &["design"],
    &["assemble"],
    &["fabricate"],
    &["preview", "report", "kit", "plot"],
    &["app"],
    &["study"],
    &["serve"],
];

fn layer_of(module: &str) -> Option<usize> {
    LAYERS.iter().position(|row| row.contains(&module))
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The source without comments (line comments and doc comments).
fn code(text: &str) -> String {
    text.lines()
        .map(|l| match l.find("//") {
            Some(i) => &l[..i],
            None => l,
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// Every `prefix::name` in `code`.
fn paths<'a>(code: &'a str, prefix: &str) -> Vec<&'a str> {
    let mut out = Vec::new();
    let mut rest = code;
    while let Some(i) = rest.find(prefix) {
        let before = rest[..i].chars().last();
        rest = &rest[i + prefix.len()..];
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
            continue;
        }
        let end = rest
            .find(|c: char| !(c.is_alphanumeric() || c == '_'))
            .unwrap_or(rest.len());
        out.push(&rest[..end]);
    }
    out
}

fn library_files() -> Vec<(String, PathBuf)> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    files
        .into_iter()
        .filter_map(|p| {
            let rel = p.strip_prefix(&src).unwrap().to_string_lossy().into_owned();
            if rel == "main.rs"
                || rel == "lib.rs"
                || rel.starts_with("cli/")
                || rel.starts_with("bin/")
            {
                return None;
            }
            let top = rel
                .split('/')
                .next()
                .unwrap()
                .trim_end_matches(".rs")
                .to_string();
            Some((top, p))
        })
        .collect()
}

/// The violations of the rule in the library's files.
fn violations(files: &[(String, PathBuf)]) -> Vec<String> {
    let mut bad = Vec::new();
    for (top, path) in files {
        let own = layer_of(top).unwrap_or_else(|| panic!("module {top} has no layer in LAYERS"));
        let text = code(&std::fs::read_to_string(path).unwrap());
        for used in paths(&text, "crate::") {
            if used == top {
                continue;
            }
            match layer_of(used) {
                Some(l) if l < own => {}
                _ => bad.push(format!(
                    "{}: {top} (layer {own}) uses crate::{used}",
                    path.display()
                )),
            }
        }
        if !paths(&text, "crate::").is_empty() && text.contains("crate::cli") {
            bad.push(format!(
                "{}: the library names the binary's cli",
                path.display()
            ));
        }
    }
    bad
}

#[test]
fn every_layer_uses_only_the_layers_below_it() {
    let files = library_files();
    assert!(files.len() > 50, "found only {} files", files.len());
    let bad = violations(&files);
    assert!(bad.is_empty(), "layering violations:\n{}", bad.join("\n"));
}

#[test]
fn the_checker_finds_an_upward_use() {
    let dir = std::env::temp_dir().join(format!("heft-layers-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let upward = dir.join("mass.rs");
    std::fs::write(&upward, "use crate::design::grid::Grid; // an upward use\n").unwrap();
    let commented = dir.join("geometry.rs");
    std::fs::write(&commented, "// crate::app is only named in a comment\n").unwrap();
    let bad = violations(&[
        ("mass".into(), upward.clone()),
        ("geometry".into(), commented),
    ]);
    assert_eq!(bad.len(), 1, "{bad:?}");
    assert!(bad[0].contains("uses crate::design"), "{bad:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_document_type_that_names_the_optimizer_fails_the_rule() {
    let dir = std::env::temp_dir().join(format!("heft-layers-doc-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let leaky = dir.join("records.rs");
    std::fs::write(
        &leaky,
        "pub struct Run { pub options: crate::design::DesignOptions }\n",
    )
    .unwrap();
    let fitted = dir.join("controller.rs");
    std::fs::write(&fitted, "pub fn m(x: crate::perception::Model) {}\n").unwrap();
    let bad = violations(&[("document".into(), leaky), ("document".into(), fitted)]);
    assert_eq!(bad.len(), 2, "{bad:?}");
    assert!(bad[0].contains("uses crate::design"), "{bad:?}");
    assert!(bad[1].contains("uses crate::perception"), "{bad:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The `[dependencies]` of a Cargo manifest: the names before `=`.
fn dependencies(manifest: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut inside = false;
    for line in manifest.lines() {
        let line = line.trim();
        if line.starts_with('[') {
            inside = line == "[dependencies]";
            continue;
        }
        if inside && !line.starts_with('#') {
            if let Some((name, _)) = line.split_once('=') {
                out.push(name.trim().to_string());
            }
        }
    }
    out
}

#[test]
fn the_formats_crate_uses_nothing_of_heft() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let manifest = std::fs::read_to_string(root.join("formats/Cargo.toml")).unwrap();
    let deps = dependencies(&manifest);
    assert!(deps.iter().any(|d| d == "printpdf"), "{deps:?}");
    assert!(
        !deps.iter().any(|d| d.starts_with("heft")),
        "heft-formats depends on {deps:?}"
    );
    let mut files = Vec::new();
    rust_files(&root.join("formats/src"), &mut files);
    assert!(files.len() > 10, "found only {} files", files.len());
    for f in files {
        let text = code(&std::fs::read_to_string(&f).unwrap());
        assert!(
            paths(&text, "heft::").is_empty(),
            "{} names heft",
            f.display()
        );
    }
    // The heft crate depends on it, and nothing else of the workspace.
    let heft = dependencies(&std::fs::read_to_string(root.join("Cargo.toml")).unwrap());
    let workspace: Vec<&String> = heft.iter().filter(|d| d.starts_with("heft")).collect();
    assert_eq!(workspace, ["heft-formats"], "{heft:?}");
}

#[test]
fn stages_import_no_other_stage_but_refine_the_carving() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("src/design/stages");
    let stages = ["placement", "carving", "refine", "reach"];
    for s in stages {
        let text = code(&std::fs::read_to_string(dir.join(format!("{s}.rs"))).unwrap());
        for other in stages.iter().filter(|&&o| o != s) {
            let uses = text.contains(&format!("super::{other}"))
                || text.contains(&format!("stages::{other}"));
            let allowed = s == "refine" && *other == "carving";
            assert!(!uses || allowed, "stage {s} imports stage {other}");
        }
    }
    // The problem every stage shares imports no stage.
    let problem = code(&std::fs::read_to_string(dir.parent().unwrap().join("problem.rs")).unwrap());
    assert!(!problem.contains("stages::"), "problem.rs imports a stage");
}

/// The string literals of `text`'s code before its tests that name a
/// command-line flag (`--word`).
fn flags_in_messages(text: &str) -> Vec<String> {
    let code = code(text);
    let code = code.split("#[cfg(test)]").next().unwrap_or("");
    let mut found = Vec::new();
    for (i, literal) in code.split('"').enumerate() {
        // Odd pieces are inside quotes.
        if i % 2 == 1 {
            let b = literal.as_bytes();
            let named = (0..b.len().saturating_sub(2)).any(|k| {
                b[k] == b'-'
                    && b[k + 1] == b'-'
                    && b[k + 2].is_ascii_lowercase()
                    && (k == 0 || !b[k - 1].is_ascii_alphanumeric())
            });
            // Instructions for the command line (`heft fit ... --compare`)
            // name its flags on purpose; messages do not.
            if named && !literal.contains("`heft ") {
                found.push(literal.to_string());
            }
        }
    }
    found
}

/// The library names values by [`heft::Field`]; only the front ends spell
/// them as flags, so no message the server sends names a flag.
#[test]
fn library_messages_name_no_flag() {
    let mut bad = Vec::new();
    for (_, path) in library_files() {
        for literal in flags_in_messages(&std::fs::read_to_string(&path).unwrap()) {
            bad.push(format!("{}: \"{literal}\"", path.display()));
        }
    }
    assert!(
        bad.is_empty(),
        "flags in library messages:\n{}",
        bad.join("\n")
    );
}

#[test]
fn the_flag_finder_finds_a_flag() {
    let text = "fn f() { e(\"raise --max-mass\"); g(\"a - b\", \"x--y\"); }\n// \"--bound\"\n";
    assert_eq!(
        flags_in_messages(text),
        vec!["raise --max-mass".to_string()]
    );
}

/// Most lines of a source file of the library or of heft-formats.
const MAX_FILE_LINES: usize = 700;
/// Most lines of a function there, its signature and closing brace included.
const MAX_FUNCTION_LINES: usize = 100;

/// The functions of rustfmt-formatted `text` longer than `max` lines, by
/// name: from a line that opens `fn` to the first line at its indentation
/// that closes it.
fn long_functions(text: &str, max: usize) -> Vec<(String, usize)> {
    let lines: Vec<&str> = text.lines().collect();
    let mut out = Vec::new();
    for (i, line) in lines.iter().enumerate() {
        let body = line.trim_start();
        let indent = line.len() - body.len();
        let signature = body
            .trim_start_matches("pub(crate) ")
            .trim_start_matches("pub(super) ")
            .trim_start_matches("pub ")
            .trim_start_matches("const ");
        let Some(rest) = signature.strip_prefix("fn ") else {
            continue;
        };
        if line.trim_end().ends_with(';') || line.trim_end().ends_with('}') {
            continue;
        }
        let name: String = rest
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect();
        let end = lines[i + 1..].iter().position(|l| {
            let t = l.trim_start();
            l.len() - t.len() == indent && t.starts_with('}') && !t.starts_with("} else")
        });
        let n = end.map_or(lines.len() - i, |e| e + 2);
        if n > max {
            out.push((name, n));
        }
    }
    out
}

#[test]
fn no_file_over_700_lines_and_no_function_over_100() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    rust_files(&root.join("src"), &mut files);
    rust_files(&root.join("formats/src"), &mut files);
    let mut bad = Vec::new();
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap();
        let n = text.lines().count();
        if n > MAX_FILE_LINES {
            bad.push(format!("{}: {n} lines", f.display()));
        }
        for (name, n) in long_functions(&text, MAX_FUNCTION_LINES) {
            bad.push(format!("{}: fn {name} has {n} lines", f.display()));
        }
    }
    assert!(bad.is_empty(), "split along an idea:\n{}", bad.join("\n"));
}

#[test]
fn the_function_measure_finds_a_long_function() {
    let mut text = String::from("/// Doc.\npub fn long(x: u8) -> u8 {\n");
    for _ in 0..99 {
        text.push_str("    let _ = x;\n");
    }
    text.push_str(
        "    if x > 0 {\n        x\n    } else {\n        0\n    }\n}\n\nfn short() {}\n",
    );
    let found = long_functions(&text, MAX_FUNCTION_LINES);
    assert_eq!(found, [("long".to_string(), 106)]);
    assert!(long_functions(&text, 106).is_empty());
}
