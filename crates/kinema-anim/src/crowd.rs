//! Crowds: N copies of a scene's animated content on a grid, each playing its own clip at its
//! own phase, grouped so that copies playing the same clip at the same time share one pose
//! and one deformation.
//!
//! A [`Crowd`] is part of a [`MotionPlan`] (`plan.crowd`): the plan says what moves, the crowd
//! how many copies of it there are and where. [`crate::Animator`] poses one [`crate::Pose`] and
//! one [`crate::Deformed`] per [`CrowdGroup`]; a world places each [`CrowdMember`] by its
//! `placement` on top of its group's pose.

use crate::{deform, evaluate, AnimationSet, ClipSelection, Deformed, MotionPlan, Pose, Space};
use glam::{Mat4, Vec3};
use kinema_scene::Scene;
use rand_core::{Rng, SeedableRng};
use rand_xorshift::XorShiftRng;

/// The most members a crowd may have.
pub const MAX_CROWD: usize = 65_536;

/// How many poses over the clip are sampled to find how much room one copy needs.
const FOOTPRINT_SAMPLES: usize = 8;

/// Room left between neighbouring copies, as a fraction of one copy's footprint.
const GAP: f32 = 0.25;

/// Largest turn of a copy about the vertical axis, either way, radians (30 degrees).
const MAX_YAW: f32 = std::f32::consts::FRAC_PI_6;

/// Which clip each member plays.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum CrowdClip {
    /// Every member plays this clip (an index into the scene's clips).
    One(usize),
    /// Each member plays one of the scene's clips, drawn from the seed (member 0 plays clip 0).
    Each,
}

/// What crowd to make (`--crowd N --crowd-clip C --crowd-phases K --seed S`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct CrowdSpec {
    /// Members, 1 to [`MAX_CROWD`].
    pub count: usize,
    /// The clip(s) they play.
    pub clip: CrowdClip,
    /// Quantise phases into this many steps per clip (members on one step share a pose, a
    /// deformation and a BLAS); `None`: every member has a phase of its own.
    pub phases: Option<u32>,
    /// Seed of the phases, clips and turns (same seed, same crowd).
    pub seed: u64,
}

/// One pose shared by the members that play `clip` at the same `phase`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CrowdGroup {
    /// Clip index into the scene's clips.
    pub clip: usize,
    /// Seconds added to the playback time (wrapped into the clip's duration); 0 plays the clip
    /// as a lone scene would.
    pub phase: f32,
}

impl CrowdGroup {
    /// The clip time this group is posed at when playback is at `t` seconds: `t` itself for
    /// phase 0, else `(t + phase)` wrapped into `[0, duration)` (the clip loops).
    #[must_use]
    pub fn time(&self, anims: &AnimationSet, t: f32) -> f32 {
        let d = anims.duration(ClipSelection::One(self.clip));
        if self.phase == 0.0 || d <= 0.0 || !t.is_finite() {
            t
        } else {
            (t + self.phase).rem_euclid(d)
        }
    }
}

/// One copy of the animated content.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CrowdMember {
    /// world_from_copy: placed on top of the group's posed world matrices (and skinned
    /// vertices). Member 0's is the identity.
    pub placement: Mat4,
    /// Index into [`Crowd::groups`].
    pub group: usize,
}

/// A crowd: its members, the poses they share, and what of the scene is copied.
#[derive(Clone, Debug, PartialEq)]
pub struct Crowd {
    /// What it was made from.
    pub spec: CrowdSpec,
    /// One per distinct (clip, phase); group 0 is clip `spec`'s first at phase 0.
    pub groups: Vec<CrowdGroup>,
    /// One per copy; member 0 sits where the content is in the file.
    pub members: Vec<CrowdMember>,
    /// Per plan instance: copied for every member (it moves), or kept once (static).
    pub copied: Vec<bool>,
    /// Height of the lowest point of the content over the clip, metres: where a floor goes.
    pub floor_y: f32,
    /// Distance between neighbouring copies on the grid, metres.
    pub spacing: f32,
    /// The point on the floor under the content's centre that copies turn about: member
    /// `m`'s placement takes it to its grid cell.
    pub pivot: Vec3,
}

