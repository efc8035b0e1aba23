//! Graded element size in the plane: h(x) = min over sources s of (h_s + (g − 1)·|x − s|), the
//! smallest size a mesh can have at x when element sizes may grow by at most the factor g from one
//! element to the next (gradation g, e.g. 1.2), starting from the sizes h_s given at the boundary
//! vertices. Evaluated by a uniform-grid branch and bound: cells are visited in rings of growing
//! distance until no unvisited cell can lower the minimum.

use std::collections::HashMap;

pub struct SizeField {
    sources: Vec<([f64; 2], f64)>,
    slope: f64,
    cell: f64,
    origin: [f64; 2],
    grid: HashMap<(i64, i64), Vec<usize>>,
    /// Ring search radius (in cells) beyond which the whole grid has been seen.
    max_ring: i64,
    min_size: f64,
}

impl SizeField {
    /// `sources` = (position, size > 0); `gradation` ≥ 1.
    pub fn new(sources: Vec<([f64; 2], f64)>, gradation: f64) -> SizeField {
        let slope = (gradation - 1.0).max(0.0);
        let mut lo = [f64::INFINITY; 2];
        let mut hi = [f64::NEG_INFINITY; 2];
        for (p, _) in &sources {
            lo = [lo[0].min(p[0]), lo[1].min(p[1])];
            hi = [hi[0].max(p[0]), hi[1].max(p[1])];
        }
        let min_size = sources.iter().map(|s| s.1).fold(f64::INFINITY, f64::min);
        let span = (hi[0] - lo[0]).max(hi[1] - lo[1]).max(f64::MIN_POSITIVE);
        // About as many cells as sources, never finer than the smallest size.
        let cells_per_side = (sources.len() as f64).sqrt().clamp(1.0, 512.0);
        let cell = (span / cells_per_side).max(min_size.min(span)).max(span * 1e-9);
        let mut grid: HashMap<(i64, i64), Vec<usize>> = HashMap::new();
        let key = |p: [f64; 2]| (((p[0] - lo[0]) / cell).floor() as i64, ((p[1] - lo[1]) / cell).floor() as i64);
        for (i, (p, _)) in sources.iter().enumerate() {
            grid.entry(key(*p)).or_default().push(i);
        }
        let max_ring = (span / cell).ceil() as i64 + 2;
        SizeField { sources, slope, cell, origin: lo, grid, max_ring, min_size }
    }

    /// The size at x.
    pub fn at(&self, x: [f64; 2]) -> f64 {
        let (cx, cy) = (
            ((x[0] - self.origin[0]) / self.cell).floor() as i64,
            ((x[1] - self.origin[1]) / self.cell).floor() as i64,
        );
        // Rings before the first that touches the grid's cells are empty; after the last that
        // still touches them, nothing is left.
        let n = self.max_ring - 2;
        let outside = |c: i64| (-c).max(c - n).max(0);
        let first = outside(cx).max(outside(cy));
        let last = cx.abs().max((cx - n).abs()).max(cy.abs()).max((cy - n).abs());
        let mut best = f64::INFINITY;
        let mut ring = first;
        loop {
            // Anything in ring r or beyond is at least (r − 1) cells away.
            let reach = ((ring - 1).max(0) as f64) * self.cell;
            if ring > last || self.min_size + self.slope * reach >= best {
                return best;
            }
            for (gx, gy) in ring_cells(cx, cy, ring) {
                if let Some(list) = self.grid.get(&(gx, gy)) {
                    for &i in list {
                        let (p, h) = self.sources[i];
                        let d = ((x[0] - p[0]).powi(2) + (x[1] - p[1]).powi(2)).sqrt();
                        best = best.min(h + self.slope * d);
                    }
                }
            }
            ring += 1;
        }
    }
}

/// The cells at Chebyshev distance exactly r from (cx, cy).
fn ring_cells(cx: i64, cy: i64, r: i64) -> Vec<(i64, i64)> {
    if r == 0 {
        return vec![(cx, cy)];
    }
    let mut out = Vec::with_capacity(8 * r as usize);
    for d in -r..=r {
        out.push((cx + d, cy - r));
        out.push((cx + d, cy + r));
    }
    for d in (-r + 1)..r {
        out.push((cx - r, cy + d));
        out.push((cx + r, cy + d));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_brute_force() {
        let mut sources = Vec::new();
        let mut seed = 12345u64;
        let mut rand = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..300 {
            sources.push(([rand() * 3.0, rand()], 0.01 + 0.1 * rand()));
        }
        for gradation in [1.0, 1.05, 1.3, 3.0] {
            let field = SizeField::new(sources.clone(), gradation);
            for _ in 0..200 {
                let x = [rand() * 20.0 - 8.0, rand() * 9.0 - 4.0];
                let brute = sources
                    .iter()
                    .map(|(p, h)| h + (gradation - 1.0) * ((x[0] - p[0]).powi(2) + (x[1] - p[1]).powi(2)).sqrt())
                    .fold(f64::INFINITY, f64::min);
                assert!((field.at(x) - brute).abs() <= 1e-12 * brute, "{x:?}: {} vs {brute}", field.at(x));
            }
        }
    }
}
