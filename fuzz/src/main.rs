//! `heft-fuzz`: a mutation fuzzer on stable Rust for every way a file enters
//! heft (OBJ, STL, glTF/GLB, outline JSON and SVG, design.json, model JSON,
//! materials TOML, responses and controllers CSV, a study's study.json and
//! its record).
//!
//! Each execution writes one input to a private folder and calls the same
//! loader the command line calls (`Model3::load`, `Design::load`, …), so
//! file limits and path handling are exercised too. Inputs come from the
//! seed corpus in `fuzz/corpus/<target>/`, mutated by stacked byte-level and
//! token-level edits (bit flips, interesting bytes and numbers, deletions,
//! insertions, duplications, splices, truncations); an input whose outcome (the
//! error message with its digits removed) is new joins the corpus, a cheap
//! stand-in for coverage feedback.
//!
//! A panic is caught, its input saved under `fuzz/artifacts/` and counted; an
//! execution running longer than [`HANG_SECONDS`] is saved and ends the run.
//! The report gives executions, panics, hangs, the slowest execution and the
//! peak resident memory (`VmHWM`).
//!
//! ```text
//! heft-fuzz <target> [--execs N] [--seconds S] [--seed K]
//! heft-fuzz list
//! ```

use std::collections::HashSet;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// An execution longer than this is a hang, s.
const HANG_SECONDS: u64 = 10;
/// Largest input the mutator makes, bytes.
const MAX_INPUT_BYTES: usize = 64 * 1024;
/// Most inputs kept in the corpus.
const MAX_CORPUS: usize = 512;

/// A fuzz target: its name, the file name an input is written to, and the
/// loader that reads it (`Err` is a refused input, which is fine).
struct Target {
    name: &'static str,
    file: &'static str,
    load: fn(&Path, &Path) -> Result<(), String>,
}

fn err<T, E: std::fmt::Display>(r: Result<T, E>) -> Result<(), String> {
    r.map(|_| ()).map_err(|e| e.to_string())
}

/// Loads a model and makes its target outline (the projection's union),
/// the handle at the origin along +y with the plate's normal +z.
fn load_model(p: &Path, _: &Path) -> Result<(), String> {
    use heft::import::from_model::{target_from_model, HandleSpec};
    let model = heft::import::model::Model3::load(p, None).map_err(|e| e.to_string())?;
    let spec = HandleSpec::Explicit {
        point: [0.0, 0.0, 0.0],
        axis: [0.0, 1.0, 0.0],
        normal: [0.0, 0.0, 1.0],
    };
    err(target_from_model(
        &model,
        &spec,
        model.mm_per_unit,
        None,
        "fuzz",
    ))
}

/// A request to `heft serve`'s API: the input's first line is
/// `METHOD PATH[?QUERY]`, the rest its body. Design requests are parsed
/// (their bodies) but not run: the optimizer is not the target here.
fn serve_request(p: &Path, _: &Path) -> Result<(), String> {
    use heft::serve::api::{handle, Method, Request};
    let bytes = std::fs::read(p).map_err(|e| e.to_string())?;
    let split = bytes
        .iter()
        .position(|&b| b == b'\n')
        .unwrap_or(bytes.len());
    let head = String::from_utf8_lossy(&bytes[..split]).to_string();
    let body = bytes.get(split + 1..).unwrap_or(&[]);
    let (method, url) = head.split_once(' ').unwrap_or(("GET", &head));
    let (path, query) = url.split_once('?').unwrap_or((url, ""));
    let method = match method {
        "GET" => Method::Get,
        "POST" => Method::Post,
        "DELETE" => Method::Delete,
        _ => Method::Other,
    };
    if let Err(e) = heft::serve::body::parse::<heft::serve::body::DesignBody>(body, "design") {
        if path.ends_with("/design") {
            return Err(e.to_string());
        }
    }
    let state = heft::serve::State::new(heft::serve::ServeOptions::default());
    let id = state.open();
    let path = path.replace("{id}", &id);
    if path.ends_with("/design") {
        return Ok(());
    }
    let reply = handle(
        &state,
        &Request {
            method,
            path: &path,
            query,
            body,
            // The type a client sends with such a body, so the routes read it.
            content_type: Some(heft::serve::client::content_type_of(body)),
        },
    );
    // A 500 is a bug; the fuzzer reports panics, so it is made one here.
    assert!(
        reply.status < 500,
        "status {}: {}",
        reply.status,
        String::from_utf8_lossy(&reply.body)
    );
    if reply.status >= 400 {
        return Err(String::from_utf8_lossy(&reply.body).into_owned());
    }
    Ok(())
}

