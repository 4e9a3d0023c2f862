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
//! they are answered while designs wait. A session waits for a permit
//! holding its own workspace (its other requests queue behind it, nobody
//! else's); a design request superseded while it waited is answered 409
//! without being computed ([`crate::serve::api`]), and a session may have
//! at most [`MAX_WAITING_PER_SESSION`] requests waiting at once.

use super::sessions::lock;
use std::collections::VecDeque;
use std::sync::{Condvar, Mutex};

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

/// The server's two lanes.
#[derive(Debug)]
pub struct Lanes {
    quick: FairSemaphore,
    slow: FairSemaphore,
}

impl Lanes {
    /// Lanes of `quick` and `slow` permits.
    pub fn new(quick: usize, slow: usize) -> Self {
        Lanes {
            quick: FairSemaphore::new(quick),
            slow: FairSemaphore::new(slow),
        }
    }

    /// Waits for a permit of `lane`.
    pub fn enter(&self, lane: Lane) -> Permit<'_> {
        match lane {
            Lane::Quick => self.quick.acquire(),
            Lane::Slow => self.slow.acquire(),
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
}
