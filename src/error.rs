//! Typed errors of the heft library.
//!
//! Two kinds, kept apart as ripgrep and lyon do: [`Error::is_user_error`]
//! separates mistakes in what the user gave (a file, a flag, a field; the
//! binary exits with code 2) from failures inside heft (a solver that did not
//! converge, an I/O failure while writing; exit code 1).

use std::path::PathBuf;

/// Result alias of the library.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Everything that can go wrong in heft.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A command-line value or a request field is out of range or malformed.
    #[error("invalid {field}: {message}")]
    InvalidInput {
        /// The flag or field, e.g. `--target-size` or `target.length_mm`.
        field: String,
        /// What was wrong and what was expected.
        message: String,
    },
    /// A user-supplied file could not be read or understood.
    #[error("{}: {message}", path.display())]
    BadFile {
        /// The file.
        path: PathBuf,
        /// Where in the file (field, line) and what was expected.
        message: String,
    },
    /// A name (material, weight, outline, model family) that heft does not know.
    #[error("unknown {kind} '{name}' (known: {known})")]
    UnknownName {
        /// What kind of name: "material", "outline", ...
        kind: &'static str,
        /// The name given.
        name: String,
        /// The names heft knows, comma separated.
        known: String,
    },
    /// The request is consistent but cannot be met (e.g. the lightest design
    /// of the outline is heavier than the mass limit).
    #[error("infeasible request: {0}")]
    Infeasible(String),
    /// A perception model was evaluated outside the domain where it is defined.
    #[error("perception model '{model}': {message}")]
    ModelDomain {
        /// The model's family.
        model: String,
        /// What was out of its domain.
        message: String,
    },
    /// A numerical solver failed; carries its diagnostics.
    #[error("solver failed in {stage} after {iterations} iterations: {reason} (cost {cost:.6e})")]
    Solver {
        /// Which stage of the pipeline.
        stage: String,
        /// Iterations done.
        iterations: usize,
        /// The last accepted cost.
        cost: f64,
        /// Why it stopped.
        reason: String,
    },
    /// Writing an output failed.
    #[error("cannot write {}", path.display())]
    Write {
        /// The output file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// A bug in heft: an invariant did not hold.
    #[error("internal error (a bug in heft): {0}")]
    Internal(String),
}

impl Error {
    /// True for mistakes in what the user gave (exit code 2), false for
    /// failures inside heft or of the machine (exit code 1).
    pub fn is_user_error(&self) -> bool {
        matches!(
            self,
            Error::InvalidInput { .. }
                | Error::BadFile { .. }
                | Error::UnknownName { .. }
                | Error::Infeasible(_)
                | Error::ModelDomain { .. }
        )
    }

    /// Shorthand for [`Error::InvalidInput`].
    pub fn invalid(field: impl Into<String>, message: impl Into<String>) -> Self {
        Error::InvalidInput {
            field: field.into(),
            message: message.into(),
        }
    }

    /// Shorthand for [`Error::BadFile`].
    pub(crate) fn bad_file(path: impl Into<PathBuf>, message: impl Into<String>) -> Self {
        Error::BadFile {
            path: path.into(),
            message: message.into(),
        }
    }
}
