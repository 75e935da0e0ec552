//! Times `Blas::refit` on every kernel path this CPU runs, the paths interleaved round by round
//! (so load on a shared machine hits all alike), and prints each path's median and minimum with
//! the bytes a refit moves and the bandwidth that implies.
//!
//! `cargo run --release -p kinema-bvh --example refit_paths -- MESH.glb [ROUNDS] [--threads N]
//! [--vertices f32|u16]` (for instance `../shared/bench/bunny.glb`).

use clap::Parser;
use kinema_bench_support::{median, time_ms};
use kinema_bvh::{with_kernel_isa, Blas, BuildConfig, KernelIsa, VertexPrecision};

/// `refit_paths [MESH [ROUNDS]]`.
#[derive(Parser, Debug)]
struct Args {
    /// A .glb file (all its triangles).
    mesh: String,
    /// Refits timed per path.
    #[arg(default_value_t = 41)]
    rounds: usize,
    /// Rayon threads (1: every refit serial; more: large meshes refit in parallel).
    #[arg(long, default_value_t = 1)]
    threads: usize,
    /// How the BLAS stores its vertices (`f32`, or `u16`: snapped to a 16-bit grid).
    #[arg(long, default_value = "f32")]
    vertices: VertexPrecision,
}

fn main() {
    let args = Args::parse();
    rayon::ThreadPoolBuilder::new().num_threads(args.threads).build_global().expect("rayon pool");
    let (pos, idx) = kinema_bench_support::glb_triangles(args.mesh.as_ref()).unwrap_or_else(|e| panic!("{e}"));
    let config = BuildConfig { vertices: args.vertices, ..BuildConfig::balanced() };
    let mut blas = Blas::build(&pos, &idx, &config).expect("build");
    // Read: vertices (12 B per index), the index buffer, the packets' old boxes are not read;
    // written: the packets and their boxes; the sweep reads and writes every node.
    let packets = idx.len().div_ceil(4);
    let bytes = idx.len() * 3 * 12 + idx.len() * 12 + packets * (160 + 24) + blas.node_count() * 256 * 2;
    println!(
        "{}: {} triangles, {} nodes, {} thread(s), {} vertices; an f32 refit moves at least {:.1} MB",
        args.mesh,
        idx.len(),
        blas.node_count(),
        args.threads,
        args.vertices,
        bytes as f64 / 1e6
    );
    let paths = KernelIsa::supported();
    let mut times = vec![Vec::new(); paths.len()];
    for _ in 0..args.rounds {
        for (k, &isa) in paths.iter().enumerate() {
            let ms = with_kernel_isa(isa, || time_ms(|| blas.refit(&pos).expect("refit")).0).expect("supported");
            times[k].push(ms);
        }
    }
    println!("| path | median ms | min ms | GB/s at the median |");
    println!("|---|---:|---:|---:|");
    for (isa, t) in paths.iter().zip(&mut times) {
        let mid = median(t);
        let min = t.iter().copied().fold(f64::INFINITY, f64::min);
        println!("| {isa} | {mid:.3} | {min:.3} | {:.1} |", bytes as f64 / mid / 1e6);
    }
}
