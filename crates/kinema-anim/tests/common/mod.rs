//! An independent, straightforward f64 reference for poses and skinning:
//! linear scans for keys, hand-written quaternion and matrix maths, and
//! recursion up the hierarchy. It shares nothing with the crate but the
//! scene model.
#![allow(dead_code)]

use kinema_scene::{Interpolation, Keyframes, LocalTransform, Sampler, Scene};
use std::path::PathBuf;

/// The repository's test-data helpers (tests/data, the optional ../shared).
#[path = "../../../../tests/support/data.rs"]
mod data;
#[allow(unused_imports)]
pub use data::shared_bench;

/// Column-major 4x4.
pub type M4 = [f64; 16];

/// An animated sample of the repository's tests/data/gltf.
pub fn asset(rel: &str) -> PathBuf {
    data::gltf_sample(rel)
}

pub fn load(rel: &str) -> Scene {
    kinema_scene::import_file(&asset(rel), &kinema_scene::ImportOptions::default()).expect("test sample imports")
}

pub fn mul(a: &M4, b: &M4) -> M4 {
    let mut r = [0.0; 16];
    for c in 0..4 {
        for row in 0..4 {
            r[c * 4 + row] = (0..4).map(|k| a[k * 4 + row] * b[c * 4 + k]).sum();
        }
    }
    r
}

pub fn identity() -> M4 {
    let mut m = [0.0; 16];
    m[0] = 1.0;
    m[5] = 1.0;
    m[10] = 1.0;
    m[15] = 1.0;
    m
}

/// T * R * S from translation, unit quaternion (x, y, z, w) and scale.
pub fn trs(t: [f64; 3], q: [f64; 4], s: [f64; 3]) -> M4 {
    let [x, y, z, w] = q;
    let r = [
        1.0 - 2.0 * (y * y + z * z),
        2.0 * (x * y + z * w),
        2.0 * (x * z - y * w),
        2.0 * (x * y - z * w),
        1.0 - 2.0 * (x * x + z * z),
        2.0 * (y * z + x * w),
        2.0 * (x * z + y * w),
        2.0 * (y * z - x * w),
        1.0 - 2.0 * (x * x + y * y),
    ];
    let mut m = identity();
    for c in 0..3 {
        for row in 0..3 {
            m[c * 4 + row] = r[c * 3 + row] * s[c];
        }
    }
    m[12] = t[0];
    m[13] = t[1];
    m[14] = t[2];
    m
}

pub fn point(m: &M4, p: [f64; 3]) -> [f64; 3] {
    let mut r = [0.0; 3];
    for (row, v) in r.iter_mut().enumerate() {
        *v = m[row] * p[0] + m[4 + row] * p[1] + m[8 + row] * p[2] + m[12 + row];
    }
    r
}

fn f64s<const N: usize>(v: [f32; N]) -> [f64; N] {
    v.map(f64::from)
}

/// The raw key values of a sampler as f64 rows (one row per output element).
fn rows(s: &Sampler) -> (usize, Vec<Vec<f64>>) {
    match &s.values {
        Keyframes::Translation(v) | Keyframes::Scale(v) => (3, v.iter().map(|x| f64s(x.to_array()).to_vec()).collect()),
        Keyframes::Rotation(v) => (4, v.iter().map(|x| f64s(x.to_array()).to_vec()).collect()),
        Keyframes::Weights { count, values } => {
            (*count, values.chunks(*count).map(|c| c.iter().map(|&x| f64::from(x)).collect()).collect())
        }
    }
}

