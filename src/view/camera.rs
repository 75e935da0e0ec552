//! The viewer's camera controller: orbit, pan, dolly, fly and frame, plus
//! lens settings. Angles in radians, distances in scene units (metres).

use glam::Vec3;
use kinema_trace::{Camera, CameraProjection};

/// Pitch stays this far from straight up or down, so `up` is defined.
const PITCH_LIMIT: f32 = 1.55;
/// Closest the orbit point may get to the eye: small enough to frame micrometre-sized scenes.
const MIN_DISTANCE: f32 = 1e-7;

/// An orbit camera: an eye at `distance` from `target`, placed by `yaw`
/// (about +Y) and `pitch`. Flying moves eye and target together.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrbitCamera {
    pub target: Vec3,
    pub yaw: f32,
    pub pitch: f32,
    pub distance: f32,
    /// Vertical field of view, radians.
    pub fov_y: f32,
    /// Lens radius in metres (0: pinhole).
    pub aperture: f32,
    /// Focus distance in metres.
    pub focus: f32,
    /// `Some(h)`: orthographic, the view `2h` metres high (FOV and lens unused).
    pub ortho_half_height: Option<f32>,
}

impl Default for OrbitCamera {
    fn default() -> Self {
        OrbitCamera {
            target: Vec3::ZERO,
            yaw: 0.5,
            pitch: -0.3,
            distance: 5.0,
            fov_y: 45f32.to_radians(),
            aperture: 0.0,
            focus: 5.0,
            ortho_half_height: None,
        }
    }
}

impl OrbitCamera {
    /// Unit vector from the eye towards the target.
    #[must_use]
    pub fn forward(&self) -> Vec3 {
        let (sy, cy) = self.yaw.sin_cos();
        let (sp, cp) = self.pitch.sin_cos();
        Vec3::new(-sy * cp, sp, -cy * cp)
    }

    /// Unit vector to the right of the view.
    #[must_use]
    pub fn right(&self) -> Vec3 {
        self.forward().cross(Vec3::Y).normalize_or(Vec3::X)
    }

    /// Unit up vector of the view (perpendicular to forward and right).
    #[must_use]
    pub fn up(&self) -> Vec3 {
        self.right().cross(self.forward())
    }

    /// Position of the eye.
    #[must_use]
    pub fn eye(&self) -> Vec3 {
        self.target - self.forward() * self.distance
    }

    /// Rotates around the target by pixel deltas (`scale` radians/pixel).
    pub fn orbit(&mut self, dx: f32, dy: f32, scale: f32) {
        self.yaw -= dx * scale;
        self.pitch = (self.pitch - dy * scale).clamp(-PITCH_LIMIT, PITCH_LIMIT);
    }

    /// Moves eye and target across the view plane so the point under the
    /// cursor follows it; `viewport_height` in the same pixels as the deltas.
    pub fn pan(&mut self, dx: f32, dy: f32, viewport_height: f32) {
        let per_pixel = 2.0 * self.view_half_height() / viewport_height.max(1.0);
        self.target += (-self.right() * dx + self.up() * dy) * per_pixel;
    }

    /// Half the height of the view at the target's distance, metres.
    #[must_use]
    pub fn view_half_height(&self) -> f32 {
        self.ortho_half_height.unwrap_or_else(|| self.distance * (self.fov_y * 0.5).tan())
    }

    /// Switches between perspective and orthographic, keeping the target's plane the same
    /// size on screen.
    pub fn set_orthographic(&mut self, on: bool) {
        if on != self.ortho_half_height.is_some() {
            self.ortho_half_height = on.then(|| (self.distance * (self.fov_y * 0.5).tan()).max(MIN_DISTANCE));
        }
    }

    /// Moves the eye towards the target by `steps` wheel notches
    /// (positive: closer), 10% of the distance per notch; an orthographic view zooms by as
    /// much.
    pub fn dolly(&mut self, steps: f32) {
        let f = 0.9f32.powf(steps);
        self.distance = (self.distance * f).max(MIN_DISTANCE);
        if let Some(h) = &mut self.ortho_half_height {
            *h = (*h * f).max(MIN_DISTANCE);
        }
    }

    /// Turns the view around the eye (first-person look) by pixel deltas.
    pub fn look(&mut self, dx: f32, dy: f32, scale: f32) {
        let eye = self.eye();
        self.orbit(dx, dy, scale);
        self.target = eye + self.forward() * self.distance;
    }

    /// Moves eye and target by `local` = (right, up, forward) units.
    pub fn fly(&mut self, local: Vec3) {
        self.target += self.right() * local.x + Vec3::Y * local.y + self.forward() * local.z;
    }

