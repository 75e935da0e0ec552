//! The viewer under Xvfb (Mesa's lavapipe provides Vulkan on the CPU):
//! opens the embedded default scene and a skinned sample, plays a
//! few frames, takes a window screenshot and checks that it shows the
//! panel and a non-blank render beside it.
//!
//! Without `xvfb-run` the tests fail under CI (`CI=true`) and elsewhere skip, with a
//! `SKIPPED` line on stderr.

#[path = "support/data.rs"]
mod data;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// Frames played before the screenshot.
const FRAMES: &str = "20";
/// Longest a viewer run may take (lavapipe and a debug build are slow).
const TIMEOUT: Duration = Duration::from_secs(300);

/// A rectangle in screenshot pixels: x0, y0, x1, y1.
type Rect = [u32; 4];

fn have_xvfb() -> bool {
    Command::new("sh").args(["-c", "command -v xvfb-run"]).stdout(Stdio::null()).status().is_ok_and(|s| s.success())
}

fn out_dir() -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("viewer_xvfb");
    std::fs::create_dir_all(&dir).expect("create test output folder");
    dir
}

/// One viewer at a time: concurrent `xvfb-run -a` calls can race for the
/// same display number, and lavapipe already uses every core.
static XVFB: Mutex<()> = Mutex::new(());

/// Runs the viewer under Xvfb (with `extra` arguments); returns stdout and stderr.
fn run_viewer(file: Option<&Path>, shot: &Path, extra: &[&std::ffi::OsStr]) -> (String, String) {
    let _one_at_a_time = XVFB.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
    let mut cmd = Command::new("xvfb-run");
    cmd.args(["-a", "-s", "-screen 0 1280x800x24", env!("CARGO_BIN_EXE_kinema"), "view"]);
    if let Some(f) = file {
        cmd.arg(f);
    }
    cmd.arg("--screenshot").arg(shot).args(["--frames", FRAMES, "--size", "1280x800"]).args(extra);
    let out_path = shot.with_extension("stdout");
    let err_path = shot.with_extension("stderr");
    cmd.stdout(std::fs::File::create(&out_path).expect("stdout file"));
    cmd.stderr(std::fs::File::create(&err_path).expect("stderr file"));
    let mut child = cmd.spawn().expect("start xvfb-run");
    let start = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().expect("wait for the viewer") {
            break status;
        }
        if start.elapsed() > TIMEOUT {
            let _ = child.kill();
            panic!("viewer did not finish within {TIMEOUT:?}");
        }
        std::thread::sleep(Duration::from_millis(100));
    };
    let stdout = std::fs::read_to_string(&out_path).unwrap_or_default();
    let stderr = std::fs::read_to_string(&err_path).unwrap_or_default();
    assert!(status.success(), "viewer failed ({status}):\nstdout:\n{stdout}\nstderr:\n{stderr}");
    (stdout, stderr)
}

/// Parses `panel=x0,y0,x1,y1 render=x0,y0,x1,y1` from the screenshot line.
fn layout(stdout: &str) -> (Rect, Rect) {
    let line = stdout.lines().find(|l| l.starts_with("screenshot:")).expect("a screenshot line on stdout");
    let field = |name: &str| -> Rect {
        let value = line.split_whitespace().find_map(|w| w.strip_prefix(name)).expect("layout field");
        let v: Vec<u32> = value.split(',').map(|n| n.parse().expect("a pixel coordinate")).collect();
        [v[0], v[1], v[2], v[3]]
    };
    (field("panel="), field("render="))
}

fn luminance(p: &image::Rgba<u8>) -> f32 {
    0.2126 * f32::from(p[0]) + 0.7152 * f32::from(p[1]) + 0.0722 * f32::from(p[2])
}

/// Pixels of `img` inside `r` (shrunk by a margin, clamped to the image).
fn pixels(img: &image::RgbaImage, r: Rect) -> Vec<image::Rgba<u8>> {
    let (x0, y0) = ((r[0] + 4).min(img.width()), (r[1] + 4).min(img.height()));
    let (x1, y1) = (r[2].saturating_sub(4).min(img.width()), r[3].saturating_sub(4).min(img.height()));
    (y0..y1).flat_map(|y| (x0..x1).map(move |x| *img.get_pixel(x, y))).collect()
}