/// Samples a sampler at `t` by a linear scan over the keys.
pub fn sample(s: &Sampler, t: f64) -> Vec<f64> {
    let (_, rows) = rows(s);
    let times: Vec<f64> = s.times.iter().map(|&x| f64::from(x)).collect();
    let cubic = s.interpolation == Interpolation::CubicSpline;
    let value = |k: usize| if cubic { rows[3 * k + 1].clone() } else { rows[k].clone() };
    let n = times.len();
    if t <= times[0] {
        return value(0);
    }
    if t >= times[n - 1] {
        return value(n - 1);
    }
    let mut k = 0;
    while !(times[k] <= t && t < times[k + 1]) {
        k += 1;
    }
    let dt = times[k + 1] - times[k];
    let u = (t - times[k]) / dt;
    let rot = matches!(s.values, Keyframes::Rotation(_));
    match s.interpolation {
        Interpolation::Step => value(k),
        Interpolation::Linear if rot => slerp(&value(k), &value(k + 1), u),
        Interpolation::Linear => value(k).iter().zip(value(k + 1)).map(|(a, b)| a + (b - a) * u).collect(),
        Interpolation::CubicSpline => {
            let (u2, u3) = (u * u, u * u * u);
            // Per key: in-tangent, value, out-tangent.
            let (v0, b0) = (&rows[3 * k + 1], &rows[3 * k + 2]);
            let (a1, v1) = (&rows[3 * k + 3], &rows[3 * k + 4]);
            let mut r: Vec<f64> = (0..v0.len())
                .map(|i| {
                    (2.0 * u3 - 3.0 * u2 + 1.0) * v0[i]
                        + (u3 - 2.0 * u2 + u) * dt * b0[i]
                        + (-2.0 * u3 + 3.0 * u2) * v1[i]
                        + (u3 - u2) * dt * a1[i]
                })
                .collect();
            if rot {
                let len = r.iter().map(|x| x * x).sum::<f64>().sqrt();
                r.iter_mut().for_each(|x| *x /= len);
            }
            r
        }
    }
}

fn slerp(a: &[f64], b: &[f64], u: f64) -> Vec<f64> {
    let mut d: f64 = a.iter().zip(b).map(|(x, y)| x * y).sum();
    let mut b = b.to_vec();
    if d < 0.0 {
        d = -d;
        b.iter_mut().for_each(|x| *x = -*x);
    }
    let (wa, wb) = if d > 1.0 - 1e-12 {
        (1.0 - u, u)
    } else {
        let th = d.acos();
        (((1.0 - u) * th).sin() / th.sin(), (u * th).sin() / th.sin())
    };
    let r: Vec<f64> = a.iter().zip(&b).map(|(x, y)| x * wa + y * wb).collect();
    let len = r.iter().map(|x| x * x).sum::<f64>().sqrt();
    r.into_iter().map(|x| x / len).collect()
}

/// Local matrices of every node at `t` with the given clips applied.
pub fn locals(scene: &Scene, clips: &[usize], t: f64) -> Vec<M4> {
    scene
        .nodes
        .iter()
        .enumerate()
        .map(|(i, node)| {
            let (mut tr, mut q, mut s, matrix) = match node.local {
                LocalTransform::Trs(x) => {
                    (f64s(x.translation.to_array()), f64s(x.rotation.to_array()), f64s(x.scale.to_array()), None)
                }
                LocalTransform::Matrix(m) => {
                    ([0.0; 3], [0.0, 0.0, 0.0, 1.0], [1.0; 3], Some(m.to_cols_array().map(f64::from)))
                }
            };
            let mut animated = false;
            for &c in clips {
                for ch in scene.clips[c].channels.iter().filter(|ch| ch.node == i) {
                    let v = sample(&ch.sampler, t);
                    match ch.sampler.values {
                        Keyframes::Translation(_) => tr = [v[0], v[1], v[2]],
                        Keyframes::Rotation(_) => q = [v[0], v[1], v[2], v[3]],
                        Keyframes::Scale(_) => s = [v[0], v[1], v[2]],
                        Keyframes::Weights { .. } => continue,
                    }
                    animated = true;
                }
            }
            match matrix {
                Some(m) if !animated => m,
                _ => trs(tr, q, s),
            }
        })
        .collect()
}

/// World matrix of node `i` by recursion to the root.
pub fn world(scene: &Scene, locals: &[M4], i: usize) -> M4 {
    match scene.nodes[i].parent {
        Some(p) => mul(&world(scene, locals, p), &locals[i]),
        None => locals[i],
    }
}

