//! Rays aimed at shared mesh edges: the test the watertight ray/triangle intersection passes
//! by construction and a non-watertight one can fail ("slipping through" between the two
//! triangles of an edge).

use glam::Vec3;
use kinema_trace::sampling::mix64;
use kinema_trace::{Animator, Ray, TriangleTest, World};
use std::collections::HashMap;

/// Edge rays cast and how many passed between both triangles, per test.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EdgeStats {
    /// Rays aimed at a point of a shared, non-silhouette edge.
    pub rays: u64,
    /// Rays that hit neither triangle with the watertight test.
    pub slipped_watertight: u64,
    /// Rays that hit neither triangle with Möller–Trumbore.
    pub slipped_moller: u64,
}

impl EdgeStats {
    /// Adds another frame's counts.
    pub fn add(&mut self, o: &EdgeStats) {
        self.rays += o.rays;
        self.slipped_watertight += o.slipped_watertight;
        self.slipped_moller += o.slipped_moller;
    }
}

/// World-space triangles of every mesh instance of `animator`'s pose as placed in `world`,
/// per primitive (edges are shared only inside one primitive's index space).
fn world_primitives<'a>(animator: &'a Animator, world: &World) -> Vec<(Vec<Vec3>, &'a [[u32; 3]])> {
    let mut out = Vec::new();
    for (i, inst) in animator.plan().instances.iter().enumerate() {
        let (Some(mesh), Some(placed)) = (animator.scene().meshes.get(inst.mesh), world.instances().get(i)) else {
            continue;
        };
        let deformed = animator.deformed().meshes.get(i).and_then(Option::as_ref);
        for (k, prim) in mesh.primitives.iter().enumerate() {
            let posed = deformed.and_then(|d| d.primitives.get(k)).map(|p| &p.positions);
            let src = posed.filter(|p| p.len() == prim.positions.len()).unwrap_or(&prim.positions);
            let world = src.iter().map(|&p| placed.world_from_object.transform_point3(p)).collect();
            out.push((world, prim.indices.as_slice()));
        }
    }
    out
}

/// Shared edges `(a, b, opposite of the first triangle, opposite of the second)` of `indices`
/// over `positions`. Vertices at bit-identical positions count as one (meshes often split
/// vertices along seams or for flat shading; the two triangles still share the edge).
fn shared_edges(positions: &[Vec3], indices: &[[u32; 3]]) -> Vec<[u32; 4]> {
    let mut first: HashMap<[u32; 3], u32> = HashMap::new();
    let weld: Vec<u32> = (0..positions.len() as u32)
        .map(|i| *first.entry(positions[i as usize].to_array().map(f32::to_bits)).or_insert(i))
        .collect();
    let mut map: HashMap<(u32, u32), (u32, Option<u32>, u8)> = HashMap::new();
    for t in indices {
        let t = t.map(|i| weld[i as usize]);
        for e in 0..3 {
            let (a, b, c) = (t[e], t[(e + 1) % 3], t[(e + 2) % 3]);
            if a == b {
                continue;
            }
            let entry = map.entry((a.min(b), a.max(b))).or_insert((c, None, 0));
            if entry.2 == 1 {
                entry.1 = Some(c);
            }
            entry.2 = entry.2.saturating_add(1);
        }
    }
    let mut edges: Vec<[u32; 4]> =
        map.into_iter().filter(|(_, v)| v.2 == 2).filter_map(|((a, b), v)| Some([a, b, v.0, v.1?])).collect();
    edges.sort_unstable();
    edges
}

/// Casts up to `budget` rays from `eye` at points of shared edges of the posed meshes and
/// counts the rays that pass between both triangles with each test. Edges seen edge-on or on
/// the silhouette (both triangles on one side, as seen from `eye`) are skipped: only there may
/// a ray honestly miss both.
#[must_use]
pub fn edge_rays(animator: &Animator, world: &World, eye: Vec3, budget: usize, salt: u64) -> EdgeStats {
    let prims = world_primitives(animator, world);
    let all: Vec<(usize, [u32; 4])> = prims
        .iter()
        .enumerate()
        .flat_map(|(p, (v, idx))| shared_edges(v, idx).into_iter().map(move |e| (p, e)))
        .collect();
    let stride = all.len().div_ceil(budget.max(1)).max(1);
    let mut s = EdgeStats::default();
    for (n, &(p, [a, b, c, d])) in all.iter().step_by(stride).enumerate() {
        let v = &prims[p].0;
        let [pa, pb, pc, pd] = [a, b, c, d].map(|i| v[i as usize]);
        let side = (pa - eye).cross(pb - eye);
        if side.dot(pc - eye) * side.dot(pd - eye) >= 0.0 {
            continue;
        }
        let f = 0.15 + 0.7 * (mix64(salt ^ n as u64) >> 40) as f32 / (1u64 << 24) as f32;
        let ray = Ray::new(eye, pa + (pb - pa) * f - eye);
        let hits = |test| hits_triangle(&ray, [pa, pb, pc], test) || hits_triangle(&ray, [pb, pa, pd], test);
        s.rays += 1;
        s.slipped_watertight += u64::from(!hits(TriangleTest::Watertight));
        s.slipped_moller += u64::from(!hits(TriangleTest::MollerTrumbore));
    }
    s
}

fn hits_triangle(ray: &Ray, v: [Vec3; 3], test: TriangleTest) -> bool {
    kinema_bvh::intersect_triangle(ray, v, test).is_some()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_quad_has_one_shared_edge_even_with_split_vertices() {
        let v = [Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::ONE];
        assert_eq!(shared_edges(&v, &[[0, 1, 2], [2, 1, 3]]), vec![[1, 2, 0, 3]]);
        let split = [Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Y, Vec3::X, Vec3::ONE];
        assert_eq!(shared_edges(&split, &[[0, 1, 2], [3, 4, 5]]), vec![[1, 2, 0, 5]]);
    }
}
