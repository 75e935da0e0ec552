//! Clips that stress BVH updates, at any size: a mesh that explodes into flying triangles, a
//! sheet that crumples, and a tube that twists and folds onto itself. Each is one deforming
//! mesh with a 4 s LINEAR clip that goes out and comes back (0 s and 4 s are the rest pose),
//! so a refitted tree is at its worst mid-clip and a topology made at rest fits again at the
//! end. Every value is fixed arithmetic (a fixed-seed generator, f32 sin/cos), so a scene
//! is the same on every run.

use super::{torus, tube, SceneBuilder};
use crate::{Interpolation, Keyframes, LightKind, Material, MorphTarget, Primitive, Scene};
use glam::{Mat4, Quat, Vec3};
use std::f32::consts::{PI, TAU};
use std::fmt;
use std::str::FromStr;

/// Key times of the stress clips: 0, 1, 2, 3, 4 s.
const TIMES: [f32; 5] = [0.0, 1.0, 2.0, 3.0, 4.0];
/// Morph weight at each key: out to 1 at 2 s and back.
const OUT_AND_BACK: [f32; 5] = [0.0, 0.5, 1.0, 0.5, 0.0];

/// Which stress clip.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StressKind {
    /// A torus whose triangles fly apart in random directions (up to 4 radii) and cross
    /// each other mid-flight: every triangle has its own vertices and one morph target
    /// moves it.
    Explode,
    /// A square sheet that crumples: high-frequency folds, its edges pulled in to 40 %
    /// (one morph target over shared vertices).
    Crumple,
    /// A tube skinned to a joint chain that twists a full turn along its length and folds
    /// by 175 degrees at its middle, so its upper half comes down beside its lower half
    /// mid-clip.
    Fold,
}

impl StressKind {
    /// Every kind, in a fixed order.
    pub const ALL: [StressKind; 3] = [StressKind::Explode, StressKind::Crumple, StressKind::Fold];

    /// The name used on command lines and in reports.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            StressKind::Explode => "explode",
            StressKind::Crumple => "crumple",
            StressKind::Fold => "fold",
        }
    }
}

impl fmt::Display for StressKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for StressKind {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let t = s.trim().to_ascii_lowercase();
        StressKind::ALL
            .into_iter()
            .find(|k| k.name() == t)
            .ok_or_else(|| format!("unknown stress clip {s:?} (expected explode, crumple or fold)"))
    }
}

/// The stress scene of `kind` with about `triangles` triangles (at least a few hundred:
/// each shape has a minimum resolution).
#[must_use]
pub fn stress_scene(kind: StressKind, triangles: u32) -> Scene {
    match kind {
        StressKind::Explode => exploding_torus(triangles),
        StressKind::Crumple => crumpling_sheet(triangles),
        StressKind::Fold => folding_tube(triangles),
    }
}

/// A small fixed-seed generator (xorshift32): values in `[0, 1)`.
struct Rng(u32);

impl Rng {
    fn next(&mut self) -> f32 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 17;
        self.0 ^= self.0 << 5;
        (self.0 >> 8) as f32 / (1u32 << 24) as f32
    }

    fn unit(&mut self) -> Vec3 {
        let z = 2.0 * self.next() - 1.0;
        let a = TAU * self.next();
        let r = (1.0 - z * z).max(0.0).sqrt();
        Vec3::new(r * a.cos(), z, r * a.sin())
    }
}

/// The scene around one deforming mesh: material, light, camera looking at `target` from
/// `distance` away.
fn stage(name: &str, colour: Vec3, target: Vec3, distance: f32) -> (SceneBuilder, usize) {
    let mut b = SceneBuilder::new(name);
    let mat = b.material(Material { roughness: 0.5, ..Material::diffuse(name, colour) });
    b.light("sun", LightKind::Directional, Vec3::ONE, 2.5, target + Vec3::new(2.0, 5.0, 4.0), target);
    b.camera("camera", 50f32.to_radians(), target + Vec3::new(0.0, 0.4, 1.0) * distance, target);
    (b, mat)
}

