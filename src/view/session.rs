//! The viewer's world: a kinema-trace [`Pipeline`] (scene, animation,
//! BVHs), the player, the camera and the film, advanced one frame at a
//! time. Holds no UI state.

use super::camera::OrbitCamera;
use super::history::{FrameTimes, History, Sample};
use super::settings::{BvhControls, RenderControls};
use anyhow::Context as _;
use kinema_anim::Player;
use kinema_trace::{ClipSelection, Film, FrameStats, Pipeline, Preset, RenderStats, TriangleTest, UpdateStats};
use std::path::{Path, PathBuf};

/// Seconds moved by one press of "step".
pub const STEP_SECONDS: f32 = 1.0 / 30.0;

/// Everything that decides the image, compared frame to frame to know
/// whether the film may keep accumulating.
#[derive(Clone, Copy, Debug, PartialEq)]
struct ImageKey {
    time: f32,
    camera: OrbitCamera,
    render: RenderControls,
    bvh: BvhControls,
    size: (u32, u32),
}

/// A scene being played and traced.
pub struct Session {
    pub pipeline: Pipeline,
    /// The file it came from; `None` for the embedded default.
    pub source: Option<PathBuf>,
    pub player: Player,
    pub camera: OrbitCamera,
    pub render: RenderControls,
    pub bvh: BvhControls,
    pub history: History,
    /// The last world update (per-BLAS records).
    pub last_update: UpdateStats,
    /// The last render call (zero while a still image is converged).
    pub last_render: RenderStats,
    /// glTF camera the view follows (animated cameras move with it).
    pub gltf_camera: Option<usize>,
    /// A problem to show in the UI (for example a failed BVH rebuild).
    pub warning: Option<String>,
    /// Builder preset and triangle test the world was built with.
    applied: (Preset, TriangleTest),
    film: Film,
    last_key: Option<ImageKey>,
    framed: bool,
}

impl Session {
    /// Loads `file` (the embedded default for `None`) and prepares its first clip.
    ///
    /// # Errors
    /// The import, animation or BVH error, naming the file.
    pub fn open(file: Option<&Path>) -> anyhow::Result<Session> {
        let scene = crate::cli::load_scene(file)?;
        let name = file.map_or_else(|| "the default scene".to_owned(), |f| f.display().to_string());
        let render = RenderControls::default();
        let bvh = BvhControls::default();
        let pipeline = Pipeline::new(scene, ClipSelection::One(0), &bvh.config(render.triangle_test))
            .with_context(|| format!("cannot prepare {name} for tracing"))?;
        let gltf_camera = (!pipeline.scene.cameras.is_empty()).then_some(0);
        Ok(Session {
            pipeline,
            source: file.map(Path::to_path_buf),
            player: Player::new(ClipSelection::One(0)),
            camera: OrbitCamera::default(),
            render,
            bvh,
            history: History::default(),
            last_update: UpdateStats::default(),
            last_render: RenderStats::default(),
            gltf_camera,
            warning: None,
            applied: (bvh.preset, render.triangle_test),
            film: Film::new(0, 0),
            last_key: None,
            framed: false,
        })
    }

    /// A short name for the title bar and panel.
    #[must_use]
    pub fn name(&self) -> String {
        match &self.source {
            Some(p) => p.file_name().map_or_else(|| p.display().to_string(), |n| n.to_string_lossy().into_owned()),
            None => "default scene".to_owned(),
        }
    }

    /// Seconds in the selected clip(s).
    #[must_use]
    pub fn duration(&self) -> f32 {
        self.pipeline.duration()
    }

    /// Plays `clip` from its start (new motion plan and world); on error
    /// the current clip keeps playing and the error is returned.
    ///
    /// # Errors
    /// When the world cannot be built for the clip.
    pub fn set_clip(&mut self, clip: ClipSelection) -> anyhow::Result<()> {
        self.pipeline.set_clip(clip).context("cannot switch clips")?;
        self.player.clip = clip;
        self.player.scrub(0.0);
        self.last_key = None;
        Ok(())
    }

