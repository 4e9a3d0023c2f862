//! The server's fair scheduling (`heft::serve::lanes`) through its API: a
//! session may have a few requests in at once and no more, a request
//! superseded while it waited is not computed, and a request that computes
//! nothing is answered while every lane is busy.

#![allow(clippy::unwrap_used, clippy::expect_used)] // tests fail loudly

use crate::serve_api::{session, start};
use heft::serve::client;
use heft::serve::lanes::MAX_WAITING_PER_SESSION;
use heft::serve::ServeOptions;
use serde_json::{json, Value};
use std::net::SocketAddr;
use std::time::{Duration, Instant};

/// A settled request for a target the paper frame cannot reach: what it
/// would take and the structure, the slow lane's work.
fn settled(seq: u64) -> Value {
    json!({"outline": "paper-frame", "seq": seq, "explain": true,
           "target": {"size": {"length_mm": 900.0, "width_mm": 500.0}}})
}

fn design(addr: SocketAddr, id: &str, body: &Value) -> (u16, Value) {
    let a = client::call(
        addr,
        "POST",
        &format!("/api/sessions/{id}/design"),
        body.to_string().as_bytes(),
        "",
    )
    .unwrap();
    (
        a.status,
        serde_json::from_slice(&a.body).unwrap_or(Value::Null),
    )
}

#[test]
fn a_session_with_its_requests_in_is_refused_more_and_a_superseded_one_is_not_computed() {
    let addr = start(ServeOptions {
        slow_permits: 1,
        ..ServeOptions::default()
    });
    let id = session(addr);
    // One request computes; while it does, more of the same session come
    // in, each a newer one: the older waiting ones are superseded (409)
    // and, past the session's limit, refused (429).
    let n = MAX_WAITING_PER_SESSION + 3;
    let answers: Vec<(u16, Value)> = std::thread::scope(|s| {
        let first = s.spawn(|| design(addr, &id, &settled(1)));
        std::thread::sleep(Duration::from_millis(50));
        let rest: Vec<_> = (2..=n as u64)
            .map(|seq| {
                let id = &id;
                let h = s.spawn(move || design(addr, id, &settled(seq)));
                std::thread::sleep(Duration::from_millis(5));
                h
            })
            .collect();
        std::iter::once(first)
            .chain(rest)
            .map(|h| h.join().unwrap())
            .collect()
    });
    let count = |code: u16| answers.iter().filter(|a| a.0 == code).count();
    assert_eq!(answers[0].0, 200, "{:?}", answers[0].1);
    assert!(
        count(429) >= 1,
        "{:?}",
        answers.iter().map(|a| a.0).collect::<Vec<_>>()
    );
    let refused = answers.iter().find(|a| a.0 == 429).unwrap();
    assert!(
        refused.1["error"]
            .as_str()
            .unwrap()
            .contains("too many requests of this session"),
        "{}",
        refused.1
    );
    // Of those let in, only the newest is computed; the others were
    // superseded while they waited.
    let newest = answers.iter().rposition(|a| a.0 == 200).unwrap();
    assert!(newest > 0, "the newest request let in is computed");
    assert_eq!(
        count(200),
        2,
        "{:?}",
        answers.iter().map(|a| a.0).collect::<Vec<_>>()
    );
    assert!(count(409) >= 1);
    for a in answers.iter().filter(|a| a.0 == 409) {
        assert_eq!(a.1["stale"], true, "{}", a.1);
    }
}

#[test]
fn the_catalog_is_answered_while_every_lane_is_busy() {
    let addr = start(ServeOptions {
        quick_permits: 1,
        slow_permits: 1,
        ..ServeOptions::default()
    });
    // More settled requests at once than a server of a worker per core (or
    // the eight workers this server once had) could hold: one computes, the
    // others wait for the slow lane without holding anything else up.
    let ids: Vec<String> = (0..10).map(|_| session(addr)).collect();
    std::thread::scope(|s| {
        let t = Instant::now();
        let busy: Vec<_> = ids
            .iter()
            .map(|id| s.spawn(move || (design(addr, id, &settled(1)), t.elapsed())))
            .collect();
        std::thread::sleep(Duration::from_millis(100));
        let c = client::call(addr, "GET", "/api/catalog", b"", "").unwrap();
        let catalog = t.elapsed();
        assert_eq!(c.status, 200);
        let mut first = Duration::MAX;
        for h in busy {
            let ((status, v), done) = h.join().unwrap();
            assert_eq!(status, 200, "{v}");
            first = first.min(done);
        }
        assert!(
            catalog < first,
            "catalog at {catalog:?}, the first design at {first:?}"
        );
    });
}
