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
