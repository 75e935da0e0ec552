//! Morph weights set by hand in the panel: per node, weights that replace the clip's, and
//! the difference from what the render thread was last told.

use kinema_scene::Scene;
use std::collections::BTreeMap;

/// Largest weight a slider offers (glTF allows any; most files stay in 0..1).
pub const MAX_WEIGHT: f32 = 2.0;

/// A node whose mesh has morph targets.
#[derive(Clone, Debug, PartialEq)]
pub struct MorphNode {
    pub node: usize,
    /// The node's (or its mesh's) name, else `node N`.
    pub name: String,
    /// The file's weights for it (node weights, else mesh defaults), one per target.
    pub defaults: Vec<f32>,
}

/// Every node of `scene` that places a mesh with morph targets, in node order.
#[must_use]
pub fn morph_nodes(scene: &Scene) -> Vec<MorphNode> {
    scene
        .nodes
        .iter()
        .enumerate()
        .filter_map(|(i, n)| {
            let mesh = scene.meshes.get(n.mesh?)?;
            let count = mesh.morph_target_count();
            (count > 0).then(|| {
                let mut defaults = n.weights.clone().unwrap_or_else(|| mesh.weights.clone());
                defaults.resize(count, 0.0);
                let name = n.name.clone().or_else(|| mesh.name.clone()).unwrap_or_else(|| format!("node {i}"));
                MorphNode { node: i, name, defaults }
            })
        })
        .collect()
}

/// The panel's hand-set morph weights.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MorphControls {
    /// The node the sliders show.
    pub selected: Option<usize>,
    /// Per node: weights that replace the clip's.
    pub overrides: BTreeMap<usize, Vec<f32>>,
    /// What the render thread has been told.
    sent: BTreeMap<usize, Vec<f32>>,
}

impl MorphControls {
    /// What to tell the render thread so it matches the panel: `(node, Some(weights))` for a
    /// new or changed override, `(node, None)` for one removed. Marks them told.
    pub fn changes(&mut self) -> Vec<(usize, Option<Vec<f32>>)> {
        let mut out = Vec::new();
        for (node, w) in &self.overrides {
            if self.sent.get(node) != Some(w) {
                out.push((*node, Some(w.clone())));
            }
        }
        for node in self.sent.keys() {
            if !self.overrides.contains_key(node) {
                out.push((*node, None));
            }
        }
        if !out.is_empty() {
            self.sent.clone_from(&self.overrides);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn changes_are_sent_once() {
        let mut m = MorphControls::default();
        assert!(m.changes().is_empty());
        m.overrides.insert(3, vec![0.5]);
        assert_eq!(m.changes(), vec![(3, Some(vec![0.5]))]);
        assert!(m.changes().is_empty());
        m.overrides.insert(3, vec![0.7]);
        m.overrides.insert(1, vec![1.0, 0.0]);
        assert_eq!(m.changes(), vec![(1, Some(vec![1.0, 0.0])), (3, Some(vec![0.7]))]);
        m.overrides.remove(&3);
        assert_eq!(m.changes(), vec![(3, None)]);
    }
}
