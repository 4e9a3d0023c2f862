//! A minimal HTTP/1.0 client for `heft serve` (one request per connection,
//! identity encoding): what `heft-bench serve` and the API tests speak to a
//! running server with.

use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream};

/// Most bytes of an answer read.
pub const MAX_ANSWER_BYTES: u64 = 256 << 20;

/// An answer: status, headers (names in lower case) and body.
#[derive(Debug, Clone, PartialEq)]
pub struct Answer {
    /// HTTP status.
    pub status: u16,
    /// Headers, names in lower case.
    pub headers: Vec<(String, String)>,
    /// Body.
    pub body: Vec<u8>,
}

impl Answer {
    /// The value of header `name` (lower case).
    pub fn header(&self, name: &str) -> Option<&str> {
        self.headers
            .iter()
            .find(|(k, _)| k == name)
            .map(|(_, v)| v.as_str())
    }
}

/// The type a client gives `body`: `application/json` when it starts as
/// JSON does (after white space, `{` or `[`), else `application/octet-stream`.
pub fn content_type_of(body: &[u8]) -> &'static str {
    let json = body
        .iter()
        .find(|b| !b.is_ascii_whitespace())
        .is_some_and(|b| matches!(b, b'{' | b'['));
    if json {
        "application/json"
    } else {
        "application/octet-stream"
    }
}

/// Sends one request with `extra_headers` (each line ending in `\r\n`) and
/// reads the answer. The `Host` is the address and a non-empty body's
/// `Content-Type` is [`content_type_of`] it, unless `extra_headers` give
/// them.
pub fn call(
    addr: SocketAddr,
    method: &str,
    path: &str,
    body: &[u8],
    extra_headers: &str,
) -> std::io::Result<Answer> {
    let bad = |m: &str| std::io::Error::new(std::io::ErrorKind::InvalidData, m.to_string());
    let mut s = TcpStream::connect(addr)?;
    let given = |name: &str| {
        extra_headers
            .lines()
            .any(|l| l.to_ascii_lowercase().starts_with(&format!("{name}:")))
    };
    let mut head = format!("{method} {path} HTTP/1.0\r\n");
    if !given("host") {
        head.push_str(&format!("Host: {addr}\r\n"));
    }
    if !body.is_empty() && !given("content-type") {
        head.push_str(&format!("Content-Type: {}\r\n", content_type_of(body)));
    }
    write!(
        s,
        "{head}Content-Length: {}\r\n{extra_headers}\r\n",
        body.len()
    )?;
    s.write_all(body)?;
    let mut raw = Vec::new();
    s.take(MAX_ANSWER_BYTES).read_to_end(&mut raw)?;
    let split = raw
        .windows(4)
        .position(|w| w == b"\r\n\r\n")
        .ok_or_else(|| bad("no end of the header"))?;
    let head = String::from_utf8_lossy(&raw[..split]).to_string();
    let mut lines = head.lines();
    let status = lines
        .next()
        .and_then(|l| l.split(' ').nth(1))
        .and_then(|c| c.parse().ok())
        .ok_or_else(|| bad("no status line"))?;
    let headers = lines
        .filter_map(|l| l.split_once(':'))
        .map(|(k, v)| (k.trim().to_ascii_lowercase(), v.trim().to_string()))
        .collect();
    Ok(Answer {
        status,
        headers,
        body: raw[split + 4..].to_vec(),
    })
}
