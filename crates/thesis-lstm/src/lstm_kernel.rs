//! The LSTM recurrence over a whole sequence, forward and backward, on plain `f32` buffers.
//!
//! Composed from burn's tensor ops, one LSTM step is about fifteen small autodiff nodes, and
//! the backward of the recurrent matmul adds a `[H, 4H]` gradient per step; at batch 16 and
//! 256 frames that bookkeeping, not arithmetic, dominated a training step (3.7 s against
//! TensorFlow's 1.5 s). Here a step is one `[B, H] x [H, 4H]` matrix product for the whole
//! batch and a vectorised pass over the gates; the backward keeps the gate activations of the
//! forward pass and computes the recurrent weight gradient as one large product after the loop
//! over time (the `gemm` crate, which burn's Flex backend also uses). The step products take
//! a hand-written AVX-512 kernel on weights packed once per recurrence (`packed_product`),
//! where `gemm` packed the `[H, 4H]` weights again at every step; batch 1 (a matrix-vector
//! product) takes `gemv`.
//!
//! Threads (`plan`): batch rows are independent, so a batch is cut into one range of rows
//! per thread, and the threads run their whole recurrences without ever waiting for each
//! other. A single row (batch 1) can only have its hidden units cut: each thread multiplies
//! the whole previous hidden state by its own units' gate columns, runs their gate pass, and
//! meets the others at a barrier after every step. That pays only on an idle machine, so
//! [`threads_for`] gives batch 1 a second thread only while a core is idle; [`set_threads`]
//! forces a count. The large
//! products (the recurrent weight gradient here, the input projections in burn) use `gemm`'s
//! thread pool either way.
//!
//! Layout (Keras): gates `i, f, c, o` side by side in the last dimension, pre-activations
//! `projected [B, T, 4H]` (input projection plus bias, computed outside), recurrent kernel
//! `[H, 4H]`, row-major everywhere.

use std::marker::PhantomData;
use std::ops::Range;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// Sizes of one recurrence.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Dims {
    /// Batch rows.
    pub batch: usize,
    /// Time steps.
    pub time: usize,
    /// Hidden width `H`.
    pub hidden: usize,
}

impl Dims {
    fn gates(&self) -> usize {
        4 * self.hidden
    }
}

/// What the forward pass returns and the backward pass needs.
#[derive(Clone, Debug, PartialEq)]
pub struct Forward {
    /// `[B, T, 2H]`: the hidden state `h_t` then the cell state `c_t` of every step.
    pub states: Vec<f32>,
    /// `[B, T, 4H]`: the gate activations `sigmoid(i), sigmoid(f), tanh(c~), sigmoid(o)`.
    pub activations: Vec<f32>,
}

/// Gradients of a recurrence's inputs.
#[derive(Clone, Debug, PartialEq)]
pub struct Gradients {
    /// `[B, T, 4H]`: of the pre-activations `projected`.
    pub projected: Vec<f32>,
    /// `[H, 4H]`: of the recurrent kernel.
    pub recurrent: Vec<f32>,
    /// `[B, H]`: of the initial hidden state.
    pub hidden0: Vec<f32>,
    /// `[B, H]`: of the initial cell state.
    pub cell0: Vec<f32>,
}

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

/// Runs the recurrence from the initial states `hidden0`, `cell0` (`[B, H]` each) on
/// `threads` threads. `projected [B, T, 4H]` is taken by value: its memory becomes the
/// activations.
pub fn forward(
    dims: Dims,
    projected: Vec<f32>,
    recurrent: &[f32],
    hidden0: &[f32],
    cell0: &[f32],
    threads: usize,
) -> Forward {
    let Dims {
        batch,
        time,
        hidden,
    } = dims;
    let g = dims.gates();
    assert_eq!(projected.len(), batch * time * g, "projected [B, T, 4H]");
    assert_eq!(recurrent.len(), hidden * g, "recurrent kernel [H, 4H]");
    assert_eq!(hidden0.len(), batch * hidden, "hidden0 [B, H]");
    assert_eq!(cell0.len(), batch * hidden, "cell0 [B, H]");

    // Each step turns its pre-activations into activations in place.
    let mut activations = projected;
    let mut states = vec![0.0f32; batch * time * 2 * hidden];
    let (parts, parties) = plan(dims, threads);
    let shared = (Shared::new(&mut activations), Shared::new(&mut states));
    let inputs = Initial {
        recurrent,
        hidden0,
        cell0,
    };
    run_parts(&parts, parties, |part, barrier| {
        forward_part(dims, part, &inputs, shared.0, shared.1, barrier)
    });
    Forward {
        states,
        activations,
    }
}

/// The recurrent kernel and the initial state, as both passes read them.
struct Initial<'a> {
    recurrent: &'a [f32],
    hidden0: &'a [f32],
    cell0: &'a [f32],
}

/// One thread's share of the forward pass: its batch rows and hidden units of every step.
fn forward_part(
    dims: Dims,
    part: &Part,
    inputs: &Initial<'_>,
    activations: Shared,
    states: Shared,
    barrier: &SpinBarrier,
) {
    let Dims {
        batch: _,
        time,
        hidden,
    } = dims;
    let Part { rows, units } = part;
    let (g, s, u) = (dims.gates(), 2 * hidden, units.len());
    let weights = StepWeights::new(
        gate_columns(inputs.recurrent, hidden, units.clone()),
        hidden,
        4 * u,
        rows.len(),
    );
    let mut product = vec![0.0f32; rows.len() * 4 * u];
    for t in 0..time {
        // product = h_{t-1} · W for this part's rows and units.
        let h_prev = if t == 0 {
            Shared::reading(inputs.hidden0).view(rows.start * hidden, rows.len(), hidden, hidden)
        } else {
            states.view(
                (rows.start * time + t - 1) * s,
                rows.len(),
                hidden,
                time * s,
            )
        };
        // What this step's gate pass reads and writes comes from memory while the product
        // runs (the rows lie a whole sequence apart, which the hardware does not foresee).
        for b in rows.clone() {
            let row = b * time + t;
            prefetch(activations.ptr, row * g + units.start, 3 * hidden + u);
            prefetch(states.ptr, row * s + units.start, hidden + u);
        }
        // SAFETY: `product` is this thread's own; every thread finished step t - 1 (the
        // barrier below, or its rows are its own) and none writes it any more.
        unsafe { product_into(&mut product, h_prev, &weights) };
        for (r, b) in rows.clone().enumerate() {
            let row = b * time + t;
            let own = |start: usize| start + units.start..start + units.end;
            // SAFETY: only this thread touches its units of step t in its rows, and step t - 1
            // is read only.
            let (gates, cell_prev, hidden_out, cell_out) = unsafe {
                let gate = |k: usize| activations.slice_mut(row * g + k * hidden + units.start, u);
                let cell_prev = if t == 0 {
                    &inputs.cell0[own(b * hidden)]
                } else {
                    states.slice((row - 1) * s + hidden + units.start, u)
                };
                (
                    [gate(0), gate(1), gate(2), gate(3)],
                    cell_prev,
                    states.slice_mut(row * s + units.start, u),
                    states.slice_mut(row * s + hidden + units.start, u),
                )
            };
            let recurrent = &product[r * 4 * u..(r + 1) * 4 * u];
            cell_forward(gates, recurrent, cell_prev, hidden_out, cell_out);
        }
        barrier.wait();
    }
}

