//! Sampler values against values worked out by hand from the glTF spec.

use glam::{Quat, Vec3};
use kinema_anim::{slerp_shortest, Curve};
use kinema_scene::Interpolation::{CubicSpline, Linear, Step};

fn scalar(interp: kinema_scene::Interpolation, times: &[f32], values: &[f32]) -> Curve<f32> {
    Curve::new(interp, times.to_vec(), values.to_vec(), 1).expect("valid curve")
}

fn close(a: f32, b: f32, eps: f32) {
    assert!((a - b).abs() <= eps, "{a} vs {b}");
}

#[test]
fn step_holds_the_key_until_the_next() {
    let c = scalar(Step, &[0.0, 1.0, 2.0], &[1.0, 5.0, 3.0]);
    assert_eq!(c.sample(-1.0), 1.0);
    assert_eq!(c.sample(0.0), 1.0);
    assert_eq!(c.sample(0.5), 1.0);
    assert_eq!(c.sample(1.0), 5.0, "exactly on a key takes that key");
    assert_eq!(c.sample(1.999), 5.0);
    assert_eq!(c.sample(2.0), 3.0);
    assert_eq!(c.sample(7.0), 3.0);
}

#[test]
fn linear_between_and_on_keys() {
    let c = scalar(Linear, &[0.0, 1.0, 3.0], &[1.0, 5.0, 3.0]);
    assert_eq!(c.sample(0.0), 1.0);
    close(c.sample(0.25), 2.0, 1e-6);
    assert_eq!(c.sample(1.0), 5.0);
    close(c.sample(2.0), 4.0, 1e-6);
    assert_eq!(c.sample(3.0), 3.0);
    assert_eq!(c.sample(-5.0), 1.0, "before the first key: first value");
    assert_eq!(c.sample(50.0), 3.0, "after the last key: last value");
    assert_eq!(c.sample(f32::NAN), 1.0);
}

#[test]
fn cubic_spline_scales_tangents_by_the_interval() {
    // Keys at 0 s and 2 s (dt = 2): v0 = 0, out-tangent b0 = 1; v1 = 1,
    // in-tangent a1 = 0. At s = 0.5: h00 = 0.5, h10 = 0.125, h01 = 0.5,
    // h11 = -0.125, so p = 0.125 * 2 * 1 + 0.5 * 1 = 0.75.
    let c = scalar(CubicSpline, &[0.0, 2.0], &[9.0, 0.0, 1.0, 0.0, 1.0, 9.0]);
    close(c.sample(1.0), 0.75, 1e-6);
    // s = 0.25: h00 = 0.84375, h10 = 0.140625, h01 = 0.15625, h11 = -0.046875
    // p = 0.140625 * 2 + 0.15625 = 0.4375.
    close(c.sample(0.5), 0.4375, 1e-6);
    assert_eq!(c.sample(0.0), 0.0, "on a key: the value, not a tangent");
    assert_eq!(c.sample(2.0), 1.0);
    assert_eq!(c.sample(-1.0), 0.0);
    assert_eq!(c.sample(3.0), 1.0);
}

#[test]
fn cubic_spline_with_zero_tangents_is_smoothstep() {
    let v = [Vec3::ZERO, Vec3::ZERO, Vec3::ZERO, Vec3::ZERO, Vec3::new(2.0, 4.0, -2.0), Vec3::ZERO];
    let c = Curve::new(CubicSpline, vec![1.0, 2.0], v.to_vec(), 1).unwrap();
    // s = 0.3: 3 s^2 - 2 s^3 = 0.27 - 0.054 = 0.216.
    let p = c.sample(1.3);
    assert!((p - Vec3::new(2.0, 4.0, -2.0) * 0.216).length() < 1e-5, "{p}");
}

#[test]
fn duplicate_key_times_jump_and_are_right_continuous() {
    let c = scalar(Linear, &[0.0, 1.0, 1.0, 2.0], &[0.0, 10.0, 20.0, 30.0]);
    close(c.sample(0.5), 5.0, 1e-5);
    close(c.sample(0.999), 9.99, 1e-3);
    assert_eq!(c.sample(1.0), 20.0, "the later of two keys at the same time wins");
    close(c.sample(1.5), 25.0, 1e-5);
    let s = scalar(Step, &[0.0, 0.0], &[1.0, 2.0]);
    assert_eq!(s.sample(0.0), 2.0);
    assert_eq!(s.sample(-0.1), 1.0);
}

