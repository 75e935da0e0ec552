//! Equirectangular environment images for image-based lighting: Radiance `.hdr` (RGBE),
//! OpenEXR `.exr`, or any image the `image` crate reads, decoded to linear RGB floats with a
//! cap on their size. 8-bit images are taken as sRGB and linearised; float images as linear.
//!
//! The layout is the usual latitude-longitude one: the top row looks up (+Y), the bottom row
//! down, and the image's horizontal centre looks along -Z.

use crate::guard::catch_panic;
use std::path::Path;

/// Most texels an environment image may have (a 16384 x 4096 map is 64 Mi).
pub const MAX_ENV_TEXELS: u64 = 1 << 26;

/// A decoded environment image: `width * height` linear RGB texels, row-major from the top.
#[derive(Clone, Debug, PartialEq)]
pub struct EquirectImage {
    /// Texels per row (longitude).
    pub width: u32,
    /// Rows (latitude).
    pub height: u32,
    /// Linear RGB radiance per texel (W / (sr m²) up to the file's scale); never negative or
    /// non-finite (such texels are read as 0 and counted in `replaced`).
    pub texels: Vec<[f32; 3]>,
    /// Texels that were NaN, infinite or negative in the file and were set to 0.
    pub replaced: usize,
}

/// Why an environment image was refused. Every message names the file.
#[derive(Debug, thiserror::Error)]
pub enum EnvImageError {
    /// The file could not be read.
    #[error("{file}: cannot read the environment map: {source}")]
    Read {
        /// The file as given.
        file: String,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The bytes are not an image the decoders read, or are cut short.
    #[error("{file}: not a readable environment image (.hdr, .exr or an 8-bit image): {source}")]
    Decode {
        /// The file as given.
        file: String,
        /// The decoder's error.
        #[source]
        source: image::ImageError,
    },
    /// Its header declares more texels than [`MAX_ENV_TEXELS`], or no texels at all.
    #[error("{file}: environment map is {width}x{height} texels; it must have 1 to {MAX_ENV_TEXELS}")]
    Size {
        /// The file as given.
        file: String,
        /// Declared width.
        width: u32,
        /// Declared height.
        height: u32,
    },
    /// A decoder panicked (a bug in it, caught).
    #[error("{file}: the image decoder failed: {what}")]
    DecoderPanic {
        /// The file as given.
        file: String,
        /// The panic message.
        what: String,
    },
}

/// Reads and decodes the environment image at `path`.
///
/// # Errors
/// [`EnvImageError`]: unreadable, undecodable, truncated, too large or empty.
pub fn load_equirect(path: &Path) -> Result<EquirectImage, EnvImageError> {
    let file = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|source| EnvImageError::Read { file: file.clone(), source })?;
    decode_equirect(&bytes, &file)
}

/// Decodes an environment image from `bytes`; `file` names it in errors.
///
/// # Errors
/// As [`load_equirect`], less the read.
pub fn decode_equirect(bytes: &[u8], file: &str) -> Result<EquirectImage, EnvImageError> {
    let decode = |e: image::ImageError| EnvImageError::Decode { file: file.to_string(), source: e };
    let reader = || {
        image::ImageReader::new(std::io::Cursor::new(bytes))
            .with_guessed_format()
            .map_err(|e| decode(image::ImageError::IoError(e)))
    };
    let caught = catch_panic(|| -> Result<EquirectImage, EnvImageError> {
        let (width, height) = reader()?.into_dimensions().map_err(decode)?;
        let texels = u64::from(width) * u64::from(height);
        if texels == 0 || texels > MAX_ENV_TEXELS {
            return Err(EnvImageError::Size { file: file.to_string(), width, height });
        }
        let mut r = reader()?;
        let mut limits = image::Limits::default();
        // Room for the decoded image and one float copy of it.
        limits.max_alloc = Some(texels * 16 * 2);
        r.limits(limits);
        let img = r.decode().map_err(decode)?;
        Ok(to_linear(img))
    });
    caught.unwrap_or_else(|what| Err(EnvImageError::DecoderPanic { file: file.to_string(), what }))
}

/// Linear RGB texels of `img`: float images as they are, 8- and 16-bit ones through the sRGB
/// transfer function.
fn to_linear(img: image::DynamicImage) -> EquirectImage {
    let float = matches!(img, image::DynamicImage::ImageRgb32F(_) | image::DynamicImage::ImageRgba32F(_));
    let rgb = img.to_rgb32f();
    let (width, height) = rgb.dimensions();
    let mut replaced = 0;
    let texels = rgb
        .pixels()
        .map(|p| {
            p.0.map(|c| {
                let c = if float { c } else { srgb_to_linear(c) };
                if c.is_finite() && c >= 0.0 {
                    c
                } else {
                    replaced += 1;
                    0.0
                }
            })
        })
        .collect();
    // A texel with several bad channels counts once per channel; report texels.
    EquirectImage { width, height, texels, replaced: replaced.min(width as usize * height as usize) }
}