    /// Moves playback by `frames` steps of [`STEP_SECONDS`] and pauses.
    pub fn step(&mut self, frames: f32) {
        self.player.playing = false;
        let duration = self.duration();
        self.player.scrub(self.player.time + frames * STEP_SECONDS);
        self.player.advance(0.0, duration);
    }

    /// Looks at the whole world, as posed now, from the current direction.
    pub fn frame_scene(&mut self) {
        let b = self.pipeline.world.bounds();
        let (center, radius) =
            if b.is_empty() { (glam::Vec3::ZERO, 1.0) } else { (b.center(), b.extent().length() * 0.5) };
        self.camera.frame(center, radius);
        self.gltf_camera = None;
    }

    /// Follows glTF camera `index` (ignored when out of range).
    pub fn use_gltf_camera(&mut self, index: usize) {
        if let Some(cam) = self.pipeline.scene_camera(index) {
            self.camera = OrbitCamera::from_trace(&cam);
            self.gltf_camera = Some(index);
        }
    }

    /// Advances playback by `dt` seconds, updates the world when the pose
    /// changed, and adds samples to a `width` x `height` film (restarted
    /// on any change). Returns the time per stage (UI+present left at 0).
    pub fn frame(&mut self, dt: f32, width: u32, height: u32) -> FrameTimes {
        self.sync_config();
        let duration = self.duration();
        self.player.advance(dt, duration);
        let time = self.player.local_time(duration);
        let previous = self.last_key;
        let posed = previous.is_none_or(|p| p.time != time || p.bvh.policy() != self.bvh.policy());
        let mut stats = FrameStats::default();
        if posed {
            stats = self.pipeline.update(time, &self.bvh.policy());
            self.follow_camera();
        }
        // Exposure only changes the display of the film, not its samples.
        let render = RenderControls { exposure: 0.0, ..self.render };
        let key = ImageKey { time, camera: self.camera, render, bvh: self.bvh, size: (width, height) };
        self.last_key = Some(key);
        if previous != Some(key) {
            self.film.resize(width, height);
            self.film.clear();
        }
        self.last_render = RenderStats::default();
        if self.film.samples() < self.render.sample_cap() {
            let camera = self.camera.to_trace();
            self.last_render = self.pipeline.render(&camera, &self.render.settings(), &mut self.film, &mut stats);
        }
        if posed {
            self.last_update = std::mem::take(&mut stats.update);
        }
        FrameTimes {
            animate: stats.animate_ms as f32,
            deform: stats.deform_ms as f32,
            blas: stats.blas_ms as f32,
            tlas: stats.tlas_ms as f32,
            trace: self.last_render.ms as f32,
            ui_present: 0.0,
        }
    }

    /// Frames the camera on the first posed frame, then keeps a followed
    /// glTF camera on its (possibly animated) node.
    fn follow_camera(&mut self) {
        if !self.framed {
            self.framed = true;
            match self.gltf_camera {
                Some(i) => self.use_gltf_camera(i),
                None => self.frame_scene(),
            }
            return;
        }
        if let Some(cam) = self.gltf_camera.and_then(|i| self.pipeline.scene_camera(i)) {
            let lens = self.camera;
            self.camera = OrbitCamera {
                fov_y: lens.fov_y,
                aperture: lens.aperture,
                ortho_half_height: lens.ortho_half_height,
                ..OrbitCamera::from_trace(&cam)
            };
            self.camera.focus = lens.focus;
        }
    }

    /// Rebuilds the world when the builder preset or triangle test changed;
    /// on failure restores the previous choice and records a warning.
    fn sync_config(&mut self) {
        let wanted = (self.bvh.preset, self.render.triangle_test);
        if wanted == self.applied {
            return;
        }
        match self.pipeline.set_config(&self.bvh.config(wanted.1)) {
            Ok(()) => self.applied = wanted,
            Err(e) => {
                self.warning =
                    Some(format!("cannot rebuild the BVHs: {}", crate::cli::error_chain(&anyhow::Error::new(e))));
                (self.bvh.preset, self.render.triangle_test) = self.applied;
            }
        }
        self.last_key = None;
    }

