//! Times `Blas::refit` on every kernel path this CPU runs, the paths interleaved round by round
//! (so load on a shared machine hits all alike), and prints each path's median and minimum with
//! the bytes a refit moves and the bandwidth that implies.
//!
//! `cargo run --release -p kinema-bvh --example refit_paths -- MESH.glb [ROUNDS] [--threads N]`
//! (for instance `../shared/bench/bunny.glb`).

use clap::Parser;
use glam::Vec3;
use kinema_bench_support::{median, time_ms};
use kinema_bvh::{with_kernel_isa, Blas, BuildConfig, KernelIsa};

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
}

fn load(mesh: &str) -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let bytes = std::fs::read(mesh).unwrap_or_else(|e| panic!("{mesh}: {e}"));
    let g = gltf::Gltf::from_slice(&bytes).expect("a .glb file");
    let blob = g.blob.as_deref().expect("a BIN chunk");
    let (mut pos, mut idx) = (Vec::new(), Vec::new());
    for prim in g.meshes().flat_map(|m| m.primitives().collect::<Vec<_>>()) {
        let reader = prim.reader(|_| Some(blob));
        let base = pos.len() as u32;
        pos.extend(reader.read_positions().expect("POSITION").map(Vec3::from));
        let n = pos.len() as u32 - base;
        let flat: Vec<u32> = reader.read_indices().map_or_else(|| (0..n).collect(), |i| i.into_u32().collect());
        idx.extend(flat.chunks_exact(3).map(|t| [base + t[0], base + t[1], base + t[2]]));
    }
    (pos, idx)
}

fn main() {
    let args = Args::parse();
    rayon::ThreadPoolBuilder::new().num_threads(args.threads).build_global().expect("rayon pool");
    let (pos, idx) = load(&args.mesh);
    let mut blas = Blas::build(&pos, &idx, &BuildConfig::balanced()).expect("build");
    // Read: vertices (12 B per index), the index buffer, the packets' old boxes are not read;
    // written: the packets and their boxes; the sweep reads and writes every node.
    let packets = idx.len().div_ceil(4);
    let bytes = idx.len() * 3 * 12 + idx.len() * 12 + packets * (160 + 24) + blas.node_count() * 256 * 2;
    println!(
        "{}: {} triangles, {} nodes, {} thread(s); a refit moves at least {:.1} MB",
        args.mesh,
        idx.len(),
        blas.node_count(),
        args.threads,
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
