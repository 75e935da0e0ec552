//! `kinema raybench FILE [--builder P] [--vertices f32|u16] [--threads N] [--json]`: build a BLAS
//! over the file's rest-pose world-space triangles and trace the standard
//! rays of `shared/bench/MANIFEST.md` (primary small batch, shadow, diffuse).

use super::load_scene;
use anyhow::Context;
use clap::Args;
use glam::Vec3;
use kinema_bench_support::standard_rays::{self as sr, Checksum, StandardView};
use kinema_bench_support::{median, time_ms};
use kinema_bvh::{Aabb, Blas, BuildConfig, Hit, Preset, Ray, TriangleTest};
use kinema_scene::Scene;
use rayon::prelude::*;
use serde::Serialize;
use std::path::PathBuf;
use std::process::ExitCode;

/// The most worker threads `--threads` may ask for (each is a real OS thread).
const MAX_THREADS: usize = 1024;

#[derive(Args, Debug)]
pub struct RaybenchArgs {
    /// A .gltf or .glb file (the embedded default scene's meshes when omitted).
    pub file: Option<PathBuf>,
    /// Builder preset: fast, balanced or high.
    #[arg(long, default_value = "balanced")]
    pub builder: Preset,
    #[command(flatten)]
    pub vertices: super::VertexArgs,
    /// Which of the file's scenes to read (default: the file's `scene`, else the first).
    #[arg(long, value_name = "N")]
    pub scene: Option<usize>,
    /// Threads for tracing (1: single-threaded, the comparable figure).
    #[arg(long, default_value_t = 1)]
    pub threads: usize,
    /// Timed repetitions per ray kind; the median is reported.
    #[arg(long, default_value_t = 3)]
    pub runs: usize,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

/// One ray kind's checksum and speed.
#[derive(Serialize)]
struct Kind {
    rays: u64,
    hits: u64,
    sum_t: f64,
    mrays_per_s: f64,
}

#[derive(Serialize)]
struct Report {
    file: String,
    triangles: usize,
    builder: String,
    /// `f32` or `u16` (`--vertices`).
    vertices: String,
    threads: usize,
    /// The BVH kernel path the rays took (`kinema_bvh::kernel_isa`).
    isa: &'static str,
    build_ms: f64,
    sah: f32,
    nodes: usize,
    refit_ms: f64,
    primary: Kind,
    shadow: Kind,
    diffuse: Kind,
}

/// All mesh instances' triangles in world space at rest, concatenated
/// (skinned meshes in their bind space: the BLAS a skinned mesh would get before posing).
fn world_triangles(scene: &Scene) -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let world = scene.rest_world_matrices();
    let (mut positions, mut indices) = (Vec::new(), Vec::new());
    for inst in scene.mesh_instances() {
        let m = if inst.skin.is_some() { glam::Mat4::IDENTITY } else { world[inst.node] };
        for prim in &scene.meshes[inst.mesh].primitives {
            let base = positions.len() as u32;
            positions.extend(prim.positions.iter().map(|&p| m.transform_point3(p)));
            indices.extend(prim.indices.iter().map(|t| t.map(|i| i + base)));
        }
    }
    (positions, indices)
}

/// Runs `trace` `runs` times (at least once); returns its last result and the median seconds.
fn timed<T>(runs: usize, mut trace: impl FnMut() -> T) -> (T, f64) {
    let mut times = Vec::new();
    let mut out = None;
    for _ in 0..runs.max(1) {
        let (ms, r) = time_ms(&mut trace);
        out = Some(r);
        times.push(ms / 1e3);
    }
    (out.unwrap_or_else(trace), median(&mut times))
}

fn kind(c: Checksum, secs: f64) -> Kind {
    Kind { rays: c.rays, hits: c.hits, sum_t: c.sum_t, mrays_per_s: c.rays as f64 / secs.max(1e-12) / 1e6 }
}

/// Closest hit: `t` and the hit triangle's geometric normal, from the BLAS's own copy of the
/// triangle (bit-identical to the mesh's vertices, and in cache after the hit, as it is for a
/// renderer that shades from it).
fn closest(blas: &Blas, r: &Ray) -> Option<(f32, Vec3)> {
    let mut hit = Hit::NONE;
    if !blas.intersect(r, &mut hit, TriangleTest::Watertight) {
        return None;
    }
    let [a, b, c] = blas.triangle(hit.prim as usize)?;
    Some((hit.t, kinema_bvh::triangle_normal(a, b, c)))
}

