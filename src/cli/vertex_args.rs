//! `--vertices f32|u16`, shared by `view`, `render`, `bench` and `raybench`.

use kinema_trace::VertexPrecision;

/// The vertex-storage flag.
#[derive(clap::Args, Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct VertexArgs {
    /// How the BLASes store the vertices they trace: f32 (exact) or u16 (lossy: snapped to a
    /// 16-bit grid over each mesh's box, measured slower; see docs/accuracy.md).
    #[arg(long, default_value = "f32")]
    pub vertices: VertexPrecision,
}
