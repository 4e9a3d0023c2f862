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
        F::CellSize => "--cell-size",
        F::Tolerance => "--tolerance-mm",
        F::Fit => "--fit",
        F::Weight => "--weight",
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
        F::SwingAlpha => "--swing-alpha",
        F::SwingOmega => "--swing-omega",
        F::MinSafety => "--min-safety",
        F::MaxDeflection => "--max-deflection",
        F::MinFrequency => "--min-frequency",
        F::Model => "--model",
        F::Symmetry => "--symmetry",
        F::TargetOffset => "--target-offset",
        // Values no flag of the command line sets.
        F::MaxCarveRatio | F::MaxIterations | F::Other(_) => field.name(),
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

/// Runs `f`, turning a panic inside it into an internal error that keeps
/// the panic's place and message (not printed as a panic with a backtrace):
/// a panic is a bug in heft, reported like any other.
pub fn catching_panics(f: impl FnOnce() -> anyhow::Result<()>) -> anyhow::Result<()> {
    let panicked = std::sync::Arc::new(std::sync::Mutex::new(String::new()));
    let previous = std::panic::take_hook();
    {
        let panicked = std::sync::Arc::clone(&panicked);
        std::panic::set_hook(Box::new(move |info| {
            if let Ok(mut m) = panicked.lock() {
                *m = info.to_string();
            }
        }));
    }
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(f));
    std::panic::set_hook(previous);
    result.unwrap_or_else(|_| {
        let what = panicked.lock().map(|m| m.clone()).unwrap_or_default();
        let what = what.lines().collect::<Vec<_>>().join(" ");
        Err(anyhow::Error::new(heft::Error::Internal(format!(
            "heft stopped on an unexpected condition ({what}); please report it with the command and its inputs"
        ))))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panic_becomes_an_internal_error_with_its_message() {
        let e = catching_panics(|| panic!("index 7 out of range")).unwrap_err();
        let h = e.downcast_ref::<heft::Error>().unwrap();
        assert!(!h.is_user_error());
        assert!(e.to_string().contains("index 7 out of range"), "{e}");
    }
}
