//! Errors as the command lines tell them: a value the library names by its
//! [`heft::Field`] spelled as the flag that gives it. Shared by `heft` and
//! `heft-bench`.

/// A value of the library's errors, spelled as the flag that gives it.
pub fn flag(field: &heft::Field) -> &str {
    use heft::Field as F;
    match field {
        F::TargetSize => "--target-size",
        F::Target => "--target",
        F::Outline => "--outline",
        F::Bound => "--bound",
        F::MaxSize => "--max-size",
        F::Deform => "--deform",
        F::Handle => "--handle",
        F::HandleNode => "--handle-node",
        F::HandleSize => "--handle-size",
        F::Normal => "--normal",
        F::Units => "--units",
        F::MaxMass => "--max-mass",
        F::WShape => "--w-shape",
        F::WMass => "--w-mass",
        F::MinFeature => "--min-feature",
        F::MinWeb => "--min-web",
        F::Margin => "--margin",
        F::Tolerance => "--tolerance-mm",
        F::Fit => "--fit",
        F::Kerf => "--kerf",
        F::Bed => "--bed",
        F::Printer => "--printer",
        F::Formats => "--formats",
        F::Count => "--count",
        F::Participants => "--participants",
        F::Repetitions => "--repetitions",
        F::Noise => "--noise",
        F::BiasShare => "--bias-share",
        F::Simulate => "--simulate",
        F::Address => "--addr",
        F::PlotY => "--y",
        F::PlotFixed => "--fixed",
        // Values no flag of the command line sets.
        F::MaxCarveRatio | F::CellSize | F::MaxIterations | F::Other(_) => field.name(),
    }
}

/// An error as the command line tells it: every cause of the chain, a
/// value of the library named by its flag ([`flag`]).
pub fn describe(e: &anyhow::Error) -> String {
    e.chain()
        .map(|cause| match cause.downcast_ref::<heft::Error>() {
            Some(heft::Error::InvalidInput { field, message }) => {
                format!("invalid {}: {message}", flag(field))
            }
            _ => cause.to_string(),
        })
        .collect::<Vec<_>>()
        .join(": ")
}
