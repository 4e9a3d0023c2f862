//! The manifest of a set of output files, `heft.sha256`: one line per file
//! of the folder's sets in `sha256sum`'s format (`<64 hex digits>  <name>`,
//! names relative to the folder), so `sha256sum -c heft.sha256` checks it
//! too. A set's commit ([`super::OutputSet::commit_with_manifest`]) removes
//! the folder's manifest before its first rename and writes the new one by
//! a rename after its last: a folder with a manifest holds whole sets; one
//! without it (beside files heft wrote) holds a set cut short, or one
//! written before heft kept manifests. A new design starts a new manifest;
//! files exported from the design the manifest lists join it.
//!
//! [`verify`] reads the manifest and the files it lists: each is whole (its
//! digest the listed one), differs (another run's, or edited) or missing.

use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::io::Read;
use std::path::{Component, Path, PathBuf};

/// The manifest's file name.
pub const MANIFEST: &str = "heft.sha256";
/// The design a folder's sets derive from.
pub const DESIGN: &str = "design.json";
/// Largest manifest read, bytes (a kit's hundred files take a few kB).
const MAX_MANIFEST_BYTES: u64 = 1 << 20;

/// Name → lowercase hex SHA-256 of the file, in name order.
pub type Entries = BTreeMap<String, String>;

/// The lowercase hex SHA-256 of `bytes`.
pub fn digest_hex(bytes: &[u8]) -> String {
    hex(&Sha256::digest(bytes))
}

pub(super) fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// Whether `name` stays inside the folder: relative, no `..`.
fn inside(name: &str) -> bool {
    let p = Path::new(name);
    !name.is_empty()
        && p.components()
            .all(|c| matches!(c, Component::Normal(_) | Component::CurDir))
}

/// The entries of `text`; `None` when a line is not `<64 hex>  <name>` with
/// a name inside the folder.
pub(crate) fn parse(text: &str) -> Option<Entries> {
    let mut entries = Entries::new();
    for line in text.lines().filter(|l| !l.trim().is_empty()) {
        let (digest, name) = line.split_once("  ")?;
        let ok = digest.len() == 64 && digest.bytes().all(|b| b.is_ascii_hexdigit());
        if !ok || !inside(name) {
            return None;
        }
        entries.insert(name.to_owned(), digest.to_ascii_lowercase());
    }
    Some(entries)
}

/// The manifest's text of `entries`.
pub(crate) fn render(entries: &Entries) -> String {
    entries
        .iter()
        .map(|(name, digest)| format!("{digest}  {name}\n"))
        .collect()
}

/// The manifest in `dir`: `Ok(None)` when there is none; an error says why
/// it cannot be read or is not `sha256sum`'s format.
pub(crate) fn read(dir: &Path) -> std::result::Result<Option<Entries>, String> {
    let path = dir.join(MANIFEST);
    let file = match std::fs::File::open(&path) {
        Ok(f) => f,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(format!("cannot read: {e}")),
    };
    let mut text = String::new();
    file.take(MAX_MANIFEST_BYTES + 1)
        .read_to_string(&mut text)
        .map_err(|e| format!("cannot read: {e}"))?;
    if text.len() as u64 > MAX_MANIFEST_BYTES {
        return Err(format!(
            "more than the {MAX_MANIFEST_BYTES} bytes a manifest may have"
        ));
    }
    parse(&text).map(Some).ok_or_else(|| {
        "not a manifest (each line a 64-digit SHA-256, two spaces and a name inside the folder)"
            .to_owned()
    })
}

/// How one listed file stands.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FileState {
    /// Its digest is the listed one.
    Whole,
    /// Another digest: another run's file, or edited since.
    Differs,
    /// Listed, not there.
    Missing,
}

/// A manifest's path and each file it lists (as written there) with how it
/// stands.
pub type Verified = (PathBuf, Vec<(String, FileState)>);

/// The lowercase hex SHA-256 of the file at `path`, streamed.
pub fn file_digest(path: &Path) -> std::io::Result<String> {
    let mut f = std::fs::File::open(path)?;
    let mut hasher = Sha256::new();
    let mut buf = vec![0u8; 1 << 16];
    loop {
        let n = f.read(&mut buf)?;
        if n == 0 {
            break;
        }
        hasher.update(&buf[..n]);
    }
    Ok(hex(&hasher.finalize()))
}