/// Back-propagates `d_states [B, T, 2H]` (the loss gradient of every step's `h_t` and `c_t`)
/// through the recurrence that [`forward`] ran, on `threads` threads.
pub fn backward(
    dims: Dims,
    forward: &Forward,
    recurrent: &[f32],
    hidden0: &[f32],
    cell0: &[f32],
    d_states: &[f32],
    threads: usize,
) -> Gradients {
    let Dims {
        batch,
        time,
        hidden,
    } = dims;
    let g = dims.gates();
    assert_eq!(
        d_states.len(),
        batch * time * 2 * hidden,
        "d_states [B, T, 2H]"
    );
    assert_eq!(forward.states.len(), d_states.len(), "forward states");
    assert_eq!(forward.activations.len(), batch * time * g, "activations");
    assert_eq!(recurrent.len(), hidden * g, "recurrent kernel [H, 4H]");
    assert_eq!(cell0.len(), batch * hidden, "cell0 [B, H]");

    let mut d_projected = vec![0.0f32; batch * time * g];
    let (parts, parties) = plan(dims, threads);
    let shared = Shared::new(&mut d_projected);
    let inputs = Initial {
        recurrent,
        hidden0,
        cell0,
    };
    let carried = run_parts(&parts, parties, |part, barrier| {
        backward_part(dims, part, &inputs, forward, d_states, shared, barrier)
    });
    let mut d_hidden0 = vec![0.0f32; batch * hidden];
    let mut d_cell0 = vec![0.0f32; batch * hidden];
    for (Part { rows, units }, (dh, dc)) in parts.iter().zip(carried) {
        let u = units.len();
        for (r, b) in rows.clone().enumerate() {
            let own = b * hidden + units.start..b * hidden + units.end;
            d_hidden0[own.clone()].copy_from_slice(&dh[r * u..(r + 1) * u]);
            d_cell0[own].copy_from_slice(&dc[r * u..(r + 1) * u]);
        }
    }
    let d_recurrent = recurrent_gradient(dims, forward, hidden0, &d_projected, threads);
    Gradients {
        projected: d_projected,
        recurrent: d_recurrent,
        hidden0: d_hidden0,
        cell0: d_cell0,
    }
}

/// One thread's share of the backward pass: the gate gradients of its batch rows and hidden
/// units at every step. Returns the gradients of those rows' and units' initial hidden and
/// cell states, `[rows, units]` each.
fn backward_part(
    dims: Dims,
    part: &Part,
    inputs: &Initial<'_>,
    forward: &Forward,
    d_states: &[f32],
    d_projected: Shared,
    barrier: &SpinBarrier,
) -> (Vec<f32>, Vec<f32>) {
    let Dims {
        batch: _,
        time,
        hidden,
    } = dims;
    let Part { rows, units } = part;
    let (g, s, u) = (dims.gates(), 2 * hidden, units.len());
    let weights = StepWeights::new(
        gate_columns_transposed(inputs.recurrent, hidden, units.clone()),
        g,
        u,
        rows.len(),
    );
    // dL/dh and dL/dc carried from step t + 1 to step t, for this part.
    let mut dh = vec![0.0f32; rows.len() * u];
    let mut dc = vec![0.0f32; rows.len() * u];
    for t in (0..time).rev() {
        for (r, b) in rows.clone().enumerate() {
            let row = b * time + t;
            let own = |start: usize| start + units.start..start + units.end;
            let act = &forward.activations;
            let step = CellStep {
                gates: [
                    &act[own(row * g)],
                    &act[own(row * g + hidden)],
                    &act[own(row * g + 2 * hidden)],
                    &act[own(row * g + 3 * hidden)],
                ],
                cell: &forward.states[own(row * s + hidden)],
                cell_prev: if t == 0 {
                    &inputs.cell0[own(b * hidden)]
                } else {
                    &forward.states[own((row - 1) * s + hidden)]
                },
                d_hidden: &d_states[own(row * s)],
                d_cell: &d_states[own(row * s + hidden)],
            };
            // SAFETY: only this thread writes its units of step t in its rows.
            let d_gates = unsafe {
                let gate = |k: usize| d_projected.slice_mut(row * g + k * hidden + units.start, u);
                [gate(0), gate(1), gate(2), gate(3)]
            };
            let carry = (&mut dh[r * u..(r + 1) * u], &mut dc[r * u..(r + 1) * u]);
            cell_backward(&step, carry, d_gates);
        }
        barrier.wait();
        // dh_{t-1} = dG_t · Wᵀ for this part.
        let d_gates = d_projected.view((rows.start * time + t) * g, rows.len(), g, time * g);
        // What the next step's gate pass reads and writes comes from memory meanwhile.
        if t > 0 {
            for b in rows.clone() {
                let row = b * time + t - 1;
                let span = 3 * hidden + u;
                prefetch(forward.activations.as_ptr(), row * g + units.start, span);
                prefetch(d_projected.ptr, row * g + units.start, span);
                prefetch(d_states.as_ptr(), row * s + units.start, hidden + u);
                prefetch(forward.states.as_ptr(), row * s + hidden + units.start, u);
                if t > 1 {
                    prefetch(
                        forward.states.as_ptr(),
                        (row - 1) * s + hidden + units.start,
                        u,
                    );
                }
            }
        }
        // SAFETY: `dh` is this thread's own; step t of `d_projected` is complete (the barrier,
        // or its rows are this thread's) and nobody writes it any more.
        unsafe { product_into(&mut dh, d_gates, &weights) };
    }
    (dh, dc)
}

/// `dW = Σ_t h_{t-1}ᵀ dG_t`, as one product over all (batch, step) rows.
fn recurrent_gradient(
    dims: Dims,
    forward: &Forward,
    hidden0: &[f32],
    d_projected: &[f32],
    threads: usize,
) -> Vec<f32> {
    let Dims {
        batch,
        time,
        hidden,
    } = dims;
    let (g, s) = (dims.gates(), 2 * hidden);
    let mut hidden_prev = vec![0.0f32; batch * time * hidden];
    for b in 0..batch {
        for t in 0..time {
            let dst = &mut hidden_prev[(b * time + t) * hidden..(b * time + t + 1) * hidden];
            if t == 0 {
                dst.copy_from_slice(&hidden0[b * hidden..(b + 1) * hidden]);
            } else {
                let p = (b * time + t - 1) * s;
                dst.copy_from_slice(&forward.states[p..p + hidden]);
            }
        }
    }
    let mut d_recurrent = vec![0.0f32; hidden * g];
    matmul_add(
        &mut d_recurrent,
        View::rows(&hidden_prev, batch * time, hidden).transposed(),
        View::rows(d_projected, batch * time, g),
        threads,
    );
    d_recurrent
}

