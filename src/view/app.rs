//! The winit application: owns the window, `pixels`, egui and the
//! session, and runs one frame per redraw: UI pass, actions, trace, draw.

use super::adaptive::{trace_size, Adaptive};
use super::capture::{save_png, Capture};
use super::framework::Framework;
use super::gui::{Action, Gui, GuiOutput};
use super::session::Session;
use super::ViewOptions;
use anyhow::Context as _;
use kinema_trace::ms_since;
use pixels::{wgpu, Pixels, PixelsBuilder, SurfaceTexture};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;
use winit::application::ApplicationHandler;
use winit::dpi::LogicalSize;
use winit::event::{StartCause, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoopProxy};
use winit::window::{Window, WindowId};

/// Playback step per frame in scripted runs (`--frames`), so they are
/// reproducible whatever the machine's speed.
const SCRIPT_DT: f32 = 1.0 / 30.0;
/// Longest playback step of one interactive frame.
const MAX_DT: f32 = 0.1;
/// Scripted screenshot attempts on a surface that is not ready before giving up.
const MAX_SKIPPED: u32 = 300;
/// Longest a scripted screenshot waits for its frame.
const SCREENSHOT_WAIT: std::time::Duration = std::time::Duration::from_secs(240);
/// Redraw interval while idle (paused, image converged, no input).
const IDLE_TICK: std::time::Duration = std::time::Duration::from_millis(250);

/// Window, GPU surface and egui: everything that exists once resumed.
struct Gfx {
    window: Arc<Window>,
    pixels: Pixels<'static>,
    framework: Framework,
}

/// The viewer application.
pub struct App {
    opts: ViewOptions,
    session: Session,
    gui: Gui,
    gfx: Option<Gfx>,
    adaptive: Adaptive,
    frames: u32,
    /// Scripted screenshot attempts that found the surface not ready.
    skipped: u32,
    last_frame: Option<Instant>,
    /// A fatal error that ended the event loop.
    error: Option<anyhow::Error>,
    /// Wakes the event loop from the render thread when a frame is ready.
    proxy: Option<EventLoopProxy<()>>,
    /// Display frames, and how the UI fared while frames were traced.
    responsiveness: Responsiveness,
}

/// How the UI thread fared: display frames drawn, and those drawn while the render thread
/// was busy (the window kept drawing instead of waiting), and the slowest display frame
/// that did not wait for a frame on purpose (a scripted screenshot), not counting the first
/// (which creates the GPU pipelines and uploads egui's font atlas).
#[derive(Clone, Copy, Debug, Default)]
struct Responsiveness {
    frames: u32,
    while_tracing: u32,
    slowest_ms: f64,
    slowest_trace_ms: f64,
}

impl App {
    /// An app that will show `session` once the event loop resumes.
    pub fn new(opts: ViewOptions, mut session: Session) -> Self {
        if let Some(mode) = opts.mode {
            session.render.mode = mode;
        }
        if let Some(spp) = opts.spp {
            session.render.spp = spp;
        }
        if let Some(policy) = opts.policy {
            session.bvh.set_policy(policy);
        }
        session.bvh.vertices = opts.vertices;
        if let Some(overlay) = opts.overlay {
            session.overlay = overlay;
        }
        session.render.env_rotation_deg = opts.env_rotation;
        session.render.env_intensity = opts.env_intensity;
        session.render.env_sampling = opts.env_sampling;
        let mut problems = Vec::new();
        if let Some(e) = opts.env.as_deref().and_then(|p| session.load_environment(p).err()) {
            problems.push(format!("{} (the default sky lights the scene)", crate::cli::error_chain(&e)));
        }
        let clip = crate::cli::select_clip(session.scene(), opts.clip.as_deref(), kinema_anim::ClipSelection::One(0))
            .map(|c| match c {
                // Shifts apply to mixed clips: one clip with a shift is a mix of one.
                kinema_anim::ClipSelection::One(k) if !opts.clip_offset.is_empty() => {
                    kinema_anim::ClipSelection::mix([k])
                }
                c => c,
            });
        let chosen = opts.clip.is_some() || !opts.clip_offset.is_empty();
        match clip.and_then(|c| if chosen { session.set_clip(c) } else { Ok(()) }) {
            Ok(()) => {}
            Err(e) => problems.push(format!("{} (the first clip plays)", crate::cli::error_chain(&e))),
        }
        match crate::cli::parse_clip_offsets(session.scene(), &opts.clip_offset) {
            Ok(set) => set.into_iter().for_each(|(clip, s)| session.set_clip_offset(clip, s)),
            Err(e) => problems.push(format!("{} (no clip is shifted)", crate::cli::error_chain(&e))),
        }
        match opts.morph.resolve(session.scene()) {
            Ok(set) => {
                for (node, mut weights) in set {
                    let targets = session.morph_nodes.iter().find(|n| n.node == node).map_or(0, |n| n.defaults.len());
                    weights.resize(targets.max(weights.len()), 0.0);
                    session.morph.selected = Some(node);
                    session.morph.overrides.insert(node, weights);
                }
            }
            Err(e) => problems.push(format!("{} (no weights are set by hand)", crate::cli::error_chain(&e))),
        }
        let mut app = App {
            opts,
            session,
            gui: Gui::default(),
            gfx: None,
            adaptive: Adaptive::default(),
            frames: 0,
            skipped: 0,
            last_frame: None,
            error: None,
            proxy: None,
            responsiveness: Responsiveness::default(),
        };
        if !problems.is_empty() {
            for p in &problems {
                eprintln!("kinema view: {p}");
            }
            app.gui.error = Some(problems.join("; "));
        }
        app
    }

