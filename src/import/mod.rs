//! Targets: the virtual object a controller stands for, from a built-in
//! template or a 3D model (OBJ, STL, glTF/GLB), with its handle frame and the
//! projected, symmetrized outline ([`from_model`]).

mod buckets;
pub mod from_model;
mod gltf_file;
pub mod handle_guess;
pub(crate) mod mesh;
pub mod model;
mod obj;
pub mod sample;
pub mod silhouette;
mod soup;
pub mod stacked;
mod stl;
mod stl_ascii;
pub mod templates;
