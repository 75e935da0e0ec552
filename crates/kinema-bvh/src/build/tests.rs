use super::*;
use crate::wide::collapse;
use glam::Vec3;

fn refs_from(points: &[Vec3]) -> Vec<PrimRef> {
    points.iter().enumerate().map(|(i, &p)| PrimRef::new(Aabb::new(p, p + Vec3::splat(0.1)), i as u32)).collect()
}

fn all_builders() -> Vec<BuildConfig> {
    vec![BuildConfig::fast(), BuildConfig::balanced(), BuildConfig::high()]
}

fn check(nodes: &[Node2], refs: &[PrimRef], max_leaf: usize) {
    let mut seen = vec![0u32; refs.len()];
    let mut stack = vec![(0usize, 0usize)];
    while let Some((n, depth)) = stack.pop() {
        assert!(depth < 96, "depth bound");
        let node = &nodes[n];
        if node.is_leaf() {
            assert!(node.count as usize <= max_leaf);
            let r = &refs[node.first as usize..(node.first + node.count) as usize];
            assert_eq!(bounds_of(r), node.bounds);
            for p in r {
                seen[p.id as usize] += 1;
            }
        } else {
            let (l, r) = (&nodes[node.left as usize], &nodes[node.right as usize]);
            assert_eq!(l.bounds.union(r.bounds), node.bounds);
            stack.push((node.left as usize, depth + 1));
            stack.push((node.right as usize, depth + 1));
        }
    }
    assert!(seen.iter().all(|&c| c == 1));
}

#[test]
fn degenerate_inputs_build_valid_trees() {
    let same = vec![Vec3::splat(3.0); 1000];
    let line: Vec<Vec3> = (0..500).map(|i| Vec3::new(i as f32, 0.0, 0.0)).collect();
    let one = vec![Vec3::ONE];
    // Exponentially spaced points: a worst case for SAH depth.
    let expo: Vec<Vec3> = (0..200).map(|i| Vec3::splat(1.2f32.powi(i))).collect();
    for cfg in all_builders() {
        for pts in [&same, &line, &one, &expo] {
            let mut refs = refs_from(pts);
            let nodes = build_binary(&mut refs, &cfg, 1);
            check(&nodes, &refs, cfg.leaf_size());
            let w = collapse(&nodes);
            assert!(!w.nodes.is_empty());
        }
        let mut none: Vec<PrimRef> = Vec::new();
        assert!(build_binary(&mut none, &cfg, 4).is_empty());
    }
}

/// PCG's output hash of a counter (the benchmark rays use the same one), for scattered points.
fn pcg_hash(x: u32) -> u32 {
    let state = x.wrapping_mul(747_796_405).wrapping_add(2_891_336_453);
    let word = ((state >> ((state >> 28) + 4)) ^ state).wrapping_mul(277_803_737);
    (word >> 22) ^ word
}

#[test]
fn parallel_and_serial_binned_agree() {
    let pts: Vec<Vec3> = (0..20_000u32)
        .map(|i| {
            let h = pcg_hash(i);
            Vec3::new((h & 1023) as f32, ((h >> 10) & 1023) as f32, (h >> 20) as f32)
        })
        .collect();
    let mut a = refs_from(&pts);
    let mut b = a.clone();
    let par = BuildConfig { parallel_threshold: 1024, ..BuildConfig::balanced() };
    let ser = BuildConfig { parallel_threshold: 0, ..BuildConfig::balanced() };
    let na = build_binary(&mut a, &par, 4);
    let nb = build_binary(&mut b, &ser, 4);
    check(&na, &a, 8);
    assert_eq!(a, b, "same order");
    assert_eq!(na.len(), nb.len());
}

/// The wide binned build against the binary binned build collapsed: the same SAH cost (the
/// same splits, so the same node boxes up to the order of slots) and the same node count,
/// each tree valid over its own reference order.
fn wide_matches_collapsed(refs: &[PrimRef], par: usize) {
    let cfg = BuildConfig { max_leaf_size: 1, traversal_cost: 1.0, intersection_cost: 1.0, ..BuildConfig::balanced() };
    let cfg = BuildConfig { builder: Builder::BinnedSah { bins: 16 }, parallel_threshold: par, ..cfg };
    let (mut a, mut b) = (refs.to_vec(), refs.to_vec());
    let collapsed = collapse(&build_binary(&mut a, &cfg, 1));
    let mut wide = crate::wide::Wide::default();
    wide_sah::build(&mut b, 16, &Ctx::new(&cfg, 1), &mut wide);
    let boxes = |r: &[PrimRef]| r.iter().map(PrimRef::bounds).collect::<Vec<_>>();
    crate::quality::validate_wide(&collapsed, &boxes(&a), &[]).unwrap();
    crate::quality::validate_wide(&wide, &boxes(&b), &[]).unwrap();
    let (sa, sb) = (crate::quality::sah(&collapsed, 1.0, 1.0), crate::quality::sah(&wide, 1.0, 1.0));
    assert!((sa - sb).abs() <= 1e-5 * sa.abs().max(1.0), "SAH {sa} collapsed, {sb} wide");
    assert_eq!(collapsed.nodes.len(), wide.nodes.len());
    assert_eq!(wide.levels.last().map(|&l| l as usize), Some(wide.nodes.len()));
    let mut ids: Vec<u32> = b.iter().map(|r| r.id).collect();
    ids.sort_unstable();
    assert!(ids.iter().enumerate().all(|(i, &id)| i as u32 == id), "a permutation");
}

#[test]
fn wide_binned_build_has_the_collapsed_binary_builds_cost() {
    let scattered = |n: u32, size: f32| -> Vec<PrimRef> {
        (0..n)
            .map(|i| {
                let (h, g) = (pcg_hash(i), pcg_hash(i + 1_000_000));
                let p = Vec3::new((h & 1023) as f32, ((h >> 10) & 1023) as f32, (h >> 20) as f32);
                let e = Vec3::splat(size * (1.0 + (g & 255) as f32 / 64.0));
                PrimRef::new(Aabb::new(p, p + e), i)
            })
            .collect()
    };
    for (n, size) in [(1, 1.0), (2, 1.0), (8, 1.0), (9, 1.0), (100, 3.0), (5000, 0.5), (20_000, 2.0)] {
        for par in [0, 1024] {
            wide_matches_collapsed(&scattered(n, size), par);
        }
    }
    let same = vec![Vec3::splat(3.0); 1000];
    let line: Vec<Vec3> = (0..500).map(|i| Vec3::new(i as f32, 0.0, 0.0)).collect();
    let expo: Vec<Vec3> = (0..200).map(|i| Vec3::splat(1.2f32.powi(i))).collect();
    for pts in [&same, &line, &expo] {
        wide_matches_collapsed(&refs_from(pts), 0);
    }
}

#[test]
fn wide_binned_build_does_not_depend_on_threads() {
    let refs: Vec<PrimRef> = (0..30_000u32)
        .map(|i| {
            let h = pcg_hash(i);
            let p = Vec3::new((h & 1023) as f32, ((h >> 10) & 1023) as f32, (h >> 20) as f32);
            PrimRef::new(Aabb::new(p, p + Vec3::ONE), i)
        })
        .collect();
    let cfg = BuildConfig { max_leaf_size: 1, parallel_threshold: 1024, ..BuildConfig::balanced() };
    let build = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let (mut r, mut w) = (refs.clone(), crate::wide::Wide::default());
            wide_sah::build(&mut r, 16, &Ctx::new(&cfg, 1), &mut w);
            (r, w.nodes, w.levels)
        })
    };
    assert!(build(1) == build(3), "one thread and three build the same tree");
}
