//! heft: computational design of hand-held VR controllers that feel like the
//! virtual object they stand for (haptic shape illusion; Fujinawa, Yoshida,
//! Koyama, Narumi, Tanikawa, Hirose, VRST 2017).
//!
//! # The API
//!
//! What a front end needs:
//!
//! - [`app`], the application service: a cold design, a design session (what
//!   `heft serve` keeps per page), the kit, the deformation, check and
//!   export, the paper-consistent prior and the simulated Table 3. The CLI
//!   and the server only translate into it and out of it.
//! - [`document`], the contract: `design.json` read, validated and written.
//! - The readers and writers: [`import`] (target models, templates),
//!   [`fabricate`] (manufacturability checks and the fabrication files),
//!   [`preview`], [`report`], [`plot`], [`io`] (atomic writes), [`parse`].
//! - The catalogues and values the options name: [`material`], [`printer`],
//!   [`outline`], [`perception`] (models, fitting, the calibration data).
//! - [`error`]: typed errors naming a [`Field`] each front end spells.
//! - [`study`]: the perception experiment and the user study run with
//!   people (the plan, the record, the live runner `heft serve` drives,
//!   simulated participants, the user study's report).
//! - [`serve`]: the server itself.
//!
//! The design core is public for the benches and the research scripts, at
//! the level they drive it: [`design`] (a request, its options and run, the
//! warm session, the grid and cell states), [`deform`] (the deformation and
//! its options), [`assemble`] (an optimized run into a document),
//! [`geometry`], [`mass`] and [`kit`]. The solvers, the stages and the
//! numerical helpers are the crate's own.
//!
//! Layers, each using only those below it (checked by `tests/it/layers.rs`):
//! `error`; `io`, `parse`, `limits`; `geometry`; `material`, `printer`;
//! `mass`; `outline`; `document`; `perception`; `import`; `deform`;
//! `design`; `assemble`; `fabricate`; `preview`, `report`, `kit`, `plot`;
//! `app`; `study`; `serve`; the binaries' `cli`.

#![warn(missing_docs)]

pub mod app;
pub mod assemble;
pub mod deform;
pub mod design;
pub mod document;
pub mod error;
pub mod fabricate;
pub mod geometry;
pub mod import;
pub mod io;
pub mod kit;
pub(crate) mod limits;
pub mod mass;
pub mod material;
pub(crate) mod num;
pub mod outline;
pub mod parse;
pub mod perception;
pub mod plot;
pub mod preview;
pub mod printer;
pub mod report;
pub(crate) mod rng;
pub mod serve;
pub(crate) mod sparse;
pub mod structure;
pub mod study;

pub use error::{Error, Field, Result};
