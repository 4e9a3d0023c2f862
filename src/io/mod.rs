//! Atomic output: every file heft writes goes to a temporary file of its
//! own in the same folder first (a unique name, created exclusively so that
//! nothing planted there, a symbolic link included, is followed), is written
//! and synced whole, and only then renamed into place. A set of files (a
//! run's `design.json`, preview and exports) is one [`OutputSet`]: every file
//! of it is complete before the first is renamed, the folder is locked for
//! the set (an advisory lock on the folder itself: two runs into one folder
//! take turns and never mix their files), and a failed set removes its temporary files and renames nothing.
//! A set written by [`write_set`] also keeps the folder's manifest
//! ([`manifest`]), so that a set cut short between two renames is told
//! from a whole one.

pub mod manifest;

use crate::error::{Error, Result};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Temporary names made by this process so far.
static TEMPS: AtomicU64 = AtomicU64::new(0);

/// Files written as one: added one by one into temporary files, renamed into
/// place together by [`OutputSet::commit`]; dropped uncommitted, it removes
/// its temporary files.
#[derive(Debug)]
pub struct OutputSet {
    dir: PathBuf,
    /// Held until the set is committed or dropped.
    _lock: Option<std::fs::File>,
    /// `(temporary, final)` paths of the files added.
    files: Vec<(PathBuf, PathBuf)>,
    /// `(name in the folder, SHA-256)` of each file added, in order.
    digests: Vec<(String, String)>,
    /// A run killed after this many renames, for the tests of what it
    /// leaves.
    #[cfg(test)]
    killed_after: Option<usize>,
}

impl OutputSet {
    /// Starts a set in `dir` (created if missing); `lock`: take the folder's
    /// advisory lock, waiting for another run that holds it.
    pub fn begin(dir: &Path, lock: bool) -> Result<Self> {
        let io_err = |path: &Path| {
            let path = path.to_path_buf();
            move |source| Error::Write { path, source }
        };
        if std::fs::metadata(dir).is_ok_and(|m| !m.is_dir()) {
            return Err(Error::Write {
                path: dir.to_path_buf(),
                source: std::io::Error::new(
                    std::io::ErrorKind::NotADirectory,
                    "is a file, where a folder for the output was expected",
                ),
            });
        }
        std::fs::create_dir_all(dir).map_err(io_err(dir))?;
        let lock = if lock {
            // The folder itself is locked (flock on its descriptor), so no
            // lock file is left in it.
            let f = std::fs::File::open(dir).map_err(io_err(dir))?;
            f.lock().map_err(io_err(dir))?;
            remove_stale_temporaries(dir);
            Some(f)
        } else {
            None
        };
        Ok(OutputSet {
            dir: dir.to_path_buf(),
            _lock: lock,
            files: Vec::new(),
            digests: Vec::new(),
            #[cfg(test)]
            killed_after: None,
        })
    }

    /// Writes `name` (a file name in the set's folder, or a relative path
    /// below it whose folders are created) into a fresh temporary file beside
    /// it with the bytes `fill` writes, and syncs it.
    pub fn add(
        &mut self,
        name: &str,
        fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
    ) -> Result<PathBuf> {
        let path = self.dir.join(name);
        let (Some(folder), Some(file_name)) = (path.parent(), path.file_name()) else {
            return Err(Error::Write {
                path,
                source: std::io::Error::other("not a file name"),
            });
        };
        let (folder, file_name) = (
            folder.to_path_buf(),
            file_name.to_string_lossy().into_owned(),
        );
        let mut tmp = PathBuf::new();
        let result = (|| {
            self.create_below(&folder)?;
            // create_new: O_CREAT | O_EXCL, which refuses an existing path
            // and does not follow a link planted at it; a taken name is
            // skipped for the next.
            let mut tries = 0;
            let file = loop {
                tmp = folder.join(format!(
                    ".{file_name}.{}-{}.tmp",
                    std::process::id(),
                    TEMPS.fetch_add(1, Ordering::Relaxed)
                ));
                match std::fs::OpenOptions::new()
                    .write(true)
                    .create_new(true)
                    .open(&tmp)
                {
                    Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists && tries < 1000 => {
                        tries += 1;
                    }
                    other => break other?,
                }
            };
            let mut writer = Hashing {
                inner: std::io::BufWriter::new(file),
                hasher: sha2::Sha256::default(),
            };
            fill(&mut writer)?;
            let file = writer.inner.into_inner().map_err(|e| e.into_error())?;
            file.sync_all()?;
            Ok(manifest::hex(&sha2::Digest::finalize(writer.hasher)))
        })();
        let digest = match result {
            Ok(d) => d,
            Err(source) => {
                let _ = std::fs::remove_file(&tmp);
                return Err(Error::Write { path, source });
            }
        };
        self.files.push((tmp, path.clone()));
        self.digests.push((name.replace('\\', "/"), digest));
        Ok(path)
    }

