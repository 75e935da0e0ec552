//! Loading a scene from a file, or the embedded default.

use anyhow::{bail, Context};
use kinema_anim::ClipSelection;
use kinema_scene::{import_file, procedural, ImportOptions, Scene};
use std::path::Path;

/// Loads `file`, or the embedded default scene when `None`; `scene` picks one of the file's
/// scenes (`--scene N`; default: the file's `scene`, else the first).
///
/// # Errors
/// The import error, naming the file, the glTF element and the problem (`scenes` for an
/// index the file does not have); a `scene` past 0 for the embedded default.
pub fn load_scene(file: Option<&Path>, scene: Option<usize>) -> anyhow::Result<Scene> {
    match file {
        None if scene.is_some_and(|s| s > 0) => {
            bail!("the embedded default scene has one scene; --scene {} needs a file", scene.unwrap_or(0))
        }
        None => Ok(procedural::default_scene()),
        Some(path) => Ok(import_file(path, &ImportOptions { scene, ..ImportOptions::default() })?),
    }
}

/// The clip named or numbered `clip`; `all` plays every clip together;
/// `default` when `None` (the first clip for playback, all clips for
/// classification).
///
/// # Errors
/// When no clip has that name or index (the message lists the clips).
pub fn select_clip(scene: &Scene, clip: Option<&str>, default: ClipSelection) -> anyhow::Result<ClipSelection> {
    match clip {
        None => Ok(default),
        Some(c) if c.eq_ignore_ascii_case("all") => Ok(ClipSelection::All),
        Some(c) => match scene.find_clip(c) {
            Some(i) => Ok(ClipSelection::One(i)),
            // `A,B,...`: those clips mixed, each by name or index.
            None if c.contains(',') => {
                let clips = c.split(',').map(|one| find_clip(scene, one.trim())).collect::<anyhow::Result<Vec<_>>>()?;
                if let Some(&k) = clips.iter().find(|&&k| k >= kinema_anim::MAX_MIX_CLIPS) {
                    anyhow::bail!(
                        "{}: clip {k} cannot be mixed (only the first {} can)",
                        scene.name,
                        kinema_anim::MAX_MIX_CLIPS
                    );
                }
                Ok(ClipSelection::mix(clips))
            }
            None => find_clip(scene, c).map(ClipSelection::One),
        },
    }
}

/// `--clip-offset CLIP=SECONDS` values as `(clip index, seconds)`.
///
/// # Errors
/// A malformed value, an unknown clip (the message lists them) or a non-finite shift.
pub fn parse_clip_offsets(scene: &Scene, values: &[String]) -> anyhow::Result<Vec<(usize, f32)>> {
    values
        .iter()
        .map(|v| {
            let (clip, secs) =
                v.split_once('=').with_context(|| format!("--clip-offset {v}: expected CLIP=SECONDS"))?;
            let secs: f32 = secs
                .trim()
                .parse()
                .ok()
                .filter(|s: &f32| s.is_finite())
                .with_context(|| format!("--clip-offset {v}: {secs:?} is not a finite number of seconds"))?;
            Ok((find_clip(scene, clip.trim())?, secs))
        })
        .collect()
}

/// Clip `c` by name or index, or an error listing the clips.
fn find_clip(scene: &Scene, c: &str) -> anyhow::Result<usize> {
    scene.find_clip(c).with_context(|| {
        let names: Vec<_> = scene.clips.iter().map(|c| c.name.as_str()).collect();
        format!("{}: no clip {c:?} (clips: {names:?})", scene.name)
    })
}

/// The most memory a render's film may take: f32 RGB sums plus the RGBA8 image, 16 bytes a
/// pixel (1 GiB is 8192 x 8192).
const MAX_FILM_BYTES: u64 = 1 << 30;

/// Bytes of film and output image per pixel.
const FILM_BYTES_PER_PIXEL: u64 = 16;

/// Parses `WxH` for `render`, `bench` and `verify`, refusing zero sizes and films over
/// [`MAX_FILM_BYTES`] before allocating.
///
/// # Errors
/// A malformed size, a zero side, or a film over the cap.
pub fn parse_size(s: &str) -> anyhow::Result<(u32, u32)> {
    let bad = || format!("size {s:?} is not WIDTHxHEIGHT (for example 640x360)");
    let (w, h) = s.split_once(['x', 'X']).with_context(bad)?;
    let (w, h): (u32, u32) = match (w.trim().parse(), h.trim().parse()) {
        (Ok(w), Ok(h)) => (w, h),
        _ => bail!(bad()),
    };
    if w == 0 || h == 0 {
        bail!("size {s:?} must be at least 1x1");
    }
    let bytes = u64::from(w) * u64::from(h) * FILM_BYTES_PER_PIXEL;
    if bytes > MAX_FILM_BYTES {
        bail!("size {s:?} needs {bytes} bytes of film, over the cap of {MAX_FILM_BYTES} bytes (8192x8192)");
    }
    Ok((w, h))
}