    /// Lets the render thread wake the event loop (through `proxy`) when a frame is ready.
    pub fn set_proxy(&mut self, proxy: EventLoopProxy<()>) {
        self.session.set_waker(waker(&proxy));
        self.proxy = Some(proxy);
    }

    /// One line on how the UI kept up, printed when the viewer exits.
    pub fn report(&self) -> String {
        let r = self.responsiveness;
        let c = self.session.tracer_counts();
        format!(
            "kinema view: {} display frames ({} while a frame was being traced), {} frames traced, {} cancelled; \
             slowest display frame after the first {:.1} ms, slowest trace {:.1} ms",
            r.frames, r.while_tracing, c.traced, c.cancelled, r.slowest_ms, r.slowest_trace_ms
        )
    }

    /// The fatal error that ended the run, if any.
    pub fn into_result(self) -> anyhow::Result<()> {
        self.error.map_or(Ok(()), Err)
    }

    fn fail(&mut self, event_loop: &ActiveEventLoop, e: anyhow::Error) {
        self.error = Some(e);
        event_loop.exit();
    }

    fn create_gfx(&self, event_loop: &ActiveEventLoop) -> anyhow::Result<Gfx> {
        let (w, h) = self.opts.size;
        let attrs = Window::default_attributes()
            .with_title(format!("Kinema — {}", self.session.name()))
            .with_inner_size(LogicalSize::new(f64::from(w), f64::from(h)))
            .with_min_inner_size(LogicalSize::new(480.0, 320.0));
        let window = Arc::new(event_loop.create_window(attrs).context("cannot open a window")?);
        let size = window.inner_size();
        let surface = SurfaceTexture::new(size.width.max(1), size.height.max(1), Arc::clone(&window));
        let pixels = PixelsBuilder::new(16, 16, surface)
            .texture_format(wgpu::TextureFormat::Rgba8Unorm)
            .enable_vsync(!self.opts.scripted())
            .build()
            .context("cannot start the GPU (wgpu found no usable adapter); `kinema render` works without one")?;
        let framework = Framework::new(event_loop, &window, &pixels);
        Ok(Gfx { window, pixels, framework })
    }

