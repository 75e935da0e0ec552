//! The viewer's render thread: it owns the animator, the world and the film, and turns
//! [`FrameRequest`]s from the UI thread into finished images.
//!
//! The UI thread never traces. Each display frame it sends what it wants drawn (clip time,
//! camera, settings, size) and shows the newest finished frame, so orbiting, the timeline and
//! the panel run at the display's rate however slow a frame is. A request that changes the
//! image (camera, settings, size; not the clip time while playing) bumps a generation counter
//! that the tracer's tiles check, so a stale frame is dropped at once instead of finishing.
//! Finished frames are double-buffered: the tracer converts its film into a back buffer and
//! swaps it into the slot the UI takes from.

use super::camera::OrbitCamera;
use super::settings::{BuildChoice, BvhControls, RenderControls};
use kinema_scene::guard::catch_panic;
use kinema_trace::envmap::EnvMap;
use kinema_trace::overlay::{OverlayLines, OverlaySpec, OverlayStats};
use kinema_trace::{
    prepare_policy, render_interruptible, update_world_traced, Animator, Camera, ClipSelection, Film, FrameRecord,
    LastTrace, TopologyStats, UpdatePolicy, World, WorldConfig,
};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc::{self, Receiver, Sender, TryRecvError};
use std::sync::{Arc, Condvar, Mutex, PoisonError};
use std::thread::JoinHandle;
use std::time::Duration;

#[path = "tracer_extras.rs"]
mod extras;

/// Where the camera of a frame comes from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum View {
    /// The user's orbit camera as it is.
    Orbit(OrbitCamera),
    /// Frame the world as posed, from this camera's direction and with its lens.
    Frame(OrbitCamera),
    /// Follow glTF camera `index` at the pose; `lens`'s FOV, aperture, focus and orthographic
    /// height replace the file's (`None`: the file's lens).
    Gltf { index: usize, lens: Option<OrbitCamera> },
}

/// Everything the UI wants drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameRequest {
    /// Clip time, seconds.
    pub time: f32,
    pub view: View,
    pub render: RenderControls,
    pub bvh: BvhControls,
    /// Drawn over the image (it does not change the traced film).
    pub overlay: OverlaySpec,
    /// The render area in physical pixels: an overlay is drawn at this size (the trace
    /// upscaled), so its lines stay one pixel wide at any resolution scale.
    pub display: (u32, u32),
    /// Image size in pixels (a side-by-side overlay traces two half-width panels).
    pub size: (u32, u32),
}

impl FrameRequest {
    /// True when `other` asks for the same picture up to the clip time, the exposure and the
    /// overlay (drawn after the trace; only its side-by-side halves the traced width): a
    /// frame in flight for one is still worth finishing for the other.
    #[must_use]
    pub fn same_image(&self, other: &FrameRequest) -> bool {
        let plain = |r: &FrameRequest| {
            (r.view, RenderControls { exposure: 0.0, ..r.render }, r.bvh, r.overlay.traced_size(r.size))
        };
        plain(self) == plain(other)
    }
}

/// A frame the tracer finished.
#[derive(Clone, Debug)]
pub struct Finished {
    /// What was asked for.
    pub request: FrameRequest,
    /// The camera it was traced from (a followed or framing camera resolved at the pose).
    pub camera: OrbitCamera,
    pub width: u32,
    pub height: u32,
    /// Samples per pixel accumulated in the image.
    pub samples: u32,
    /// sRGB RGBA8, `width * height * 4` bytes.
    pub rgba: Vec<u8>,
    /// The frame's stages (`update` empty when the pose did not change since the last frame).
    pub record: FrameRecord,
    /// The world was updated to a new pose for this frame.
    pub posed: bool,
    /// Builder preset and triangle test of the world that traced it.
    pub applied: BuildChoice,
    /// A problem to show (a world that could not be rebuilt for new settings).
    pub warning: Option<String>,
    /// The clip topology `tsah:K` built before this frame (policy and what it did).
    pub topology: Option<(UpdatePolicy, TopologyStats)>,
    /// What the overlay drew (`None` without one).
    pub overlay: Option<OverlayStats>,
}

/// What the UI thread sends.
enum Command {
    Frame(FrameRequest),
    /// The environment map every world of this tracer shows (`None`: the default sky).
    Env(Option<Arc<EnvMap>>),
    /// Morph weights set by hand for a node (`None`: the clip's again).
    Morph(usize, Option<Vec<f32>>),
    /// A clip's shift against the playback time, seconds.
    ClipOffset(usize, f32),
    Clip(ClipSelection, Sender<Result<(), String>>),
}