/// Asks for the cache lines of `len` values from `base + start` ahead of their use. Only a hint:
/// it reads nothing and cannot fault, so the range may be approximate.
#[inline]
fn prefetch(base: *const f32, start: usize, len: usize) {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
        let first = base.wrapping_add(start).cast::<i8>();
        for line in (0..len * 4).step_by(64) {
            // SAFETY: a prefetch of any address is defined (it is dropped if invalid).
            unsafe { _mm_prefetch::<_MM_HINT_T0>(first.wrapping_add(line)) };
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = (base, start, len);
}

/// The share of one thread: some batch rows and some hidden units of every step.
#[derive(Clone, Debug, PartialEq, Eq)]
struct Part {
    rows: Range<usize>,
    units: Range<usize>,
}

/// How `threads` threads share a recurrence, and how many of them meet at each step's
/// barrier. Batch rows are independent, so several rows are cut between the threads, which
/// then never wait for each other (nor lose time when the machine deschedules one); a single
/// row has its hidden units cut, and its threads meet after every step.
fn plan(dims: Dims, threads: usize) -> (Vec<Part>, usize) {
    let Dims { batch, hidden, .. } = dims;
    if batch > 1 {
        let rows = split(batch, threads);
        let parts = rows.into_iter().map(|rows| Part {
            rows,
            units: 0..hidden,
        });
        (parts.collect(), 1)
    } else {
        let units = split(hidden, threads);
        let parties = units.len();
        let parts = units.into_iter().map(|units| Part {
            rows: 0..batch,
            units,
        });
        (parts.collect(), parties)
    }
}

/// `0..n` cut into at most `parts` contiguous, near-equal, non-empty ranges.
fn split(n: usize, parts: usize) -> Vec<Range<usize>> {
    let parts = parts.clamp(1, n.max(1));
    (0..parts)
        .map(|p| n * p / parts..n * (p + 1) / parts)
        .collect()
}

/// The columns of the four gates of `units` from the recurrent kernel `[H, 4H]`, as a
/// row-major `[H, 4u]` matrix (gates side by side): one product per step gives a thread all
/// it needs, and `gemm` reads it without packing.
fn gate_columns(recurrent: &[f32], hidden: usize, units: Range<usize>) -> Vec<f32> {
    let mut columns = Vec::with_capacity(hidden * 4 * units.len());
    for row in recurrent.chunks_exact(4 * hidden) {
        for k in 0..4 {
            columns.extend_from_slice(&row[k * hidden + units.start..k * hidden + units.end]);
        }
    }
    columns
}

/// The rows of `units` of the recurrent kernel `[H, 4H]`, transposed to a row-major
/// `[4H, u]` matrix: the layout `gemm` reads without packing for `dG_t · Wᵀ`.
fn gate_columns_transposed(recurrent: &[f32], hidden: usize, units: Range<usize>) -> Vec<f32> {
    let (g, u) = (4 * hidden, units.len());
    let mut transposed = vec![0.0f32; g * u];
    for (jj, j) in units.enumerate() {
        for (n, &w) in recurrent[j * g..(j + 1) * g].iter().enumerate() {
            transposed[n * u + jj] = w;
        }
    }
    transposed
}

/// Runs `work` once per part, the first on this thread and the others on scoped threads, with
/// a barrier for `parties` of them; returns the results in the order of `parts`.
fn run_parts<R: Send>(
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
struct SpinBarrier {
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
    fn wait(&self) {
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
struct Shared {
    ptr: *mut f32,
    len: usize,
}

// SAFETY: the buffer outlives the scoped threads (see `run_parts`), and the accessors' contracts
// keep the threads' accesses apart.
unsafe impl Send for Shared {}
unsafe impl Sync for Shared {}

impl Shared {
    fn new(data: &mut [f32]) -> Self {
        Self {
            ptr: data.as_mut_ptr(),
            len: data.len(),
        }
    }

    /// A buffer nobody writes, for [`Shared::view`]: the `slice*` methods must not be used.
    fn reading(data: &[f32]) -> Self {
        Self {
            ptr: data.as_ptr().cast_mut(),
            len: data.len(),
        }
    }

    /// # Safety
    /// No other thread may access `start..start + len` while the slice lives.
    unsafe fn slice_mut<'a>(self, start: usize, len: usize) -> &'a mut [f32] {
        assert!(start + len <= self.len, "shared slice out of bounds");
        // SAFETY: in bounds (checked), and exclusive by the caller's contract.
        unsafe { std::slice::from_raw_parts_mut(self.ptr.add(start), len) }
    }

    /// # Safety
    /// No thread may write `start..start + len` while the slice lives.
    unsafe fn slice<'a>(self, start: usize, len: usize) -> &'a [f32] {
        assert!(start + len <= self.len, "shared slice out of bounds");
        // SAFETY: in bounds (checked), and not written by the caller's contract.
        unsafe { std::slice::from_raw_parts(self.ptr.add(start), len) }
    }

    /// The `rows x cols` matrix whose first element is at `start` and whose rows lie
    /// `row_stride` apart (other threads may write the elements between them).
    fn view<'a>(self, start: usize, rows: usize, cols: usize, row_stride: usize) -> View<'a> {
        View::strided(self.ptr, self.len, start, rows, cols, row_stride)
    }
}

/// A read-only matrix view with element `(r, c)` at `ptr + r * row_stride + c * col_stride`.
/// A raw pointer rather than a slice: a view into a shared buffer must not claim the elements
/// between its rows, which other threads write.
#[derive(Clone, Copy)]
struct View<'a> {
    ptr: *const f32,
    rows: usize,
    cols: usize,
    row_stride: usize,
    col_stride: usize,
    data: PhantomData<&'a [f32]>,
}

impl<'a> View<'a> {
    /// A row-major `rows x cols` matrix filling `data`.
    fn rows(data: &'a [f32], rows: usize, cols: usize) -> Self {
        assert_eq!(data.len(), rows * cols, "matrix of {rows} x {cols}");
        Self::strided(data.as_ptr(), data.len(), 0, rows, cols, cols)
    }

    /// Rows of `cols` elements `row_stride` apart from `start` in a buffer of `len` elements.
    fn strided(
        ptr: *const f32,
        len: usize,
        start: usize,
        rows: usize,
        cols: usize,
        row_stride: usize,
    ) -> Self {
        if rows > 0 && cols > 0 {
            assert!(
                start + (rows - 1) * row_stride + cols <= len,
                "matrix view out of bounds"
            );
        }
        Self {
            // SAFETY: `start` is within the buffer (checked above) or the view is empty.
            ptr: ptr.wrapping_add(start),
            rows,
            cols,
            row_stride,
            col_stride: 1,
            data: PhantomData,
        }
    }

    fn transposed(self) -> Self {
        Self {
            rows: self.cols,
            cols: self.rows,
            row_stride: self.col_stride,
            col_stride: self.row_stride,
            ..self
        }
    }
}

/// A part's recurrent weights `[k, n]` as its per-step products read them: row-major, and for
/// several rows on a CPU with AVX-512 also packed for [`packed_product`] (packed once per
/// recurrence; `gemm` would pack the weights again at every step).
struct StepWeights {
    plain: Vec<f32>,
    k: usize,
    n: usize,
    packed: Option<Packed>,
}

impl StepWeights {
    /// `plain` is row-major `[k, n]`; `rows` the rows of the products it will take part in.
    fn new(plain: Vec<f32>, k: usize, n: usize, rows: usize) -> Self {
        assert_eq!(plain.len(), k * n, "weights [k, n]");
        let packed = (rows > 1 && packed_product_available()).then(|| Packed::new(&plain, k, n));
        Self {
            plain,
            k,
            n,
            packed,
        }
    }
}

/// Columns per panel of [`Packed`]: three 16-lane vectors.
const PANEL: usize = 48;

/// A row-major `[k, n]` matrix cut into panels of [`PANEL`] columns, each stored as `k` rows of
/// `PANEL` contiguous values (the last panel zero-padded): what [`packed_product`] streams.
struct Packed {
    data: Vec<f32>,
    k: usize,
    n: usize,
}

impl Packed {
    fn new(plain: &[f32], k: usize, n: usize) -> Self {
        let panels = n.div_ceil(PANEL);
        let mut data = vec![0.0f32; panels * k * PANEL];
        for (p, panel) in data.chunks_exact_mut(k * PANEL).enumerate() {
            let (start, width) = (p * PANEL, PANEL.min(n - p * PANEL));
            for (kk, row) in panel.chunks_exact_mut(PANEL).enumerate() {
                row[..width].copy_from_slice(&plain[kk * n + start..kk * n + start + width]);
            }
        }
        Self { data, k, n }
    }
}

/// `dst [m, n] = lhs [m, k] · weights [k, n]` (`dst` and `weights` row-major) on this
/// thread: the per-step product of the recurrence. One row (batch 1) is a matrix-vector
/// product, which [`gemv`] does at the speed the weights stream from cache; several rows take
/// [`packed_product`] where the weights were packed for it.
///
/// # Safety
/// No thread may write `lhs`'s elements meanwhile.
unsafe fn product_into(dst: &mut [f32], lhs: View<'_>, weights: &StepWeights) {
    let (k, n) = (weights.k, weights.n);
    assert_eq!(lhs.cols, k, "inner dimensions");
    assert_eq!(dst.len(), lhs.rows * n, "product [m, n]");
    if let Some(packed) = &weights.packed {
        // SAFETY: the caller's contract.
        unsafe { packed_product(dst, lhs, packed) };
        return;
    }
    if lhs.rows == 1 {
        // SAFETY: the view addresses `k` contiguous elements (column stride 1, checked when it
        // was made), which nobody writes (the caller's contract).
        let x = unsafe { std::slice::from_raw_parts(lhs.ptr, k) };
        if gemv(x, &weights.plain, dst) {
            return;
        }
    }
    // SAFETY: `dst` is exclusively borrowed and exactly m x n; the view is the caller's.
    unsafe {
        matmul(
            dst.as_mut_ptr(),
            n,
            lhs,
            View::rows(&weights.plain, k, n),
            false,
            1,
        )
    };
}

/// Whether [`packed_product`] runs here (AVX-512).
fn packed_product_available() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::is_x86_feature_detected!("avx512f")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// `dst [m, n] = lhs [m, k] · packed [k, n]` for the recurrence's step shapes (a few rows,
/// `k` and `n` in the hundreds): tiles of up to 8 rows by one panel, whose 24 vector sums stay
/// in registers while the panel streams past once. Every sum runs over `k` in order, one
/// fused multiply-add at a time from zero, as in [`gemv`], so a row's result does not depend
/// on how many rows are multiplied with it.
///
/// # Safety
/// No thread may write `lhs`'s elements meanwhile; the CPU must have AVX-512
/// ([`packed_product_available`]).
unsafe fn packed_product(dst: &mut [f32], lhs: View<'_>, packed: &Packed) {
    assert!(
        lhs.col_stride == 1 && lhs.cols == packed.k,
        "lhs [m, k], rows contiguous"
    );
    assert_eq!(dst.len(), lhs.rows * packed.n, "product [m, n]");
    #[cfg(target_arch = "x86_64")]
    // SAFETY: the caller's contract; the sizes are checked above.
    unsafe {
        packed::product_avx512(dst, lhs, packed)
    };
    #[cfg(not(target_arch = "x86_64"))]
    unreachable!("packed weights are made only where AVX-512 is available");
}

#[cfg(target_arch = "x86_64")]
mod packed {
    use std::arch::x86_64::{
        __m512, _mm512_fmadd_ps, _mm512_loadu_ps, _mm512_mask_storeu_ps, _mm512_set1_ps,
        _mm512_setzero_ps,
    };

    use super::{PANEL, Packed, View};

    /// See [`super::packed_product`]; sizes checked there.
    #[target_feature(enable = "avx512f")]
    pub(super) unsafe fn product_avx512(dst: &mut [f32], lhs: View<'_>, packed: &Packed) {
        let (m, k, n) = (lhs.rows, packed.k, packed.n);
        for p in 0..n.div_ceil(PANEL) {
            let start = p * PANEL;
            let width = PANEL.min(n - start);
            // Lanes of each of the panel's three vectors that hold columns of the product.
            let mask = |v: usize| {
                let lanes = width.saturating_sub(16 * v).min(16);
                ((1u32 << lanes) - 1) as u16
            };
            let masks = [mask(0), mask(1), mask(2)];
            let vectors = width.div_ceil(16);
            // SAFETY (all below): the panel holds k x PANEL values; rows r0..r0 + mr of lhs
            // and of dst are in bounds (the view was checked when made, dst is m x n), and
            // the masks keep the stores within the n columns.
            let panel = unsafe { packed.data.as_ptr().add(p * k * PANEL) };
            let mut r0 = 0;
            while r0 < m {
                let mr = (m - r0).min(8);
                let a = lhs.ptr.wrapping_add(r0 * lhs.row_stride);
                let d = unsafe { dst.as_mut_ptr().add(r0 * n + start) };
                let tile = Tile {
                    a,
                    lda: lhs.row_stride,
                    panel,
                    k,
                    dst: d,
                    ldd: n,
                    masks,
                };
                macro_rules! by_rows {
                    ($nv:literal) => {
                        match mr {
                            8 => unsafe { tile.run::<8, $nv>() },
                            7 => unsafe { tile.run::<7, $nv>() },
                            6 => unsafe { tile.run::<6, $nv>() },
                            5 => unsafe { tile.run::<5, $nv>() },
                            4 => unsafe { tile.run::<4, $nv>() },
                            3 => unsafe { tile.run::<3, $nv>() },
                            2 => unsafe { tile.run::<2, $nv>() },
                            _ => unsafe { tile.run::<1, $nv>() },
                        }
                    };
                }
                match vectors {
                    3 => by_rows!(3),
                    2 => by_rows!(2),
                    _ => by_rows!(1),
                }
                r0 += mr;
            }
        }
    }

    /// One tile: `MR` rows of `lhs` (from `a`, `lda` apart) times `NV` vectors of a panel.
    struct Tile {
        a: *const f32,
        lda: usize,
        panel: *const f32,
        k: usize,
        dst: *mut f32,
        ldd: usize,
        masks: [u16; 3],
    }

    impl Tile {
        /// # Safety
        /// The pointers address `MR` rows of `k` values, `k` panel rows and `MR` rows of the
        /// masked destination; AVX-512 is available.
        #[target_feature(enable = "avx512f")]
        #[inline]
        unsafe fn run<const MR: usize, const NV: usize>(&self) {
            let mut sums: [[__m512; NV]; MR] = [[_mm512_setzero_ps(); NV]; MR];
            for kk in 0..self.k {
                // SAFETY: in bounds by the contract.
                unsafe {
                    let row = self.panel.add(kk * PANEL);
                    let mut w: [__m512; NV] = [_mm512_setzero_ps(); NV];
                    for (v, w) in w.iter_mut().enumerate() {
                        *w = _mm512_loadu_ps(row.add(16 * v));
                    }
                    for (r, sums) in sums.iter_mut().enumerate() {
                        let x = _mm512_set1_ps(*self.a.add(r * self.lda + kk));
                        for (sum, &w) in sums.iter_mut().zip(&w) {
                            *sum = _mm512_fmadd_ps(x, w, *sum);
                        }
                    }
                }
            }
            for (r, sums) in sums.iter().enumerate() {
                for (v, &sum) in sums.iter().enumerate() {
                    // SAFETY: the masks keep the store within the destination's columns.
                    unsafe {
                        _mm512_mask_storeu_ps(
                            self.dst.add(r * self.ldd + 16 * v),
                            self.masks[v],
                            sum,
                        )
                    };
                }
            }
        }
    }
}

/// `out [n] = x [k] · w [k, n]` (row-major) with AVX2; `false` (and nothing done) on a CPU
/// without it, where `gemm` does it instead. (An AVX-512 version, with twice the columns per
/// block, was 5% slower in the whole forward pass on the 2-core test machine.)
fn gemv(x: &[f32], w: &[f32], out: &mut [f32]) -> bool {
    assert_eq!(w.len(), x.len() * out.len(), "w [k, n]");
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
        // SAFETY: the CPU has the features the function is compiled for.
        unsafe { gemv_avx2(x, w, out) };
        return true;
    }
    false
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn gemv_avx2(x: &[f32], w: &[f32], out: &mut [f32]) {
    gemv_body::<64>(x, w, out);
}

/// `BLOCK` columns at a time: their sums stay in eight vector registers while the rows of
/// `w` stream past, so `w` is read once and nothing else is. Compiled with FMA only.
#[inline(always)]
fn gemv_body<const BLOCK: usize>(x: &[f32], w: &[f32], out: &mut [f32]) {
    let n = out.len();
    let mut start = 0;
    while start < n {
        let width = BLOCK.min(n - start);
        let mut sums = [0.0f32; BLOCK];
        if width == BLOCK {
            for (k, &xk) in x.iter().enumerate() {
                let row = &w[k * n + start..k * n + start + BLOCK];
                for j in 0..BLOCK {
                    sums[j] = xk.mul_add(row[j], sums[j]);
                }
            }
        } else {
            for (k, &xk) in x.iter().enumerate() {
                let row = &w[k * n + start..k * n + start + width];
                for (sum, &wkj) in sums.iter_mut().zip(row) {
                    *sum = xk.mul_add(wkj, *sum);
                }
            }
        }
        out[start..start + width].copy_from_slice(&sums[..width]);
        start += width;
    }
}

/// `dst [m, n] (row-major) += lhs [m, k] · rhs [k, n]`, on `threads` threads.
fn matmul_add(dst: &mut [f32], lhs: View<'_>, rhs: View<'_>, threads: usize) {
    assert_eq!(dst.len(), lhs.rows * rhs.cols, "destination [m, n]");
    // SAFETY: `dst` is exactly m x n and exclusively borrowed, so it aliases neither view.
    unsafe { matmul(dst.as_mut_ptr(), rhs.cols, lhs, rhs, true, threads) };
}

/// `dst [m, n]` (rows `dst_row_stride` apart) `= lhs [m, k] · rhs [k, n]`, plus the old `dst`
/// when `accumulate`, on `threads` threads (`gemm`'s pool for more than one).
///
/// # Safety
/// `dst` must be valid for writes of the `m x n` elements it addresses, which no other thread
/// may access meanwhile; no thread may write the views' elements meanwhile.
unsafe fn matmul(
    dst: *mut f32,
    dst_row_stride: usize,
    lhs: View<'_>,
    rhs: View<'_>,
    accumulate: bool,
    threads: usize,
) {
    let (m, k, n) = (lhs.rows, lhs.cols, rhs.cols);
    assert_eq!(rhs.rows, k, "inner dimensions");
    if m == 0 || n == 0 {
        return;
    }
    let parallelism = if threads > 1 {
        gemm::Parallelism::Rayon(threads)
    } else {
        gemm::Parallelism::None
    };
    // SAFETY: the views were bounds-checked when made, `dst` is the caller's contract.
    unsafe {
        gemm::gemm(
            m,
            n,
            k,
            dst,
            1,
            dst_row_stride as isize,
            accumulate,
            lhs.ptr,
            lhs.col_stride as isize,
            lhs.row_stride as isize,
            rhs.ptr,
            rhs.col_stride as isize,
            rhs.row_stride as isize,
            1.0,
            1.0,
            false,
            false,
            false,
            parallelism,
        );
    }
}

/// One step of the LSTM equations for some hidden units of one batch row. `gates` hold the
/// pre-activations without the recurrent term, which `recurrent` holds (`[i | f | c | o]`,
/// `u` each), and are overwritten with the activations; writes `h_t` and `c_t`.
fn cell_forward(
    gates: [&mut [f32]; 4],
    recurrent: &[f32],
    cell_prev: &[f32],
    hidden: &mut [f32],
    cell: &mut [f32],
) {
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx512f") {
        // SAFETY: the CPU has the features the function is compiled for.
        return unsafe { cell_forward_avx512(gates, recurrent, cell_prev, hidden, cell) };
    }
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
        // SAFETY: the CPU has the features the function is compiled for.
        return unsafe { cell_forward_avx2(gates, recurrent, cell_prev, hidden, cell) };
    }
    cell_forward_body(gates, recurrent, cell_prev, hidden, cell)
}

/// [`cell_forward_body`] compiled for AVX-512: sixteen units per instruction.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx2,fma")]
fn cell_forward_avx512(
    gates: [&mut [f32]; 4],
    recurrent: &[f32],
    cell_prev: &[f32],
    hidden: &mut [f32],
    cell: &mut [f32],
) {
    cell_forward_body(gates, recurrent, cell_prev, hidden, cell)
}

/// [`cell_forward_body`] compiled for AVX2: eight units per instruction.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn cell_forward_avx2(
    gates: [&mut [f32]; 4],
    recurrent: &[f32],
    cell_prev: &[f32],
    hidden: &mut [f32],
    cell: &mut [f32],
) {
    cell_forward_body(gates, recurrent, cell_prev, hidden, cell)
}

