//! How many threads a recurrence runs on, and what they share: [`run_parts`] runs one part
//! of the [`plan`](super::plan) per thread, [`SpinBarrier`] ends each step where the parts
//! share one, [`Shared`] is the buffer they all write their own elements of.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use super::products::View;
use super::{Dims, Part};

/// The thread count [`set_threads`] forced; 0 lets [`threads_for`] choose.
static FORCED_THREADS: AtomicUsize = AtomicUsize::new(0);

/// Makes every recurrence from now on run on `threads` threads (capped at the hidden width);
/// `0` (the default) lets [`threads_for`] choose by shape. For benchmarks and tests.
pub fn set_threads(threads: usize) {
    FORCED_THREADS.store(threads, Ordering::Relaxed);
}

/// How many threads a recurrence of `dims` runs on: the count [`set_threads`] forced, or one
/// per core up to one per batch row.
///
/// A single row runs on two threads only while a core is idle. Its steps are short (a
/// matrix-vector product), and its threads meet after every one of them: on an idle 2-core
/// machine two threads took a batch-1 inference from 0.165 s to 0.115 s and a training step
/// from 0.38 s to 0.33 s, but with one core busy elsewhere the training step took 0.60 s
/// against one thread's 0.39 s (`examples/bench_model.rs --threads`). So the choice is made
/// for each recurrence, from what is running at that moment.
pub fn threads_for(dims: Dims) -> usize {
    let threads = choose_threads(dims);
    FEWEST_THREADS.fetch_min(threads, Ordering::Relaxed);
    MOST_THREADS.fetch_max(threads, Ordering::Relaxed);
    threads
}

/// The fewest and the most threads [`threads_for`] chose since the last
/// [`reset_threads_chosen`] (`None` before any choice): what a benchmark reports it ran on.
pub fn threads_chosen() -> Option<(usize, usize)> {
    let (fewest, most) = (
        FEWEST_THREADS.load(Ordering::Relaxed),
        MOST_THREADS.load(Ordering::Relaxed),
    );
    (most > 0).then_some((fewest, most))
}

/// Forgets the choices [`threads_chosen`] reports.
pub fn reset_threads_chosen() {
    FEWEST_THREADS.store(usize::MAX, Ordering::Relaxed);
    MOST_THREADS.store(0, Ordering::Relaxed);
}

static FEWEST_THREADS: AtomicUsize = AtomicUsize::new(usize::MAX);
static MOST_THREADS: AtomicUsize = AtomicUsize::new(0);

fn choose_threads(dims: Dims) -> usize {
    match FORCED_THREADS.load(Ordering::Relaxed) {
        0 => {
            let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
            if dims.batch == 1 {
                if cores >= 2 && core_is_idle(cores) {
                    2
                } else {
                    1
                }
            } else {
                cores.min(dims.batch).max(1)
            }
        }
        forced => forced,
    }
}

/// Whether a core is idle right now: on Linux, fewer runnable threads than cores (this one
/// included) in `/proc/stat`'s `procs_running`, an instantaneous count (the load average lags
/// by a minute). Elsewhere, or when it cannot be read, no.
fn core_is_idle(cores: usize) -> bool {
    #[cfg(target_os = "linux")]
    {
        std::fs::read_to_string("/proc/stat")
            .ok()
            .and_then(|stat| {
                stat.lines()
                    .find_map(|line| line.strip_prefix("procs_running "))
                    .and_then(|count| count.trim().parse::<usize>().ok())
            })
            .is_some_and(|running| running < cores)
    }
    #[cfg(not(target_os = "linux"))]
    {
        let _ = cores;
        false
    }
}

/// Runs `work` once per part, the first on this thread and the others on scoped threads, with
/// a barrier for `parties` of them; returns the results in the order of `parts`.
pub(super) fn run_parts<R: Send>(
    parts: &[Part],
    parties: usize,
    work: impl Fn(&Part, &SpinBarrier) -> R + Sync,
) -> Vec<R> {
    let barrier = SpinBarrier::new(parties);
    let guarded = |part: &Part| {
        // A panicking thread releases the others from the barrier instead of leaving them
        // waiting for it forever.
        let _guard = AbandonOnPanic(&barrier);
        work(part, &barrier)
    };
    std::thread::scope(|scope| {
        let others: Vec<_> = parts[1..]
            .iter()
            .map(|part| scope.spawn(|| guarded(part)))
            .collect();
        let first = guarded(&parts[0]);
        std::iter::once(first)
            .chain(
                others
                    .into_iter()
                    .map(|h| h.join().expect("an LSTM thread panicked")),
            )
            .collect()
    })
}

