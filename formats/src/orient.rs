//! Checks and orients wall inputs: closed loops, no self-intersection, fluid side by winding number.

use crate::{FormatError, Mesh};

/// Orients every boundary cell so that the fluid is on its left (2D) or its normal points into the
/// fluid (3D), after checking that loops / surfaces are closed and do not intersect (SPEC.md §2).
pub fn orient_walls(mesh: &mut Mesh) -> Result<(), FormatError> {
    let _ = mesh;
    Err(FormatError::new("orienting walls is not implemented yet"))
}
