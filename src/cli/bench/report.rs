//! The bench report: per-policy summaries with their frames, as a table, JSON
//! (docs/bench-schema.md) and CSV.

use super::args::is_fixed;
use super::decisions::BlasDecisions;
use crate::cli::frame_row::FrameRow;
use anyhow::Context;
use kinema_trace::{Animator, Preset, UpdatePolicy, World};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::Path;

/// Version of the `kinema bench --json` document (2: per-frame rows are [`FrameRow`]s, the
/// BLAS time is `blas_ms`, not `update_ms`; 3: `crowd` and `mean_update_ms`; 4:
/// `prepare_ms` and the per-BLAS `blas` decisions).
pub const SCHEMA: u32 = 5;

/// The whole `kinema bench --json` document (see docs/bench-schema.md).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct BenchReport {
    /// Schema version of this document.
    pub schema: u32,
    /// The file benchmarked, or `embedded default`.
    pub scene: String,
    /// Triangles over all BLASes (a shared mesh counted once).
    pub triangles: u64,
    /// Frames per run.
    pub frames: u32,
    /// Image `[width, height]`.
    pub size: [u32; 2],
    /// Samples per pixel.
    pub spp: u32,
    /// Render mode.
    pub mode: String,
    /// Worker threads.
    pub threads: usize,
    /// Renders per frame and policy; the fastest is reported.
    pub repeat: u32,
    /// How the BLASes stored their vertices: `f32` or `u16` (`--vertices`; `f32` when read
    /// from a report written before the field).
    #[serde(default = "exact_vertices")]
    pub vertices: String,
    /// The crowd played (`--crowd`), or `null`.
    pub crowd: Option<CrowdReport>,
    /// One entry per (builder, policy).
    pub policies: Vec<PolicySummary>,
}

fn exact_vertices() -> String {
    "f32".to_string()
}

/// What a crowd is made of, and what its deforming members cost in memory.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CrowdReport {
    /// Copies of the animated content.
    pub members: usize,
    /// Distinct (clip, phase) groups: poses and deformations per frame.
    pub groups: usize,
    /// `--crowd-phases`, if given.
    pub phases: Option<u32>,
    /// TLAS instances.
    pub instances: usize,
    /// BLASes in the world.
    pub blases: usize,
    /// BLASes placed by two or more instances.
    pub shared_blases: usize,
    /// BLASes placed by one instance.
    pub own_blases: usize,
    /// BLASes refitted or rebuilt each frame.
    pub deforming_blases: usize,
    /// TLAS instances whose BLAS deforms.
    pub deforming_instances: usize,
    /// Heap bytes per triangle of a deforming BLAS with its shading buffers and its share of
    /// the animator's deformed vertices.
    pub bytes_per_deforming_triangle: f64,
    /// Heap bytes per deforming instance (the same total over the deforming TLAS instances).
    pub bytes_per_deforming_instance: f64,
}

impl CrowdReport {
    /// The report of `animator`'s crowd in `world` (made for its plan), `None` without one.
    #[must_use]
    pub fn new(animator: &Animator, world: &World) -> Option<Self> {
        let crowd = animator.plan().crowd.as_ref()?;
        let s = world.blas_sharing();
        let deformed_bytes: usize =
            animator.deformed_groups().iter().map(|d| d.vertex_count() * 2 * std::mem::size_of::<glam::Vec3>()).sum();
        let bytes = (s.deforming_blas_bytes + s.deforming_buffer_bytes + deformed_bytes) as f64;
        Some(CrowdReport {
            members: crowd.members.len(),
            groups: crowd.groups.len(),
            phases: crowd.spec.phases,
            instances: s.instances,
            blases: s.blases,
            shared_blases: s.shared,
            own_blases: s.own,
            deforming_blases: s.deforming,
            deforming_instances: s.deforming_instances,
            bytes_per_deforming_triangle: bytes / s.deforming_triangles.max(1) as f64,
            bytes_per_deforming_instance: bytes / s.deforming_instances.max(1) as f64,
        })
    }

    /// One line for the table.
    #[must_use]
    pub fn line(&self) -> String {
        format!(
            "crowd: {} members in {} groups; {} instances, {} BLASes ({} shared, {} own), {} deforming for {} \
             instances, {:.0} bytes per deforming triangle, {:.0} KiB per deforming instance",
            self.members,
            self.groups,
            self.instances,
            self.blases,
            self.shared_blases,
            self.own_blases,
            self.deforming_blases,
            self.deforming_instances,
            self.bytes_per_deforming_triangle,
            self.bytes_per_deforming_instance / 1024.0
        )
    }
}