/// The registry of targets.
const TARGETS: &[Target] = &[
    Target {
        name: "obj",
        file: "input.obj",
        load: load_model,
    },
    Target {
        name: "stl",
        file: "input.stl",
        load: load_model,
    },
    Target {
        name: "gltf",
        file: "input.gltf",
        load: load_model,
    },
    Target {
        name: "glb",
        file: "input.glb",
        load: load_model,
    },
    Target {
        name: "outline-json",
        file: "input.json",
        load: |p, _| {
            err(heft::outline::Outline::resolve(
                &p.display().to_string(),
                None,
            ))
        },
    },
    Target {
        name: "outline-svg",
        file: "input.svg",
        load: |p, _| {
            err(heft::outline::Outline::resolve(
                &p.display().to_string(),
                None,
            ))
        },
    },
    Target {
        name: "design-json",
        file: "design.json",
        load: |p, _| err(heft::document::Design::load(p)),
    },
    Target {
        name: "model-json",
        file: "model.json",
        load: |p, _| err(heft::perception::Model::load(p)),
    },
    Target {
        name: "materials-toml",
        file: "materials.toml",
        load: |p, _| err(heft::material::Catalog::with_user_file(p)),
    },
    Target {
        name: "responses-csv",
        file: "responses.csv",
        // Joined with the seed controllers file, kept valid beside it.
        load: |p, dir| {
            err(heft::perception::data::load_responses(
                p,
                Some(&dir.join("controllers.csv")),
            ))
        },
    },
    Target {
        name: "serve-request",
        file: "request.txt",
        load: serve_request,
    },
    Target {
        name: "controllers-csv",
        file: "controllers.csv",
        load: |p, _| err(heft::perception::data::load_controllers(p)),
    },
    Target {
        name: "study-json",
        file: "study.json",
        load: |_, dir| err(heft::study::Study::open(dir)),
    },
    Target {
        name: "study-log",
        file: "log.jsonl",
        // Read as a report reads it, then as the server opens it.
        load: |_, dir| {
            err(heft::study::record::read(dir))?;
            err(heft::study::record::Record::open(dir)
                .map(|(_, lines)| heft::study::record::replay(&lines)))
        },
    },
];

/// xorshift64* (Vigna 2016).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    /// Uniform in `0..n` (`n > 0`).
    fn below(&mut self, n: usize) -> usize {
        usize::try_from(self.next() % (n.max(1) as u64)).unwrap_or(0)
    }
}

const INTERESTING_BYTES: &[u8] = b"\x00\xff\x7f\x80-+.eE0123456789\"[]{},:;/%\\\n \tx\xc3";
const INTERESTING_NUMBERS: &[&str] = &[
    "0",
    "-0",
    "-1",
    "1",
    "1e308",
    "-1e308",
    "1e-300",
    "NaN",
    "inf",
    "-inf",
    "4294967295",
    "4294967296",
    "18446744073709551616",
    "99999999999999999999",
    "0.5",
    "-2147483648",
    "1e9",
];
const INTERESTING_U32: &[u32] = &[
    0,
    1,
    2,
    3,
    4,
    12,
    0xff,
    0xffff,
    0x7fff_ffff,
    0x8000_0000,
    0xffff_ffff,
];

/// One random edit of `input`; `other` is another corpus entry to splice.
fn mutate_once(input: &mut Vec<u8>, other: &[u8], rng: &mut Rng) {
    let n = input.len();
    match rng.below(9) {
        0 if n > 0 => {
            let i = rng.below(n);
            input[i] ^= 1 << rng.below(8);
        }
        1 if n > 0 => {
            let i = rng.below(n);
            input[i] = INTERESTING_BYTES[rng.below(INTERESTING_BYTES.len())];
        }
        2 if n > 1 => {
            let at = rng.below(n);
            let len = (1 + rng.below(16)).min(n - at);
            input.drain(at..at + len);
        }
        3 => {
            let at = rng.below(n + 1);
            let len = 1 + rng.below(16);
            let bytes: Vec<u8> = (0..len)
                .map(|_| INTERESTING_BYTES[rng.below(INTERESTING_BYTES.len())])
                .collect();
            input.splice(at..at, bytes);
        }
        4 if n > 1 => {
            let from = rng.below(n);
            let len = (1 + rng.below(256)).min(n - from);
            let chunk = input[from..from + len].to_vec();
            let at = rng.below(n + 1);
            input.splice(at..at, chunk);
        }
        5 if !other.is_empty() => {
            let cut = rng.below(n + 1);
            let from = rng.below(other.len());
            input.truncate(cut);
            input.extend_from_slice(&other[from..]);
        }
        6 => {
            // Replace a number in text with an interesting one.
            let starts: Vec<usize> = (0..n)
                .filter(|&i| {
                    input[i].is_ascii_digit() && (i == 0 || !input[i - 1].is_ascii_alphanumeric())
                })
                .collect();
            if !starts.is_empty() {
                let a = starts[rng.below(starts.len())];
                let mut b = a;
                while b < n && (input[b].is_ascii_digit() || b".eE-+".contains(&input[b])) {
                    b += 1;
                }
                let num = INTERESTING_NUMBERS[rng.below(INTERESTING_NUMBERS.len())];
                input.splice(a..b, num.bytes());
            }
        }
        7 if n >= 4 => {
            // An interesting little-endian u32 at an aligned offset (binary formats).
            let at = rng.below(n / 4) * 4;
            let v = INTERESTING_U32[rng.below(INTERESTING_U32.len())].to_le_bytes();
            input[at..at + 4].copy_from_slice(&v);
        }
        8 if n > 0 => input.truncate(rng.below(n)),
        _ => input.push(INTERESTING_BYTES[rng.below(INTERESTING_BYTES.len())]),
    }
    input.truncate(MAX_INPUT_BYTES);
}