fn check_screenshot(shot: &Path, stdout: &str) {
    let img = image::open(shot).expect("read the screenshot").to_rgba8();
    assert_eq!((img.width(), img.height()), (1280, 800), "screenshot is the whole window");
    let (panel, render) = layout(stdout);
    assert!(panel[2] - panel[0] >= 150, "panel too narrow: {panel:?}");
    assert!(render[0] >= panel[2], "the panel overlaps the render: panel {panel:?}, render {render:?}");
    assert!(render[2] - render[0] >= 300, "render area too small: {render:?}");

    // The panel: egui's dark fill with light text on it.
    let p = pixels(&img, panel);
    let dark = p.iter().filter(|c| luminance(c) < 60.0).count();
    let text = p.iter().filter(|c| luminance(c) > 140.0).count();
    assert!(dark * 10 > p.len() * 6, "panel is not mostly dark: {dark}/{}", p.len());
    assert!(text * 500 > p.len(), "no text in the panel: {text}/{}", p.len());

    // The render: many colours, not one flat fill.
    let r = pixels(&img, render);
    let mean = r.iter().map(luminance).sum::<f32>() / r.len() as f32;
    let var = r.iter().map(|c| (luminance(c) - mean).powi(2)).sum::<f32>() / r.len() as f32;
    let colors = distinct_colors(&r);
    assert!(colors >= 32, "render looks blank: {colors} distinct colours");
    assert!(var > 25.0, "render looks flat: luminance variance {var}");
    assert!(mean > 5.0, "render is black");

    // Something is in view: the middle of the render is not just sky or floor.
    let (w, h) = (render[2] - render[0], render[3] - render[1]);
    let middle = [render[0] + w / 4, render[1] + h / 4, render[2] - w / 4, render[3] - h / 4];
    assert!(distinct_colors(&pixels(&img, middle)) >= 24, "nothing in the middle of the render");
}

/// Colours in `px`, quantised to 5 bits per channel.
fn distinct_colors(px: &[image::Rgba<u8>]) -> usize {
    let mut colors: Vec<[u8; 3]> = px.iter().map(|c| [c[0] >> 3, c[1] >> 3, c[2] >> 3]).collect();
    colors.sort_unstable();
    colors.dedup();
    colors.len()
}

/// Views `file` (with `extra` arguments), checks the screenshot, returns
/// stdout and stderr; `None` when skipped.
fn view_and_check(name: &str, file: Option<&Path>, extra: &[&std::ffi::OsStr]) -> Option<(String, String)> {
    if !have_xvfb() {
        // Under CI this fails: the viewer is only tested here.
        data::skip(&format!("xvfb-run not found, so the viewer test for {name} cannot run (install xvfb)"));
        return None;
    }
    let shot = out_dir().join(format!("{name}.png"));
    let _ = std::fs::remove_file(&shot);
    let (stdout, stderr) = run_viewer(file, &shot, extra);
    check_screenshot(&shot, &stdout);
    Some((stdout, stderr))
}

#[test]
fn viewer_shows_default_scene() {
    view_and_check("default", None, &[]);
}

#[test]
fn viewer_shows_skinned_cesium_man() {
    let asset = data::gltf_sample("CesiumMan/CesiumMan.glb");
    view_and_check("cesium_man", Some(&asset), &[]);
}

/// A bad file dropped on the window: the error is reported, the scene stays.
#[test]
fn dropping_a_bad_file_keeps_the_scene() {
    let bad = out_dir().join("not_a_model.glb");
    std::fs::write(&bad, b"glTF this is not").expect("write the bad file");
    let Some((stdout, stderr)) = view_and_check("bad_drop", None, &["--drop".as_ref(), bad.as_os_str()]) else {
        return;
    };
    assert!(stderr.contains("not_a_model.glb"), "error names the file: {stderr}");
    assert!(stderr.contains("current scene stays open"), "stderr: {stderr}");
    assert!(!stdout.contains("opened"), "stdout: {stdout}");
}

