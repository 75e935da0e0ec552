//! One animated file from a frame range: GIF and APNG through well-kept encoders (`image`'s
//! GIF encoder with NeuQuant palettes, the `png` crate's APNG writer), MP4 (and other video
//! containers) through an `ffmpeg` on PATH. Frames stream in one at a time; the file is
//! written under a temporary name and renamed when the last frame is in.

use super::output::temp_path;
use anyhow::{bail, Context};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};

/// What `--out`'s extension asks for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OutputKind {
    /// One PNG per frame (`OUT_0007.png`), with sidecars for a sequence.
    Png,
    /// An animated GIF (256-colour palette per frame).
    Gif,
    /// An animated PNG (lossless).
    Apng,
    /// A video encoded by ffmpeg (`.mp4`, `.mkv`, `.webm`, `.mov`).
    Video,
}

impl OutputKind {
    /// The kind for `out`'s extension (case-insensitive); PNG for anything else.
    pub fn of(out: &Path) -> OutputKind {
        let ext = out.extension().map(|e| e.to_string_lossy().to_ascii_lowercase()).unwrap_or_default();
        match ext.as_str() {
            "gif" => OutputKind::Gif,
            "apng" => OutputKind::Apng,
            "mp4" | "mkv" | "webm" | "mov" => OutputKind::Video,
            _ => OutputKind::Png,
        }
    }

    /// True for the kinds that hold a whole range in one file.
    pub fn is_animated(self) -> bool {
        self != OutputKind::Png
    }
}

/// An animated file being written.
pub struct AnimatedWriter {
    path: PathBuf,
    tmp: PathBuf,
    size: (u32, u32),
    sink: Sink,
}

enum Sink {
    Gif(Box<image::codecs::gif::GifEncoder<BufWriter<File>>>, image::Delay),
    Apng(Box<png::Writer<BufWriter<File>>>),
    Video(Child),
}

/// The frame delay as the rational APNG stores (two u16s): 1/fps seconds.
fn apng_delay(fps: f32) -> (u16, u16) {
    let den = (fps * 1000.0).round();
    if den >= 1.0 && den <= f32::from(u16::MAX) {
        (1000, den as u16)
    } else {
        (1, fps.round().clamp(1.0, f32::from(u16::MAX)) as u16)
    }
}

/// Whether `ffmpeg` runs (checked before a render starts, so a missing tool fails at once).
///
/// # Errors
/// ffmpeg is not on PATH or does not run.
pub fn check_ffmpeg() -> anyhow::Result<()> {
    match Command::new("ffmpeg").arg("-version").stdout(Stdio::null()).stderr(Stdio::null()).status() {
        Ok(s) if s.success() => Ok(()),
        Ok(s) => bail!("ffmpeg -version failed ({s}); video output needs a working ffmpeg"),
        Err(e) => bail!(
            "video output (.mp4, .mkv, .webm, .mov) needs ffmpeg on PATH, which was not found ({e}); \
             install it (for example `apt-get install ffmpeg`) or write .gif, .apng or PNG frames"
        ),
    }
}

impl AnimatedWriter {
    /// Starts `path` for `frames` frames of `width x height` at `fps`.
    ///
    /// # Errors
    /// The file cannot be created, the encoder refuses the settings, or ffmpeg does not start.
    pub fn create(
        path: &Path,
        kind: OutputKind,
        width: u32,
        height: u32,
        frames: u32,
        fps: f32,
    ) -> anyhow::Result<Self> {
        let tmp = temp_path(path);
        let file = || -> anyhow::Result<BufWriter<File>> {
            Ok(BufWriter::new(File::create(&tmp).with_context(|| format!("cannot create {}", tmp.display()))?))
        };
        let sink = match kind {
            OutputKind::Gif => {
                let mut enc = image::codecs::gif::GifEncoder::new_with_speed(file()?, 1);
                enc.set_repeat(image::codecs::gif::Repeat::Infinite).context("GIF encoder")?;
                let ms = (1000.0 / fps).round().max(1.0) as u32;
                Sink::Gif(Box::new(enc), image::Delay::from_numer_denom_ms(ms, 1))
            }
            OutputKind::Apng => {
                let mut enc = png::Encoder::new(file()?, width, height);
                enc.set_color(png::ColorType::Rgba);
                enc.set_depth(png::BitDepth::Eight);
                enc.set_animated(frames, 0).context("APNG encoder")?;
                let (num, den) = apng_delay(fps);
                enc.set_frame_delay(num, den).context("APNG encoder")?;
                Sink::Apng(Box::new(enc.write_header().context("APNG header")?))
            }
            OutputKind::Video => Sink::Video(spawn_ffmpeg(&tmp, path, width, height, fps)?),
            OutputKind::Png => bail!("PNG sequences are not one animated file"),
        };
        Ok(AnimatedWriter { path: path.to_path_buf(), tmp, size: (width, height), sink })
    }