/// The outcome's shape: the first words of the message, letters only (the
/// folder removed), so that inputs differing only in quoted bytes or numbers
/// are one outcome.
fn outcome(r: &Result<(), String>, dir: &Path) -> String {
    match r {
        Ok(()) => "ok".into(),
        Err(m) => m
            .replace(&dir.display().to_string(), "")
            .split_whitespace()
            .take(8)
            .map(|w| {
                w.chars()
                    .filter(|c| c.is_ascii_alphabetic())
                    .collect::<String>()
            })
            .collect::<Vec<_>>()
            .join(" "),
    }
}

/// Peak resident memory of this process, kB.
fn peak_rss_kb() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

struct Options {
    target: String,
    execs: Option<u64>,
    seconds: Option<f64>,
    seed: u64,
}

fn parse_args() -> Result<Options, String> {
    let mut args = std::env::args().skip(1);
    let target = args
        .next()
        .ok_or("usage: heft-fuzz <target>|list [--execs N] [--seconds S] [--seed K]")?;
    let mut o = Options {
        target,
        execs: None,
        seconds: None,
        seed: 1,
    };
    while let Some(flag) = args.next() {
        let value = args.next().ok_or(format!("{flag} needs a value"))?;
        match flag.as_str() {
            "--execs" => o.execs = Some(value.parse().map_err(|e| format!("--execs: {e}"))?),
            "--seconds" => {
                o.seconds = Some(value.parse().map_err(|e| format!("--seconds: {e}"))?);
            }
            "--seed" => o.seed = value.parse().map_err(|e| format!("--seed: {e}"))?,
            other => return Err(format!("unknown flag {other}")),
        }
    }
    if o.execs.is_none() && o.seconds.is_none() {
        o.execs = Some(10_000);
    }
    Ok(o)
}

fn main() -> std::process::ExitCode {
    match run() {
        Ok(true) => std::process::ExitCode::SUCCESS,
        Ok(false) => std::process::ExitCode::from(1),
        Err(e) => {
            eprintln!("heft-fuzz: {e}");
            std::process::ExitCode::from(2)
        }
    }
}

