//! Fair scheduling of the server's computing work.
//!
//! A request that computes waits its turn in a *lane*: a first-come,
//! first-served counting semaphore (a ticket queue under a mutex and a
//! condition variable; no request passes one that arrived before it). Two
//! lanes, so slow work never holds up a drag:
//!
//! - [`Lane::Quick`]: a re-design while an edge is dragged (a design
//!   request without `explain`); one permit per core by default.
//! - [`Lane::Slow`]: work that may take long: a settled design (`explain`:
//!   what it would take, the structure), the checks, an upload of a model
//!   to read; one permit by default.
//!
//! Requests that compute nothing (the catalog, the page, a design's files)
//! take no lane, and the server's workers outnumber the lanes' permits, so
//! they are answered while designs wait.
//!
//! A lane's work runs on the lane's own threads, as many as its permits
//! ([`Lanes::run`]), not on the worker that took the request: the
//! allocator keeps each thread's freed pages for that thread, so work on a
//! few long-lived threads finds its memory warm, where the server's many
//! workers, each taking a request in turn, would each fault fresh pages
//! in (with transparent huge pages, 2 MB at a time). The threads start
//! with the lane's first work; should the system refuse them, the work
//! runs on the worker that took the request, as before. A session waits for a permit
//! holding its own workspace (its other requests queue behind it, nobody
//! else's); a design request superseded while it waited is answered 409
//! without being computed ([`crate::serve::api`]), and a session may have
//! at most [`MAX_WAITING_PER_SESSION`] requests waiting at once.

use super::sessions::lock;
use std::collections::VecDeque;
use std::sync::{Condvar, Mutex, OnceLock};

/// Most requests of one session waiting for its workspace or a lane at
/// once; more are refused (429) rather than holding the server's workers.
pub const MAX_WAITING_PER_SESSION: usize = 4;
/// Default permits of the slow lane.
pub const DEFAULT_SLOW_PERMITS: usize = 1;

/// The default permits of the quick lane: the machine's cores.
pub fn default_quick_permits() -> usize {
    std::thread::available_parallelism().map_or(2, std::num::NonZeroUsize::get)
}

/// Which lane a request's work takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Lane {
    /// Re-designs during a drag.
    Quick,
    /// Settled designs, checks, uploads.
    Slow,
}

/// A first-come, first-served counting semaphore.
#[derive(Debug)]
pub struct FairSemaphore {
    state: Mutex<Tickets>,
    turn: Condvar,
}

#[derive(Debug)]
struct Tickets {
    available: usize,
    next: u64,
    waiting: VecDeque<u64>,
}

/// A permit of a [`FairSemaphore`], given back when dropped.
#[derive(Debug)]
pub struct Permit<'a> {
    of: &'a FairSemaphore,
}

impl FairSemaphore {
    /// A semaphore of `permits` (at least one).
    pub fn new(permits: usize) -> Self {
        FairSemaphore {
            state: Mutex::new(Tickets {
                available: permits.max(1),
                next: 0,
                waiting: VecDeque::new(),
            }),
            turn: Condvar::new(),
        }
    }

    /// Waits for a permit, after every caller that asked before.
    pub fn acquire(&self) -> Permit<'_> {
        let mut s = lock(&self.state);
        let ticket = s.next;
        s.next += 1;
        s.waiting.push_back(ticket);
        while !(s.available > 0 && s.waiting.front() == Some(&ticket)) {
            s = self.turn.wait(s).unwrap_or_else(|p| p.into_inner());
        }
        s.waiting.pop_front();
        s.available -= 1;
        drop(s);
        // The next in line may find a permit left.
        self.turn.notify_all();
        Permit { of: self }
    }

    /// Callers waiting now.
    pub fn waiting(&self) -> usize {
        lock(&self.state).waiting.len()
    }
}

impl Drop for Permit<'_> {
    fn drop(&mut self) {
        lock(&self.of.state).available += 1;
        self.of.turn.notify_all();
    }
}

/// One lane: its permits and the threads its work runs on.
#[derive(Debug)]
struct LaneOf {
    permits: FairSemaphore,
    /// As many threads as permits, started with the lane's first work
    /// (`None`: the system refused them).
    threads: OnceLock<Option<rayon_core::ThreadPool>>,
    /// Its permits (and threads).
    size: usize,
    /// Its threads are named `name-K`.
    name: &'static str,
}

impl LaneOf {
    fn new(size: usize, name: &'static str) -> Self {
        LaneOf {
            permits: FairSemaphore::new(size),
            threads: OnceLock::new(),
            size,
            name,
        }
    }

