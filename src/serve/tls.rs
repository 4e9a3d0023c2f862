//! HTTPS for `heft serve --tls`: a headset's browser grants WebXR only to a
//! secure context, which a page reached over the network is only through
//! HTTPS. The server makes its own certificate once (rcgen: ECDSA P-256,
//! self-signed, for `localhost`, the loopback addresses and the names and
//! address it is given), keeps it in a folder of its own (readable by its
//! user only) and uses the same one on every start, so that the exception
//! a headset's browser is told to make for it holds: it is pinned by its
//! SHA-256 fingerprint, which the server prints and the console shows.
//!
//! TLS (rustls on ring) is a front: it accepts the connections on the
//! server's address and relays each one's plaintext to the HTTP server on
//! a loopback port of its own, so every request takes the one path of
//! [`super::http`].

use crate::error::{Error, Field, Result};
use rustls::pki_types::{CertificateDer, PrivateKeyDer, PrivatePkcs8KeyDer};
use sha2::{Digest, Sha256};
use std::io::{Read, Write};
use std::net::{SocketAddr, TcpListener, TcpStream};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

/// The certificate, DER.
pub const CERT_FILE: &str = "cert.der";
/// The certificate, PEM, for a user to install as trusted.
pub const CERT_PEM_FILE: &str = "cert.pem";
/// The private key, PKCS#8 DER.
pub const KEY_FILE: &str = "key.der";
/// The names the certificate was made for, one a line.
pub const NAMES_FILE: &str = "names.txt";
/// Largest certificate or key file read, bytes.
const MAX_FILE_BYTES: u64 = 64 << 10;

/// The server's certificate and key.
#[derive(Clone)]
pub struct Identity {
    /// The certificate, DER.
    pub cert_der: Vec<u8>,
    key_der: Vec<u8>,
    /// SHA-256 of the certificate, as `AB:CD:…`.
    pub fingerprint_sha256: String,
    /// The names it is valid for.
    pub names: Vec<String>,
    /// The folder it is kept in.
    pub dir: PathBuf,
}

impl std::fmt::Debug for Identity {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Identity")
            .field("fingerprint_sha256", &self.fingerprint_sha256)
            .field("names", &self.names)
            .field("dir", &self.dir)
            .finish_non_exhaustive()
    }
}

/// The default folder of the server's certificate:
/// `$XDG_CONFIG_HOME/heft/tls`, else `$HOME/.config/heft/tls`.
pub fn default_dir() -> Option<PathBuf> {
    let base = std::env::var_os("XDG_CONFIG_HOME")
        .filter(|v| !v.is_empty())
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".config")))?;
    Some(base.join("heft").join("tls"))
}

/// `AB:CD:…` of SHA-256 of `der`.
pub fn fingerprint(der: &[u8]) -> String {
    Sha256::digest(der)
        .iter()
        .map(|b| format!("{b:02X}"))
        .collect::<Vec<_>>()
        .join(":")
}

fn tls_error(dir: &Path, m: impl std::fmt::Display) -> Error {
    Error::invalid(
        Field::Other("tls".into()),
        format!("{}: {m}", dir.display()),
    )
}

fn read_small(path: &Path) -> std::io::Result<Vec<u8>> {
    let f = std::fs::File::open(path)?;
    let mut v = Vec::new();
    f.take(MAX_FILE_BYTES).read_to_end(&mut v)?;
    Ok(v)
}

