//! A lossy speed knob: skinning with each vertex's top-k influences only.
//!
//! Linear blend skinning costs one weighted matrix add per influence, and a zero weight is
//! skipped ([`crate::deform`]), so keeping fewer influences per vertex makes skinning cheaper
//! and the skinned shape less exact. `kinema bench --trade` measures both.

use kinema_scene::{Primitive, Scene};

/// Keeps, for every vertex of every skinned primitive in `scene`, its `k` largest influences
/// (`k` clamped to 1..=4; ties keep the earlier), renormalised to sum 1, in the first
/// JOINTS/WEIGHTS set; further sets are dropped. A vertex with at most `k` influences is left
/// bit for bit as it was; one whose weights are all 0 too. Returns the number of vertices
/// changed.
pub fn limit_influences(scene: &mut Scene, k: usize) -> usize {
    let k = k.clamp(1, 4);
    scene.meshes.iter_mut().flat_map(|m| m.primitives.iter_mut()).map(|p| limit_primitive(p, k)).sum()
}

fn limit_primitive(p: &mut Primitive, k: usize) -> usize {
    let n = p.joints.len();
    if n == 0 || p.weights.len() != n || p.extra_influences.iter().any(|s| s.joints.len() != n || s.weights.len() != n)
    {
        return 0;
    }
    let mut changed = 0;
    let mut all: Vec<(u16, f32)> = Vec::with_capacity(4 * (1 + p.extra_influences.len()));
    for v in 0..n {
        all.clear();
        for (j, w) in p.influence_sets() {
            all.extend(j[v].iter().zip(&w[v]).filter(|(_, &w)| w > 0.0).map(|(&j, &w)| (j, w)));
        }
        if all.len() <= k && p.extra_influences.is_empty() {
            continue;
        }
        // Stable: equal weights keep their order.
        all.sort_by(|a, b| b.1.total_cmp(&a.1));
        all.truncate(k);
        let sum: f32 = all.iter().map(|x| x.1).sum();
        let (mut joints, mut weights) = ([0u16; 4], [0.0f32; 4]);
        for (slot, &(j, w)) in all.iter().enumerate() {
            joints[slot] = j;
            weights[slot] = if sum > 0.0 { w / sum } else { 0.0 };
        }
        p.joints[v] = joints;
        p.weights[v] = weights;
        changed += 1;
    }
    p.extra_influences.clear();
    changed
}

#[cfg(test)]
mod tests {
    use super::*;
    use kinema_scene::{Influences, Mesh};
    use proptest::prelude::*;

    fn scene_of(p: Primitive) -> Scene {
        Scene { meshes: vec![Mesh { name: None, primitives: vec![p], weights: Vec::new() }], ..Default::default() }
    }

    proptest! {
        #[test]
        fn kept_weights_are_the_largest_and_sum_to_one(
            w in proptest::collection::vec(proptest::array::uniform8(0.0f32..1.0), 1..20),
            k in 1usize..5,
        ) {
            let joints: Vec<[u16; 4]> = (0..w.len()).map(|_| [0, 1, 2, 3]).collect();
            let extra: Vec<[u16; 4]> = (0..w.len()).map(|_| [4, 5, 6, 7]).collect();
            let first: Vec<[f32; 4]> = w.iter().map(|x| [x[0], x[1], x[2], x[3]]).collect();
            let second: Vec<[f32; 4]> = w.iter().map(|x| [x[4], x[5], x[6], x[7]]).collect();
            let p = Primitive {
                joints,
                weights: first,
                extra_influences: vec![Influences { joints: extra, weights: second }],
                ..Default::default()
            };
            let mut s = scene_of(p);
            limit_influences(&mut s, k);
            let p = &s.meshes[0].primitives[0];
            prop_assert!(p.extra_influences.is_empty());
            for (v, all) in w.iter().enumerate() {
                let kept: Vec<(u16, f32)> = p.joints[v].iter().copied().zip(p.weights[v]).filter(|x| x.1 > 0.0).collect();
                let nonzero = all.iter().filter(|&&x| x > 0.0).count();
                prop_assert_eq!(kept.len(), nonzero.min(k));
                if kept.is_empty() { continue; }
                let sum: f32 = kept.iter().map(|x| x.1).sum();
                prop_assert!((sum - 1.0).abs() < 1e-5, "{}", sum);
                // Every dropped weight is at most the smallest kept one (in the original scale).
                let smallest = kept.iter().map(|&(j, _)| all[j as usize]).fold(f32::INFINITY, f32::min);
                for (j, &x) in all.iter().enumerate() {
                    if !kept.iter().any(|&(kj, _)| kj as usize == j) {
                        prop_assert!(x <= smallest, "dropped {} over kept {}", x, smallest);
                    }
                }
            }
        }
    }

    #[test]
    fn vertices_within_the_limit_keep_their_bits() {
        let p = Primitive { joints: vec![[3, 1, 0, 0]], weights: vec![[0.7, 0.3, 0.0, 0.0]], ..Default::default() };
        let mut s = scene_of(p);
        assert_eq!(limit_influences(&mut s, 2), 0);
        assert_eq!(s.meshes[0].primitives[0].weights[0], [0.7, 0.3, 0.0, 0.0]);
        assert_eq!(limit_influences(&mut s, 1), 1);
        assert_eq!(
            (s.meshes[0].primitives[0].joints[0], s.meshes[0].primitives[0].weights[0]),
            ([3, 0, 0, 0], [1.0, 0.0, 0.0, 0.0])
        );
    }
}
