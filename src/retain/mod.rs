//! Stage `bl-retain`: drop the air mesh and the retention layer, leaving the regular layers and the
//! cavity boundary for the fill (paper §5.1); split the layer columns that face a passage narrower
//! than their front edge, so the fill keeps its angles there.

pub mod column_splitting;
pub mod retain_2d;
