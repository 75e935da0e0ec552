//! `kinema bench --trade`: the clip rendered under each speed/accuracy knob, one knob at a
//! time away from a baseline, with time per frame and image error against a high-quality
//! reference; for the intersection test also the rays whose hits differ and the rays aimed
//! at shared edges that slip through.

use super::edges::{edge_rays, EdgeStats};
use super::rays::{ray_set, trace};
use anyhow::Context;
use glam::Vec3;
use kinema_scene::Scene;
use kinema_trace::{
    render, update_world_traced, Animator, Camera, ClipSelection, CrowdSpec, Display, Film, LastTrace, Preset,
    RenderMode, RenderSettings, TriangleTest, UpdatePolicy, VertexPrecision, World, WorldConfig,
};
use rayon::prelude::*;
use std::fmt::Write as _;
use std::sync::Arc;

/// Every setting a trade row can change.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Knobs {
    /// BLAS update policy.
    pub policy: UpdatePolicy,
    /// BLAS builder preset.
    pub builder: Preset,
    /// Ray/triangle test.
    pub test: TriangleTest,
    /// Samples per pixel (jittered).
    pub spp: u32,
    /// Whitted recursion depth.
    pub max_depth: u32,
    /// Render resolution over the output resolution (upscaled by nearest neighbour).
    pub scale: f32,
    /// Skin influences kept per vertex (the largest, renormalised); 0 keeps them all.
    pub influences: u32,
    /// How the BLASes store the vertices they trace.
    pub vertices: VertexPrecision,
}

/// The settings every row starts from.
pub const BASELINE: Knobs = Knobs {
    policy: UpdatePolicy::Auto,
    builder: Preset::Balanced,
    test: TriangleTest::Watertight,
    spp: 1,
    max_depth: 6,
    scale: 1.0,
    influences: 0,
    vertices: VertexPrecision::Exact,
};

/// The high-quality reference every row is measured against.
pub const REFERENCE: Knobs = Knobs {
    policy: UpdatePolicy::Rebuild,
    builder: Preset::High,
    test: TriangleTest::Watertight,
    spp: 16,
    max_depth: 10,
    scale: 1.0,
    influences: 0,
    vertices: VertexPrecision::Exact,
};

/// What the trade is run on.
#[derive(Clone, Debug)]
pub struct TradeSpec<'a> {
    /// The scene (shared, never copied).
    pub scene: &'a Arc<Scene>,
    /// The clip played.
    pub clip: ClipSelection,
    /// The crowd played, if any.
    pub crowd: Option<CrowdSpec>,
    /// Clip time of each frame, seconds.
    pub times: &'a [f32],
    /// Output size.
    pub size: (u32, u32),
    /// Renders of the clip per row; the fastest is reported (images are deterministic).
    pub repeat: u32,
}

/// `(knob, value, settings)` of every row, grouped by knob.
fn rows() -> Vec<(&'static str, String, Knobs)> {
    let mut out = Vec::new();
    for p in
        ["refit", "rotate", "tsah", "async", "partial", "rebuild", "every:8", "sah:1.5", "auto", "stale:2", "stale:4"]
    {
        let policy = p.parse().unwrap_or(UpdatePolicy::Auto);
        out.push(("policy", p.to_string(), Knobs { policy, ..BASELINE }));
    }
    for b in [Preset::Fast, Preset::Balanced, Preset::High] {
        out.push(("builder", b.to_string(), Knobs { builder: b, ..BASELINE }));
    }
    for (name, test) in [("watertight", TriangleTest::Watertight), ("moller-trumbore", TriangleTest::MollerTrumbore)] {
        out.push(("intersection", name.to_string(), Knobs { test, ..BASELINE }));
    }
    for spp in [1, 2, 4, 8] {
        out.push(("spp", spp.to_string(), Knobs { spp, ..BASELINE }));
    }
    for max_depth in [1, 2, 4, 6] {
        out.push(("max depth", max_depth.to_string(), Knobs { max_depth, ..BASELINE }));
    }
    for influences in [2, 1] {
        out.push(("influences", format!("top {influences}"), Knobs { influences, ..BASELINE }));
    }
    for vertices in [VertexPrecision::Exact, VertexPrecision::Grid16] {
        out.push(("vertices", vertices.to_string(), Knobs { vertices, ..BASELINE }));
    }
    for scale in [1.0, 0.5, 0.25] {
        out.push(("resolution", format!("x{scale}"), Knobs { scale, ..BASELINE }));
    }
    out
}

