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
