//! Build configuration and presets.

use crate::BvhError;
use std::fmt;
use std::str::FromStr;

/// Which algorithm builds the binary hierarchy (later collapsed to the 8-wide traced layout).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Builder {
    /// Binned SAH over centroids with `bins` bins per axis (clamped to 2..=256); parallel
    /// (rayon) at the top levels for inputs larger than [`BuildConfig::parallel_threshold`].
    BinnedSah {
        /// Bins per axis.
        bins: u32,
    },
    /// Full-sweep SAH: every centroid-sorted split on every axis. Slowest, best quality; the
    /// quality reference for the binned builder.
    SweepSah,
    /// Linear BVH over 30-bit Morton codes of the centroids: the fast per-frame rebuild.
    Lbvh,
}

/// Knobs for a BLAS build. Use a preset ([`BuildConfig::fast`], [`BuildConfig::balanced`],
/// [`BuildConfig::high`]) unless you are tuning.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BuildConfig {
    /// Algorithm.
    pub builder: Builder,
    /// Largest leaf, in primitives; clamped to 1..=16. The SAH builders may make smaller leaves.
    pub max_leaf_size: u32,
    /// SAH cost of visiting a node, relative to `intersection_cost`.
    pub traversal_cost: f32,
    /// SAH cost of one primitive test.
    pub intersection_cost: f32,
    /// Inputs with at least this many primitives build (and refit) with rayon; 0 = never.
    pub parallel_threshold: usize,
    /// How the traversal's copy of a triangle BLAS's vertices is stored: exact `f32` (the
    /// default) or snapped to a 16-bit grid (lossy, see [`VertexPrecision::Grid16`]).
    /// Ignored by sphere BLASes and the TLAS.
    pub vertices: VertexPrecision,
}

/// How a triangle BLAS stores the vertices its traversal reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum VertexPrecision {
    /// The caller's `f32` positions, bit for bit: 160 bytes per four triangles.
    #[default]
    Exact,
    /// Lossy: every vertex snapped to the nearest point of a grid of 65 536 steps per axis over
    /// the box of the positions given (at each build and each update), the traversal reading
    /// 16-bit grid coordinates (88 bytes per four triangles). A vertex moves by at most half a
    /// step (the box's extent / 131 070 per axis); vertices shared by triangles stay shared,
    /// so meshes stay watertight. Hits are those of an exact BLAS over the snapped positions
    /// ([`crate::Blas::triangle`] gives them), bit for bit. A box whose extent overflows `f32`
    /// falls back to [`VertexPrecision::Exact`].
    Grid16,
}

impl FromStr for VertexPrecision {
    type Err = BvhError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "f32" | "exact" => Ok(VertexPrecision::Exact),
            "u16" | "grid16" => Ok(VertexPrecision::Grid16),
            _ => Err(BvhError::UnknownVertexPrecision(s.to_string())),
        }
    }
}

impl fmt::Display for VertexPrecision {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            VertexPrecision::Exact => "f32",
            VertexPrecision::Grid16 => "u16",
        })
    }
}

impl Default for BuildConfig {
    fn default() -> Self {
        Self::balanced()
    }
}

impl BuildConfig {
    /// LBVH: fastest build, lower quality; for meshes rebuilt every frame.
    #[must_use]
    pub fn fast() -> Self {
        Self { builder: Builder::Lbvh, max_leaf_size: 4, ..Self::balanced() }
    }

    /// Binned SAH with 32 bins: the default.
    #[must_use]
    pub fn balanced() -> Self {
        Self {
            builder: Builder::BinnedSah { bins: 32 },
            max_leaf_size: 8,
            traversal_cost: 1.0,
            intersection_cost: 1.0,
            parallel_threshold: 16_384,
            vertices: VertexPrecision::Exact,
        }
    }

    /// Full-sweep SAH: best trees, slowest build.
    #[must_use]
    pub fn high() -> Self {
        Self { builder: Builder::SweepSah, ..Self::balanced() }
    }

    /// The configuration of a named preset.
    #[must_use]
    pub fn preset(p: Preset) -> Self {
        match p {
            Preset::Fast => Self::fast(),
            Preset::Balanced => Self::balanced(),
            Preset::High => Self::high(),
        }
    }

    /// `max_leaf_size` clamped to the range the node encoding supports.
    #[inline]
    #[must_use]
    pub(crate) fn leaf_size(&self) -> usize {
        self.max_leaf_size.clamp(1, crate::wide::MAX_LEAF as u32) as usize
    }
}

/// Named build presets, parsed from and printed as `"fast"`, `"balanced"`, `"high"`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Preset {
    /// [`BuildConfig::fast`].
    Fast,
    /// [`BuildConfig::balanced`].
    #[default]
    Balanced,
    /// [`BuildConfig::high`].
    High,
}

impl FromStr for Preset {
    type Err = BvhError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "fast" => Ok(Preset::Fast),
            "balanced" => Ok(Preset::Balanced),
            "high" => Ok(Preset::High),
            _ => Err(BvhError::UnknownPreset(s.to_string())),
        }
    }
}

impl fmt::Display for Preset {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Preset::Fast => "fast",
            Preset::Balanced => "balanced",
            Preset::High => "high",
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_round_trip() {
        for p in [Preset::Fast, Preset::Balanced, Preset::High] {
            assert_eq!(p.to_string().parse::<Preset>().unwrap(), p);
        }
        assert!("medium".parse::<Preset>().is_err());
        assert_eq!(BuildConfig::preset(Preset::High).builder, Builder::SweepSah);
    }

    #[test]
    fn vertex_precisions_round_trip() {
        for v in [VertexPrecision::Exact, VertexPrecision::Grid16] {
            assert_eq!(v.to_string().parse::<VertexPrecision>().unwrap(), v);
        }
        assert_eq!("grid16".parse::<VertexPrecision>().unwrap(), VertexPrecision::Grid16);
        assert!("f16".parse::<VertexPrecision>().is_err());
        assert_eq!(BuildConfig::default().vertices, VertexPrecision::Exact);
    }
}
