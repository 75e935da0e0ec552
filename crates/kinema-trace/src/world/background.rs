//! Asynchronous rebuilds (`async`; Ize, Wald and Parker 2007, "Asynchronous BVH Construction
//! for Ray Tracing Dynamic Scenes"): a deforming BLAS is rebuilt on a background thread from
//! a copy of one frame's vertices while the frames refit the tree they have; when the rebuild
//! is done, the next update refits it to that frame's pose and swaps it in. A frame never
//! waits for a rebuild.
//!
//! What a frame pays for a start is kept small: the vertex copy goes into a buffer an
//! earlier job left (a [`Pool`]: no new pages to fault in) and the triangles are shared, not
//! copied. The new tree gets the world's parallel threshold back (it is built on one thread),
//! so its refits, and rebuilds `auto` may make of it in a frame, run on every core as the
//! tree it replaces did.

use glam::Vec3;
use kinema_bvh::{Blas, BuildConfig};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc::{self, Receiver, TryRecvError};
use std::sync::{Arc, Mutex, PoisonError};

/// One BLAS's rebuild in flight: its result, and the updates since it started.
#[derive(Debug)]
pub(crate) struct Pending {
    /// In a mutex only so the world stays `Sync` (traced from many threads); only the
    /// update, holding the world mutably, ever locks it.
    rx: Mutex<Receiver<Option<Blas>>>,
    /// Updates since the rebuild was started (the update that started it counts 0).
    pub frames: u32,
}

/// Per mesh BLAS, the rebuild in flight (if any), and how many run at once. A clone of a
/// world starts with none in flight (the jobs belong to the world that started them).
#[derive(Debug, Default)]
pub(crate) struct Background {
    pub pending: Vec<Option<Pending>>,
    in_flight: Arc<AtomicUsize>,
    pool: Arc<Pool>,
}

impl Clone for Background {
    fn clone(&self) -> Self {
        Background::new(self.pending.len())
    }
}

/// What a BLAS's background rebuild did this update.
pub(crate) enum Polled {
    /// None is in flight.
    Idle,
    /// Still running, this many updates after it started.
    Running(u32),
    /// Finished: the tree (over the vertices it started from) and the updates it took.
    Done(Box<Blas>, u32),
}

/// Most rebuilds in flight at once: one per core beyond the first, at least one.
fn limit() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get().saturating_sub(1).max(1))
}

impl Background {
    /// Empty slots for `n` mesh BLASes.
    pub fn new(n: usize) -> Self {
        Background { pending: (0..n).map(|_| None).collect(), ..Background::default() }
    }

    /// A handle for starting jobs from the parallel per-BLAS update.
    pub fn starter(&self) -> Starter {
        Starter { in_flight: Arc::clone(&self.in_flight), pool: Arc::clone(&self.pool) }
    }
}

/// The vertex buffers finished background rebuilds left, reused so that a start copies a
/// pose into memory already mapped (a fresh copy of a 50k-vertex pose faulted its pages in
/// on the frame).
#[derive(Debug, Default)]
pub(crate) struct Pool {
    spare: Mutex<Vec<Vec<Vec3>>>,
}

impl Pool {
    /// A buffer holding a copy of `positions`, one a finished job left if there is one.
    fn copy_of(&self, positions: &[Vec3]) -> Vec<Vec3> {
        let mut buf = self.spare.lock().unwrap_or_else(PoisonError::into_inner).pop().unwrap_or_default();
        buf.clear();
        buf.extend_from_slice(positions);
        buf
    }
}

/// Starts background rebuilds, at most [`limit`] at once over the whole world.
#[derive(Clone, Debug)]
pub(crate) struct Starter {
    in_flight: Arc<AtomicUsize>,
    pool: Arc<Pool>,
}

impl Starter {
    /// Starts rebuilding over `positions` (copied into a kept buffer) and `indices` (shared)
    /// on a new thread, single threaded (the rayon pool is the trace's); the tree it makes
    /// gets `config`'s parallel threshold back, so it refits in the frames as the tree it
    /// replaces did. `None` when enough are already running or the thread cannot be made.
    pub fn start(&self, positions: &[Vec3], indices: &Arc<[[u32; 3]]>, config: &BuildConfig) -> Option<Pending> {
        let max = limit();
        self.in_flight.fetch_update(Ordering::AcqRel, Ordering::Acquire, |n| (n < max).then_some(n + 1)).ok()?;
        let (tx, rx) = mpsc::channel();
        let (positions, indices) = (self.pool.copy_of(positions), Arc::clone(indices));
        let (threshold, config) = (config.parallel_threshold, BuildConfig { parallel_threshold: 0, ..*config });
        let (counter, pool) = (Arc::clone(&self.in_flight), Arc::downgrade(&self.pool));
        let spawned = std::thread::Builder::new().name("kinema-async-rebuild".into()).spawn(move || {
            lower_priority();
            let built = Blas::build(&positions, &indices, &config).ok().map(|mut b| {
                b.set_parallel_threshold(threshold);
                b
            });
            counter.fetch_sub(1, Ordering::AcqRel);
            // The world may be gone; then nobody wants the tree (nor the buffer).
            let _ = tx.send(built);
            if let Some(pool) = pool.upgrade() {
                pool.spare.lock().unwrap_or_else(PoisonError::into_inner).push(positions);
            }
        });
        match spawned {
            Ok(_) => Some(Pending { rx: Mutex::new(rx), frames: 0 }),
            Err(_) => {
                self.in_flight.fetch_sub(1, Ordering::AcqRel);
                None
            }
        }
    }
}

/// Makes the calling thread the last the OS runs (nice 19), so a background rebuild takes
/// the cores the trace leaves idle instead of slowing it. Linux only (elsewhere a no-op);
/// failure is harmless and ignored. (`SCHED_IDLE` was tried and was no better within the
/// noise of whole-frame runs on 2 cores, docs/benchmarks.md.)
fn lower_priority() {
    #[cfg(target_os = "linux")]
    // SAFETY: setpriority only reads its integer arguments; `who = 0` with PRIO_PROCESS names
    // the calling thread on Linux (threads have their own nice values).
    unsafe {
        libc::setpriority(libc::PRIO_PROCESS, 0, 19);
    }
}

/// Checks `slot`'s rebuild without waiting, counting this update.
pub(crate) fn poll(slot: &mut Option<Pending>) -> Polled {
    let Some(p) = slot.as_mut() else { return Polled::Idle };
    p.frames += 1;
    let got = p.rx.get_mut().unwrap_or_else(PoisonError::into_inner).try_recv();
    match got {
        Err(TryRecvError::Empty) => Polled::Running(p.frames),
        Ok(Some(blas)) => {
            let frames = p.frames;
            *slot = None;
            Polled::Done(Box::new(blas), frames)
        }
        // A failed build (the vertices were checked when they came in) or a lost thread: drop
        // it; the next update starts another.
        Ok(None) | Err(TryRecvError::Disconnected) => {
            *slot = None;
            Polled::Idle
        }
    }
}
