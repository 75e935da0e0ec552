//! Camera bookmarks kept beside a scene file, `FILE.kinema.json` (for `Fox.glb`,
//! `Fox.kinema.json`): the viewer saves its current view there and lists the saved ones;
//! `kinema view --camera-from FILE.kinema.json` opens on the first.

use super::camera::OrbitCamera;
use anyhow::{bail, Context as _};
use glam::Vec3;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The `schema` of a bookmarks file.
pub const BOOKMARKS_SCHEMA: &str = "kinema-bookmarks/1";

/// The most bookmarks one file may hold (a longer file is refused as not ours).
const MAX_BOOKMARKS: usize = 1000;

/// One saved view: the orbit camera and its lens, angles in degrees, lengths in metres.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Bookmark {
    /// Shown in the panel (`view 1`, `view 2`, ... when saved from the viewer).
    pub name: String,
    /// The point orbited, world space.
    pub target: [f32; 3],
    /// Turn about +Y, degrees.
    pub yaw_deg: f32,
    /// Elevation, degrees (negative looks down).
    pub pitch_deg: f32,
    /// Eye to target.
    pub distance: f32,
    /// Vertical field of view, degrees.
    pub fov_y_deg: f32,
    /// Lens radius (0: pinhole).
    pub aperture: f32,
    /// Focus distance.
    pub focus: f32,
    /// Half the view height of an orthographic camera; absent for perspective.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ortho_half_height: Option<f32>,
}

impl Bookmark {
    /// The view of `camera`, named `name`.
    #[must_use]
    pub fn of(name: String, c: &OrbitCamera) -> Self {
        Bookmark {
            name,
            target: c.target.to_array(),
            yaw_deg: c.yaw.to_degrees(),
            pitch_deg: c.pitch.to_degrees(),
            distance: c.distance,
            fov_y_deg: c.fov_y.to_degrees(),
            aperture: c.aperture,
            focus: c.focus,
            ortho_half_height: c.ortho_half_height,
        }
    }

    /// The orbit camera it describes.
    #[must_use]
    pub fn camera(&self) -> OrbitCamera {
        OrbitCamera {
            target: Vec3::from(self.target),
            yaw: self.yaw_deg.to_radians(),
            pitch: self.pitch_deg.to_radians(),
            distance: self.distance,
            fov_y: self.fov_y_deg.to_radians(),
            aperture: self.aperture,
            focus: self.focus,
            ortho_half_height: self.ortho_half_height,
        }
    }

    /// Why the bookmark cannot be a camera: a non-finite number, a distance, FOV or view
    /// height that is not positive, a negative aperture or focus.
    fn problem(&self) -> Option<String> {
        let finite = self.target.iter().chain([&self.yaw_deg, &self.pitch_deg, &self.aperture, &self.focus]);
        if !finite.copied().all(f32::is_finite) {
            return Some("a value is not a finite number".into());
        }
        let positive = |v: f32| v.is_finite() && v > 0.0;
        if !positive(self.distance) || !positive(self.fov_y_deg) || self.fov_y_deg >= 180.0 {
            return Some("distance must be positive and fov_y_deg in (0, 180)".into());
        }
        if self.aperture < 0.0 || self.focus < 0.0 || self.ortho_half_height.is_some_and(|h| !positive(h)) {
            return Some("aperture and focus must be at least 0, ortho_half_height positive".into());
        }
        None
    }
}

/// The bookmarks of one scene file.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Bookmarks {
    /// [`BOOKMARKS_SCHEMA`].
    pub schema: String,
    /// In the order saved.
    pub cameras: Vec<Bookmark>,
}

/// `FILE.kinema.json` beside `scene` (its extension replaced).
#[must_use]
pub fn path_for(scene: &Path) -> PathBuf {
    scene.with_extension("kinema.json")
}

