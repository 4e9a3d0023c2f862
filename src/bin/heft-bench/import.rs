//! `heft-bench import`: times importing generated scans
//! ([`heft::import::sample::spoon`], written as binary STL) of growing
//! triangle counts — reading, cleaning, the handle frame and the projected
//! outline — each in a fresh process of its own (`heft-bench import-one`),
//! whose peak resident memory it reports, and fits the slope of time and
//! memory over the counts (`t ∝ n^k`).

use clap::Args;
use heft::import::from_model::{target_from_model, HandleSpec};
use heft::import::model::Model3;
use heft::import::sample::{spoon, to_binary_stl, ScanOptions};
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `heft-bench import`.
#[derive(Debug, Args)]
pub struct BenchImportArgs {
    /// Triangle counts of the generated scans, comma-separated.
    #[arg(long, default_value = "10000,100000,300000,1000000,3000000")]
    pub triangles: String,
    /// Fraction of the triangles missing at random (besides the 40 holes).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub missing: f64,
    /// Timed runs per count (each in its own process; the median is shown).
    #[arg(long, default_value_t = 1, allow_negative_numbers = true)]
    pub runs: usize,
}

/// Arguments of `heft-bench import-one`.
#[derive(Debug, Args)]
pub struct ImportOneArgs {
    /// The STL to import, its handle centred on the origin along +y with
    /// the plate's normal +z.
    pub path: PathBuf,
}

/// One import's measures.
#[derive(Debug, Clone, Copy)]
struct Measured {
    read_s: f64,
    outline_s: f64,
    peak_mb: f64,
    vertices: usize,
    projected: usize,
    unioned: usize,
    area_mm2: f64,
}

/// Runs `heft-bench import-one`: imports the file and prints its measures
/// on one line.
pub fn run_one(args: &ImportOneArgs, out: &mut dyn std::io::Write) -> anyhow::Result<()> {
    let t = Instant::now();
    let model = Model3::load(&args.path, None)?;
    let read_s = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let target = target_from_model(&model, &HandleSpec::model_frame(), 1.0, None, "scan")?;
    let outline_s = t.elapsed().as_secs_f64();
    for w in model.warnings.iter().chain(&target.warnings) {
        eprintln!("heft-bench: warning: {w}");
    }
    let area = heft::geometry::AreaMoments::of_ring(&target.outline.ring).area_mm2;
    writeln!(
        out,
        "{read_s} {outline_s} {} {} {} {} {area}",
        peak_kib().unwrap_or(0),
        target.outline.ring.len(),
        target.projected_triangles,
        target.unioned_triangles
    )?;
    Ok(())
}

/// This process's peak resident memory (`VmHWM`), KiB.
fn peak_kib() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

/// Imports `path` in a fresh `heft-bench import-one`.
fn measure(path: &std::path::Path) -> anyhow::Result<Measured> {
    let exe = std::env::current_exe()?;
    let child = std::process::Command::new(exe)
        .arg("import-one")
        .arg(path)
        .output()?;
    let stderr = String::from_utf8_lossy(&child.stderr);
    if std::env::var_os("HEFT_BENCH_WARNINGS").is_some() {
        eprint!("{stderr}");
    }
    anyhow::ensure!(
        child.status.success(),
        "import of {} failed: {}",
        path.display(),
        stderr.trim()
    );
    let text = String::from_utf8(child.stdout)?;
    let w: Vec<&str> = text.split_whitespace().collect();
    anyhow::ensure!(w.len() == 7, "import-one printed {text:?}");
    let real = |k: usize| w[k].parse::<f64>();
    let count = |k: usize| w[k].parse::<usize>();
    Ok(Measured {
        read_s: real(0)?,
        outline_s: real(1)?,
        peak_mb: real(2)? * 1024.0 / 1e6,
        vertices: count(3)?,
        projected: count(4)?,
        unioned: count(5)?,
        area_mm2: real(6)?,
    })
}

