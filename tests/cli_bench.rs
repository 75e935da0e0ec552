//! `kinema bench`: the JSON matches docs/bench-schema.md (read from the page itself, checked
//! both ways), the figures add up, and the CSV and plot are written.

use serde_json::Value;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// Runs the `kinema` binary with `args`.
fn kinema(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_kinema")).args(args).output().expect("run kinema")
}

/// A fresh scratch folder for one test.
fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create scratch dir");
    dir
}

/// The heading of the `--crowd-scaling` section of docs/bench-schema.md.
const SCALING_HEADING: &str = "## `kinema bench --crowd N --crowd-scaling";

/// `(field path, type)` rows of the bench report's schema table in docs/bench-schema.md.
fn schema() -> Vec<(String, String)> {
    let page = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/bench-schema.md"))
        .expect("docs/bench-schema.md");
    let report = page.split(SCALING_HEADING).next().unwrap_or_default();
    schema_rows(report)
}

/// `(field path, type)` rows of the `--crowd-scaling` document's table.
fn scaling_schema() -> Vec<(String, String)> {
    let page = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/bench-schema.md"))
        .expect("docs/bench-schema.md");
    schema_rows(page.split(SCALING_HEADING).nth(1).expect("the --crowd-scaling section"))
}

fn schema_rows(page: &str) -> Vec<(String, String)> {
    page.lines()
        .filter(|l| l.starts_with("| `"))
        .map(|l| {
            let cells: Vec<&str> = l.split(" | ").collect();
            (cells[0].trim_start_matches("| ").trim_matches('`').to_owned(), cells[1].replace("\\|", "|"))
        })
        .collect()
}

/// Every value at `path` (`a[].b` visits field `b` of each element of array `a`; fields under
/// a `null` object, documented as `object|null`, are absent with it).
fn values<'a>(v: &'a Value, path: &str) -> Vec<&'a Value> {
    let mut here = vec![v];
    for seg in path.split('.') {
        let (name, each) = match seg.strip_suffix("[]") {
            Some(n) => (n, true),
            None => (seg, false),
        };
        here.retain(|v| !v.is_null());
        let next: Vec<&Value> = here.iter().filter_map(|v| v.get(name)).collect();
        assert_eq!(next.len(), here.len(), "field {path:?} missing somewhere");
        here = if each { next.iter().flat_map(|a| a.as_array().expect("array").iter()).collect() } else { next };
    }
    here
}

fn has_type(v: &Value, ty: &str) -> bool {
    match ty {
        "string" => v.is_string(),
        "integer" => v.is_u64(),
        "number" => v.as_f64().is_some_and(f64::is_finite),
        "number|null" => v.is_null() || v.as_f64().is_some_and(f64::is_finite),
        "integer|null" => v.is_null() || v.is_u64(),
        "string|null" => v.is_null() || v.is_string(),
        "object|null" => v.is_null() || v.is_object(),
        "array" => v.is_array(),
        "boolean" => v.is_boolean(),
        "object" => v.is_object(),
        other => panic!("schema type {other:?} is not one of the documented types"),
    }
}

/// Every field path present in `v`, in the schema's notation (arrays of objects descended).
fn present(v: &Value, prefix: &str, out: &mut BTreeSet<String>) {
    let Some(obj) = v.as_object() else { return };
    for (k, child) in obj {
        let path = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
        out.insert(path.clone());
        match child {
            Value::Array(items) if items.iter().any(Value::is_object) => {
                for item in items {
                    present(item, &format!("{path}[]"), out);
                }
            }
            Value::Object(_) => present(child, &path, out),
            _ => {}
        }
    }
}

