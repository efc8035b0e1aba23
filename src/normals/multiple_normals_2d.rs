//! Multiple normals at sharp convex corners (the paper, §3.3 "Multiple Normals Configuration";
//! DESIGN.md, "Multiple normals"): the corner gets k extra coincident copies, i.e. k virtual
//! zero-length segments, so that k + 1 normals fan out over the turn.
//!
//! The turn θ is cut into k + 1 equal sectors of at most `fan_step`, k = ⌈θ / fan_step⌉ − 1 (not
//! capped: a 172° turn with 45° steps gets 3). Copy m's normal is the bisector of sector m, i.e. the
//! incoming edge normal rotated by θ·(m + ½)/(k + 1); k = 0 gives the plain average of the two edge
//! normals. So each virtual strap opens by θ/(k + 1) and the two real segments at the corner each
//! take half a sector, as they would at a corner of turn θ/(k + 1).

/// Fan options. Angles in radians.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FanOptions {
    /// Smallest convex turning angle that gets a fan (default [`DEFAULT_FAN_ANGLE_DEG`]).
    pub fan_angle: f64,
    /// Largest angle between neighbouring normals of a fan (default [`DEFAULT_FAN_STEP_DEG`]).
    pub fan_step: f64,
}

/// The default smallest turn that gets a fan, in degrees (the unit people give it in).
pub const DEFAULT_FAN_ANGLE_DEG: f64 = 60.0;
/// The default largest angle between neighbouring normals of a fan, in degrees.
pub const DEFAULT_FAN_STEP_DEG: f64 = 45.0;

impl Default for FanOptions {
    fn default() -> FanOptions {
        FanOptions { fan_angle: DEFAULT_FAN_ANGLE_DEG.to_radians(), fan_step: DEFAULT_FAN_STEP_DEG.to_radians() }
    }
}

/// Number of virtual segments at a vertex with convex turning angle `turn` (negative = concave).
pub fn virtual_segment_count(turn: f64, options: &FanOptions) -> usize {
    if turn < options.fan_angle || !(options.fan_step > 0.0) {
        return 0;
    }
    // A hair of tolerance so that a turn of exactly m steps (90° with 45° steps) is not pushed
    // to one more copy by rounding.
    let sectors = (turn / options.fan_step * (1.0 - 1e-12)).ceil().max(1.0);
    sectors as usize - 1
}

/// Normals of the k + 1 columns of a fan: `incoming_normal` rotated by `rotation`·(m + ½)/(k + 1)
/// for m = 0..=k, where `rotation` is the signed angle (counter-clockwise positive) from the
/// incoming to the outgoing edge normal.
pub fn fan_normals(incoming_normal: [f64; 2], rotation: f64, k: usize) -> Vec<[f64; 2]> {
    (0..=k)
        .map(|m| crate::geometry::vec2::rotate(incoming_normal, rotation * (m as f64 + 0.5) / (k as f64 + 1.0)))
        .collect()
}