/// The least-squares slope of `ln y` over `ln x`.
fn slope(points: &[(f64, f64)]) -> f64 {
    let n = points.len() as f64;
    let (lx, ly): (Vec<f64>, Vec<f64>) = points.iter().map(|&(x, y)| (x.ln(), y.ln())).unzip();
    let (mx, my) = (lx.iter().sum::<f64>() / n, ly.iter().sum::<f64>() / n);
    let sxy: f64 = lx.iter().zip(&ly).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = lx.iter().map(|x| (x - mx) * (x - mx)).sum();
    sxy / sxx
}

/// Runs `heft-bench import`.
pub fn run(args: &BenchImportArgs, out: &mut dyn std::io::Write) -> anyhow::Result<()> {
    anyhow::ensure!(
        (1..=20).contains(&args.runs),
        "--runs {}: expected 1 to 20",
        args.runs
    );
    anyhow::ensure!(
        (0.0..0.95).contains(&args.missing),
        "--missing {}: expected a fraction from 0 to 0.95",
        args.missing
    );
    let counts = args
        .triangles
        .split(',')
        .map(|s| {
            s.trim()
                .parse::<usize>()
                .ok()
                .filter(|n| (100..=heft::import::model::MAX_TRIANGLES).contains(n))
                .ok_or_else(|| {
                    anyhow::anyhow!(
                        "--triangles {s:?}: expected counts from 100 to {}",
                        heft::import::model::MAX_TRIANGLES
                    )
                })
        })
        .collect::<anyhow::Result<Vec<usize>>>()?;
    let dir = std::env::temp_dir().join(format!("heft-bench-import-{}", std::process::id()));
    std::fs::create_dir_all(&dir)?;
    writeln!(
        out,
        "heft-bench import: generated spoon scans (40 holes, 1 % flipped, jitter a quarter of the spacing, {:.0} % missing), binary STL, each import in its own process, median of {} run(s); load average {}",
        100.0 * args.missing,
        args.runs,
        crate::load_average()
    )?;
    writeln!(
        out,
        "{:>10} {:>9} {:>10} {:>10} {:>10} {:>9} {:>10} {:>9} {:>11}",
        "triangles",
        "file MB",
        "read s",
        "outline s",
        "total s",
        "peak MB",
        "unioned",
        "vertices",
        "area mm²"
    )?;
    let (mut times, mut peaks) = (Vec::new(), Vec::new());
    for &n in &counts {
        let model = spoon(&ScanOptions {
            triangles: n,
            missing: args.missing,
            ..ScanOptions::default()
        });
        let path = dir.join(format!("spoon-{n}.stl"));
        let bytes = to_binary_stl(&model);
        std::fs::write(&path, &bytes)?;
        let triangles = model.triangles.len();
        drop(model);
        let mut runs = (0..args.runs)
            .map(|_| measure(&path))
            .collect::<anyhow::Result<Vec<Measured>>>()?;
        std::fs::remove_file(&path)?;
        runs.sort_by(|a, b| (a.read_s + a.outline_s).total_cmp(&(b.read_s + b.outline_s)));
        let m = runs[runs.len() / 2];
        let total = m.read_s + m.outline_s;
        writeln!(
            out,
            "{:>10} {:>9.1} {:>10.3} {:>10.3} {:>10.3} {:>9.0} {:>10} {:>9} {:>11.0}",
            triangles,
            bytes.len() as f64 / 1e6,
            m.read_s,
            m.outline_s,
            total,
            m.peak_mb,
            format!("{}/{}", m.unioned, m.projected),
            m.vertices,
            m.area_mm2
        )?;
        times.push((triangles as f64, total));
        peaks.push((triangles as f64, m.peak_mb));
    }
    std::fs::remove_dir_all(&dir).ok();
    if counts.len() >= 2 {
        writeln!(
            out,
            "slope over {}..{} triangles: time ∝ n^{:.2}, peak memory ∝ n^{:.2}",
            times[0].0,
            times[times.len() - 1].0,
            slope(&times),
            slope(&peaks)
        )?;
    }
    Ok(())
}
