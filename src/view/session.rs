//! The viewer's scene state on the UI thread: the player, the camera, the panel's settings
//! and the frame history. Tracing happens on the render thread ([`Tracer`]); each display
//! frame the session sends what it wants drawn and picks up the newest finished frame.

use super::bookmarks::{self, Bookmark};
use super::camera::OrbitCamera;
use super::history::History;
use super::settings::{BvhControls, RenderControls};
use super::tracer::{Finished, FrameRequest, Tracer, TracerCounts, View};
use crate::cli::CrowdArgs;
use anyhow::Context as _;
use kinema_anim::Player;
use kinema_scene::Scene;
use kinema_trace::overlay::{OverlaySpec, OverlayStats};
use kinema_trace::{
    Animator, BlasSharing, ClipSelection, FrameRecord, TopologyStats, UpdatePolicy, UpdateStats, World,
};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Duration;

#[path = "session_extras.rs"]
mod extras;

/// Seconds moved by one press of "step".
pub const STEP_SECONDS: f32 = 1.0 / 30.0;

/// The image last shown: the newest finished frame's pixels.
#[derive(Clone, Debug, Default)]
pub struct Shown {
    pub width: u32,
    pub height: u32,
    /// Samples per pixel accumulated.
    pub samples: u32,
    /// sRGB RGBA8.
    pub rgba: Vec<u8>,
    /// Settings it was traced with.
    pub render: Option<RenderControls>,
}

/// How every scene the viewer opens is read and played: `--scene`, `--crowd ...`, `--seed`.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct OpenWith {
    /// The crowd flags.
    pub crowd: CrowdArgs,
    /// Seed of the crowd.
    pub seed: u64,
    /// Which of a file's scenes (`None`: the file's default).
    pub scene: Option<usize>,
}

/// A scene being played and traced.
pub struct Session {
    scene: Arc<Scene>,
    /// Name and duration (seconds) of every clip.
    clips: Vec<(String, f32)>,
    /// The file it came from; `None` for the embedded default.
    pub source: Option<PathBuf>,
    pub player: Player,
    pub camera: OrbitCamera,
    pub render: RenderControls,
    pub bvh: BvhControls,
    /// What is drawn over the image (node boxes, skeletons).
    pub overlay: OverlaySpec,
    /// What the overlay of the last shown frame drew.
    pub overlay_stats: Option<OverlayStats>,
    /// The render area in physical pixels (an overlay is drawn at this size).
    pub display_size: (u32, u32),
    /// The loaded environment map and its file name (shown when `render.environment`).
    pub env: Option<(String, Arc<kinema_trace::envmap::EnvMap>)>,
    /// The panel's environment-map path field.
    pub env_input: String,
    /// Morph weights set by hand in the panel.
    pub morph: super::morph::MorphControls,
    /// The nodes whose meshes have morph targets (what the morph sliders can set).
    pub morph_nodes: Vec<super::morph::MorphNode>,
    /// Per clip: its shift against the playback time, seconds (the mixer's time cursors).
    clip_offsets: Vec<f32>,
    pub history: History,
    /// The last world update (per-BLAS records).
    pub last_update: UpdateStats,
    /// The last clip topology `tsah:K` built (policy and what it did).
    pub topology: Option<(UpdatePolicy, TopologyStats)>,
    /// glTF camera the view follows (animated cameras move with it).
    pub gltf_camera: Option<usize>,
    /// A problem to show in the UI (for example a failed BVH rebuild).
    pub warning: Option<String>,
    /// Take the followed glTF camera's lens from the file on the next frame.
    gltf_lens_from_file: bool,
    /// Frame the posed world on the next frame (the first frame, F).
    framing: bool,
    tracer: Tracer,
    shown: Shown,
    /// Camera bookmarks from `FILE.kinema.json` beside the file (empty for the default scene
    /// or when there are none).
    pub bookmarks: Vec<Bookmark>,
    /// Shared and own BLASes of the world as opened.
    pub sharing: BlasSharing,
    /// `(members, groups)` when a crowd plays.
    pub crowd: Option<(usize, usize)>,
}