/// State both threads see.
struct Shared {
    /// The newest finished frame not yet taken by the UI (the front buffer).
    front: Mutex<Option<Finished>>,
    /// Signalled whenever a frame is published or the tracer goes idle.
    changed: Condvar,
    /// Bumped by the UI for every request that changes the image; a render started under
    /// another value stops.
    generation: AtomicU64,
    /// Commands the UI has sent.
    sent: AtomicU64,
    /// While the tracer waits for a command: how many it had received by then
    /// ([`u64::MAX`] while it works). Idle with nothing pending when it equals `sent`.
    idle_at: AtomicU64,
    traced: AtomicU64,
    cancelled: AtomicU64,
    /// Tells the UI's event loop that a frame is ready (a winit proxy in the viewer).
    wake: Mutex<Option<Box<dyn Fn() + Send>>>,
}

/// Counters over the tracer's life.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TracerCounts {
    /// Frames finished and published.
    pub traced: u64,
    /// Frames dropped because a newer request changed the image.
    pub cancelled: u64,
}

/// The UI thread's handle on the render thread.
pub struct Tracer {
    commands: Option<Sender<Command>>,
    shared: Arc<Shared>,
    thread: Option<JoinHandle<()>>,
    last_sent: Option<FrameRequest>,
}

impl Tracer {
    /// Starts the render thread over `animator` and `world` (made for its plan), built with
    /// `applied` (builder preset, triangle test, vertex storage).
    pub fn start(animator: Animator, world: World, applied: BuildChoice) -> Tracer {
        let shared = Arc::new(Shared {
            front: Mutex::new(None),
            changed: Condvar::new(),
            generation: AtomicU64::new(0),
            sent: AtomicU64::new(0),
            idle_at: AtomicU64::new(0),
            traced: AtomicU64::new(0),
            cancelled: AtomicU64::new(0),
            wake: Mutex::new(None),
        });
        let (tx, rx) = mpsc::channel();
        let worker = Worker {
            animator,
            world,
            film: Film::new(0, 0),
            applied,
            posed: None,
            last: LastTrace::default(),
            film_key: None,
            published: None,
            prepared: None,
            topology_news: None,
            pose_id: 0,
            overlay_lines: None,
            env_map: None,
            pending_warning: None,
        };
        let thread_shared = Arc::clone(&shared);
        let thread = std::thread::Builder::new()
            .name("kinema-tracer".into())
            .spawn(move || worker.run(&rx, &thread_shared))
            .ok();
        Tracer { commands: Some(tx), shared, thread, last_sent: None }
    }

    /// Calls `wake` (from the render thread) whenever a frame is ready.
    pub fn set_waker(&self, wake: impl Fn() + Send + 'static) {
        *lock(&self.shared.wake) = Some(Box::new(wake));
    }

    /// Asks for `request` (nothing is sent when it equals the last one). A request that
    /// changes the image cancels the frame in flight.
    pub fn request(&mut self, request: FrameRequest) {
        if self.last_sent == Some(request) {
            return;
        }
        if self.last_sent.is_none_or(|l| !l.same_image(&request)) {
            self.shared.generation.fetch_add(1, Ordering::AcqRel);
        }
        self.last_sent = Some(request);
        self.send(Command::Frame(request));
    }

    /// Lights every frame from now on with `map` (`None`: the default sky), cancelling the
    /// frame in flight.
    pub fn set_environment(&mut self, map: Option<Arc<EnvMap>>) {
        self.shared.generation.fetch_add(1, Ordering::AcqRel);
        self.send(Command::Env(map));
        self.last_sent = None;
    }

    /// Sets `node`'s morph weights by hand (`None`: back to the clip's), cancelling the
    /// frame in flight; a mesh that starts or stops deforming gets a new world.
    pub fn set_morph_weights(&mut self, node: usize, weights: Option<Vec<f32>>) {
        self.shared.generation.fetch_add(1, Ordering::AcqRel);
        self.send(Command::Morph(node, weights));
        self.last_sent = None;
    }

    /// Shifts clip `clip` by `seconds` against the playback time from the next frame on.
    pub fn set_clip_offset(&mut self, clip: usize, seconds: f32) {
        self.shared.generation.fetch_add(1, Ordering::AcqRel);
        self.send(Command::ClipOffset(clip, seconds));
        self.last_sent = None;
    }

