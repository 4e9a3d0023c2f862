//! The rounding starts of a layout, each carved and refined with carving
//! in the loop (Fujinawa et al. 2017, Sec. 5.5.3; the several starts are
//! heft's): a queue that this thread and one other take starts from, one
//! at a time (the machine's two cores), the carvings shared through one
//! memo; a thread that fails or panics fails the layout with its error.
//!
//! # Units
//! mm, g.

use super::cost::CostTerms;
use super::problem::StageInput;
use super::request::DesignRequest;
use super::stages::carving::CarvingMemo;
use super::stages::refine;
use crate::error::{Error, Result};
use std::time::{Duration, Instant};

/// One rounding start after inner carving and flip refinement.
pub(crate) struct Finished {
    pub name: String,
    /// Cost after the first inner carving.
    pub first: CostTerms,
    /// The start carved and refined.
    pub refined: refine::Refined,
    /// Time of its inner carving.
    pub carving: Duration,
}

/// Carves the start `balls` and refines it (when the options ask), the
/// carvings looked up in and added to `memo`.
pub(crate) fn finish(
    req: &DesignRequest,
    input: &StageInput,
    memo: &CarvingMemo,
    name: String,
    balls: Vec<bool>,
) -> Result<Finished> {
    let opt = req.options;
    let t = Instant::now();
    let carving = memo.carve(&balls)?;
    let first = input.cost(&super::problem::properties(
        input,
        req.material,
        &balls,
        &carving.beta,
    ))?;
    let carving_time = t.elapsed();
    let refined = if opt.refine {
        refine::refine(
            input,
            req.material,
            balls,
            carving,
            memo,
            &refine::RefineOptions::default(),
        )?
    } else {
        refine::Refined {
            balls,
            carving,
            cost: first.total,
            flips: 0,
            rounds: 0,
            tally: refine::Tally::default(),
        }
    };
    Ok(Finished {
        name,
        first,
        refined,
        carving: carving_time,
    })
}

/// A rounding start: its name and its balls, one flag per pair.
pub(crate) type Start = (String, Vec<bool>);

/// Starts waiting to be carved and refined, in their order, each taken by
/// whichever thread is free first.
#[derive(Default)]
pub(crate) struct Pending(std::sync::Mutex<Vec<Option<Start>>>);

impl Pending {
    /// The queue, or the failure of a thread that panicked holding it.
    fn queue(&self) -> Result<std::sync::MutexGuard<'_, Vec<Option<Start>>>> {
        self.0
            .lock()
            .map_err(|_| Error::Internal("a thread panicked while taking a rounding start".into()))
    }

    pub(crate) fn set(&self, starts: Vec<Start>) -> Result<()> {
        *self.queue()? = starts.into_iter().map(Some).collect();
        Ok(())
    }

    /// The first start not taken yet, with its place in the order.
    pub(crate) fn take(&self) -> Result<Option<(usize, String, Vec<bool>)>> {
        let mut q = self.queue()?;
        let Some(k) = q.iter().position(Option::is_some) else {
            return Ok(None);
        };
        Ok(q[k].take().map(|(name, balls)| (k, name, balls)))
    }

    /// Finishes starts until none is left to take, with their places.
    pub(crate) fn finish(
        &self,
        req: &DesignRequest,
        input: &StageInput,
        memo: &CarvingMemo,
    ) -> Result<Vec<(usize, Finished)>> {
        let mut done = Vec::new();
        while let Some((k, name, balls)) = self.take()? {
            done.push((k, finish(req, input, memo, name, balls)?));
        }
        Ok(done)
    }
}

/// Adds `name` and `balls` to `unique`, or the name to the start there with
/// the same balls (joined by ` = `): equal starts are carved once.
pub(crate) fn add_start(unique: &mut Vec<Start>, name: &str, balls: Vec<bool>) {
    match unique.iter_mut().find(|(_, b)| *b == balls) {
        Some((n, _)) => {
            n.push_str(" = ");
            n.push_str(name);
        }
        None => unique.push((name.to_string(), balls)),
    }
}

/// Finishes every start, in their order: this thread and one other take
/// them one at a time (the machine's two cores; the starts share only the
/// memo).
pub(crate) fn finish_all(
    req: &DesignRequest,
    input: &StageInput,
    memo: &CarvingMemo,
    starts: Vec<Start>,
) -> Result<Vec<Finished>> {
    let pending = Pending::default();
    let many = req.options.refine && starts.len() > 1;
    pending.set(starts)?;
    let pending = &pending;
    let done = std::thread::scope(|s| -> Result<Vec<(usize, Finished)>> {
        let helper = many.then(|| s.spawn(move || pending.finish(req, input, memo)));
        let mut done = pending.finish(req, input, memo)?;
        if let Some(h) = helper {
            let theirs = h.join().unwrap_or_else(|_| {
                Err(Error::Internal("a refinement's thread panicked".into()))
            })?;
            done.extend(theirs);
        }
        Ok(done)
    })?;
    Ok(in_order(done))
}

/// Finished starts by their places in the order of the starts.
pub(crate) fn in_order(mut done: Vec<(usize, Finished)>) -> Vec<Finished> {
    done.sort_by_key(|(k, _)| *k);
    done.into_iter().map(|(_, f)| f).collect()
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn pending_starts_are_taken_once_each_in_order() {
        let pending = Pending::default();
        let names = ["threshold", "local search", "relaxation"];
        pending
            .set(
                names
                    .iter()
                    .enumerate()
                    .map(|(k, n)| (n.to_string(), vec![k == 1]))
                    .collect(),
            )
            .unwrap();
        let taken: Vec<(usize, String, Vec<bool>)> = std::thread::scope(|s| {
            let other =
                s.spawn(|| std::iter::from_fn(|| pending.take().unwrap()).collect::<Vec<_>>());
            let mut mine: Vec<_> = std::iter::from_fn(|| pending.take().unwrap()).collect();
            mine.extend(other.join().unwrap());
            mine
        });
        let mut places: Vec<usize> = taken.iter().map(|t| t.0).collect();
        places.sort_unstable();
        assert_eq!(places, [0, 1, 2]);
        for (k, name, balls) in &taken {
            assert_eq!(
                (name.as_str(), balls.as_slice()),
                (names[*k], &[*k == 1][..])
            );
        }
        assert!(pending.take().unwrap().is_none());
    }

    #[test]
    fn a_thread_that_panics_holding_the_queue_fails_the_layout() {
        let pending = Pending::default();
        pending.set(vec![("threshold".into(), vec![true])]).unwrap();
        let _ = std::thread::scope(|s| {
            s.spawn(|| {
                let _q = pending.0.lock();
                panic!("a start's thread panics");
            })
            .join()
        });
        assert!(matches!(pending.take(), Err(Error::Internal(_))));
    }
}
