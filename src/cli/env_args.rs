//! `--env FILE --env-rotation DEG --env-intensity X`: image-based lighting for `render` and
//! `view` from an equirectangular map.

use anyhow::Context;
use kinema_trace::envmap::EnvMap;
use kinema_trace::Environment;
use std::path::PathBuf;
use std::sync::Arc;

/// The environment map flags.
#[derive(clap::Args, Debug, Clone, Default, PartialEq)]
pub struct EnvArgs {
    /// Light the scene with an equirectangular environment map: .hdr (Radiance), .exr
    /// (OpenEXR) or an 8-bit image taken as sRGB. The path tracer samples it by importance;
    /// Whitted uses it for the background, reflections and its ambient term.
    #[arg(long, value_name = "FILE")]
    pub env: Option<PathBuf>,
    /// Turn the map about the vertical (+Y) axis, degrees.
    #[arg(long, value_name = "DEG", default_value_t = 0.0, allow_hyphen_values = true)]
    pub env_rotation: f32,
    /// Scale the map's radiance.
    #[arg(long, value_name = "X", default_value_t = 1.0, allow_hyphen_values = true)]
    pub env_intensity: f32,
    /// How the path tracer samples the map: importance (by its brightness), uniform (over
    /// the sphere) or bsdf (not at all: BSDF sampling alone). All converge to one image.
    #[arg(long, value_enum, default_value_t = EnvSamplingArg::Importance)]
    pub env_sampling: EnvSamplingArg,
}

/// `--env-sampling` values.
#[derive(clap::ValueEnum, Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum EnvSamplingArg {
    #[default]
    Importance,
    Uniform,
    Bsdf,
}

impl From<EnvSamplingArg> for kinema_trace::EnvSampling {
    fn from(a: EnvSamplingArg) -> Self {
        match a {
            EnvSamplingArg::Importance => kinema_trace::EnvSampling::Importance,
            EnvSamplingArg::Uniform => kinema_trace::EnvSampling::Uniform,
            EnvSamplingArg::Bsdf => kinema_trace::EnvSampling::Bsdf,
        }
    }
}

impl EnvArgs {
    /// The map and the environment that shows it, or `None` without `--env`.
    ///
    /// # Errors
    /// A non-finite rotation, a negative or non-finite intensity, or a map that cannot be
    /// read or decoded (the message names the file).
    pub fn load(&self) -> anyhow::Result<Option<(Arc<EnvMap>, Environment)>> {
        anyhow::ensure!(self.env_rotation.is_finite(), "--env-rotation must be a finite number of degrees");
        anyhow::ensure!(
            self.env_intensity.is_finite() && self.env_intensity >= 0.0,
            "--env-intensity must be a finite number of at least 0, not {}",
            self.env_intensity
        );
        let Some(path) = &self.env else { return Ok(None) };
        let image = kinema_scene::environment::load_equirect(path).context("cannot use --env")?;
        let env = Environment::Map { rotation: self.env_rotation.to_radians(), intensity: self.env_intensity };
        Ok(Some((Arc::new(EnvMap::new(&image)), env)))
    }

    /// What the job's sidecars record: the file, its CRC-32, rotation and intensity.
    pub fn describe(&self) -> anyhow::Result<Option<String>> {
        let Some(path) = &self.env else { return Ok(None) };
        let bytes = std::fs::read(path).with_context(|| format!("cannot read {}", path.display()))?;
        Ok(Some(format!(
            "{} crc32={:08x} rotation={} intensity={} sampling={:?}",
            path.display(),
            crc32fast::hash(&bytes),
            self.env_rotation,
            self.env_intensity,
            self.env_sampling
        )))
    }
}
