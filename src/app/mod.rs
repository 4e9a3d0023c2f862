//! The application API: what the command line (and any other front end)
//! calls. Each function takes a typed request, validates all of it before
//! computing anything, and returns typed results with the warnings to show;
//! nothing here prints or parses command-line text.

pub mod deform;
pub mod design;
pub mod export;
pub mod files;
pub mod kit;
pub mod paper_prior;
pub mod session;
pub mod structure;
pub mod table3;
pub mod target;

pub use design::{design, design_with_files, DesignSpec, Designed};
pub use export::{
    check, check_and_render, render_checked, CheckSpec, Checked, FilesRequest, Prerendered,
};
pub use session::{DesignSession, SessionDesigned, SessionRequest, DEFAULT_BOUND};
pub use target::{
    resolve_target, resolve_target_for, BoundSpec, DeformKind, ResolvedTarget, TargetSpec,
};
