//! `kinema render --frames ... --shard/--resume`, animated outputs and `kinema farm-report`:
//! shards at once equal one machine byte for byte, a killed shard resumes to the same files,
//! the scheduler's environment picks the shard, GIF/APNG hold the same frames as the PNGs.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch dir");
    dir
}

fn kinema() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_kinema"));
    for var in ["SLURM_ARRAY_TASK_ID", "SLURM_ARRAY_TASK_COUNT", "SLURM_ARRAY_TASK_MIN", "SLURM_ARRAY_TASK_MAX"] {
        c.env_remove(var);
    }
    c.env_remove("JOB_COMPLETION_INDEX");
    c
}

fn run(args: &[&str]) -> Output {
    kinema().args(args).output().expect("run kinema")
}

fn ok(o: &Output) {
    assert!(o.status.success(), "kinema failed: {}", String::from_utf8_lossy(&o.stderr));
}

/// The default scene over `range` at a small size, into `dir/f.png`, plus `extra` flags.
fn render_args(dir: &Path, range: &str, extra: &[&str]) -> Vec<String> {
    let out = dir.join("f.png");
    let mut v: Vec<String> = ["render", "--out", out.to_str().expect("utf-8"), "--frames", range, "--size", "48x27"]
        .map(String::from)
        .to_vec();
    v.extend(extra.iter().map(|s| s.to_string()));
    v
}

/// Every file in `dir` with its bytes, by name (PNGs only, or the sidecars too).
fn files(dir: &Path, ext: &str) -> BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(dir)
        .expect("read dir")
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.is_file() && p.extension().is_some_and(|x| x == ext))
        .map(|p| (p.file_name().expect("name").to_string_lossy().into_owned(), std::fs::read(&p).expect("read")))
        .collect()
}

/// Names of the hidden (temporary) files in `dir`.
fn hidden_files(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .expect("ls")
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.'))
        .collect()
}

fn as_strs(v: &[String]) -> Vec<&str> {
    v.iter().map(String::as_str).collect()
}

#[test]
fn three_shards_at_once_equal_one_machine_byte_for_byte() {
    let one = scratch("farm_one");
    ok(&run(&as_strs(&render_args(&one, "0..12", &[]))));
    let reference = files(&one, "png");
    assert_eq!(reference.len(), 12);
    assert_eq!(files(&one, "json").len(), 12, "one sidecar per frame");
    for order in ["contiguous", "strided"] {
        let dir = scratch(&format!("farm_three_{order}"));
        let children: Vec<_> = (0..3)
            .map(|i| {
                let args = render_args(&dir, "0..12", &["--shard", &format!("{i}/3"), "--shard-order", order]);
                kinema().args(&args).stdout(Stdio::null()).stderr(Stdio::piped()).spawn().expect("spawn")
            })
            .collect();
        for c in children {
            ok(&c.wait_with_output().expect("wait"));
        }
        assert_eq!(files(&dir, "png"), reference, "{order} shards differ from one machine");
        assert!(hidden_files(&dir).is_empty(), "temporary files left: {:?}", hidden_files(&dir));
        // The sidecars name their shard, and farm-report finds the job whole.
        let side: serde_json::Value =
            serde_json::from_slice(&std::fs::read(dir.join("f_0005.json")).expect("sidecar")).expect("json");
        assert_eq!(side["schema"], "kinema-frame/2");
        assert_eq!(side["frame"], 5);
        assert_eq!(side["shard"]["count"], 3);
        let expect_shard = if order == "strided" { 2 } else { 1 };
        assert_eq!(side["shard"]["index"], expect_shard, "{order}");
        for key in ["animate_ms", "deform_ms", "blas_ms", "tlas_ms", "trace_ms", "present_ms", "primary_rays"] {
            assert!(side["record"][key].is_number(), "record.{key} missing: {side}");
        }
        assert!(side["host"].is_string() && side["isa"].is_string() && side["cpu_ms"].is_number(), "{side}");
        let report = run(&["farm-report", dir.to_str().expect("utf-8")]);
        ok(&report);
        let text = String::from_utf8_lossy(&report.stdout);
        assert!(text.contains("12 of 12 frames complete"), "{text}");
        assert!(dir.join("farm-report.png").exists());
    }
}

