//! Triangle meshes made in code: box, icosphere, torus and a skinnable tube.

use crate::import::compute_normals;
use crate::model::Primitive;
use glam::{Vec2, Vec3};
use std::f32::consts::{PI, TAU};

fn primitive(positions: Vec<Vec3>, uvs: Vec<Vec2>, indices: Vec<[u32; 3]>) -> Primitive {
    let normals = compute_normals(&positions, &indices);
    Primitive { positions, normals, uvs, indices, ..Default::default() }
}

/// An axis-aligned box centred on the origin with the given half extents;
/// 24 vertices (flat-shaded faces), 12 triangles, counter-clockwise outside.
#[must_use]
pub fn box_mesh(half: Vec3) -> Primitive {
    let mut positions = Vec::new();
    let mut uvs = Vec::new();
    let mut indices = Vec::new();
    for axis in 0..3 {
        for sign in [1.0f32, -1.0] {
            let n = Vec3::from_array(std::array::from_fn(|i| if i == axis { sign } else { 0.0 }));
            let u = Vec3::from_array(std::array::from_fn(|i| if i == (axis + 1) % 3 { 1.0 } else { 0.0 }));
            let v = n.cross(u);
            let base = positions.len() as u32;
            for (a, b) in [(-1.0f32, -1.0f32), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                positions.push((n + u * a + v * b) * half);
                uvs.push(Vec2::new(a * 0.5 + 0.5, b * 0.5 + 0.5));
            }
            indices.push([base, base + 1, base + 2]);
            indices.push([base, base + 2, base + 3]);
        }
    }
    primitive(positions, uvs, indices)
}

/// A geodesic sphere: an icosahedron subdivided `level` times (20 * 4^level
/// triangles), radius `radius`, with shared vertices (closed and watertight).
#[must_use]
pub fn icosphere(radius: f32, level: u32) -> Primitive {
    let t = (1.0 + 5f32.sqrt()) / 2.0;
    let mut positions: Vec<Vec3> = [
        (-1.0, t, 0.0),
        (1.0, t, 0.0),
        (-1.0, -t, 0.0),
        (1.0, -t, 0.0),
        (0.0, -1.0, t),
        (0.0, 1.0, t),
        (0.0, -1.0, -t),
        (0.0, 1.0, -t),
        (t, 0.0, -1.0),
        (t, 0.0, 1.0),
        (-t, 0.0, -1.0),
        (-t, 0.0, 1.0),
    ]
    .iter()
    .map(|&(x, y, z)| Vec3::new(x, y, z).normalize())
    .collect();
    let mut tris: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..level.min(7) {
        let mut mid = std::collections::HashMap::new();
        let mut midpoint = |a: u32, b: u32, positions: &mut Vec<Vec3>| -> u32 {
            *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
                positions.push(((positions[a as usize] + positions[b as usize]) * 0.5).normalize());
                positions.len() as u32 - 1
            })
        };
        let mut next = Vec::with_capacity(tris.len() * 4);
        for [a, b, c] in tris {
            let ab = midpoint(a, b, &mut positions);
            let bc = midpoint(b, c, &mut positions);
            let ca = midpoint(c, a, &mut positions);
            next.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        tris = next;
    }
    let uvs = positions.iter().map(|p| Vec2::new(0.5 + p.z.atan2(p.x) / TAU, 0.5 - p.y.asin() / PI)).collect();
    let positions = positions.into_iter().map(|p| p * radius).collect();
    primitive(positions, uvs, tris)
}

/// A torus in the XZ plane: ring radius `major`, tube radius `minor`.
#[must_use]
pub fn torus(major: f32, minor: f32, rings: u32, sides: u32) -> Primitive {
    let (rings, sides) = (rings.max(3), sides.max(3));
    let mut positions = Vec::new();
    let mut uvs = Vec::new();
    for i in 0..rings {
        let a = i as f32 / rings as f32 * TAU;
        for j in 0..sides {
            let b = j as f32 / sides as f32 * TAU;
            let r = major + minor * b.cos();
            positions.push(Vec3::new(r * a.cos(), minor * b.sin(), r * a.sin()));
            uvs.push(Vec2::new(i as f32 / rings as f32, j as f32 / sides as f32));
        }
    }
    let idx = |i: u32, j: u32| (i % rings) * sides + (j % sides);
    let mut indices = Vec::new();
    for i in 0..rings {
        for j in 0..sides {
            indices.push([idx(i, j), idx(i, j + 1), idx(i + 1, j + 1)]);
            indices.push([idx(i, j), idx(i + 1, j + 1), idx(i + 1, j)]);
        }
    }
    primitive(positions, uvs, indices)
}

/// A closed tube along +Y from 0 to `height`, radius tapering linearly from
/// `radius` to `radius * tip`, with `segments` rings of `sides` vertices and
/// a cap at each end. Skin data is left empty; see
/// [`super::default_scene`] for weights along a joint chain.
#[must_use]
pub fn tube(height: f32, radius: f32, tip: f32, segments: u32, sides: u32) -> Primitive {
    let (segments, sides) = (segments.max(1), sides.max(3));
    let mut positions = Vec::new();
    let mut uvs = Vec::new();
    for s in 0..=segments {
        let f = s as f32 / segments as f32;
        let r = radius * (1.0 + (tip - 1.0) * f);
        for k in 0..sides {
            let a = k as f32 / sides as f32 * TAU;
            positions.push(Vec3::new(r * a.cos(), height * f, r * a.sin()));
            uvs.push(Vec2::new(k as f32 / sides as f32, f));
        }
    }
    let ring = |s: u32, k: u32| s * sides + (k % sides);
    let mut indices = Vec::new();
    for s in 0..segments {
        for k in 0..sides {
            indices.push([ring(s, k), ring(s + 1, k + 1), ring(s, k + 1)]);
            indices.push([ring(s, k), ring(s + 1, k), ring(s + 1, k + 1)]);
        }
    }
    let bottom = positions.len() as u32;
    positions.push(Vec3::ZERO);
    uvs.push(Vec2::ZERO);
    let top = positions.len() as u32;
    positions.push(Vec3::new(0.0, height, 0.0));
    uvs.push(Vec2::ONE);
    for k in 0..sides {
        indices.push([bottom, ring(0, k), ring(0, k + 1)]);
        indices.push([top, ring(segments, k + 1), ring(segments, k)]);
    }
    primitive(positions, uvs, indices)
}