/// One policy with one builder over the clip.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct PolicySummary {
    /// `refit`, `rebuild`, `every:N`, `sah:R` or `auto`.
    pub policy: String,
    /// `fast`, `balanced` or `high`.
    pub builder: String,
    /// Sum of the frame totals, ms.
    pub total_ms: f64,
    /// Mean frame total, ms.
    pub mean_frame_ms: f64,
    /// Mean per-frame update (animate + deform + BLAS + TLAS), ms.
    pub mean_update_ms: f64,
    /// BLAS rebuilds over the run (the first frame's initial build included).
    pub rebuilds: u32,
    /// BLAS refits over the run.
    pub refits: u32,
    /// One-off work when the clip was chosen, before the first frame and not in any frame
    /// time: `tsah:K` sampling its poses and building over them, ms (0 for other policies).
    pub prepare_ms: f64,
    /// `total_ms` over the smallest `total_ms` of the fixed policies with this builder.
    pub ratio_to_best_fixed: Option<f64>,
    /// Mean and worst per-frame SAH ratio.
    pub mean_sah_ratio: f64,
    /// Worst per-frame SAH ratio.
    pub max_sah_ratio: f64,
    /// Mean of the per-frame SAH ratios against a fresh build at the same pose.
    #[serde(default)]
    pub mean_sah_vs_fresh: f64,
    /// Worst per-frame SAH ratio against a fresh build at the same pose.
    #[serde(default)]
    pub max_sah_vs_fresh: f64,
    /// Mean nodes visited per primary ray.
    pub nodes_per_ray: f64,
    /// Mean primitives tested per primary ray.
    pub prims_per_ray: f64,
    /// Mean Mrays/s of the traces.
    pub mrays_per_s: f64,
    /// Every deforming BLAS: what the policy did to it and why.
    pub blas: Vec<BlasDecisions>,
    /// Every frame.
    pub per_frame: Vec<FrameRow>,
}

fn mean(frames: &[FrameRow], f: impl Fn(&FrameRow) -> f64) -> f64 {
    frames.iter().map(f).sum::<f64>() / frames.len().max(1) as f64
}

impl PolicySummary {
    /// Summarises one run (`ratio_to_best_fixed` is filled by [`fill_ratios`]).
    #[must_use]
    pub fn new(
        policy: &UpdatePolicy,
        builder: Preset,
        per_frame: Vec<FrameRow>,
        prepare_ms: f64,
        blas: Vec<BlasDecisions>,
    ) -> Self {
        let total_ms: f64 = per_frame.iter().map(|f| f.total_ms).sum();
        PolicySummary {
            policy: policy.to_string(),
            builder: builder.to_string(),
            total_ms,
            mean_frame_ms: total_ms / per_frame.len().max(1) as f64,
            mean_update_ms: mean(&per_frame, |f| f.animate_ms + f.deform_ms + f.blas_ms + f.tlas_ms),
            rebuilds: per_frame.iter().map(|f| f.rebuilds).sum(),
            refits: per_frame.iter().map(|f| f.refits).sum(),
            prepare_ms,
            ratio_to_best_fixed: None,
            mean_sah_ratio: mean(&per_frame, |f| f64::from(f.sah_ratio)),
            max_sah_ratio: per_frame.iter().map(|f| f64::from(f.sah_ratio)).fold(1.0, f64::max),
            mean_sah_vs_fresh: mean(&per_frame, |f| f64::from(f.sah_vs_fresh)),
            max_sah_vs_fresh: per_frame.iter().map(|f| f64::from(f.sah_vs_fresh)).fold(0.0, f64::max),
            nodes_per_ray: mean(&per_frame, |f| f.nodes_per_ray),
            prims_per_ray: mean(&per_frame, |f| f.prims_per_ray),
            mrays_per_s: mean(&per_frame, |f| f.mrays_per_s),
            blas,
            per_frame,
        }
    }
}

/// Sets each summary's ratio to the best fixed policy of its builder.
pub fn fill_ratios(list: &mut [PolicySummary]) {
    let best: Vec<Option<f64>> = list
        .iter()
        .map(|s| {
            list.iter()
                .filter(|o| o.builder == s.builder && o.policy.parse().is_ok_and(|p| is_fixed(&p)))
                .map(|o| o.total_ms)
                .reduce(f64::min)
        })
        .collect();
    for (s, b) in list.iter_mut().zip(best) {
        s.ratio_to_best_fixed = b.filter(|b| *b > 0.0).map(|b| s.total_ms / b);
    }
}

/// True for the policies that decide at run time what to rebuild (`every:N`, `sah:R`,
/// `auto`, `partial`): the ones whose per-BLAS decisions are worth a line.
fn decides(policy: &str) -> bool {
    matches!(
        policy.parse(),
        Ok(UpdatePolicy::Auto
            | UpdatePolicy::SahThreshold(_)
            | UpdatePolicy::RefitRebuildEvery(2..)
            | UpdatePolicy::Partial(_))
    )
}