#[test]
fn farm_report_names_missing_and_incomplete_frames() {
    let dir = scratch("farm_gaps");
    ok(&run(&as_strs(&render_args(&dir, "0..8", &["--shard", "0/2"]))));
    ok(&run(&as_strs(&render_args(&dir, "0..8", &["--shard", "1/2"]))));
    std::fs::remove_file(dir.join("f_0002.json")).expect("rm sidecar");
    std::fs::remove_file(dir.join("f_0003.json")).expect("rm sidecar");
    std::fs::write(dir.join("f_0006.png"), b"truncated").expect("corrupt");
    let plot = dir.join("plot.png");
    let o = run(&["farm-report", dir.to_str().expect("utf-8"), "--json", "--plot", plot.to_str().expect("utf-8")]);
    assert_eq!(o.status.code(), Some(1), "gaps must fail the report");
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("json");
    assert_eq!(v[0]["expected"], 8);
    assert_eq!(v[0]["complete"], 5);
    assert_eq!(v[0]["missing"], serde_json::json!(["2-3"]));
    assert_eq!(v[0]["incomplete"], serde_json::json!([6]));
    assert!(v[0]["cpu_s"].as_f64().expect("cpu") > 0.0);
    let img = image::open(&plot).expect("plot decodes").to_rgb8();
    assert!(img.pixels().any(|p| p.0 == [214, 39, 40]), "missing frames are marked in the plot");
    // --resume renders exactly the gaps and the report is then whole.
    let o = run(&as_strs(&render_args(&dir, "0..8", &["--resume"])));
    ok(&o);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("3 to render, 5 already complete"), "{err}");
    let o = run(&["farm-report", dir.to_str().expect("utf-8"), "--plot", plot.to_str().expect("utf-8")]);
    ok(&o);
    let img = image::open(&plot).expect("plot decodes").to_rgb8();
    assert!(!img.pixels().any(|p| p.0 == [214, 39, 40]), "a whole job has no red in its plot");
    // An incomplete frame alone (its sidecar kept) is marked too.
    std::fs::write(dir.join("f_0006.png"), b"truncated").expect("corrupt");
    let o = run(&["farm-report", dir.to_str().expect("utf-8"), "--plot", plot.to_str().expect("utf-8")]);
    assert_eq!(o.status.code(), Some(1), "an incomplete frame fails the report");
    let img = image::open(&plot).expect("plot decodes").to_rgb8();
    assert!(img.pixels().any(|p| p.0 == [214, 39, 40]), "incomplete frames are marked in the plot");
}

/// Waits until `path` exists (a frame landed under its final name), or panics after a minute.
fn wait_for(path: &Path) {
    let start = Instant::now();
    while !path.exists() {
        assert!(start.elapsed() < Duration::from_secs(120), "{} never appeared", path.display());
        std::thread::sleep(Duration::from_millis(20));
    }
}

#[test]
fn a_shard_killed_mid_frame_resumes_to_identical_files() {
    // Path tracing at 256 spp makes each frame take long enough (~0.15 s on a 2-core VM) to
    // be killed in the middle.
    let slow = ["--mode", "path", "--spp", "256", "--shard", "1/2"];
    let reference = scratch("farm_kill_ref");
    ok(&run(&as_strs(&render_args(&reference, "0..10", &slow))));
    let dir = scratch("farm_kill");
    let args = render_args(&dir, "0..10", &slow);
    let mut child = kinema().args(&args).stdout(Stdio::null()).stderr(Stdio::null()).spawn().expect("spawn");
    wait_for(&dir.join("f_0006.json"));
    std::thread::sleep(Duration::from_millis(30));
    child.kill().expect("kill");
    let _ = child.wait();
    // Whatever is under a final name is whole: it decodes, and has the reference's bytes.
    let partial = files(&dir, "png");
    assert!(!partial.is_empty() && partial.len() < 5, "killed too late or too early: {:?}", partial.keys());
    let want = files(&reference, "png");
    for (name, bytes) in &partial {
        assert_eq!(Some(bytes), want.get(name), "{name} under its final name differs from the reference");
    }
    let o = run(&as_strs(&render_args(&dir, "0..10", &[&slow[..], &["--resume"]].concat())));
    ok(&o);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("already complete"), "{err}");
    assert_eq!(files(&dir, "png"), want, "resumed shard differs from an uninterrupted one");
    assert!(hidden_files(&dir).is_empty(), "temporary files left after resume: {:?}", hidden_files(&dir));
    // Resuming a finished shard renders nothing; other settings render everything again.
    let o = run(&as_strs(&render_args(&dir, "0..10", &[&slow[..], &["--resume"]].concat())));
    assert!(String::from_utf8_lossy(&o.stderr).contains("0 to render, 5 already complete"));
    let o = run(&as_strs(&render_args(&dir, "0..10", &["--mode", "path", "--spp", "4", "--shard", "1/2", "--resume"])));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("5 to render") && err.contains("other settings"), "{err}");
}

