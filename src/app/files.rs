//! The files beside a design against their folder's manifest
//! ([`crate::io::manifest`]): whether they are the sets heft wrote, whole,
//! or a set cut short between two renames (a killed run) or edited since.

use crate::error::{Error, Result};
use crate::fabricate::checks::{CheckReport, Finding, Requirement};
use crate::io::manifest::{self, FileState};
use std::path::Path;

/// The name of the files check.
pub const FILES_CHECK: &str = "files";

/// What the folder's files say.
#[derive(Debug, Clone)]
pub struct FilesChecked {
    /// The `files` check, when the folder has a manifest: every file it
    /// lists whole (as the set that wrote it), none missing.
    pub report: Option<CheckReport>,
    /// Without a manifest beside files heft writes: that the set cannot be
    /// told whole.
    pub warning: Option<String>,
}

pub use crate::io::folder_of;

/// The files of the design `design` (a path to its `design.json`), whose
/// folder holds the files named `beside`. An unreadable manifest is an
/// error naming it.
pub fn check_files(design: &Path, beside: &[&str]) -> Result<FilesChecked> {
    let dir = folder_of(design);
    let ours =
        |f: &str| f == "preview.svg" || heft_formats::EXPORTERS.iter().any(|e| e.file_name() == f);
    let listed = manifest::verify(dir).map_err(|(path, m)| Error::bad_file(path, m))?;
    let Some((at, listed)) = listed else {
        return Ok(FilesChecked {
            report: None,
            warning: beside.iter().any(|f| ours(f)).then(|| {
                format!(
                    "no {} in {}: whether its files are one whole set cannot be told (a run stopped \
                     between two renames leaves a mix; a set written before heft kept manifests has none)",
                    manifest::MANIFEST,
                    dir.display()
                )
            }),
        });
    };
    // Names as the manifest writes them: below its folder.
    let root = at.parent().unwrap_or(Path::new("."));
    let prefix = dir.strip_prefix(root).unwrap_or(Path::new(""));
    let name_of = |f: &str| prefix.join(f).to_string_lossy().replace('\\', "/");
    let design_name = design
        .file_name()
        .map(|n| name_of(&n.to_string_lossy()))
        .unwrap_or_default();
    let mut findings: Vec<Finding> = listed
        .iter()
        .map(|(name, state)| {
            file_finding(
                *state == FileState::Whole,
                match state {
                    FileState::Whole => format!("{name}: as its set wrote it"),
                    FileState::Differs => format!(
                        "{name}: not the file its set wrote (another SHA-256 than {}'s: a run stopped between \
                         two renames, or edited since)",
                        manifest::MANIFEST
                    ),
                    FileState::Missing => format!("{name}: in {}, missing", manifest::MANIFEST),
                },
            )
        })
        .collect();
    let is_listed = |n: &str| listed.iter().any(|(l, _)| l == n);
    if !is_listed(&design_name) {
        findings.push(file_finding(
            false,
            format!(
                "{design_name}: not in {} (the folder's files are another design's)",
                at.display()
            ),
        ));
    }
    for f in beside.iter().filter(|f| ours(f)) {
        let name = name_of(f);
        if !is_listed(&name) {
            findings.push(file_finding(
                false,
                format!(
                    "{name}: beside the design but of no set {} lists (another run's)",
                    manifest::MANIFEST
                ),
            ));
        }
    }
    Ok(FilesChecked {
        report: Some(CheckReport::from_findings(
            FILES_CHECK,
            "the files beside the design are the sets heft wrote (heft.sha256)",
            findings,
        )),
        warning: None,
    })
}

/// A finding of the files check: passes when `ok`.
fn file_finding(ok: bool, what: String) -> Finding {
    Finding {
        cell: None,
        at_mm: None,
        measured: f64::from(u8::from(ok)),
        required: 1.0,
        requirement: Requirement::AtLeast,
        unit: "",
        what,
    }
}
