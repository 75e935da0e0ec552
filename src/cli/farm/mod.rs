//! `kinema farm-report DIR`: gathers the frame sidecars that sharded renders wrote into one
//! report per job: frames missing or incomplete, the slowest frames, CPU and wall time per
//! host, and a plot of every frame's time coloured by host.

mod plot;

use crate::cli::render::{read_sidecar, Sidecar};
use anyhow::Context;
use clap::Args;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// `kinema farm-report` arguments.
#[derive(Args, Debug)]
pub struct FarmReportArgs {
    /// The folder the shards wrote their frames and sidecars into.
    pub dir: PathBuf,
    /// Where to draw the frame-time plot (PNG); DIR/farm-report.png when omitted.
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Print the report as JSON instead of text.
    #[arg(long)]
    pub json: bool,
    /// How many of the slowest frames to list.
    #[arg(long, default_value_t = 5)]
    pub slowest: usize,
}

/// One host's share of a job.
#[derive(Clone, Debug, Default, Serialize)]
pub struct HostTotals {
    /// Frames it finished.
    pub frames: usize,
    /// Sum of their wall times, s.
    pub wall_s: f64,
    /// Sum of their CPU times, s.
    pub cpu_s: f64,
}

/// A finished frame, as the report lists it.
#[derive(Clone, Debug, Serialize)]
pub struct FrameLine {
    /// Frame number.
    pub frame: u32,
    /// Wall time of the frame, ms.
    pub wall_ms: f64,
    /// CPU time of the frame, ms (0 where unknown).
    pub cpu_ms: f64,
    /// Host that rendered it.
    pub host: String,
    /// `I/N` of the shard that rendered it.
    pub shard: String,
}

/// Everything known about one job in the folder.
#[derive(Clone, Debug, Serialize)]
pub struct JobReport {
    /// The job's id (shared by all its sidecars).
    pub job_id: String,
    /// Scene, size, mode, spp and range as one line.
    pub job: String,
    /// The job's whole range `[A, B)`.
    pub range: [u32; 2],
    /// Frames the range holds.
    pub expected: usize,
    /// Frames with a complete PNG and sidecar.
    pub complete: usize,
    /// Frames with neither (as ranges, `3-5`).
    pub missing: Vec<String>,
    /// Frames whose sidecar exists but whose PNG is missing or does not match it.
    pub incomplete: Vec<u32>,
    /// The slowest frames, slowest first.
    pub slowest: Vec<FrameLine>,
    /// Total CPU time of the finished frames, s.
    pub cpu_s: f64,
    /// Total wall time of the finished frames (as if on one machine), s.
    pub wall_s: f64,
    /// Per host.
    pub hosts: BTreeMap<String, HostTotals>,
    /// Every finished frame, by frame number.
    #[serde(skip)]
    pub frames: Vec<FrameLine>,
}

/// Runs `kinema farm-report`. Exits 1 when any job has frames missing or incomplete.
///
/// # Errors
/// DIR cannot be read, holds no sidecars, or the plot cannot be written.
pub fn run(args: &FarmReportArgs) -> anyhow::Result<ExitCode> {
    let sidecars = gather(&args.dir)?;
    anyhow::ensure!(
        !sidecars.is_empty(),
        "{}: no frame sidecars (*_NNNN.json from kinema render --frames)",
        args.dir.display()
    );
    let reports = report(&args.dir, sidecars, args.slowest);
    let plot_path = args.plot.clone().unwrap_or_else(|| args.dir.join("farm-report.png"));
    plot::write(&reports, &plot_path)?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&reports)?);
    } else {
        for r in &reports {
            print_text(r);
        }
        println!("plot: {}", plot_path.display());
    }
    let gaps = reports.iter().any(|r| !r.missing.is_empty() || !r.incomplete.is_empty());
    Ok(if gaps { ExitCode::FAILURE } else { ExitCode::SUCCESS })
}

/// Every readable sidecar in `dir` (files that are not sidecars are passed over).
fn gather(dir: &Path) -> anyhow::Result<Vec<Sidecar>> {
    let entries = std::fs::read_dir(dir).with_context(|| format!("cannot read {}", dir.display()))?;
    let mut out = Vec::new();
    for e in entries.flatten() {
        let path = e.path();
        let hidden = path.file_name().is_some_and(|n| n.to_string_lossy().starts_with('.'));
        if hidden || path.extension().is_none_or(|x| x != "json") {
            continue;
        }
        if let Ok(Some(s)) = read_sidecar(&path) {
            out.push(s);
        }
    }
    Ok(out)
}