impl Identity {
    /// The identity kept in `dir`, or a new one made and kept there when
    /// there is none or it is not valid for every name of `names` (besides
    /// `localhost` and the loopback addresses, always included).
    pub fn load_or_create(dir: &Path, names: &[String]) -> Result<Self> {
        let mut wanted: Vec<String> = ["localhost", "127.0.0.1", "::1"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        for n in names {
            if !wanted.contains(n) {
                wanted.push(n.clone());
            }
        }
        if let Some(id) = Self::load(dir)? {
            if wanted.iter().all(|n| id.names.contains(n)) {
                return Ok(id);
            }
        }
        Self::create(dir, wanted)
    }

    fn load(dir: &Path) -> Result<Option<Self>> {
        let (c, k, n) = (
            dir.join(CERT_FILE),
            dir.join(KEY_FILE),
            dir.join(NAMES_FILE),
        );
        if !(c.is_file() && k.is_file() && n.is_file()) {
            return Ok(None);
        }
        let read = |p: &Path| read_small(p).map_err(|e| tls_error(p, e));
        let (cert_der, key_der) = (read(&c)?, read(&k)?);
        let names = String::from_utf8_lossy(&read(&n)?)
            .lines()
            .map(str::to_string)
            .filter(|s| !s.is_empty())
            .collect();
        // A key that does not parse is made anew rather than served.
        if rcgen::KeyPair::try_from(key_der.as_slice()).is_err() {
            return Ok(None);
        }
        Ok(Some(Identity {
            fingerprint_sha256: fingerprint(&cert_der),
            cert_der,
            key_der,
            names,
            dir: dir.to_path_buf(),
        }))
    }

    fn create(dir: &Path, names: Vec<String>) -> Result<Self> {
        let made = rcgen::generate_simple_self_signed(names.clone())
            .map_err(|e| Error::Internal(format!("cannot make a certificate: {e}")))?;
        let cert_der = made.cert.der().to_vec();
        let key_der = made.signing_key.serialize_der();
        let mut builder = std::fs::DirBuilder::new();
        builder.recursive(true);
        #[cfg(unix)]
        {
            use std::os::unix::fs::DirBuilderExt;
            builder.mode(0o700);
        }
        builder.create(dir).map_err(|e| Error::Write {
            path: dir.to_path_buf(),
            source: e,
        })?;
        crate::io::write_all(
            dir,
            &[
                (KEY_FILE, key_der.clone()),
                (CERT_FILE, cert_der.clone()),
                (CERT_PEM_FILE, made.cert.pem().into_bytes()),
                (NAMES_FILE, format!("{}\n", names.join("\n")).into_bytes()),
            ],
        )?;
        Ok(Identity {
            fingerprint_sha256: fingerprint(&cert_der),
            cert_der,
            key_der,
            names,
            dir: dir.to_path_buf(),
        })
    }

    /// The TLS configuration serving this identity.
    pub fn server_config(&self) -> Result<Arc<rustls::ServerConfig>> {
        // ring's provider has no post-quantum key exchange (hence its
        // deprecation); the alternative, aws-lc-rs, needs a CMake build of
        // a C library. A study server on a lab's network does with ECDHE.
        #[allow(deprecated)]
        let provider = Arc::new(rustls::crypto::ring::default_provider());
        let key = PrivateKeyDer::Pkcs8(PrivatePkcs8KeyDer::from(self.key_der.clone()));
        let config = rustls::ServerConfig::builder_with_provider(provider)
            .with_safe_default_protocol_versions()
            .and_then(|b| {
                b.with_no_client_auth()
                    .with_single_cert(vec![CertificateDer::from(self.cert_der.clone())], key)
            })
            .map_err(|e| tls_error(&self.dir, format!("the certificate cannot be served: {e}")))?;
        Ok(Arc::new(config))
    }
}

/// Default most connections the TLS front relays at once (each takes two
/// threads); one more is closed as it comes. As many as the plain server's
/// workers ([`super::DEFAULT_WORKERS`]), which answer them.
pub const DEFAULT_MAX_TLS_CONNECTIONS: usize = super::DEFAULT_WORKERS;
/// How long a relayed connection may send nothing before it is closed, s
/// (a browser's idle keep-alive closes well before).
pub const TLS_IDLE_TIMEOUT_S: u64 = 120;

/// Accepts TLS connections on `listener` until the process ends, relaying
/// each to the plain server at `backend`, at most `max_connections` at once
/// (one more is closed as it comes, so a flood of connections takes no
/// more threads); a connection silent for [`TLS_IDLE_TIMEOUT_S`] is closed.
pub fn serve_front(
    listener: TcpListener,
    backend: SocketAddr,
    config: Arc<rustls::ServerConfig>,
    max_connections: usize,
) {
    let open = Arc::new(std::sync::atomic::AtomicUsize::new(0));
    for stream in listener.incoming().flatten() {
        if open.fetch_add(1, std::sync::atomic::Ordering::AcqRel) >= max_connections {
            open.fetch_sub(1, std::sync::atomic::Ordering::AcqRel);
            drop(stream);
            continue;
        }
        let (config, open) = (config.clone(), open.clone());
        let _ = stream.set_read_timeout(Some(std::time::Duration::from_secs(TLS_IDLE_TIMEOUT_S)));
        std::thread::spawn(move || {
            let _ = relay(stream, backend, config);
            open.fetch_sub(1, std::sync::atomic::Ordering::AcqRel);
        });
    }
}

/// The connection's lock; a poisoned one is taken over (its thread ended).
fn lock(
    m: &Mutex<rustls::ServerConnection>,
) -> std::sync::MutexGuard<'_, rustls::ServerConnection> {
    m.lock().unwrap_or_else(|p| p.into_inner())
}