/// The sRGB electro-optical transfer function (IEC 61966-2-1): an encoded value in `[0, 1]`
/// to linear. The one copy in the project (kinema-trace's textures re-export it).
#[inline]
#[must_use]
pub fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.040_45 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hdr_bytes(w: u32, h: u32, f: impl Fn(u32, u32) -> [f32; 3]) -> Vec<u8> {
        let px: Vec<image::Rgb<f32>> =
            (0..h).flat_map(|y| (0..w).map(move |x| (x, y))).map(|(x, y)| image::Rgb(f(x, y))).collect();
        let mut out = Vec::new();
        image::codecs::hdr::HdrEncoder::new(&mut out).encode(&px, w as usize, h as usize).unwrap();
        out
    }

    #[test]
    fn hdr_and_exr_decode_to_linear_floats_and_png_is_linearised() {
        let bytes = hdr_bytes(8, 4, |x, y| [x as f32 * 2.0, y as f32 * 0.5, 100.0]);
        let img = decode_equirect(&bytes, "sky.hdr").unwrap();
        assert_eq!((img.width, img.height, img.replaced), (8, 4, 0));
        let t = img.texels[2 * 8 + 3];
        // RGBE keeps 8 bits of mantissa per channel, shared exponent.
        assert!((t[0] - 6.0).abs() < 0.5 && (t[1] - 1.0).abs() < 0.1 && (t[2] - 100.0).abs() < 1.0, "{t:?}");
        let exr = {
            let buf = image::Rgb32FImage::from_fn(4, 2, |x, _| image::Rgb([x as f32, 1e4, 0.25]));
            let mut out = std::io::Cursor::new(Vec::new());
            image::DynamicImage::ImageRgb32F(buf).write_to(&mut out, image::ImageFormat::OpenExr).unwrap();
            out.into_inner()
        };
        let img = decode_equirect(&exr, "sky.exr").unwrap();
        assert_eq!(img.texels[3], [3.0, 1e4, 0.25]);
        let png = {
            let buf = image::RgbImage::from_pixel(2, 1, image::Rgb([255, 128, 0]));
            let mut out = std::io::Cursor::new(Vec::new());
            buf.write_to(&mut out, image::ImageFormat::Png).unwrap();
            out.into_inner()
        };
        let img = decode_equirect(&png, "sky.png").unwrap();
        assert!((img.texels[0][1] - 0.2158).abs() < 1e-3, "sRGB 128 is 0.2158 linear: {:?}", img.texels[0]);
    }

    #[test]
    fn bad_files_are_refused_naming_the_file() {
        let bytes = hdr_bytes(16, 8, |_, _| [1.0; 3]);
        let truncated = decode_equirect(&bytes[..bytes.len() / 2], "cut.hdr").unwrap_err();
        assert!(truncated.to_string().starts_with("cut.hdr: "), "{truncated}");
        let not_image = decode_equirect(b"this is not an image at all", "notes.hdr").unwrap_err();
        assert!(matches!(not_image, EnvImageError::Decode { .. }), "{not_image}");
        // A Radiance header claiming 100000 x 100000 texels is refused before any decoding.
        let huge = b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 100000 +X 100000\n".to_vec();
        let e = decode_equirect(&huge, "huge.hdr").unwrap_err();
        assert!(matches!(e, EnvImageError::Size { width: 100000, height: 100000, .. }), "{e}");
        let missing = load_equirect(Path::new("/nonexistent/sky.exr")).unwrap_err();
        assert!(missing.to_string().contains("/nonexistent/sky.exr: cannot read"), "{missing}");
    }

    /// Truncations and byte flips of valid .hdr and .exr files: every one is decoded or
    /// refused with an error, none brings the process down (a decoder panic is caught and
    /// reported as [`EnvImageError::DecoderPanic`]).
    #[test]
    fn mutated_files_never_escape_as_panics() {
        let hdr = hdr_bytes(24, 12, |x, y| [x as f32, y as f32, 0.5]);
        let exr = {
            let buf = image::Rgb32FImage::from_fn(24, 12, |x, y| image::Rgb([x as f32, y as f32, 2.0]));
            let mut out = std::io::Cursor::new(Vec::new());
            image::DynamicImage::ImageRgb32F(buf).write_to(&mut out, image::ImageFormat::OpenExr).unwrap();
            out.into_inner()
        };
        let mut state = 0x9e37_79b9u32;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 17;
            state ^= state << 5;
            state
        };
        let (mut decoded, mut refused, mut caught) = (0, 0, 0);
        for original in [&hdr, &exr] {
            for cut in (0..original.len()).step_by(7) {
                match decode_equirect(&original[..cut], "cut") {
                    Ok(_) => decoded += 1,
                    Err(EnvImageError::DecoderPanic { .. }) => caught += 1,
                    Err(_) => refused += 1,
                }
            }
            for _ in 0..300 {
                let mut bytes = original.clone();
                for _ in 0..1 + next() % 4 {
                    let i = next() as usize % bytes.len();
                    bytes[i] ^= 1 << (next() % 8);
                }
                match decode_equirect(&bytes, "flipped") {
                    Ok(img) => {
                        assert!(img.texels.iter().flatten().all(|c| c.is_finite() && *c >= 0.0));
                        decoded += 1;
                    }
                    Err(EnvImageError::DecoderPanic { .. }) => caught += 1,
                    Err(_) => refused += 1,
                }
            }
        }
        assert!(decoded > 0 && refused > 0, "decoded {decoded}, refused {refused}, caught {caught}");
    }
}
