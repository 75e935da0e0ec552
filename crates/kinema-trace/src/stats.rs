//! Per-frame statistics: where one frame's time went, and summaries over many frames.

use crate::render::RenderStats;
use crate::world::UpdateStats;
use std::fmt;

/// One frame: animate, deform, BLAS, TLAS and trace times (ms), with the update's per-BLAS
/// records and the render's ray counts.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FrameStats {
    /// Clip time of the frame, seconds.
    pub t: f32,
    /// Evaluating the clip into a pose, ms.
    pub animate_ms: f64,
    /// Skinning and morphing, ms.
    pub deform_ms: f64,
    /// BLAS refits and rebuilds, ms.
    pub blas_ms: f64,
    /// BLASes refitted.
    pub refits: u32,
    /// BLASes rebuilt.
    pub rebuilds: u32,
    /// Placing instances and rebuilding the TLAS, ms.
    pub tlas_ms: f64,
    /// Tracing the image, ms (0 until rendered).
    pub trace_ms: f64,
    /// Rays traced (all kinds).
    pub rays: u64,
    /// The world update in detail.
    pub update: UpdateStats,
    /// The render in detail.
    pub render: RenderStats,
}

impl FrameStats {
    /// Sum of the stages, ms.
    #[must_use]
    pub fn total_ms(&self) -> f64 {
        self.animate_ms + self.deform_ms + self.blas_ms + self.tlas_ms + self.trace_ms
    }

    /// Millions of rays per second of trace time (0 before a render).
    #[must_use]
    pub fn mrays_per_s(&self) -> f64 {
        self.render.mrays_per_s()
    }

    /// Takes the trace figures of a render into this frame.
    pub fn set_render(&mut self, r: &RenderStats) {
        self.trace_ms = r.ms;
        self.rays = r.rays();
        self.render = *r;
    }
}

impl fmt::Display for FrameStats {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "t {:.3}s: animate {:.2} ms, deform {:.2} ms, BLAS {:.2} ms ({} refits, {} rebuilds), TLAS {:.2} ms, \
             trace {:.2} ms ({} rays, {:.1} Mrays/s), total {:.2} ms",
            self.t,
            self.animate_ms,
            self.deform_ms,
            self.blas_ms,
            self.refits,
            self.rebuilds,
            self.tlas_ms,
            self.trace_ms,
            self.rays,
            self.mrays_per_s(),
            self.total_ms()
        )
    }
}

/// Means over a run of frames.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StatsSummary {
    /// Frames added.
    pub frames: u32,
    /// Sums of the per-frame values.
    pub sum: FrameStats,
    /// Worst SAH ratio seen over all frames and deforming BLASes.
    pub worst_sah_ratio: f32,
}

impl StatsSummary {
    /// Adds one frame.
    pub fn add(&mut self, s: &FrameStats) {
        self.frames += 1;
        let a = &mut self.sum;
        a.animate_ms += s.animate_ms;
        a.deform_ms += s.deform_ms;
        a.blas_ms += s.blas_ms;
        a.refits += s.refits;
        a.rebuilds += s.rebuilds;
        a.tlas_ms += s.tlas_ms;
        a.trace_ms += s.trace_ms;
        a.rays += s.rays;
        self.worst_sah_ratio = self.worst_sah_ratio.max(s.update.worst_sah_ratio());
    }

    /// Mean total frame time, ms (0 without frames).
    #[must_use]
    pub fn mean_frame_ms(&self) -> f64 {
        self.sum.total_ms() / f64::from(self.frames.max(1))
    }

    /// Frames per second from the mean stage total (0 without frames).
    #[must_use]
    pub fn fps(&self) -> f64 {
        let ms = self.mean_frame_ms();
        if ms > 0.0 {
            1e3 / ms
        } else {
            0.0
        }
    }
}

impl fmt::Display for StatsSummary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let n = f64::from(self.frames.max(1));
        let s = &self.sum;
        let mrays = if s.trace_ms > 0.0 { s.rays as f64 / (s.trace_ms * 1e3) } else { 0.0 };
        writeln!(f, "frames: {}", self.frames)?;
        writeln!(f, "  animate  {:8.3} ms/frame", s.animate_ms / n)?;
        writeln!(f, "  deform   {:8.3} ms/frame", s.deform_ms / n)?;
        writeln!(
            f,
            "  BLAS     {:8.3} ms/frame  ({} refits, {} rebuilds in all; worst SAH ratio {:.3})",
            s.blas_ms / n,
            s.refits,
            s.rebuilds,
            self.worst_sah_ratio.max(1.0)
        )?;
        writeln!(f, "  TLAS     {:8.3} ms/frame", s.tlas_ms / n)?;
        writeln!(
            f,
            "  trace    {:8.3} ms/frame  ({:.0} rays/frame, {:.1} Mrays/s)",
            s.trace_ms / n,
            s.rays as f64 / n,
            mrays
        )?;
        write!(f, "  total    {:8.3} ms/frame  ({:.1} frames/s)", self.mean_frame_ms(), self.fps())
    }
}
