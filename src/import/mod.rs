//! Targets: the virtual object a controller stands for, from a built-in
//! template or a 3D model (OBJ, STL, glTF/GLB), with its handle frame and the
//! projected, symmetrized outline ([`from_model`]).

pub mod from_model;
pub mod mesh;
pub mod templates;
