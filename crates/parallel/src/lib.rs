//! The workspace's one parallel map: work items (songs to analyse, dances to import) on a few
//! scoped worker threads that take the next item as they finish one, so that items of
//! different sizes keep every thread busy; results come back in item order, and progress is
//! reported on the calling thread (where a progress bar or a Python callback lives).
//!
//! ```
//! let squares = parallel::parallel_map(&[1u64, 2, 3, 4], 2, |n| n * n);
//! assert_eq!(squares, [1, 4, 9, 16]);
//! ```
#![warn(missing_docs)]

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc;

/// The number of threads to use by default: the machine's parallelism.
pub fn default_threads() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// `items.map(work)` on up to `threads` threads (at least one); results in item order.
pub fn parallel_map<T: Sync, R: Send>(
    items: &[T],
    threads: usize,
    work: impl Fn(&T) -> R + Sync,
) -> Vec<R> {
    parallel_map_with_progress(items, threads, work, |_, _| {})
}

/// [`parallel_map`], calling `on_done(done, total)` on the calling thread after each item.
pub fn parallel_map_with_progress<T: Sync, R: Send>(
    items: &[T],
    threads: usize,
    work: impl Fn(&T) -> R + Sync,
    mut on_done: impl FnMut(usize, usize),
) -> Vec<R> {
    let next = AtomicUsize::new(0);
    let (sender, receiver) = mpsc::channel();
    let mut results: Vec<Option<R>> = (0..items.len()).map(|_| None).collect();
    std::thread::scope(|scope| {
        for _ in 0..threads.clamp(1, items.len().max(1)) {
            let sender = sender.clone();
            let (next, work) = (&next, &work);
            scope.spawn(move || {
                loop {
                    let index = next.fetch_add(1, Ordering::Relaxed);
                    let Some(item) = items.get(index) else { break };
                    if sender.send((index, work(item))).is_err() {
                        break;
                    }
                }
            });
        }
        drop(sender);
        for (done, (index, result)) in receiver.iter().enumerate() {
            results[index] = Some(result);
            on_done(done + 1, items.len());
        }
    });
    results
        .into_iter()
        .map(|result| result.expect("every index was worked on"))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    #[test]
    fn results_keep_the_item_order() {
        let items: Vec<u64> = (0..100).collect();
        let squares = parallel_map(&items, 3, |n| n * n);
        assert_eq!(squares, items.iter().map(|n| n * n).collect::<Vec<_>>());
        assert!(parallel_map(&[] as &[u64], 2, |n| *n).is_empty());
        assert_eq!(parallel_map(&[7u64], 0, |n| *n), [7]);
    }

    #[test]
    fn progress_counts_every_item_once_in_order_of_completion() {
        // The first item is slow, so later ones finish first: order of results still holds.
        let items: Vec<u64> = (0..8).collect();
        let mut calls = Vec::new();
        let doubled = parallel_map_with_progress(
            &items,
            2,
            |&n| {
                if n == 0 {
                    std::thread::sleep(Duration::from_millis(50));
                }
                n * 2
            },
            |done, total| calls.push((done, total)),
        );
        assert_eq!(doubled, items.iter().map(|n| n * 2).collect::<Vec<_>>());
        assert_eq!(calls, (1..=8).map(|d| (d, 8)).collect::<Vec<_>>());
    }

    #[test]
    fn items_are_shared_between_threads() {
        // With two threads and one slow item, the other thread takes all the rest.
        let items: Vec<u64> = (0..6).collect();
        let threads = parallel_map(&items, 2, |&n| {
            if n == 0 {
                std::thread::sleep(Duration::from_millis(100));
            }
            std::thread::current().id()
        });
        assert!(threads[1..].iter().all(|id| *id == threads[1]));
        assert_ne!(threads[0], threads[1]);
    }
}
