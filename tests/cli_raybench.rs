//! `kinema raybench --json` traces the standard rays and its checksums agree
//! with the Embree reference figures in shared/bench/MANIFEST.md (copied to
//! tests/data/bench/). The sphere flake is generated; legocar and suzanne come
//! from the optional ../shared/bench (skipped when absent, outside CI).

mod support;

use serde_json::Value;
use support::*;

/// The reference row for `file`: primary hits, primary sum of t, shadow
/// occluded, diffuse hits.
fn reference(file: &str) -> (u64, f64, u64, u64) {
    let text = std::fs::read_to_string(bench_manifest()).expect("manifest");
    let row = text
        .lines()
        .skip_while(|l| !l.starts_with("## Reference checksums"))
        .find(|l| l.starts_with(&format!("| {file} |")))
        .expect("reference row");
    let cells: Vec<&str> = row.trim_matches('|').split('|').map(str::trim).collect();
    (
        cells[1].parse().expect("hits"),
        cells[2].parse().expect("sum t"),
        cells[4].parse().expect("occluded"),
        cells[5].parse().expect("diffuse"),
    )
}

fn raybench(file: &str, path: &std::path::Path) -> Value {
    let out = kinema(&["raybench", path.to_str().expect("utf-8"), "--json", "--runs", "1"]);
    assert!(out.status.success(), "{file}: {}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).expect("json")
}

#[test]
fn checksums_agree_with_embree() {
    for file in ["legocar.glb", "suzanne.glb", "sphereflake_d3.glb"] {
        let Some(path) = bench_mesh(file) else { continue };
        let r = raybench(file, &path);
        let (hits, sum_t, occluded, diffuse) = reference(file);
        for key in ["triangles", "builder", "build_ms", "sah", "nodes", "refit_ms"] {
            assert!(!r[key].is_null(), "{file}: {key} missing");
        }
        assert_eq!(r["primary"]["rays"].as_u64(), Some(307_200));
        let h = r["primary"]["hits"].as_u64().expect("hits");
        assert!(h.abs_diff(hits) <= 2, "{file}: primary hits {h} vs {hits}");
        let s = r["primary"]["sum_t"].as_f64().expect("sum_t");
        assert!(((s - sum_t) / sum_t).abs() < 2e-5, "{file}: sum t {s} vs {sum_t}");
        let o = r["shadow"]["hits"].as_u64().expect("occluded");
        assert!(o.abs_diff(occluded) <= 10, "{file}: occluded {o} vs {occluded}");
        let d = r["diffuse"]["hits"].as_u64().expect("diffuse");
        assert!(d.abs_diff(diffuse) <= 10, "{file}: diffuse hits {d} vs {diffuse}");
        assert!(r["primary"]["mrays_per_s"].as_f64().is_some_and(|m| m > 0.0));
    }
}

#[test]
fn threads_do_not_change_checksums() {
    for file in ["legocar.glb", "sphereflake_d3.glb"] {
        let Some(path) = bench_mesh(file) else { continue };
        let one = kinema(&["raybench", path.to_str().expect("utf-8"), "--json", "--runs", "1"]);
        let two = kinema(&["raybench", path.to_str().expect("utf-8"), "--json", "--runs", "1", "--threads", "2"]);
        let (a, b): (Value, Value) =
            (serde_json::from_slice(&one.stdout).expect("json"), serde_json::from_slice(&two.stdout).expect("json"));
        for kind in ["primary", "shadow", "diffuse"] {
            assert!(a[kind]["hits"].as_u64().is_some(), "{file}: {kind} hits missing");
            assert_eq!(a[kind]["hits"], b[kind]["hits"], "{file}");
            assert_eq!(a[kind]["sum_t"], b[kind]["sum_t"], "{file}");
        }
    }
}

/// `--isa NAME` runs the rays on that kernel path and reports it as `"isa"`; every path the
/// CPU runs gives the same checksums bit for bit (sum of t printed in full), and the default
/// is the widest. A path the CPU lacks, or an unknown name, is a clear error.
#[test]
fn every_kernel_path_gives_the_same_checksums() {
    let Some(path) = bench_mesh("sphereflake_d3.glb") else { return };
    let file = path.to_str().expect("utf-8");
    let default = raybench("sphereflake_d3.glb", &path);
    let widest = default["isa"].as_str().expect("isa reported").to_string();
    let mut ran = Vec::new();
    for isa in ["portable", "sse2", "avx2", "avx512"] {
        let out = kinema(&["raybench", file, "--json", "--runs", "1", "--isa", isa]);
        if !out.status.success() {
            let err = String::from_utf8_lossy(&out.stderr);
            assert!(err.contains(&format!("this CPU cannot run the {isa} kernels")), "{isa}: {err}");
            continue;
        }
        let r: Value = serde_json::from_slice(&out.stdout).expect("json");
        assert_eq!(r["isa"], isa);
        for kind in ["primary", "shadow", "diffuse"] {
            for key in ["hits", "sum_t"] {
                assert_eq!(r[kind][key], default[kind][key], "{isa}: {kind} {key}");
            }
        }
        ran.push(isa);
    }
    assert!(ran.contains(&"portable"), "the portable path runs everywhere");
    assert_eq!(ran.last().copied(), Some(widest.as_str()), "the default is the widest path");
    if cfg!(target_arch = "x86_64") {
        assert!(ran.contains(&"sse2"));
    }
    let bad = kinema(&["raybench", file, "--isa", "neon"]);
    assert!(!bad.status.success());
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(err.contains("--isa \"neon\": not a kernel path (one of portable, sse2, avx2, avx512)"), "{err}");
}

/// `--vertices u16` traces the mesh snapped to a 16-bit grid: the checksums stay within a few
/// rays (and 1e-4 of the sum of t) of Embree's exact figures, the report says which storage
/// ran, and an unknown precision is a clear error.
#[test]
fn sixteen_bit_vertices_stay_close_to_the_exact_checksums() {
    let Some(path) = bench_mesh("sphereflake_d3.glb") else { return };
    let file = path.to_str().expect("utf-8");
    let exact = raybench("sphereflake_d3.glb", &path);
    assert_eq!(exact["vertices"], "f32");
    let out = kinema(&["raybench", file, "--json", "--runs", "1", "--vertices", "u16"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let r: Value = serde_json::from_slice(&out.stdout).expect("json");
    assert_eq!(r["vertices"], "u16");
    let (hits, sum_t, occluded, diffuse) = reference("sphereflake_d3.glb");
    let h = r["primary"]["hits"].as_u64().expect("hits");
    assert!(h.abs_diff(hits) <= 10, "primary hits {h} vs {hits}");
    let s = r["primary"]["sum_t"].as_f64().expect("sum_t");
    assert!(((s - sum_t) / sum_t).abs() < 1e-4, "sum t {s} vs {sum_t}");
    assert!(s != exact["primary"]["sum_t"].as_f64().expect("sum_t"), "the snapped mesh is another mesh");
    let o = r["shadow"]["hits"].as_u64().expect("occluded");
    assert!(o.abs_diff(occluded) <= 60, "occluded {o} vs {occluded}");
    let d = r["diffuse"]["hits"].as_u64().expect("diffuse");
    assert!(d.abs_diff(diffuse) <= 60, "diffuse hits {d} vs {diffuse}");
    let bad = kinema(&["raybench", file, "--vertices", "f16"]);
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("unknown vertex precision"));
}
