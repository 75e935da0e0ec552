//! `kinema info --json` on every shared asset and bench mesh agrees with
//! the counts in the shared MANIFEST.md tables (parsed here, not copied).

mod support;

use serde_json::Value;
use support::*;

/// The `| ... |` rows of the first markdown table whose header starts with `first_header`.
fn table_rows(text: &str, first_header: &str) -> Vec<Vec<String>> {
    let mut rows = Vec::new();
    let mut inside = false;
    for line in text.lines() {
        let line = line.trim();
        if line.starts_with(&format!("| {first_header} |")) {
            inside = true;
            continue;
        }
        if !inside {
            continue;
        }
        if !line.starts_with('|') {
            break;
        }
        if line.starts_with("|---") {
            continue;
        }
        rows.push(line.trim_matches('|').split('|').map(|c| c.trim().to_string()).collect());
    }
    rows
}

/// The integer just before `word` in `text` ("22 nodes" -> 22).
fn number_before(text: &str, word: &str) -> Option<u64> {
    let at = text.find(word)?;
    let digits: String = text[..at].trim_end().chars().rev().take_while(|c| c.is_ascii_digit() || *c == ',').collect();
    digits.chars().rev().filter(char::is_ascii_digit).collect::<String>().parse().ok()
}

fn json_len(v: &Value, key: &str) -> u64 {
    v[key].as_array().map_or(0, |a| a.len() as u64)
}

#[test]
fn gltf_assets_match_the_manifest() {
    let dir = shared().join("assets/gltf");
    let manifest = std::fs::read_to_string(dir.join("MANIFEST.md")).expect("shared MANIFEST.md");
    let rows = table_rows(&manifest, "name");
    assert!(rows.len() >= 11, "manifest table not found");
    for row in rows {
        let (name, file, features) = (&row[0], row[1].split_whitespace().next().expect("file"), &row[7]);
        let info = info_json(&dir.join(name).join(file));
        let ctx = format!("{name}: {features}");
        assert_eq!(info["nodes"].as_u64(), number_before(features, " nodes"), "{ctx}");
        assert_eq!(info["meshes"].as_u64(), number_before(features, " meshes/"), "{ctx}");
        assert_eq!(info["primitives"].as_u64(), number_before(features, " prims,"), "{ctx}");
        assert_eq!(info["triangles"].as_u64(), number_before(features, " tris"), "{ctx}");
        assert_eq!(json_len(&info, "clips"), number_before(features, " anim").unwrap_or(0), "{ctx}");
        let channels: u64 =
            info["clips"].as_array().expect("clips").iter().map(|c| c["channels"].as_u64().unwrap_or(0)).sum();
        assert_eq!(channels, number_before(features, " ch").unwrap_or(0), "{ctx}");
        match number_before(features, ")").filter(|_| features.starts_with("skins")) {
            Some(joints) => assert_eq!(info["skins"][0]["joints"].as_u64(), Some(joints), "{ctx}"),
            None => assert_eq!(json_len(&info, "skins"), 0, "{ctx}"),
        }
        let targets = if features.contains("no morph") { Some(0) } else { number_before(features, " targets max") };
        assert_eq!(info["morph_targets"].as_u64(), targets, "{ctx}");
        let images = if features.contains("no textures") { Some(0) } else { number_before(features, " images") };
        assert_eq!(info["textures"].as_u64(), images, "{ctx}");
        for key in ["vertices", "materials", "lights", "cameras", "bounds", "warnings"] {
            assert!(!info[key].is_null(), "{name}: key {key} missing");
        }
    }
}

