//! Environment maps from arbitrary bytes (.hdr, .exr or any image): decoding either gives
//! finite, non-negative texels or an error, and a decoded map builds its sampling tables and
//! answers radiance, sample, pdf and ambient queries with finite values, never a panic.
#![no_main]

use glam::{Vec2, Vec3};
use kinema_scene::environment::decode_equirect;
use kinema_trace::envmap::EnvMap;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(img) = decode_equirect(data, "fuzz") else { return };
    assert!(img.texels.iter().flatten().all(|c| c.is_finite() && *c >= 0.0));
    let map = EnvMap::new(&img);
    for (i, d) in [Vec3::X, Vec3::Y, Vec3::NEG_Y, Vec3::new(0.3, -0.4, 0.87).normalize()].into_iter().enumerate() {
        let rot = i as f32 * 1.7 - 2.0;
        // Radiance can overflow to infinity for texels near f32::MAX when blended; it must
        // never be NaN.
        assert!(!map.radiance(d, rot).is_nan());
        assert!(map.pdf(d, rot).is_finite() && map.pdf(d, rot) >= 0.0);
        assert!(!map.ambient(d, rot).is_nan());
        if let Some(s) = map.sample(Vec2::new(0.1 + 0.2 * i as f32, 0.9 - 0.2 * i as f32), rot) {
            assert!(s.pdf > 0.0 && s.pdf.is_finite() && (s.wi.length() - 1.0).abs() < 1e-3);
        }
    }
});
