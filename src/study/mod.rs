//! People in the loop: the perception experiment of Fujinawa et al. 2017
//! (Sec. 4.1, the data a model is fitted to) and its user study (Sec. 6.2,
//! Table 3), run from a study folder.
//!
//! - [`options`]: the protocol's numbers, the paper's as defaults.
//! - [`folder`]: `study.json`, made from a kit or from design folders.
//! - [`plan`]: each participant's trials in their random order.
//! - [`record`]: `log.jsonl`, the append-only record, and the data files
//!   derived from it (`responses.csv`, `choices.csv`).
//! - [`runner`]: the live study the server drives (claims, steps, the
//!   trial clock, breaks, the console's actions); [`steps`]: what it
//!   answers and takes.
//! - [`simulate`]: simulated participants.
//! - [`report`]: the user study's confusion matrix and its statistics.
//! - [`protocol`]: the texts of a new study folder.

pub mod folder;
pub mod options;
pub mod plan;
pub mod protocol;
pub mod record;
pub mod report;
pub mod runner;
pub mod simulate;
pub mod steps;

pub use folder::{Study, StudyFile, StudyKind};
pub use options::StudyOptions;
pub use runner::{Runner, Step, StudyError};