/// The f64 joint matrices (world of joint x inverse bind) of the skinned
/// instance on `node` at `t`, and its mesh.
fn joint_matrices<'s>(scene: &'s Scene, node: usize, clips: &[usize], t: f64) -> (Vec<M4>, &'s kinema_scene::Mesh) {
    let locals = locals(scene, clips, t);
    let n = &scene.nodes[node];
    let skin = &scene.skins[n.skin.expect("skinned node")];
    let joints = skin
        .joints
        .iter()
        .zip(&skin.inverse_bind)
        .map(|(&j, ibm)| mul(&world(scene, &locals, j), &ibm.to_cols_array().map(f64::from)))
        .collect();
    (joints, &scene.meshes[n.mesh.expect("mesh")])
}

/// World positions of every vertex of every primitive of the skinned
/// instance on `node` at time `t` (no morphing).
pub fn skinned_positions(scene: &Scene, node: usize, clips: &[usize], t: f64) -> Vec<Vec<[f64; 3]>> {
    let (joints, mesh) = joint_matrices(scene, node, clips, t);
    mesh.primitives
        .iter()
        .map(|p| {
            p.positions
                .iter()
                .enumerate()
                .map(|(v, pos)| {
                    let pos = f64s(pos.to_array());
                    let mut acc = [0.0; 3];
                    let mut total = 0.0;
                    // Every influence set (JOINTS_n/WEIGHTS_n); an unweighted vertex stays put.
                    for (js, ws) in p.influence_sets() {
                        for k in 0..4 {
                            let w = f64::from(ws[v][k]);
                            total += w;
                            let q = point(&joints[js[v][k] as usize], pos);
                            for a in 0..3 {
                                acc[a] += w * q[a];
                            }
                        }
                    }
                    if total == 0.0 {
                        pos
                    } else {
                        acc
                    }
                })
                .collect()
        })
        .collect()
}

/// World normals of the skinned instance on `node` at `t`: the blended
/// matrix's inverse transpose (by explicit 3x3 inversion) applied to the
/// stored normal, normalised. None for a primitive without normals (shaded flat).
pub fn skinned_normals(scene: &Scene, node: usize, clips: &[usize], t: f64) -> Vec<Vec<[f64; 3]>> {
    let (joints, mesh) = joint_matrices(scene, node, clips, t);
    mesh.primitives
        .iter()
        .map(|p| {
            let n = if p.normals.len() == p.positions.len() { p.normals.len() } else { 0 };
            (0..n)
                .map(|v| {
                    let mut m = [[0.0f64; 3]; 3]; // m[row][col]
                    let mut total = 0.0;
                    for (js, ws) in p.influence_sets() {
                        for k in 0..4 {
                            let w = f64::from(ws[v][k]);
                            total += w;
                            let j = &joints[js[v][k] as usize];
                            for (r, row) in m.iter_mut().enumerate() {
                                for (c, x) in row.iter_mut().enumerate() {
                                    *x += w * j[c * 4 + r];
                                }
                            }
                        }
                    }
                    if total == 0.0 {
                        m = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
                    }
                    let inv_t = inverse_transpose(&m);
                    let nn = p.normals[v].to_array().map(f64::from);
                    let mut r = [0.0; 3];
                    for (row, x) in r.iter_mut().enumerate() {
                        *x = (0..3).map(|c| inv_t[row][c] * nn[c]).sum();
                    }
                    let len = r.iter().map(|x| x * x).sum::<f64>().sqrt();
                    r.map(|x| x / len)
                })
                .collect()
        })
        .collect()
}

fn inverse_transpose(m: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    let mut inv = [[0.0; 3]; 3];
    for (r, row) in inv.iter_mut().enumerate() {
        for (c, x) in row.iter_mut().enumerate() {
            // inverse[r][c] = cofactor[c][r] / det; transposed: cofactor[r][c] / det.
            let (r1, r2) = ((r + 1) % 3, (r + 2) % 3);
            let (c1, c2) = ((c + 1) % 3, (c + 2) % 3);
            *x = (m[r1][c1] * m[r2][c2] - m[r1][c2] * m[r2][c1]) / det;
        }
    }
    inv
}

/// The diagonal of a set of points' bounding box.
pub fn diagonal(points: &[[f64; 3]]) -> f64 {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in points {
        for a in 0..3 {
            lo[a] = lo[a].min(p[a]);
            hi[a] = hi[a].max(p[a]);
        }
    }
    (0..3).map(|a| (hi[a] - lo[a]).powi(2)).sum::<f64>().sqrt()
}