fn bench(dir: &Path, extra: &[&str]) -> Value {
    let json = dir.join("bench.json");
    let mut args = vec!["bench", "--frames", "4", "--size", "40x24", "--json", json.to_str().unwrap()];
    args.extend_from_slice(extra);
    let out = kinema(&args);
    assert!(out.status.success(), "bench failed: {}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&std::fs::read(&json).expect("json written")).expect("valid JSON")
}

#[test]
fn json_matches_the_documented_schema() {
    let dir = scratch("bench_schema");
    let report = bench(&dir, &["--policies", "refit,rebuild,every:2,sah:1.2,auto", "--builders", "fast,high"]);
    let rows = schema();
    assert!(rows.len() > 30, "schema table parsed: {rows:?}");
    for (path, ty) in &rows {
        for v in values(&report, path) {
            assert!(has_type(v, ty), "{path} should be {ty}, is {v}");
        }
    }
    let documented: BTreeSet<String> = rows.iter().map(|r| r.0.clone()).collect();
    let mut found = BTreeSet::new();
    present(&report, "", &mut found);
    let undocumented: Vec<_> = found.difference(&documented).collect();
    assert!(undocumented.is_empty(), "fields missing from docs/bench-schema.md: {undocumented:?}");
    assert_eq!(report["policies"].as_array().unwrap().len(), 10, "5 policies x 2 builders");
    // Each policy says what it did to the deforming tentacle, and the SAH policy why.
    for p in report["policies"].as_array().unwrap() {
        let b = &p["blas"][0];
        assert_eq!(b["name"], "tentacle #0", "{p}");
        let (rebuilds, refits) = (b["rebuilds"].as_u64().unwrap(), b["refits"].as_u64().unwrap());
        assert_eq!(rebuilds + refits, report["frames"].as_u64().unwrap(), "one action per frame: {b}");
        if p["policy"] == "sah:1.2" {
            assert!(b["last_reason"].as_str().unwrap().starts_with("SAH ratio "), "{b}");
        }
        if p["policy"] == "refit" {
            assert!(b["last_rebuild_reason"].is_null() && b["last_reason"] == "the policy never rebuilds", "{b}");
        }
        let kept = &b["auto_kept"];
        let n: u64 = ["refit", "rotate", "partial", "tsah"].iter().map(|k| kept[k].as_u64().unwrap()).sum();
        if p["policy"] == "auto" {
            // The first frame swaps the clip-aware tree in; every later update that is not a
            // rebuild, or a background rebuild's swap, keeps the tree by one strategy.
            let background = b["background_rebuild_frames"].as_array().unwrap().len() as u64;
            assert_eq!(n, refits - 1 - background, "{b}");
            assert!(kept["tsah"].as_u64().unwrap() > 0, "the tentacle's clip tree is cheapest at first: {b}");
        } else {
            assert_eq!(n, 0, "{b}");
        }
    }
    assert!(report["crowd"].is_null(), "no crowd asked for");
    // A crowd: its object is documented field by field too, and says what it shares.
    let crowd = bench(&dir, &["--policies", "refit", "--crowd", "6", "--crowd-phases", "2"]);
    let mut found = BTreeSet::new();
    present(&crowd, "", &mut found);
    let undocumented: Vec<_> = found.difference(&documented).collect();
    assert!(undocumented.is_empty(), "crowd fields missing from docs/bench-schema.md: {undocumented:?}");
    for (path, ty) in &rows {
        for v in values(&crowd, path) {
            assert!(has_type(v, ty), "{path} should be {ty}, is {v}");
        }
    }
    let c = &crowd["crowd"];
    assert_eq!((c["members"].as_u64(), c["phases"].as_u64()), (Some(6), Some(2)));
    assert!(c["groups"].as_u64().is_some_and(|g| (1..=2).contains(&g)), "{c}");
    assert_eq!(c["deforming_blases"], c["groups"], "one BLAS per phase group");
    assert_eq!(c["deforming_instances"].as_u64(), Some(6), "one tentacle per member");
}

#[test]
fn figures_add_up() {
    let dir = scratch("bench_figures");
    let csv = dir.join("bench.csv");
    let report = bench(&dir, &["--policies", "refit,rebuild,auto", "--csv", csv.to_str().unwrap()]);
    assert_eq!((report["scene"].as_str(), report["frames"].as_u64()), (Some("embedded default"), Some(4)));
    assert!(report["triangles"].as_u64().unwrap() > 1000);
    let policies = report["policies"].as_array().unwrap();
    for p in policies {
        let frames = p["per_frame"].as_array().unwrap();
        assert_eq!(frames.len(), 4);
        let sum: f64 = frames.iter().map(|f| f["total_ms"].as_f64().unwrap()).sum();
        assert!((sum - p["total_ms"].as_f64().unwrap()).abs() < 1e-6 * sum.max(1.0));
        assert!(frames
            .iter()
            .all(|f| f["rays"].as_u64().unwrap() >= 40 * 24 && f["sah_ratio"].as_f64().unwrap() >= 1.0));
    }
    // The default scene has one deforming BLAS (the tentacle): refit rebuilds it only on frame 0.
    let by = |name: &str| policies.iter().find(|p| p["policy"] == name).unwrap();
    assert_eq!(by("refit")["rebuilds"].as_u64(), Some(1));
    assert_eq!(by("rebuild")["rebuilds"].as_u64(), Some(4));
    assert_eq!(by("rebuild")["max_sah_ratio"].as_f64(), Some(1.0));
    // A rebuild is the fresh build itself; a refit's tree is measured against one each frame.
    assert_eq!(by("rebuild")["max_sah_vs_fresh"].as_f64(), Some(1.0));
    let refit_vs_fresh: Vec<f64> =
        by("refit")["per_frame"].as_array().unwrap().iter().map(|f| f["sah_vs_fresh"].as_f64().unwrap()).collect();
    assert!(refit_vs_fresh[0] == 1.0 && refit_vs_fresh.iter().all(|&r| r > 0.5), "{refit_vs_fresh:?}");
    let best = ["refit", "rebuild"].map(|n| by(n)["ratio_to_best_fixed"].as_f64().unwrap());
    assert!(best.contains(&1.0) && best.iter().all(|&r| r >= 1.0), "{best:?}");
    let text = std::fs::read_to_string(&csv).expect("csv written");
    let lines: Vec<&str> = text.lines().collect();
    assert!(lines[0].starts_with("policy,builder,frame,t,") && lines.len() == 1 + 3 * 4, "{text}");
}

#[test]
fn plot_is_a_png_with_one_colour_per_policy() {
    let dir = scratch("bench_plot");
    let png = dir.join("plot.png");
    bench(&dir, &["--policies", "refit,rebuild", "--plot", png.to_str().unwrap()]);
    let img = image::open(&png).expect("a PNG").to_rgb8();
    assert_eq!(img.width(), 1000);
    for colour in [[31, 119, 180], [214, 39, 40]] {
        assert!(img.pixels().filter(|p| p.0 == colour).count() > 50, "a line drawn in {colour:?}");
    }
}

#[test]
fn trade_table_rows_agree_where_they_must() {
    // Three frames: the clip loops, so with two (its ends) a stale frame would look fresh.
    let out = kinema(&["bench", "--trade", "--frames", "3", "--size", "32x18"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    let rows: Vec<Vec<&str>> =
        text.lines().filter(|l| l.starts_with("| ")).map(|l| l.split('|').map(str::trim).collect()).collect();
    let rmse = |knob: &str| -> Vec<&str> { rows.iter().filter(|r| r[1] == knob).map(|r| r[4]).collect() };
    let policies = rmse("policy");
    let builders = rmse("builder");
    assert_eq!(policies.len(), 11, "nine exact policies and stale:2, stale:4: {text}");
    let (exact, stale) = policies.split_at(9);
    // Exact policies and builders change the trees, never the hits: the images are identical.
    assert!(exact.iter().chain(&builders).all(|e| *e == policies[0]), "{text}");
    // The lossy one traces an old shape of the tentacle on the second frame: more error.
    let num = |e: &str| e.parse::<f64>().expect("an RMSE");
    assert!(stale.iter().all(|e| num(e) > num(exact[0])), "stale frames cost accuracy: {text}");
    // Fewer skin influences bend the tentacle less exactly: never less error than all of them.
    let influences: Vec<f64> = rmse("influences").iter().map(|e| num(e)).collect();
    assert_eq!(influences.len(), 2, "top 2 and top 1: {text}");
    assert!(influences[1] >= influences[0] && influences[0] >= num(exact[0]), "{influences:?}: {text}");
    assert!(influences[1] > num(exact[0]), "one influence per vertex changes the image: {text}");
    // 16-bit vertices move each vertex by at most half a grid step: an image within a hair of
    // the exact one (at 32x18, usually the same to five digits), and the note compares times.
    let vertices = rmse("vertices");
    assert_eq!(vertices.len(), 2, "f32 and u16: {text}");
    assert_eq!(vertices[0], policies[0], "f32 is the baseline: {text}");
    assert!((num(vertices[1]) - num(vertices[0])).abs() < 2e-3, "{vertices:?}: {text}");
    assert!(text.contains("| vertices | u16 |") && text.contains("BLAS updates"), "{text}");
    let spp: Vec<f64> = rmse("spp").iter().map(|e| e.parse().unwrap()).collect();
    assert!(spp.windows(2).all(|w| w[1] <= w[0]), "more samples, less error: {spp:?}");
    assert!(text.contains("(watertight: 0)"), "no edge ray slips past the watertight test: {text}");
}

/// `--crowd-scaling`: one row per size (10, 30 up to N), documented both ways, the medians
/// adding up, each size's full report inside, and the log-log plot drawn.
#[test]
fn crowd_scaling_rows_match_the_documented_schema() {
    let dir = scratch("bench_scaling");
    let plot = dir.join("scaling.png");
    let extra = ["--policies", "refit,rebuild", "--crowd", "40", "--crowd-scaling", "--plot", plot.to_str().unwrap()];
    let doc = bench(&dir, &extra);
    let rows = scaling_schema();
    assert!(rows.len() > 10, "scaling schema parsed: {rows:?}");
    let mut found = BTreeSet::new();
    let mut top = doc.clone();
    top.as_object_mut().unwrap().remove("reports");
    present(&top, "", &mut found);
    let documented: BTreeSet<String> = rows.iter().map(|(p, _)| p.clone()).collect();
    let undocumented: Vec<_> = found.difference(&documented).collect();
    assert!(undocumented.is_empty(), "fields missing from the scaling section: {undocumented:?}");
    for (path, ty) in &rows {
        for v in values(&doc, path) {
            assert!(has_type(v, ty), "{path} should be {ty}, is {v}");
        }
    }
    assert_eq!((doc["schema"].as_u64(), doc["policy"].as_str()), (Some(1), Some("refit")), "the first policy");
    let members: Vec<u64> = doc["rows"].as_array().unwrap().iter().map(|r| r["members"].as_u64().unwrap()).collect();
    assert_eq!(members, [10, 30, 40]);
    for r in doc["rows"].as_array().unwrap() {
        let parts: f64 = ["animate_ms", "deform_ms", "blas_ms", "tlas_ms"].iter().map(|k| r[k].as_f64().unwrap()).sum();
        assert!(r["update_ms"].as_f64().unwrap() > 0.0 && parts > 0.0, "{r}");
    }
    assert_eq!(doc["rows"][0]["growth_vs_linear"].as_f64(), Some(1.0));
    let reports = doc["reports"].as_array().unwrap();
    assert_eq!(reports.len(), 3);
    for (rep, n) in reports.iter().zip(members) {
        assert_eq!(rep["crowd"]["members"].as_u64(), Some(n));
        let policies: Vec<&str> =
            rep["policies"].as_array().unwrap().iter().map(|p| p["policy"].as_str().unwrap()).collect();
        assert_eq!(policies, ["refit"], "only the first policy is run");
    }
    let img = image::open(&plot).expect("the plot is a PNG").to_rgb8();
    let colours: BTreeSet<[u8; 3]> = img.pixels().map(|p| p.0).collect();
    assert!(colours.len() > 20, "the plot has lines and text, not a blank page");
    // --crowd-scaling needs --crowd.
    let out = kinema(&["bench", "--crowd-scaling", "--frames", "2"]);
    assert!(!out.status.success());
}