/// The figures of the viewer's exit line: display frames, those drawn while a frame was being
/// traced, frames traced, slowest display frame after the first (ms), slowest trace (ms).
fn responsiveness(stdout: &str) -> (u32, u32, u32, f64, f64) {
    let line = stdout.lines().find(|l| l.starts_with("kinema view: ") && l.contains("display frames")).expect("report");
    let nums: Vec<f64> = line
        .split(|c: char| !(c.is_ascii_digit() || c == '.'))
        .filter_map(|w| w.trim_matches('.').parse().ok())
        .collect();
    // "N display frames (M while ...), T frames traced, C cancelled; slowest display frame after the first X ms, slowest trace Y ms"
    (nums[0] as u32, nums[1] as u32, nums[2] as u32, nums[4], nums[5])
}

/// A slow frame (path tracing, 64 samples per pixel in one frame) is traced on the render
/// thread while the window keeps drawing: every display frame but the first (GPU set-up) and
/// the screenshot's (which waits for the image on purpose) is much shorter than the trace in
/// flight.
#[test]
fn the_window_keeps_drawing_while_a_slow_frame_traces() {
    let args: Vec<&std::ffi::OsStr> = ["--mode", "path", "--spp", "64"].iter().map(|s| s.as_ref()).collect();
    let Some((stdout, _)) = view_and_check("slow_frame", None, &args) else { return };
    let (display, while_tracing, traced, slowest_display, slowest_trace) = responsiveness(&stdout);
    eprintln!(
        "slow_frame: {display} display frames, {while_tracing} while tracing, {traced} traced; slowest display \
         frame after the first {slowest_display} ms, slowest trace {slowest_trace} ms"
    );
    assert_eq!(display, FRAMES.parse::<u32>().unwrap(), "{stdout}");
    assert!(traced >= 1, "the screenshot shows a finished frame: {stdout}");
    assert!(while_tracing * 4 >= display * 3, "most display frames drew during a trace: {stdout}");
    assert!(
        slowest_display * 3.0 < slowest_trace,
        "display frames ({slowest_display} ms) must not wait for the trace ({slowest_trace} ms): {stdout}"
    );
}

/// `--overlay`: the refitted exploding clip's leaf boxes are drawn, red with bloat, and the
/// side-by-side comparison adds the fresh rebuild's cyan boxes.
#[test]
fn viewer_draws_the_box_overlay() {
    let asset = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/stress_explode.glb");
    let args: Vec<&std::ffi::OsStr> =
        ["--policy", "refit", "--overlay", "blas:leaves,rebuilt:side,skeleton"].iter().map(|s| s.as_ref()).collect();
    let Some((stdout, _)) = view_and_check("overlay", Some(&asset), &args) else { return };
    let img = image::open(out_dir().join("overlay.png")).expect("read the screenshot").to_rgba8();
    let (_, render) = layout(&stdout);
    let px = pixels(&img, render);
    let red = px.iter().filter(|p| p[0] > 200 && p[1] < 90 && p[2] < 90).count();
    let cyan = px.iter().filter(|p| p[0] < 90 && p[1] > 170 && p[2] > 220).count();
    assert!(red > 500 && cyan > 500, "red (bloated) {red}, cyan (rebuilt) {cyan} of {} pixels", px.len());
}

