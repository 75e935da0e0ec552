//! The skeletons of a posed scene as points and line segments, for drawing: every skin's
//! joints and, for each joint, the bone to its nearest ancestor that is a joint of the same
//! skin.

use crate::{Animator, Pose};
use glam::{Mat4, Vec3};
use kinema_scene::Scene;

/// Joints and bones in world space (metres).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Skeleton {
    /// Each joint's origin; a node that is a joint of several skins is listed once.
    pub joints: Vec<Vec3>,
    /// `[parent joint, joint]` per joint whose ancestors include a joint of its skin.
    pub bones: Vec<[Vec3; 2]>,
}

impl Skeleton {
    /// The skeletons of `scene` at `pose`, placed by `world_from_scene` (the identity for a
    /// scene drawn once, a crowd member's placement for its copy). Joints whose posed matrix
    /// is not finite are left out, with their bones. Empty without skins.
    #[must_use]
    pub fn of(scene: &Scene, pose: &Pose, world_from_scene: Mat4) -> Skeleton {
        let mut out = Skeleton::default();
        out.add(scene, pose, world_from_scene);
        out
    }

    /// Every skeleton `animator` plays: the scene's at its pose, or, for a crowd, each
    /// member's group pose under the member's placement.
    #[must_use]
    pub fn of_animator(animator: &Animator) -> Skeleton {
        let scene = animator.scene();
        let mut out = Skeleton::default();
        match &animator.plan().crowd {
            None => out.add(scene, animator.pose(), Mat4::IDENTITY),
            Some(crowd) => {
                for m in &crowd.members {
                    if let Some(pose) = animator.poses().get(m.group) {
                        out.add(scene, pose, m.placement);
                    }
                }
            }
        }
        out
    }

    fn add(&mut self, scene: &Scene, pose: &Pose, world_from_scene: Mat4) {
        let at = |node: usize| {
            let p = world_from_scene * *pose.world.get(node)?;
            let o = p.w_axis.truncate();
            o.is_finite().then_some(o)
        };
        let mut listed = vec![false; scene.nodes.len()];
        for skin in &scene.skins {
            let mut in_skin = vec![false; scene.nodes.len()];
            for &j in &skin.joints {
                if let Some(f) = in_skin.get_mut(j) {
                    *f = true;
                }
            }
            for &j in &skin.joints {
                let Some(p) = at(j) else { continue };
                if let Some(seen) = listed.get_mut(j).filter(|s| !**s) {
                    *seen = true;
                    self.joints.push(p);
                }
                if let Some(q) = joint_ancestor(scene, &in_skin, j).and_then(at) {
                    self.bones.push([q, p]);
                }
            }
        }
    }
}

/// The nearest ancestor of `node` marked in `in_skin` (the hierarchy is a forest, so the
/// walk ends; it is also capped at the node count).
fn joint_ancestor(scene: &Scene, in_skin: &[bool], node: usize) -> Option<usize> {
    let mut n = scene.nodes.get(node)?.parent;
    for _ in 0..scene.nodes.len() {
        let p = n?;
        if in_skin.get(p).copied().unwrap_or(false) {
            return Some(p);
        }
        n = scene.nodes.get(p)?.parent;
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use kinema_scene::{LocalTransform, Node, Skin, Trs};

    /// root -> a -> (b, c) with b -> d; joints a, b, d (root and c are not joints).
    fn chain() -> Scene {
        let mut s = Scene::default();
        let up = |y: f32| LocalTransform::Trs(Trs { translation: Vec3::new(0.0, y, 0.0), ..Trs::IDENTITY });
        for (i, (name, parent)) in
            [("root", None), ("a", Some(0)), ("b", Some(1)), ("c", Some(1)), ("d", Some(2))].into_iter().enumerate()
        {
            let mut n = Node::new(name);
            n.parent = parent;
            n.local = up(1.0 + i as f32);
            s.nodes.push(n);
            if let Some(p) = parent {
                s.nodes[p].children.push(i);
            }
        }
        s.roots = vec![0];
        s.skins =
            vec![Skin { name: None, joints: vec![1, 2, 4], inverse_bind: vec![Mat4::IDENTITY; 3], skeleton: None }];
        s
    }

    #[test]
    fn joints_and_bones_follow_the_skin_hierarchy() {
        let scene = chain();
        let pose = Pose::rest(&scene);
        let sk = Skeleton::of(&scene, &pose, Mat4::IDENTITY);
        // World y: root 1, a 1+2 = 3, b 3+3 = 6, d 6+5 = 11.
        let y = |v: f32| Vec3::new(0.0, v, 0.0);
        assert_eq!(sk.joints, vec![y(3.0), y(6.0), y(11.0)]);
        assert_eq!(sk.bones, vec![[y(3.0), y(6.0)], [y(6.0), y(11.0)]]);
        let moved = Skeleton::of(&scene, &pose, Mat4::from_translation(Vec3::X * 2.0));
        assert_eq!(moved.joints[0], Vec3::new(2.0, 3.0, 0.0));
        // A second skin of b and c lists b once and adds c; neither has an ancestor in it
        // (their parent a is not its joint), so it adds no bone.
        let mut two = scene.clone();
        two.skins.push(Skin { name: None, joints: vec![2, 3], inverse_bind: vec![Mat4::IDENTITY; 2], skeleton: None });
        let sk2 = Skeleton::of(&two, &pose, Mat4::IDENTITY);
        assert_eq!(sk2.joints.len(), 4);
        assert_eq!((sk2.joints[3], sk2.bones.len()), (y(7.0), 2), "{:?}", sk2.bones);
        assert!(Skeleton::of(&Scene::default(), &Pose::rest(&Scene::default()), Mat4::IDENTITY).joints.is_empty());
    }
}
