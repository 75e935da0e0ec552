//! Environment maps written by an independent encoder (`fuzz/seeds/env/gen_env_seeds.py`,
//! from the Radiance and OpenEXR specifications): flat and RLE `.hdr`, float and half
//! uncompressed `.exr`. Each decodes to the sky the script wrote, texel for texel within the
//! formats' precision.

use kinema_scene::environment::load_equirect;
use std::path::Path;

/// The script's sky at texel `(x, y)` of a `w x h` map.
fn sky(x: u32, y: u32, w: u32, h: u32) -> [f32; 3] {
    let t = (y as f32 + 0.5) / h as f32;
    let sun = if (x, y) == (w * 2 / 3, h / 4) { 50.0 } else { 0.0 };
    [0.2 + t + sun, 0.3 + 0.5 * t + sun, 0.9 - 0.4 * t + sun]
}

#[test]
fn independently_written_maps_decode_to_their_texels() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/env");
    // RGBE keeps 8 mantissa bits per channel under a shared exponent; half floats 11 bits.
    for (name, (w, h), tolerance) in [
        ("sky_flat_16x8.hdr", (16, 8), 1.0 / 128.0),
        ("sky_rle_32x16.hdr", (32, 16), 1.0 / 128.0),
        ("sky_float_16x8.exr", (16, 8), 1e-6),
        ("sky_half_8x4.exr", (8, 4), 1.0 / 1024.0),
    ] {
        let img = load_equirect(&dir.join(name)).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!((img.width, img.height, img.replaced), (w, h, 0), "{name}");
        for y in 0..h {
            for x in 0..w {
                let (got, want) = (img.texels[(y * w + x) as usize], sky(x, y, w, h));
                for c in 0..3 {
                    let err = (got[c] - want[c]).abs() / want[c].max(1.0);
                    assert!(err <= tolerance, "{name} texel ({x}, {y}) channel {c}: {} vs {}", got[c], want[c]);
                }
            }
        }
    }
}
