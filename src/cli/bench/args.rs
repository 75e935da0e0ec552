//! Argument helpers shared by `kinema bench` and `kinema verify`: sizes, scenes, clips and
//! the clip times of a run (lists of policies and builders are clap's `value_delimiter`).

use anyhow::bail;
use kinema_scene::procedural::stress::{stress_scene, StressKind};
use kinema_scene::Scene;
use kinema_trace::UpdatePolicy;
use std::path::PathBuf;

pub use crate::cli::parse_size;

/// A generated clip that stresses BVH updates: `KIND` or `KIND:TRIANGLES` (default 20,000).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct StressSpec {
    /// Which clip.
    pub kind: StressKind,
    /// About how many triangles.
    pub triangles: u32,
}

impl std::str::FromStr for StressSpec {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let (kind, n) = s.split_once(':').map_or((s, None), |(k, n)| (k, Some(n)));
        let kind = kind.parse()?;
        let triangles = match n {
            None => 20_000,
            Some(n) => n.trim().parse::<u32>().map_err(|_| format!("{n:?} is not a triangle count"))?,
        };
        if !(100..=20_000_000).contains(&triangles) {
            return Err(format!("a stress clip takes 100 to 20000000 triangles, not {triangles}"));
        }
        Ok(StressSpec { kind, triangles })
    }
}

/// Where the scene of a run comes from: `--tube`, `--stress`, a file, or the embedded default.
#[derive(Clone, Copy, Debug, Default)]
pub struct Source<'a> {
    /// A .gltf or .glb file.
    pub file: Option<&'a PathBuf>,
    /// The file's scene index.
    pub scene: Option<usize>,
    /// A generated skinned tube of about this many triangles.
    pub tube: Option<u32>,
    /// A generated stress clip.
    pub stress: Option<StressSpec>,
}

/// The scene to run on and its name for reports: a generated skinned tube of about `tube`
/// triangles, a stress clip, the file (its scene `scene`, see [`crate::cli::load_scene`]), or
/// the embedded default scene.
///
/// # Errors
/// The file cannot be imported, or `tube` is below 100 or above 20 million triangles.
pub fn load(src: Source<'_>) -> anyhow::Result<(Scene, String)> {
    match (src.tube, src.stress, src.file) {
        (Some(n), _, _) => {
            if !(100..=20_000_000).contains(&n) {
                bail!("--tube takes 100 to 20000000 triangles, not {n}");
            }
            let (segments, sides) = tube_shape(n);
            Ok((
                kinema_scene::procedural::generated::skinned_tube(32, segments, sides),
                "generated skinned tube".into(),
            ))
        }
        (None, Some(s), _) => Ok((stress_scene(s.kind, s.triangles), format!("stress clip {}", s.kind))),
        (None, None, Some(f)) => Ok((super::super::load_scene(Some(f), src.scene)?, f.display().to_string())),
        (None, None, None) => Ok((super::super::load_scene(None, src.scene)?, "embedded default".into())),
    }
}

/// `(segments, sides)` of a tube with about `n` triangles (`2 * sides * (segments + 1)`) and
/// roughly square quads (the tube is 4 long, 0.3 in radius).
#[must_use]
pub fn tube_shape(n: u32) -> (u32, u32) {
    let sides = ((f64::from(n) / 4.2).sqrt().round() as u32).max(3);
    ((n / (2 * sides)).saturating_sub(1).max(1), sides)
}

/// `n` clip times spread evenly over `[0, duration]`, both ends included (all 0 for a
/// clip of zero length; one frame is at 0).
#[must_use]
pub fn frame_times(n: u32, duration: f32) -> Vec<f32> {
    let d = if duration.is_finite() { duration.max(0.0) } else { 0.0 };
    match n {
        0 => Vec::new(),
        1 => vec![0.0],
        _ => (0..n).map(|i| d * i as f32 / (n - 1) as f32).collect(),
    }
}

/// True for the exact policies that decide nothing at run time (all but `auto`, and the
/// lossy `stale:N`, which is no baseline for an exact one).
#[must_use]
pub fn is_fixed(p: &UpdatePolicy) -> bool {
    !matches!(p, UpdatePolicy::Auto | UpdatePolicy::Stale(_))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_lists_sizes_and_times() {
        assert_eq!(parse_size("64x36").unwrap(), (64, 36));
        assert!(parse_size("0x1").is_err() && parse_size("12").is_err());
        assert_eq!(frame_times(3, 2.0), vec![0.0, 1.0, 2.0]);
        assert_eq!(frame_times(1, 2.0), vec![0.0]);
        assert!(frame_times(4, f32::NAN).iter().all(|&t| t == 0.0));
        for n in [10_000, 100_000, 1_000_000] {
            let (seg, sides) = tube_shape(n);
            let tris = 2 * sides * (seg + 1);
            assert!(tris.abs_diff(n) < n / 50, "{n}: {tris}");
        }
    }
}
