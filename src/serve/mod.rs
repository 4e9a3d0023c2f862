//! `heft serve`: the interactive design tool of Fujinawa et al. 2017 (Sec. 1,
//! contribution 3; Sec. 5) in the browser. The designer picks a target (a
//! template, a size or a dropped 3D model with its handle), drags the bound
//! Ω and sees the controller the optimizer makes, re-designed while the
//! bound or the target moves; then checks it and downloads its files.
//!
//! - [`api`]: the JSON API, one function of a request (method, path, query,
//!   body) and the server's state; every failure is an error response.
//! - [`sessions`]: the sessions (one per page), the upload budget, the
//!   folder of model files; stale requests superseded.
//! - [`workspace`]: what one page holds: uploads, the cached design session
//!   of [`crate::app::session`] (grid, web rules, reachable region, warm
//!   start), the current design.
//! - [`body`]: the request bodies, deserialized strictly.
//! - [`assets`]: the page and its vendored libraries, embedded in the binary.
//! - [`http`]: the HTTP server (tiny_http): bounded bodies, worker threads.
//! - [`lanes`]: fair scheduling: computing work waits its turn in a quick
//!   or a slow lane, so slow work never holds up a drag or a page.
//! - [`client`]: a minimal client, for the benchmark and the tests.
//! - [`study`]: the study's pages and API (`--study DIR`).
//! - [`tls`]: HTTPS, the server's own pinned certificate.
//!
//! Safety: the server binds to 127.0.0.1 unless told otherwise; request
//! bodies are capped before they are read; uploads are parsed in memory by
//! the importers of the command line (a glTF may not name a buffer file);
//! no path from a request reaches the file system (perception models of
//! `--models DIR` are chosen by a name from the folder's listing); sessions
//! are found by random ids and hold their own uploads and designs; a panic
//! in a handler becomes a 500 response.

pub mod api;
pub mod assets;
pub mod body;
pub mod client;
pub mod guard;
pub mod http;
pub mod lanes;
pub mod sessions;
pub mod study;
pub mod tls;
pub mod workspace;

pub use http::Server;
pub use sessions::State;

use std::net::SocketAddr;
use std::path::PathBuf;

/// Default address: loopback only.
pub const DEFAULT_ADDR: &str = "127.0.0.1:8717";
/// Default largest request body (an upload), bytes.
pub const DEFAULT_MAX_BODY_BYTES: u64 = 64 << 20;
/// Default most bytes of uploads held over every session.
pub const DEFAULT_UPLOAD_BUDGET_BYTES: u64 = 1 << 30;
/// Default number of worker threads: more than the requests that may wait
/// in the lanes at once under a load of hundreds of pages, so a request
/// that computes nothing finds a worker while designs wait (an idle worker
/// is a blocked thread: a stack reserved, not used).
pub const DEFAULT_WORKERS: usize = 256;
/// Default most sessions held; beyond it the least recently used is dropped.
pub const DEFAULT_MAX_SESSIONS: usize = 256;

/// Options of the server.
#[derive(Debug, Clone)]
pub struct ServeOptions {
    /// Address to listen on; default [`DEFAULT_ADDR`].
    pub addr: SocketAddr,
    /// Folder of perception model JSON files offered by name; default none.
    pub models_dir: Option<PathBuf>,
    /// Largest request body, bytes; default [`DEFAULT_MAX_BODY_BYTES`].
    pub max_body_bytes: u64,
    /// Most bytes of uploads held over every session; default
    /// [`DEFAULT_UPLOAD_BUDGET_BYTES`].
    pub upload_budget_bytes: u64,
    /// Worker threads; default [`DEFAULT_WORKERS`].
    pub workers: usize,
    /// Permits of the quick lane (re-designs during a drag); default the
    /// machine's cores ([`lanes::default_quick_permits`]).
    pub quick_permits: usize,
    /// Permits of the slow lane (settled designs, checks, uploads); default
    /// [`lanes::DEFAULT_SLOW_PERMITS`].
    pub slow_permits: usize,
    /// Most sessions held; default [`DEFAULT_MAX_SESSIONS`].
    pub max_sessions: usize,
    /// Host names answered besides IP addresses and `localhost` (a name
    /// the server is reached by on a network; [`guard::host_refusal`]);
    /// default none.
    pub allowed_hosts: Vec<String>,
    /// The study folder whose experiment the server runs (the headset
    /// page at `/study`, the console at `/study/console`); default none.
    pub study_dir: Option<PathBuf>,
    /// Serve HTTPS with the certificate kept in this folder (made there
    /// once, [`tls::Identity`]); default none (HTTP).
    pub tls_dir: Option<PathBuf>,
}

impl Default for ServeOptions {
    fn default() -> Self {
        ServeOptions {
            addr: SocketAddr::from(([127, 0, 0, 1], 8717)),
            models_dir: None,
            max_body_bytes: DEFAULT_MAX_BODY_BYTES,
            upload_budget_bytes: DEFAULT_UPLOAD_BUDGET_BYTES,
            workers: DEFAULT_WORKERS,
            quick_permits: lanes::default_quick_permits(),
            slow_permits: lanes::DEFAULT_SLOW_PERMITS,
            max_sessions: DEFAULT_MAX_SESSIONS,
            allowed_hosts: Vec::new(),
            study_dir: None,
            tls_dir: None,
        }
    }
}
