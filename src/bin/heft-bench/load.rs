//! `heft-bench load`: many sessions designing at once through the real
//! server — each session a thread sending its target changes one after
//! another (the next when the last is answered), a share of them settled
//! requests for targets the outline cannot reach (which ask "what it would
//! take"), and a probe timing the catalog, a fast request, while the load
//! runs. Reports the re-designs per second, their latency (median, 95th
//! percentile, max) and the catalog's.

use crate::design::summary;
use crate::serve::{design, open_session, p95, start_server};
use clap::Args;
use heft::serve::client::call;
use serde_json::{json, Value};
use std::net::SocketAddr;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// Arguments of `heft-bench load`.
#[derive(Debug, Args)]
pub struct BenchLoadArgs {
    /// Sessions designing at once.
    #[arg(long, default_value_t = 50, allow_negative_numbers = true)]
    pub sessions: usize,
    /// Target changes per session.
    #[arg(long, default_value_t = 20, allow_negative_numbers = true)]
    pub changes: usize,
    /// Every this many changes of a session is a settled request for a
    /// target the outline cannot reach (0: none).
    #[arg(long, default_value_t = 5, allow_negative_numbers = true)]
    pub unreachable_every: usize,
    /// The outline.
    #[arg(long, default_value = "paper-frame")]
    pub outline: String,
}

/// Session `s`'s change `k`: a drag's small steps around a size of its
/// own, or every `every`-th one a settled, unreachable 900 × 500 mm.
fn body(outline: &str, s: usize, k: usize, every: usize) -> Value {
    let unreachable = every > 0 && k % every == every - 1;
    let (l, w) = if unreachable {
        (900.0, 500.0)
    } else {
        let base = 240.0 + 4.0 * (s % 20) as f64;
        (base + 2.0 * k as f64, 150.0 + 2.0 * (s % 10) as f64)
    };
    json!({"outline": outline, "seq": k + 1, "explain": unreachable,
           "target": {"size": {"length_mm": l, "width_mm": w}}})
}

/// One session's changes: each request's time and whether it asked what
/// it would take.
fn session(addr: SocketAddr, a: &BenchLoadArgs, s: usize) -> anyhow::Result<Vec<(Duration, bool)>> {
    let id = open_session(addr)?;
    (0..a.changes)
        .map(|k| {
            let b = body(&a.outline, s, k, a.unreachable_every);
            let (took, _) = design(addr, &id, &b)
                .map_err(|e| anyhow::anyhow!("session {s}, change {k}: {e}"))?;
            Ok((took, b["explain"] == json!(true)))
        })
        .collect()
}

/// Runs `heft-bench load`.
pub fn run(a: &BenchLoadArgs, out: &mut dyn std::io::Write) -> anyhow::Result<()> {
    anyhow::ensure!(
        (1..=500).contains(&a.sessions) && (1..=1000).contains(&a.changes),
        heft::error::Error::invalid(
            "--sessions/--changes",
            "expected 1 to 500 sessions, 1 to 1000 changes"
        )
    );
    let addr = start_server()?;
    let done = AtomicBool::new(false);
    let t = Instant::now();
    let (results, catalog) = std::thread::scope(|scope| {
        let probe = scope.spawn(|| {
            let mut times = Vec::new();
            while !done.load(Ordering::Relaxed) {
                let t = Instant::now();
                if call(addr, "GET", "/api/catalog", b"", "").is_ok_and(|r| r.status == 200) {
                    times.push(t.elapsed());
                }
                std::thread::sleep(Duration::from_millis(100));
            }
            times
        });
        let handles: Vec<_> = (0..a.sessions)
            .map(|s| scope.spawn(move || session(addr, a, s)))
            .collect();
        let results: Vec<_> = handles
            .into_iter()
            .map(|h| {
                h.join()
                    .unwrap_or_else(|_| Err(anyhow::anyhow!("a session thread panicked")))
            })
            .collect();
        done.store(true, Ordering::Relaxed);
        (results, probe.join().unwrap_or_default())
    });
    let wall = t.elapsed();
    let mut all = Vec::new();
    for r in results {
        all.extend(r?);
    }
    let of = |explain: bool| -> Vec<Duration> {
        all.iter().filter(|x| x.1 == explain).map(|x| x.0).collect()
    };
    let (fast, slow) = (of(false), of(true));
    let line = |v: Vec<Duration>| {
        let n = v.len();
        let p = p95(v.clone());
        let (median, _, max) = summary(v);
        format!("{n} requests, median {median:.0} ms, 95th percentile {p:.0} ms, max {max:.0} ms")
    };
    let settled = match a.unreachable_every {
        0 => "none asking what it would take".to_string(),
        k => format!("1 of every {k} asking what it would take"),
    };
    writeln!(
        out,
        "heft-bench load — {} sessions × {} changes on {} ({settled}), through the HTTP server",
        a.sessions, a.changes, a.outline
    )?;
    writeln!(
        out,
        "  all answered in {:.1} s: {:.1} re-designs per second",
        wall.as_secs_f64(),
        all.len() as f64 / wall.as_secs_f64()
    )?;
    writeln!(out, "  drag changes      {}", line(fast))?;
    if !slow.is_empty() {
        writeln!(out, "  what it would take {}", line(slow))?;
    }
    if !catalog.is_empty() {
        writeln!(out, "  /api/catalog      {}", line(catalog))?;
    }
    Ok(())
}
