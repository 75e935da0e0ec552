//! A sequence's files: each frame's PNG and its stats sidecar, written under a temporary name
//! and renamed when complete (a killed render leaves no truncated file under a final name),
//! and the check `--resume` makes before it skips a frame.

use super::shard::{Shard, ShardOrder};
use crate::cli::frame_row::FrameRow;
use anyhow::Context;
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::{Path, PathBuf};

/// The sidecar format's name and version (`schema` in every sidecar).
pub const SIDECAR_SCHEMA: &str = "kinema-frame/2";

/// What a sequence renders: everything a frame's image depends on, so a sidecar written for
/// other settings is never taken for a finished frame of this job.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Job {
    /// The scene file as given, or `default` for the embedded scene.
    pub scene: String,
    /// CRC-32 of the scene file's bytes (0 for the embedded scene).
    pub scene_crc32: u32,
    /// Image size in pixels.
    pub size: [u32; 2],
    /// Render mode (whitted, path, ...).
    pub mode: String,
    /// Samples per pixel.
    pub spp: u32,
    /// Image seed.
    pub seed: u64,
    /// Maximum bounces.
    pub max_depth: u32,
    /// Exposure in stops.
    pub exposure: f32,
    /// Clip as given on the command line (`first` when omitted).
    pub clip: String,
    /// glTF camera index, or none for the scene's first camera / the framing camera.
    pub camera: Option<usize>,
    /// Frames per second (frame i is at i / fps seconds).
    pub fps: f32,
    /// The whole range `[A, B)` over all shards.
    pub range: [u32; 2],
    /// BLAS update policy and builder (they change timings, never the image).
    pub policy: String,
    /// BLAS builder preset.
    pub builder: String,
    /// The crowd, `N clip=C phases=K` (absent without `--crowd`, so a lone scene's job id is
    /// what it was before crowds).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub crowd: Option<String>,
    /// The `--overlay` drawn (absent without one, so a plain job's id is what it was).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub overlay: Option<String>,
    /// `--vertices` when not the exact f32 (it changes the image; absent otherwise, so an
    /// exact job's id is what it was).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vertices: Option<String>,
    /// The `--env` map (file, CRC-32, rotation, intensity; absent without one).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub env: Option<String>,
    /// The `--morph` weights set by hand (absent without any).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub morph: Option<String>,
    /// The `--clip-offset` shifts (absent without any).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub clip_offset: Option<String>,
}

impl Job {
    /// A short stable id of the job (hex CRC-32 of its JSON), shared by every shard's sidecars.
    pub fn id(&self) -> String {
        let json = serde_json::to_vec(self).unwrap_or_default();
        format!("{:08x}", crc32fast::hash(&json))
    }
}

/// Everything known about one finished frame, written beside its PNG as `OUT_0007.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Sidecar {
    /// [`SIDECAR_SCHEMA`].
    pub schema: String,
    /// Frame number.
    pub frame: u32,
    /// The PNG's file name (same folder).
    pub image: String,
    /// The PNG's size in bytes.
    pub image_bytes: u64,
    /// CRC-32 of the PNG's bytes.
    pub image_crc32: u32,
    /// [`Job::id`] of the job.
    pub job_id: String,
    /// The job's settings.
    pub job: Job,
    /// The shard that rendered the frame and how the range was split.
    pub shard: Shard,
    /// Contiguous or strided.
    pub shard_order: ShardOrder,
    /// Stage times and counts (`present_ms`: encoding and writing the PNG).
    pub record: FrameRow,
    /// Wall-clock time of the whole frame (update, trace, write), ms.
    pub wall_ms: f64,
    /// CPU time of the process over the frame (all threads), ms; none where unavailable.
    pub cpu_ms: Option<f64>,
    /// Worker threads that traced.
    pub threads: usize,
    /// The machine's host name.
    pub host: String,
    /// The BVH kernel path taken (`kinema_bvh::kernel_isa`).
    pub isa: String,
    /// Kinema's version.
    pub kinema: String,
    /// When the frame finished, seconds since the Unix epoch.
    pub finished_unix_s: f64,
}

/// The two files of frame `frame` of a sequence written to `out`: `dir/stem_0007.png` and
/// `dir/stem_0007.json`.
pub fn frame_paths(out: &Path, frame: u32) -> (PathBuf, PathBuf) {
    let stem = out.file_stem().map_or("frame".into(), |s| s.to_string_lossy().into_owned());
    let ext = out.extension().map_or("png".into(), |e| e.to_string_lossy().into_owned());
    (out.with_file_name(format!("{stem}_{frame:04}.{ext}")), out.with_file_name(format!("{stem}_{frame:04}.json")))
}

/// The temporary name `path` is written under before the rename: hidden, in the same folder
/// (so the rename is atomic), and unique to this process.
pub fn temp_path(path: &Path) -> PathBuf {
    let name = path.file_name().map_or("out".into(), |n| n.to_string_lossy().into_owned());
    path.with_file_name(format!(".{name}.{}.partial", std::process::id()))
}

