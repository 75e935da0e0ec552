//! `--crowd N [--crowd-clip C] [--crowd-phases K]` on `view`, `render`, `bench`, `verify` and
//! `info`: the scene's animated content copied N times over a grid ([`kinema_anim::Crowd`]).

use anyhow::Context;
use kinema_anim::{Animator, ClipSelection, CrowdClip, CrowdSpec};
use kinema_scene::Scene;
use std::sync::Arc;

/// The crowd flags, shared by every subcommand that plays a scene.
#[derive(clap::Args, Clone, Debug, Default, PartialEq, Eq)]
pub struct CrowdArgs {
    /// Play N copies of the scene's animated content (the tentacle of the embedded default) on
    /// a grid over a floor, each at its own clip phase, drawn from --seed.
    #[arg(long, value_name = "N")]
    pub crowd: Option<usize>,
    /// The clip the crowd plays (name or index), or `all`: each member one of the scene's
    /// clips, drawn from --seed. Default: the --clip choice.
    #[arg(long, value_name = "CLIP", requires = "crowd")]
    pub crowd_clip: Option<String>,
    /// Quantise the phases into K steps per clip: members on one step share one pose, one
    /// deformation and one BLAS (default: every member its own).
    #[arg(long, value_name = "K", requires = "crowd")]
    pub crowd_phases: Option<u32>,
}

impl CrowdArgs {
    /// The crowd asked for, with `clip` the subcommand's clip choice and `seed` its `--seed`;
    /// `None` without `--crowd`.
    ///
    /// # Errors
    /// An unknown `--crowd-clip` (the message lists the clips).
    pub fn spec(&self, scene: &Scene, clip: ClipSelection, seed: u64) -> anyhow::Result<Option<CrowdSpec>> {
        let Some(count) = self.crowd else { return Ok(None) };
        let clip = match self.crowd_clip.as_deref() {
            Some(c) => crate::cli::select_clip(scene, Some(c), clip)?,
            None => clip,
        };
        let clip = match clip {
            ClipSelection::One(c) => CrowdClip::One(c),
            // A crowd mixes no clips: each member plays one of them.
            ClipSelection::All | ClipSelection::Mix(_) => CrowdClip::Each,
        };
        Ok(Some(CrowdSpec { count, clip, phases: self.crowd_phases, seed }))
    }

    /// The animator for `scene` playing `clip`, as a crowd when `--crowd` was given.
    ///
    /// # Errors
    /// Invalid clips, an unknown `--crowd-clip`, or a crowd that cannot be made (a bad count,
    /// or nothing in the scene moves), naming the scene.
    pub fn animator(&self, scene: Scene, clip: ClipSelection, seed: u64) -> anyhow::Result<Animator> {
        let name = scene.name.clone();
        let spec = self.spec(&scene, clip, seed)?;
        Animator::playing(Arc::new(scene), clip, spec).with_context(|| format!("{name}: cannot prepare the clips"))
    }
}
