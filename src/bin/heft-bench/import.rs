//! `heft-bench import`: times importing generated scans
//! ([`heft::import::sample::spoon`], written as binary STL) of growing
//! triangle counts (`--format obj`: as OBJ text, `stl-ascii`: as ASCII STL) — reading, cleaning, the handle frame and the projected
//! outline — each in a fresh process of its own (`heft-bench import-one`),
//! whose peak resident memory it reports, and fits the slope of time and
//! memory over the counts (`t ∝ n^k`). With `--stacked`, the scenes are
//! instanced GLBs of copies stacked on each other
//! ([`heft::import::stacked`]) instead.

use clap::Args;
use heft::import::from_model::{target_from_model, HandleSpec};
use heft::import::model::Model3;
use heft::import::sample::{spoon, to_ascii_stl, to_binary_stl, to_obj, ScanOptions};
use heft::import::stacked::stacked_glb;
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
    /// The scans' file format: `stl` (binary), `stl-ascii` or `obj`.
    #[arg(long, default_value = "stl")]
    pub format: String,
    /// Instead of scans, stacked instanced scenes: the sizes `n` of their
    /// `n × n` node DAGs (`n²` copies of a sphere), comma-separated.
    #[arg(long)]
    pub stacked: Option<String>,
    /// Timed runs per count (each in its own process; the median is shown).
    #[arg(long, default_value_t = 1, allow_negative_numbers = true)]
    pub runs: usize,
}

/// Arguments of `heft-bench import-one`.
#[derive(Debug, Args)]
pub struct ImportOneArgs {
    /// The model to import, its handle centred on the origin along +y with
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

/// The column titles of [`Measured::cells`].
fn measure_header() -> String {
    format!(
        "{:>10} {:>10} {:>10} {:>9} {:>16} {:>9} {:>11}",
        "read s", "outline s", "total s", "peak MB", "unioned", "vertices", "area mm²"
    )
}

impl Measured {
    /// The measures as a table's cells, under [`measure_header`].
    fn cells(&self) -> String {
        format!(
            "{:>10.3} {:>10.3} {:>10.3} {:>9.0} {:>16} {:>9} {:>11.0}",
            self.read_s,
            self.outline_s,
            self.read_s + self.outline_s,
            self.peak_mb,
            format!("{}/{}", self.unioned, self.projected),
            self.vertices,
            self.area_mm2
        )
    }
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

/// The comma-separated counts of `list`, each in `range`, else an error
/// naming `flag` and what the counts are (`what`).
fn counts_in(
    list: &str,
    flag: &str,
    what: &str,
    range: std::ops::RangeInclusive<usize>,
) -> anyhow::Result<Vec<usize>> {
    list.split(',')
        .map(|s| {
            s.trim()
                .parse::<usize>()
                .ok()
                .filter(|n| range.contains(n))
                .ok_or_else(|| {
                    anyhow::anyhow!(
                        "{flag} {s:?}: expected {what} from {} to {}",
                        range.start(),
                        range.end()
                    )
                })
        })
        .collect()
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

/// The median of `runs` imports of `path`, each in its own process.
fn median_of(path: &std::path::Path, runs: usize) -> anyhow::Result<Measured> {
    let mut runs = (0..runs)
        .map(|_| measure(path))
        .collect::<anyhow::Result<Vec<Measured>>>()?;
    runs.sort_by(|a, b| (a.read_s + a.outline_s).total_cmp(&(b.read_s + b.outline_s)));
    Ok(runs[runs.len() / 2])
}

/// `heft-bench import --stacked`: the stacked scenes of DAG sizes `sizes`.
fn run_stacked(sizes: &str, runs: usize, out: &mut dyn std::io::Write) -> anyhow::Result<()> {
    let sizes = counts_in(sizes, "--stacked", "DAG sizes", 1..=316)?;
    let dir = std::env::temp_dir().join(format!("heft-bench-stacked-{}", std::process::id()));
    std::fs::create_dir_all(&dir)?;
    writeln!(
        out,
        "heft-bench import --stacked: n × n node DAGs placing n² copies of a 100-triangle sphere 0.1 mm apart, GLB, each import in its own process, median of {runs} run(s); load average {}",
        crate::load_average()
    )?;
    writeln!(
        out,
        "{:>6} {:>10} {:>9} {}",
        "n",
        "copies",
        "file KB",
        measure_header()
    )?;
    for &n in &sizes {
        let path = dir.join(format!("stacked-{n}.glb"));
        let bytes = stacked_glb(n);
        std::fs::write(&path, &bytes)?;
        let m = median_of(&path, runs)?;
        std::fs::remove_file(&path)?;
        writeln!(
            out,
            "{:>6} {:>10} {:>9.0} {}",
            n,
            n * n,
            bytes.len() as f64 / 1e3,
            m.cells()
        )?;
    }
    std::fs::remove_dir_all(&dir).ok();
    Ok(())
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
    let (write, extension, title): (fn(&Model3) -> Vec<u8>, _, _) = match args.format.as_str() {
        "stl" => (to_binary_stl, "stl", "binary STL"),
        "stl-ascii" => (to_ascii_stl, "stl", "ASCII STL"),
        "obj" => (to_obj, "obj", "OBJ"),
        other => anyhow::bail!("--format {other:?}: expected stl, stl-ascii or obj"),
    };
    if let Some(sizes) = &args.stacked {
        return run_stacked(sizes, args.runs, out);
    }
    let counts = counts_in(
        &args.triangles,
        "--triangles",
        "counts",
        100..=heft::import::model::MAX_TRIANGLES,
    )?;
    let dir = std::env::temp_dir().join(format!("heft-bench-import-{}", std::process::id()));
    std::fs::create_dir_all(&dir)?;
    writeln!(
        out,
        "heft-bench import: generated spoon scans (40 holes, 1 % flipped, jitter a quarter of the spacing, {:.0} % missing), {}, each import in its own process, median of {} run(s); load average {}",
        100.0 * args.missing,
        title,
        args.runs,
        crate::load_average()
    )?;
    writeln!(
        out,
        "{:>10} {:>9} {}",
        "triangles",
        "file MB",
        measure_header()
    )?;
    let (mut times, mut peaks) = (Vec::new(), Vec::new());
    for &n in &counts {
        let model = spoon(&ScanOptions {
            triangles: n,
            missing: args.missing,
            ..ScanOptions::default()
        });
        let path = dir.join(format!("spoon-{n}.{extension}"));
        let bytes = write(&model);
        std::fs::write(&path, &bytes)?;
        let triangles = model.triangles.len();
        drop(model);
        let m = median_of(&path, args.runs)?;
        std::fs::remove_file(&path)?;
        let total = m.read_s + m.outline_s;
        writeln!(
            out,
            "{:>10} {:>9.1} {}",
            triangles,
            bytes.len() as f64 / 1e6,
            m.cells()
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
