//! Stage `bl-fill`: the isotropic mesh of the cavity between the layers and the far field, sized by
//! the front edges (paper §5.2), or its exchange with an external mesher.

pub mod fill_2d;
pub mod fill_exchange;
