//! What the panel controls, as plain values, and their mapping onto
//! kinema-trace's render settings, display, update policy and world
//! configuration.

use kinema_trace::{
    Display, PartialBudget, Preset, RenderMode, RenderSettings, ToneMap, TriangleTest, UpdatePolicy, VertexPrecision,
    WorldConfig,
};

/// Most samples per pixel per traced frame (`kinema view --spp` and the panel's slider).
pub const MAX_SPP: u32 = 4096;

/// Render settings chosen in the panel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderControls {
    pub mode: RenderMode,
    /// Fraction of the render area's pixels traced per axis (upscaled).
    pub scale: f32,
    /// Let the viewer lower the scale further when frames are slow.
    pub adaptive: bool,
    /// Samples per pixel added per frame.
    pub spp: u32,
    /// Longest path / deepest recursion, in bounces.
    pub max_depth: u32,
    /// Exposure in stops (not for the debug views).
    pub exposure: f32,
    /// Heat map: cost (nodes + primitives) shown as the hottest colour.
    pub heatmap_scale: f32,
    /// Ray/triangle test (a world setting: changing it rebuilds the BVHs).
    pub triangle_test: TriangleTest,
    /// Statistics mode: count BVH nodes and primitives per closest-hit ray (slower).
    pub count_traversal: bool,
    /// Light with the loaded environment map (else the default sky).
    pub environment: bool,
    /// The environment map's turn about +Y, degrees.
    pub env_rotation_deg: f32,
    /// The environment map's radiance scale.
    pub env_intensity: f32,
    /// How the path tracer samples the map.
    pub env_sampling: kinema_trace::EnvSampling,
}

impl Default for RenderControls {
    fn default() -> Self {
        RenderControls {
            mode: RenderMode::Whitted,
            scale: 0.5,
            adaptive: true,
            spp: 1,
            max_depth: 6,
            exposure: 0.0,
            heatmap_scale: RenderSettings::default().heatmap_scale,
            triangle_test: TriangleTest::Watertight,
            count_traversal: false,
            environment: false,
            env_rotation_deg: 0.0,
            env_intensity: 1.0,
            env_sampling: kinema_trace::EnvSampling::Importance,
        }
    }
}

impl RenderControls {
    /// The tracer's settings for one frame.
    #[must_use]
    pub fn settings(&self) -> RenderSettings {
        RenderSettings {
            mode: self.mode,
            spp: self.spp.max(1),
            max_depth: self.max_depth,
            heatmap_scale: self.heatmap_scale.max(1.0),
            count_traversal: self.count_traversal,
            env_sampling: self.env_sampling,
            environment: if self.environment {
                kinema_trace::Environment::Map {
                    rotation: self.env_rotation_deg.to_radians(),
                    intensity: self.env_intensity.max(0.0),
                }
            } else {
                kinema_trace::Environment::Sky
            },
            ..RenderSettings::default()
        }
    }

    /// How the film becomes display pixels: raw values for debug views.
    #[must_use]
    pub fn display(&self) -> Display {
        if self.mode.is_debug() {
            Display { exposure: 0.0, tone_map: ToneMap::Raw }
        } else {
            Display { exposure: self.exposure, tone_map: ToneMap::Aces }
        }
    }

    /// Samples per pixel after which a still image stops being refined:
    /// path tracing converges slowly, Whitted only needs anti-aliasing,
    /// debug views are done after one sample.
    #[must_use]
    pub fn sample_cap(&self) -> u32 {
        match self.mode {
            RenderMode::Path => 4096,
            RenderMode::Whitted => 16,
            _ => 1,
        }
    }
}

/// Menu label of a render mode.
#[must_use]
pub fn mode_label(mode: RenderMode) -> &'static str {
    match mode {
        RenderMode::Whitted => "Whitted",
        RenderMode::Path => "Path tracing",
        RenderMode::Normals => "Debug: normals",
        RenderMode::Depth => "Debug: depth",
        RenderMode::Barycentrics => "Debug: barycentrics",
        RenderMode::Instances => "Debug: instance ids",
        RenderMode::Heatmap => "Debug: BVH heat map",
    }
}

