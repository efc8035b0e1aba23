//! The initial stage's options and report, the same in both dimensions: the layer model
//! (α, γ, N, β), where the halving starts, and the heights it rejected.

use crate::initial::front_intersection_2d::LayerDefect;
use crate::initial::halving::RejectedHeight;
use crate::initial::initial_mesh_3d::InitialDefect3d;
use crate::layered::layer_heights::LayerHeights;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InitialOptions {
    /// α.
    pub first_height: f64,
    /// γ.
    pub growth: f64,
    /// N regular layers; None: from the wall spacing.
    pub layers: Option<usize>,
    /// β.
    pub retention: f64,
    /// Start H_all here instead of at the ideal total height.
    pub initial_height: Option<f64>,
    /// Give up after this many halvings.
    pub max_halvings: usize,
}

impl InitialOptions {
    /// γ when neither the command line nor the input file gives one.
    pub const DEFAULT_GROWTH: f64 = 1.2;
    /// β when neither the command line nor the input file gives one: the retention layer as high
    /// as the layer below it.
    pub const DEFAULT_RETENTION: f64 = 1.0;

    pub fn new(first_height: f64, growth: f64) -> InitialOptions {
        InitialOptions {
            first_height,
            growth,
            layers: None,
            retention: InitialOptions::DEFAULT_RETENTION,
            initial_height: None,
            max_halvings: 60,
        }
    }
}

/// Why a total height was rejected, in either dimension.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum InitialDefect {
    Planar(LayerDefect),
    Surface(InitialDefect3d),
}

impl std::fmt::Display for InitialDefect {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            InitialDefect::Planar(d) => d.fmt(f),
            InitialDefect::Surface(d) => d.fmt(f),
        }
    }
}

/// One rejected height and why.
pub type Halving = RejectedHeight<InitialDefect>;

#[derive(Clone, Debug, PartialEq)]
pub struct InitialReport {
    pub heights: LayerHeights,
    /// Whether N came from the wall spacing.
    pub layers_from_spacing: bool,
    pub start_height: f64,
    /// H_all of the mesh written.
    pub initial_height: f64,
    pub halvings: Vec<Halving>,
}