/// Writes `bytes` to `path` atomically: to [`temp_path`], flushed to disk, then renamed.
///
/// # Errors
/// The folder is missing or not writable, the disk is full, or the rename fails (the
/// temporary file is removed then).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    let tmp = temp_path(path);
    let result = (|| -> std::io::Result<()> {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.with_context(|| format!("cannot write {}", path.display()))
}

/// PNG bytes of an RGBA8 image.
///
/// # Errors
/// When the encoder refuses the buffer (size mismatch).
pub fn encode_png(width: u32, height: u32, rgba: Vec<u8>) -> anyhow::Result<Vec<u8>> {
    let img = image::RgbaImage::from_raw(width, height, rgba).context("image buffer size")?;
    let mut bytes = Vec::new();
    img.write_to(&mut std::io::Cursor::new(&mut bytes), image::ImageFormat::Png).context("cannot encode PNG")?;
    Ok(bytes)
}

/// Reads a sidecar (none if the file is missing; an error if it is not a sidecar).
///
/// # Errors
/// The file exists but cannot be read or is not a sidecar of this version ([`SIDECAR_SCHEMA`]).
pub fn read_sidecar(path: &Path) -> anyhow::Result<Option<Sidecar>> {
    let bytes = match std::fs::read(path) {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(e).with_context(|| format!("cannot read {}", path.display())),
    };
    let s: Sidecar =
        serde_json::from_slice(&bytes).with_context(|| format!("{} is not a frame sidecar", path.display()))?;
    anyhow::ensure!(s.schema == SIDECAR_SCHEMA, "{}: schema {:?}, expected {SIDECAR_SCHEMA}", path.display(), s.schema);
    Ok(Some(s))
}

/// Why a frame must be rendered on `--resume`, or `None` when its PNG and sidecar exist and
/// are complete: the sidecar is this job's and this frame's, and the PNG has the size and
/// CRC-32 the sidecar records.
pub fn resume_reason(png: &Path, sidecar: &Path, job_id: &str, frame: u32) -> Option<String> {
    let s = match read_sidecar(sidecar) {
        Ok(Some(s)) => s,
        Ok(None) => return Some("no sidecar".into()),
        Err(e) => return Some(crate::cli::error_chain(&e)),
    };
    if s.job_id != job_id {
        return Some(format!("rendered with other settings (job {}, now {job_id})", s.job_id));
    }
    if s.frame != frame {
        return Some(format!("the sidecar is frame {}'s", s.frame));
    }
    match std::fs::read(png) {
        Err(_) => Some("the PNG is missing".into()),
        Ok(b) if b.len() as u64 != s.image_bytes || crc32fast::hash(&b) != s.image_crc32 => {
            Some("the PNG does not match its sidecar".into())
        }
        Ok(_) => None,
    }
}

/// Removes this frame's temporary files left by killed runs (any process id).
pub fn remove_stale_temps(path: &Path) {
    let (Some(dir), Some(name)) = (path.parent(), path.file_name()) else { return };
    let prefix = format!(".{}.", name.to_string_lossy());
    let dir = if dir.as_os_str().is_empty() { Path::new(".") } else { dir };
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    for e in entries.flatten() {
        let n = e.file_name().to_string_lossy().into_owned();
        if n.starts_with(&prefix) && n.ends_with(".partial") {
            let _ = std::fs::remove_file(e.path());
        }
    }
}

/// Process CPU time so far (all threads), ms; none where the platform does not say.
pub fn process_cpu_ms() -> Option<f64> {
    #[cfg(unix)]
    {
        let t = rustix::time::clock_gettime(rustix::time::ClockId::ProcessCPUTime);
        Some(t.tv_sec as f64 * 1e3 + t.tv_nsec as f64 * 1e-6)
    }
    #[cfg(not(unix))]
    {
        None
    }
}

/// This machine's host name (`unknown` if it has none that is text).
pub fn host_name() -> String {
    gethostname::gethostname().into_string().unwrap_or_else(|_| "unknown".into())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_files_are_numbered_beside_out() {
        let (png, json) = frame_paths(Path::new("out/x.png"), 7);
        assert_eq!((png, json), (PathBuf::from("out/x_0007.png"), PathBuf::from("out/x_0007.json")));
        let t = temp_path(Path::new("out/x_0007.png"));
        assert!(t.starts_with("out") && t.to_string_lossy().ends_with(".partial"), "{}", t.display());
    }

    #[test]
    fn atomic_writes_leave_no_temporary_and_stale_ones_are_removed() {
        let dir = std::env::temp_dir().join(format!("kinema-atomic-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("dir");
        let path = dir.join("a_0001.png");
        write_atomic(&path, b"abc").expect("write");
        assert_eq!(std::fs::read(&path).expect("read"), b"abc");
        let stale = dir.join(".a_0001.png.999999.partial");
        std::fs::write(&stale, b"half").expect("stale");
        remove_stale_temps(&path);
        let left: Vec<_> = std::fs::read_dir(&dir).expect("ls").flatten().map(|e| e.file_name()).collect();
        assert_eq!(left, vec![std::ffi::OsString::from("a_0001.png")]);
        assert!(write_atomic(&dir.join("no/such/dir.png"), b"x").is_err());
        std::fs::remove_dir_all(&dir).expect("clean");
    }
}
