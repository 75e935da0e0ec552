//! What rays that leave the scene see.

use glam::Vec3;

/// Radiance arriving from infinitely far away, by direction.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum Environment {
    /// The default sky: a blue gradient above the horizon over a dim brown ground.
    #[default]
    Sky,
    /// The same radiance from every direction (white furnace tests).
    Uniform(Vec3),
    /// Radiance `0.5 + 0.5 * d` per channel for unit direction `d`: a smooth, known background
    /// for analytic tests.
    Axes,
    /// No light from outside.
    Black,
    /// The world's environment map ([`crate::World::set_environment_map`]), turned by
    /// `rotation` radians about +Y and scaled by `intensity`; the path tracer samples it by
    /// importance. A world without a map shows [`Environment::Sky`] instead.
    Map {
        /// Radians about +Y (what was at azimuth φ is seen at φ + rotation).
        rotation: f32,
        /// Radiance scale (1: the file's values).
        intensity: f32,
    },
}

const ZENITH: Vec3 = Vec3::new(0.12, 0.24, 0.55);
const HORIZON: Vec3 = Vec3::new(0.50, 0.56, 0.66);
const GROUND: Vec3 = Vec3::new(0.16, 0.145, 0.13);

impl Environment {
    /// Radiance from unit direction `dir` (linear RGB).
    #[inline]
    #[must_use]
    pub fn radiance(&self, dir: Vec3) -> Vec3 {
        match *self {
            Environment::Sky => {
                let y = dir.y;
                if y >= 0.0 {
                    HORIZON.lerp(ZENITH, y.sqrt())
                } else {
                    HORIZON.lerp(GROUND, (-y * 6.0).min(1.0))
                }
            }
            Environment::Uniform(c) => c,
            Environment::Axes => Vec3::splat(0.5) + dir * 0.5,
            Environment::Black => Vec3::ZERO,
            Environment::Map { .. } => Environment::Sky.radiance(dir),
        }
    }

    /// [`Environment::radiance`] with `map` for [`Environment::Map`].
    #[inline]
    #[must_use]
    pub fn radiance_with(&self, map: Option<&crate::envmap::EnvMap>, dir: Vec3) -> Vec3 {
        match (*self, map) {
            (Environment::Map { rotation, intensity }, Some(m)) => m.radiance(dir, rotation) * intensity,
            _ => self.radiance(dir),
        }
    }

    /// [`Environment::ambient`] with `map` for [`Environment::Map`].
    #[inline]
    #[must_use]
    pub fn ambient_with(&self, map: Option<&crate::envmap::EnvMap>, n: Vec3) -> Vec3 {
        match (*self, map) {
            (Environment::Map { rotation, intensity }, Some(m)) => m.ambient(n, rotation) * intensity,
            _ => self.ambient(n),
        }
    }

    /// An unoccluded ambient estimate for a surface with unit normal `n`: irradiance / pi, so
    /// that a Lambert surface of albedo `a` reflects `a * ambient(n)`. Exact for `Uniform` and
    /// `Axes` and `Black`; a sky/ground blend for `Sky`.
    #[inline]
    #[must_use]
    pub fn ambient(&self, n: Vec3) -> Vec3 {
        match *self {
            Environment::Sky => {
                let sky = HORIZON.lerp(ZENITH, 0.6);
                GROUND.lerp(sky, (0.5 + 0.5 * n.y).clamp(0.0, 1.0))
            }
            Environment::Uniform(c) => c,
            // The cosine-weighted mean of 0.5 + 0.5 d over the hemisphere about n.
            Environment::Axes => Vec3::splat(0.5) + n * (0.5 * 2.0 / 3.0),
            Environment::Black => Vec3::ZERO,
            Environment::Map { .. } => Environment::Sky.ambient(n),
        }
    }
}