/// `--env`: a map that cannot be read is reported and the viewer keeps running on the
/// default sky; a good one lights the scene (a red sky shows red in the render).
#[test]
fn viewer_lights_with_an_env_map_and_survives_a_bad_one() {
    let dir = out_dir();
    let bad = dir.join("truncated_sky.hdr");
    std::fs::write(&bad, b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 64 +X 128\n\x02\x02").expect("write the bad map");
    let args: Vec<&std::ffi::OsStr> = vec!["--env".as_ref(), bad.as_os_str()];
    let Some((_, stderr)) = view_and_check("env_bad", None, &args) else { return };
    assert!(stderr.contains("truncated_sky.hdr") && stderr.contains("default sky"), "{stderr}");
    let good = dir.join("red_sky.hdr");
    let px: Vec<image::Rgb<f32>> =
        (0..64 * 32).map(|i| image::Rgb(if i < 64 * 16 { [3.0, 0.1, 0.1] } else { [0.2; 3] })).collect();
    let mut bytes = Vec::new();
    image::codecs::hdr::HdrEncoder::new(&mut bytes).encode(&px, 64, 32).expect("encode the map");
    std::fs::write(&good, bytes).expect("write the map");
    let args: Vec<&std::ffi::OsStr> = vec!["--env".as_ref(), good.as_os_str()];
    let Some((stdout, _)) = view_and_check("env_red", None, &args) else { return };
    let img = image::open(dir.join("env_red.png")).expect("read the screenshot").to_rgba8();
    let (_, render) = layout(&stdout);
    let px = pixels(&img, render);
    // Red after tone mapping: red well above green and blue (the default sky is blue-grey).
    let red =
        px.iter().filter(|p| i32::from(p[0]) > i32::from(p[1]) + 80 && i32::from(p[0]) > i32::from(p[2]) + 80).count();
    assert!(red * 10 > px.len(), "the red sky is not in the render: {red} of {}", px.len());
}

/// `--morph`: weights set by hand reach the render thread (the static morphed mesh is
/// deformed and the picture changes); a bad node is reported and the viewer keeps running.
#[test]
fn viewer_applies_hand_set_morph_weights() {
    let asset = data::gltf_sample("MorphPrimitivesTest/MorphPrimitivesTest.gltf");
    let Some((stdout, _)) = view_and_check("morph_file", Some(&asset), &[]) else { return };
    let args: Vec<&std::ffi::OsStr> = ["--morph", "1=1"].iter().map(|s| s.as_ref()).collect();
    let Some((stdout_set, _)) = view_and_check("morph_set", Some(&asset), &args) else { return };
    let (_, render) = layout(&stdout);
    assert_eq!(layout(&stdout_set).1, render);
    let shot = |n: &str| image::open(out_dir().join(n)).expect("read the screenshot").to_rgba8();
    let (a, b) = (pixels(&shot("morph_file.png"), render), pixels(&shot("morph_set.png"), render));
    let differ = a.iter().zip(&b).filter(|(x, y)| x != y).count();
    assert!(differ * 50 > a.len(), "weight 1 should change the mesh: {differ} of {} pixels differ", a.len());
    let args: Vec<&std::ffi::OsStr> = ["--morph", "0=1"].iter().map(|s| s.as_ref()).collect();
    let Some((_, stderr)) = view_and_check("morph_bad", Some(&asset), &args) else { return };
    assert!(stderr.contains("node 0 has no mesh with morph targets"), "{stderr}");
}

/// `--clip A,B --clip-offset`: the viewer opens on a mix of Fox's clips with one shifted, and
/// names a clip it does not have while it keeps playing the first.
#[test]
fn viewer_opens_on_a_clip_mix() {
    let asset = data::gltf_sample("Fox/Fox.glb");
    let args: Vec<&std::ffi::OsStr> =
        ["--clip", "Walk,Run", "--clip-offset", "Run=0.4"].iter().map(|s| s.as_ref()).collect();
    let Some((_, stderr)) = view_and_check("clip_mix", Some(&asset), &args) else { return };
    assert!(!stderr.contains("kinema view:"), "no problem is reported: {stderr}");
    let args: Vec<&std::ffi::OsStr> = ["--clip", "Walk,Fly"].iter().map(|s| s.as_ref()).collect();
    let Some((_, stderr)) = view_and_check("clip_bad", Some(&asset), &args) else { return };
    assert!(stderr.contains("no clip \"Fly\"") && stderr.contains("the first clip plays"), "{stderr}");
}
