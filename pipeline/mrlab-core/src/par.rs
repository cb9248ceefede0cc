//! One parallel map for every stage: `n` independent items on every core, results in index
//! order, progress advanced from the calling thread, a panic in a worker returned as an error.
//!
//! Why not rayon: mrlab's parallel work is a handful of coarse, independent items (a damper fit,
//! a design point, a fold) whose results must come back in input order with a progress tick
//! each; a shared atomic counter over `std::thread::scope` does exactly that without a
//! work-stealing runtime in the dependency graph of every crate.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::atomic::{AtomicUsize, Ordering};

use crate::{CoreError, Progress, Result};

/// The number of worker threads for `n` items: every core, at most one per item.
pub fn workers(n: usize) -> usize {
    std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get).min(n.max(1))
}

/// Runs `f(0..n)` on every core and returns the results in index order; `progress` advances
/// by one per finished item (from the calling thread).
///
/// # Errors
/// [`CoreError::Worker`] when `f` panicked on an item (the first such item, with the panic's
/// message); the other items still run to completion.
pub fn par_map<T: Send, F: Fn(usize) -> T + Sync>(n: usize, f: F, progress: &mut dyn Progress) -> Result<Vec<T>> {
    let next = AtomicUsize::new(0);
    let (tx, rx) = std::sync::mpsc::channel::<(usize, std::thread::Result<T>)>();
    let mut slots: Vec<Option<T>> = (0..n).map(|_| None).collect();
    let mut failed: Option<(usize, String)> = None;
    std::thread::scope(|sc| {
        for _ in 0..workers(n) {
            let tx = tx.clone();
            let (next, f) = (&next, &f);
            sc.spawn(move || {
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    if i >= n {
                        break;
                    }
                    if tx.send((i, catch_unwind(AssertUnwindSafe(|| f(i))))).is_err() {
                        break;
                    }
                }
            });
        }
        drop(tx);
        for (i, v) in rx {
            match v {
                Ok(v) => slots[i] = Some(v),
                Err(payload) => {
                    let message = payload
                        .downcast_ref::<&str>()
                        .map(|s| (*s).to_owned())
                        .or_else(|| payload.downcast_ref::<String>().cloned())
                        .unwrap_or_else(|| "a panic without a message".to_owned());
                    if failed.as_ref().is_none_or(|(j, _)| i < *j) {
                        failed = Some((i, message));
                    }
                }
            }
            progress.advance(1);
        }
    });
    if let Some((item, message)) = failed {
        return Err(CoreError::Worker { item, message });
    }
    Ok(slots.into_iter().flatten().collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::NullProgress;

    #[test]
    fn results_in_index_order_and_every_item_once() {
        let out = par_map(1000, |i| i * i, &mut NullProgress).unwrap();
        assert_eq!(out, (0..1000).map(|i| i * i).collect::<Vec<_>>());
        assert!(par_map(0, |i| i, &mut NullProgress).unwrap().is_empty());
    }

    #[test]
    fn a_panicking_item_is_an_error_naming_the_first_such_item() {
        let prev = std::panic::take_hook();
        std::panic::set_hook(Box::new(|_| {}));
        let r = par_map(50, |i| if i % 20 == 7 { panic!("item {i} failed") } else { i }, &mut NullProgress);
        std::panic::set_hook(prev);
        match r {
            Err(CoreError::Worker { item, message }) => {
                assert_eq!(item, 7);
                assert_eq!(message, "item 7 failed");
            }
            other => panic!("expected a worker error, got {other:?}"),
        }
    }
}
