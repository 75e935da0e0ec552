//! `--morph NODE=W0,W1,...`: morph weights set by hand for `render` and `view`, replacing what
//! the clip gives (a static morphed mesh then deforms and its BLAS is refitted).

use anyhow::{bail, Context};
use kinema_scene::Scene;

/// The morph-weight flags.
#[derive(clap::Args, Debug, Clone, Default, PartialEq, Eq)]
pub struct MorphArgs {
    /// Set a node's morph weights by hand, replacing the clip's: NODE=W0,W1,... with NODE a
    /// node index or name, one weight per morph target (missing ones are 0). Repeat for
    /// several nodes.
    #[arg(long = "morph", value_name = "NODE=W0,W1,...")]
    pub morph: Vec<String>,
}

impl MorphArgs {
    /// Each `--morph` as `(node index, weights)`.
    ///
    /// # Errors
    /// A malformed value, a node the scene does not have, a node without morph targets, more
    /// weights than targets, or a non-finite weight.
    pub fn resolve(&self, scene: &Scene) -> anyhow::Result<Vec<(usize, Vec<f32>)>> {
        self.morph.iter().map(|m| resolve_one(scene, m).with_context(|| format!("--morph {m}"))).collect()
    }
}

fn resolve_one(scene: &Scene, value: &str) -> anyhow::Result<(usize, Vec<f32>)> {
    let Some((name, list)) = value.split_once('=') else { bail!("expected NODE=W0,W1,...") };
    let node = match name.trim().parse::<usize>() {
        Ok(i) if i < scene.nodes.len() => i,
        Ok(i) => bail!("the scene has {} nodes, so there is no node {i}", scene.nodes.len()),
        Err(_) => scene
            .nodes
            .iter()
            .position(|n| n.name.as_deref() == Some(name.trim()))
            .with_context(|| format!("no node is named {:?}", name.trim()))?,
    };
    let targets = scene.nodes[node].mesh.and_then(|m| scene.meshes.get(m)).map_or(0, |m| m.morph_target_count());
    if targets == 0 {
        bail!("node {node} has no mesh with morph targets");
    }
    let weights: Vec<f32> = list
        .split(',')
        .map(|w| {
            w.trim()
                .parse::<f32>()
                .ok()
                .filter(|w| w.is_finite())
                .with_context(|| format!("{w:?} is not a finite weight"))
        })
        .collect::<anyhow::Result<_>>()?;
    if weights.len() > targets {
        bail!("node {node}'s mesh has {targets} morph targets, {} weights were given", weights.len());
    }
    Ok((node, weights))
}