/// The summary table printed by `kinema bench`.
#[must_use]
pub fn table(r: &BenchReport) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{}: {} triangles, {} frames at {}x{}, {} spp {}, {} threads",
        r.scene, r.triangles, r.frames, r.size[0], r.size[1], r.spp, r.mode, r.threads
    );
    if let Some(c) = &r.crowd {
        let _ = writeln!(s, "{}", c.line());
    }
    let _ = writeln!(
        s,
        "{:<12} {:<9} {:>10} {:>9} {:>9} {:>8} {:>8} {:>9} {:>8} {:>8} {:>9} {:>9} {:>9} {:>8} {:>7}",
        "policy",
        "builder",
        "total ms",
        "frame ms",
        "update ms",
        "blas ms",
        "trace ms",
        "rebuilds",
        "SAH avg",
        "SAH max",
        "vs fresh",
        "nodes/ray",
        "prims/ray",
        "Mrays/s",
        "x best"
    );
    for p in &r.policies {
        let ratio = p.ratio_to_best_fixed.map_or("-".into(), |x| format!("{x:.3}"));
        let _ = writeln!(
            s,
            "{:<12} {:<9} {:>10.2} {:>9.3} {:>9.3} {:>8.3} {:>8.3} {:>9} {:>8.3} {:>8.3} {:>9.3} {:>9.1} {:>9.1} {:>8.1} {:>7}",
            p.policy,
            p.builder,
            p.total_ms,
            p.mean_frame_ms,
            p.mean_update_ms,
            mean(&p.per_frame, |f| f.blas_ms),
            mean(&p.per_frame, |f| f.trace_ms),
            p.rebuilds,
            p.mean_sah_ratio,
            p.max_sah_ratio,
            p.max_sah_vs_fresh,
            p.nodes_per_ray,
            p.prims_per_ray,
            p.mrays_per_s,
            ratio
        );
    }
    for p in r.policies.iter().filter(|p| decides(&p.policy)) {
        for b in p.blas.iter().take(8) {
            let why = b.last_rebuild_reason.as_deref().unwrap_or("no rebuild after the first frame");
            let _ = writeln!(
                s,
                "{} {}: {}: {} rebuilds, {} refits; last rebuild: {why}",
                p.policy, p.builder, b.name, b.rebuilds, b.refits
            );
            let k = &b.auto_kept;
            if !k.is_empty() {
                let _ = writeln!(
                    s,
                    "{} {}: {}: kept by refit {}, rotate {}, partial {}, tsah {} ({} to measure), {} rebuilds in the background; last: {}",
                    p.policy,
                    p.builder,
                    b.name,
                    k.refit,
                    k.rotate,
                    k.partial,
                    k.tsah,
                    k.probes,
                    b.background_rebuild_frames.len(),
                    b.last_reason
                );
            }
        }
        if p.blas.len() > 8 {
            let _ = writeln!(
                s,
                "{} {}: ... and {} more deforming BLASes (--json lists all)",
                p.policy,
                p.builder,
                p.blas.len() - 8
            );
        }
    }
    for p in r.policies.iter().filter(|p| p.policy == "async") {
        for b in p.blas.iter().take(8) {
            let mut f = b.background_rebuild_frames.clone();
            f.sort_unstable();
            let median = f.get(f.len() / 2).map_or("-".to_string(), u32::to_string);
            let _ = writeln!(
                s,
                "async {}: {}: {} background rebuilds swapped in, {median} updates each (median, from start to swap)",
                p.builder,
                b.name,
                f.len()
            );
        }
    }
    for p in r.policies.iter().filter(|p| p.prepare_ms > 0.0) {
        let _ = writeln!(
            s,
            "{} {}: clip topology prepared once in {:.2} ms before the first frame (not in the frame times)",
            p.policy, p.builder, p.prepare_ms
        );
    }
    s
}

/// Writes the report as pretty JSON.
///
/// # Errors
/// The file cannot be written.
pub fn write_json(r: &BenchReport, path: &Path) -> anyhow::Result<()> {
    let text = serde_json::to_string_pretty(r)?;
    std::fs::write(path, text + "\n").with_context(|| format!("cannot write {}", path.display()))
}

/// Writes every frame of every policy as CSV: `policy,builder,frame` and then the
/// [`FrameRow`] fields, one row per (policy, builder, frame).
///
/// # Errors
/// The file cannot be written.
pub fn write_csv(r: &BenchReport, path: &Path) -> anyhow::Result<()> {
    let file = std::fs::File::create(path).with_context(|| format!("cannot write {}", path.display()))?;
    let mut w = csv::WriterBuilder::new().has_headers(false).from_writer(std::io::BufWriter::new(file));
    let mut header = vec!["policy".to_owned(), "builder".to_owned(), "frame".to_owned()];
    header.extend(frame_row_fields()?);
    w.write_record(&header)?;
    for p in &r.policies {
        for (i, f) in p.per_frame.iter().enumerate() {
            w.serialize((&p.policy, &p.builder, i, f))?;
        }
    }
    w.flush().with_context(|| format!("cannot write {}", path.display()))
}

/// The field names of [`FrameRow`], in order: the header csv derives from the struct.
fn frame_row_fields() -> anyhow::Result<Vec<String>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.serialize(FrameRow::default())?;
    let bytes = w.into_inner().map_err(|e| anyhow::anyhow!("{e}"))?;
    let mut r = csv::Reader::from_reader(bytes.as_slice());
    Ok(r.headers()?.iter().map(str::to_owned).collect())
}
