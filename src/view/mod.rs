//! `kinema view`: the interactive viewer. winit owns the loop, `pixels`
//! the GPU surface, egui the panel; the [`session::Session`] holds what the
//! user controls and asks the render thread ([`tracer`]) for frames, which
//! runs the same animate → deform → update → trace stages as the CLI.
//!
//! Layout follows pixels' egui example: [`framework`] is egui plumbing,
//! [`gui`] is UI state and widgets, [`session`] is the UI thread's scene
//! state, [`tracer`] the render thread.

mod adaptive;
mod app;
mod bookmarks;
mod camera;
mod capture;
mod framework;
mod gui;
mod history;
mod morph;
mod session;
mod settings;
mod tracer;

pub use session::OpenWith;
pub use settings::MAX_SPP;

use anyhow::{bail, Context as _};
use std::path::PathBuf;

/// How to run the viewer.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ViewOptions {
    /// Scene to open; the embedded default when `None`.
    pub file: Option<PathBuf>,
    /// Write a PNG of the whole window after [`ViewOptions::frames`]
    /// frames, then exit.
    pub screenshot: Option<PathBuf>,
    /// Frames to run before exiting (`None`: until the window closes).
    pub frames: Option<u32>,
    /// Initial window size in logical pixels.
    pub size: (u32, u32),
    /// Scripted drag-and-drop: open this file after half of
    /// [`ViewOptions::frames`], exactly as if it were dropped on the window.
    pub drop: Option<PathBuf>,
    /// Initial render mode (default: Whitted).
    pub mode: Option<kinema_trace::RenderMode>,
    /// Initial samples per pixel per traced frame (default: 1).
    pub spp: Option<u32>,
    /// Initial BVH update policy.
    pub policy: Option<kinema_trace::UpdatePolicy>,
    /// Initial vertex storage of the BLASes.
    pub vertices: kinema_trace::VertexPrecision,
    /// Initial overlay.
    pub overlay: Option<kinema_trace::overlay::OverlaySpec>,
    /// Environment map to light the scene with.
    pub env: Option<PathBuf>,
    /// Its turn about +Y, degrees.
    pub env_rotation: f32,
    /// Its radiance scale.
    pub env_intensity: f32,
    /// How the path tracer samples it.
    pub env_sampling: kinema_trace::EnvSampling,
    /// Morph weights set by hand at start.
    pub morph: crate::cli::MorphArgs,
    /// The clip (or mix) to open on.
    pub clip: Option<String>,
    /// Clip shifts, `CLIP=SECONDS`.
    pub clip_offset: Vec<String>,
    /// The scene index, crowd flags and seed, applied to every scene opened (dropped files
    /// too; a dropped file opens its default scene).
    pub open: session::OpenWith,
    /// Open on the first camera of this bookmarks file (`--camera-from FILE.kinema.json`).
    pub camera_from: Option<PathBuf>,
}

impl ViewOptions {
    /// True for scripted runs (`--frames` or `--screenshot`): fixed time
    /// steps and no vsync.
    #[must_use]
    pub fn scripted(&self) -> bool {
        self.frames.is_some() || self.screenshot.is_some()
    }
}

/// Opens the viewer window and runs until it closes (or the scripted
/// frames are done).
///
/// # Errors
/// No display, no GPU adapter, a scene that fails to load, or a
/// screenshot that cannot be written.
pub fn run(opts: ViewOptions) -> anyhow::Result<()> {
    check_display()?;
    let mut session = session::Session::open(opts.file.as_deref(), &opts.open)?;
    if let Some(path) = &opts.camera_from {
        let b = bookmarks::load(path)?;
        let first = b.cameras.first().with_context(|| format!("{}: holds no cameras", path.display()))?;
        session.use_view(first.camera());
    }
    let event_loop = winit::event_loop::EventLoop::new().context(NO_DISPLAY)?;
    let mut app = app::App::new(opts, session);
    app.set_proxy(event_loop.create_proxy());
    event_loop.run_app(&mut app).context("the window's event loop failed")?;
    println!("{}", app.report());
    app.into_result()
}

const NO_DISPLAY: &str =
    "`kinema view` needs a display (X11 or Wayland); for headless use, `kinema render` writes PNGs without one";

/// Fails early, with a hint, when no display server is reachable.
fn check_display() -> anyhow::Result<()> {
    if cfg!(all(unix, not(target_os = "macos"))) {
        let set = |v: &str| std::env::var_os(v).is_some_and(|s| !s.is_empty());
        if !set("DISPLAY") && !set("WAYLAND_DISPLAY") {
            bail!("no display: neither DISPLAY nor WAYLAND_DISPLAY is set. {NO_DISPLAY}");
        }
    }
    Ok(())
}
