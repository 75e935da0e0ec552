//! Rendering a frame range: this shard's frames as PNGs with sidecars (skipping complete ones
//! on `--resume`, carrying on past a frame that fails and naming it at the end), or the whole
//! range as one animated file.

use super::animated::{AnimatedWriter, OutputKind};
use super::output::{self, Job, Sidecar, SIDECAR_SCHEMA};
use super::picture::Picture;
use super::shard::Shard;
use super::{print_report, RenderArgs, Renderer};
use crate::cli::frame_row::FrameRow;
use kinema_trace::FrameRecord;
use std::ops::Range;
use std::path::Path;
use std::process::ExitCode;
use std::time::{Instant, SystemTime};

/// The frames this shard must render, after `--resume` skipped the complete ones; prints one
/// line saying what was found.
fn frames_to_render(args: &RenderArgs, job_id: &str, shard: Shard, range: &Range<u32>) -> Vec<u32> {
    let mine = shard.frames(range, args.shard_order);
    let mut todo = Vec::with_capacity(mine.len());
    let mut redo = 0usize;
    for &f in &mine {
        let (png, json) = output::frame_paths(&args.out, f);
        if !args.resume {
            todo.push(f);
            continue;
        }
        match output::resume_reason(&png, &json, job_id, f) {
            None => {}
            Some(reason) => {
                if png.exists() || json.exists() {
                    eprintln!("frame {f}: rendering again ({reason})");
                    redo += 1;
                }
                todo.push(f);
            }
        }
    }
    let skipped = mine.len() - todo.len();
    eprintln!(
        "shard {shard} ({}) of frames {}..{}: {} frame(s), {} to render{}{}",
        args.shard_order,
        range.start,
        range.end,
        mine.len(),
        todo.len(),
        if args.resume { format!(", {skipped} already complete") } else { String::new() },
        if redo > 0 { format!(", {redo} incomplete") } else { String::new() },
    );
    todo
}

/// Renders this shard's frames of `range` to numbered PNGs with sidecars.
///
/// # Errors
/// A bad `--camera`; a frame that cannot be written does not stop the others, but makes
/// the exit status 1 with the frames named.
pub(crate) fn render_frames(
    args: &RenderArgs,
    r: &mut Renderer,
    job: &Job,
    shard: Shard,
    range: &Range<u32>,
) -> anyhow::Result<ExitCode> {
    let job_id = job.id();
    let todo = frames_to_render(args, &job_id, shard, range);
    r.frame_camera_at(range.start as f32 / args.fps);
    r.start_progress(todo.len());
    let mut failed: Vec<(u32, String)> = Vec::new();
    let mut last = FrameRecord::default();
    for &f in &todo {
        let (png, json) = output::frame_paths(&args.out, f);
        output::remove_stale_temps(&png);
        output::remove_stale_temps(&json);
        let (wall0, cpu0) = (Instant::now(), output::process_cpu_ms());
        let (mut stats, picture) = r.frame(f as f32 / args.fps)?;
        let written = write_frame(picture, &png).and_then(|(bytes, crc, write_ms)| {
            stats.present_ms = write_ms;
            let sidecar = Sidecar {
                schema: SIDECAR_SCHEMA.into(),
                frame: f,
                image: png.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default(),
                image_bytes: bytes,
                image_crc32: crc,
                job_id: job_id.clone(),
                job: job.clone(),
                shard,
                shard_order: args.shard_order,
                record: FrameRow::from(&stats),
                wall_ms: kinema_trace::ms_since(wall0),
                cpu_ms: output::process_cpu_ms().zip(cpu0).map(|(b, a)| b - a),
                threads: rayon::current_num_threads(),
                host: output::host_name(),
                isa: kinema_bvh::kernel_isa().into(),
                kinema: env!("CARGO_PKG_VERSION").into(),
                finished_unix_s: SystemTime::now()
                    .duration_since(SystemTime::UNIX_EPOCH)
                    .map_or(0.0, |d| d.as_secs_f64()),
            };
            output::write_atomic(&json, &serde_json::to_vec_pretty(&sidecar)?)
        });
        match written {
            Ok(()) => r.summary.add(&stats),
            Err(e) => {
                let message = crate::cli::error_chain(&e);
                r.bar.suspend(|| eprintln!("error: frame {f}: {message}"));
                failed.push((f, message));
            }
        }
        last = stats;
    }
    r.bar.finish_and_clear();
    print_report(r, args, &last, todo.len() - failed.len());
    if failed.is_empty() {
        return Ok(ExitCode::SUCCESS);
    }
    let names: Vec<String> = failed.iter().map(|(f, _)| f.to_string()).collect();
    eprintln!("error: {} frame(s) failed: {} (first: {})", failed.len(), names.join(", "), failed[0].1);
    Ok(ExitCode::FAILURE)
}

/// Encodes the film and writes it atomically to `png`: (bytes, CRC-32, ms taken).
fn write_frame(picture: Picture, png: &Path) -> anyhow::Result<(u64, u32, f64)> {
    let t0 = Instant::now();
    let bytes = output::encode_png(picture.width, picture.height, picture.rgba)?;
    output::write_atomic(png, &bytes)?;
    Ok((bytes.len() as u64, crc32fast::hash(&bytes), kinema_trace::ms_since(t0)))
}

/// Renders every frame of `range` into one animated file.
///
/// # Errors
/// The file cannot be created or written, ffmpeg fails, or a bad `--camera`.
pub(crate) fn render_animated(
    args: &RenderArgs,
    r: &mut Renderer,
    kind: OutputKind,
    range: &Range<u32>,
) -> anyhow::Result<ExitCode> {
    let (w, h) = r.output_size();
    let mut writer = AnimatedWriter::create(&args.out, kind, w, h, range.end - range.start, args.fps)?;
    r.frame_camera_at(range.start as f32 / args.fps);
    r.start_progress(range.len());
    let mut last = FrameRecord::default();
    for f in range.clone() {
        let (stats, picture) = r.frame(f as f32 / args.fps)?;
        writer.push(picture.rgba)?;
        r.summary.add(&stats);
        last = stats;
    }
    writer.finish()?;
    r.bar.finish_and_clear();
    print_report(r, args, &last, range.len());
    Ok(ExitCode::SUCCESS)
}
