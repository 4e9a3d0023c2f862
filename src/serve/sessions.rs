//! The server's sessions: one slot per page (its newest request number and
//! its workspace, locked so a page's requests are served one at a time),
//! dropped least recently used beyond the limit; the upload budget every
//! session's uploads are counted against; the folder of perception model
//! files a request may name.

use super::workspace::Workspace;
use super::ServeOptions;
use crate::error::{Error, Result};
use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::Instant;

/// Locks a mutex; a lock poisoned by a panicking handler is taken over
/// (the handler's answer was a 500; the data it guards stays consistent
/// because each handler replaces whole values).
pub(super) fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|p| p.into_inner())
}

/// Bytes of uploads held, counted against the server's budget while held.
#[derive(Debug)]
pub(super) struct Held {
    bytes: u64,
    budget: Arc<AtomicU64>,
}

impl Drop for Held {
    fn drop(&mut self) {
        self.budget.fetch_sub(self.bytes, Ordering::SeqCst);
    }
}

/// A session: its latest request number and its workspace.
#[derive(Debug)]
pub struct Slot {
    latest_seq: AtomicU64,
    /// Requests of the session waiting for its workspace or a lane, or
    /// computing ([`super::lanes::MAX_WAITING_PER_SESSION`]).
    waiting: std::sync::atomic::AtomicUsize,
    last_used: Mutex<Instant>,
    work: Mutex<Workspace>,
}

/// The server's state: every session, the upload budget and the options.
#[derive(Debug)]
pub struct State {
    /// The server's options.
    pub options: ServeOptions,
    sessions: Mutex<HashMap<String, Arc<Slot>>>,
    upload_bytes: Arc<AtomicU64>,
    ids: crate::rng::Ids,
    /// The study of `--study`, when given.
    pub study: Option<crate::study::Runner>,
    /// The lanes computing work waits in.
    pub lanes: super::lanes::Lanes,
    /// SHA-256 of the certificate served over HTTPS, `AB:CD:…`.
    pub tls_fingerprint: Option<String>,
}

impl State {
    /// A server state with no sessions.
    pub fn new(options: ServeOptions) -> Self {
        State {
            lanes: super::lanes::Lanes::new(options.quick_permits, options.slow_permits),
            options,
            sessions: Mutex::new(HashMap::new()),
            upload_bytes: Arc::new(AtomicU64::new(0)),
            ids: crate::rng::Ids::default(),
            study: None,
            tls_fingerprint: None,
        }
    }

    /// A new random session id (128 bits, hex).
    fn new_id(&self) -> String {
        self.ids.next()
    }

    /// Opens a session; beyond the limit the least recently used one is
    /// dropped.
    pub fn open(&self) -> String {
        let id = self.new_id();
        let mut sessions = lock(&self.sessions);
        while sessions.len() >= self.options.max_sessions.max(1) {
            let oldest = sessions
                .iter()
                .min_by_key(|(_, s)| *lock(&s.last_used))
                .map(|(k, _)| k.clone());
            match oldest {
                Some(k) => sessions.remove(&k),
                None => break,
            };
        }
        sessions.insert(
            id.clone(),
            Arc::new(Slot {
                latest_seq: AtomicU64::new(0),
                waiting: std::sync::atomic::AtomicUsize::new(0),
                last_used: Mutex::new(Instant::now()),
                work: Mutex::new(Workspace::default()),
            }),
        );
        id
    }

    /// Closes a session; false when there was none.
    pub fn close(&self, id: &str) -> bool {
        lock(&self.sessions).remove(id).is_some()
    }

    /// How many sessions are open.
    pub fn session_count(&self) -> usize {
        lock(&self.sessions).len()
    }

    /// The session `id`.
    pub fn slot(&self, id: &str) -> Option<Arc<Slot>> {
        let s = lock(&self.sessions).get(id).cloned();
        if let Some(s) = &s {
            *lock(&s.last_used) = Instant::now();
        }
        s
    }

    /// Reserves `bytes` of the upload budget.
    pub(super) fn hold(&self, bytes: u64) -> Result<Held> {
        let before = self.upload_bytes.fetch_add(bytes, Ordering::SeqCst);
        let held = Held {
            bytes,
            budget: self.upload_bytes.clone(),
        };
        if before + bytes > self.options.upload_budget_bytes {
            return Err(Error::invalid(
                "upload",
                format!(
                    "the server holds {before} bytes of uploads; {bytes} more would pass its {} \
                     (close other sessions or restart heft serve)",
                    self.options.upload_budget_bytes
                ),
            ));
        }
        Ok(held)
    }

    /// The file names of the perception models in `--models DIR`, sorted.
    pub fn model_files(&self) -> Vec<String> {
        let Some(dir) = &self.options.models_dir else {
            return vec![];
        };
        let Ok(entries) = std::fs::read_dir(dir) else {
            return vec![];
        };
        let mut names: Vec<String> = entries
            .flatten()
            .filter(|e| e.file_type().is_ok_and(|t| t.is_file()))
            .filter_map(|e| e.file_name().into_string().ok())
            .filter(|n| n.ends_with(".json"))
            .collect();
        names.sort();
        names
    }

    /// The path of the model file `name`: only a name of the folder's
    /// listing is taken, so no request names a path.
    pub(super) fn model_file(&self, name: &str) -> Result<PathBuf> {
        let known = self.model_files();
        match (&self.options.models_dir, known.iter().any(|n| n == name)) {
            (Some(dir), true) => Ok(dir.join(name)),
            _ => Err(Error::UnknownName {
                kind: "perception model file",
                name: name.into(),
                known: if known.is_empty() {
                    "none: this server was started without a folder of model files".into()
                } else {
                    known.join(", ")
                },
            }),
        }
    }
}

impl Slot {
    /// Notes that request `seq` arrived (before waiting for the session).
    pub fn arrived(&self, seq: u64) {
        self.latest_seq.fetch_max(seq, Ordering::SeqCst);
    }

    /// The newest request number received.
    pub fn latest(&self) -> u64 {
        self.latest_seq.load(Ordering::SeqCst)
    }

    /// The workspace, locked.
    pub fn work(&self) -> MutexGuard<'_, Workspace> {
        lock(&self.work)
    }

    /// Counts a request in until the guard drops; `None` when the session
    /// already has [`super::lanes::MAX_WAITING_PER_SESSION`] in.
    pub fn queue(&self) -> Option<Queued<'_>> {
        let before = self.waiting.fetch_add(1, Ordering::SeqCst);
        let q = Queued { slot: self };
        (before < super::lanes::MAX_WAITING_PER_SESSION).then_some(q)
    }
}

/// A request counted in its session's [`Slot::queue`].
#[derive(Debug)]
pub struct Queued<'a> {
    slot: &'a Slot,
}

impl Drop for Queued<'_> {
    fn drop(&mut self) {
        self.slot.waiting.fetch_sub(1, Ordering::SeqCst);
    }
}
