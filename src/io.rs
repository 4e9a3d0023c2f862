//! Atomic output: every file heft writes goes to a temporary file in the same
//! folder first and is renamed into place, so a reader never sees half a file
//! and a failed run leaves no output behind.

use crate::error::{Error, Result};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Writes `path` atomically with the bytes that `fill` writes.
///
/// The temporary file `.<name>.tmp` lives beside `path`; on any error it is
/// removed and `path` is left as it was.
pub fn write_atomic(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<()> {
    let tmp = temp_path(path);
    let result = (|| {
        let file = std::fs::File::create(&tmp)?;
        let mut writer = std::io::BufWriter::new(file);
        fill(&mut writer)?;
        let file = writer.into_inner().map_err(|e| e.into_error())?;
        file.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    result.map_err(|source| {
        let _ = std::fs::remove_file(&tmp);
        Error::Write {
            path: path.to_path_buf(),
            source,
        }
    })
}

/// Writes a set of files atomically one by one, after creating `dir`.
///
/// All contents are rendered by the caller before this is called, so an error
/// in the design never leaves a partial set behind.
pub fn write_all(dir: &Path, files: &[(&str, Vec<u8>)]) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).map_err(|source| Error::Write {
        path: dir.to_path_buf(),
        source,
    })?;
    let mut written = Vec::with_capacity(files.len());
    for (name, bytes) in files {
        let path = dir.join(name);
        write_atomic(&path, |w| w.write_all(bytes))?;
        written.push(path);
    }
    Ok(written)
}

fn temp_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".to_owned());
    path.with_file_name(format!(".{name}.tmp"))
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

    #[test]
    fn failed_fill_leaves_nothing_behind() {
        let dir = std::env::temp_dir().join(format!("heft-io-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("a.txt");
        let err = write_atomic(&path, |w| {
            w.write_all(b"half")?;
            Err(std::io::Error::other("boom"))
        });
        assert!(err.is_err());
        assert!(!path.exists());
        assert!(!temp_path(&path).exists());
        write_atomic(&path, |w| w.write_all(b"whole")).unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "whole");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
