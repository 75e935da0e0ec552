//! The one serialised form of a frame: [`kinema_trace::FrameRecord`] as a flat row, for the
//! render sidecars (docs/farm.md), `kinema bench --json`/`--csv` (docs/bench-schema.md) and
//! anything else that writes frames out. Every field is read from the record's own fields or
//! accessors; nothing is computed here.

use kinema_trace::FrameRecord;
use serde::{Deserialize, Serialize};

/// One frame's stage times (wall-clock ms) and counts, flat.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct FrameRow {
    /// Clip time, seconds.
    pub t: f32,
    /// Evaluating the clip into a pose.
    pub animate_ms: f64,
    /// Skinning and morphing.
    pub deform_ms: f64,
    /// BLAS refits and rebuilds (the update policy's work).
    pub blas_ms: f64,
    /// Placing instances and building the TLAS.
    pub tlas_ms: f64,
    /// Tracing the image, all passes.
    pub trace_ms: f64,
    /// Showing the frame: encoding and writing the PNG in `kinema render`; 0 in `kinema bench`.
    pub present_ms: f64,
    /// Sum of the six stages.
    pub total_ms: f64,
    /// BLASes refitted.
    pub refits: u32,
    /// BLASes rebuilt.
    pub rebuilds: u32,
    /// Worst SAH ratio over deforming BLASes: SAH cost now over the cost right after the
    /// BLAS's last full rebuild (1 on a rebuild frame).
    pub sah_ratio: f32,
    /// Camera rays.
    pub primary_rays: u64,
    /// Reflection, refraction and path rays.
    pub secondary_rays: u64,
    /// Shadow rays.
    pub shadow_rays: u64,
    /// All rays.
    pub rays: u64,
    /// Millions of rays per second of trace time.
    pub mrays_per_s: f64,
    /// BVH nodes visited per counted ray (0 when traversal was not counted).
    pub nodes_per_ray: f64,
    /// Primitives tested per counted ray (0 when traversal was not counted).
    pub prims_per_ray: f64,
    /// The TLAS was rebuilt this frame (false: refitted).
    #[serde(default)]
    pub tlas_rebuilt: bool,
    /// TLAS SAH cost over its cost right after its last build.
    #[serde(default)]
    pub tlas_sah_ratio: f32,
    /// Worst SAH ratio over deforming BLASes against a fresh build of the same triangles at
    /// this frame's pose (1: as good as a rebuild; below 1 happens). Measured by `kinema bench`
    /// only, outside every timed stage; 0 where not measured.
    #[serde(default)]
    pub sah_vs_fresh: f32,
}

impl From<&FrameRecord> for FrameRow {
    fn from(r: &FrameRecord) -> Self {
        FrameRow {
            t: r.t,
            animate_ms: r.animate_ms,
            deform_ms: r.deform_ms,
            blas_ms: r.blas_ms(),
            tlas_ms: r.tlas_ms(),
            trace_ms: r.trace_ms(),
            present_ms: r.present_ms,
            total_ms: r.total_ms(),
            refits: r.refits(),
            rebuilds: r.rebuilds(),
            sah_ratio: r.worst_sah_ratio(),
            primary_rays: r.render.primary_rays,
            secondary_rays: r.render.secondary_rays,
            shadow_rays: r.render.shadow_rays,
            rays: r.rays(),
            mrays_per_s: r.mrays_per_s(),
            nodes_per_ray: r.nodes_per_ray(),
            prims_per_ray: r.prims_per_ray(),
            tlas_rebuilt: r.update.tlas_rebuilt,
            tlas_sah_ratio: r.update.tlas_sah_ratio,
            sah_vs_fresh: 0.0,
        }
    }
}