/// Frame numbers as ranges: `[1, 2, 3, 7]` is `["1-3", "7"]`.
fn ranges(frames: &[u32]) -> Vec<String> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < frames.len() {
        let mut j = i;
        while j + 1 < frames.len() && frames[j + 1] == frames[j] + 1 {
            j += 1;
        }
        out.push(if i == j { frames[i].to_string() } else { format!("{}-{}", frames[i], frames[j]) });
        i = j + 1;
    }
    out
}

/// Groups sidecars by job and checks each frame's PNG against its sidecar.
fn report(dir: &Path, sidecars: Vec<Sidecar>, slowest: usize) -> Vec<JobReport> {
    let mut jobs: BTreeMap<String, Vec<Sidecar>> = BTreeMap::new();
    for s in sidecars {
        jobs.entry(s.job_id.clone()).or_default().push(s);
    }
    jobs.into_values().map(|mut list| job_report(dir, &mut list, slowest)).collect()
}

fn job_report(dir: &Path, list: &mut [Sidecar], slowest: usize) -> JobReport {
    list.sort_by_key(|s| s.frame);
    let job = list[0].job.clone();
    let (a, b) = (job.range[0], job.range[1]);
    let mut frames = Vec::new();
    let mut incomplete = Vec::new();
    let mut hosts: BTreeMap<String, HostTotals> = BTreeMap::new();
    let mut seen = std::collections::BTreeSet::new();
    for s in list.iter().filter(|s| (a..b).contains(&s.frame)) {
        if !seen.insert(s.frame) {
            continue;
        }
        let png_ok = std::fs::read(dir.join(&s.image))
            .is_ok_and(|bytes| bytes.len() as u64 == s.image_bytes && crc32fast::hash(&bytes) == s.image_crc32);
        if !png_ok {
            incomplete.push(s.frame);
            continue;
        }
        let cpu_ms = s.cpu_ms.unwrap_or(0.0);
        let h = hosts.entry(s.host.clone()).or_default();
        (h.frames, h.wall_s, h.cpu_s) = (h.frames + 1, h.wall_s + s.wall_ms * 1e-3, h.cpu_s + cpu_ms * 1e-3);
        let shard = format!("{}", s.shard);
        frames.push(FrameLine { frame: s.frame, wall_ms: s.wall_ms, cpu_ms, host: s.host.clone(), shard });
    }
    let missing: Vec<u32> = (a..b).filter(|f| !seen.contains(f)).collect();
    let mut by_time = frames.clone();
    by_time.sort_by(|x, y| y.wall_ms.total_cmp(&x.wall_ms));
    by_time.truncate(slowest);
    JobReport {
        job_id: list[0].job_id.clone(),
        job: format!(
            "{} {}x{} {} {} spp, frames {a}..{b} at {} fps",
            job.scene, job.size[0], job.size[1], job.mode, job.spp, job.fps
        ),
        range: [a, b],
        expected: (b - a) as usize,
        complete: frames.len(),
        missing: ranges(&missing),
        incomplete,
        slowest: by_time,
        cpu_s: hosts.values().map(|h| h.cpu_s).sum(),
        wall_s: hosts.values().map(|h| h.wall_s).sum(),
        hosts,
        frames,
    }
}

fn print_text(r: &JobReport) {
    println!("job {}: {}", r.job_id, r.job);
    println!("  {} of {} frames complete", r.complete, r.expected);
    if !r.missing.is_empty() {
        println!("  missing: {}", r.missing.join(", "));
    }
    if !r.incomplete.is_empty() {
        let list: Vec<String> = r.incomplete.iter().map(u32::to_string).collect();
        println!("  incomplete (PNG missing or not matching its sidecar): {}", list.join(", "));
    }
    println!("  CPU time {:.1} s, wall time {:.1} s (summed over frames)", r.cpu_s, r.wall_s);
    println!("  host                     frames   wall s    CPU s   ms/frame");
    for (host, h) in &r.hosts {
        let per = if h.frames > 0 { h.wall_s * 1e3 / h.frames as f64 } else { 0.0 };
        println!("  {host:<24} {:>6} {:>8.1} {:>8.1} {per:>10.1}", h.frames, h.wall_s, h.cpu_s);
    }
    println!("  slowest frames:");
    for f in &r.slowest {
        println!(
            "    frame {:>5}: {:>9.1} ms wall, {:>9.1} ms CPU, {} (shard {})",
            f.frame, f.wall_ms, f.cpu_ms, f.host, f.shard
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_lists_become_ranges() {
        assert_eq!(ranges(&[1, 2, 3, 7, 9, 10]), vec!["1-3", "7", "9-10"]);
        assert!(ranges(&[]).is_empty());
        assert_eq!(ranges(&[4]), vec!["4"]);
    }
}
