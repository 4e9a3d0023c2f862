//! Helpers shared by the end-to-end tests.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A fresh, empty folder for one test, under the target folder's
/// `tmp/heft-tests/`, where `tests/readers/check_schema.py` reads every
/// design the tests wrote.
pub fn temp_dir(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("heft-tests")
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs the heft binary. A `design` without `--model` runs under the
/// true-size prior (`--model true-size`): the expectations of these tests
/// are its numbers, kept since the default became the paper-consistent
/// prior; the default model's own tests (`tests/it/paper_model.rs`) call
/// [`heft_default_model`].
pub fn heft(args: &[&str]) -> Output {
    let mut all: Vec<&str> = args.to_vec();
    if args.first() == Some(&"design") && !args.contains(&"--model") {
        all.extend(["--model", "true-size"]);
    }
    heft_default_model(&all)
}

/// `heft design` of a model whose handle is its part `Grip`, into a
/// 200 × 700 mm bound, written to `out`.
pub fn design_grip_model(model: &std::path::Path, out: &std::path::Path) -> Output {
    heft(&[
        "design",
        "--target",
        model.to_str().unwrap(),
        "--handle-node",
        "Grip",
        "--max-size",
        "200x700",
        "--out",
        out.to_str().unwrap(),
    ])
}

/// Runs the benchmarks' binary, `heft-bench`, with exactly `args`.
pub fn heft_bench(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_heft-bench"))
        .args(args)
        .output()
        .expect("heft-bench runs")
}

/// Runs the heft binary with exactly `args`.
pub fn heft_default_model(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_heft"))
        .args(args)
        .output()
        .expect("heft runs")
}

/// Runs `heft design ARGS --out DIR/out` in a fresh folder named `name`:
/// its output, the output folder and the whole command line.
fn run_design(args: &[&str], name: &str) -> (Output, PathBuf, String) {
    let out = temp_dir(name).join("out");
    let out_s = out.display().to_string();
    let mut all: Vec<&str> = vec!["design"];
    all.extend_from_slice(args);
    all.extend_from_slice(&["--out", &out_s]);
    (heft(&all), out, format!("{all:?}"))
}

/// `heft design ARGS --out DIR/out` in a fresh folder named `name`, which
/// must succeed: the design, its report and the output folder.
pub fn design(args: &[&str], name: &str) -> (heft::document::Design, String, PathBuf) {
    let (o, out, all) = run_design(args, name);
    let (stdout, stderr) = text(&o);
    assert!(o.status.success(), "heft {all} failed: {stderr}");
    let d = heft::document::Design::load(&out.join("design.json")).unwrap();
    (d, stdout, out)
}

/// Runs `heft design ARGS --out DIR/out` in a fresh folder named `name`,
/// expecting exit code 2, an error naming `needle`, and no output.
pub fn design_fails(args: &[&str], needle: &str, name: &str) {
    let (o, out, all) = run_design(args, name);
    let (_, stderr) = text(&o);
    assert_eq!(o.status.code(), Some(2), "{all}: {stderr}");
    assert!(
        stderr.contains(needle),
        "{all}: '{stderr}' lacks '{needle}'"
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(!out.exists(), "output written despite the error");
}

/// A fixture path.
pub fn fixture(rel: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fixtures")
        .join(rel)
        .display()
        .to_string()
}

pub mod meshes;

/// A golden table of named rows (`fixtures/golden/NAME`): with
/// `UPDATE_GOLDEN` set, writes `rows` as the table and returns `None`;
/// otherwise returns the table to compare against.
pub fn golden_table(name: &str, rows: &[(String, serde_json::Value)]) -> Option<serde_json::Value> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fixtures/golden")
        .join(name);
    if std::env::var_os("UPDATE_GOLDEN").is_some() {
        let table: serde_json::Map<String, serde_json::Value> = rows.iter().cloned().collect();
        std::fs::write(&path, serde_json::to_string_pretty(&table).unwrap() + "\n").unwrap();
        return None;
    }
    Some(serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap())
}

/// Stdout and stderr as text.
pub fn text(o: &Output) -> (String, String) {
    (
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}