    /// True when nothing will change without input: paused (or a clip
    /// that cannot move) and the film has all the samples it will get.
    #[must_use]
    pub fn is_idle(&self) -> bool {
        let still = !self.player.playing || self.duration() <= 0.0;
        still && self.film.samples() >= self.render.sample_cap() && self.last_key.is_some()
    }

    /// Records a finished frame in the history.
    pub fn record(&mut self, times: FrameTimes) {
        let worst = self.last_update.blas.iter().filter(|r| r.deforming).map(|r| r.sah_ratio()).fold(1.0, f32::max);
        self.history.push(Sample { times, rays: self.last_render.rays(), sah_ratio: worst });
    }

    /// The film (accumulated samples) the image comes from.
    #[must_use]
    pub fn film(&self) -> &Film {
        &self.film
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use kinema_trace::RenderMode;

    fn small_session() -> Session {
        let mut s = Session::open(None).expect("the default scene opens");
        s.render.mode = RenderMode::Normals;
        s
    }

    #[test]
    fn files_that_once_panicked_the_importer_are_errors_naming_the_file() {
        // What dropping them onto the window does: `App::open` shows this error and keeps the
        // current session (issue #19's file and its siblings).
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fuzz-regressions/import_gltf");
        for name in ["issue19-image-mime-only.gltf", "issue19-view-no-mime.gltf", "issue19-webp-source-range.gltf"] {
            let path = dir.join(name);
            let err = Session::open(Some(&path)).err().unwrap_or_else(|| panic!("{name} must not open"));
            let text = crate::cli::error_chain(&err);
            assert!(text.contains(name) && !text.contains("internal error"), "{text}");
        }
        assert!(Session::open(None).is_ok(), "and the default scene still opens");
    }

    #[test]
    fn still_frames_accumulate_and_changes_restart() {
        let mut s = small_session();
        s.render.mode = RenderMode::Whitted;
        s.player.playing = false;
        s.frame(0.0, 24, 16);
        assert_eq!((s.film().width(), s.film().height(), s.film().samples()), (24, 16, 1));
        s.frame(0.1, 24, 16);
        assert_eq!(s.film().samples(), 2, "paused and unchanged: keeps accumulating");
        s.camera.orbit(10.0, 0.0, 0.01);
        s.frame(0.1, 24, 16);
        assert_eq!(s.film().samples(), 1, "a camera move restarts");
        s.frame(0.0, 32, 16);
        assert_eq!((s.film().width(), s.film().samples()), (32, 1), "a resize restarts");
    }

    #[test]
    fn playing_moves_time_and_updates_the_world() {
        let mut s = small_session();
        let t = s.frame(0.25, 16, 16);
        assert!(s.player.time > 0.2);
        assert!(!s.last_update.blas.is_empty(), "the world reports its BLASes");
        assert!(t.trace >= 0.0 && s.last_render.rays() > 0);
        s.record(t);
        assert_eq!(s.history.iter().len(), 1);
    }

    #[test]
    fn converged_and_paused_is_idle() {
        let mut s = small_session();
        s.player.playing = false;
        assert!(!s.is_idle(), "nothing rendered yet");
        s.frame(0.0, 16, 16);
        assert!(s.is_idle(), "a debug view is done after one sample");
        s.step(1.0);
        assert!((s.player.time - STEP_SECONDS).abs() < 1e-6);
    }

    #[test]
    fn a_missing_file_names_the_file() {
        let err = Session::open(Some(Path::new("/no/such/scene.glb"))).err().expect("fails");
        assert!(crate::cli::error_chain(&err).contains("scene.glb"));
    }
}