#[inline(always)]
fn cell_forward_body(
    gates: [&mut [f32]; 4],
    recurrent: &[f32],
    cell_prev: &[f32],
    hidden: &mut [f32],
    cell: &mut [f32],
) {
    let u = hidden.len();
    let [i, f, c, o] = gates;
    assert!(i.len() == u && f.len() == u && c.len() == u && o.len() == u);
    assert!(recurrent.len() == 4 * u && cell_prev.len() == u && cell.len() == u);
    let (ri, rest) = recurrent.split_at(u);
    let (rf, rest) = rest.split_at(u);
    let (rc, ro) = rest.split_at(u);
    for j in 0..u {
        let ig = sigmoid(i[j] + ri[j]);
        let fg = sigmoid(f[j] + rf[j]);
        let cand = tanh(c[j] + rc[j]);
        let og = sigmoid(o[j] + ro[j]);
        let new_cell = flush(fg * cell_prev[j] + ig * cand);
        i[j] = flush(ig);
        f[j] = flush(fg);
        c[j] = flush(cand);
        o[j] = flush(og);
        cell[j] = new_cell;
        hidden[j] = flush(og * tanh(new_cell));
    }
}

/// What the backward pass of one step reads for some hidden units of one batch row.
struct CellStep<'a> {
    /// The activations `i, f, c~, o`.
    gates: [&'a [f32]; 4],
    /// `c_t`.
    cell: &'a [f32],
    /// `c_{t-1}`.
    cell_prev: &'a [f32],
    /// The loss gradient of `h_t` itself (not through later steps).
    d_hidden: &'a [f32],
    /// The loss gradient of `c_t` itself.
    d_cell: &'a [f32],
}