/// Closest hits of `rays`, in parallel chunks when `threads > 1` (the
/// checksum does not depend on the thread count).
fn trace_all(blas: &Blas, rays: &[Ray], threads: usize) -> Vec<Option<(f32, Vec3)>> {
    if threads <= 1 {
        rays.iter().map(|r| closest(blas, r)).collect()
    } else {
        rays.par_chunks(1024).flat_map_iter(|c| c.iter().map(|r| closest(blas, r))).collect()
    }
}

fn checksum(hits: &[Option<(f32, Vec3)>]) -> Checksum {
    let mut c = Checksum { rays: hits.len() as u64, ..Default::default() };
    for (t, _) in hits.iter().flatten() {
        c.hits += 1;
        c.sum_t += f64::from(*t);
    }
    c
}

fn bench(args: &RaybenchArgs, scene: &Scene) -> anyhow::Result<Report> {
    let (pos, idx) = world_triangles(scene);
    anyhow::ensure!(!idx.is_empty(), "{}: no triangles to trace", scene.name);
    let config = BuildConfig { vertices: args.vertices.vertices, ..BuildConfig::preset(args.builder) };
    let (build_ms, blas) = time_ms(|| Blas::build(&pos, &idx, &config));
    let mut blas = blas.with_context(|| format!("{}: BVH build", scene.name))?;
    let (refit_ms, refit) = time_ms(|| blas.refit(&pos));
    refit.with_context(|| format!("{}: BVH refit", scene.name))?;
    let mut bounds = Aabb::EMPTY;
    for &p in &pos {
        bounds = bounds.grow(p);
    }
    let view = StandardView::new(bounds);
    let primary = view.small_batch();
    let (hits, p_secs) = timed(args.runs, || trace_all(&blas, &primary, args.threads));
    let primary_hits: Vec<sr::PrimaryHit> = hits
        .iter()
        .enumerate()
        .filter_map(|(i, h)| h.map(|(t, normal)| sr::PrimaryHit { ray: i as u32, t, normal }))
        .collect();
    let shadow = sr::shadow_rays(&view, &primary, &primary_hits);
    let occluded = |r: &Ray| blas.occluded(r, TriangleTest::Watertight);
    let (s_sum, s_secs) = timed(args.runs, || {
        let hits = if args.threads <= 1 {
            shadow.iter().filter(|r| occluded(r)).count()
        } else {
            shadow.par_iter().filter(|r| occluded(r)).count()
        };
        Checksum { rays: shadow.len() as u64, hits: hits as u64, sum_t: 0.0 }
    });
    let diffuse = sr::diffuse_rays(&view, &primary, &primary_hits);
    let (d_hits, d_secs) = timed(args.runs, || trace_all(&blas, &diffuse, args.threads));
    Ok(Report {
        file: scene.name.clone(),
        triangles: idx.len(),
        builder: args.builder.to_string(),
        vertices: args.vertices.vertices.to_string(),
        threads: args.threads,
        isa: kinema_bvh::kernel_isa(),
        build_ms,
        sah: blas.sah_cost(),
        nodes: blas.node_count(),
        refit_ms,
        primary: kind(checksum(&hits), p_secs),
        shadow: kind(s_sum, s_secs),
        diffuse: kind(checksum(&d_hits), d_secs),
    })
}

/// Runs `kinema raybench`.
///
/// # Errors
/// When the file cannot be loaded, has no triangles, or the BVH build fails.
pub fn run(args: &RaybenchArgs) -> anyhow::Result<ExitCode> {
    anyhow::ensure!((1..=MAX_THREADS).contains(&args.threads), "--threads must be between 1 and {MAX_THREADS}");
    let scene = load_scene(args.file.as_deref(), args.scene)?;
    let pool = rayon::ThreadPoolBuilder::new().num_threads(args.threads).build()?;
    let report = pool.install(|| bench(args, &scene))?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        let r = &report;
        println!(
            "{}: {} triangles, builder {}, {} vertices, {} thread(s), kernels {}",
            r.file, r.triangles, r.builder, r.vertices, r.threads, r.isa
        );
        println!("build {:.2} ms  refit {:.2} ms  SAH {:.2}  nodes {}", r.build_ms, r.refit_ms, r.sah, r.nodes);
        for (name, k) in [("primary", &r.primary), ("shadow", &r.shadow), ("diffuse", &r.diffuse)] {
            println!(
                "{name:<8} {:>7} rays {:>7} hits  sum_t {:>14.6e}  {:>7.2} Mrays/s",
                k.rays, k.hits, k.sum_t, k.mrays_per_s
            );
        }
    }
    Ok(ExitCode::SUCCESS)
}