/// The barrier between the steps of one recurrence. A step takes tens of microseconds, about
/// what a sleeping thread needs to wake, so waiting threads spin; after a few microseconds
/// they yield their core at every check, which on a machine with more busy threads than cores
/// lets the thread being waited for run (spinning 100x longer made two threads 4-8x slower
/// than one there).
pub(super) struct SpinBarrier {
    parties: usize,
    arrived: AtomicUsize,
    generation: AtomicUsize,
    abandoned: AtomicBool,
}

impl SpinBarrier {
    fn new(parties: usize) -> Self {
        Self {
            parties,
            arrived: AtomicUsize::new(0),
            generation: AtomicUsize::new(0),
            abandoned: AtomicBool::new(false),
        }
    }

    /// Returns once all parties have called `wait` as often as this one.
    pub(super) fn wait(&self) {
        if self.parties == 1 {
            return;
        }
        let generation = self.generation.load(Ordering::Acquire);
        if self.arrived.fetch_add(1, Ordering::AcqRel) + 1 == self.parties {
            self.arrived.store(0, Ordering::Relaxed);
            self.generation.fetch_add(1, Ordering::Release);
            return;
        }
        let mut spins = 0u32;
        while self.generation.load(Ordering::Acquire) == generation {
            assert!(
                !self.abandoned.load(Ordering::Relaxed),
                "another LSTM thread panicked"
            );
            if spins < 200 {
                spins += 1;
                std::hint::spin_loop();
            } else {
                std::thread::yield_now();
            }
        }
    }
}

/// Marks its barrier abandoned when dropped by a panicking thread.
struct AbandonOnPanic<'a>(&'a SpinBarrier);

impl Drop for AbandonOnPanic<'_> {
    fn drop(&mut self) {
        if std::thread::panicking() {
            self.0.abandoned.store(true, Ordering::Relaxed);
        }
    }
}

/// A buffer the threads of one recurrence share. Each thread writes only its own hidden units
/// of the current step; all read a step only after the barrier that ends it.
#[derive(Clone, Copy)]
pub(super) struct Shared {
    pub(super) ptr: *mut f32,
    len: usize,
}

// SAFETY: the buffer outlives the scoped threads (see `run_parts`), and the accessors' contracts
// keep the threads' accesses apart.
unsafe impl Send for Shared {}
unsafe impl Sync for Shared {}

impl Shared {
    pub(super) fn new(data: &mut [f32]) -> Self {
        Self {
            ptr: data.as_mut_ptr(),
            len: data.len(),
        }
    }

    /// A buffer nobody writes, for [`Shared::view`]: the `slice*` methods must not be used.
    pub(super) fn reading(data: &[f32]) -> Self {
        Self {
            ptr: data.as_ptr().cast_mut(),
            len: data.len(),
        }
    }

    /// # Safety
    /// No other thread may access `start..start + len` while the slice lives.
    pub(super) unsafe fn slice_mut<'a>(self, start: usize, len: usize) -> &'a mut [f32] {
        assert!(start + len <= self.len, "shared slice out of bounds");
        // SAFETY: in bounds (checked), and exclusive by the caller's contract.
        unsafe { std::slice::from_raw_parts_mut(self.ptr.add(start), len) }
    }

    /// # Safety
    /// No thread may write `start..start + len` while the slice lives.
    pub(super) unsafe fn slice<'a>(self, start: usize, len: usize) -> &'a [f32] {
        assert!(start + len <= self.len, "shared slice out of bounds");
        // SAFETY: in bounds (checked), and not written by the caller's contract.
        unsafe { std::slice::from_raw_parts(self.ptr.add(start), len) }
    }

    /// The `rows x cols` matrix whose first element is at `start` and whose rows lie
    /// `row_stride` apart (other threads may write the elements between them).
    pub(super) fn view<'a>(
        self,
        start: usize,
        rows: usize,
        cols: usize,
        row_stride: usize,
    ) -> View<'a> {
        View::strided(self.ptr, self.len, start, rows, cols, row_stride)
    }
}