impl Session {
    /// Loads `file` (the embedded default for `None`), prepares its first clip and starts
    /// the render thread.
    ///
    /// # Errors
    /// The import, animation or BVH error, naming the file.
    pub fn open(file: Option<&Path>, with: &OpenWith) -> anyhow::Result<Session> {
        let OpenWith { crowd, seed, scene } = with;
        let loaded = crate::cli::load_scene(file, *scene)?;
        let name = file.map_or_else(|| "the default scene".to_owned(), |f| f.display().to_string());
        let render = RenderControls::default();
        let bvh = BvhControls::default();
        let spec = crowd.spec(&loaded, ClipSelection::One(0), *seed)?;
        let scene = Arc::new(loaded);
        let prepare = || -> anyhow::Result<(Animator, World)> {
            let animator = Animator::playing(Arc::clone(&scene), ClipSelection::One(0), spec)?;
            let world = World::new(&scene, animator.plan(), &bvh.config(render.triangle_test))?;
            Ok((animator, world))
        };
        let (animator, world) = prepare().with_context(|| format!("cannot prepare {name} for tracing"))?;
        let clips = animator.anims().clips.iter().map(|c| (c.name.clone(), c.duration)).collect();
        // A crowd opens on the overview (F frames it); a lone scene on its first glTF camera.
        let gltf_camera = (spec.is_none() && !scene.cameras.is_empty()).then_some(0);
        let sharing = world.blas_sharing();
        // Bookmarks beside the file; a broken file is a warning, the scene still opens.
        let (bookmarks, warning) = match file.map(bookmarks::path_for).filter(|p| p.exists()) {
            None => (Vec::new(), None),
            Some(p) => match bookmarks::load(&p) {
                Ok(b) => (b.cameras, None),
                Err(e) => (Vec::new(), Some(crate::cli::error_chain(&e))),
            },
        };
        let crowd = animator.plan().crowd.as_ref().map(|c| (c.members.len(), c.groups.len()));
        let tracer = Tracer::start(animator, world, bvh.build_choice(render.triangle_test));
        let morph_nodes = super::morph::morph_nodes(&scene);
        Ok(Session {
            scene,
            clips,
            source: file.map(Path::to_path_buf),
            player: Player::new(ClipSelection::One(0)),
            camera: OrbitCamera::default(),
            render,
            bvh,
            overlay: OverlaySpec::default(),
            overlay_stats: None,
            display_size: (0, 0),
            env: None,
            env_input: String::new(),
            morph: super::morph::MorphControls::default(),
            morph_nodes,
            clip_offsets: Vec::new(),
            history: History::default(),
            last_update: UpdateStats::default(),
            topology: None,
            gltf_camera,
            warning,
            gltf_lens_from_file: gltf_camera.is_some(),
            framing: gltf_camera.is_none(),
            tracer,
            shown: Shown::default(),
            bookmarks,
            sharing,
            crowd,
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

    /// The scene (for the panel's counts and camera list).
    #[must_use]
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// Name and duration (seconds) of every clip.
    #[must_use]
    pub fn clips(&self) -> &[(String, f32)] {
        &self.clips
    }

    /// Seconds in the selected clip(s).
    #[must_use]
    pub fn duration(&self) -> f32 {
        let longest = |it: &mut dyn Iterator<Item = &(String, f32)>| it.map(|c| c.1).fold(0.0, f32::max);
        match self.player.clip {
            ClipSelection::One(i) => longest(&mut self.clips.get(i).into_iter()),
            ClipSelection::All => longest(&mut self.clips.iter()),
            sel @ ClipSelection::Mix(_) => {
                let n = self.clips.len();
                longest(&mut self.clips.iter().enumerate().filter(|(k, _)| sel.includes(*k, n)).map(|(_, c)| c))
            }
        }
    }

    /// Plays `clip` from its start (new motion plan and world on the render thread); on
    /// error the current clip keeps playing and the error is returned.
    ///
    /// # Errors
    /// When the world cannot be built for the clip.
    pub fn set_clip(&mut self, clip: ClipSelection) -> anyhow::Result<()> {
        self.tracer.set_clip(clip).map_err(anyhow::Error::msg)?;
        // A mix keeps the playback time, so adding a clip does not restart the others.
        if !matches!((self.player.clip, clip), (ClipSelection::Mix(_), ClipSelection::Mix(_))) {
            self.player.scrub(0.0);
        }
        self.player.clip = clip;
        Ok(())
    }

    /// Moves playback by `frames` steps of [`STEP_SECONDS`] and pauses.
    pub fn step(&mut self, frames: f32) {
        self.player.playing = false;
        let duration = self.duration();
        self.player.scrub(self.player.time + frames * STEP_SECONDS);
        self.player.advance(0.0, duration);
    }

    /// Looks at the whole world, as posed by the next frame, from the current direction.
    pub fn frame_scene(&mut self) {
        self.framing = true;
        self.gltf_camera = None;
    }

    /// Follows glTF camera `index`, with its lens from the file (ignored when out of range).
    pub fn use_gltf_camera(&mut self, index: usize) {
        if index < self.scene.cameras.len() {
            self.gltf_camera = Some(index);
            self.gltf_lens_from_file = true;
            self.framing = false;
        }
    }

    /// C: the next glTF camera; after the last (or without any), the free camera, which keeps
    /// the view it had.
    pub fn next_camera(&mut self) {
        let n = self.scene.cameras.len();
        match self.gltf_camera {
            None if n > 0 => self.use_gltf_camera(0),
            Some(i) if i + 1 < n => self.use_gltf_camera(i + 1),
            _ => self.gltf_camera = None,
        }
    }

    /// Enter: the clip after the one playing; after the last, all clips at once (when there
    /// are several), then the first again.
    #[must_use]
    pub fn next_clip(&self) -> ClipSelection {
        let n = self.clips.len();
        match self.player.clip {
            ClipSelection::One(i) if i + 1 < n => ClipSelection::One(i + 1),
            ClipSelection::One(_) if n > 1 => ClipSelection::All,
            _ => ClipSelection::One(0),
        }
    }

    /// Looks through `camera` (a bookmark): the free camera, not framed again.
    pub fn use_view(&mut self, camera: super::camera::OrbitCamera) {
        self.camera = camera;
        self.gltf_camera = None;
        self.framing = false;
    }

    /// Saves the current view as a bookmark beside the scene file and returns the file.
    ///
    /// # Errors
    /// For the embedded default scene (no file to save beside), a bookmarks file that does not
    /// load, or one that cannot be written.
    pub fn save_view(&mut self) -> anyhow::Result<std::path::PathBuf> {
        let Some(file) = &self.source else {
            anyhow::bail!("the embedded default scene has no file to keep bookmarks beside");
        };
        let (path, saved) = bookmarks::save_view(file, &self.camera)?;
        self.bookmarks = saved.cameras;
        Ok(path)
    }

    /// Calls `wake` from the render thread whenever a frame is ready.
    pub fn set_waker(&self, wake: impl Fn() + Send + 'static) {
        self.tracer.set_waker(wake);
    }

    /// Advances playback by `dt` seconds, asks the render thread for a `width` x `height`
    /// frame of the current state, and takes the newest finished frame if one arrived:
    /// its record, with the world update's per-BLAS records moved into
    /// [`Session::last_update`]. Never waits for the tracer.
    pub fn frame(&mut self, dt: f32, width: u32, height: u32) -> Option<FrameRecord> {
        self.send_morph_weights();
        let request = self.next_request(dt, width, height);
        self.tracer.request(request);
        self.tracer.take_finished().map(|f| self.take(f))
    }

    /// As [`Session::frame`], but waits up to `timeout` for the frame of this very request
    /// (scripted screenshots).
    pub fn frame_blocking(&mut self, dt: f32, width: u32, height: u32, timeout: Duration) -> Option<FrameRecord> {
        self.send_morph_weights();
        let request = self.next_request(dt, width, height);
        self.tracer.request(request);
        self.tracer.wait_current(timeout).map(|f| self.take(f))
    }

    fn next_request(&mut self, dt: f32, width: u32, height: u32) -> FrameRequest {
        let duration = self.duration();
        self.player.advance(dt, duration);
        let view = match (self.framing, self.gltf_camera) {
            (true, _) => View::Frame(self.camera),
            (false, Some(index)) => View::Gltf { index, lens: (!self.gltf_lens_from_file).then_some(self.camera) },
            (false, None) => View::Orbit(self.camera),
        };
        FrameRequest {
            time: self.player.local_time(duration),
            view,
            render: self.render,
            bvh: self.bvh,
            overlay: self.overlay,
            display: self.display_size,
            size: (width, height),
        }
    }

    /// Takes a finished frame: its image, the camera a framing or followed view resolved
    /// to, its warning and its per-BLAS records.
    fn take(&mut self, mut f: Finished) -> FrameRecord {
        let lens = self.camera;
        match f.request.view {
            View::Frame(_) if self.framing => {
                self.framing = false;
                self.camera = f.camera;
            }
            View::Gltf { index, lens: from } if self.gltf_camera == Some(index) => {
                // The pose part follows the file; a lens edited since the request stays.
                self.camera = if from.is_none() && self.gltf_lens_from_file {
                    self.gltf_lens_from_file = false;
                    f.camera
                } else {
                    OrbitCamera {
                        fov_y: lens.fov_y,
                        aperture: lens.aperture,
                        focus: lens.focus,
                        ortho_half_height: lens.ortho_half_height,
                        ..f.camera
                    }
                };
            }
            _ => {}
        }
        if let Some(w) = f.warning.take() {
            self.warning = Some(w);
            (self.bvh.preset, self.render.triangle_test, self.bvh.vertices) = f.applied;
        }
        if f.posed {
            self.last_update = f.record.update.clone();
        }
        if let Some(t) = f.topology.take() {
            self.topology = Some(t);
        }
        self.overlay_stats = f.overlay.take();
        self.shown = Shown {
            width: f.width,
            height: f.height,
            samples: f.samples,
            rgba: f.rgba,
            render: Some(f.request.render),
        };
        f.record
    }

    /// True when nothing will change without input: paused (or a clip that cannot move)
    /// and the render thread has drawn the last request as far as it will go.
    #[must_use]
    pub fn is_idle(&self) -> bool {
        let still = !self.player.playing || self.duration() <= 0.0;
        still && self.tracer.is_idle() && self.shown.render.is_some()
    }

    /// The image last shown.
    #[must_use]
    pub fn shown(&self) -> &Shown {
        &self.shown
    }

    /// Frames the render thread traced and dropped so far.
    #[must_use]
    pub fn tracer_counts(&self) -> TracerCounts {
        self.tracer.counts()
    }

    /// True while the render thread is tracing or about to.
    #[must_use]
    pub fn tracing(&self) -> bool {
        !self.tracer.is_idle()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use kinema_trace::RenderMode;

    /// Time each test waits for the render thread at most.
    const WAIT: Duration = Duration::from_secs(60);

    fn small_session() -> Session {
        let mut s = Session::open(None, &Default::default()).expect("the default scene opens");
        s.render.mode = RenderMode::Normals;
        s
    }

    #[test]
    fn keys_cycle_cameras_and_clips_and_views_are_bookmarked_beside_the_file() {
        let mut s = small_session();
        assert_eq!(s.gltf_camera, Some(0), "the default scene opens on its camera");
        s.next_camera();
        assert_eq!(s.gltf_camera, None, "after the last camera, the free one");
        s.next_camera();
        assert_eq!(s.gltf_camera, Some(0));
        let n = s.clips().len();
        s.player.clip = ClipSelection::One(n - 1);
        let after_last = if n > 1 { ClipSelection::All } else { ClipSelection::One(0) };
        assert_eq!(s.next_clip(), after_last);
        s.player.clip = ClipSelection::All;
        assert_eq!(s.next_clip(), ClipSelection::One(0));
        assert!(s.save_view().is_err(), "no file beside the embedded scene");
        // A file: save two views, reopen, and the bookmarks are there; a broken file warns.
        let dir = std::env::temp_dir().join(format!("kinema-session-bookmarks-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let scene = dir.join("default.glb");
        std::fs::write(&scene, kinema_scene::export::write_glb(&kinema_scene::procedural::default_scene())).unwrap();
        let mut f = Session::open(Some(&scene), &Default::default()).unwrap();
        assert!(f.bookmarks.is_empty() && f.warning.is_none());
        f.camera.distance = 12.5;
        f.save_view().unwrap();
        f.camera.distance = 3.0;
        let path = f.save_view().unwrap();
        assert_eq!(path, dir.join("default.kinema.json"));
        let again = Session::open(Some(&scene), &Default::default()).unwrap();
        assert_eq!(again.bookmarks.len(), 2);
        let mut again = again;
        again.use_view(again.bookmarks[0].camera());
        assert_eq!((again.camera.distance, again.gltf_camera), (12.5, None));
        std::fs::write(&path, "[1, 2").unwrap();
        let broken = Session::open(Some(&scene), &Default::default()).unwrap();
        assert!(broken.bookmarks.is_empty());
        assert!(broken.warning.as_deref().is_some_and(|w| w.contains("not a bookmarks file")), "{:?}", broken.warning);
    }

    #[test]
    fn a_crowd_opens_on_its_overview_and_reports_what_it_shares() {
        let crowd = CrowdArgs { crowd: Some(20), crowd_clip: None, crowd_phases: Some(4) };
        let s = Session::open(None, &OpenWith { crowd, seed: 7, scene: None }).expect("a crowd of the default scene");
        let (members, groups) = s.crowd.expect("a crowd");
        assert_eq!(members, 20);
        assert!((1..=4).contains(&groups));
        assert_eq!((s.sharing.deforming, s.sharing.deforming_instances), (groups, 20));
        assert_eq!(s.gltf_camera, None, "the overview, not the file's camera");
        let bad = CrowdArgs { crowd: Some(0), ..CrowdArgs::default() };
        let e = Session::open(None, &OpenWith { crowd: bad, ..OpenWith::default() }).err().expect("refused");
        assert!(crate::cli::error_chain(&e).contains("1 to 65536 members"), "{e:#}");
    }

    #[test]
    fn files_that_once_panicked_the_importer_are_errors_naming_the_file() {
        // What dropping them onto the window does: `App::open` shows this error and keeps the
        // current session (issue #19's file and its siblings).
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fuzz-regressions/import_gltf");
        for name in ["issue19-image-mime-only.gltf", "issue19-view-no-mime.gltf", "issue19-webp-source-range.gltf"] {
            let path = dir.join(name);
            let err =
                Session::open(Some(&path), &Default::default()).err().unwrap_or_else(|| panic!("{name} must not open"));
            let text = crate::cli::error_chain(&err);
            assert!(text.contains(name) && !text.contains("internal error"), "{text}");
        }
        assert!(Session::open(None, &Default::default()).is_ok(), "and the default scene still opens");
    }

    #[test]
    fn still_frames_accumulate_and_changes_restart() {
        let mut s = small_session();
        s.render.mode = RenderMode::Whitted;
        s.player.playing = false;
        s.frame_blocking(0.0, 24, 16, WAIT).expect("a first frame");
        assert_eq!((s.shown().width, s.shown().height), (24, 16));
        let first = s.shown().samples;
        assert!(first >= 1);
        // Paused and unchanged: the tracer keeps refining up to the cap, then goes idle.
        let deadline = std::time::Instant::now() + WAIT;
        while !s.is_idle() && std::time::Instant::now() < deadline {
            s.frame(0.0, 24, 16);
            std::thread::sleep(Duration::from_millis(5));
        }
        s.frame(0.0, 24, 16);
        assert!(s.is_idle(), "converged and paused is idle");
        assert_eq!(s.shown().samples, s.render.sample_cap(), "refined to the cap");
        // What dragging in the viewport does: leave the followed glTF camera and orbit.
        s.gltf_camera = None;
        s.camera.orbit(10.0, 0.0, 0.01);
        s.frame_blocking(0.0, 24, 16, WAIT).expect("a frame after the move");
        assert!(s.shown().samples < s.render.sample_cap(), "a camera move restarts the film");
        s.frame_blocking(0.0, 32, 16, WAIT).expect("a frame after the resize");
        assert_eq!(s.shown().width, 32, "a resize restarts at the new size");
    }

    #[test]
    fn playing_moves_time_and_updates_the_world() {
        let mut s = small_session();
        let r = s.frame_blocking(0.25, 16, 16, WAIT).expect("a frame");
        assert!(s.player.time > 0.2);
        assert!((r.t - s.player.local_time(s.duration())).abs() < 1e-6, "traced at the player's time");
        assert_eq!(s.last_update.blas.len(), 4, "the world reports its BLASes");
        assert_eq!(r.rays(), 16 * 16, "one primary ray per pixel in a debug view");
        s.history.push(&r, 1.0);
        assert_eq!(s.history.iter().len(), 1);
    }

    #[test]
    fn converged_and_paused_is_idle_and_a_step_moves_one_frame() {
        let mut s = small_session();
        s.player.playing = false;
        assert!(!s.is_idle(), "nothing shown yet");
        s.frame_blocking(0.0, 16, 16, WAIT).expect("a frame");
        let deadline = std::time::Instant::now() + WAIT;
        while !s.is_idle() && std::time::Instant::now() < deadline {
            std::thread::sleep(Duration::from_millis(5));
        }
        assert!(s.is_idle(), "a debug view is done after one sample");
        s.step(1.0);
        assert!((s.player.time - STEP_SECONDS).abs() < 1e-6);
    }

    #[test]
    fn a_camera_move_cancels_a_slow_frame_and_the_ui_never_waits() {
        let mut s = small_session();
        s.render.mode = RenderMode::Path;
        s.render.spp = 256;
        s.player.playing = false;
        // A slow frame: 256 paths per pixel.
        let t0 = std::time::Instant::now();
        assert!(s.frame(0.0, 96, 64).is_none(), "nothing is finished at once");
        let asked = t0.elapsed();
        std::thread::sleep(Duration::from_millis(50));
        assert!(s.tracing(), "the frame is in flight");
        // Move the camera while it traces: the stale frame is dropped.
        s.render.spp = 1;
        s.gltf_camera = None;
        s.camera.orbit(30.0, 0.0, 0.01);
        let f = s.frame_blocking(0.0, 96, 64, WAIT).expect("the new frame");
        assert_eq!(f.render.samples, 1, "the frame shown is the new request's");
        assert!(s.tracer_counts().cancelled >= 1, "{:?}", s.tracer_counts());
        assert!(asked < Duration::from_millis(50), "asking for a frame took {asked:?}");
    }

    #[test]
    fn a_missing_file_names_the_file() {
        let err = Session::open(Some(Path::new("/no/such/scene.glb")), &Default::default()).err().expect("fails");
        assert!(crate::cli::error_chain(&err).contains("scene.glb"));
    }
}