/// Mean frame, deform (skinning and morphing), BLAS update and trace times of one rendering of
/// a clip, ms.
#[derive(Clone, Copy, Debug, PartialEq)]
struct ClipMs {
    frame: f64,
    deform: f64,
    blas: f64,
    trace: f64,
}

/// [`render_clip`] `spec.repeat` times: the images and the fastest run's times (noise on a
/// busy machine only adds time).
fn render_repeated(spec: &TradeSpec, k: &Knobs) -> anyhow::Result<(Vec<Vec<Vec3>>, ClipMs)> {
    let (images, mut best) = render_clip(spec, k)?;
    for _ in 1..spec.repeat.max(1) {
        let ms = render_clip(spec, k)?.1;
        if ms.frame < best.frame {
            best = ms;
        }
    }
    Ok((images, best))
}

/// The clip under `k`: display values at the output size per frame, and its times.
fn render_clip(spec: &TradeSpec, k: &Knobs) -> anyhow::Result<(Vec<Vec<Vec3>>, ClipMs)> {
    let mut config = WorldConfig { triangle_test: k.test, ..WorldConfig::with_preset(k.builder) };
    config.build.vertices = k.vertices;
    let scene = if k.influences > 0 {
        let mut limited = Scene::clone(spec.scene);
        kinema_anim::influences::limit_influences(&mut limited, k.influences as usize);
        Arc::new(limited)
    } else {
        Arc::clone(spec.scene)
    };
    let mut animator = Animator::playing(scene, spec.clip, spec.crowd).context("cannot prepare the clips")?;
    let mut world = World::new(animator.scene(), animator.plan(), &config).context("cannot prepare the scene")?;
    // Not counted in the frame times (it is done once, when the clip is chosen).
    kinema_trace::prepare_policy(&mut world, &mut animator, &k.policy);
    let (w, h) = spec.size;
    let (sw, sh) = (((w as f32 * k.scale).round() as u32).max(1), ((h as f32 * k.scale).round() as u32).max(1));
    let settings =
        RenderSettings { mode: RenderMode::Whitted, spp: k.spp, max_depth: k.max_depth, ..RenderSettings::default() };
    let (mut images, mut last) = (Vec::new(), LastTrace::default());
    let (mut ms, mut deform, mut blas, mut trace) = (0.0, 0.0, 0.0, 0.0);
    for &t in spec.times {
        let mut frame = update_world_traced(&mut animator, &mut world, t, &k.policy, &last);
        let camera = Camera::for_animator(&animator, world.bounds(), w as f32 / h as f32);
        let mut film = Film::new(sw, sh);
        frame.add_render(&render(&world, &camera, &settings, &mut film));
        last.record(&world, &camera, (sw, sh), frame.trace_ms(), &k.policy);
        ms += frame.total_ms();
        deform += frame.deform_ms;
        blas += frame.blas_ms();
        trace += frame.trace_ms();
        images.push(upscaled(&film, w, h));
    }
    let n = spec.times.len().max(1) as f64;
    Ok((images, ClipMs { frame: ms / n, deform: deform / n, blas: blas / n, trace: trace / n }))
}

/// `film` as display values at `w x h` (nearest neighbour).
fn upscaled(film: &Film, w: u32, h: u32) -> Vec<Vec3> {
    let d = Display::default();
    let (fw, fh) = (film.width(), film.height());
    (0..w * h)
        .map(|i| {
            let (x, y) = (i % w, i / w);
            d.map(film.pixel((x * fw / w).min(fw - 1), (y * fh / h).min(fh - 1)))
        })
        .collect()
}

/// RMSE of display values (0..1, every channel of every pixel of every frame) and PSNR, dB.
fn error(a: &[Vec<Vec3>], b: &[Vec<Vec3>]) -> (f64, f64) {
    let (mut sum, mut n) = (0.0f64, 0u64);
    for (fa, fb) in a.iter().zip(b) {
        for (pa, pb) in fa.iter().zip(fb) {
            let d = *pa - *pb;
            sum += f64::from(d.dot(d));
            n += 3;
        }
    }
    let mse = sum / n.max(1) as f64;
    (mse.sqrt(), if mse > 0.0 { 10.0 * (1.0 / mse).log10() } else { f64::INFINITY })
}

