//! Bilinear texture lookups with wrap modes and sRGB decode.

use glam::{Vec2, Vec4};
use kinema_scene::{Texture, Wrap};
use std::sync::OnceLock;

/// The sRGB transfer function, decoded for each 8-bit value.
fn srgb_table() -> &'static [f32; 256] {
    static TABLE: OnceLock<[f32; 256]> = OnceLock::new();
    TABLE.get_or_init(|| std::array::from_fn(|i| srgb_to_linear(i as f32 / 255.0)))
}

/// sRGB-encoded value in `[0, 1]` to linear (the one copy, shared with environment maps).
pub use kinema_scene::environment::srgb_to_linear;

/// Linear value to sRGB-encoded, clamped to `[0, 1]`.
#[inline]
#[must_use]
pub fn linear_to_srgb(c: f32) -> f32 {
    let c = c.clamp(0.0, 1.0);
    if c <= 0.003_130_8 {
        c * 12.92
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

fn wrap(i: i64, n: u32, mode: Wrap) -> usize {
    let n = i64::from(n);
    let j = match mode {
        Wrap::Repeat => i.rem_euclid(n),
        Wrap::ClampToEdge => i.clamp(0, n - 1),
        Wrap::MirroredRepeat => {
            let m = i.rem_euclid(2 * n);
            if m < n {
                m
            } else {
                2 * n - 1 - m
            }
        }
    };
    j as usize
}

fn texel(t: &Texture, x: usize, y: usize, srgb: bool) -> Vec4 {
    let i = (y * t.width as usize + x) * 4;
    let Some(px) = t.rgba8.get(i..i + 4) else { return Vec4::ONE };
    let lut = srgb_table();
    let c = |b: u8| if srgb { lut[b as usize] } else { f32::from(b) / 255.0 };
    Vec4::new(c(px[0]), c(px[1]), c(px[2]), f32::from(px[3]) / 255.0)
}

/// The texture at `uv` (glTF convention: v down from the top row), bilinearly filtered
/// between texel centres after wrapping. With `srgb`, RGB are decoded to linear before
/// filtering; alpha is always linear. A texture with no texels, or whose data is short,
/// reads as white; non-finite `uv` reads texel (0, 0).
#[must_use]
pub fn sample(t: &Texture, uv: Vec2, srgb: bool) -> Vec4 {
    if t.width == 0 || t.height == 0 {
        return Vec4::ONE;
    }
    let uv = if uv.is_finite() { uv } else { Vec2::ZERO };
    let x = f64::from(uv.x) * f64::from(t.width) - 0.5;
    let y = f64::from(uv.y) * f64::from(t.height) - 0.5;
    let (x0, y0) = (x.floor(), y.floor());
    let (fx, fy) = ((x - x0) as f32, (y - y0) as f32);
    let (x0, y0) = (x0 as i64, y0 as i64);
    let xs = [wrap(x0, t.width, t.wrap_s), wrap(x0 + 1, t.width, t.wrap_s)];
    let ys = [wrap(y0, t.height, t.wrap_t), wrap(y0 + 1, t.height, t.wrap_t)];
    let top = texel(t, xs[0], ys[0], srgb).lerp(texel(t, xs[1], ys[0], srgb), fx);
    let bottom = texel(t, xs[0], ys[1], srgb).lerp(texel(t, xs[1], ys[1], srgb), fx);
    top.lerp(bottom, fy)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tex(px: &[[u8; 4]], w: u32, wrap: Wrap) -> Texture {
        Texture {
            name: None,
            width: w,
            height: px.len() as u32 / w,
            rgba8: px.iter().flatten().copied().collect(),
            wrap_s: wrap,
            wrap_t: wrap,
        }
    }

    #[test]
    fn bilinear_between_centres_and_srgb_decode() {
        let t = tex(&[[0, 0, 0, 255], [255, 255, 255, 255]], 2, Wrap::ClampToEdge);
        assert_eq!(sample(&t, Vec2::new(0.25, 0.5), false).x, 0.0);
        assert!((sample(&t, Vec2::new(0.5, 0.5), false).x - 0.5).abs() < 1e-6);
        assert!((sample(&t, Vec2::new(0.75, 0.5), true).x - 1.0).abs() < 1e-6);
        let mid = tex(&[[188, 188, 188, 255]], 1, Wrap::Repeat);
        assert!((sample(&mid, Vec2::new(3.3, -1.2), true).x - 0.5).abs() < 0.01);
        assert_eq!(sample(&mid, Vec2::splat(f32::NAN), false).w, 1.0);
    }

    #[test]
    fn wrap_modes() {
        assert_eq!(wrap(-1, 4, Wrap::Repeat), 3);
        assert_eq!(wrap(-1, 4, Wrap::ClampToEdge), 0);
        assert_eq!(wrap(-1, 4, Wrap::MirroredRepeat), 0);
        assert_eq!(wrap(5, 4, Wrap::MirroredRepeat), 2);
        assert!((linear_to_srgb(srgb_to_linear(0.3)) - 0.3).abs() < 1e-5);
    }
}
