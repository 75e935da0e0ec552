//! Times single-ray traversal of the standard rays (../shared/bench/MANIFEST.md: the small
//! batch of primary rays, one shadow and one diffuse ray per primary hit) on every kernel path
//! this CPU runs, the paths interleaved round by round (so load on a shared machine hits all
//! alike), and prints each path's median and best Mrays/s (and, once, the primary rays' hits
//! and sum of `t`: every path returns the same, `tests/kernel_paths.rs`).
//!
//! `cargo run --release -p kinema-bvh --example trace_paths -- MESH.glb [ROUNDS]` (for instance
//! `../shared/bench/bunny.glb`). One thread; the BLAS is built with `BuildConfig::balanced()`.

use clap::Parser;
use kinema_bench_support::standard_rays::{self as sr, StandardView};
use kinema_bench_support::{median, time_ms};
use kinema_bvh::{triangle_normal, with_kernel_isa, Blas, BuildConfig, Hit, KernelIsa, Ray, TriangleTest};

/// `trace_paths MESH [ROUNDS]`.
#[derive(Parser, Debug)]
struct Args {
    /// A .glb file (all its triangles).
    mesh: String,
    /// Rounds per path (each traces all three batches once).
    #[arg(default_value_t = 15)]
    rounds: usize,
}

/// The three batches' seconds on one path.
fn time_batches(blas: &Blas, batches: &[Vec<Ray>; 3]) -> [f64; 3] {
    let closest = |rays: &[Ray]| {
        time_ms(|| {
            sr::trace_closest(rays, |r| {
                let mut hit = Hit::default();
                blas.intersect(r, &mut hit, TriangleTest::Watertight).then_some(hit.t)
            })
        })
    };
    let (p, _) = closest(&batches[0]);
    let (s, _) = time_ms(|| sr::trace_occlusion(&batches[1], |r| blas.occluded(r, TriangleTest::Watertight)));
    let (d, _) = closest(&batches[2]);
    [p, s, d]
}

fn main() {
    let args = Args::parse();
    let (pos, idx) = kinema_bench_support::glb_triangles(args.mesh.as_ref()).unwrap_or_else(|e| panic!("{e}"));
    let blas = Blas::build(&pos, &idx, &BuildConfig::balanced()).expect("build");
    let view = StandardView::of_points(&pos);
    let primary = view.small_batch();
    let (sum, hits) = sr::trace_primary(&primary, |r| {
        let mut hit = Hit::default();
        blas.intersect(r, &mut hit, TriangleTest::Watertight).then(|| {
            let [a, b, c] = idx[hit.prim as usize].map(|i| pos[i as usize]);
            (hit.t, triangle_normal(a, b, c))
        })
    });
    let batches = [primary.clone(), sr::shadow_rays(&view, &primary, &hits), sr::diffuse_rays(&view, &primary, &hits)];
    println!(
        "{}: {} triangles, {} nodes; {} primary rays ({} hits, sum of t {:.6e}), {} shadow, {} diffuse",
        args.mesh,
        idx.len(),
        blas.node_count(),
        sum.rays,
        sum.hits,
        sum.sum_t,
        batches[1].len(),
        batches[2].len()
    );
    let paths = KernelIsa::supported();
    let mut ms = vec![[Vec::new(), Vec::new(), Vec::new()]; paths.len()];
    for _ in 0..args.rounds {
        for (k, &isa) in paths.iter().enumerate() {
            let t = with_kernel_isa(isa, || time_batches(&blas, &batches)).expect("supported");
            for (kind, v) in t.into_iter().enumerate() {
                ms[k][kind].push(v);
            }
        }
    }
    println!("| path | primary Mrays/s median (best) | shadow | diffuse |");
    println!("|---|---:|---:|---:|");
    for (isa, m) in paths.iter().zip(&mut ms) {
        let cell = |kind: usize, m: &mut [Vec<f64>; 3]| {
            let n = batches[kind].len() as f64 / 1e3;
            let best = m[kind].iter().copied().fold(f64::INFINITY, f64::min);
            format!("{:.2} ({:.2})", n / median(&mut m[kind]), n / best)
        };
        println!("| {isa} | {} | {} | {} |", cell(0, m), cell(1, m), cell(2, m));
    }
}