    fn redraw(&mut self, event_loop: &ActiveEventLoop) {
        let now = Instant::now();
        let dt = match (self.opts.scripted(), self.last_frame) {
            (true, _) => SCRIPT_DT,
            (false, Some(last)) => (now - last).as_secs_f32().min(MAX_DT),
            (false, None) => 0.0,
        };
        self.last_frame = Some(now);
        if let Some(path) = self.opts.drop.clone().filter(|_| Some(self.frames) == self.opts.frames.map(|n| n / 2)) {
            self.open(Some(&path), None);
        }
        let Some(gfx) = self.gfx.as_mut() else { return };
        let ui_start = Instant::now();
        let texture = gfx.framework.render_texture();
        let (gui, session) = (&mut self.gui, &mut self.session);
        let mut out = GuiOutput::default();
        gfx.framework.run(&gfx.window, |ui| out = gui.ui(ui, session, texture));
        let ui_ms = ms_since(ui_start);
        for action in std::mem::take(&mut out.actions) {
            self.apply(action);
        }
        let shot = self.due_screenshot();
        let tracing = self.session.tracing();
        let mut shown = self.show_latest(&out, dt, shot.is_some());
        if shot.is_some() {
            // The screenshot's panel describes the frame it captures: record that frame and
            // lay the panel out again now that it arrived.
            if let Some(record) = shown.take() {
                self.note_shown(&record, ui_ms);
            }
            let Some(gfx) = self.gfx.as_mut() else { return };
            let (gui, session) = (&mut self.gui, &mut self.session);
            gfx.framework.run(&gfx.window, |ui| out = gui.ui(ui, session, texture));
        }
        let present_start = Instant::now();
        match self.present(shot.as_deref(), &out) {
            Ok(drawn) => {
                if shot.is_some() && !drawn {
                    // The surface was not ready: take the screenshot next frame.
                    self.skipped += 1;
                    if self.skipped > MAX_SKIPPED {
                        self.fail(event_loop, anyhow::anyhow!("the window surface never became ready"));
                    }
                    return;
                }
            }
            Err(e) if shot.is_some() => return self.fail(event_loop, e),
            Err(e) => self.gui.error = Some(crate::cli::error_chain(&e)),
        }
        let frame_ms = ui_ms + ms_since(present_start);
        self.session.history.push_ui(frame_ms);
        if let Some(record) = shown {
            self.note_shown(&record, frame_ms);
        }
        let r = &mut self.responsiveness;
        r.frames += 1;
        r.while_tracing += u32::from(tracing);
        if shot.is_none() && r.frames > 1 {
            r.slowest_ms = r.slowest_ms.max(ms_since(now));
        }
        self.frames += 1;
        if self.opts.frames.is_some_and(|n| self.frames >= n.max(1)) {
            event_loop.exit();
        }
    }

    /// Records a finished frame shown by a display frame of `frame_ms`.
    fn note_shown(&mut self, record: &kinema_trace::FrameRecord, frame_ms: f64) {
        self.responsiveness.slowest_trace_ms = self.responsiveness.slowest_trace_ms.max(record.trace_ms());
        self.session.history.push(record, frame_ms);
    }

    /// Asks the render thread for a frame sized to the render area and, when a finished
    /// frame arrived, copies it to `pixels` and returns its record. With `wait` (a scripted
    /// screenshot) waits for the frame of this very request first.
    fn show_latest(&mut self, out: &GuiOutput, dt: f32, wait: bool) -> Option<kinema_trace::FrameRecord> {
        let gfx = self.gfx.as_mut()?;
        let ppp = gfx.framework.pixels_per_point();
        let area = out.render_rect.map_or([1.0, 1.0], |r| [r.width() * ppp, r.height() * ppp]);
        if !self.session.render.adaptive {
            self.adaptive.reset();
        }
        let (w, h) = trace_size(area, self.session.render.scale * self.adaptive.factor());
        self.session.display_size = trace_size(area, 1.0);
        let record =
            if wait { self.session.frame_blocking(dt, w, h, SCREENSHOT_WAIT) } else { self.session.frame(dt, w, h) };
        if let Some(w) = self.session.warning.take() {
            self.gui.error = Some(w);
        }
        let record = record?;
        if self.session.render.adaptive && !wait {
            self.adaptive.observe(record.trace_ms() as f32);
        }
        let shown = self.session.shown();
        let (iw, ih) = (shown.width.max(1), shown.height.max(1));
        let extent = gfx.pixels.texture().size();
        if (extent.width, extent.height) != (iw, ih) {
            if let Err(e) = gfx.pixels.resize_buffer(iw, ih) {
                self.gui.error = Some(format!("cannot resize the frame buffer to {iw}×{ih}: {e}"));
                return Some(record);
            }
            gfx.framework.refresh_render_texture(&gfx.pixels);
        }
        let frame = gfx.pixels.frame_mut();
        if frame.len() == shown.rgba.len() {
            frame.copy_from_slice(&shown.rgba);
        }
        Some(record)
    }

