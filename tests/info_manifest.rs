//! `kinema info --json` on every animated sample (tests/data/gltf) and bench
//! mesh agrees with the counts in the MANIFEST.md tables (parsed here, not
//! copied). The bench sphere flakes are generated; the other bench meshes come
//! from the optional ../shared/bench (skipped when absent, outside CI). With
//! ../shared present, the copies in tests/data are checked against it.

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
    let dir = repo_root().join("tests/data/gltf");
    let manifest = std::fs::read_to_string(dir.join("MANIFEST.md")).expect("tests/data/gltf/MANIFEST.md");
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
    let dir = repo_root().join("tests/data/gltf");
    let manifest = std::fs::read_to_string(dir.join("MANIFEST.md")).expect("tests/data/gltf/MANIFEST.md");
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
    let manifest = std::fs::read_to_string(bench_manifest()).expect("bench MANIFEST.md");
    let rows = table_rows(&manifest, "file");
    assert!(rows.len() >= 6, "bench table not found");
    for row in rows {
        let file = row[0].split_whitespace().next().expect("file");
        let Some(path) = bench_mesh(file) else { continue };
        let info = info_json(&path);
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
            let name = row[0].split("(").nth(1).expect("indexed").split_whitespace().next().expect("name");
            let Some(path) = bench_mesh(name.trim_end_matches(':')) else { continue };
            let indexed = info_json(&path);
            assert_eq!(indexed["vertices"].as_u64(), Some(v));
            assert_eq!(indexed["triangles"].as_u64(), Some(tris));
        }
    }
}

/// Every file of `tests/data` is a byte-identical copy of the developer set in `../shared`
/// (the gltf MANIFEST.md excepted: its introduction differs, its tables do not).
#[test]
fn test_data_copies_match_shared() {
    let Some(shared) = shared_file("assets/gltf") else { return };
    let data = repo_root().join("tests/data");
    let mut checked = 0;
    let mut dirs = vec![data.clone()];
    while let Some(dir) = dirs.pop() {
        for entry in std::fs::read_dir(&dir).expect("read tests/data") {
            let path = entry.expect("dir entry").path();
            if path.is_dir() {
                dirs.push(path);
                continue;
            }
            let rel = path.strip_prefix(&data).expect("under tests/data").to_string_lossy().replace('\\', "/");
            if rel.starts_with("optimised/") {
                continue; // made here from the copies (tests/data/optimised/README.md), not copied
            }
            let original = match rel.strip_prefix("gltf/") {
                Some(r) => shared.join(r),
                None => shared.join("../..").join(&rel),
            };
            let (copy, orig) = (std::fs::read(&path).expect("copy"), std::fs::read(&original));
            if rel == "gltf/MANIFEST.md" {
                let tables = |t: &str| t[t.find("\n| name |").expect("asset table")..].to_string();
                let orig = String::from_utf8(orig.expect("shared MANIFEST.md")).expect("utf-8");
                assert_eq!(tables(&String::from_utf8(copy).expect("utf-8")), tables(&orig), "{rel}: tables differ");
            } else {
                assert!(orig.as_deref().is_ok_and(|o| o == copy), "{rel} differs from {}", original.display());
            }
            checked += 1;
        }
    }
    assert!(checked >= 30, "only {checked} files in tests/data");
}

/// The generated sphere flakes are the developer set's meshes, vertex for vertex.
#[test]
fn generated_sphere_flakes_match_shared() {
    for depth in [3, 4] {
        let Some(path) = shared_bench(&format!("sphereflake_d{depth}.glb")) else { continue };
        let bytes = std::fs::read(&path).expect("read the shared sphere flake");
        let word = |at: usize| u32::from_le_bytes(bytes[at..at + 4].try_into().expect("4 bytes")) as usize;
        let json_len = word(12);
        let bin = &bytes[28 + json_len..28 + json_len + word(20 + json_len)];
        let ours = sphere_flake_triangles(depth);
        assert_eq!(ours.len() * 12, bin.len(), "d{depth}: vertex count");
        for (i, (p, chunk)) in ours.iter().zip(bin.chunks_exact(12)).enumerate() {
            let q: Vec<f32> =
                chunk.chunks_exact(4).map(|c| f32::from_le_bytes(c.try_into().expect("4 bytes"))).collect();
            for a in 0..3 {
                assert!((p[a] - q[a]).abs() <= 1e-5, "d{depth} vertex {i}: {p:?} vs {q:?}");
            }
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