/// The files of `dir`'s sets and how each stands: those of `dir`'s
/// manifest, or (a set written one level up, as a kit writes `C01/…`)
/// those of its parent's manifest below `dir`. Returns the manifest's path
/// and its entries' names as written there; `Ok(None)` without either; an
/// error names the manifest that cannot be read and why.
pub fn verify(dir: &Path) -> std::result::Result<Option<Verified>, (PathBuf, String)> {
    let read = |d: &Path| read(d).map_err(|m| (d.join(MANIFEST), m));
    let (root, entries) = match read(dir)? {
        Some(e) => (dir.to_path_buf(), e),
        None => {
            let Some(name) = dir.file_name() else {
                return Ok(None);
            };
            let parent = super::folder_of(dir);
            let Some(all) = read(parent)? else {
                return Ok(None);
            };
            let below: Entries = all
                .into_iter()
                .filter(|(n, _)| Path::new(n).components().next() == Some(Component::Normal(name)))
                .collect();
            if below.is_empty() {
                return Ok(None);
            }
            (parent.to_path_buf(), below)
        }
    };
    let states = entries
        .into_iter()
        .map(|(name, want)| {
            let state = match file_digest(&root.join(&name)) {
                Ok(got) if got == want => FileState::Whole,
                Ok(_) => FileState::Differs,
                Err(_) => FileState::Missing,
            };
            (name, state)
        })
        .collect();
    Ok(Some((root.join(MANIFEST), states)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_manifest_is_sha256sums_format_and_refuses_names_outside() {
        let mut e = Entries::new();
        e.insert("design.json".into(), digest_hex(b"{}"));
        e.insert("C01/design.json".into(), digest_hex(b""));
        let text = render(&e);
        assert_eq!(parse(&text), Some(e));
        // The empty file's digest, as `sha256sum` prints it.
        assert!(text.contains(
            "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855  C01/design.json\n"
        ));
        let d = digest_hex(b"x");
        for bad in [
            format!("{d}  ../x"),
            format!("{d}  /etc/passwd"),
            format!("{d} design.json"),
            "abc  design.json".to_owned(),
        ] {
            assert_eq!(parse(&bad), None, "{bad}");
        }
    }

    fn temp_dir(name: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("heft-manifest-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    /// `sha256sum -c` of the folder's manifest, run in it: coreutils as the
    /// oracle of the format and the digests.
    fn sha256sum_agrees(dir: &Path) -> bool {
        std::process::Command::new("sha256sum")
            .args(["--check", "--strict", "--quiet", MANIFEST])
            .current_dir(dir)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .status()
            .unwrap()
            .success()
    }

    #[test]
    fn a_set_keeps_the_folders_manifest_and_sha256sum_agrees() {
        let dir = temp_dir("keeps");
        let design_set = || {
            super::super::write_set(
                &dir,
                &[
                    ("design.json", b"{}".to_vec()),
                    ("C01/a.txt", b"a".to_vec()),
                ],
                None,
            )
            .unwrap()
        };
        design_set();
        assert!(sha256sum_agrees(&dir));
        // Files exported from another design start a manifest of their own.
        super::super::write_set(&dir, &[("x.dxf", b"x".to_vec())], Some(&digest_hex(b"[]")))
            .unwrap();
        assert_eq!(read(&dir).unwrap().unwrap().len(), 1);
        design_set();
        // A set exported from the folder's design keeps its other entries.
        super::super::write_set(
            &dir,
            &[("controller.dxf", b"dxf".to_vec())],
            Some(&digest_hex(b"{}")),
        )
        .unwrap();
        assert!(sha256sum_agrees(&dir));
        let (at, states) = verify(&dir).unwrap().unwrap();
        assert_eq!(at, dir.join(MANIFEST));
        let names: Vec<&str> = states.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(names, ["C01/a.txt", "controller.dxf", "design.json"]);
        assert!(states.iter().all(|(_, s)| *s == FileState::Whole));
        // The folder below finds the set in its parent's manifest.
        let (at, below) = verify(&dir.join("C01")).unwrap().unwrap();
        assert_eq!(
            (at, below),
            (
                dir.join(MANIFEST),
                vec![("C01/a.txt".to_owned(), FileState::Whole)]
            )
        );
        // An edited file differs; a removed one is missing.
        std::fs::write(dir.join("design.json"), b"{ }").unwrap();
        std::fs::remove_file(dir.join("controller.dxf")).unwrap();
        let (_, states) = verify(&dir).unwrap().unwrap();
        assert_eq!(states[1].1, FileState::Missing);
        assert_eq!(states[2].1, FileState::Differs);
        assert!(!sha256sum_agrees(&dir));
    }

    #[test]
    fn regression_a_set_killed_between_two_renames_leaves_no_manifest() {
        let dir = temp_dir("killed");
        let files = [
            ("design.json", b"one".to_vec()),
            ("preview.svg", b"one".to_vec()),
        ];
        super::super::write_set(&dir, &files, None).unwrap();
        // The next run is killed after renaming its first file: a mix of
        // the two runs' files, and no manifest that would call it whole.
        let mut set = super::super::OutputSet::begin(&dir, true).unwrap();
        for (name, _) in &files {
            set.add(name, |w| w.write_all(b"two")).unwrap();
        }
        set.killed_after = Some(1);
        assert!(set.commit_with_manifest(None).is_err());
        assert_eq!(std::fs::read(dir.join("design.json")).unwrap(), b"two");
        assert_eq!(std::fs::read(dir.join("preview.svg")).unwrap(), b"one");
        assert_eq!(verify(&dir).unwrap(), None);
        // A garbled manifest is named, not taken for a whole set.
        std::fs::write(dir.join(MANIFEST), "not a digest  design.json\n").unwrap();
        let (at, why) = verify(&dir).unwrap_err();
        assert_eq!(at, dir.join(MANIFEST));
        assert!(why.contains("not a manifest"), "{why}");
    }
}