    /// Draws the frame; with `shot`, also captures the window into it.
    /// False when the surface was not ready and nothing was drawn.
    fn present(&mut self, shot: Option<&Path>, out: &GuiOutput) -> anyhow::Result<bool> {
        let Some(gfx) = self.gfx.as_mut() else { return Ok(false) };
        let [w, h] = gfx.framework.size_in_pixels();
        let capture = shot.map(|_| Capture::new(gfx.pixels.device(), w, h, gfx.pixels.render_texture_format()));
        let framework = &mut gfx.framework;
        let mut drawn = false;
        gfx.pixels
            .render_with(|encoder, target, context| {
                framework.render(encoder, target, capture.as_ref().map(Capture::view), context);
                if let Some(c) = &capture {
                    c.copy(encoder);
                }
                drawn = true;
                Ok(())
            })
            .context("cannot draw the window")?;
        if !drawn {
            return Ok(false);
        }
        if let (Some(path), Some(capture)) = (shot, capture) {
            let image = capture.read(gfx.pixels.device())?;
            save_png(&image, path)?;
            let ppp = framework.pixels_per_point();
            println!(
                "screenshot: {} size={w}x{h} panel={} render={}",
                path.display(),
                rect_px(out.panel_rect, ppp),
                rect_px(out.render_rect, ppp)
            );
        }
        Ok(true)
    }

    /// The window screenshot path when this is the scripted frame for it.
    fn due_screenshot(&self) -> Option<PathBuf> {
        let last = self.opts.frames.unwrap_or(1).max(1);
        self.opts.screenshot.clone().filter(|_| self.frames + 1 == last)
    }

    fn apply(&mut self, action: Action) {
        match action {
            Action::Open(path) => self.open(Some(&path), None),
            Action::OpenDefault => self.open(None, None),
            Action::OpenScene(k) => {
                let file = self.session.source.clone();
                self.open(file.as_deref(), Some(k));
            }
            Action::Screenshot => self.save_render(),
            Action::FrameScene => self.session.frame_scene(),
            Action::SaveView => match self.session.save_view() {
                Ok(path) => {
                    let n = self.session.bookmarks.len();
                    self.gui.notice = Some(format!("saved view {n} to {} (key {n})", path.display()));
                }
                Err(e) => self.gui.error = Some(crate::cli::error_chain(&e)),
            },
            Action::GltfCamera(i) => self.session.use_gltf_camera(i),
            Action::Step(n) => self.session.step(n),
            Action::SetClip(c) => {
                if let Err(e) = self.session.set_clip(c) {
                    self.gui.error = Some(crate::cli::error_chain(&e));
                }
            }
        }
    }

    /// Replaces the session with `file` (its scene `scene`: `None` for the file's default);
    /// on failure shows the error and keeps the current scene.
    fn open(&mut self, file: Option<&Path>, scene: Option<usize>) {
        self.opts.open.scene = scene;
        let result = match file {
            Some(path) if !is_gltf(path) => Err(anyhow::anyhow!("{}: not a .gltf or .glb file", path.display())),
            _ => Session::open(file, &self.opts.open),
        };
        match result {
            Ok(mut session) => {
                session.render = self.session.render;
                session.bvh = self.session.bvh;
                session.overlay = self.session.overlay;
                session.set_environment(self.session.env.clone());
                if let Some(proxy) = &self.proxy {
                    session.set_waker(waker(proxy));
                }
                self.session = session;
                self.gui.error = None;
                self.gui.notice = Some(format!("opened {}", self.session.name()));
                println!("kinema view: opened {}", self.session.name());
                if let Some(gfx) = &self.gfx {
                    gfx.window.set_title(&format!("Kinema — {}", self.session.name()));
                }
            }
            Err(e) => {
                eprintln!("kinema view: {} (the current scene stays open)", crate::cli::error_chain(&e));
                self.gui.error = Some(crate::cli::error_chain(&e));
            }
        }
    }

    /// Lights the scene with the environment map at `path`; a bad file is an error in the
    /// panel and the lighting stays as it was.
    pub fn load_environment(&mut self, path: &Path) {
        match self.session.load_environment(path) {
            Ok(()) => {
                self.gui.error = None;
                self.gui.notice = Some(format!("lighting with {}", path.display()));
            }
            Err(e) => {
                eprintln!("kinema view: {} (the lighting stays as it was)", crate::cli::error_chain(&e));
                self.gui.error = Some(crate::cli::error_chain(&e));
            }
        }
    }

