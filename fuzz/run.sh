#!/usr/bin/env bash
# Runs every fuzz target for SECONDS (default 600) each, seeding corpora
# from ../shared (assets are not copied into the repository).
# Needs cargo-fuzz (`cargo install cargo-fuzz`); stable Rust works with
# RUSTC_BOOTSTRAP=1, which this script sets.
set -euo pipefail
cd "$(dirname "$0")"
secs=${1:-600}
export RUSTC_BOOTSTRAP=1
shared=../../shared
mkdir -p corpus/import_gltf
cp -n "$shared"/assets/gltf/*/*.gl* "$shared"/bench/legocar.glb corpus/import_gltf/ 2>/dev/null || true
for target in $(cargo fuzz list); do
  mkdir -p corpus/"$target"
  echo "== $target for ${secs}s"
  cargo fuzz run "$target" corpus/"$target" -- -max_total_time="$secs" -rss_limit_mb=2048 -timeout=10 2>&1 \
    | tee "logs-$target.txt" | grep -E "^(#[0-9]+ +DONE|Done|==[0-9]+== ERROR|SUMMARY)" || true
done