    /// Creates `folder` (the set's folder or one below it) and every folder
    /// between, refusing a symbolic link at any of them: a link planted at
    /// `OUT/C01` would send the files elsewhere.
    fn create_below(&self, folder: &Path) -> std::io::Result<()> {
        let below = folder.strip_prefix(&self.dir).unwrap_or(Path::new(""));
        let mut at = self.dir.clone();
        for part in below.components() {
            at.push(part);
            match std::fs::symlink_metadata(&at) {
                Ok(m) if m.file_type().is_symlink() => return Err(link_refused(&at)),
                Ok(_) => {}
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => std::fs::create_dir(&at)?,
                Err(e) => return Err(e),
            }
        }
        Ok(())
    }

    /// Renames every file into place, in the order added, and syncs the
    /// folder. Every final name is checked first (not a folder, not a link
    /// to one), so that a set that cannot be renamed whole renames nothing.
    /// Returns the final paths.
    pub fn commit(self) -> Result<Vec<PathBuf>> {
        self.rename_all(None)
    }

    /// [`OutputSet::commit`], removing the file `first` (if there is one)
    /// after the names are checked and before the first rename.
    fn rename_all(mut self, first: Option<PathBuf>) -> Result<Vec<PathBuf>> {
        // Refused here, the set is dropped and removes its temporaries.
        if let Some((_, path)) = self
            .files
            .iter()
            .find(|(_, path)| std::fs::symlink_metadata(path).is_ok_and(|m| m.is_dir()))
        {
            return Err(Error::Write {
                path: path.clone(),
                source: std::io::Error::new(
                    std::io::ErrorKind::IsADirectory,
                    "a folder has the name of the file to write",
                ),
            });
        }
        if let Some(old) = first {
            match std::fs::remove_file(&old) {
                Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                    return Err(Error::Write {
                        path: old,
                        source: e,
                    })
                }
                _ => {}
            }
        }
        let files = std::mem::take(&mut self.files);
        let mut done = Vec::with_capacity(files.len());
        for (k, (tmp, path)) in files.iter().enumerate() {
            #[cfg(test)]
            if self.killed_after == Some(k) {
                // As a kill would: the temporaries stay.
                return Err(Error::Internal("killed".into()));
            }
            if let Err(source) = std::fs::rename(tmp, path) {
                for (t, _) in &files[k..] {
                    let _ = std::fs::remove_file(t);
                }
                return Err(Error::Write {
                    path: path.clone(),
                    source,
                });
            }
            done.push(path.clone());
        }
        if let Ok(d) = std::fs::File::open(&self.dir) {
            let _ = d.sync_all();
        }
        Ok(done)
    }
}

impl OutputSet {
    /// Adds the folder's manifest and commits: the old manifest is removed
    /// before the first rename, the new one renamed last. The new one lists
    /// this set's files, and — for a set `derived_from` the design whose
    /// SHA-256 the old one lists as `design.json` (an export into its
    /// folder) — the old one's other files. Returns the final paths of the
    /// set's files (not the manifest's).
    pub fn commit_with_manifest(mut self, derived_from: Option<&str>) -> Result<Vec<PathBuf>> {
        // The old entries stay only for files derived from the design the
        // folder's manifest lists: a new design starts a new manifest.
        let old = manifest::read(&self.dir)
            .unwrap_or(None)
            .unwrap_or_default();
        let mut entries = match derived_from {
            Some(d) if old.get(manifest::DESIGN).map(String::as_str) == Some(d) => old,
            _ => manifest::Entries::new(),
        };
        entries.extend(self.digests.iter().cloned());
        let text = manifest::render(&entries);
        let at = self.add(manifest::MANIFEST, |w| w.write_all(text.as_bytes()))?;
        let mut done = self.rename_all(Some(at))?;
        done.pop();
        Ok(done)
    }
}

/// A writer that hashes what passes through it.
struct Hashing<W> {
    inner: W,
    hasher: sha2::Sha256,
}

impl<W: Write> Write for Hashing<W> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let n = self.inner.write(buf)?;
        sha2::Digest::update(&mut self.hasher, &buf[..n]);
        Ok(n)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.inner.flush()
    }
}

impl Drop for OutputSet {
    fn drop(&mut self) {
        for (tmp, _) in &self.files {
            let _ = std::fs::remove_file(tmp);
        }
    }
}

