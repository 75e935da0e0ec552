//! What the panel sets beside the render settings, sent to the render thread as commands:
//! the environment map, clip shifts in a mix, and morph weights set by hand.

use super::Session;
use std::path::Path;
use std::sync::Arc;

impl Session {
    /// Lights the scene with `env` from now on (`None`: the default sky).
    pub fn set_environment(&mut self, env: Option<(String, Arc<kinema_trace::envmap::EnvMap>)>) {
        self.tracer.set_environment(env.as_ref().map(|e| Arc::clone(&e.1)));
        self.render.environment = env.is_some();
        self.env = env;
    }

    /// Loads the equirectangular map at `path` (.hdr, .exr or an 8-bit image) and lights
    /// the scene with it.
    ///
    /// # Errors
    /// The file cannot be read or decoded, or is too large; the current lighting stays.
    pub fn load_environment(&mut self, path: &Path) -> anyhow::Result<()> {
        let image = kinema_scene::environment::load_equirect(path)?;
        let name = path.file_name().map_or_else(|| path.display().to_string(), |n| n.to_string_lossy().into_owned());
        self.set_environment(Some((name, Arc::new(kinema_trace::envmap::EnvMap::new(&image)))));
        Ok(())
    }

    /// Shifts clip `clip` by `seconds` against the playback time (its own time cursor in a
    /// mix); the render thread samples it there from the next frame.
    pub fn set_clip_offset(&mut self, clip: usize, seconds: f32) {
        if self.clip_offsets.len() <= clip {
            self.clip_offsets.resize(clip + 1, 0.0);
        }
        self.clip_offsets[clip] = seconds;
        self.tracer.set_clip_offset(clip, seconds);
    }

    /// The shift of clip `clip`, seconds.
    #[must_use]
    pub fn clip_offset(&self, clip: usize) -> f32 {
        self.clip_offsets.get(clip).copied().unwrap_or(0.0)
    }

    /// Tells the render thread about morph weights changed in the panel since the last frame.
    pub(super) fn send_morph_weights(&mut self) {
        for (node, weights) in self.morph.changes() {
            self.tracer.set_morph_weights(node, weights);
        }
    }
}