#[test]
fn single_key_is_constant() {
    for interp in [Step, Linear] {
        let c = scalar(interp, &[0.5], &[4.0]);
        for t in [-1.0, 0.0, 0.5, 0.7, 100.0] {
            assert_eq!(c.sample(t), 4.0);
        }
    }
    let c = scalar(CubicSpline, &[0.5], &[1.0, 4.0, 2.0]);
    assert_eq!(c.sample(0.0), 4.0);
    assert_eq!(c.sample(9.0), 4.0);
}

#[test]
fn microsecond_intervals() {
    let c = scalar(Linear, &[0.0, 1e-6, 2e-6], &[0.0, 1.0, 3.0]);
    close(c.sample(0.5e-6), 0.5, 1e-3);
    assert_eq!(c.sample(1e-6), 1.0);
    close(c.sample(1.5e-6), 2.0, 2e-3);
    // Near 1000 s, f32 spacing is 6e-5 s: keys 1e-6 apart collapse to one
    // time or stay ordered; both must be accepted and sample finitely.
    let t0 = 1000.0f32;
    let c = scalar(Linear, &[t0, t0 + 1e-6], &[0.0, 1.0]);
    assert!(c.sample(t0).is_finite());
    let cubic = scalar(CubicSpline, &[0.0, 1e-6], &[0.0, 0.0, 1e6, 1e6, 1.0, 0.0]);
    let mid = cubic.sample(0.5e-6);
    assert!(mid.is_finite() && mid > 0.0 && mid < 1.0, "{mid}");
}

fn angle_between(a: Quat, b: Quat) -> f32 {
    2.0 * a.dot(b).abs().min(1.0).acos()
}

#[test]
fn linear_rotation_is_normalised_slerp() {
    let a = Quat::IDENTITY;
    let b = Quat::from_rotation_y(std::f32::consts::FRAC_PI_2);
    let c = Curve::new(Linear, vec![0.0, 1.0], vec![a, b], 1).unwrap();
    let mid = c.sample(0.5);
    assert!(angle_between(mid, Quat::from_rotation_y(std::f32::consts::FRAC_PI_4)) < 1e-5);
    let q = c.sample(0.3);
    assert!((q.length() - 1.0).abs() < 1e-6);
    // Slerp has constant angular speed: 0.3 of 90 degrees.
    assert!(angle_between(q, Quat::from_rotation_y(0.3 * std::f32::consts::FRAC_PI_2)) < 1e-5);
}

#[test]
fn antipodal_quaternions_take_the_short_way() {
    let a = Quat::IDENTITY;
    // -R(90 deg about Z): the same rotation as R(90), stored antipodally.
    let b = -Quat::from_rotation_z(std::f32::consts::FRAC_PI_2);
    let c = Curve::new(Linear, vec![0.0, 1.0], vec![a, b], 1).unwrap();
    let mid = c.sample(0.5);
    assert!(angle_between(mid, Quat::from_rotation_z(std::f32::consts::FRAC_PI_4)) < 1e-5, "{mid}");
    // q and -q: no motion at all.
    let q = Quat::from_rotation_x(1.0);
    let same = slerp_shortest(q, -q, 0.5);
    assert!(angle_between(same, q) < 1e-5);
    assert!((same.length() - 1.0).abs() < 1e-6);
}

#[test]
fn cubic_rotation_is_normalised() {
    let z = Quat::from_xyzw(0.0, 0.0, 0.0, 0.0);
    let a = Quat::IDENTITY;
    let b = Quat::from_rotation_x(1.0);
    let c = Curve::new(CubicSpline, vec![0.0, 1.0], vec![z, a, z, z, b, z], 1).unwrap();
    for t in [0.1, 0.5, 0.9] {
        let q = c.sample(t);
        assert!((q.length() - 1.0).abs() < 1e-6);
    }
    // Zero tangents: components follow smoothstep, so at s = 0.5 the
    // quaternion is normalise((a + b) / 2), the half-angle rotation.
    assert!(angle_between(c.sample(0.5), Quat::from_rotation_x(0.5)) < 1e-5);
}

#[test]
fn weights_curve_samples_every_target() {
    let c = Curve::new(Linear, vec![0.0, 2.0], vec![0.0, 1.0, 1.0, 0.0], 2).unwrap();
    let mut out = [0.0; 2];
    c.sample_into(0.5, &mut out);
    assert!((out[0] - 0.25).abs() < 1e-6 && (out[1] - 0.75).abs() < 1e-6, "{out:?}");
    let cubic =
        Curve::new(CubicSpline, vec![0.0, 1.0], vec![0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 2.0, 0.0, 0.0], 2)
            .unwrap();
    cubic.sample_into(0.5, &mut out);
    assert!((out[0] - 0.5).abs() < 1e-6 && (out[1] - 1.0).abs() < 1e-6, "{out:?}");
}
