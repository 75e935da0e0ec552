//! Kinema's BVH against obvhs 0.4 (CWBVH) and, with `--features embree`, Embree 3 on the
//! shared benchmark meshes and the standard rays of `shared/bench/MANIFEST.md`.
//!
//! ```text
//! cargo bench -p kinema-bvh --bench bvh_peers [--features embree] -- [--runs N] [--threads N] [--all] [MESH...]
//! ```
//! Traversal is single-threaded. `--threads` sets the build threads of every library (default
//! 1). Trace timings interleave the libraries round by round (so load on a shared machine hits
//! all of them alike) and report the median of `--runs` rounds (default 5). `--all` adds
//! sphereflake_d4. Each library traces shadow and diffuse rays made from its own primary hits.

#[path = "bvh_peers/embree.rs"]
#[cfg(feature = "embree")]
mod embree;
#[path = "bvh_peers/obvhs.rs"]
mod obvhs_peer;
#[path = "bvh_peers/util.rs"]
mod util;

use glam::{Affine3A, Vec3};
use kinema_bench_support::standard_rays::Checksum;
use kinema_bench_support::standard_rays::{self as sr, StandardView};
use kinema_bvh::{
    with_kernel_isa, Blas, BuildConfig, Builder, Hit, Instance, KernelIsa, Ray, Tlas, TraversalStats, TriangleTest,
    VertexPrecision,
};
use util::{median, median_of, time_ms, Mesh, Row, Tracer};

/// The label of the balanced tree traced with the Möller-Trumbore test.
const MOLLER: &str = "kinema balanced, Möller-Trumbore";

struct Kinema<'a> {
    blas: Blas,
    mesh: &'a Mesh,
    /// The kernel path every batch runs on.
    isa: KernelIsa,
    /// The triangle test every query uses.
    test: TriangleTest,
}

impl Kinema<'_> {
    fn on_path<R>(&self, f: impl FnOnce() -> R) -> R {
        with_kernel_isa(self.isa, f).expect("a supported kernel path")
    }
}

impl Tracer for Kinema<'_> {
    #[inline]
    fn closest(&self, r: &Ray) -> Option<(f32, Vec3)> {
        let mut h = Hit::NONE;
        self.blas.intersect(r, &mut h, self.test).then(|| (h.t, self.mesh.normal(h.prim as usize)))
    }
    #[inline]
    fn closest_t(&self, r: &Ray) -> Option<f32> {
        let mut h = Hit::NONE;
        self.blas.intersect(r, &mut h, self.test).then_some(h.t)
    }
    #[inline]
    fn occluded(&self, r: &Ray) -> bool {
        self.blas.occluded(r, self.test)
    }
    fn closest_batch(&self, rays: &[Ray]) -> Checksum {
        self.on_path(|| sr::trace_closest(rays, |r| self.closest_t(r)))
    }
    fn occluded_batch(&self, rays: &[Ray]) -> Checksum {
        self.on_path(|| sr::trace_occlusion(rays, |r| self.occluded(r)))
    }
    fn primary_hits(&self, rays: &[Ray]) -> (Checksum, Vec<sr::PrimaryHit>) {
        self.on_path(|| sr::trace_primary(rays, |r| self.closest(r)))
    }
}