    /// Appends one RGBA8 frame of the size given at creation.
    ///
    /// # Errors
    /// The encoder or ffmpeg fails, or the disk is full.
    pub fn push(&mut self, rgba: Vec<u8>) -> anyhow::Result<()> {
        let (w, h) = self.size;
        match &mut self.sink {
            Sink::Gif(enc, delay) => {
                let img = image::RgbaImage::from_raw(w, h, rgba).context("frame size")?;
                enc.encode_frame(image::Frame::from_parts(img, 0, 0, *delay)).context("GIF frame")
            }
            Sink::Apng(writer) => writer.write_image_data(&rgba).context("APNG frame"),
            Sink::Video(child) => {
                let stdin = child.stdin.as_mut().context("ffmpeg's input is closed")?;
                stdin.write_all(&rgba).context("ffmpeg stopped reading frames (see its message above)")
            }
        }
    }

    /// Finishes the file and renames it into place.
    ///
    /// # Errors
    /// The encoder or ffmpeg fails, or the rename does.
    pub fn finish(self) -> anyhow::Result<()> {
        let AnimatedWriter { path, tmp, sink, .. } = self;
        let done = match sink {
            Sink::Gif(enc, _) => {
                // The GIF encoder writes its trailer and flushes when dropped, swallowing
                // errors: check the trailer is on disk instead.
                drop(enc);
                gif_is_whole(&tmp)
            }
            Sink::Apng(writer) => writer.finish().context("APNG"),
            Sink::Video(mut child) => {
                drop(child.stdin.take());
                match child.wait() {
                    Ok(s) if s.success() => Ok(()),
                    Ok(s) => Err(anyhow::anyhow!("ffmpeg failed ({s})")),
                    Err(e) => Err(anyhow::Error::new(e).context("ffmpeg")),
                }
            }
        };
        let done = done.and_then(|()| {
            std::fs::rename(&tmp, &path).with_context(|| format!("cannot rename into {}", path.display()))
        });
        if done.is_err() {
            let _ = std::fs::remove_file(&tmp);
        }
        done.with_context(|| format!("cannot write {}", path.display()))
    }
}

/// Whether the GIF at `path` ends with its trailer (0x3B), synced to disk.
fn gif_is_whole(path: &Path) -> anyhow::Result<()> {
    let bytes = std::fs::read(path).with_context(|| format!("cannot read back {}", path.display()))?;
    anyhow::ensure!(bytes.last() == Some(&0x3B), "the GIF was not written whole (disk full?)");
    File::open(path).and_then(|f| f.sync_all()).context("cannot sync the GIF")
}

/// ffmpeg reading raw RGBA frames on stdin and writing H.264 (yuv420p, even sizes padded) or
/// the container's default codec, into `tmp` in the format `path`'s extension names.
fn spawn_ffmpeg(tmp: &Path, path: &Path, width: u32, height: u32, fps: f32) -> anyhow::Result<Child> {
    check_ffmpeg()?;
    let format = match OutputKind::of(path) {
        OutputKind::Video => path.extension().map(|e| e.to_string_lossy().to_ascii_lowercase()).unwrap_or_default(),
        _ => "mp4".into(),
    };
    let format = if format == "mkv" { "matroska".to_string() } else { format };
    let mut cmd = Command::new("ffmpeg");
    cmd.args(["-hide_banner", "-loglevel", "error", "-y", "-f", "rawvideo", "-pix_fmt", "rgba"])
        .args(["-s", &format!("{width}x{height}"), "-framerate", &format!("{fps}"), "-i", "-"])
        .args(["-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", "-pix_fmt", "yuv420p"]);
    if format == "mp4" || format == "mov" {
        cmd.args(["-movflags", "+faststart"]);
    }
    cmd.args(["-f", &format]).arg(tmp).stdin(Stdio::piped()).stdout(Stdio::null());
    cmd.spawn().context("cannot start ffmpeg")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kinds_follow_the_extension() {
        assert_eq!(OutputKind::of(Path::new("a.GIF")), OutputKind::Gif);
        assert_eq!(OutputKind::of(Path::new("a.apng")), OutputKind::Apng);
        assert_eq!(OutputKind::of(Path::new("x/a.mp4")), OutputKind::Video);
        assert_eq!(OutputKind::of(Path::new("a.png")), OutputKind::Png);
        assert_eq!(OutputKind::of(Path::new("a")), OutputKind::Png);
        assert!(!OutputKind::Png.is_animated() && OutputKind::Gif.is_animated());
    }

    #[test]
    fn apng_delays_are_one_over_fps() {
        assert_eq!(apng_delay(24.0), (1000, 24000));
        assert_eq!(apng_delay(29.97), (1000, 29970));
        assert_eq!(apng_delay(120.0), (1, 120));
    }
}
