//! Freed memory kept for reuse while training and generating.
//!
//! A training step allocates and frees tensors of up to 20 MB (at batch 16 and 256 steps, the
//! `[4096, 1200]` pre-activations of each LSTM layer, their gradients, burn's matrix-product
//! outputs). glibc's `malloc` maps blocks that large afresh at every allocation and unmaps
//! them at every free (its threshold for that adapts only up to the size of the last block
//! freed), so each step wrote about 120 MB of new pages: some 30 000 page faults, a seventh of
//! the step's CPU time (`perf stat`: 234 000 faults and 0.52 s of system time for 7 steps of
//! `examples/bench_model`). Above those sizes and with the heap left untrimmed, each step
//! reuses the memory the last one freed (70 000 faults in all, model construction included).

/// Makes this process's `malloc` keep freed blocks of up to 32 MB for reuse rather than
/// return them to the system: called where training starts and where a network generates (an
/// inference pass over 1299 frames took 56 000 page faults, 11 000 after a first pass this
/// way). The process then keeps the memory of its largest step until it exits. A setting of
/// glibc's, on Linux; elsewhere nothing is done.
pub fn keep_freed_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: `mallopt` only changes malloc's tuning parameters, under its own lock.
    unsafe {
        // 32 MB is the largest threshold glibc accepts; 1 GB of free heap top is kept.
        libc::mallopt(libc::M_MMAP_THRESHOLD, 32 << 20);
        libc::mallopt(libc::M_TRIM_THRESHOLD, 1 << 30);
    }
}