/// One connection: the client's TLS records in, plaintext to the backend;
/// the backend's answer back as TLS records. One thread a direction, the
/// TLS state shared.
fn relay(
    client: TcpStream,
    backend: SocketAddr,
    config: Arc<rustls::ServerConfig>,
) -> std::io::Result<()> {
    let conn = rustls::ServerConnection::new(config).map_err(std::io::Error::other)?;
    let conn = Arc::new(Mutex::new(conn));
    let server = TcpStream::connect(backend)?;
    let (mut client_in, client_out) = (client.try_clone()?, client);
    let (mut server_in, mut server_out) = (server.try_clone()?, server);
    let back = {
        let conn = conn.clone();
        let mut client_out = client_out.try_clone()?;
        std::thread::spawn(move || -> std::io::Result<()> {
            let mut buf = vec![0u8; 16 << 10];
            loop {
                let n = server_in.read(&mut buf)?;
                let mut c = lock(&conn);
                if n == 0 {
                    c.send_close_notify();
                    while c.wants_write() {
                        c.write_tls(&mut client_out)?;
                    }
                    let _ = client_out.shutdown(std::net::Shutdown::Write);
                    return Ok(());
                }
                c.writer().write_all(&buf[..n])?;
                while c.wants_write() {
                    c.write_tls(&mut client_out)?;
                }
            }
        })
    };
    let mut client_out = client_out;
    let mut raw = vec![0u8; 16 << 10];
    let mut plain = vec![0u8; 16 << 10];
    let result = (|| -> std::io::Result<()> {
        loop {
            // The socket is read without the lock: the answer's direction
            // writes meanwhile.
            let n = client_in.read(&mut raw)?;
            if n == 0 {
                return Ok(());
            }
            let mut c = lock(&conn);
            let mut records = &raw[..n];
            let mut got = Vec::new();
            let mut closed = false;
            while !records.is_empty() {
                c.read_tls(&mut records)?;
                let state = c.process_new_packets().map_err(std::io::Error::other);
                while c.wants_write() {
                    c.write_tls(&mut client_out)?;
                }
                let state = state?;
                let mut left = state.plaintext_bytes_to_read();
                while left > 0 {
                    let k = c.reader().read(&mut plain)?;
                    if k == 0 {
                        break;
                    }
                    got.extend_from_slice(&plain[..k]);
                    left = left.saturating_sub(k);
                }
                closed |= state.peer_has_closed();
            }
            drop(c);
            server_out.write_all(&got)?;
            if closed {
                return Ok(());
            }
        }
    })();
    let _ = server_out.shutdown(std::net::Shutdown::Write);
    let _ = back.join();
    result
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    /// A backend that reads each connection to its end and closes it.
    fn draining_backend() -> SocketAddr {
        let l = TcpListener::bind("127.0.0.1:0").unwrap();
        let addr = l.local_addr().unwrap();
        std::thread::spawn(move || {
            for s in l.incoming().flatten() {
                std::thread::spawn(move || {
                    let mut s = s;
                    let _ = std::io::copy(&mut s, &mut std::io::sink());
                });
            }
        });
        addr
    }

    /// Whether the front closed `s` (a read ends) within `wait`.
    fn closed_within(s: &mut TcpStream, wait: Duration) -> bool {
        s.set_read_timeout(Some(wait)).unwrap();
        matches!(s.read(&mut [0u8; 16]), Ok(0))
    }

    #[test]
    fn connections_over_the_cap_are_closed_as_they_come() {
        let dir = std::env::temp_dir().join(format!("heft-tls-cap-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let config = Identity::load_or_create(&dir, &[])
            .unwrap()
            .server_config()
            .unwrap();
        let front = TcpListener::bind("127.0.0.1:0").unwrap();
        let addr = front.local_addr().unwrap();
        let backend = draining_backend();
        std::thread::spawn(move || serve_front(front, backend, config, 2));
        // Two connections held open (no handshake yet): the third is closed.
        let mut a = TcpStream::connect(addr).unwrap();
        let mut b = TcpStream::connect(addr).unwrap();
        std::thread::sleep(Duration::from_millis(200));
        let mut c = TcpStream::connect(addr).unwrap();
        assert!(closed_within(&mut c, Duration::from_secs(5)));
        assert!(!closed_within(&mut a, Duration::from_millis(200)));
        assert!(!closed_within(&mut b, Duration::from_millis(200)));
        // One of them gone, a new one is relayed.
        drop(a);
        std::thread::sleep(Duration::from_millis(300));
        let mut d = TcpStream::connect(addr).unwrap();
        assert!(!closed_within(&mut d, Duration::from_millis(300)));
        let _ = std::fs::remove_dir_all(&dir);
    }
}
