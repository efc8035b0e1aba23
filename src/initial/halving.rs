//! The paper's Algorithm 1 loop, for any dimension: try the thick layer at a total height, halve
//! the height while it is rejected, give up after a number of halvings.

use crate::error::StageError;

/// One rejected height and why.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RejectedHeight<D> {
    pub rejected_height: f64,
    pub defect: D,
}

/// Calls `attempt` at `start_height`, then at half of it, and so on, until it succeeds; returns
/// its result, the height it succeeded at and the rejected heights. Fails (the algorithm, not the
/// input) after `max_halvings` rejections, naming the last defect.
pub fn halve_until_valid<T, D: std::fmt::Display>(
    start_height: f64,
    max_halvings: usize,
    mut attempt: impl FnMut(f64) -> Result<T, D>,
) -> Result<(T, f64, Vec<RejectedHeight<D>>), StageError> {
    let mut halvings = Vec::new();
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
                halvings.push(RejectedHeight { rejected_height: height, defect });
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
        let (result, height, rejected) = halve_until_valid(8.0, 10, |h| if h <= 1.0 { Ok(h * 2.0) } else { Err("too tall") }).unwrap();
        assert_eq!((result, height), (2.0, 1.0));
        assert_eq!(rejected.iter().map(|r| r.rejected_height).collect::<Vec<_>>(), [8.0, 4.0, 2.0]);
        let error = halve_until_valid(8.0, 2, |_| Err::<(), _>("never")).unwrap_err();
        assert!(!error.is_bad_input() && error.message.contains("after 2 halvings (down to 4.000e0): never; first rejected at 8.000e0: never"), "{}", error.message);
    }
}
