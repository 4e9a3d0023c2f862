//! `heft-bench design`: times the whole of `heft design` per stage over repeated
//! runs, then writing each fabrication format of the result (in memory, no
//! disk), and prints the median, minimum and maximum of each.

use crate::inputs::{design_with_files_from, DesignInputs};
use clap::Args;
use std::time::Duration;

/// Arguments of `heft-bench design`.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// What to design.
    #[command(flatten)]
    pub inputs: DesignInputs,
    /// Timed runs (after one warm-up run).
    #[arg(long, default_value_t = 15, allow_negative_numbers = true)]
    pub runs: usize,
    /// Also time writing these formats of the design (comma separated, `all`, or `none`).
    #[arg(long, default_value = "all")]
    pub formats: String,
}

fn describe(i: &DesignInputs) -> String {
    let target = match (&i.target_size, &i.template, &i.target) {
        (Some(s), _, _) => format!("--target-size {s}"),
        (_, Some(t), _) => format!("--template {t}"),
        (_, _, Some(p)) => format!("--target {}", p.display()),
        _ => "(no target)".into(),
    };
    let bound = i
        .bound
        .as_ref()
        .map(|b| format!(" --bound {b}"))
        .or(i.max_size.as_ref().map(|m| format!(" --max-size {m}")))
        .unwrap_or_default();
    let default = if i.target_size.is_some() {
        "paper-frame"
    } else {
        "(the deformed target)"
    };
    let model = i
        .model
        .as_ref()
        .map(|m| format!(" --model {}", m.display()))
        .unwrap_or_default();
    format!(
        "{target}{bound} --outline {}{model}",
        i.outline.as_deref().unwrap_or(default)
    )
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

/// Median, minimum and maximum in ms.
pub fn summary(mut v: Vec<Duration>) -> (f64, f64, f64) {
    v.sort();
    let n = v.len();
    let median = if n % 2 == 1 {
        ms(v[n / 2])
    } else {
        (ms(v[n / 2 - 1]) + ms(v[n / 2])) / 2.0
    };
    (median, ms(v[0]), ms(v[n - 1]))
}

/// Runs `heft-bench design`.
pub fn run(args: &BenchArgs, out: &mut dyn std::io::Write) -> anyhow::Result<()> {
    anyhow::ensure!(
        (1..=10_000).contains(&args.runs),
        "--runs {}: expected 1 to 10000",
        args.runs
    );
    design_with_files_from(&args.inputs, None, Default::default(), None)?;
    let mut stages: [Vec<Duration>; 8] = Default::default();
    for _ in 0..args.runs {
        let t = std::time::Instant::now();
        let r = design_with_files_from(&args.inputs, None, Default::default(), None)?;
        let total = t.elapsed();
        let tm = r.timings;
        for (k, d) in [
            tm.grid,
            tm.placement,
            tm.carving,
            tm.refine,
            tm.reach,
            tm.assemble,
            tm.structure,
            total,
        ]
        .into_iter()
        .enumerate()
        {
            stages[k].push(d);
        }
    }
    writeln!(
        out,
        "heft-bench design: {}, {} runs (the total includes loading the target and any cage deformation)",
        describe(&args.inputs),
        args.runs
    )?;
    let names = [
        "grid + cell states",
        "weight placement",
        "inner carving",
        "flip refinement",
        "reachable ranges",
        "assemble",
        "structure (analyses, strengthening)",
        "total (incl. loading inputs)",
    ];
    table(out, "stage", names.into_iter().zip(stages))?;
    if args.formats != "none" {
        time_formats(args, out)?;
        time_design_and_files(args, out)?;
    }
    Ok(())
}

/// Times the design with its checked files in memory, as `heft design
/// --formats` makes them: the files rendered after the design, and
/// rendered while its structure is analysed.
fn time_design_and_files(args: &BenchArgs, out: &mut dyn std::io::Write) -> anyhow::Result<()> {
    let formats = heft::fabricate::parse_formats(&args.formats)?;
    let options = heft_formats::ExportOptions::default();
    let spec = heft::app::CheckSpec::default();
    let mut times: [Vec<Duration>; 2] = Default::default();
    for _ in 0..args.runs {
        for (k, ahead) in [false, true].into_iter().enumerate() {
            let t = std::time::Instant::now();
            let files = ahead.then_some(heft::app::FilesRequest {
                formats: &formats,
                options: &options,
                checks: &spec,
            });
            let mut r = design_with_files_from(&args.inputs, None, Default::default(), files)?;
            let known = r.analysis.as_ref().map(|a| &a.structure);
            let (checked, files) = heft::app::check_and_render(
                &r.design,
                &spec,
                &formats,
                &options,
                known,
                r.prerendered.take(),
            )?;
            std::hint::black_box((checked, files?));
            times[k].push(t.elapsed());
        }
    }
    table(
        out,
        "design + checked files (in memory)",
        ["files after the design", "files during its analysis"]
            .into_iter()
            .zip(times),
    )
}

/// Times each of `args.formats` written in memory, the checks, and the
/// checks with the files on two threads, over `args.runs` runs.
fn time_formats(args: &BenchArgs, out: &mut dyn std::io::Write) -> anyhow::Result<()> {
    let formats = heft::fabricate::parse_formats(&args.formats)?;
    let designed = design_with_files_from(&args.inputs, None, Default::default(), None)?;
    let (design, known) = (designed.design, designed.analysis.map(|a| a.structure));
    let options = heft_formats::ExportOptions::default();
    let n = formats.len();
    let mut times: Vec<Vec<Duration>> = vec![Vec::new(); n + 3];
    let spec = heft::app::CheckSpec::default();
    for _ in 0..args.runs {
        let all = std::time::Instant::now();
        let part = heft::fabricate::build_part(&design);
        for (k, f) in formats.iter().enumerate() {
            let t = std::time::Instant::now();
            let files = heft::fabricate::render(&part, &[f], &options)?;
            std::hint::black_box(files);
            times[k].push(t.elapsed());
        }
        times[n].push(all.elapsed());
        // The checks alone, on the design's own analysis, and the checks
        // with the files on two threads, as `heft design` and `heft
        // export` run them.
        let t = std::time::Instant::now();
        std::hint::black_box(heft::fabricate::checks::run_all_with(
            &design,
            &part,
            spec.options(&design)?,
            known.as_ref(),
        ));
        times[n + 1].push(t.elapsed());
        let t = std::time::Instant::now();
        let (checked, files) =
            heft::app::check_and_render(&design, &spec, &formats, &options, known.as_ref(), None)?;
        std::hint::black_box((checked, files?));
        times[n + 2].push(t.elapsed());
    }
    let labels: Vec<String> = formats
        .iter()
        .map(|f| f.to_string())
        .chain([
            "all formats + part".to_string(),
            "checks".to_string(),
            "checks + all formats, two threads".to_string(),
        ])
        .collect();
    table(
        out,
        "export (in memory)",
        labels.iter().map(String::as_str).zip(times),
    )
}

/// A table of timings: the `heading` of its first column, then a row per
/// `(name, times)` with their median, minimum and maximum, ms.
fn table<'a>(
    out: &mut dyn std::io::Write,
    heading: &str,
    rows: impl IntoIterator<Item = (&'a str, Vec<Duration>)>,
) -> anyhow::Result<()> {
    writeln!(
        out,
        "{:<34} {:>10} {:>10} {:>10}",
        heading, "median ms", "min ms", "max ms"
    )?;
    for (name, v) in rows {
        let (med, lo, hi) = summary(v);
        writeln!(out, "{name:<34} {med:>10.2} {lo:>10.2} {hi:>10.2}")?;
    }
    Ok(())
}