/// Reads a bookmarks file.
///
/// # Errors
/// One line naming the file and the problem: unreadable, not JSON of this schema, too many
/// bookmarks, or a bookmark (by index and name) that is not a usable camera.
pub fn load(path: &Path) -> anyhow::Result<Bookmarks> {
    let text = std::fs::read_to_string(path).with_context(|| format!("{}: cannot read bookmarks", path.display()))?;
    let b: Bookmarks = serde_json::from_str(&text)
        .map_err(|e| anyhow::anyhow!("{}: not a bookmarks file ({BOOKMARKS_SCHEMA}): {e}", path.display()))?;
    if b.schema != BOOKMARKS_SCHEMA {
        bail!("{}: schema {:?}, expected {BOOKMARKS_SCHEMA:?}", path.display(), b.schema);
    }
    if b.cameras.len() > MAX_BOOKMARKS {
        bail!("{}: {} bookmarks, over the cap of {MAX_BOOKMARKS}", path.display(), b.cameras.len());
    }
    for (i, c) in b.cameras.iter().enumerate() {
        if let Some(why) = c.problem() {
            bail!("{}: cameras[{i}] ({:?}): {why}", path.display(), c.name);
        }
    }
    Ok(b)
}

/// Adds the view `camera` to the bookmarks beside `scene` (creating the file), named
/// `view N`; returns the file and the bookmarks now in it.
///
/// # Errors
/// An existing file that does not load (it is left as it is), or one that cannot be written.
pub fn save_view(scene: &Path, camera: &OrbitCamera) -> anyhow::Result<(PathBuf, Bookmarks)> {
    let path = path_for(scene);
    let mut b =
        if path.exists() { load(&path)? } else { Bookmarks { schema: BOOKMARKS_SCHEMA.into(), cameras: Vec::new() } };
    b.cameras.push(Bookmark::of(format!("view {}", b.cameras.len() + 1), camera));
    let json = serde_json::to_string_pretty(&b)?;
    std::fs::write(&path, json + "\n").with_context(|| format!("{}: cannot write bookmarks", path.display()))?;
    Ok((path, b))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("kinema-bookmarks-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn views_round_trip_beside_the_scene() {
        let dir = scratch("roundtrip");
        let scene = dir.join("Fox.glb");
        assert_eq!(path_for(&scene), dir.join("Fox.kinema.json"));
        let a = OrbitCamera {
            target: Vec3::new(1.0, 2.0, 3.0),
            yaw: 0.25,
            pitch: -0.5,
            distance: 7.0,
            ..Default::default()
        };
        let b = OrbitCamera { ortho_half_height: Some(2.5), ..a };
        save_view(&scene, &a).unwrap();
        let (path, saved) = save_view(&scene, &b).unwrap();
        assert_eq!(saved.cameras.iter().map(|c| c.name.as_str()).collect::<Vec<_>>(), ["view 1", "view 2"]);
        let loaded = load(&path).unwrap();
        assert_eq!(loaded, saved);
        for (got, want) in loaded.cameras.iter().map(Bookmark::camera).zip([a, b]) {
            assert!(got.target.abs_diff_eq(want.target, 1e-6) && (got.yaw - want.yaw).abs() < 1e-6);
            assert!((got.pitch - want.pitch).abs() < 1e-6 && got.ortho_half_height == want.ortho_half_height);
        }
    }

    #[test]
    fn bad_files_are_one_line_naming_the_file() {
        let dir = scratch("bad");
        let cases = [
            ("missing.kinema.json", None, "cannot read"),
            ("junk.kinema.json", Some("{ not json"), "not a bookmarks file"),
            ("other.kinema.json", Some(r#"{"schema": "x/1", "cameras": []}"#), "expected \"kinema-bookmarks/1\""),
            (
                "nan.kinema.json",
                Some(
                    r#"{"schema": "kinema-bookmarks/1", "cameras": [{"name": "a", "target": [0, 0, 0], "yaw_deg": 0,
                    "pitch_deg": 0, "distance": -1, "fov_y_deg": 45, "aperture": 0, "focus": 1}]}"#,
                ),
                "cameras[0] (\"a\"): distance must be positive",
            ),
        ];
        for (name, text, want) in cases {
            let path = dir.join(name);
            if let Some(t) = text {
                std::fs::write(&path, t).unwrap();
            }
            let e = format!("{:#}", load(&path).unwrap_err());
            assert!(e.contains(&path.display().to_string()) && e.contains(want), "{e}");
            assert_eq!(e.lines().count(), 1, "{e}");
        }
        // A broken file is not overwritten by a save.
        let scene = dir.join("junk.glb");
        assert!(save_view(&scene, &OrbitCamera::default()).is_err());
        assert_eq!(std::fs::read_to_string(dir.join("junk.kinema.json")).unwrap(), "{ not json");
    }
}
