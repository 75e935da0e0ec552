//! Animation sampling from arbitrary keyframes: curve construction either
//! validates or errors; sampling at any time (NaN and infinities included)
//! never panics, and a curve of finite values samples to finite values at
//! finite times.
#![no_main]

use glam::{Quat, Vec3};
use kinema_anim::Curve;
use kinema_scene::Interpolation;
use libfuzzer_sys::fuzz_target;

fn floats(data: &[u8]) -> Vec<f32> {
    data.chunks_exact(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect()
}

fn probe_times(times: &[f32], extra: &[f32]) -> Vec<f32> {
    let mut t: Vec<f32> = times.to_vec();
    t.extend(times.windows(2).map(|w| 0.5 * (w[0] + w[1])));
    t.extend(extra);
    t.extend([f32::NAN, f32::INFINITY, f32::NEG_INFINITY, -1.0, 0.0, 1e30]);
    t
}

fuzz_target!(|data: &[u8]| {
    if data.len() < 4 {
        return;
    }
    let interpolation = match data[0] % 3 {
        0 => Interpolation::Step,
        1 => Interpolation::Linear,
        _ => Interpolation::CubicSpline,
    };
    let keys = (data[1] as usize % 16) + 1;
    let per_key = if interpolation == Interpolation::CubicSpline { 3 } else { 1 };
    let f = floats(&data[2..]);
    if f.len() < keys {
        return;
    }
    let mut times: Vec<f32> = f[..keys].to_vec();
    if data[0] & 0x80 != 0 {
        times.sort_by(f32::total_cmp);
    }
    let rest = &f[keys..];
    let extra: Vec<f32> = rest.iter().rev().take(4).copied().collect();
    let probes = probe_times(&times, &extra);
    // Overflow is legitimate for huge inputs; finiteness is asserted only
    // when every input is of moderate size.
    let moderate = |v: &[f32]| v.iter().all(|x| x.abs() < 1e6);
    let scalars: Vec<f32> = rest.iter().copied().take(keys * per_key).collect();
    let bounded = moderate(&scalars) && moderate(&times);
    if let Ok(c) = Curve::new(interpolation, times.clone(), scalars, 1) {
        for &t in &probes {
            let v: f32 = c.sample(t);
            assert!(!(bounded && t.is_finite()) || v.is_finite(), "{v} at {t}");
        }
    }
    let vecs: Vec<Vec3> = rest.chunks_exact(3).map(|c| Vec3::new(c[0], c[1], c[2])).take(keys * per_key).collect();
    if let Ok(c) = Curve::new(interpolation, times.clone(), vecs, 1) {
        for &t in &probes {
            let _: Vec3 = c.sample(t);
        }
    }
    let quats: Vec<Quat> =
        rest.chunks_exact(4).map(|c| Quat::from_xyzw(c[0], c[1], c[2], c[3])).take(keys * per_key).collect();
    let bounded = moderate(&times) && quats.iter().all(|q| moderate(&q.to_array()));
    if let Ok(c) = Curve::new(interpolation, times, quats, 1) {
        for &t in &probes {
            let q: Quat = c.sample(t);
            assert!(!(bounded && t.is_finite()) || q.is_finite(), "{q:?} at {t}");
        }
    }
});
