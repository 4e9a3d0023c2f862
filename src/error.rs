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
    /// A value the user gave (a flag of the command line, a field of a
    /// request) is out of range or malformed.
    #[error("invalid {}: {message}", field.name())]
    InvalidInput {
        /// Which value: each front end spells it in its own words (the
        /// command line as its flag, the server as its JSON field).
        field: Field,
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
        /// The model: its name and family, or its family alone.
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
    /// Writing an output failed. The user's situation (exit 2) when the
    /// cause is theirs: a folder that is a file or read-only, no permission,
    /// a full disk, a name that is a folder or a link.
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
        ) || matches!(self, Error::Write { source, .. } if is_users_situation(source))
    }

    /// Shorthand for [`Error::InvalidInput`].
    pub fn invalid(field: impl Into<Field>, message: impl Into<String>) -> Self {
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

/// A value the user gives to heft, whichever front end it comes through.
///
/// The library names the value; the command line spells it as its flag
/// (`--max-mass`), the server as its JSON field (`max_mass_g`), each by an
/// exhaustive match of its own, so a new value cannot reach a user unspelled.
/// [`Field::name`] is the neutral spelling of errors no front end rewrote.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Field {
    /// The target's perceived size, length × width.
    TargetSize,
    /// The target: a size, a template or a 3D model.
    Target,
    /// The controller's outline.
    Outline,
    /// The bound Ω the controller must fit in.
    Bound,
    /// The largest controller, width × length (a bound about the handle).
    MaxSize,
    /// How the target outline becomes the controller's.
    Deform,
    /// The handle of a 3D model: its centre, axis and extent.
    Handle,
    /// The node or part of a 3D model that is the handle.
    HandleNode,
    /// The handle's width × length, mm.
    HandleSize,
    /// The normal of a 3D model's handle plane.
    Normal,
    /// The units of a 3D model.
    Units,
    /// The mass limit, g.
    MaxMass,
    /// The cost's shape weight.
    WShape,
    /// The cost's mass weight.
    WMass,
    /// The smallest square that is cut, mm.
    MinFeature,
    /// The largest carving ratio.
    MaxCarveRatio,
    /// The smallest web between cuts, mm.
    MinWeb,
    /// The margin of cells from the outline and the handle, mm.
    Margin,
    /// The grid's cell size, mm.
    CellSize,
    /// The `lightest` objective's tolerance, mm.
    Tolerance,
    /// The solver's iteration limit.
    MaxIterations,
    /// How the ball fit is made (glue or press).
    Fit,
    /// The weight the sockets hold.
    Weight,
    /// The laser's kerf, mm.
    Kerf,
    /// The laser bed, mm.
    Bed,
    /// The printer.
    Printer,
    /// The fabrication formats to write.
    Formats,
    /// The calibration kit's number of controllers.
    Count,
    /// Simulated participants.
    Participants,
    /// Simulated repetitions per controller.
    Repetitions,
    /// Simulated response noise.
    Noise,
    /// The share of simulated noise that is a participant's bias.
    BiasShare,
    /// Simulated participants filling a kit's responses sheet.
    Simulate,
    /// The address a server listens on.
    Address,
    /// The feature on a plot's vertical axis.
    PlotY,
    /// The value a plot holds its third feature at.
    PlotFixed,
    /// The swing's angular acceleration, rad/s².
    SwingAlpha,
    /// The swing's angular velocity, rad/s.
    SwingOmega,
    /// The least safety factor of the plate under the swing.
    MinSafety,
    /// The largest deflection of the plate under the swing, mm.
    MaxDeflection,
    /// The least first natural frequency of the plate, Hz.
    MinFrequency,
    /// The perception model.
    Model,
    /// Whether the design is mirror-symmetric about the handle axis.
    Symmetry,
    /// The target's lateral offset of its centre of mass, mm.
    TargetOffset,
    /// Anything else, named by whoever found it: a field of a file
    /// (`controller.cells[3]`), an option of one front end only.
    Other(String),
}

impl Field {
    /// The neutral name: the field's name in `design.json` and the API
    /// where it has one.
    pub fn name(&self) -> &str {
        match self {
            Field::TargetSize => "target size",
            Field::Target => "target",
            Field::Outline => "outline",
            Field::Bound => "bound_mm",
            Field::MaxSize => "max_size_mm",
            Field::Deform => "deformation",
            Field::Handle => "handle",
            Field::HandleNode => "handle_node",
            Field::HandleSize => "handle_mm",
            Field::Normal => "handle normal",
            Field::Units => "units",
            Field::MaxMass => "max_mass_g",
            Field::WShape => "w_shape",
            Field::WMass => "w_mass",
            Field::MinFeature => "min_feature_mm",
            Field::MaxCarveRatio => "max_carve_ratio",
            Field::MinWeb => "min_web_mm",
            Field::Margin => "margin_mm",
            Field::CellSize => "cell_size_mm",
            Field::Tolerance => "tolerance_mm",
            Field::MaxIterations => "max_iterations",
            Field::Fit => "fit",
            Field::Weight => "weight",
            Field::Kerf => "kerf_mm",
            Field::Bed => "bed_mm",
            Field::Printer => "printer",
            Field::Formats => "formats",
            Field::Count => "count",
            Field::Participants => "participants",
            Field::Repetitions => "repetitions",
            Field::Noise => "noise",
            Field::BiasShare => "bias_share",
            Field::Simulate => "simulate",
            Field::Address => "address",
            Field::PlotY => "the plot's vertical feature",
            Field::PlotFixed => "the plot's fixed feature",
            Field::SwingAlpha => "alpha_rad_per_s2",
            Field::SwingOmega => "omega_rad_per_s",
            Field::MinSafety => "min_safety",
            Field::MaxDeflection => "max_deflection_mm",
            Field::MinFrequency => "min_frequency_hz",
            Field::Model => "model",
            Field::Symmetry => "symmetry",
            Field::TargetOffset => "offset_mm",
            Field::Other(name) => name.as_str(),
        }
    }
}

impl From<&str> for Field {
    fn from(name: &str) -> Self {
        Field::Other(name.to_string())
    }
}

impl From<String> for Field {
    fn from(name: String) -> Self {
        Field::Other(name)
    }
}

/// Whether an output error is the user's situation, not heft's: a path that
/// is not a folder (or is one where a file goes), no permission, a read-only
/// file system, a full disk or quota, a name that is taken by a folder or
/// by a link heft will not write through.
fn is_users_situation(e: &std::io::Error) -> bool {
    use std::io::ErrorKind as K;
    matches!(
        e.kind(),
        K::PermissionDenied
            | K::ReadOnlyFilesystem
            | K::StorageFull
            | K::QuotaExceeded
            | K::FileTooLarge
            | K::NotADirectory
            | K::IsADirectory
            | K::AlreadyExists
            | K::DirectoryNotEmpty
    )
}
