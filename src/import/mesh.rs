//! Target models from 3D files: OBJ and ASCII STL (streaming readers),
//! binary STL (stl_io), glTF 2.0 `.gltf` and `.glb` (gltf) — into
//! one triangle soup with named parts, scaled to millimetres.
//!
//! ModelUnits: glTF is in metres by its specification; OBJ and STL carry no unit
//! and default to millimetres; `--units mm|cm|m` overrides either.
//!
//! Safety: files over [`MAX_FILE_BYTES`](super::model::MAX_FILE_BYTES) or with more than
//! [`MAX_TRIANGLES`](super::model::MAX_TRIANGLES)
//! triangles are refused before anything large is allocated (the readers
//! count first), a binary STL's claimed triangle count must match its size,
//! every index is bounds checked, and a glTF reads only its own folder
//! (`gltf_file`).
//!
//! What is read is a triangle soup: parts may touch, overlap or be open,
//! triangles may be duplicated, degenerate or wound either way
//! (`soup` says what it ignored); only a model with no usable
//! triangle is refused.

use super::model::{too_large, Model3, ModelUnits};
use crate::error::{Error, Result};
use std::path::Path;

impl Model3 {
    /// Reads a model file by its extension (`.obj`, `.stl`, `.gltf`,
    /// `.glb`); a glTF may read buffers from the file's own folder.
    pub fn load(path: &Path, units: Option<ModelUnits>) -> Result<Self> {
        let meta = std::fs::metadata(path)
            .map_err(|e| Error::bad_file(path, format!("cannot read: {e}")))?;
        too_large(path, meta.len())?;
        match extension(path).as_str() {
            // Read as they are parsed: a scan's triangles are not held
            // twice, as bytes and as corners.
            "stl" => {
                let model = super::stl::read_file(path, meta.len())?;
                return Self::finish(model, ModelUnits::Mm, path, units);
            }
            "obj" => {
                return Self::finish(super::obj::read_file(path)?, ModelUnits::Mm, path, units)
            }
            _ => {}
        }
        let bytes =
            std::fs::read(path).map_err(|e| Error::bad_file(path, format!("cannot read: {e}")))?;
        let folder = path.parent().unwrap_or(Path::new("."));
        Self::parse(&bytes, path, units, Some(folder))
    }

    /// Reads a model from memory (an upload), by the extension of `name`;
    /// nothing is read from the file system, so a glTF must carry its
    /// buffers (a `.glb`, or `data:` URIs). `name` only names the model in
    /// messages.
    pub fn from_bytes(bytes: &[u8], name: &Path, units: Option<ModelUnits>) -> Result<Self> {
        too_large(name, bytes.len() as u64)?;
        Self::parse(bytes, name, units, None)
    }

    /// Reads `bytes` by the extension of `path`; a glTF's buffer files are
    /// looked up in `folder`, and refused when it is `None`.
    fn parse(
        bytes: &[u8],
        path: &Path,
        units: Option<ModelUnits>,
        folder: Option<&Path>,
    ) -> Result<Self> {
        let (model, native) = match extension(path).as_str() {
            "obj" => (super::obj::read(bytes, path)?, ModelUnits::Mm),
            "stl" => (super::stl::read(bytes, path)?, ModelUnits::Mm),
            "gltf" | "glb" => (super::gltf_file::read(bytes, path, folder)?, ModelUnits::M),
            other => {
                return Err(Error::bad_file(
                    path,
                    format!("unknown model format '.{other}': expected .obj, .stl, .gltf or .glb"),
                ))
            }
        };
        Self::finish(model, native, path, units)
    }

    /// A model as read in its `native` units: scaled to millimetres by
    /// `units` (else `native`), checked finite and cleaned (`soup`).
    fn finish(
        mut model: Self,
        native: ModelUnits,
        path: &Path,
        units: Option<ModelUnits>,
    ) -> Result<Self> {
        if model.triangles.is_empty() {
            return Err(Error::bad_file(path, "the model has no triangles"));
        }
        let s = units.unwrap_or(native).mm();
        model.mm_per_unit = s;
        for p in &mut model.positions {
            *p = p.map(|v| v * s);
        }
        if let Some(i) = model
            .positions
            .iter()
            .position(|p| p.iter().any(|v| !v.is_finite()))
        {
            return Err(Error::bad_file(path, format!("vertex {i} is not finite")));
        }
        for part in &mut model.parts {
            for d in &mut part.copies_mm {
                *d = d.map(|v| v * s);
                if d.iter().any(|v| !v.is_finite()) {
                    return Err(Error::bad_file(
                        path,
                        format!(
                            "an instance of '{}' is moved by a translation that is not finite",
                            part.names.join("/")
                        ),
                    ));
                }
            }
        }
        let repairs = super::soup::clean(&mut model);
        if model.triangles.is_empty() {
            return Err(Error::bad_file(
                path,
                format!("the model has no usable triangles ({repairs})"),
            ));
        }
        if repairs.any() {
            model.warnings.push(format!(
                "{}: ignored {repairs}; heft uses only the outline the triangles project to, so a triangle soup is fine",
                path.display()
            ));
        }
        Ok(model)
    }
}

/// The lowercase extension of `path` ("" when it has none).
fn extension(path: &Path) -> String {
    path.extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .unwrap_or_default()
}