/// The scene of one mesh `mesh` moved by one morph target (`displacement`, per vertex) whose
/// weight goes out to 1 and back in the clip `clip`; no normals, so it is shaded flat.
struct MorphStage<'a> {
    scene: &'a str,
    colour: Vec3,
    distance: f32,
    mesh: &'a str,
    clip: &'a str,
}

impl MorphStage<'_> {
    fn finish(&self, positions: Vec<Vec3>, indices: Vec<[u32; 3]>, displacement: Vec<Vec3>) -> Scene {
        let target = MorphTarget { positions: displacement, normals: Vec::new() };
        let prim = Primitive { positions, indices, targets: vec![target], ..Default::default() };
        let (mut b, mat) = stage(self.scene, self.colour, Vec3::ZERO, self.distance);
        let mesh = b.mesh(self.mesh, prim, Some(mat));
        b.scene.meshes[mesh].weights = vec![0.0];
        let node = b.instance(self.mesh, None, mesh, Vec3::ZERO, Quat::IDENTITY, Vec3::ONE);
        let weights = Keyframes::Weights { count: 1, values: OUT_AND_BACK.to_vec() };
        b.clip(self.clip, vec![(node, Interpolation::Linear, TIMES.to_vec(), weights)]);
        b.finish()
    }
}

/// [`StressKind::Explode`] with about `triangles` triangles (at least 288).
fn exploding_torus(triangles: u32) -> Scene {
    let sides = ((f64::from(triangles) / 8.0).sqrt().round() as u32).max(12);
    let rings = (triangles / (2 * sides)).max(12);
    let t = torus(1.0, 0.35, rings, sides);
    let mut rng = Rng(0x9e37_79b9);
    let mut positions = Vec::with_capacity(3 * t.indices.len());
    let mut flight = Vec::with_capacity(3 * t.indices.len());
    for tri in &t.indices {
        let corners = tri.map(|i| t.positions[i as usize]);
        let centre = (corners[0] + corners[1] + corners[2]) / 3.0;
        // Outwards from the centre plus a random direction, so paths cross.
        let d = (centre.normalize_or_zero() + 1.2 * rng.unit()) * (0.5 + 3.5 * rng.next());
        // Each triangle also tumbles about its centre.
        let spin = Quat::from_axis_angle(rng.unit(), PI * rng.next());
        for c in corners {
            positions.push(c);
            flight.push(d + centre + spin * (c - centre) - c);
        }
    }
    let indices = (0..t.indices.len() as u32).map(|k| [3 * k, 3 * k + 1, 3 * k + 2]).collect();
    let colour = Vec3::new(0.85, 0.45, 0.2);
    MorphStage { scene: "exploding torus", colour, distance: 9.0, mesh: "shards", clip: "explode" }
        .finish(positions, indices, flight)
}

/// [`StressKind::Crumple`] with about `triangles` triangles (at least 512).
fn crumpling_sheet(triangles: u32) -> Scene {
    let n = ((f64::from(triangles) / 2.0).sqrt().round() as u32).max(16);
    let size = 2.0f32;
    let mut positions = Vec::with_capacity(((n + 1) * (n + 1)) as usize);
    let mut crumple = Vec::with_capacity(positions.capacity());
    let mut rng = Rng(0x85eb_ca6b);
    // A few random folds: (direction in the sheet, frequency, phase).
    let folds: Vec<(Vec3, f32, f32)> = (0..6)
        .map(|_| {
            let a = TAU * rng.next();
            (Vec3::new(a.cos(), 0.0, a.sin()), 3.0 + 9.0 * rng.next(), TAU * rng.next())
        })
        .collect();
    for i in 0..=n {
        for j in 0..=n {
            let p = Vec3::new(i as f32 / n as f32 - 0.5, 0.0, j as f32 / n as f32 - 0.5) * size;
            let height: f32 = folds.iter().map(|&(d, f, ph)| (f * d.dot(p) + ph).sin() / f).sum();
            let pulled = Vec3::new(p.x * 0.4, height, p.z * 0.4);
            positions.push(p);
            crumple.push(pulled - p);
        }
    }
    let at = |i: u32, j: u32| i * (n + 1) + j;
    let mut indices = Vec::with_capacity((2 * n * n) as usize);
    for i in 0..n {
        for j in 0..n {
            indices.push([at(i, j), at(i, j + 1), at(i + 1, j + 1)]);
            indices.push([at(i, j), at(i + 1, j + 1), at(i + 1, j)]);
        }
    }
    let colour = Vec3::new(0.3, 0.55, 0.85);
    MorphStage { scene: "crumpling sheet", colour, distance: 4.0, mesh: "sheet", clip: "crumple" }
        .finish(positions, indices, crumple)
}

