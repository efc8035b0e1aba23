//! The paper's Algorithm 1 loop, for any dimension: try the thick layer at a total height, halve
//! the height while it is rejected, give up after a number of halvings — or as soon as the
//! rejection is one no halving can remove: the same defect [`REPEATS_BEFORE_PROBE`] times in a
//! row that the caller's probe still finds at far smaller heights (a cell whose fold does not
//! depend on the height, as a prism twisted by its columns' directions alone).

use crate::error::StageError;

/// One rejected height and why.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RejectedHeight<D> {
    pub rejected_height: f64,
    pub defect: D,
}

/// The same defect this many times in a row is probed at smaller heights.
pub const REPEATS_BEFORE_PROBE: usize = 3;

/// Calls `attempt` at `start_height`, then at half of it, and so on, until it succeeds; returns
/// its result, the height it succeeded at and the rejected heights. Fails (the algorithm, not the
/// input) after `max_halvings` rejections, naming the last defect, or earlier when the last
/// [`REPEATS_BEFORE_PROBE`] rejections had the same defect and `persists(defect, height)`
/// returns the smallest height it was still found at (`None`: unknown, keep halving).
pub fn halve_until_valid<T, D: std::fmt::Display + PartialEq>(
    start_height: f64,
    max_halvings: usize,
    mut attempt: impl FnMut(f64) -> Result<T, D>,
    mut persists: impl FnMut(&D, f64) -> Option<f64>,
) -> Result<(T, f64, Vec<RejectedHeight<D>>), StageError> {
    let mut halvings: Vec<RejectedHeight<D>> = Vec::new();
    let mut height = start_height;
    loop {
        match attempt(height) {
            Ok(result) => return Ok((result, height, halvings)),
            Err(defect) => {
                let mut message = format!(
                    "no valid initial layer after {} halvings (down to {height:.3e}): {defect}",
                    halvings.len() + 1
                );
                if let Some(first) = halvings.first() {
                    // The first reason is usually the one to fix; the last may be rounding.
                    message += &format!("; first rejected at {:.3e}: {}", first.rejected_height, first.defect);
                }
                let repeated = halvings.len() + 1 >= REPEATS_BEFORE_PROBE
                    && halvings.iter().rev().take(REPEATS_BEFORE_PROBE - 1).all(|h| h.defect == defect);
                let hopeless = if repeated { persists(&defect, height) } else { None };
                halvings.push(RejectedHeight { rejected_height: height, defect });
                if let Some(smallest) = hopeless {
                    message += &format!("; the same at every height down to {smallest:.3e}: no halving removes it");
                    return Err(StageError::failed(message));
                }
                if halvings.len() >= max_halvings {
                    return Err(StageError::failed(message));
                }
                height *= 0.5;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn halves_until_the_attempt_succeeds_or_gives_up() {
        let never_probed = |_: &&str, _: f64| -> Option<f64> { panic!("no defect repeats") };
        let (result, height, rejected) =
            halve_until_valid(8.0, 10, |h| if h <= 1.0 { Ok(h * 2.0) } else { Err(if h > 4.0 { "too tall" } else { "tall" }) }, never_probed)
                .unwrap();
        assert_eq!((result, height), (2.0, 1.0));
        assert_eq!(rejected.iter().map(|r| r.rejected_height).collect::<Vec<_>>(), [8.0, 4.0, 2.0]);
        let error = halve_until_valid(8.0, 2, |_| Err::<(), _>("never"), |_, _| None).unwrap_err();
        assert!(!error.is_bad_input() && error.message.contains("after 2 halvings (down to 4.000e0): never; first rejected at 8.000e0: never"), "{}", error.message);
    }

    #[test]
    fn a_defect_that_persists_at_every_height_stops_the_halving_early() {
        let mut probes = Vec::new();
        let error = halve_until_valid(8.0, 60, |_| Err::<(), _>("the cell folds"), |_, h| {
            probes.push(h);
            Some(h * 1e-6)
        })
        .unwrap_err();
        assert_eq!(probes, [2.0], "probed once, at the third rejection");
        assert!(!error.is_bad_input());
        assert_eq!(
            error.message,
            "no valid initial layer after 3 halvings (down to 2.000e0): the cell folds; first rejected at 8.000e0: the cell folds; the same at every height down to 2.000e-6: no halving removes it"
        );
        // A probe that cannot tell keeps the halving going to its limit.
        let error = halve_until_valid(8.0, 6, |_| Err::<(), _>("x"), |_, _| None).unwrap_err();
        assert!(error.message.contains("after 6 halvings"), "{}", error.message);
    }
}