/// The backward pass of one step for some hidden units of one batch row: from the gradients
/// `carry = (dh, dc)` that later steps pass back to `h_t` and `c_t`, writes the gate
/// pre-activation gradients `d_gates` and leaves in `dc` the gradient passed on to `c_{t-1}`
/// (`dh` is then free for the product that gives `h_{t-1}`'s).
fn cell_backward(step: &CellStep<'_>, carry: (&mut [f32], &mut [f32]), d_gates: [&mut [f32]; 4]) {
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx512f") {
        // SAFETY: the CPU has the features the function is compiled for.
        return unsafe { cell_backward_avx512(step, carry, d_gates) };
    }
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
        // SAFETY: the CPU has the features the function is compiled for.
        return unsafe { cell_backward_avx2(step, carry, d_gates) };
    }
    cell_backward_body(step, carry, d_gates)
}

/// [`cell_backward_body`] compiled for AVX-512.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx2,fma")]
fn cell_backward_avx512(
    step: &CellStep<'_>,
    carry: (&mut [f32], &mut [f32]),
    d_gates: [&mut [f32]; 4],
) {
    cell_backward_body(step, carry, d_gates)
}

/// [`cell_backward_body`] compiled for AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn cell_backward_avx2(
    step: &CellStep<'_>,
    carry: (&mut [f32], &mut [f32]),
    d_gates: [&mut [f32]; 4],
) {
    cell_backward_body(step, carry, d_gates)
}

