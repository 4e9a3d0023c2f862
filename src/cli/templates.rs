//! `heft templates`: the built-in targets and outlines with their sizes.

use heft::import::templates::listing;

/// Runs `heft templates`.
pub fn run(out: &mut dyn std::io::Write) -> anyhow::Result<()> {
    writeln!(
        out,
        "{:<8} {:<14} {:>10} {:>10} {:>12}  description",
        "kind", "name", "length mm", "width mm", "handle mm"
    )?;
    for t in listing()? {
        writeln!(
            out,
            "{:<8} {:<14} {:>10.0} {:>10.0} {:>12}  {}",
            t.kind, t.name, t.length_mm, t.width_mm, t.handle, t.description
        )?;
    }
    writeln!(out, "use a target with --template NAME (and --bound or --max-size), an outline with --outline NAME")?;
    Ok(())
}