/// [`StressKind::Fold`] with about `triangles` triangles (at least 480).
fn folding_tube(triangles: u32) -> Scene {
    const JOINTS: usize = 32;
    let height = 4.0f32;
    let sides = ((f64::from(triangles) / 4.2).sqrt().round() as u32).max(12);
    let segments = (triangles / (2 * sides)).saturating_sub(1).max(20);
    let seg = height / (JOINTS - 1) as f32;
    let mut prim = tube(height, 0.3, 0.5, segments, sides);
    super::generated::skin_four(&mut prim, seg, JOINTS);
    let (mut b, mat) = stage("folding tube", Vec3::new(0.6, 0.75, 0.3), Vec3::new(0.0, 1.5, 0.0), 7.0);
    let mesh = b.mesh("tube", prim, Some(mat));
    let root = b.node("skeleton", None, Vec3::ZERO, Quat::IDENTITY, Vec3::ONE);
    let (mut chain, mut channels) = (Vec::with_capacity(JOINTS), Vec::with_capacity(JOINTS));
    let mut parent = root;
    for j in 0..JOINTS {
        let t = if j == 0 { Vec3::ZERO } else { Vec3::new(0.0, seg, 0.0) };
        parent = b.node(&format!("joint {j}"), Some(parent), t, Quat::IDENTITY, Vec3::ONE);
        chain.push(parent);
        // A full twist spread over the chain; the fold (a half turn about Z) over the six
        // joints around the middle, plus a slight lean so the halves touch, not intersect.
        let fold = if (JOINTS / 2 - 3..JOINTS / 2 + 3).contains(&j) { PI / 6.0 } else { 0.0 };
        let rot = OUT_AND_BACK
            .iter()
            .map(|&w| Quat::from_rotation_y(w * TAU / JOINTS as f32) * Quat::from_rotation_z(w * fold * 0.97))
            .collect();
        channels.push((parent, Interpolation::Linear, TIMES.to_vec(), Keyframes::Rotation(rot)));
    }
    let ibm = (0..JOINTS).map(|j| Mat4::from_translation(Vec3::new(0.0, -seg * j as f32, 0.0))).collect();
    let skin = b.skin("chain", chain, ibm);
    let node = b.instance("tube", None, mesh, Vec3::ZERO, Quat::IDENTITY, Vec3::ONE);
    b.scene.nodes[node].skin = Some(skin);
    b.clip("fold", channels);
    b.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_sizes_follow_the_request() {
        for k in StressKind::ALL {
            assert_eq!(k.name().parse::<StressKind>(), Ok(k));
            for n in [2_000u32, 50_000] {
                let s = stress_scene(k, n);
                let tris: usize = s.meshes.iter().flat_map(|m| &m.primitives).map(|p| p.indices.len()).sum();
                assert!(tris.abs_diff(n as usize) < n as usize / 10, "{k}: {tris} for {n}");
                assert_eq!(s.clips.len(), 1, "{k}");
            }
        }
        assert!("melt".parse::<StressKind>().is_err());
    }
}