#[inline(always)]
fn cell_backward_body(
    step: &CellStep<'_>,
    (dh, dc): (&mut [f32], &mut [f32]),
    d_gates: [&mut [f32]; 4],
) {
    let u = dh.len();
    let [i, f, c, o] = step.gates;
    let [di, df, dcand, dout] = d_gates;
    assert!(i.len() == u && f.len() == u && c.len() == u && o.len() == u && dc.len() == u);
    assert!(di.len() == u && df.len() == u && dcand.len() == u && dout.len() == u);
    assert!(step.cell.len() == u && step.cell_prev.len() == u);
    assert!(step.d_hidden.len() == u && step.d_cell.len() == u);
    for j in 0..u {
        let tanh_c = tanh(step.cell[j]);
        let d_h = flush(step.d_hidden[j] + dh[j]);
        let d_c = flush(step.d_cell[j] + dc[j] + d_h * o[j] * (1.0 - tanh_c * tanh_c));
        dc[j] = flush(d_c * f[j]);
        di[j] = flush(d_c * c[j] * i[j] * (1.0 - i[j]));
        df[j] = flush(d_c * step.cell_prev[j] * f[j] * (1.0 - f[j]));
        dcand[j] = flush(d_c * i[j] * (1.0 - c[j] * c[j]));
        dout[j] = flush(d_h * tanh_c * o[j] * (1.0 - o[j]));
    }
}

/// `e^x` to about 2 ulp for `x` in `[-87, 88]` (clamped outside), in plain arithmetic that
/// the compiler vectorises, where `f32::exp` is a call per element: 2^n times a degree-6
/// polynomial on `[-ln 2 / 2, ln 2 / 2]` (Cephes' `expf`).
#[inline(always)]
fn exp(x: f32) -> f32 {
    const LOG2_E: f32 = std::f32::consts::LOG2_E;
    // ln 2 in two parts, so that n * LN2_HI is exact.
    const LN2_HI: f32 = 0.693_359_4;
    const LN2_LO: f32 = -2.121_944_4e-4;
    let x = x.clamp(-87.0, 88.0);
    let n = (x * LOG2_E + 0.5).floor();
    let r = x - n * LN2_HI - n * LN2_LO;
    let mut p = 1.987_569_1e-4;
    p = p * r + 1.398_199_9e-3;
    p = p * r + 8.333_452e-3;
    p = p * r + 4.166_579_6e-2;
    p = p * r + 1.666_666_5e-1;
    p = p * r + 0.5;
    let e_r = p * r * r + r + 1.0;
    // 2^n: adding 1.5 * 2^23 leaves the integer n + 127 (2..=254 after the clamp) in the low
    // bits of the sum, which the shift moves into the exponent field. The same bits as
    // `((n as i32 + 127) as u32) << 23`, without the saturating float-to-int conversion, which
    // the compiler does not vectorise (it took most of the gate pass's time).
    let biased = (n + (127.0 + 12_582_912.0)).to_bits() << 23;
    e_r * f32::from_bits(biased)
}

/// Values below this magnitude are written as zero. Saturated gates (a sigmoid of -90 is
/// 8e-40) otherwise fill the activations, states and gradients with subnormal numbers, on
/// which x86 CPUs take a slow path: after a few unclipped Adam steps on random targets,
/// training steps went from 0.6 s to 2.7 s. Nothing this small matters next to the O(1)
/// values it is summed with, or to Adam's epsilon (1e-7) in the updates it would feed.
const TINY: f32 = 1e-30;

#[inline(always)]
fn flush(x: f32) -> f32 {
    if x.abs() < TINY { 0.0 } else { x }
}

#[inline(always)]
fn sigmoid(x: f32) -> f32 {
    1.0 / (1.0 + exp(-x))
}

