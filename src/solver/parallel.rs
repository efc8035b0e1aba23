//! Deterministic parallel reductions: rayon's own `sum` splits work adaptively, so a float sum can
//! differ from run to run. Here every chunk has a fixed size, is summed sequentially, and the chunk
//! partial sums are added in chunk order: bit-identical results whatever the thread count.

use rayon::prelude::*;

/// Items per chunk of a deterministic reduction.
pub const CHUNK: usize = 4096;

/// Σ_{i < n} term(i), bit-identical across runs and thread counts.
pub fn deterministic_sum(n: usize, term: impl Fn(usize) -> f64 + Sync) -> f64 {
    let partials: Vec<f64> = (0..n.div_ceil(CHUNK))
        .into_par_iter()
        .map(|chunk| {
            let start = chunk * CHUNK;
            let end = (start + CHUNK).min(n);
            (start..end).map(&term).sum::<f64>()
        })
        .collect();
    partials.iter().sum()
}

/// Maps 0..n and combines the results in index order within fixed-size chunks, then the chunk
/// results in chunk order: bit-identical across runs and thread counts, like [`deterministic_sum`].
pub fn deterministic_fold<T: Send>(
    n: usize,
    identity: impl Fn() -> T + Sync,
    fold: impl Fn(T, usize) -> T + Sync,
    combine: impl Fn(T, T) -> T,
) -> T {
    let partials: Vec<T> = (0..n.div_ceil(CHUNK))
        .into_par_iter()
        .map(|chunk| {
            let start = chunk * CHUNK;
            let end = (start + CHUNK).min(n);
            (start..end).fold(identity(), &fold)
        })
        .collect();
    partials.into_iter().fold(identity(), combine)
}