fn main() {
    let opts = util::Opts::parse();
    rayon::ThreadPoolBuilder::new().num_threads(opts.threads).build_global().expect("rayon pool");
    println!("# BVH peers: {} rounds, build threads = {}, traversal single-threaded\n", opts.runs, opts.threads);
    for name in &opts.meshes {
        let Some(mesh) = Mesh::load(name) else { continue };
        println!("## {name}: {} triangles\n", mesh.indices.len());
        let mut entries: Vec<(Row, Box<dyn Tracer + '_>)> = kinema(&mesh, &opts);
        entries.push(obvhs_peer::build(&mesh, &opts));
        #[cfg(feature = "embree")]
        entries.extend(embree::build(&mesh, &opts));
        util::trace_interleaved(&mut entries, &mesh, &opts);
        let rows: Vec<Row> = entries.into_iter().map(|e| e.0).collect();
        util::print_rows(&rows);
    }
    tlas_bench(&opts);
}

/// Builds with every preset (build and refit medians, SAH, per-ray counters) on the widest
/// kernel path, and the balanced preset once more on every other path this CPU runs.
fn kinema<'a>(mesh: &'a Mesh, opts: &util::Opts) -> Vec<(Row, Box<dyn Tracer + 'a>)> {
    let best = KernelIsa::best();
    let w = TriangleTest::Watertight;
    let mut runs = vec![
        ("kinema fast (lbvh)", BuildConfig::fast(), best, w),
        ("kinema balanced (binned 32)", BuildConfig::balanced(), best, w),
        ("kinema high (sweep)", BuildConfig::high(), best, w),
        (
            "kinema balanced, u16 vertices",
            BuildConfig { vertices: VertexPrecision::Grid16, ..BuildConfig::balanced() },
            best,
            w,
        ),
        // Embree's default triangle test is Möller-Trumbore (not watertight): this row does
        // the same job; `embree3 MEDIUM robust` is the like of the watertight rows.
        (MOLLER, BuildConfig::balanced(), best, TriangleTest::MollerTrumbore),
    ];
    for isa in KernelIsa::supported().into_iter().rev().filter(|&k| k != best) {
        runs.push(("kinema balanced (binned 32)", BuildConfig::balanced(), isa, w));
    }
    let mut out: Vec<(Row, Box<dyn Tracer + 'a>)> = Vec::new();
    for (label, cfg, isa, test) in runs {
        let cfg = util::env_overrides(cfg);
        let on_path = |f: &mut dyn FnMut()| with_kernel_isa(isa, f).expect("a supported kernel path");
        let mut build = 0.0;
        on_path(&mut || {
            build =
                median_of(opts.runs, || time_ms(|| Blas::build(&mesh.positions, &mesh.indices, &cfg).expect("build")).0)
        });
        let mut blas = Blas::build(&mesh.positions, &mesh.indices, &cfg).expect("build");
        let mut refit = 0.0;
        on_path(&mut || refit = median_of(opts.runs, || time_ms(|| blas.refit(&mesh.positions).expect("refit")).0));
        let mut row = Row::new(&format!("{label} [{isa}]"), build);
        row.sah = Some(blas.sah_cost());
        row.nodes = Some(blas.node_count());
        row.refit_ms = Some(refit);
        let mut st = TraversalStats::default();
        for r in StandardView::of_points(&mesh.positions).small_batch() {
            blas.intersect_counted(&r, &mut Hit::default(), test, &mut st);
        }
        row.per_ray = Some((st.nodes_per_ray(), st.prims_per_ray()));
        out.push((row, Box::new(Kinema { blas, mesh, isa, test })));
    }
    out
}

/// TLAS build times over 1k, 16k and 100k random instances of one BLAS.
fn tlas_bench(opts: &util::Opts) {
    let Some(mesh) = Mesh::load("suzanne") else { return };
    let blases = vec![Blas::build(&mesh.positions, &mesh.indices, &BuildConfig::balanced()).expect("build")];
    println!("\n## TLAS build (instances of suzanne, random rotation, scale 0.5-1.5, translation in 2000^3)\n");
    println!("In place: `Tlas::rebuild` on the last tree, as a world rebuilds; new: `Tlas::build_with`.\n");
    let head = "in place median ms | min ms | new tree median ms | SAH | nodes";
    println!("| instances | binned SAH {head} | LBVH {head} |");
    println!("|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    for n in [1_000u32, 16_000, 100_000] {
        let insts: Vec<Instance> = (0..n)
            .map(|i| {
                let h = |k: u32| sr::pcg_hash(i * 8 + k) as f32 / u32::MAX as f32;
                let q = glam::Quat::from_euler(glam::EulerRot::XYZ, 6.3 * h(0), 6.3 * h(1), 6.3 * h(2));
                let t = Vec3::new(h(3), h(4), h(5)) * 2000.0;
                Instance::new(0, Affine3A::from_scale_rotation_translation(Vec3::splat(0.5 + h(6)), q, t))
            })
            .collect();
        let boxes: Vec<_> = blases.iter().map(Blas::bounds).collect();
        let mut cells = Vec::new();
        for builder in [Tlas::DEFAULT_BUILDER, Builder::Lbvh] {
            let runs = opts.runs.max(9);
            let mut fresh: Vec<f64> =
                (0..runs).map(|_| time_ms(|| Tlas::build_with(&insts, &blases, builder)).0).collect();
            let mut tlas = Tlas::build_with(&insts, &blases, builder);
            let mut again: Vec<f64> = (0..runs).map(|_| time_ms(|| tlas.rebuild(&insts, &boxes, builder)).0).collect();
            let (mid, new) = (median(&mut again), median(&mut fresh));
            let (sah, nodes) = (tlas.sah_cost(), tlas.node_count());
            cells.push(format!("{mid:.3} | {:.3} | {new:.3} | {sah:.2} | {nodes}", again[0]));
        }
        println!("| {n} | {} |", cells.join(" | "));
    }
}