/// `tanh(x) = 1 - 2 / (1 + e^{2x})`: absolute error about 1e-7, which is what the LSTM's
/// sums see.
#[inline(always)]
fn tanh(x: f32) -> f32 {
    1.0 - 2.0 / (1.0 + exp(2.0 * x))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pseudo_random(n: usize, seed: u32, scale: f32) -> Vec<f32> {
        let mut stream = random::SplitMix64::new(u64::from(seed));
        (0..n)
            .map(|_| ((stream.next_unit() - 0.5) * 2.0 * f64::from(scale)) as f32)
            .collect()
    }

    fn setup(dims: Dims) -> (Vec<f32>, Vec<f32>, Vec<f32>, Vec<f32>) {
        let g = 4 * dims.hidden;
        (
            pseudo_random(dims.batch * dims.time * g, 1, 1.0),
            pseudo_random(dims.hidden * g, 2, 0.5),
            pseudo_random(dims.batch * dims.hidden, 3, 0.5),
            pseudo_random(dims.batch * dims.hidden, 4, 0.5),
        )
    }

    /// A scalar loss of the states with known, varied weights: sum(w * states).
    #[allow(clippy::too_many_arguments)]
    fn loss(
        dims: Dims,
        p: &[f32],
        w: &[f32],
        h0: &[f32],
        c0: &[f32],
        weights: &[f32],
        threads: usize,
    ) -> f64 {
        let out = forward(dims, p.to_vec(), w, h0, c0, threads);
        out.states
            .iter()
            .zip(weights)
            .map(|(&s, &k)| f64::from(s) * f64::from(k))
            .sum()
    }

    fn matmul_add_1(dst: &mut [f32], lhs: View<'_>, rhs: View<'_>) {
        matmul_add(dst, lhs, rhs, 1);
    }

    #[test]
    fn matmul_add_matches_a_naive_product_with_transposes() {
        let a = pseudo_random(3 * 5, 7, 1.0);
        let b = pseudo_random(5 * 4, 8, 1.0);
        let mut dst = vec![1.0f32; 3 * 4];
        matmul_add_1(&mut dst, View::rows(&a, 3, 5), View::rows(&b, 5, 4));
        for r in 0..3 {
            for c in 0..4 {
                let want: f32 = 1.0 + (0..5).map(|k| a[r * 5 + k] * b[k * 4 + c]).sum::<f32>();
                assert!((dst[r * 4 + c] - want).abs() < 1e-5);
            }
        }
        // aᵀ [5, 3] · a [3, 5], on one and on two threads.
        for threads in [1, 2] {
            let mut gram = vec![0.0f32; 25];
            matmul_add(
                &mut gram,
                View::rows(&a, 3, 5).transposed(),
                View::rows(&a, 3, 5),
                threads,
            );
            for r in 0..5 {
                for c in 0..5 {
                    let want: f32 = (0..3).map(|k| a[k * 5 + r] * a[k * 5 + c]).sum();
                    assert!((gram[r * 5 + c] - want).abs() < 1e-5);
                }
            }
        }
    }

    #[test]
    fn products_agree_in_both_layouts_of_the_right_factor() {
        let w = pseudo_random(37 * 29, 5, 1.0);
        for m in [1, 3, 4, 5, 9] {
            let a = pseudo_random(m * 37, 6, 1.0);
            // a [m, 37] · w [37, 29], and a · (wᵀ)ᵀ through the dot-product path.
            let mut fast = vec![0.5f32; m * 29];
            matmul_add_1(&mut fast, View::rows(&a, m, 37), View::rows(&w, 37, 29));
            let wt: Vec<f32> = (0..29 * 37).map(|i| w[(i % 37) * 29 + i / 37]).collect();
            let mut via_transpose = vec![0.5f32; m * 29];
            matmul_add_1(
                &mut via_transpose,
                View::rows(&a, m, 37),
                View::rows(&wt, 29, 37).transposed(),
            );
            for r in 0..m {
                for c in 0..29 {
                    let want: f32 =
                        0.5 + (0..37).map(|k| a[r * 37 + k] * w[k * 29 + c]).sum::<f32>();
                    assert!((fast[r * 29 + c] - want).abs() < 1e-4, "m {m}");
                    assert!((via_transpose[r * 29 + c] - want).abs() < 1e-4, "m {m}");
                }
            }
        }
    }

    /// The matrix-vector product, full blocks and remainders.
    #[test]
    #[cfg(target_arch = "x86_64")]
    fn matrix_vector_products_match_a_naive_product() {
        for (k, n) in [(3, 5), (7, 64), (9, 130), (300, 300), (11, 1200)] {
            let x = pseudo_random(k, 13, 1.0);
            let w = pseudo_random(k * n, 14, 1.0);
            let want: Vec<f32> = (0..n)
                .map(|j| (0..k).map(|i| x[i] * w[i * n + j]).sum())
                .collect();
            if !(std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma")) {
                return;
            }
            let mut out = vec![f32::NAN; n];
            // SAFETY: the CPU has the features (checked above).
            unsafe { gemv_avx2(&x, &w, &mut out) };
            for (j, (a, b)) in out.iter().zip(&want).enumerate() {
                assert!((a - b).abs() < 1e-4 * (1.0 + b.abs()), "{k}x{n} [{j}]");
            }
        }
    }

    /// The packed product, for tiles of every row count and panels of every width, matches a
    /// naive product, and each row gives the matrix-vector product's bits.
    #[test]
    fn packed_products_match_a_naive_product_and_the_matrix_vector_bits() {
        if !packed_product_available() {
            return;
        }
        for (k, n) in [(3, 5), (7, 48), (9, 130), (300, 300), (37, 97)] {
            let w = pseudo_random(k * n, 15, 1.0);
            let packed = Packed::new(&w, k, n);
            for m in [1, 2, 5, 8, 9, 17] {
                // Rows `k + 3` apart, as the recurrence's strided views are.
                let stride = k + 3;
                let a = pseudo_random(m * stride, 16, 1.0);
                let view = View::strided(a.as_ptr(), a.len(), 0, m, k, stride);
                let mut out = vec![f32::NAN; m * n];
                // SAFETY: nobody writes `a`; AVX-512 is available (checked above).
                unsafe { packed_product(&mut out, view, &packed) };
                for r in 0..m {
                    let x = &a[r * stride..r * stride + k];
                    for j in 0..n {
                        let want: f32 = (0..k).map(|i| x[i] * w[i * n + j]).sum();
                        let got = out[r * n + j];
                        assert!(
                            (got - want).abs() < 1e-4 * (1.0 + want.abs()),
                            "{m}x{k}x{n}"
                        );
                    }
                    let mut row = vec![0.0f32; n];
                    if gemv(x, &w, &mut row) {
                        let bits = |v: &[f32]| v.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
                        assert_eq!(bits(&out[r * n..(r + 1) * n]), bits(&row), "{m}x{k}x{n}");
                    }
                }
            }
        }
    }

    #[test]
    fn strided_views_read_every_other_row_block() {
        // Rows of 3 taken 5 apart from offset 1 of a 2 x 5 buffer: [[1, 2, 3], [6, 7, 8]].
        let data: Vec<f32> = (0..10).map(|v| v as f32).collect();
        let view = View::strided(data.as_ptr(), data.len(), 1, 2, 3, 5);
        let ones = vec![1.0f32; 3];
        let mut sums = vec![0.0f32; 2];
        matmul_add_1(&mut sums, view, View::rows(&ones, 3, 1));
        assert_eq!(sums, vec![6.0, 21.0]);
    }

    #[test]
    fn fast_exp_sigmoid_and_tanh_match_the_standard_library() {
        for k in -2000..=2000 {
            let x = k as f32 * 0.05;
            let e = f64::from(x).exp();
            if x.abs() < 80.0 {
                assert!(
                    (f64::from(exp(x)) - e).abs() <= 3e-7 * e,
                    "exp({x}) {} vs {e}",
                    exp(x)
                );
            }
            let s = 1.0 / (1.0 + (-f64::from(x)).exp());
            assert!((f64::from(sigmoid(x)) - s).abs() < 2e-7, "sigmoid({x})");
            let t = f64::from(x).tanh();
            assert!((f64::from(tanh(x)) - t).abs() < 3e-7, "tanh({x})");
        }
        // Far outside the clamp the functions saturate instead of overflowing.
        assert!(sigmoid(-1e4) < 1e-30 && sigmoid(1e4) == 1.0);
        assert!(tanh(1e4) == 1.0 && tanh(-1e4) == -1.0);
    }

    /// The exponent field built from the bits of a sum is the one the integer conversion built.
    #[test]
    fn exp_gives_the_bits_of_the_integer_conversion() {
        let by_conversion = |x: f32| {
            let x = x.clamp(-87.0, 88.0);
            let n = (x * std::f32::consts::LOG2_E + 0.5).floor();
            f32::from_bits(((n as i32 + 127) as u32) << 23)
        };
        for k in -200_000..=200_000 {
            let x = k as f32 * 0.0005;
            let n = (x.clamp(-87.0, 88.0) * std::f32::consts::LOG2_E + 0.5).floor();
            let biased = f32::from_bits((n + (127.0 + 12_582_912.0)).to_bits() << 23);
            assert_eq!(biased.to_bits(), by_conversion(x).to_bits(), "2^n for {x}");
        }
        assert!(exp(f32::NAN).is_nan());
    }

    #[test]
    fn ranges_are_split_into_contiguous_near_equal_parts() {
        assert_eq!(split(300, 2), vec![0..150, 150..300]);
        assert_eq!(split(5, 2), vec![0..2, 2..5]);
        assert_eq!(split(3, 8), vec![0..1, 1..2, 2..3]);
        assert_eq!(split(7, 0), vec![0..7]);
    }

    #[test]
    fn several_rows_are_split_by_rows_and_one_row_by_units() {
        let dims = |batch| Dims {
            batch,
            time: 4,
            hidden: 6,
        };
        let part = |rows, units| Part { rows, units };
        assert_eq!(
            plan(dims(16), 2),
            (vec![part(0..8, 0..6), part(8..16, 0..6)], 1)
        );
        assert_eq!(
            plan(dims(1), 2),
            (vec![part(0..1, 0..3), part(0..1, 3..6)], 2)
        );
        assert_eq!(plan(dims(3), 1), (vec![part(0..3, 0..6)], 1));
    }

    #[test]
    fn gate_columns_pick_each_gates_columns_of_the_units() {
        let hidden = 3;
        let w: Vec<f32> = (0..hidden * 4 * hidden).map(|v| v as f32).collect();
        let columns = gate_columns(&w, hidden, 1..3);
        // Row 0 of W is 0..12: units 1, 2 of gates i, f, c, o are 1 2, 4 5, 7 8, 10 11.
        assert_eq!(&columns[..8], &[1.0, 2.0, 4.0, 5.0, 7.0, 8.0, 10.0, 11.0]);
        let transposed = gate_columns_transposed(&w, hidden, 1..3);
        // [4H, 2]: row n holds W[1, n], W[2, n].
        for n in 0..4 * hidden {
            assert_eq!(transposed[n * 2], w[4 * hidden + n]);
            assert_eq!(transposed[n * 2 + 1], w[2 * 4 * hidden + n]);
        }
    }

    /// Saturated gates give zeros, not subnormal numbers, forward and backward.
    #[test]
    fn saturated_gates_write_no_subnormal_numbers() {
        let dims = Dims {
            batch: 2,
            time: 6,
            hidden: 8,
        };
        let (_, w, h0, c0) = setup(dims);
        // Pre-activations of -95 and +95: every sigmoid is about 5e-42 or 1.
        let p: Vec<f32> = (0..dims.batch * dims.time * 4 * dims.hidden)
            .map(|k| if k % 3 == 0 { 95.0 } else { -95.0 })
            .collect();
        let d_states = pseudo_random(dims.batch * dims.time * 2 * dims.hidden, 5, 1e-20);
        let fwd = forward(dims, p, &w, &h0, &c0, 1);
        let grads = backward(dims, &fwd, &w, &h0, &c0, &d_states, 1);
        let all = [
            &fwd.states,
            &fwd.activations,
            &grads.projected,
            &grads.recurrent,
            &grads.hidden0,
            &grads.cell0,
        ];
        for values in all {
            assert!(values.iter().all(|v| v.is_finite() && !v.is_subnormal()));
        }
    }

    /// Several threads give the one-thread results, for even and uneven splits of the units.
    #[test]
    fn every_thread_count_gives_the_same_forward_and_backward() {
        // Batch 1 splits the units (with a barrier per step), larger batches the rows; a
        // hidden width of 70 takes the full 64-column blocks of the matrix-vector product.
        for (batch, time, hidden) in [(3, 7, 5), (1, 9, 4), (1, 6, 70), (2, 4, 33)] {
            let dims = Dims {
                batch,
                time,
                hidden,
            };
            let (p, w, h0, c0) = setup(dims);
            let d_states = pseudo_random(batch * time * 2 * hidden, 12, 1.0);
            let one = forward(dims, p.clone(), &w, &h0, &c0, 1);
            let one_grads = backward(dims, &one, &w, &h0, &c0, &d_states, 1);
            for threads in [2, 3, 8] {
                let many = forward(dims, p.clone(), &w, &h0, &c0, threads);
                let grads = backward(dims, &many, &w, &h0, &c0, &d_states, threads);
                let close = |name: &str, a: &[f32], b: &[f32]| {
                    assert_eq!(a.len(), b.len(), "{name}");
                    for (k, (x, y)) in a.iter().zip(b).enumerate() {
                        assert!(
                            (x - y).abs() <= 1e-5 * (1.0 + y.abs()),
                            "{name}[{k}] with {threads} threads, {dims:?}: {x} vs {y}"
                        );
                    }
                };
                close("states", &many.states, &one.states);
                close("activations", &many.activations, &one.activations);
                close("d projected", &grads.projected, &one_grads.projected);
                close("d recurrent", &grads.recurrent, &one_grads.recurrent);
                close("d hidden0", &grads.hidden0, &one_grads.hidden0);
                close("d cell0", &grads.cell0, &one_grads.cell0);
            }
        }
    }

    /// Batch 2 (rows split between threads, matrix products) and batch 1 (units split,
    /// matrix-vector products), each on one and two threads.
    #[test]
    fn backward_matches_finite_differences_on_one_and_two_threads() {
        for (batch, threads) in [(2, 1), (2, 2), (1, 1), (1, 2)] {
            let dims = Dims {
                batch,
                time: 5,
                hidden: 3,
            };
            let (p, w, h0, c0) = setup(dims);
            let weights = pseudo_random(dims.batch * dims.time * 2 * dims.hidden, 9, 1.0);
            let fwd = forward(dims, p.clone(), &w, &h0, &c0, threads);
            let grads = backward(dims, &fwd, &w, &h0, &c0, &weights, threads);

            let eps = 1e-3f32;
            let check = |name: &str, analytic: &[f32], perturb: &dyn Fn(usize, f32) -> f64| {
                for (index, &a) in analytic.iter().enumerate() {
                    let numeric =
                        (perturb(index, eps) - perturb(index, -eps)) / (2.0 * f64::from(eps));
                    assert!(
                        (numeric - f64::from(a)).abs() < 2e-3 * (1.0 + numeric.abs()),
                        "{name}[{index}] ({threads} threads): numeric {numeric}, analytic {a}"
                    );
                }
            };
            let bumped = |v: &[f32], i: usize, d: f32| {
                let mut v = v.to_vec();
                v[i] += d;
                v
            };
            check("projected", &grads.projected, &|i, d| {
                loss(dims, &bumped(&p, i, d), &w, &h0, &c0, &weights, threads)
            });
            check("recurrent", &grads.recurrent, &|i, d| {
                loss(dims, &p, &bumped(&w, i, d), &h0, &c0, &weights, threads)
            });
            check("hidden0", &grads.hidden0, &|i, d| {
                loss(dims, &p, &w, &bumped(&h0, i, d), &c0, &weights, threads)
            });
            check("cell0", &grads.cell0, &|i, d| {
                loss(dims, &p, &w, &h0, &bumped(&c0, i, d), &weights, threads)
            });
        }
    }
}