    /// Looks at a sphere of `radius` around `center` from the current
    /// direction at any scale (a non-finite sphere, or one smaller than [`MIN_DISTANCE`],
    /// frames the unit sphere).
    pub fn frame(&mut self, center: Vec3, radius: f32) {
        let (center, radius) = if center.is_finite() && radius.is_finite() && radius > MIN_DISTANCE {
            (center, radius)
        } else {
            (Vec3::ZERO, 1.0)
        };
        self.target = center;
        self.distance = radius / (self.fov_y * 0.5).sin().max(0.05) * 1.1;
        self.focus = self.distance;
        if let Some(h) = &mut self.ortho_half_height {
            *h = radius * 1.1;
        }
    }

    /// The tracer's camera for this view.
    #[must_use]
    pub fn to_trace(self) -> Camera {
        Camera {
            position: self.eye(),
            target: self.target,
            up: Vec3::Y,
            vfov: self.fov_y,
            aperture: self.aperture,
            focus_distance: self.focus,
            projection: match self.ortho_half_height {
                Some(half_height) => CameraProjection::Orthographic { half_height },
                None => CameraProjection::Perspective,
            },
        }
    }

    /// Takes position, direction and lens of a tracer camera (its roll is
    /// dropped: the orbit camera keeps +Y up).
    #[must_use]
    pub fn from_trace(c: &Camera) -> Self {
        let offset = c.target - c.position;
        let dir = offset.normalize_or(Vec3::NEG_Z);
        let distance = if offset.length().is_finite() { offset.length().max(MIN_DISTANCE) } else { 1.0 };
        OrbitCamera {
            target: c.position + dir * distance,
            yaw: (-dir.x).atan2(-dir.z),
            pitch: dir.y.clamp(-1.0, 1.0).asin().clamp(-PITCH_LIMIT, PITCH_LIMIT),
            distance,
            fov_y: c.vfov,
            aperture: c.aperture,
            focus: c.focus_distance,
            ortho_half_height: match c.projection {
                CameraProjection::Orthographic { half_height } => Some(half_height),
                CameraProjection::Perspective => None,
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn forward_matches_yaw_pitch() {
        let c = OrbitCamera { yaw: 0.0, pitch: 0.0, ..OrbitCamera::default() };
        assert!((c.forward() - Vec3::NEG_Z).length() < 1e-6);
        assert!((c.eye() - Vec3::new(0.0, 0.0, 5.0)).length() < 1e-5);
    }

    #[test]
    fn look_keeps_the_eye() {
        let mut c = OrbitCamera::default();
        let eye = c.eye();
        c.look(40.0, -10.0, 0.01);
        assert!((c.eye() - eye).length() < 1e-4);
    }

    #[test]
    fn frame_contains_the_sphere() {
        let mut c = OrbitCamera::default();
        c.frame(Vec3::ONE, 2.0);
        assert!(c.distance > 2.0);
        assert_eq!(c.target, Vec3::ONE);
        // A micrometre-sized scene is framed as closely as a metre-sized one.
        c.frame(Vec3::ONE, 1e-6);
        assert!(c.distance > 1e-6 && c.distance < 1e-5, "distance {}", c.distance);
        let back = OrbitCamera::from_trace(&c.to_trace());
        assert!((back.distance - c.distance).abs() < 1e-7, "round trip keeps the distance");
    }

    #[test]
    fn orthographic_view_keeps_its_size_and_zooms() {
        let mut c = OrbitCamera { distance: 4.0, fov_y: 90f32.to_radians(), ..OrbitCamera::default() };
        c.set_orthographic(true);
        assert!((c.view_half_height() - 4.0).abs() < 1e-5, "{}", c.view_half_height());
        c.dolly(1.0);
        assert!((c.view_half_height() - 3.6).abs() < 1e-5);
        let t = c.to_trace();
        assert_eq!(t.projection, CameraProjection::Orthographic { half_height: c.view_half_height() });
        assert_eq!(OrbitCamera::from_trace(&t).ortho_half_height, c.ortho_half_height);
        c.set_orthographic(false);
        assert_eq!(c.to_trace().projection, CameraProjection::Perspective);
    }

    #[test]
    fn trace_camera_round_trip() {
        let c = OrbitCamera { yaw: 0.7, pitch: -0.4, ..OrbitCamera::default() };
        let back = OrbitCamera::from_trace(&c.to_trace());
        assert!((back.eye() - c.eye()).length() < 1e-4);
        assert!((back.target - c.target).length() < 1e-4);
    }
}