#[test]
fn the_scheduler_environment_picks_the_shard() {
    let dir = scratch("farm_env");
    let args = render_args(&dir, "0..6", &["--shard", "auto"]);
    let o = kinema()
        .args(&args)
        .env("SLURM_ARRAY_TASK_ID", "2")
        .env("SLURM_ARRAY_TASK_MIN", "1")
        .env("SLURM_ARRAY_TASK_MAX", "3")
        .output()
        .expect("run");
    ok(&o);
    assert_eq!(files(&dir, "png").keys().cloned().collect::<Vec<_>>(), vec!["f_0002.png", "f_0003.png"]);
    let dir = scratch("farm_env_k8s");
    let args = render_args(&dir, "0..6", &["--shard", "auto", "--shard-count", "3", "--shard-order", "strided"]);
    ok(&kinema().args(&args).env("JOB_COMPLETION_INDEX", "0").output().expect("run"));
    assert_eq!(files(&dir, "png").keys().cloned().collect::<Vec<_>>(), vec!["f_0000.png", "f_0003.png"]);
    for (env, count, words) in [
        (vec![], Some("3"), "neither SLURM_ARRAY_TASK_ID"),
        (vec![("JOB_COMPLETION_INDEX", "1")], None, "--shard-count"),
        (vec![("JOB_COMPLETION_INDEX", "3")], Some("3"), "not below the shard count 3"),
        (
            vec![("SLURM_ARRAY_TASK_ID", "one"), ("SLURM_ARRAY_TASK_COUNT", "3")],
            None,
            "not a non-negative whole number",
        ),
    ] {
        let mut a = render_args(&scratch("farm_env_bad"), "0..6", &["--shard", "auto"]);
        if let Some(c) = count {
            a.extend(["--shard-count".to_string(), c.to_string()]);
        }
        let o = kinema().args(&a).envs(env.iter().copied()).output().expect("run");
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{err}");
        assert!(err.contains(words) && err.lines().count() == 1, "{words}: {err}");
    }
}

#[test]
fn a_frame_that_cannot_be_written_is_named_and_fails_the_run() {
    let dir = scratch("farm_fail");
    std::fs::create_dir(dir.join("f_0002.png")).expect("a directory where frame 2 goes");
    let o = run(&as_strs(&render_args(&dir, "0..4", &[])));
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("frame 2:") && err.contains("1 frame(s) failed: 2"), "{err}");
    let pngs = files(&dir, "png");
    assert_eq!(pngs.keys().cloned().collect::<Vec<_>>(), vec!["f_0000.png", "f_0001.png", "f_0003.png"]);
}

fn decode_png(bytes: &[u8]) -> image::RgbaImage {
    image::load_from_memory(bytes).expect("png").to_rgba8()
}

