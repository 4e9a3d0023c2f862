//! Target models from 3D files: OBJ (tobj), STL binary and ASCII (stl_io),
//! glTF 2.0 `.gltf` and `.glb` (gltf) — into one triangle soup with named
//! parts, scaled to millimetres.
//!
//! ModelUnits: glTF is in metres by its specification; OBJ and STL carry no unit
//! and default to millimetres; `--units mm|cm|m` overrides either.
//!
//! Safety: files over [`MAX_FILE_BYTES`] or with more than [`MAX_TRIANGLES`]
//! triangles are refused before anything large is allocated (the readers
//! count first), a binary STL's claimed triangle count must match its size,
//! every index is bounds checked, and a glTF reads only its own folder
//! (`gltf_file`).
//!
//! What is read is a triangle soup: parts may touch, overlap or be open,
//! triangles may be duplicated, degenerate or wound either way
//! (`soup` says what it ignored); only a model with no usable
//! triangle is refused.

use crate::error::{Error, Result};
use std::path::Path;

/// Largest model file heft reads, bytes.
pub const MAX_FILE_BYTES: u64 = 1 << 30;
/// Most triangles heft takes.
pub const MAX_TRIANGLES: usize = 10_000_000;

/// Refuses a model file of `bytes` over [`MAX_FILE_BYTES`].
fn too_large(path: &Path, bytes: u64) -> Result<()> {
    if bytes > MAX_FILE_BYTES {
        return Err(Error::bad_file(
            path,
            format!("file is {bytes} bytes, more than the {MAX_FILE_BYTES} heft reads"),
        ));
    }
    Ok(())
}

/// A named part of a model: an OBJ object or group, a glTF node or mesh.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshPart {
    /// Its name (glTF: the node's name and, after a `/`, the mesh's).
    pub names: Vec<String>,
    /// Its triangles, indices into [`Model3::triangles`].
    pub triangles: Vec<usize>,
}

/// A triangle soup in millimetres.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Model3 {
    /// Vertex positions, mm.
    pub positions: Vec<[f64; 3]>,
    /// Triangles as vertex indices.
    pub triangles: Vec<[u32; 3]>,
    /// Named parts.
    pub parts: Vec<MeshPart>,
    /// Millimetres per unit of the file the positions were scaled from.
    pub mm_per_unit: f64,
    /// What was repaired or ignored on reading, for the user.
    pub warnings: Vec<String>,
}

/// Length units of a model file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModelUnits {
    /// Millimetres.
    Mm,
    /// Centimetres.
    Cm,
    /// Metres.
    M,
}

impl ModelUnits {
    /// Millimetres per unit.
    pub fn mm(self) -> f64 {
        match self {
            ModelUnits::Mm => 1.0,
            ModelUnits::Cm => 10.0,
            ModelUnits::M => 1000.0,
        }
    }
}

impl Model3 {
    /// Reads a model file by its extension (`.obj`, `.stl`, `.gltf`,
    /// `.glb`); a glTF may read buffers from the file's own folder.
    pub fn load(path: &Path, units: Option<ModelUnits>) -> Result<Self> {
        let meta = std::fs::metadata(path)
            .map_err(|e| Error::bad_file(path, format!("cannot read: {e}")))?;
        too_large(path, meta.len())?;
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
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .unwrap_or_default();
        let (mut model, native) = match ext.as_str() {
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

    /// Every part's names, for error messages.
    pub fn part_names(&self) -> Vec<String> {
        let mut v: Vec<String> = self
            .parts
            .iter()
            .flat_map(|p| p.names.iter().cloned())
            .collect();
        v.sort();
        v.dedup();
        v
    }

    /// The triangles of the parts named `name`.
    pub(crate) fn part_triangles(&self, name: &str) -> Vec<usize> {
        self.parts
            .iter()
            .filter(|p| p.names.iter().any(|n| n == name))
            .flat_map(|p| p.triangles.iter().copied())
            .collect()
    }

    /// The vertices of the part named `name`.
    pub(crate) fn part_vertices(&self, name: &str) -> Option<Vec<[f64; 3]>> {
        let tris: Vec<usize> = self
            .parts
            .iter()
            .filter(|p| p.names.iter().any(|n| n == name))
            .flat_map(|p| p.triangles.iter().copied())
            .collect();
        if tris.is_empty() {
            return None;
        }
        let mut idx: Vec<u32> = tris.iter().flat_map(|&t| self.triangles[t]).collect();
        idx.sort_unstable();
        idx.dedup();
        Some(
            idx.into_iter()
                .map(|i| self.positions[i as usize])
                .collect(),
        )
    }
}

/// Refuses more than [`MAX_TRIANGLES`] triangles.
pub(super) fn check_count(n: usize, path: &Path) -> Result<()> {
    if n > MAX_TRIANGLES {
        return Err(Error::bad_file(
            path,
            format!("{n} triangles, more than the {MAX_TRIANGLES} heft takes"),
        ));
    }
    Ok(())
}