    /// Switches the tracer to `clip` (new plan and world), cancelling the frame in flight;
    /// waits for the answer.
    ///
    /// # Errors
    /// The world cannot be built for the clip (the old clip keeps playing), or the render
    /// thread is gone.
    pub fn set_clip(&mut self, clip: ClipSelection) -> Result<(), String> {
        self.shared.generation.fetch_add(1, Ordering::AcqRel);
        let (tx, rx) = mpsc::channel();
        self.send(Command::Clip(clip, tx));
        self.last_sent = None;
        rx.recv().unwrap_or_else(|_| Err("the render thread stopped".into()))
    }

    /// The newest finished frame, if one arrived since the last call.
    pub fn take_finished(&self) -> Option<Finished> {
        lock(&self.shared.front).take()
    }

    /// Waits up to `timeout` for a finished frame of the last request (taking it), or until
    /// the tracer is idle with nothing newer to give. For scripted screenshots.
    pub fn wait_current(&self, timeout: Duration) -> Option<Finished> {
        let deadline = std::time::Instant::now() + timeout;
        let mut front = lock(&self.shared.front);
        loop {
            let current = front.as_ref().is_some_and(|f| Some(f.request) == self.last_sent);
            if current || (front.is_none() && self.is_idle()) {
                return front.take();
            }
            let left = deadline.saturating_duration_since(std::time::Instant::now());
            if left.is_zero() {
                return front.take();
            }
            front = self
                .shared
                .changed
                .wait_timeout(front, left.min(Duration::from_millis(50)))
                .map(|g| g.0)
                .unwrap_or_else(|e| e.into_inner().0);
        }
    }

    /// True while the tracer has nothing to do: the last request is drawn as far as it will be.
    #[must_use]
    pub fn is_idle(&self) -> bool {
        self.shared.idle_at.load(Ordering::Acquire) == self.shared.sent.load(Ordering::Acquire)
    }

    /// Frames traced and cancelled so far.
    #[must_use]
    pub fn counts(&self) -> TracerCounts {
        TracerCounts {
            traced: self.shared.traced.load(Ordering::Relaxed),
            cancelled: self.shared.cancelled.load(Ordering::Relaxed),
        }
    }

    fn send(&self, command: Command) {
        if let Some(tx) = &self.commands {
            self.shared.sent.fetch_add(1, Ordering::AcqRel);
            // A closed channel means the thread ended; `set_clip` reports that.
            let _ = tx.send(command);
        }
    }
}

impl Drop for Tracer {
    /// Stops the frame in flight and the thread.
    fn drop(&mut self) {
        self.shared.generation.fetch_add(1, Ordering::AcqRel);
        self.commands = None;
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(PoisonError::into_inner)
}

/// What one step of the render thread did.
enum Step {
    Published,
    Cancelled,
    /// Nothing left to do for the current request.
    Idle,
}

/// The render thread's state.
struct Worker {
    animator: Animator,
    world: World,
    film: Film,
    applied: BuildChoice,
    /// Clip time and policy of the pose the world is at.
    posed: Option<(f32, UpdatePolicy)>,
    /// The last traced pass (its time and, under `auto`, the BLAS shares sampled after it),
    /// told to the next update.
    last: LastTrace,
    /// What the film's samples show: camera, settings without exposure, size.
    film_key: Option<(Camera, RenderControls, (u32, u32))>,
    /// Samples, exposure and overlay of the last published image of the film.
    published: Option<(u32, f32, OverlaySpec)>,
    /// The `tsah:K` policy the world's clip topology was built for (None: not built, or
    /// another policy has updated the trees since).
    prepared: Option<UpdatePolicy>,
    /// What the last clip-topology build did, until a published frame carries it.
    topology_news: Option<(UpdatePolicy, TopologyStats)>,
    /// Bumped whenever the world changes (a new pose or world), so cached overlay lines of an
    /// older one are never drawn.
    pose_id: u64,
    /// The overlay's world-space lines for `(pose_id, spec)`, reused by every published pass
    /// of one pose.
    overlay_lines: Option<(u64, OverlaySpec, OverlayLines)>,
    /// The environment map given to every world this thread makes.
    env_map: Option<Arc<EnvMap>>,
    /// A problem from a command, shown with the next frame.
    pending_warning: Option<String>,
}

impl Worker {
    fn run(mut self, rx: &Receiver<Command>, shared: &Shared) {
        let mut want: Option<FrameRequest> = None;
        let mut idle = true;
        let mut received = 0u64;
        loop {
            if idle {
                shared.idle_at.store(received, Ordering::Release);
                shared.changed.notify_all();
                match rx.recv() {
                    Ok(c) => {
                        shared.idle_at.store(u64::MAX, Ordering::Release);
                        received += 1;
                        self.apply(c, &mut want);
                    }
                    Err(_) => return,
                }
            }
            loop {
                match rx.try_recv() {
                    Ok(c) => {
                        received += 1;
                        self.apply(c, &mut want);
                    }
                    Err(TryRecvError::Empty) => break,
                    Err(TryRecvError::Disconnected) => return,
                }
            }
            let Some(request) = want else {
                idle = true;
                continue;
            };
            let generation = shared.generation.load(Ordering::Acquire);
            let stop = || shared.generation.load(Ordering::Acquire) != generation;
            let step = catch_panic(std::panic::AssertUnwindSafe(|| self.step(&request, &stop, shared)));
            idle = match step {
                Ok(Step::Published) => false,
                Ok(Step::Cancelled) => {
                    shared.cancelled.fetch_add(1, Ordering::Relaxed);
                    false
                }
                Ok(Step::Idle) => true,
                Err(panic) => {
                    // A bug: show it and wait for the next request instead of dying.
                    self.publish_warning(&request, format!("internal error while tracing: {panic}"), shared);
                    true
                }
            };
        }
    }