/// Which BLAS update policy the world runs (its parameters live in
/// [`BvhControls`], so switching back and forth keeps them).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum PolicyKind {
    Rebuild,
    Refit,
    Rotate,
    TemporalSah,
    Async,
    Partial,
    RefitRebuildEvery,
    SahThreshold,
    #[default]
    Auto,
    Stale,
}

impl PolicyKind {
    /// Every policy, in menu order.
    pub const ALL: [PolicyKind; 10] = [
        PolicyKind::Rebuild,
        PolicyKind::Refit,
        PolicyKind::Rotate,
        PolicyKind::TemporalSah,
        PolicyKind::Async,
        PolicyKind::Partial,
        PolicyKind::RefitRebuildEvery,
        PolicyKind::SahThreshold,
        PolicyKind::Auto,
        PolicyKind::Stale,
    ];

    /// Menu label.
    #[must_use]
    pub fn label(self) -> &'static str {
        match self {
            PolicyKind::Rebuild => "Rebuild every frame",
            PolicyKind::Refit => "Refit only",
            PolicyKind::Rotate => "Refit with rotations",
            PolicyKind::TemporalSah => "Clip-aware topology (T-SAH)",
            PolicyKind::Async => "Refit, rebuild in the background",
            PolicyKind::Partial => "Refit, rebuild the worst subtrees",
            PolicyKind::RefitRebuildEvery => "Refit, rebuild every n",
            PolicyKind::SahThreshold => "SAH threshold",
            PolicyKind::Auto => "Automatic (cost model)",
            PolicyKind::Stale => "Stale: update every n (lossy)",
        }
    }
}

/// What a world is built with (changing any of it makes a new world): builder preset,
/// triangle test, vertex storage.
pub type BuildChoice = (Preset, TriangleTest, VertexPrecision);

/// BVH settings chosen in the panel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BvhControls {
    pub policy: PolicyKind,
    /// For [`PolicyKind::RefitRebuildEvery`]: updates between rebuilds.
    pub rebuild_every: u32,
    /// For [`PolicyKind::SahThreshold`]: SAH ratio that triggers a rebuild.
    pub sah_ratio: f32,
    /// For [`PolicyKind::Stale`]: updates between refits (the shape is stale in between).
    pub stale_every: u32,
    /// For [`PolicyKind::TemporalSah`]: poses sampled over the clip.
    pub tsah_poses: u32,
    /// For [`PolicyKind::Partial`]: how much of a BLAS one update may rebuild.
    pub partial_budget: PartialBudget,
    /// Builder preset (changing it rebuilds the BVHs).
    pub preset: Preset,
    /// How the BLASes store their vertices (changing it rebuilds the BVHs; `u16` is lossy).
    pub vertices: VertexPrecision,
}

impl Default for BvhControls {
    fn default() -> Self {
        BvhControls {
            policy: PolicyKind::Auto,
            rebuild_every: 10,
            sah_ratio: 1.5,
            stale_every: 2,
            tsah_poses: kinema_trace::TSAH_POSES,
            partial_budget: PartialBudget::Fraction(kinema_trace::PARTIAL_FRACTION),
            preset: Preset::default(),
            vertices: VertexPrecision::Exact,
        }
    }
}