/// Rays whose hits differ between the watertight and Möller–Trumbore tests, and edge rays.
#[derive(Clone, Copy, Debug, Default)]
struct TestDiff {
    rays: u64,
    bits: u64,
    targets: u64,
    edges: EdgeStats,
}

fn test_diff(spec: &TradeSpec) -> anyhow::Result<TestDiff> {
    let mt = WorldConfig { triangle_test: TriangleTest::MollerTrumbore, ..WorldConfig::default() };
    let mut animator = Animator::playing(Arc::clone(spec.scene), spec.clip, spec.crowd)?;
    let mut a = World::new(animator.scene(), animator.plan(), &WorldConfig::default())?;
    let mut b = World::new(animator.scene(), animator.plan(), &mt)?;
    let (w, h) = spec.size;
    let mut d = TestDiff::default();
    for (i, &t) in spec.times.iter().enumerate() {
        animator.pose_at(t);
        a.update(animator.deformed_groups(), animator.poses(), &UpdatePolicy::Rebuild, None);
        b.update(animator.deformed_groups(), animator.poses(), &UpdatePolicy::Rebuild, None);
        let camera = Camera::for_animator(&animator, a.bounds(), w as f32 / h as f32);
        let rays = ray_set(&a, &camera, w, h);
        let (bits, targets) = rays
            .par_iter()
            .map(|r| {
                let (x, y) = (trace(&a, r), trace(&b, r));
                (u64::from(!x.same(&y)), u64::from(!x.same_target(&y)))
            })
            .reduce(|| (0, 0), |p, q| (p.0 + q.0, p.1 + q.1));
        d.rays += rays.len() as u64;
        d.bits += bits;
        d.targets += targets;
        d.edges.add(&edge_rays(&animator, &a, camera.position, 20_000, i as u64));
    }
    Ok(d)
}

/// Runs every row and returns the table as Markdown.
///
/// # Errors
/// A scene no BVH can hold.
pub fn trade_table(spec: &TradeSpec, mut tick: impl FnMut(&str)) -> anyhow::Result<String> {
    tick("reference");
    let (reference, ref_ms) = render_repeated(spec, &REFERENCE)?;
    let ref_ms = ref_ms.frame;
    let mut done: Vec<(Knobs, ClipMs, (f64, f64))> = Vec::new();
    let mut s = String::new();
    let _ = writeln!(s, "| knob | value | ms/frame | RMSE | PSNR (dB) | notes |");
    let _ = writeln!(s, "|---|---|---:|---:|---:|---|");
    let r = REFERENCE;
    let _ = writeln!(
        s,
        "| reference | {}, {}, watertight, {} spp, depth {}, x1 | {ref_ms:.2} | 0 | inf | |",
        r.policy, r.builder, r.spp, r.max_depth
    );
    for (knob, value, k) in rows() {
        tick(&format!("{knob} {value}"));
        let (ms, err) = match done.iter().find(|d| d.0 == k) {
            Some(d) => (d.1, d.2),
            None => {
                let (img, ms) = render_repeated(spec, &k)?;
                let e = error(&img, &reference);
                done.push((k, ms, e));
                (ms, e)
            }
        };
        let note = if k == BASELINE { "baseline".to_string() } else { String::new() };
        let note = if k.test == TriangleTest::MollerTrumbore { test_note(spec)? } else { note };
        let note = match done.iter().find(|d| d.0 == BASELINE).filter(|_| k.influences > 0) {
            Some(base) => format!("skinning {:.3} ms/frame (all influences: {:.3})", ms.deform, base.1.deform),
            None => note,
        };
        let note = match done.iter().find(|d| d.0 == BASELINE).filter(|_| k.vertices != BASELINE.vertices) {
            Some(base) => format!(
                "trace {:.2} ms/frame, BLAS updates {:.3} (f32: {:.2}, {:.3})",
                ms.trace, ms.blas, base.1.trace, base.1.blas
            ),
            None => note,
        };
        let _ = writeln!(s, "| {knob} | {value} | {:.2} | {:.5} | {:.2} | {note} |", ms.frame, err.0, err.1);
    }
    Ok(s)
}

fn test_note(spec: &TradeSpec) -> anyhow::Result<String> {
    let d = test_diff(spec)?;
    Ok(format!(
        "hits differ in {} of {} rays ({} hit another primitive or missed); edge rays slipping through: \
         {} of {} (watertight: {})",
        d.bits, d.rays, d.targets, d.edges.slipped_moller, d.edges.rays, d.edges.slipped_watertight
    ))
}