    fn apply(&mut self, command: Command, want: &mut Option<FrameRequest>) {
        match command {
            Command::Frame(r) => *want = Some(r),
            Command::Morph(node, weights) => self.set_morph(node, weights),
            Command::ClipOffset(clip, seconds) => {
                self.animator.set_clip_offset(clip, seconds);
                self.posed = None;
            }
            Command::Env(map) => {
                self.world.set_environment_map(map.clone());
                self.env_map = map;
                self.film_key = None;
                self.published = None;
            }
            Command::Clip(clip, reply) => {
                let _ = reply.send(self.set_clip(clip));
            }
        }
    }

    fn set_clip(&mut self, clip: ClipSelection) -> Result<(), String> {
        let mut animator = self.animator.clone();
        animator
            .set_clip(clip)
            .map_err(|e| format!("cannot switch clips: {}", crate::cli::error_chain(&anyhow::Error::new(e))))?;
        let config = config_of(self.applied);
        let mut world = World::new(animator.scene(), animator.plan(), &config).map_err(|e| {
            format!("cannot prepare the clip for tracing: {}", crate::cli::error_chain(&anyhow::Error::new(e)))
        })?;
        world.set_environment_map(self.env_map.clone());
        (self.animator, self.world) = (animator, world);
        self.reset();
        Ok(())
    }

    /// Forgets the pose and the film (a new world).
    fn reset(&mut self) {
        self.pose_id += 1;
        self.posed = None;
        self.last.clear();
        self.film_key = None;
        self.published = None;
        self.prepared = None;
    }

    /// Builds the clip topology when `policy` is `tsah:K` (or `auto`'s clip-aware trees) and
    /// the world does not have it for this clip yet (forces a new pose: the sampling moved
    /// the animator).
    fn prepare(&mut self, policy: &UpdatePolicy) -> Option<(UpdatePolicy, TopologyStats)> {
        if !matches!(policy, UpdatePolicy::TemporalSah(_) | UpdatePolicy::Auto) {
            self.prepared = None;
            return None;
        }
        if self.prepared == Some(*policy) {
            return None;
        }
        let stats = prepare_policy(&mut self.world, &mut self.animator, policy)?;
        self.prepared = Some(*policy);
        self.posed = None;
        Some((*policy, stats))
    }

    /// Rebuilds the world when the request's preset or triangle test differs; on failure
    /// keeps the old world and returns the problem.
    fn sync_config(&mut self, r: &FrameRequest) -> Option<String> {
        let wanted = r.bvh.build_choice(r.render.triangle_test);
        if wanted == self.applied {
            return None;
        }
        match World::new(self.animator.scene(), self.animator.plan(), &r.bvh.config(wanted.1)) {
            Ok(mut world) => {
                world.set_environment_map(self.env_map.clone());
                self.world = world;
                self.applied = wanted;
                self.reset();
                None
            }
            Err(e) => Some(format!("cannot rebuild the BVHs: {}", crate::cli::error_chain(&anyhow::Error::new(e)))),
        }
    }

