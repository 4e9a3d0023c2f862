//! The triangle soup every model reader makes ([`Model3`]: positions in
//! millimetres, triangles, named parts) and its limits, at the bottom of
//! `import`: the readers (`obj`, `stl`, `gltf_file`), the clean-up (`soup`)
//! and the loader (`mesh`) use it; it uses none of them.
//!
//! # Units
//! Positions mm.

use crate::error::{Error, Result};
use std::path::Path;

/// Largest model file heft reads, bytes.
pub const MAX_FILE_BYTES: u64 = 1 << 30;
/// Most triangles heft takes.
pub const MAX_TRIANGLES: usize = 10_000_000;

/// Refuses a model file of `bytes` over [`MAX_FILE_BYTES`].
pub(super) fn too_large(path: &Path, bytes: u64) -> Result<()> {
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
        let tris = self.part_triangles(name);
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
