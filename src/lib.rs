//! heft: computational design of hand-held VR controllers that feel like the
//! virtual object they stand for (haptic shape illusion; Fujinawa, Yoshida,
//! Koyama, Narumi, Tanikawa, Hirose, VRST 2017).
//!
//! Layers, each using only those below it: `geometry`, `material`, `mass`;
//! `perception`, `target`; `design`; `preview`, `report`; `app`; `serve`;
//! the `cli`.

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
pub mod limits;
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
pub mod rng;
pub mod serve;
pub mod sparse;

pub use error::{Error, Field, Result};