    /// The lane's threads, started at the first call; `None` when the
    /// system refuses them.
    fn threads(&self) -> Option<&rayon_core::ThreadPool> {
        self.threads
            .get_or_init(|| {
                let name = self.name;
                rayon_core::ThreadPoolBuilder::new()
                    .num_threads(self.size.max(1))
                    .thread_name(move |k| format!("{name}-{k}"))
                    .build()
                    .ok()
            })
            .as_ref()
    }
}

/// The server's two lanes.
#[derive(Debug)]
pub struct Lanes {
    quick: LaneOf,
    slow: LaneOf,
}

impl Lanes {
    /// Lanes of `quick` and `slow` permits, each with as many threads.
    pub fn new(quick: usize, slow: usize) -> Self {
        Lanes {
            quick: LaneOf::new(quick, "heft-quick"),
            slow: LaneOf::new(slow, "heft-slow"),
        }
    }

    fn of(&self, lane: Lane) -> &LaneOf {
        match lane {
            Lane::Quick => &self.quick,
            Lane::Slow => &self.slow,
        }
    }

    /// Runs `work` on a thread of `lane` once a permit of it is free,
    /// and returns its result (a panic of `work` reaches the caller).
    pub fn run<R: Send>(&self, lane: Lane, work: impl FnOnce() -> R + Send) -> R {
        let l = self.of(lane);
        let _permit = l.permits.acquire();
        match l.threads() {
            Some(p) => p.install(work),
            None => work(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicUsize, Ordering};
    use std::sync::Arc;
    use std::time::Duration;

    #[test]
    fn permits_are_given_in_the_order_asked_and_never_more_than_held() {
        let sem = Arc::new(FairSemaphore::new(2));
        let (inside, most) = (Arc::new(AtomicUsize::new(0)), Arc::new(AtomicUsize::new(0)));
        let order = Arc::new(Mutex::new(Vec::new()));
        let first = sem.acquire();
        let second = sem.acquire();
        let mut handles = Vec::new();
        for k in 0..6 {
            let (shared, inside, most, order) =
                (sem.clone(), inside.clone(), most.clone(), order.clone());
            handles.push(std::thread::spawn(move || {
                let _p = shared.acquire();
                order.lock().unwrap().push(k);
                let now = inside.fetch_add(1, Ordering::SeqCst) + 1;
                most.fetch_max(now, Ordering::SeqCst);
                std::thread::sleep(Duration::from_millis(5));
                inside.fetch_sub(1, Ordering::SeqCst);
            }));
            // Each asks after the one before it.
            while sem.waiting() < k + 1 {
                std::thread::yield_now();
            }
        }
        drop((first, second));
        for h in handles {
            h.join().unwrap();
        }
        assert!(most.load(Ordering::SeqCst) <= 2);
        let got = order.lock().unwrap().clone();
        // Two permits: a pair may enter in either order, a later asker never
        // before an earlier pair.
        for (i, &k) in got.iter().enumerate() {
            assert!(k.abs_diff(i) <= 1, "{got:?}");
        }
    }

    #[test]
    fn a_lanes_work_runs_on_its_own_few_threads_and_its_panic_reaches_the_caller() {
        let lanes = Lanes::new(2, 1);
        let mut seen = std::collections::HashSet::new();
        for _ in 0..20 {
            let (id, name) = lanes.run(Lane::Quick, || {
                let t = std::thread::current();
                (t.id(), t.name().map(String::from))
            });
            assert!(name.is_some_and(|n| n.starts_with("heft-quick-")));
            seen.insert(id);
        }
        assert!(seen.len() <= 2, "{} threads", seen.len());
        assert_ne!(seen.iter().next(), Some(&std::thread::current().id()));
        let slow = lanes.run(Lane::Slow, || {
            std::thread::current().name().map(String::from)
        });
        assert_eq!(slow.as_deref(), Some("heft-slow-0"));
        // Work that borrows the caller's data.
        let mut total = 0;
        lanes.run(Lane::Slow, || total += 3);
        assert_eq!(total, 3);
        let panicked = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            lanes.run(Lane::Quick, || panic!("a bug in the work"))
        }));
        assert!(panicked.is_err());
        // The permit was given back and the lane still works.
        assert_eq!(lanes.run(Lane::Quick, || 7), 7);
        assert_eq!(lanes.run(Lane::Quick, || 8), 8);
    }
}