    /// P: writes the traced image shown (not the panel) next to the working folder.
    fn save_render(&mut self) {
        let shown = self.session.shown();
        let stamp = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_secs());
        let path = PathBuf::from(format!("kinema-{stamp}-{}.png", self.frames));
        let result = image::RgbaImage::from_raw(shown.width, shown.height, shown.rgba.clone())
            .filter(|_| shown.samples > 0)
            .context("the traced image has no pixels yet")
            .and_then(|img| save_png(&img, &path));
        match result {
            Ok(()) => self.gui.notice = Some(format!("saved {}", path.display())),
            Err(e) => self.gui.error = Some(crate::cli::error_chain(&e)),
        }
    }
}

impl ApplicationHandler for App {
    /// The render thread finished a frame: draw it.
    fn user_event(&mut self, _event_loop: &ActiveEventLoop, (): ()) {
        if let Some(gfx) = &self.gfx {
            gfx.window.request_redraw();
        }
    }

    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.gfx.is_some() {
            return;
        }
        event_loop.set_control_flow(ControlFlow::Poll);
        match self.create_gfx(event_loop) {
            Ok(gfx) => {
                gfx.window.request_redraw();
                self.gfx = Some(gfx);
            }
            Err(e) => self.fail(event_loop, e),
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let Some(gfx) = self.gfx.as_mut() else { return };
        if !matches!(event, WindowEvent::RedrawRequested) {
            gfx.framework.on_window_event(&gfx.window, &event);
            gfx.window.request_redraw();
        }
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Resized(size) if size.width > 0 && size.height > 0 => {
                if let Err(e) = gfx.pixels.resize_surface(size.width, size.height) {
                    self.gui.error = Some(format!("cannot resize the window surface: {e}"));
                }
                gfx.framework.resize(size.width, size.height);
            }
            WindowEvent::ScaleFactorChanged { scale_factor, .. } => gfx.framework.set_scale_factor(scale_factor),
            WindowEvent::DroppedFile(path) if is_environment(&path) => self.load_environment(&path),
            WindowEvent::DroppedFile(path) => self.open(Some(&path), None),
            WindowEvent::HoveredFile(path) => self.gui.notice = Some(format!("drop to open {}", path.display())),
            WindowEvent::HoveredFileCancelled => self.gui.notice = None,
            WindowEvent::RedrawRequested => self.redraw(event_loop),
            _ => {}
        }
    }

    /// Redraws continuously while something changes; when the image is
    /// still and converged, waits for input (or a slow tick) instead.
    fn about_to_wait(&mut self, event_loop: &ActiveEventLoop) {
        let Some(gfx) = &self.gfx else { return };
        if self.opts.scripted() || !self.session.is_idle() {
            event_loop.set_control_flow(ControlFlow::Poll);
            gfx.window.request_redraw();
        } else {
            event_loop.set_control_flow(ControlFlow::WaitUntil(Instant::now() + IDLE_TICK));
        }
    }

    fn new_events(&mut self, _event_loop: &ActiveEventLoop, cause: StartCause) {
        if let (StartCause::ResumeTimeReached { .. }, Some(gfx)) = (cause, &self.gfx) {
            gfx.window.request_redraw();
        }
    }
}

/// True for a path ending in `.gltf` or `.glb` (any case).
/// An environment image by its extension (.hdr or .exr): dropping one lights the scene.
fn is_environment(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("hdr") || e.eq_ignore_ascii_case("exr"))
}

fn is_gltf(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("gltf") || e.eq_ignore_ascii_case("glb"))
}

/// `x0,y0,x1,y1` in physical pixels, or `none`.
fn rect_px(rect: Option<egui::Rect>, ppp: f32) -> String {
    rect.map_or_else(
        || "none".to_owned(),
        |r| format!("{:.0},{:.0},{:.0},{:.0}", r.min.x * ppp, r.min.y * ppp, r.max.x * ppp, r.max.y * ppp),
    )
}

/// A waker for the render thread: an empty user event on the event loop.
fn waker(proxy: &EventLoopProxy<()>) -> impl Fn() + Send + 'static {
    let proxy = proxy.clone();
    move || {
        // The loop is gone when the window closed; nothing to wake then.
        let _ = proxy.send_event(());
    }
}

#[cfg(test)]
mod tests {
    use super::is_gltf;
    use std::path::Path;

    #[test]
    fn only_gltf_and_glb_are_opened() {
        assert!(is_gltf(Path::new("a/Fox.glb")));
        assert!(is_gltf(Path::new("scene.GLTF")));
        assert!(!is_gltf(Path::new("notes.txt")));
        assert!(!is_gltf(Path::new("glb")));
    }
}