    /// Poses (when the time or policy changed), traces one pass into the film and publishes
    /// the image.
    fn step(&mut self, r: &FrameRequest, stop: &(dyn Fn() -> bool + Sync), shared: &Shared) -> Step {
        let warning = self.sync_config(r).or_else(|| self.pending_warning.take());
        let policy = r.bvh.policy();
        if let Some(t) = self.prepare(&policy) {
            self.topology_news = Some(t);
        }
        let posed = self.posed != Some((r.time, policy));
        let mut record = FrameRecord { t: r.time, ..Default::default() };
        if posed {
            let last = std::mem::take(&mut self.last);
            record = update_world_traced(&mut self.animator, &mut self.world, r.time, &policy, &last);
            self.posed = Some((r.time, policy));
            self.pose_id += 1;
        }
        let orbit = self.resolve(r.view);
        let camera = orbit.to_trace();
        let key = (camera, RenderControls { exposure: 0.0, ..r.render }, r.overlay.traced_size(r.size));
        if posed || self.film_key != Some(key) {
            let (w, h) = r.overlay.traced_size(r.size);
            self.film.resize(w, h);
            self.film.clear();
            self.film_key = Some(key);
            self.published = None;
        }
        if self.film.samples() < r.render.sample_cap() {
            let Some(stats) = render_interruptible(&self.world, &camera, &r.render.settings(), &mut self.film, stop)
            else {
                // The pose stays; the next step traces it afresh.
                self.film_key = None;
                return Step::Cancelled;
            };
            record.add_render(&stats);
            self.last.record(&self.world, &camera, (self.film.width(), self.film.height()), stats.ms, &policy);
        } else if warning.is_none() && self.published == Some((self.film.samples(), r.render.exposure, r.overlay)) {
            return Step::Idle;
        }
        let (rgba, (width, height), overlay) = self.image(&r.render, &r.overlay, &camera, r.display);
        let finished = Finished {
            request: *r,
            camera: orbit,
            width,
            height,
            samples: self.film.samples(),
            rgba,
            record,
            posed,
            applied: self.applied,
            warning,
            topology: self.topology_news.take(),
            overlay,
        };
        self.published = Some((self.film.samples(), r.render.exposure, r.overlay));
        shared.traced.fetch_add(1, Ordering::Relaxed);
        publish(shared, finished);
        Step::Published
    }

    /// The camera of `view` at the current pose.
    fn resolve(&self, view: View) -> OrbitCamera {
        match view {
            View::Orbit(c) => c,
            View::Frame(mut c) => {
                let b = self.world.bounds();
                let (center, radius) =
                    if b.is_empty() { (glam::Vec3::ZERO, 1.0) } else { (b.center(), b.extent().length() * 0.5) };
                c.frame(center, radius);
                c
            }
            View::Gltf { index, lens } => {
                let Some(cam) = Camera::from_pose(self.animator.scene(), index, self.animator.pose()) else {
                    return lens.unwrap_or_default();
                };
                let from_file = OrbitCamera::from_trace(&cam);
                match lens {
                    None => from_file,
                    Some(l) => OrbitCamera {
                        fov_y: l.fov_y,
                        aperture: l.aperture,
                        focus: l.focus,
                        ortho_half_height: l.ortho_half_height,
                        ..from_file
                    },
                }
            }
        }
    }

    fn publish_warning(&mut self, r: &FrameRequest, warning: String, shared: &Shared) {
        let (width, height) = (self.film.width(), self.film.height());
        let finished = Finished {
            request: *r,
            camera: self.resolve(r.view),
            width,
            height,
            samples: self.film.samples(),
            rgba: self.film.to_rgba8(&r.render.display()),
            record: FrameRecord::default(),
            posed: false,
            applied: self.applied,
            warning: Some(warning),
            topology: None,
            overlay: None,
        };
        publish(shared, finished);
    }
}

/// Puts `finished` in the front buffer (replacing a frame the UI has not taken, whose one-off
/// news, the clip topology built and a warning, it carries on) and wakes the UI.
fn publish(shared: &Shared, mut finished: Finished) {
    let mut front = lock(&shared.front);
    // One-off news of a frame the UI never took goes on with the frame that replaces it.
    if let Some(old) = front.take() {
        finished.topology = finished.topology.or(old.topology);
        finished.warning = finished.warning.or(old.warning);
    }
    *front = Some(finished);
    drop(front);
    shared.changed.notify_all();
    if let Some(wake) = lock(&shared.wake).as_ref() {
        wake();
    }
}

/// The world configuration of `(preset, triangle test)`.
fn config_of((preset, test, vertices): BuildChoice) -> WorldConfig {
    let mut config = WorldConfig { triangle_test: test, ..WorldConfig::with_preset(preset) };
    config.build.vertices = vertices;
    config
}
