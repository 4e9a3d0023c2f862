//! `heft-bench serve`: the designer's live re-design timed through the real
//! server — a `heft serve` started in-process on a free port and spoken to
//! over TCP — from request to response: target-size changes on an outline
//! (the sweep of `heft-bench session`) and bound changes of a template
//! target (a drag of each edge in 2 mm steps, then jumps).

use crate::design::summary;
use crate::session::sweep;
use clap::Args;
use heft::serve::client::call;
use heft::serve::{ServeOptions, Server};
use serde_json::{json, Value};
use std::net::SocketAddr;
use std::time::{Duration, Instant};

/// Arguments of `heft-bench serve`.
#[derive(Debug, Args)]
pub struct BenchServeArgs {
    /// The outline of the target-size sweep.
    #[arg(long, default_value = "paper-frame")]
    pub outline: String,
    /// The template of the bound sweep.
    #[arg(long, default_value = "guitar")]
    pub template: String,
    /// Times each sweep is repeated (after one warm-up sweep).
    #[arg(long, default_value_t = 3, allow_negative_numbers = true)]
    pub rounds: usize,
}

/// The bound sweep around `[-110, 110, -400, 420]` (the README's guitar):
/// three edges dragged in by ten 2 mm steps each, then jumps.
fn bounds() -> Vec<[f64; 4]> {
    let base = [-110.0, 110.0, -400.0, 420.0];
    let mut v = vec![base];
    for (edge, sign) in [(1, -1.0), (0, 1.0), (3, -1.0)] {
        let mut b = *v.last().unwrap_or(&base);
        for _ in 0..10 {
            b[edge] += sign * 2.0;
            v.push(b);
        }
    }
    for b in [
        [-90.0, 90.0, -400.0, 300.0],
        [-100.0, 100.0, -400.0, 360.0],
        [-100.0, 140.0, -400.0, 380.0],
        [-110.0, 110.0, -400.0, 420.0],
    ] {
        v.push(b);
    }
    v
}

/// `heft serve` started in-process on a free loopback port; its address.
pub(crate) fn start_server() -> anyhow::Result<SocketAddr> {
    let server = Server::bind(ServeOptions {
        addr: SocketAddr::from(([127, 0, 0, 1], 0)),
        ..ServeOptions::default()
    })?;
    let addr = server.addr();
    std::thread::spawn(move || server.run());
    Ok(addr)
}

/// Opens a session; its id.
pub(crate) fn open_session(addr: SocketAddr) -> anyhow::Result<String> {
    let s = call(addr, "POST", "/api/sessions", b"", "")?;
    let v: Value = serde_json::from_slice(&s.body)?;
    v["session"]
        .as_str()
        .map(str::to_string)
        .ok_or_else(|| anyhow::anyhow!("no session id in {v}"))
}

/// One design request; its time and the server's answer.
pub(crate) fn design(
    addr: SocketAddr,
    session: &str,
    body: &Value,
) -> anyhow::Result<(Duration, Value)> {
    let t = Instant::now();
    let a = call(
        addr,
        "POST",
        &format!("/api/sessions/{session}/design"),
        body.to_string().as_bytes(),
        "",
    )?;
    let took = t.elapsed();
    let v: Value = serde_json::from_slice(&a.body)?;
    anyhow::ensure!(
        a.status == 200,
        "the server answered {}: {}",
        a.status,
        v["error"]
    );
    Ok((took, v))
}

/// Times of one sweep's requests after its warm-up round.
struct Sweep {
    /// Request to response.
    times: Vec<Duration>,
    /// The server's own `timings_ms.total`.
    server: Vec<Duration>,
    /// The very first request's time, ms.
    first_ms: f64,
}

impl Sweep {
    /// `N requests, median …, 95th percentile …, min …, max … (server side median …)`.
    fn line(&self) -> String {
        let (m, lo, hi) = summary(self.times.clone());
        format!(
            "{} requests, median {m:.1} ms, 95th percentile {:.1} ms, min {lo:.1}, max {hi:.1} \
             (server side median {:.1} ms)",
            self.times.len(),
            p95(self.times.clone()),
            summary(self.server.clone()).0
        )
    }
}

/// Sends `bodies` (each given the next `seq`) `rounds + 1` times to
/// `session`, timing all but the first round.
fn timed_sweep(
    addr: SocketAddr,
    session: &str,
    bodies: &[Value],
    rounds: usize,
    seq: &mut u64,
) -> anyhow::Result<Sweep> {
    let mut s = Sweep {
        times: Vec::new(),
        server: Vec::new(),
        first_ms: 0.0,
    };
    for round in 0..=rounds {
        for (i, b) in bodies.iter().enumerate() {
            *seq += 1;
            let mut body = b.clone();
            body["seq"] = json!(*seq);
            let (took, v) = design(addr, session, &body)?;
            if round == 0 && i == 0 {
                s.first_ms = took.as_secs_f64() * 1e3;
            }
            if round > 0 {
                s.times.push(took);
                let server_ms = v["timings_ms"]["total"].as_f64().unwrap_or(0.0);
                s.server.push(Duration::from_secs_f64(server_ms / 1e3));
            }
        }
    }
    Ok(s)
}

/// The 95th percentile of `v`, ms.
pub(crate) fn p95(mut v: Vec<Duration>) -> f64 {
    v.sort();
    let i = (v.len() * 95).div_ceil(100).saturating_sub(1);
    v.get(i).map_or(0.0, |d| d.as_secs_f64() * 1e3)
}

/// Runs `heft-bench serve`.
pub fn run(a: &BenchServeArgs, out: &mut dyn std::io::Write) -> anyhow::Result<()> {
    anyhow::ensure!(
        (1..=100).contains(&a.rounds),
        heft::error::Error::invalid("--rounds", "expected 1 to 100")
    );
    let addr = start_server()?;
    let open = || open_session(addr);
    writeln!(
        out,
        "heft-bench serve — through the HTTP server at {addr}, request to response, {} rounds after a warm-up",
        a.rounds
    )?;

    let mut seq = 0u64;
    let sizes: Vec<Value> = sweep()
        .into_iter()
        .map(|t| {
            json!({"outline": a.outline,
                   "target": {"size": {"length_mm": t.length_mm, "width_mm": t.width_mm}}})
        })
        .collect();
    let s = timed_sweep(addr, &open()?, &sizes, a.rounds, &mut seq)?;
    writeln!(
        out,
        "  target change, {}: {} (the first request, opening the session, {:.1} ms)",
        a.outline,
        s.line(),
        s.first_ms
    )?;
    let bounds: Vec<Value> = bounds()
        .into_iter()
        .map(|b| json!({"target": {"template": a.template}, "bound_mm": b}))
        .collect();
    let s = timed_sweep(addr, &open()?, &bounds, a.rounds, &mut seq)?;
    writeln!(
        out,
        "  bound change, {}: {} (each a new outline: deformation, grid, reachable region and design)",
        a.template,
        s.line()
    )?;
    Ok(())
}
