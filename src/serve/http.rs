//! The HTTP side of `heft serve` (tiny_http): worker threads take requests
//! off one listening socket, read each body up to the limit (413 beyond
//! it, before anything is parsed), refuse requests from another site's
//! page or a DNS-rebinding one ([`super::guard`]: 403), route them and
//! write the answer. A panic in a handler is caught and answered 500.

use super::api::{self, Method, Reply};
use super::{ServeOptions, State};
use crate::error::{Error, Field, Result};
use std::io::Read;
use std::net::SocketAddr;
use std::sync::Arc;

/// A bound server, ready to run.
pub struct Server {
    http: Arc<tiny_http::Server>,
    state: Arc<State>,
    addr: SocketAddr,
    /// The TLS front: its listener (on `addr`) and configuration.
    tls: Option<(std::net::TcpListener, Arc<rustls::ServerConfig>)>,
    /// Where the HTTP server listens (`addr` without TLS).
    backend: SocketAddr,
}

impl std::fmt::Debug for Server {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Server").field("addr", &self.addr).finish()
    }
}

impl Server {
    /// Binds the address of `options` (port 0: any free port). With a
    /// TLS folder, the address takes HTTPS and the HTTP server a loopback
    /// port of its own behind it.
    pub fn bind(options: ServeOptions) -> Result<Self> {
        let mut tls = None;
        let mut fingerprint = None;
        let mut plain_addr = options.addr;
        if let Some(dir) = &options.tls_dir {
            let mut names = options.allowed_hosts.clone();
            if !options.addr.ip().is_unspecified() {
                names.push(options.addr.ip().to_string());
            }
            let id = super::tls::Identity::load_or_create(dir, &names)?;
            let listener = std::net::TcpListener::bind(options.addr).map_err(|e| {
                Error::invalid(
                    Field::Address,
                    format!("cannot listen on {}: {e}", options.addr),
                )
            })?;
            fingerprint = Some(id.fingerprint_sha256.clone());
            tls = Some((listener, id.server_config()?));
            plain_addr = SocketAddr::from(([127, 0, 0, 1], 0));
        }
        let http = tiny_http::Server::http(plain_addr).map_err(|e| {
            Error::invalid(
                Field::Address,
                format!("cannot listen on {}: {e}", options.addr),
            )
        })?;
        let mut addr = http
            .server_addr()
            .to_ip()
            .ok_or_else(|| Error::Internal("the server has no IP address".into()))?;
        let backend = addr;
        if let Some((listener, _)) = &tls {
            addr = listener
                .local_addr()
                .map_err(|e| Error::Internal(format!("the TLS listener has no address: {e}")))?;
        }
        let study = match &options.study_dir {
            Some(dir) => Some(crate::study::Runner::open(crate::study::Study::open(dir)?)?),
            None => None,
        };
        let mut state = State::new(options);
        state.study = study;
        state.tls_fingerprint = fingerprint;
        Ok(Server {
            http: Arc::new(http),
            state: Arc::new(state),
            addr,
            tls,
            backend,
        })
    }

    /// The address it listens on.
    pub fn addr(&self) -> SocketAddr {
        self.addr
    }

    /// The server's state.
    pub fn state(&self) -> &Arc<State> {
        &self.state
    }

    /// Whether it serves HTTPS.
    pub fn is_tls(&self) -> bool {
        self.tls.is_some()
    }

    /// Serves until the process ends.
    pub fn run(self) {
        if let Some((listener, config)) = self.tls {
            let backend = self.backend;
            std::thread::spawn(move || {
                super::tls::serve_front(
                    listener,
                    backend,
                    config,
                    super::tls::DEFAULT_MAX_TLS_CONNECTIONS,
                )
            });
        }
        let workers = self.state.options.workers.max(1);
        let mut handles = Vec::new();
        for _ in 1..workers {
            let (http, state) = (self.http.clone(), self.state.clone());
            handles.push(std::thread::spawn(move || work(&http, &state)));
        }
        work(&self.http, &self.state);
        for h in handles {
            let _ = h.join();
        }
    }
}

fn work(http: &tiny_http::Server, state: &State) {
    while let Ok(request) = http.recv() {
        serve_one(state, request);
    }
}

fn header(name: &str, value: &str) -> Option<tiny_http::Header> {
    tiny_http::Header::from_bytes(name.as_bytes(), value.as_bytes()).ok()
}

fn respond(request: tiny_http::Request, reply: Reply) {
    let mut response = tiny_http::Response::from_data(reply.body).with_status_code(reply.status);
    let mut headers = vec![
        header("Content-Type", reply.content_type),
        header("Cache-Control", "no-store"),
        header("X-Content-Type-Options", "nosniff"),
    ];
    if let Some(name) = &reply.file_name {
        let safe: String = name
            .chars()
            .filter(|c| c.is_ascii_alphanumeric() || matches!(c, '.' | '-' | '_'))
            .collect();
        headers.push(header(
            "Content-Disposition",
            &format!("attachment; filename=\"{safe}\""),
        ));
    }
    for h in headers.into_iter().flatten() {
        response.add_header(h);
    }
    // A client that went away is no error of the server's.
    let _ = request.respond(response);
}

fn serve_one(state: &State, mut request: tiny_http::Request) {
    let limit = state.options.max_body_bytes;
    if request.body_length().is_some_and(|n| n as u64 > limit) {
        let msg = format!(
            "the request body is {} bytes, more than the {limit} this server takes",
            request.body_length().unwrap_or(0)
        );
        return respond(request, Reply::error(413, msg));
    }
    let mut body = Vec::new();
    if let Err(e) = request.as_reader().take(limit + 1).read_to_end(&mut body) {
        return respond(
            request,
            Reply::error(400, format!("cannot read the request body: {e}")),
        );
    }
    if body.len() as u64 > limit {
        let msg = format!("the request body is more than the {limit} bytes heft serve takes");
        return respond(request, Reply::error(413, msg));
    }
    let value = |name: &'static str| {
        request
            .headers()
            .iter()
            .find(|h| h.field.equiv(name))
            .map(|h| h.value.as_str().to_string())
    };
    let host = value("Host");
    let refusal = super::guard::host_refusal(host.as_deref(), &state.options.allowed_hosts)
        .or_else(|| super::guard::origin_refusal(value("Origin").as_deref(), host.as_deref()));
    if let Some(msg) = refusal {
        return respond(request, Reply::error(403, msg));
    }
    let content_type = value("Content-Type");
    let method = match request.method() {
        tiny_http::Method::Get | tiny_http::Method::Head => Method::Get,
        tiny_http::Method::Post => Method::Post,
        tiny_http::Method::Delete => Method::Delete,
        _ => Method::Other,
    };
    let url = request.url().to_string();
    let (path, query) = url.split_once('?').unwrap_or((&url, ""));
    let req = api::Request {
        method,
        path,
        query,
        body: &body,
        content_type: content_type.as_deref(),
    };
    let reply = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| api::handle(state, &req)))
        .unwrap_or_else(|_| {
            Reply::error(500, "internal error (a bug in heft): the handler panicked")
        });
    respond(request, reply);
}