#[test]
fn clip_names_and_durations_match_the_manifest() {
    let dir = shared().join("assets/gltf");
    let manifest = std::fs::read_to_string(dir.join("MANIFEST.md")).expect("shared MANIFEST.md");
    // The verification table lists "Name 3.417s" per clip ("?" for unnamed).
    let rows: Vec<Vec<String>> = manifest
        .lines()
        .skip_while(|l| !l.starts_with("## Verification"))
        .filter(|l| l.starts_with("| ") && !l.starts_with("| name"))
        .map(|l| l.trim_matches('|').split('|').map(|c| c.trim().to_string()).collect())
        .collect();
    assert!(rows.len() >= 11, "verification table not found");
    for row in rows {
        let name = &row[0];
        let file = std::fs::read_dir(dir.join(name))
            .expect("asset dir")
            .filter_map(Result::ok)
            .map(|e| e.path())
            .find(|p| p.extension().is_some_and(|e| e == "gltf" || e == "glb"))
            .expect("asset file");
        let info = info_json(&file);
        let clips = info["clips"].as_array().expect("clips");
        let listed: Vec<(&str, f64)> = row[6]
            .split(',')
            .filter(|s| !s.trim().is_empty())
            .map(|s| {
                let (n, d) = s.trim().rsplit_once(' ').expect("name duration");
                (n, d.trim_end_matches('s').parse().expect("duration"))
            })
            .collect();
        assert_eq!(clips.len(), listed.len(), "{name}");
        for (clip, (n, d)) in clips.iter().zip(listed) {
            if n != "?" {
                assert_eq!(clip["name"].as_str(), Some(n), "{name}");
            }
            let got = clip["duration"].as_f64().expect("duration");
            assert!((got - d).abs() < 1e-3, "{name}: clip {n} lasts {got} s, manifest says {d} s");
        }
    }
}

#[test]
fn bench_meshes_match_the_manifest() {
    let dir = shared().join("bench");
    let manifest = std::fs::read_to_string(dir.join("MANIFEST.md")).expect("bench MANIFEST.md");
    let rows = table_rows(&manifest, "file");
    assert!(rows.len() >= 6, "bench table not found");
    for row in rows {
        let file = row[0].split_whitespace().next().expect("file");
        let info = info_json(&dir.join(file));
        let tris: u64 = row[1].split_whitespace().next().expect("count").replace(',', "").parse().expect("triangles");
        assert_eq!(info["triangles"].as_u64(), Some(tris), "{file}");
        assert_eq!(info["triangles"].as_u64().map(|t| t * 3), info["vertices"].as_u64(), "{file} is non-indexed");
        let nums: Vec<f64> = row[2]
            .replace(['(', ')', '>', ','], " ")
            .split_whitespace()
            .filter_map(|s| s.trim_end_matches('-').parse().ok())
            .collect();
        assert_eq!(nums.len(), 6, "{file}: bounds {}", row[2]);
        for (axis, (lo, hi)) in nums[..3].iter().zip(&nums[3..]).enumerate() {
            let min = info["bounds"]["min"][axis].as_f64().expect("min");
            let max = info["bounds"]["max"][axis].as_f64().expect("max");
            assert!((min - lo).abs() < 1.5e-3 && (max - hi).abs() < 1.5e-3, "{file} axis {axis}: {min}..{max}");
        }
        if let Some(v) = number_before(&row[0], " vertices") {
            let indexed = info_json(
                &dir.join(
                    row[0]
                        .split("(")
                        .nth(1)
                        .expect("indexed")
                        .split_whitespace()
                        .next()
                        .expect("name")
                        .trim_end_matches(':'),
                ),
            );
            assert_eq!(indexed["vertices"].as_u64(), Some(v));
            assert_eq!(indexed["triangles"].as_u64(), Some(tris));
        }
    }
}

#[test]
fn default_scene_info_has_every_key() {
    let out = kinema(&["info", "--json"]);
    assert!(out.status.success());
    let info: Value = serde_json::from_slice(&out.stdout).expect("json");
    assert_eq!(info["skins"][0]["joints"].as_u64(), Some(8));
    assert_eq!(info["lights"].as_u64(), Some(2));
    assert_eq!(info["cameras"].as_u64(), Some(1));
    assert!(info["triangles"].as_u64().unwrap_or(0) > 1000);
    let text = kinema(&["info"]);
    assert!(String::from_utf8_lossy(&text.stdout).contains("default scene"));
}