/// Why a crowd cannot be made.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum CrowdError {
    /// A count of 0 or past [`MAX_CROWD`].
    #[error("a crowd needs 1 to {MAX_CROWD} members, not {0}")]
    Count(usize),
    /// `--crowd-phases 0`.
    #[error("--crowd-phases must be at least 1")]
    Phases,
    /// Nothing in the scene moves.
    #[error("the scene has no animated content to copy into a crowd (every mesh is static)")]
    NothingMoves,
    /// The clip index is past the scene's clips.
    #[error("clip {0} does not exist (the scene has {1} clips)")]
    NoClip(usize, usize),
}

impl Crowd {
    /// Lays out `spec.count` copies of what `plan` moves on a square grid around the content
    /// (member 0 in place, the others outwards ring by ring), each turned by up to 30 degrees
    /// about the vertical axis, with phases uniform over its clip (or quantised to
    /// `spec.phases` steps), all drawn from `spec.seed`. `plan` must be made from `scene` and
    /// `anims` for the clip(s) the crowd plays ([`ClipSelection::All`] for [`CrowdClip::Each`]).
    ///
    /// # Errors
    /// [`CrowdError`] for a bad count, zero phases, a missing clip or a scene where nothing moves.
    pub fn new(scene: &Scene, anims: &AnimationSet, plan: &MotionPlan, spec: CrowdSpec) -> Result<Crowd, CrowdError> {
        if spec.count == 0 || spec.count > MAX_CROWD {
            return Err(CrowdError::Count(spec.count));
        }
        if spec.phases == Some(0) {
            return Err(CrowdError::Phases);
        }
        let clips = anims.clips.len();
        let first = match spec.clip {
            CrowdClip::One(c) if c >= clips && clips > 0 => return Err(CrowdError::NoClip(c, clips)),
            CrowdClip::One(c) => c,
            CrowdClip::Each => 0,
        };
        let copied: Vec<bool> = plan.instances.iter().map(|i| i.motion != crate::Motion::Static).collect();
        if !copied.iter().any(|&c| c) {
            return Err(CrowdError::NothingMoves);
        }
        let (lo, hi) = footprint(scene, anims, plan, &copied, spec.clip, first);
        let extent = (hi - lo).max(Vec3::ZERO);
        let spacing = (extent.x.max(extent.z) * (1.0 + GAP)).max(1e-3);
        let centre = (lo + hi) * 0.5;
        let mut rng = XorShiftRng::seed_from_u64(spec.seed);
        let mut groups: Vec<CrowdGroup> = Vec::new();
        let mut group_of = std::collections::HashMap::new();
        let mut members = Vec::with_capacity(spec.count);
        for (m, (dx, dz)) in grid_cells(spec.count).into_iter().enumerate() {
            let (clip, u, yaw) = if m == 0 {
                (first, 0.0, 0.0)
            } else {
                let clip = match spec.clip {
                    CrowdClip::One(c) => c,
                    CrowdClip::Each => (rng.next_u32() as usize) % clips.max(1),
                };
                (clip, unit(&mut rng), (2.0 * unit(&mut rng) - 1.0) * MAX_YAW)
            };
            let d = anims.duration(ClipSelection::One(clip));
            // With K phases, step k of K starts at k/K of the clip; else every member its own.
            let (key, phase) = match spec.phases {
                Some(k) => {
                    let step = ((u * k as f32) as u32).min(k - 1);
                    (Some(step), d * step as f32 / k as f32)
                }
                None => (None, d * u),
            };
            let group = match key {
                Some(step) => *group_of.entry((clip, step)).or_insert_with(|| {
                    groups.push(CrowdGroup { clip, phase });
                    groups.len() - 1
                }),
                None => {
                    groups.push(CrowdGroup { clip, phase });
                    groups.len() - 1
                }
            };
            let offset = Vec3::new(dx as f32 * spacing, 0.0, dz as f32 * spacing);
            let pivot = Vec3::new(centre.x, 0.0, centre.z);
            let placement =
                Mat4::from_translation(offset + pivot) * Mat4::from_rotation_y(yaw) * Mat4::from_translation(-pivot);
            members.push(CrowdMember { placement, group });
        }
        let floor_y = if lo.y.is_finite() { lo.y } else { 0.0 };
        let pivot = Vec3::new(centre.x, 0.0, centre.z);
        Ok(Crowd { spec, groups, members, copied, floor_y, spacing, pivot })
    }