#[test]
fn gif_and_apng_hold_the_frames_of_the_png_sequence() {
    use image::AnimationDecoder;
    let dir = scratch("farm_anim");
    ok(&run(&as_strs(&render_args(&dir, "3..8", &[]))));
    let pngs: Vec<image::RgbaImage> = files(&dir, "png").values().map(|b| decode_png(b)).collect();
    assert_eq!(pngs.len(), 5);
    let apng = dir.join("anim.apng");
    let gif = dir.join("anim.gif");
    for out in [&apng, &gif] {
        let o = run(&["render", "--out", out.to_str().expect("utf-8"), "--frames", "3..8", "--size", "48x27"]);
        ok(&o);
    }
    let file = std::io::BufReader::new(std::fs::File::open(&apng).expect("apng"));
    let frames = image::codecs::png::PngDecoder::new(file).expect("png").apng().expect("apng").into_frames();
    let frames: Vec<_> = frames.collect_frames().expect("apng frames");
    assert_eq!(frames.len(), 5);
    for (f, png) in frames.iter().zip(&pngs) {
        assert_eq!(f.buffer(), png, "APNG frames are lossless");
    }
    let file = std::io::BufReader::new(std::fs::File::open(&gif).expect("gif"));
    let frames =
        image::codecs::gif::GifDecoder::new(file).expect("gif").into_frames().collect_frames().expect("gif frames");
    assert_eq!(frames.len(), 5);
    for (k, (f, png)) in frames.iter().zip(&pngs).enumerate() {
        assert_eq!(f.buffer().dimensions(), png.dimensions());
        let diffs: Vec<u32> = f
            .buffer()
            .pixels()
            .zip(png.pixels())
            .flat_map(|(a, b)| (0..3).map(move |c| a.0[c].abs_diff(b.0[c]) as u32))
            .collect();
        let mean = diffs.iter().sum::<u32>() as f64 / diffs.len() as f64;
        let mut sorted = diffs.clone();
        sorted.sort_unstable();
        let p99 = sorted[sorted.len() * 99 / 100];
        // A 256-colour palette per frame: a small mean error, and all but the rarest colours
        // (a highlight the palette has no entry near) close.
        assert!(mean < 4.0 && p99 <= 32, "GIF frame {k}: mean error {mean:.2}, 99th percentile {p99}");
    }
    for bad in [vec!["--out", "x.gif"], vec!["--out", "x.gif", "--frames", "0..3", "--shard", "0/2"]] {
        let mut a = vec!["render", "--size", "48x27"];
        a.extend(bad);
        let o = run(&a);
        assert_eq!(o.status.code(), Some(1));
    }
}

#[test]
fn video_output_without_ffmpeg_is_a_clear_error() {
    let dir = scratch("farm_mp4");
    let out = dir.join("anim.mp4");
    let empty = scratch("farm_no_path");
    let o = kinema()
        .args(["render", "--out", out.to_str().expect("utf-8"), "--frames", "0..3", "--size", "48x27"])
        .env("PATH", &empty)
        .output()
        .expect("run");
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("needs ffmpeg on PATH") && err.lines().count() == 1, "{err}");
    assert!(!out.exists());
}

#[test]
fn video_output_goes_through_ffmpeg_when_it_is_installed() {
    let has = |tool: &str| Command::new(tool).arg("-version").output().is_ok_and(|o| o.status.success());
    if !(has("ffmpeg") && has("ffprobe")) {
        // .ci/run installs ffmpeg, so CI always runs this; elsewhere say what is skipped.
        assert!(std::env::var_os("CI").is_none(), "ffmpeg/ffprobe missing under CI");
        eprintln!("SKIPPED video_output_goes_through_ffmpeg_when_it_is_installed: no ffmpeg/ffprobe on PATH");
        return;
    }
    let dir = scratch("farm_mp4_real");
    let out = dir.join("anim.mp4");
    ok(&run(&["render", "--out", out.to_str().expect("utf-8"), "--frames", "0..6", "--size", "63x35"]));
    let probe = Command::new("ffprobe")
        .args(["-v", "error", "-count_frames", "-show_entries", "stream=codec_name,width,height,nb_read_frames"])
        .args(["-of", "csv=p=0"])
        .arg(&out)
        .output()
        .expect("ffprobe");
    let text = String::from_utf8_lossy(&probe.stdout);
    // Odd sizes are padded to even for yuv420p.
    assert_eq!(text.trim(), "h264,64,36,6", "ffprobe: {text}");
    assert!(hidden_files(&dir).is_empty(), "temporary file left: {:?}", hidden_files(&dir));
}