/// Removes the temporary files a killed run left in `dir` and in the
/// folders just below it: names heft makes (`.NAME.PID-N.tmp`) whose process
/// no longer runs. Called with the folder's lock held, so no live run is
/// writing into it; where `/proc` is missing nothing is removed.
fn remove_stale_temporaries(dir: &Path) {
    if !Path::new("/proc/self").exists() {
        return;
    }
    let stale = |name: &str| -> bool {
        let Some(rest) = name.strip_prefix('.').and_then(|n| n.strip_suffix(".tmp")) else {
            return false;
        };
        let Some((_, tag)) = rest.rsplit_once('.') else {
            return false;
        };
        let Some((pid, n)) = tag.split_once('-') else {
            return false;
        };
        let digits = |s: &str| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit());
        digits(pid) && digits(n) && !Path::new("/proc").join(pid).exists()
    };
    let mut folders = vec![dir.to_path_buf()];
    if let Ok(entries) = std::fs::read_dir(dir) {
        folders.extend(
            entries
                .flatten()
                .filter(|e| e.file_type().is_ok_and(|t| t.is_dir()))
                .map(|e| e.path()),
        );
    }
    for folder in folders {
        for e in std::fs::read_dir(&folder).into_iter().flatten().flatten() {
            let is_file = e.file_type().is_ok_and(|t| t.is_file());
            if is_file && stale(&e.file_name().to_string_lossy()) {
                let _ = std::fs::remove_file(e.path());
            }
        }
    }
}

/// The error for a symbolic link in the output's path below its folder.
fn link_refused(at: &Path) -> std::io::Error {
    std::io::Error::new(
        std::io::ErrorKind::AlreadyExists,
        format!(
            "{} is a symbolic link; heft does not write through links inside an output folder",
            at.display()
        ),
    )
}

/// The folder of the file `path` (`.` for a bare file name).
pub fn folder_of(path: &Path) -> &Path {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    }
}