/// Runs one target; `Ok(false)` when it found a panic.
fn run() -> Result<bool, String> {
    let o = parse_args()?;
    if o.target == "list" {
        for t in TARGETS {
            println!("{}", t.name);
        }
        return Ok(true);
    }
    let target = TARGETS
        .iter()
        .find(|t| t.name == o.target)
        .ok_or_else(|| format!("unknown target '{}' (see `heft-fuzz list`)", o.target))?;
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let seeds_dir = root.join("corpus").join(target.name);
    let mut corpus: Vec<Vec<u8>> = std::fs::read_dir(&seeds_dir)
        .map_err(|e| format!("{}: {e}", seeds_dir.display()))?
        .filter_map(|e| e.ok())
        .filter(|e| e.path().is_file())
        .filter_map(|e| std::fs::read(e.path()).ok())
        .collect();
    if corpus.is_empty() {
        return Err(format!("no seeds in {}", seeds_dir.display()));
    }
    let base = if Path::new("/dev/shm").is_dir() {
        PathBuf::from("/dev/shm")
    } else {
        std::env::temp_dir()
    };
    let dir = base.join(format!("heft-fuzz-{}-{}", target.name, std::process::id()));
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    if target.name == "responses-csv" {
        let seed = root.join("corpus/controllers-csv/controllers.csv");
        std::fs::copy(&seed, dir.join("controllers.csv"))
            .map_err(|e| format!("{}: {e}", seed.display()))?;
    }
    let input_path = dir.join(target.file);

    // Panics are caught; the hook keeps the last message instead of printing.
    let last_panic = Arc::new(Mutex::new(String::new()));
    {
        let last = Arc::clone(&last_panic);
        std::panic::set_hook(Box::new(move |info| {
            if let Ok(mut m) = last.lock() {
                *m = info.to_string();
            }
        }));
    }
    // The watchdog: an execution over HANG_SECONDS saves its input and ends the run.
    let started_ms = Arc::new(AtomicU64::new(0));
    let done = Arc::new(AtomicBool::new(false));
    let clock = Instant::now();
    {
        let (started, done) = (Arc::clone(&started_ms), Arc::clone(&done));
        let input = input_path.clone();
        let artifacts = root.join("artifacts");
        let name = target.name;
        std::thread::spawn(move || loop {
            std::thread::sleep(Duration::from_millis(200));
            if done.load(Ordering::Relaxed) {
                return;
            }
            let s = started.load(Ordering::Relaxed);
            let now = u64::try_from(clock.elapsed().as_millis()).unwrap_or(u64::MAX);
            if s > 0 && now.saturating_sub(s) > HANG_SECONDS * 1000 {
                let _ = std::fs::create_dir_all(&artifacts);
                let saved = artifacts.join(format!("{name}-hang"));
                let _ = std::fs::copy(&input, &saved);
                eprintln!(
                    "heft-fuzz: {name}: an execution ran over {HANG_SECONDS} s; input saved to {}",
                    saved.display()
                );
                std::process::exit(1);
            }
        });
    }

    let mut rng = Rng(o.seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1);
    let mut seen: HashSet<String> = HashSet::new();
    let (mut execs, mut panics) = (0u64, 0u64);
    let mut slowest = Duration::ZERO;
    let deadline = o.seconds.map(|s| clock + Duration::from_secs_f64(s));
    let t0 = Instant::now();
    loop {
        if o.execs.is_some_and(|n| execs >= n) || deadline.is_some_and(|d| Instant::now() >= d) {
            break;
        }
        // The seeds first as they are, then mutants.
        let seed = usize::try_from(execs).ok().filter(|&k| k < corpus.len());
        let input = if let Some(k) = seed {
            corpus[k].clone()
        } else {
            let mut x = corpus[rng.below(corpus.len())].clone();
            let other = corpus[rng.below(corpus.len())].clone();
            for _ in 0..1 + rng.below(4) {
                mutate_once(&mut x, &other, &mut rng);
            }
            x
        };
        std::fs::write(&input_path, &input)
            .map_err(|e| format!("{}: {e}", input_path.display()))?;
        let start = Instant::now();
        started_ms.store(
            u64::try_from(clock.elapsed().as_millis())
                .unwrap_or(u64::MAX)
                .max(1),
            Ordering::Relaxed,
        );
        let r = std::panic::catch_unwind(|| (target.load)(&input_path, &dir));
        started_ms.store(0, Ordering::Relaxed);
        slowest = slowest.max(start.elapsed());
        execs += 1;
        match r {
            Ok(result) => {
                if seen.insert(outcome(&result, &dir)) && corpus.len() < MAX_CORPUS {
                    corpus.push(input);
                }
            }
            Err(_) => {
                panics += 1;
                let artifacts = root.join("artifacts");
                let _ = std::fs::create_dir_all(&artifacts);
                let saved = artifacts.join(format!("{}-panic-{panics}", target.name));
                let _ = std::fs::write(&saved, &input);
                let msg = last_panic.lock().map(|m| m.clone()).unwrap_or_default();
                eprintln!(
                    "heft-fuzz: {}: panic ({msg}); input saved to {}",
                    target.name,
                    saved.display()
                );
            }
        }
    }
    done.store(true, Ordering::Relaxed);
    let _ = std::fs::remove_dir_all(&dir);
    let secs = t0.elapsed().as_secs_f64();
    println!(
        "{:<16} execs {:>9}  ({:>7.0}/s)  panics {}  hangs 0  slowest {:>7.1} ms  outcomes {:>4}  corpus {:>4}  peak memory {} MB",
        target.name,
        execs,
        execs as f64 / secs.max(1e-9),
        panics,
        slowest.as_secs_f64() * 1e3,
        seen.len(),
        corpus.len(),
        peak_rss_kb().map_or("?".into(), |k| format!("{:.1}", k as f64 / 1024.0)),
    );
    Ok(panics == 0)
}