impl BvhControls {
    /// The world's update policy.
    #[must_use]
    pub fn policy(&self) -> UpdatePolicy {
        match self.policy {
            PolicyKind::Rebuild => UpdatePolicy::Rebuild,
            PolicyKind::Refit => UpdatePolicy::Refit,
            PolicyKind::Rotate => UpdatePolicy::Rotate,
            PolicyKind::Async => UpdatePolicy::Async,
            PolicyKind::TemporalSah => UpdatePolicy::TemporalSah(self.tsah_poses.clamp(1, 64)),
            PolicyKind::Partial => UpdatePolicy::Partial(self.partial_budget),
            PolicyKind::RefitRebuildEvery => UpdatePolicy::RefitRebuildEvery(self.rebuild_every.max(1)),
            PolicyKind::SahThreshold => UpdatePolicy::SahThreshold(self.sah_ratio.max(1.0)),
            PolicyKind::Auto => UpdatePolicy::Auto,
            PolicyKind::Stale => UpdatePolicy::Stale(self.stale_every.max(1)),
        }
    }

    /// Selects `p` in the menu, with its parameter.
    pub fn set_policy(&mut self, p: UpdatePolicy) {
        self.policy = match p {
            UpdatePolicy::Rebuild => PolicyKind::Rebuild,
            UpdatePolicy::Refit => PolicyKind::Refit,
            UpdatePolicy::Rotate => PolicyKind::Rotate,
            UpdatePolicy::Async => PolicyKind::Async,
            UpdatePolicy::TemporalSah(k) => {
                self.tsah_poses = k;
                PolicyKind::TemporalSah
            }
            UpdatePolicy::Partial(b) => {
                self.partial_budget = b;
                PolicyKind::Partial
            }
            UpdatePolicy::RefitRebuildEvery(n) => {
                self.rebuild_every = n;
                PolicyKind::RefitRebuildEvery
            }
            UpdatePolicy::SahThreshold(r) => {
                self.sah_ratio = r;
                PolicyKind::SahThreshold
            }
            UpdatePolicy::Auto => PolicyKind::Auto,
            UpdatePolicy::Stale(n) => {
                self.stale_every = n;
                PolicyKind::Stale
            }
        };
    }

    /// The world configuration for this preset, vertex storage and `test`.
    #[must_use]
    pub fn config(&self, test: TriangleTest) -> WorldConfig {
        let mut config = WorldConfig { triangle_test: test, ..WorldConfig::with_preset(self.preset) };
        config.build.vertices = self.vertices;
        config
    }

    /// What a world is built with: preset, triangle test, vertex storage.
    #[must_use]
    pub fn build_choice(&self, test: TriangleTest) -> BuildChoice {
        (self.preset, test, self.vertices)
    }
}

/// Menu label of a builder preset.
#[must_use]
pub fn preset_label(p: Preset) -> &'static str {
    match p {
        Preset::Fast => "fast",
        Preset::Balanced => "balanced",
        Preset::High => "high",
    }
}

/// Menu label of a triangle test.
#[must_use]
pub fn test_label(t: TriangleTest) -> &'static str {
    match t {
        TriangleTest::Watertight => "watertight",
        TriangleTest::MollerTrumbore => "Möller–Trumbore (fast)",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_vertex_storage_reaches_the_world_config_and_the_build_choice() {
        let mut b = BvhControls::default();
        assert_eq!(b.config(TriangleTest::Watertight).build.vertices, VertexPrecision::Exact);
        let exact = b.build_choice(TriangleTest::Watertight);
        b.vertices = VertexPrecision::Grid16;
        assert_eq!(b.config(TriangleTest::Watertight).build.vertices, VertexPrecision::Grid16);
        assert_ne!(b.build_choice(TriangleTest::Watertight), exact, "a change makes a new world");
    }

    #[test]
    fn every_policy_round_trips_through_the_menu() {
        for s in [
            "refit",
            "rotate",
            "tsah:5",
            "async",
            "partial:0.25",
            "partial:3ms",
            "rebuild",
            "every:3",
            "sah:1.25",
            "auto",
            "stale:4",
        ] {
            let p: UpdatePolicy = s.parse().unwrap();
            let mut b = BvhControls::default();
            b.set_policy(p);
            assert_eq!(b.policy(), p, "{s}");
        }
    }
}