    /// Members that share their group with at least one other member.
    #[must_use]
    pub fn sharing_members(&self) -> usize {
        let mut per_group = vec![0usize; self.groups.len()];
        for m in &self.members {
            per_group[m.group] += 1;
        }
        per_group.iter().filter(|&&n| n > 1).sum()
    }
}

/// A uniform float in `[0, 1)` from 24 random bits.
fn unit(rng: &mut XorShiftRng) -> f32 {
    (rng.next_u32() >> 8) as f32 / (1u32 << 24) as f32
}

/// `n` grid cells `(column, row)` around `(0, 0)`, nearest first (by the larger of the two
/// offsets, then row and column): square rings around the centre.
fn grid_cells(n: usize) -> Vec<(i32, i32)> {
    let mut side = 1i32;
    while ((side * side) as usize) < n {
        side += 2;
    }
    let r = side / 2;
    let mut cells: Vec<(i32, i32)> = (-r..=r).flat_map(|z| (-r..=r).map(move |x| (x, z))).collect();
    cells.sort_by_key(|&(x, z)| (x.abs().max(z.abs()), z, x));
    cells.truncate(n);
    cells
}

/// The box the copied content sweeps over the played clip(s), from [`FOOTPRINT_SAMPLES`]
/// poses per clip (rest pose when nothing plays).
fn footprint(
    scene: &Scene,
    anims: &AnimationSet,
    plan: &MotionPlan,
    copied: &[bool],
    clip: CrowdClip,
    first: usize,
) -> (Vec3, Vec3) {
    let clips: Vec<usize> = match clip {
        CrowdClip::One(_) => vec![first],
        CrowdClip::Each => (0..anims.clips.len()).collect(),
    };
    let mut pose = Pose::rest(scene);
    let mut deformed = Deformed::new(scene, plan);
    let (mut lo, mut hi) = (Vec3::INFINITY, Vec3::NEG_INFINITY);
    for &c in clips.iter().chain(clips.is_empty().then_some(&first)) {
        let d = anims.duration(ClipSelection::One(c));
        for k in 0..FOOTPRINT_SAMPLES {
            let t = d * k as f32 / FOOTPRINT_SAMPLES as f32;
            evaluate(scene, anims, ClipSelection::One(c), t, &mut pose);
            deform(scene, &pose, plan, &mut deformed);
            for (i, inst) in plan.instances.iter().enumerate().filter(|(i, _)| copied[*i]) {
                let world = pose.world.get(inst.node).copied().unwrap_or(Mat4::IDENTITY);
                let m = if inst.space() == Space::World { Mat4::IDENTITY } else { world };
                let posed = deformed.meshes.get(i).and_then(Option::as_ref);
                let points: Box<dyn Iterator<Item = &Vec3>> = match posed {
                    Some(dm) => Box::new(dm.primitives.iter().flat_map(|p| &p.positions)),
                    None => Box::new(
                        scene.meshes.get(inst.mesh).into_iter().flat_map(|m| &m.primitives).flat_map(|p| &p.positions),
                    ),
                };
                let gpu =
                    if inst.space() == Space::Object { scene.nodes[inst.node].gpu_instances.as_slice() } else { &[] };
                let places: Vec<Mat4> = if gpu.is_empty() { vec![m] } else { gpu.iter().map(|l| m * *l).collect() };
                for p in points {
                    for place in &places {
                        let q = place.transform_point3(*p);
                        if q.is_finite() {
                            (lo, hi) = (lo.min(q), hi.max(q));
                        }
                    }
                }
            }
        }
    }
    if lo.cmpgt(hi).any() {
        (Vec3::ZERO, Vec3::ZERO)
    } else {
        (lo, hi)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_cells_are_distinct_and_nearest_first() {
        for n in [1, 2, 9, 10, 1000] {
            let cells = grid_cells(n);
            assert_eq!(cells.len(), n);
            assert_eq!(cells[0], (0, 0));
            let set: std::collections::HashSet<_> = cells.iter().collect();
            assert_eq!(set.len(), n, "distinct cells");
            let ring = |c: &(i32, i32)| c.0.abs().max(c.1.abs());
            assert!(cells.windows(2).all(|w| ring(&w[0]) <= ring(&w[1])));
        }
        assert_eq!(grid_cells(9).iter().map(|c| c.0.abs().max(c.1.abs())).max(), Some(1));
    }
}