/// Writes `path` atomically with the bytes that `fill` writes: on any error
/// `path` is left as it was and no temporary file remains.
pub fn write_atomic(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<()> {
    let dir = folder_of(path);
    let name = path
        .file_name()
        .ok_or_else(|| Error::Write {
            path: path.to_path_buf(),
            source: std::io::Error::other("not a file name"),
        })?
        .to_string_lossy()
        .into_owned();
    let mut set = OutputSet::begin(dir, false)?;
    set.add(&name, fill)?;
    set.commit()?;
    Ok(())
}

/// Writes a set of files into `dir` as one [`OutputSet`] (locked, every
/// file complete before any is renamed). Returns their paths.
pub fn write_all(dir: &Path, files: &[(&str, Vec<u8>)]) -> Result<Vec<PathBuf>> {
    filled(dir, files)?.commit()
}

/// A locked set in `dir` holding `files`, not yet renamed.
fn filled(dir: &Path, files: &[(&str, Vec<u8>)]) -> Result<OutputSet> {
    let mut set = OutputSet::begin(dir, true)?;
    for (name, bytes) in files {
        set.add(name, |w| w.write_all(bytes))?;
    }
    Ok(set)
}

/// Writes a set of files into `dir` as [`write_all`] does, and keeps the
/// folder's manifest ([`manifest`], [`OutputSet::commit_with_manifest`]):
/// removed before the first rename, written after the last. `derived_from`:
/// the SHA-256 of the design the files were exported from. Returns their
/// paths (not the manifest's).
pub fn write_set(
    dir: &Path,
    files: &[(&str, Vec<u8>)],
    derived_from: Option<&str>,
) -> Result<Vec<PathBuf>> {
    filled(dir, files)?.commit_with_manifest(derived_from)
}

/// Reads a user file to a string, naming the file in the error.
pub(crate) fn read_user_file(path: &Path, max_bytes: u64) -> Result<String> {
    let meta =
        std::fs::metadata(path).map_err(|e| Error::bad_file(path, format!("cannot read: {e}")))?;
    if meta.len() > max_bytes {
        return Err(Error::bad_file(
            path,
            format!(
                "file is {} bytes, more than the {} bytes heft reads for this kind of file",
                meta.len(),
                max_bytes
            ),
        ));
    }
    std::fs::read_to_string(path).map_err(|e| Error::bad_file(path, format!("cannot read: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp_dir(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("heft-io-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    /// Files in `dir`.
    fn listing(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn failed_fill_leaves_nothing_behind() {
        let dir = temp_dir("fill");
        let path = dir.join("a.txt");
        let err = write_atomic(&path, |w| {
            w.write_all(b"half")?;
            Err(std::io::Error::other("boom"))
        });
        assert!(err.is_err());
        assert!(listing(&dir).is_empty(), "{:?}", listing(&dir));
        write_atomic(&path, |w| w.write_all(b"whole")).unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "whole");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_failed_set_renames_nothing() {
        let dir = temp_dir("set");
        std::fs::write(dir.join("a.txt"), "old").unwrap();
        let mut set = OutputSet::begin(&dir, true).unwrap();
        set.add("a.txt", |w| w.write_all(b"new")).unwrap();
        assert!(set
            .add("b.txt", |_| Err(std::io::Error::other("disk full")))
            .is_err());
        drop(set);
        assert_eq!(listing(&dir), vec!["a.txt"]);
        assert_eq!(std::fs::read_to_string(dir.join("a.txt")).unwrap(), "old");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_link_planted_at_a_temporary_name_is_not_followed() {
        let dir = temp_dir("link");
        let victim = dir.join("victim.txt");
        std::fs::write(&victim, "keep").unwrap();
        // Plant links at every name the next few temporaries could take.
        let next = TEMPS.load(Ordering::Relaxed);
        for k in next..next + 64 {
            let _ = std::os::unix::fs::symlink(
                &victim,
                dir.join(format!(".out.txt.{}-{k}.tmp", std::process::id())),
            );
        }
        write_atomic(&dir.join("out.txt"), |w| w.write_all(b"data")).unwrap();
        assert_eq!(std::fs::read_to_string(&victim).unwrap(), "keep");
        assert_eq!(
            std::fs::read_to_string(dir.join("out.txt")).unwrap(),
            "data"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn regression_a_link_below_the_folder_is_refused_as_the_users() {
        let dir = temp_dir("deep-link");
        let elsewhere = temp_dir("deep-link-target");
        std::os::unix::fs::symlink(&elsewhere, dir.join("C01")).unwrap();
        let e = write_all(&dir, &[("C01/design.json", b"{}".to_vec())]).unwrap_err();
        assert!(e.is_user_error(), "{e:?}");
        assert!(listing(&elsewhere).is_empty(), "{:?}", listing(&elsewhere));
        std::fs::remove_dir_all(&dir).unwrap();
        std::fs::remove_dir_all(&elsewhere).unwrap();
    }

    #[test]
    fn regression_a_final_name_that_is_a_folder_renames_nothing() {
        let dir = temp_dir("folder-name");
        std::fs::create_dir(dir.join("b.txt")).unwrap();
        let e = write_all(&dir, &[("a.txt", b"a".to_vec()), ("b.txt", b"b".to_vec())]).unwrap_err();
        assert!(e.is_user_error(), "{e:?}");
        // Neither renamed, no temporary left: only the folder that was there.
        assert_eq!(listing(&dir), vec!["b.txt".to_string()]);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn an_output_folder_that_is_a_file_is_the_users() {
        let dir = temp_dir("out-file");
        let file = dir.join("out");
        std::fs::write(&file, "x").unwrap();
        let e = write_all(&file, &[("a.txt", b"a".to_vec())]).unwrap_err();
        assert!(e.is_user_error(), "{e:?}");
        assert!(format!("{e:?}").contains("is a file"), "{e:?}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn regression_a_killed_runs_temporaries_are_removed_by_the_next() {
        let dir = temp_dir("stale");
        std::fs::create_dir(dir.join("C01")).unwrap();
        // No process has pid 4194304 (above Linux's pid_max).
        for name in [".design.json.4194304-7.tmp", "C01/.plate.dxf.4194304-8.tmp"] {
            std::fs::write(dir.join(name), "partial").unwrap();
        }
        std::fs::write(dir.join("notes.tmp"), "the user's").unwrap();
        write_all(&dir, &[("design.json", b"{}".to_vec())]).unwrap();
        assert_eq!(
            listing(&dir),
            vec![
                "C01".to_string(),
                "design.json".to_string(),
                "notes.tmp".to_string()
            ]
        );
        assert!(listing(&dir.join("C01")).is_empty());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn full_disks_read_only_folders_and_no_permission_are_the_users() {
        use std::io::ErrorKind as K;
        for kind in [
            K::StorageFull,
            K::ReadOnlyFilesystem,
            K::PermissionDenied,
            K::QuotaExceeded,
        ] {
            let e = Error::Write {
                path: PathBuf::from("out/design.json"),
                source: std::io::Error::from(kind),
            };
            assert!(e.is_user_error(), "{kind:?}");
        }
        let bug = Error::Write {
            path: PathBuf::from("out/design.json"),
            source: std::io::Error::other("something else"),
        };
        assert!(!bug.is_user_error());
    }
}
